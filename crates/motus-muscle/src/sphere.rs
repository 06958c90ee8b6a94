//! Wrapping a path segment over a sphere centred on the origin: the path lies in the plane
//! through the centre and both end points, made of two tangent lines and a great-circle arc.
//! Contact and quadrant rules follow OpenSim 4's `WrapSphere`:
//!
//! - no wrap unless the straight segment passes through the sphere;
//! - of the two tangent points from each end, the pair with the most aligned radii is used;
//! - with a quadrant and an end point on the allowed side, the wrap is mandatory when the
//!   point of the line closest to the centre lies between 0 and 1 m from `p1` along the
//!   segment (OpenSim's test, in metres), else it wraps only if the end points straddle
//!   the quadrant plane with that closest point on the forbidden side;
//! - when an end point lies on the forbidden side the tangent points are
//!   the ones facing the segment, swapped to the allowed side if they point away from it,
//!   and the arc may go the long way round.
//!
//! One deliberate difference: on the long way round OpenSim 4.6 reports a negative surface
//! length, `−R (2π − θ)`; Motus uses the arc length `R (2π − θ)`.

use crate::geom::{most_aligned_pair, normalize_or_zero, sign};
use crate::wrap::{Quadrant, WrapCode, WrapSolution};
use motus_core::Real;
use nalgebra::Vector3;

/// The two tangent points from `p` in the plane with unit normal `n` through the origin.
fn tangent_points<T: Real>(p: &Vector3<T>, n: &Vector3<T>, radius: f64) -> (Vector3<T>, Vector3<T>) {
    let d = p.dot(p).sqrt();
    let (y, _) = normalize_or_zero(&(-p));
    let z = n.cross(&y);
    let a = (T::c(radius) / d).asin();
    let (s, c) = a.sin_cos();
    let reach = d * c;
    (p + (y * c - z * s) * reach, p + (y * c + z * s) * reach)
}

/// Wraps the segment `p1`–`p2` (sphere frame) over the sphere of `radius`.
pub fn wrap_sphere<T: Real>(radius: f64, quadrant: Quadrant, p1: &Vector3<T>, p2: &Vector3<T>) -> (WrapCode, Option<WrapSolution<T>>) {
    let rr = radius * radius;
    if p1.dot(p1).value() < rr || p2.dot(p2).value() < rr {
        return (WrapCode::InsideRadius, None);
    }
    let (p1v, p2v) = (p1.map(|x| x.value()), p2.map(|x| x.value()));
    let along = p1v - p2v;
    let a = along.dot(&along);
    let b = 2.0 * p2v.dot(&along);
    let c = p2v.dot(&p2v) - rr;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return (WrapCode::NoWrap, None);
    }
    let (l1, l2) = ((-b + disc.sqrt()) / (2.0 * a), (-b - disc.sqrt()) / (2.0 * a));
    if !(0.0 < l1 && l1 < 1.0 && 0.0 < l2 && l2 < 1.0) {
        return (WrapCode::NoWrap, None);
    }
    let (u12, _) = normalize_or_zero(&(p1 - p2));
    let (u2, _) = normalize_or_zero(p2);
    let (n, nn) = normalize_or_zero(&u12.cross(&u2));
    if nn.value() < 1e-5 {
        // The segment passes through the centre: every plane through it is a geodesic plane.
        return (WrapCode::NoWrap, None);
    }
    let (r1a, r1b) = tangent_points(p1, &n, radius);
    let (r2a, r2b) = tangent_points(p2, &n, radius);
    let unit = |v: &Vector3<T>| normalize_or_zero(v).0;
    let (u1a, u1b, u2a, u2b) = (unit(&r1a), unit(&r1b), unit(&r2a), unit(&r2b));
    let (mut r1, mut r2) = most_aligned_pair([r1a, r1b], [r2a, r2b], [u1a, u1b], [u2a, u2b]);
    let mut code = WrapCode::Wrapped;
    let mut far_side = false;
    if let Quadrant::Half { axis, sign: s } = quadrant {
        let on = |v: &Vector3<T>| sign(v[axis]) == s;
        if on(p1) || on(p2) {
            // OpenSim measures the closest point's position along the segment in metres from
            // p1 and requires it in (0, 1): always true on human-sized paths.
            let (u, _) = normalize_or_zero(&(p1v - p2v));
            let tt = p1v.dot(&u);
            let closest = p1v - u * tt;
            if closest.dot(&closest) < rr && tt > 0.0 && tt < 1.0 {
                code = WrapCode::Mandatory;
            } else if sign(p1[axis]) == sign(p2[axis]) || sign(closest[axis]) == s {
                return (WrapCode::NoWrap, None);
            }
        }
        if !(on(p1) && on(p2)) {
            let (toward, _) = normalize_or_zero(&(-(p1 + p2)));
            let (o1, o2);
            (r1, o1) = if u1a.dot(&toward).value() > u1b.dot(&toward).value() { (r1a, r1b) } else { (r1b, r1a) };
            (r2, o2) = if u2a.dot(&toward).value() > u2b.dot(&toward).value() { (r2a, r2b) } else { (r2b, r2a) };
            let pull = (r1 - p1) + (r2 - p2);
            if pull[axis].value() * f64::from(s) < 0.0 {
                (r1, r2) = (o1, o2);
            }
            let pull = (r1 - p1) + (r2 - p2);
            far_side = (r1 + r2).dot(&pull).value() < 0.0;
        }
    }
    let cos = unit(&r1).dot(&unit(&r2));
    let cos = if cos.value() > 1.0 { T::one() } else if cos.value() < -1.0 { -T::one() } else { cos };
    let mut angle = cos.acos();
    if far_side {
        angle = T::c(2.0 * std::f64::consts::PI) - angle;
    }
    (code, Some(WrapSolution { r1, r2, length: T::c(radius) * angle }))
}
