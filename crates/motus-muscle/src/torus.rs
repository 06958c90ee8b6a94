//! Wrapping a path segment through a torus (axis z, centred on the origin), with OpenSim 4's
//! `WrapTorus` construction: find the point of the segment's line nearest the torus's centre
//! circle, then wrap over the tube there as over a long cylinder tangent to the circle, on
//! the side facing the axis (OpenSim's inner cylinder, quadrant `+x`).
//!
//! OpenSim finds the nearest point with MINPACK's `lmdif` at a 1e-4 tolerance, from each end
//! point in turn, on the stationarity residual `2 p·n + 2u − 2R (2 c₄ u + 2 c₃)/ρ(u)` (which
//! is stationary for a circle of radius 2R; the candidates are then compared by their true
//! distance to the circle of radius R). When the line has no root near the start, `lmdif`
//! stops at the local minimum of |residual|. Motus minimizes the same squared residual to
//! machine precision, so positions agree with OpenSim to its tolerance, not to round-off.

use crate::cylinder::wrap_cylinder;
use crate::geom::{normalize_or_zero, sign};
use crate::wrap::{Quadrant, WrapCode, WrapSolution};
use motus_core::Real;
use nalgebra::{Matrix3, Vector3};

/// The root of OpenSim's circle residual along the line from `p` in direction `n`, from u = 0.
fn circle_stationary<T: Real>(p: &Vector3<T>, n: &Vector3<T>, radius: f64) -> T {
    let r = T::c(radius);
    let c2 = T::c(2.0) * p.dot(n);
    let c3 = p.x * n.x + p.y * n.y;
    let c4 = n.x * n.x + n.y * n.y;
    let c5 = p.x * p.x + p.y * p.y;
    let resid = |u: T| {
        let rho = (u * u * c4 + T::c(2.0) * c3 * u + c5).sqrt();
        let g = T::c(2.0) * c4 * u + T::c(2.0) * c3;
        let f = c2 + T::c(2.0) * u - T::c(2.0) * r * g / rho;
        // d/du of g/ρ = (2 c₄ ρ − g ρ′)/ρ², ρ′ = g/(2ρ)
        let df = T::c(2.0) - T::c(2.0) * r * (T::c(2.0) * c4 * rho - g * g / (T::c(2.0) * rho)) / (rho * rho);
        (f, df)
    };
    // Minimize resid² from u = 0 (Levenberg-Marquardt in one unknown), as OpenSim's lmdif
    // does: the line may have no root nearby, and then the local minimum of |resid| is used.
    let mut u = T::zero();
    let (mut f, mut df) = resid(u);
    let mut lambda = 1e-3 * df.value() * df.value();
    let limit = radius.max(1e-3);
    for _ in 0..500 {
        let g = f * df;
        let h = df * df;
        if g.value().abs() < 1e-30 {
            break;
        }
        let mut step = -g / (h + T::c(lambda));
        if step.value().abs() > limit {
            step = step * T::c(limit / step.value().abs());
        }
        let (f_new, df_new) = resid(u + step);
        if f_new.value().abs() < f.value().abs() {
            u += step;
            (f, df) = (f_new, df_new);
            lambda *= 0.1;
            if step.value().abs() < 1e-15 * (1.0 + u.value().abs()) {
                break;
            }
        } else {
            lambda = (lambda * 10.0).max(1e-300);
            if lambda > 1e300 {
                break;
            }
        }
    }
    u
}

/// Wraps the segment `p1`–`p2` (torus frame) through the torus with tube radius
/// `inner_radius` and centre-circle radius `outer_radius`; `single_wrap` as for
/// [`wrap_cylinder`].
pub fn wrap_torus<T: Real>(
    inner_radius: f64,
    outer_radius: f64,
    quadrant: Quadrant,
    p1: &Vector3<T>,
    p2: &Vector3<T>,
    single_wrap: bool,
) -> (WrapCode, Option<WrapSolution<T>>) {
    let r = outer_radius;
    let (n12, _) = normalize_or_zero(&(p2 - p1));
    let a1 = p1 + n12 * circle_stationary(p1, &n12, r);
    let n21 = -n12;
    let a2 = p2 + n21 * circle_stationary(p2, &n21, r);
    let distance = |a: &Vector3<T>| {
        let rho = (a.x * a.x + a.y * a.y).sqrt();
        (a.dot(a) + T::c(r * r) - T::c(2.0 * r) * rho).sqrt().value()
    };
    let first = match quadrant {
        Quadrant::Half { axis, sign: s } => match (sign(a1[axis]) == s, sign(a2[axis]) == s) {
            (true, true) => distance(&a1) < distance(&a2),
            (true, false) => true,
            (false, true) => false,
            (false, false) => return (WrapCode::NoWrap, None),
        },
        Quadrant::All => distance(&a1) < distance(&a2),
    };
    let a = if first { a1 } else { a2 };
    let rho = (a.x * a.x + a.y * a.y).sqrt();
    let c = Vector3::new(a.x * T::c(r) / rho, a.y * T::c(r) / rho, T::zero());
    let (x, _) = normalize_or_zero(&(-c));
    let y = Vector3::new(T::zero(), T::zero(), -T::one());
    let z = x.cross(&y);
    let to_cylinder = Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]);
    let q1 = to_cylinder * (p1 - c);
    let q2 = to_cylinder * (p2 - c);
    let (code, solution) = wrap_cylinder(inner_radius, 10000.0, Quadrant::Half { axis: 0, sign: 1 }, &q1, &q2, single_wrap);
    let Some(s) = solution else { return (code, None) };
    let back = to_cylinder.transpose();
    (WrapCode::Wrapped, Some(WrapSolution { r1: back * s.r1 + c, r2: back * s.r2 + c, length: s.length }))
}
