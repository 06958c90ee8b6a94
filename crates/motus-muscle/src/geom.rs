//! Small vector helpers generic over the scalar, for wrap geometry.

use motus_core::Real;
use nalgebra::Vector3;

/// Euclidean norm.
pub fn norm<T: Real>(v: &Vector3<T>) -> T {
    v.dot(v).sqrt()
}

/// `v / |v|`, or zero when `|v|` is below machine epsilon; also returns `|v|`.
pub fn normalize_or_zero<T: Real>(v: &Vector3<T>) -> (Vector3<T>, T) {
    let n = norm(v);
    if n.value() >= f64::EPSILON {
        (v / n, n)
    } else {
        (Vector3::zeros(), n)
    }
}

/// Squared distance between two points.
pub fn distance_sq<T: Real>(a: &Vector3<T>, b: &Vector3<T>) -> T {
    let d = a - b;
    d.dot(&d)
}

/// The point of the line through `line_point` along `direction` closest to `p`.
pub fn closest_on_line<T: Real>(p: &Vector3<T>, line_point: &Vector3<T>, direction: &Vector3<T>) -> Vector3<T> {
    let (u, _) = normalize_or_zero(direction);
    line_point + u * (p - line_point).dot(&u)
}

/// Closest points of two lines `p1 + s (p2 − p1)` and `p3 + t (p4 − p3)`: returns
/// `(on_first, s, on_second, t)`, or `None` when the lines are parallel.
pub fn intersect_lines<T: Real>(
    p1: &Vector3<T>,
    p2: &Vector3<T>,
    p3: &Vector3<T>,
    p4: &Vector3<T>,
) -> Option<(Vector3<T>, T, Vector3<T>, T)> {
    let (u1, m1) = normalize_or_zero(&(p2 - p1));
    let (u2, m2) = normalize_or_zero(&(p4 - p3));
    let n = u1.cross(&u2);
    let denom = n.dot(&n);
    if denom.value().abs() <= 2e-13 {
        return None;
    }
    let d = p3 - p1;
    let t = d.cross(&u1).dot(&n) / denom;
    let s = d.cross(&u2).dot(&n) / denom;
    Some((p1 + u1 * s, s / m1, p3 + u2 * t, t / m2))
}

/// Where the segment `a`–`b` crosses the plane `n·x + d = 0`, if it does (with a 1e-5
/// tolerance on the segment parameter).
pub fn intersect_segment_plane<T: Real>(a: &Vector3<T>, b: &Vector3<T>, n: &Vector3<T>, d: T) -> Option<Vector3<T>> {
    const EPS: f64 = 1e-5;
    let v = b - a;
    let dot = v.dot(n);
    if dot.value().abs() < EPS {
        return None;
    }
    let t = (-d - n.dot(a)) / dot;
    if t.value() < -EPS || t.value() > 1.0 + EPS {
        return None;
    }
    Some(a + v * t)
}

/// `+1` for non-negative values, `−1` otherwise.
pub fn sign<T: Real>(x: T) -> i8 {
    if x.value() >= 0.0 {
        1
    } else {
        -1
    }
}

/// Of the tangent-point pairs `(r1[i], r2[j])`, the one whose unit radii `u1[i]`, `u2[j]` are
/// most aligned (the short way round), ties resolved in the order (a, a), (a, b), (b, a), (b, b).
pub fn most_aligned_pair<T: Real>(r1: [Vector3<T>; 2], r2: [Vector3<T>; 2], u1: [Vector3<T>; 2], u2: [Vector3<T>; 2]) -> (Vector3<T>, Vector3<T>) {
    let d = [u1[0].dot(&u2[0]).value(), u1[0].dot(&u2[1]).value(), u1[1].dot(&u2[0]).value(), u1[1].dot(&u2[1]).value()];
    if d[0] > d[1] && d[0] > d[2] && d[0] > d[3] {
        (r1[0], r2[0])
    } else if d[1] > d[2] && d[1] > d[3] {
        (r1[0], r2[1])
    } else if d[2] > d[3] {
        (r1[1], r2[0])
    } else {
        (r1[1], r2[1])
    }
}
