//! Wrapping a path segment over an ellipsoid centred on the origin with semi-axes along the
//! frame axes, with OpenSim 4's `WrapEllipsoid` construction so lengths agree with it.
//!
//! Coordinates are first scaled by `3 / (a + b + c)`. If the straight segment crosses the
//! ellipsoid, a contact point `c₁` on the surface is chosen (per `method`): *axial* ("Frans'
//! technique") takes the surface point closest to where the segment crosses the coordinate
//! plane normal to its most parallel axis; *hybrid* blends that with the *fan* average of
//! the directions to the surface from 298 points along the segment, depending on how
//! parallel the segment is to that axis; *midpoint* takes the surface point closest to the
//! segment's midpoint. With a quadrant, `c₁` is mirrored to the allowed side. The path then
//! lies in the plane through both end points and `c₁`: tangent points are found in that
//! plane by damped Gauss-Newton iterations, and the surface length is the polyline through
//! points of the plane's intersection with the ellipsoid, one per millimetre (at most 499
//! segments), the long way round if the short one would turn back on the straight segments.
//! Closest points on the ellipsoid follow Eberly's algorithm (Graphics Gems IV).

use crate::geom::{norm, normalize_or_zero, sign};
use crate::wrap::{Quadrant, WrapCode, WrapMethod, WrapSolution};
use motus_core::Real;
use nalgebra::Vector3;

const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const NUM_FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;
const TINY: f64 = 1e-8;
const ROUNDOFF: f64 = 2e-13;
const SEGMENT: f64 = 0.001;

