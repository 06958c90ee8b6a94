//! Wrapping a path segment over a cylinder (axis z, centred on the origin), with OpenSim 4's
//! conventions so lengths agree with it (Garner & Pandy 2000's obstacle-set idea; OpenSim's
//! `WrapCylinder`).
//!
//! 1. No wrap if either end point lies inside the cylinder. Without a quadrant, wrap only if
//!    the straight segment passes within the radius of the axis between its ends.
//! 2. From each end point, the two tangent lines to the circular cross-section give two
//!    candidate tangent points; the pair on the allowed side (or the pair with the most
//!    aligned radii) is chosen, with a "long way round" flag when the quadrant forces it.
//! 3. The tangent points slide along the cylinder's generators to the plane through both end
//!    points and the apex of the wrap.
//! 4. The surface path between them is the helix `s = √((R θ)² + Δz²)`. When the path has
//!    more than one wrap, the tangent points are moved until the straight segments meet the
//!    helix within 0.1° (at most 100 times), as OpenSim does.

use crate::geom::{closest_on_line, distance_sq, intersect_lines, intersect_segment_plane, most_aligned_pair, normalize_or_zero, sign};
use crate::wrap::{Quadrant, WrapCode, WrapSolution};
use motus_core::Real;
use nalgebra::Vector3;

const MAX_ADJUSTMENTS: usize = 100;
const TANGENCY: f64 = 0.1 * std::f64::consts::PI / 180.0;
const SURFACE_STEP: f64 = 0.002;

fn axis_point<T: Real>(p: &Vector3<T>) -> Vector3<T> {
    Vector3::new(T::zero(), T::zero(), p.z)
}

fn tangent_candidates<T: Real>(p: &Vector3<T>, radius: f64) -> (Vector3<T>, Vector3<T>, T) {
    let on_axis = axis_point(p);
    let (radial, dist) = normalize_or_zero(&(p - on_axis));
    let r = T::c(radius);
    let sin_theta = r / dist;
    let along = r * sin_theta;
    let foot = on_axis + radial * along;
    let half = (r * r - along * along).sqrt();
    let side = Vector3::z().map(T::c).cross(&radial);
    (foot + side * half, foot - side * half, dist)
}

/// Wraps the segment `p1`–`p2` (cylinder frame) over the cylinder; `single_wrap` is true when
/// the path has no other wrap surface (then OpenSim skips the tangency refinement).
pub fn wrap_cylinder<T: Real>(
    radius: f64,
    length: f64,
    quadrant: Quadrant,
    p1: &Vector3<T>,
    p2: &Vector3<T>,
    single_wrap: bool,
) -> (WrapCode, Option<WrapSolution<T>>) {
    let r2 = radius * radius;
    let radial_sq = |p: &Vector3<T>| (p.x * p.x + p.y * p.y).value();
    if radial_sq(p1) < r2 || radial_sq(p2) < r2 {
        return (WrapCode::InsideRadius, None);
    }
    let half_length = 0.5 * length;
    let z = |v: f64| Vector3::new(T::zero(), T::zero(), T::c(v));
    let closest = intersect_lines(p1, p2, &z(-half_length), &z(half_length));
    let crosses = closest.is_some_and(|(a, s, b, _)| distance_sq(&a, &b).value() < r2 && s.value() > 0.0 && s.value() < 1.0);
    let mut code = WrapCode::Wrapped;
    let (r1a, r1b, d1) = tangent_candidates(p1, radius);
    let (r2a, r2b, d2) = tangent_candidates(p2, radius);
    let (p11, p22) = (axis_point(p1), axis_point(p2));
    let (mut r1, mut r2);
    let mut far_side = false;
    let mut long_wrap = false;
    match quadrant {
        Quadrant::All => {
            if !crosses {
                return (WrapCode::NoWrap, None);
            }
            code = WrapCode::Mandatory;
            let u = |a: &Vector3<T>, o: &Vector3<T>| normalize_or_zero(&(a - o)).0;
            (r1, r2) = most_aligned_pair(
                [r1a, r1b],
                [r2a, r2b],
                [u(&r1a, &p11), u(&r1b, &p11)],
                [u(&r2a, &p22), u(&r2b, &p22)],
            );
        }
        Quadrant::Half { axis, sign: s } => {
            let on = |v: &Vector3<T>| sign(v[axis]) == s;
            if on(p1) || on(p2) {
                if crosses {
                    code = WrapCode::Mandatory;
                } else {
                    let near_on = closest.map(|(a, ..)| on(&a)).unwrap_or(false);
                    if sign(p1[axis]) != sign(p2[axis]) && !near_on {
                        code = WrapCode::Wrapped;
                    } else {
                        return (WrapCode::NoWrap, None);
                    }
                }
            }
            let angle = |a: &Vector3<T>, b: &Vector3<T>| {
                let (u, _) = normalize_or_zero(&(a - p11));
                let (v, _) = normalize_or_zero(&(b - p22));
                u.dot(&v).value().clamp(-1.0, 1.0).acos()
            };
            let alpha = angle(&r1a, &r2b);
            let beta = angle(&r1b, &r2a);
            let pick_ab = |far_if_alpha_bigger: bool| -> (Vector3<T>, Vector3<T>, bool) {
                (r1a, r2b, if alpha > beta { far_if_alpha_bigger } else { !far_if_alpha_bigger })
            };
            let pick_ba = |far_if_alpha_bigger: bool| -> (Vector3<T>, Vector3<T>, bool) {
                (r1b, r2a, if alpha > beta { far_if_alpha_bigger } else { !far_if_alpha_bigger })
            };
            let chosen = match (on(&r1a), on(&r1b)) {
                (true, true) => if on(&r2a) { pick_ba(false) } else { pick_ab(true) },
                (true, false) => pick_ab(true),
                (false, true) => pick_ba(false),
                (false, false) => {
                    if on(&r2a) {
                        pick_ba(false)
                    } else if on(&r2b) {
                        pick_ab(true)
                    } else if alpha > beta {
                        (r1a, r2b, true)
                    } else {
                        (r1b, r2a, true)
                    }
                }
            };
            (r1, r2, far_side) = chosen;
            let sum_path = (r1 - p1) + (r2 - p2);
            let sum_radii = (r1 - p11) + (r2 - p22);
            long_wrap = sum_radii.dot(&sum_path).value() < 0.0;
        }
    }

    let t = d1 / (d1 + d2);
    let mid = p1 + (p2 - p1) * t;
    let axis_mid = axis_point(&mid);
    let (l1, _) = normalize_or_zero(&(p1 - axis_mid));
    let (l2, _) = normalize_or_zero(&(p2 - axis_mid));
    let (normal, _) = normalize_or_zero(&l1.cross(&l2));
    let dn = Vector3::z().map(T::c);
    let (v1, _) = normalize_or_zero(&dn.cross(&normal));
    let (v2, _) = normalize_or_zero(&normal.cross(&dn));
    let apex1 = axis_mid + v1 * T::c(radius);
    let apex2 = axis_mid + v2 * T::c(radius);
    let first_nearer = distance_sq(&mid, &apex1).value() < distance_sq(&mid, &apex2).value();
    let apex = if first_nearer != far_side { apex1 } else { apex2 };

    let (u, _) = normalize_or_zero(&(p1 - apex));
    let (v, _) = normalize_or_zero(&(p2 - apex));
    let (plane, _) = normalize_or_zero(&u.cross(&v));
    let d = -p1.dot(&plane);
    let reach = dn * T::c(10.0);
    // Both tests project onto the line through p11 "along" the vector p22, reproducing
    // OpenSim's test exactly (it passes a point where a direction is expected).
    if let Some(r1p) = intersect_segment_plane(&(r1 - reach), &(r1 + reach), &plane, d) {
        let c = closest_on_line(&r1p, &p11, &p22);
        if distance_sq(&c, &p22).value() < distance_sq(&p11, &p22).value() {
            r1 = r1p;
        }
    }
    if let Some(r2p) = intersect_segment_plane(&(r2 - reach), &(r2 + reach), &plane, d) {
        let c = closest_on_line(&r2p, &p11, &p22);
        if distance_sq(&c, &p11).value() < distance_sq(&p22, &p11).value() {
            r2 = r2p;
        }
    }
    let outside = |p: &Vector3<T>| p.z.value() < -half_length || p.z.value() > half_length;
    if outside(&r1) && outside(&r2) {
        return (WrapCode::NoWrap, None);
    }
    let length = spiral(radius, p1, p2, &mut r1, &mut r2, long_wrap, single_wrap);
    (code, Some(WrapSolution { r1, r2, length }))
}