/// Closest point to `(u, v)` on the ellipse `(x/a)² + (y/b)² = 1`.
fn closest_on_ellipse<T: Real>(a: T, b: T, u: T, v: T) -> (T, T) {
    let (a2, b2) = (a * a, b * b);
    let (a2u2, b2v2) = (a2 * u * u, b2 * v * v);
    let near_x = u.value().abs() <= ROUNDOFF;
    let near_y = v.value().abs() <= ROUNDOFF;
    if near_x && near_y {
        return if a.value() < b.value() {
            (if u.value() < 0.0 { -a } else { a }, v)
        } else {
            (u, if v.value() < 0.0 { -b } else { b })
        };
    }
    if near_x {
        if a.value() >= b.value() || v.value().abs() >= (b - a2 / b).value() {
            return (u, if v.value() >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let ydb = y / b;
        return (a * (T::one() - ydb * ydb).abs().sqrt(), y);
    }
    if near_y {
        if b.value() >= a.value() || u.value().abs() >= (a - b2 / a).value() {
            return (if u.value() >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xda = x / a;
        return (x, b * (T::one() - xda * xda).abs().sqrt());
    }
    let mut t = if ((u / a) * (u / a) + (v / b) * (v / b)).value() < 1.0 {
        T::zero()
    } else {
        let max = if a.value() > b.value() { a } else { b };
        max * (u * u + v * v).sqrt()
    };
    let (mut p, mut q) = (t + a2, t + b2);
    for _ in 0..64 {
        p = t + a2;
        q = t + b2;
        let f = p * p * q * q - a2u2 * q * q - b2v2 * p * p;
        if f.value().abs() < 1e-9 {
            break;
        }
        let fp = T::c(2.0) * (p * q * (p + q) - a2u2 * q - b2v2 * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

/// Closest point to `x` on the ellipsoid with semi-axes `r`; `special` forces the planar
/// case normal to that axis (OpenSim's `specialCaseAxis`), else it is used for points lying
/// exactly on a coordinate plane.
fn closest_on_ellipsoid<T: Real>(r: &Vector3<T>, x: &Vector3<T>, special: Option<usize>) -> Vector3<T> {
    let special = special.or_else(|| {
        let mut best: Option<(usize, f64)> = None;
        for i in 0..3 {
            if x[i].value().abs() <= ROUNDOFF {
                let sum: f64 = (0..3).filter(|&j| j != i).map(|j| r[j].value()).sum();
                if best.is_none_or(|(_, s)| s > sum) {
                    best = Some((i, sum));
                }
            }
        }
        best.map(|(i, _)| i)
    });
    match special {
        Some(0) => {
            let (y, z) = closest_on_ellipse(r.y, r.z, x.y, x.z);
            Vector3::new(x.x, y, z)
        }
        Some(1) => {
            let (z, xx) = closest_on_ellipse(r.z, r.x, x.z, x.x);
            Vector3::new(xx, x.y, z)
        }
        Some(_) => {
            let (xx, y) = closest_on_ellipse(r.x, r.y, x.x, x.y);
            Vector3::new(xx, y, x.z)
        }
        None => {
            let (a2, b2, c2) = (r.x * r.x, r.y * r.y, r.z * r.z);
            let (a2u2, b2v2, c2w2) = (a2 * x.x * x.x, b2 * x.y * x.y, c2 * x.z * x.z);
            let inside = ((x.x / r.x).powi(2) + (x.y / r.y).powi(2) + (x.z / r.z).powi(2)).value() < 1.0;
            let mut t = if inside {
                T::zero()
            } else {
                let max = [r.x, r.y, r.z].into_iter().fold(r.x, |m, v| if v.value() > m.value() { v } else { m });
                max * x.dot(x).sqrt()
            };
            for _ in 0..64 {
                let (p, q, rr) = (t + a2, t + b2, t + c2);
                let f = p * p * q * q * rr * rr - a2u2 * q * q * rr * rr - b2v2 * p * p * rr * rr - c2w2 * p * p * q * q;
                if f.value().abs() < 1e-9 {
                    return Vector3::new(a2 * x.x / p, b2 * x.y / q, c2 * x.z / rr);
                }
                let fp = T::c(2.0)
                    * (p * q * rr * (q * rr + p * rr + p * q) - a2u2 * q * rr * (q + rr) - b2v2 * p * rr * (p + rr) - c2w2 * p * q * (p + q));
                t -= f / fp;
            }
            let (p, q, rr) = (t + a2, t + b2, t + c2);
            Vector3::new(a2 * x.x / p, b2 * x.y / q, c2 * x.z / rr)
        }
    }
}

/// Solves the 4 × 4 system `m x = v` by Gauss-Jordan elimination with partial pivoting.
fn solve4<T: Real>(mut m: [[T; 4]; 4], mut v: [T; 4]) -> [T; 4] {
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| m[i][col].value().abs().total_cmp(&m[j][col].value().abs())).unwrap_or(col);
        m.swap(col, pivot);
        v.swap(col, pivot);
        let d = m[col][col];
        if d.value() == 0.0 {
            continue;
        }
        for row in 0..4 {
            if row != col {
                let f = m[row][col] / d;
                for k in col..4 {
                    let x = m[col][k];
                    m[row][k] -= f * x;
                }
                let x = v[col];
                v[row] -= f * x;
            }
        }
    }
    [v[0] / m[0][0], v[1] / m[1][1], v[2] / m[2][2], v[3] / m[3][3]]
}

/// Residuals of the tangency conditions for `r` (on the plane, on the surface, the tangent
/// plane at `r` through `r` and through `p`).
fn tangency<T: Real>(r: &Vector3<T>, d: T, p: &Vector3<T>, a: &Vector3<T>, vs: &Vector3<T>, vs4: T) -> ([T; 4], T) {
    let n = Vector3::new(T::c(2.0) * r.x / (a.x * a.x), T::c(2.0) * r.y / (a.y * a.y), T::c(2.0) * r.z / (a.z * a.z));
    let e = [
        vs.dot(r) + vs4,
        (r.x / a.x).powi(2) + (r.y / a.y).powi(2) + (r.z / a.z).powi(2) - T::one(),
        n.dot(r) + d,
        n.dot(p) + d,
    ];
    let ssq = e.iter().fold(T::zero(), |s, x| s + *x * *x);
    (e, ssq)
}

/// Moves `r` (started on the surface) to the tangent point from `p` within the plane
/// `vs · x + vs4 = 0` (OpenSim's `calcTangentPoint`).
fn tangent_point<T: Real>(pe: f64, r: &mut Vector3<T>, p: &Vector3<T>, a: &Vector3<T>, vs: &Vector3<T>, vs4: T) {
    if pe.abs() < 1e-4 {
        *r = *p;
        return;
    }
    let two = T::c(2.0);
    let mut d = -Vector3::new(two * r.x / (a.x * a.x), two * r.y / (a.y * a.y), two * r.z / (a.z * a.z)).dot(r);
    let (mut e, mut ssq) = tangency(r, d, p, a, vs, vs4);
    let mut ssqo = ssq;
    let mut alpha = 0.01;
    for _ in 0..50 {
        if ssq.value() <= TINY {
            break;
        }
        let mut j = [[T::zero(); 4]; 4];
        for i in 0..3 {
            let a2 = a[i] * a[i];
            j[i] = [vs[i], two * r[i] / a2, two * two * r[i] / a2, two * p[i] / a2];
        }
        j[3] = [T::zero(), T::zero(), T::one(), T::one()];
        let (pr, _) = normalize_or_zero(&(p - *r));
        let (pm, _) = normalize_or_zero(p);
        let pcos = pr.dot(&pm).value();
        let dd = if pcos > 0.1 { 1.0 - pcos.powi(100) } else { 1.0 };
        let mut g = [T::zero(); 4];
        let mut jj = [[T::zero(); 4]; 4];
        for i in 0..4 {
            for k in 0..4 {
                g[i] -= j[i][k] * e[k];
            }
            for l in 0..4 {
                for k in 0..4 {
                    jj[i][l] += j[i][k] * j[l][k];
                }
            }
        }
        let diag = [jj[0][0], jj[1][1], jj[2][2], jj[3][3]];
        let mut step = [T::zero(); 4];
        let mut tries = 0;
        while ssq.value() >= ssqo.value() && tries < 1000 {
            for i in 0..4 {
                jj[i][i] = diag[i] * T::c(1.0 + alpha);
            }
            step = solve4(jj, g);
            for s in &mut step {
                *s *= T::c(dd / 16.0);
            }
            *r += Vector3::new(step[0], step[1], step[2]);
            d += step[3];
            ssqo = ssq;
            ssq = tangency(r, d, p, a, vs, vs4).1;
            alpha *= 4.0;
            tries += 1;
        }
        alpha /= 8.0;
        let mut fakt = 0.5;
        tries = 0;
        while ssq.value() <= ssqo.value() && tries < 1000 {
            fakt *= 2.0;
            *r += Vector3::new(step[0], step[1], step[2]) * T::c(fakt);
            d += step[3] * T::c(fakt);
            ssqo = ssq;
            ssq = tangency(r, d, p, a, vs, vs4).1;
            tries += 1;
        }
        *r -= Vector3::new(step[0], step[1], step[2]) * T::c(fakt);
        d -= step[3] * T::c(fakt);
        (e, ssq) = tangency(r, d, p, a, vs, vs4);
        ssqo = ssq;
    }
    // The iteration stops at a loose residual, so differentiating its steps would give a
    // derivative off by up to 1e-3 relative. Keep its value, and take the derivative of one
    // Newton step on the four tangency equations instead: −(∂e/∂θ)⁻¹ ∂e/∂p, the implicit
    // derivative of the tangent point.
    let mut jac = [[T::zero(); 4]; 4];
    for i in 0..3 {
        let a2 = a[i] * a[i];
        jac[0][i] = vs[i];
        jac[1][i] = two * r[i] / a2;
        jac[2][i] = two * two * r[i] / a2;
        jac[3][i] = two * p[i] / a2;
    }
    jac[2][3] = T::one();
    jac[3][3] = T::one();
    let step = solve4(jac, [-e[0], -e[1], -e[2], -e[3]]);
    for i in 0..3 {
        let refined = r[i] + step[i];
        r[i] = T::c(r[i].value()) + (refined - T::c(refined.value()));
    }
}

/// Length along the surface from `r1` to `r2` in the plane `vs · x + vs4 = 0`, as a polyline
/// with one point per millimetre; also returns the second and second-to-last points.
fn surface_length<T: Real>(r1: &Vector3<T>, r2: &Vector3<T>, a: &Vector3<T>, vs: &Vector3<T>, vs4: T, factor: f64, far: bool) -> (T, usize, Vector3<T>, Vector3<T>) {
    let chord = norm(&(r1 - r2));
    let len = chord.value() / factor;
    if len < SEGMENT {
        return (chord, 2, *r2, *r1);
    }
    let segments = ((len / SEGMENT) as usize).clamp(1, 499);
    let imax = (1..3).fold(0, |m, i| if vs[i].value().abs() > vs[m].value().abs() { i } else { m });
    let mut a0 = Vector3::zeros();
    a0[imax] = -vs4 / vs[imax];
    let (ar1, _) = normalize_or_zero(&(r1 - a0));
    let (ar2, _) = normalize_or_zero(&(r2 - a0));
    let cos = ar1.dot(&ar2);
    let cos = if cos.value() > 1.0 { T::one() } else if cos.value() < -1.0 { -T::one() } else { cos };
    let phi0 = cos.acos();
    let dphi = if far { -(T::c(2.0 * std::f64::consts::PI) - phi0) / T::c(segments as f64) } else { phi0 / T::c(segments as f64) };
    let (z, _) = normalize_or_zero(&ar1.cross(&ar2));
    let y = z.cross(&ar1);
    let f2 = Vector3::new(a0.x / a.x, a0.y / a.y, a0.z / a.z);
    let mut length = T::zero();
    let mut last = *r1;
    let (mut second, mut second_last) = (*r2, *r1);
    for i in 0..segments - 1 {
        let (sn, cs) = (dphi * T::c((i + 1) as f64)).sin_cos();
        let dir = ar1 * cs + y * sn;
        let f1 = Vector3::new(dir.x / a.x, dir.y / a.y, dir.z / a.z);
        let (aa, bb, cc) = (f1.dot(&f1), T::c(2.0) * f1.dot(&f2), f2.dot(&f2) - T::one());
        let mu = (-bb + (bb * bb - T::c(4.0) * aa * cc).sqrt()) / (T::c(2.0) * aa);
        let s = a0 + dir * mu;
        if i == 0 {
            second = s;
        }
        second_last = s;
        length += norm(&(s - last));
        last = s;
    }
    length += norm(&(r2 - last));
    (length, segments + 1, second, second_last)
}

/// Wraps the segment `p1`–`p2` (ellipsoid frame) over the ellipsoid with semi-axes `radii`.
pub fn wrap_ellipsoid<T: Real>(
    radii: [f64; 3],
    quadrant: Quadrant,
    method: WrapMethod,
    p1: &Vector3<T>,
    p2: &Vector3<T>,
) -> (WrapCode, Option<WrapSolution<T>>) {
    let factor = 3.0 / (radii[0] + radii[1] + radii[2]);
    let k = T::c(factor);
    let (p1, p2) = (p1 * k, p2 * k);
    let a = Vector3::new(T::c(radii[0] * factor), T::c(radii[1] * factor), T::c(radii[2] * factor));
    let level = |p: &Vector3<T>| ((p.x / a.x).powi(2) + (p.y / a.y).powi(2) + (p.z / a.z).powi(2)).value() - 1.0;
    let (p1e, p2e) = (level(&p1), level(&p2));
    if p1e < -1e-4 || p2e < -1e-4 {
        return (WrapCode::InsideRadius, None);
    }
    let p1p2 = p1 - p2;
    let (u1, _) = normalize_or_zero(&p1);
    let (u2, _) = normalize_or_zero(&p2);
    if (u1.dot(&u2).value() - 1.0).abs() < 1e-4 {
        return (WrapCode::NoWrap, None);
    }
    let f1 = Vector3::new(p1p2.x / a.x, p1p2.y / a.y, p1p2.z / a.z);
    let f2 = Vector3::new(p2.x / a.x, p2.y / a.y, p2.z / a.z);
    let (aa, bb, cc) = (f1.dot(&f1), T::c(2.0) * f1.dot(&f2), f2.dot(&f2) - T::one());
    let disc = bb * bb - T::c(4.0) * aa * cc;
    if disc.value() < 0.0 {
        return (WrapCode::NoWrap, None);
    }
    let l1 = (-bb + disc.sqrt()) / (T::c(2.0) * aa);
    let l2 = (-bb - disc.sqrt()) / (T::c(2.0) * aa);
    let inside = |l: T| 0.0 < l.value() && l.value() < 1.0;
    if !inside(l1) || !inside(l2) {
        return (WrapCode::NoWrap, None);
    }
    let mut r1 = p2 + p1p2 * l1;
    let mut r2 = p2 + p1p2 * l2;
    let r1r2 = r2 - r1;
    let (dir, _) = normalize_or_zero(&p1p2);
    let abs = |x: T| if x.value() < 0.0 { -x } else { x };
    let mut mu = [abs(dir.x), abs(dir.y), abs(dir.z)];
    let best = (1..3).fold(0, |m, i| if mu[i].value() > mu[m].value() { i } else { m });
    let t_best = -r1[best] / r1r2[best];
    let sv_frans = r1 + r1r2 * t_best;
    let c1_frans = closest_on_ellipsoid(&a, &sv_frans, Some(best));
    let mut c1 = c1_frans;
    let mut fan_weight: Option<T> = None;
    let (blend_min, blend_span) = (T::c(MU_BLEND_MIN), T::c(MU_BLEND_MAX - MU_BLEND_MIN));
    match method {
        WrapMethod::Hybrid | WrapMethod::Axial => {
            if method == WrapMethod::Hybrid && mu[best].value() > MU_BLEND_MIN {
                let t = t_best.value();
                let s = if !(0.0..=1.0).contains(&t) {
                    T::zero()
                } else if t < SV_BOUNDARY_BLEND {
                    t_best / T::c(SV_BOUNDARY_BLEND)
                } else if t > 1.0 - SV_BOUNDARY_BLEND {
                    (T::one() - t_best) / T::c(SV_BOUNDARY_BLEND)
                } else {
                    T::one()
                };
                if s.value() < 1.0 {
                    mu[best] = blend_min + s * (mu[best] - blend_min);
                }
            }
            if method == WrapMethod::Hybrid && mu[best].value() < MU_BLEND_MAX {
                let mid = r1 + r1r2 * T::c(0.5);
                let mut sum = Vector3::zeros();
                for i in 1..NUM_FAN_SAMPLES - 1 {
                    let sv = r1 + r1r2 * T::c(i as f64 / NUM_FAN_SAMPLES as f64);
                    let (blade, _) = normalize_or_zero(&(closest_on_ellipsoid(&a, &sv, None) - sv));
                    sum += blade;
                }
                let (sum, _) = normalize_or_zero(&sum);
                let fan_c1 = closest_on_ellipsoid(&a, &(mid + sum), None);
                if mu[best].value() <= MU_BLEND_MIN {
                    c1 = fan_c1;
                    fan_weight = Some(T::one());
                } else {
                    let tt = (mu[best] - blend_min) / blend_span;
                    let blend = c1_frans * tt + fan_c1 * (T::one() - tt);
                    c1 = closest_on_ellipsoid(&a, &blend, None);
                    fan_weight = Some(T::one() - tt);
                }
            }
        }
        WrapMethod::Midpoint => c1 = closest_on_ellipsoid(&a, &(r1 + (r2 - r1) * T::c(0.5)), None),
    }
    let use_c1 = method != WrapMethod::Axial || (t_best.value() > 0.0 && t_best.value() < 1.0);
    if use_c1 {
        r1 = c1;
        r2 = c1;
    }
    if let Quadrant::Half { axis, sign: s } = quadrant {
        if sign(c1[axis]) != s {
            c1[axis] = -c1[axis];
            r1 = c1;
            r2 = c1;
            // OpenSim's test for "no fan weight yet" compares -inf with itself and fails, so
            // only a fan-derived contact point is pulled toward the quadrant plane.
            if let Some(w) = fan_weight.filter(|w| w.value() > 0.0) {
                let w = if w.value() > 1.0 { T::one() } else { w };
                c1[axis] *= T::one() - w;
                c1 = closest_on_ellipsoid(&a, &c1, None);
            }
        }
    }
    let (vs, _) = normalize_or_zero(&p1p2.cross(&(p1 - c1)));
    let vs4 = -vs.dot(&c1);
    tangent_point(p1e, &mut r1, &p1, &a, &vs, vs4);
    tangent_point(p2e, &mut r2, &p2, &a, &vs, vs4);
    let (mut length, points, w1, w2) = surface_length(&r1, &r2, &a, &vs, vs4, factor, false);
    if let Quadrant::Half { .. } = quadrant {
        if points > 2 {
            let (a1, _) = normalize_or_zero(&(p1 - r1));
            let (b1, _) = normalize_or_zero(&(w1 - r1));
            let (a2, _) = normalize_or_zero(&(p2 - r2));
            let (b2, _) = normalize_or_zero(&(w2 - r2));
            if a1.dot(&b1).value() > 0.0 || a2.dot(&b2).value() > 0.0 {
                length = surface_length(&r1, &r2, &a, &vs, vs4, factor, true).0;
            }
        }
    }
    (WrapCode::Mandatory, Some(WrapSolution { r1: r1 / k, r2: r2 / k, length: length / k }))
}