/// Length of the helix from `r1` to `r2` (the long way round when `long_wrap`), refining the
/// tangent points unless `single_wrap`.
fn spiral<T: Real>(
    radius: f64,
    p1: &Vector3<T>,
    p2: &Vector3<T>,
    r1: &mut Vector3<T>,
    r2: &mut Vector3<T>,
    long_wrap: bool,
    single_wrap: bool,
) -> T {
    let dn = Vector3::z().map(T::c);
    let mut adjustments = 0;
    loop {
        let axial = r2.z - r1.z;
        let u = *r1 - axis_point(r1);
        let v = *r2 - axis_point(r2);
        let mut theta = u.cross(&v).z.atan2(u.dot(&v));
        if long_wrap {
            theta = T::c(2.0 * std::f64::consts::PI) - theta;
        }
        let arc = T::c(radius) * theta;
        let length = (arc * arc + axial * axial).sqrt();
        if single_wrap || adjustments >= MAX_ADJUSTMENTS {
            return length;
        }
        let segments = ((length.value() / SURFACE_STEP) as usize).max(1);
        if segments < 2 {
            return length;
        }
        let sense = if long_wrap { -1.0 } else { 1.0 };
        let at = |s: f64, r1: &Vector3<T>| {
            let (sn, cs) = (theta * T::c(sense * s)).sin_cos();
            Vector3::new(cs * r1.x - sn * r1.y, sn * r1.x + cs * r1.y, r1.z) + dn * (axial * T::c(s))
        };
        let step = 1.0 / segments as f64;
        // As in OpenSim, the point near r2 is placed from the already adjusted r1.
        let w1 = at(step, r1);
        let moved1 = adjust_tangent_point(p1, r1, &w1);
        let w2 = at(1.0 - step, r1);
        let moved2 = adjust_tangent_point(p2, r2, &w2);
        if !(moved1 || moved2) {
            return length;
        }
        adjustments += 1;
    }
}

/// Slides `r` along the generator when the segment `p`–`r` and the surface direction
/// `r`–`w` make angles with the axis that differ by more than [`TANGENCY`].
fn adjust_tangent_point<T: Real>(p: &Vector3<T>, r: &mut Vector3<T>, w: &Vector3<T>) -> bool {
    let dn = Vector3::z().map(T::c);
    let (pr, _) = normalize_or_zero(&(*r - p));
    let (rw, _) = normalize_or_zero(&(w - *r));
    let alpha = pr.z.value().clamp(-1.0, 1.0).acos();
    let omega = rw.z.value().clamp(-1.0, 1.0).acos();
    if (alpha - omega).abs() <= TANGENCY {
        return false;
    }
    let pa = closest_on_line(p, r, &dn);
    let wa = closest_on_line(w, r, &dn);
    if let Some((_, _, on_generator, _)) = intersect_lines(p, w, &pa, &wa) {
        *r += (on_generator - *r) * T::c(1.5);
    }
    true
}
