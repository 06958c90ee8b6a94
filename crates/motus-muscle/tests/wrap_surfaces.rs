//! Wrap surfaces. Cylinder against analytic geodesics: in a plane normal to the axis the path
//! is tangent line + arc + tangent line; with an axial offset the cylinder unrolls to a plane
//! where the geodesic is a straight line; also the no-contact, inside and quadrant cases.
//! Sphere against the great circle. Cylinder, sphere, ellipsoid and torus two-point paths
//! against OpenSim 4.6 (tools/oracle/opensim_wrap.py).
//!
//! OpenSim's construction (tangent points slid to the plane through both end points and the
//! wrap apex) is exact in the plane and slightly longer than the geodesic when the path
//! climbs along the axis; Motus reproduces it to agree with OpenSim models, and the test
//! bounds the excess.

use motus_muscle::cylinder::wrap_cylinder;
use motus_muscle::{Quadrant, WrapCode};
use nalgebra::Vector3;
use std::f64::consts::PI;

const R: f64 = 1.0;

/// Total path length with the tangent points.
type Wrapped = (f64, Vector3<f64>, Vector3<f64>);

fn total(p1: &Vector3<f64>, p2: &Vector3<f64>, quadrant: Quadrant, single: bool) -> (WrapCode, Option<Wrapped>) {
    let (code, s) = wrap_cylinder(R, 10.0, quadrant, p1, p2, single);
    (code, s.map(|s| ((s.r1 - p1).norm() + s.length + (p2 - s.r2).norm(), s.r1, s.r2)))
}

/// Tangent length, and angles of the two tangent points, from a point in the plane.
fn tangents(p: &Vector3<f64>) -> (f64, f64, f64) {
    let d = (p.x * p.x + p.y * p.y).sqrt();
    let theta = p.y.atan2(p.x);
    let half = (R / d).acos();
    ((d * d - R * R).sqrt(), theta - half, theta + half)
}

#[test]
fn planar_wrap_is_tangent_arc_tangent() {
    let p1 = Vector3::new(-2.0, 0.5, 0.0);
    let p2 = Vector3::new(2.0, 0.3, 0.0);
    let (t1, a1, _) = tangents(&p1);
    let (t2, _, b2) = tangents(&p2);
    let over_top = t1 + t2 + R * (a1 - b2);
    let (code, s) = total(&p1, &p2, Quadrant::All, true);
    assert_eq!(code, WrapCode::Mandatory);
    let (l, r1, r2) = s.unwrap();
    assert!((l - over_top).abs() < 1e-12, "{l} vs {over_top}");
    assert!((r1.xy().norm() - R).abs() < 1e-12 && (r2.xy().norm() - R).abs() < 1e-12);
    assert!(r1.y > 0.0 && r2.y > 0.0, "the short way, over the top");
}

#[test]
fn quadrant_forces_the_long_way_round() {
    let p1 = Vector3::new(-2.0, 0.5, 0.0);
    let p2 = Vector3::new(2.0, 0.3, 0.0);
    let (t1, _, a1) = tangents(&p1);
    let (t2, b2, _) = tangents(&p2);
    let under = t1 + t2 + R * (b2 + 2.0 * PI - a1);
    let (code, s) = total(&p1, &p2, Quadrant::Half { axis: 1, sign: -1 }, true);
    assert_eq!(code, WrapCode::Wrapped);
    let (l, r1, r2) = s.unwrap();
    assert!((l - under).abs() < 1e-12, "{l} vs {under}");
    assert!(r1.y < 0.0 && r2.y < 0.0, "the path is pushed to the -y side");
    let (code, s) = total(&p1, &p2, Quadrant::Half { axis: 1, sign: 1 }, true);
    assert_eq!(code, WrapCode::Mandatory);
    assert!(s.unwrap().1.y > 0.0);
}

#[test]
fn misses_and_inside_points_do_not_wrap() {
    let above = (Vector3::new(-2.0, 1.5, 0.0), Vector3::new(2.0, 1.2, 0.0));
    assert_eq!(total(&above.0, &above.1, Quadrant::All, true).0, WrapCode::NoWrap);
    assert_eq!(total(&above.0, &above.1, Quadrant::Half { axis: 1, sign: 1 }, true).0, WrapCode::NoWrap);
    let inside = Vector3::new(0.5, 0.0, 0.0);
    assert_eq!(total(&inside, &above.1, Quadrant::All, true).0, WrapCode::InsideRadius);
    let beyond_ends = (Vector3::new(-2.0, 0.5, 6.0), Vector3::new(2.0, 0.3, 6.5));
    assert_eq!(total(&beyond_ends.0, &beyond_ends.1, Quadrant::Half { axis: 1, sign: 1 }, true).0, WrapCode::NoWrap);
}

#[test]
fn helical_wrap_unrolls_to_a_straight_line() {
    for dz in [0.3, 1.0, 2.5] {
        let p1 = Vector3::new(-2.0, 0.5, 0.0);
        let p2 = Vector3::new(2.0, 0.3, dz);
        let (t1, a1, _) = tangents(&p1);
        let (t2, _, b2) = tangents(&p2);
        let unrolled = (t1 + t2 + R * (a1 - b2)).hypot(dz);
        let (_, single) = total(&p1, &p2, Quadrant::All, true);
        let (_, refined) = total(&p1, &p2, Quadrant::All, false);
        let (single, refined) = (single.unwrap().0, refined.unwrap().0);
        eprintln!("dz {dz}: geodesic {unrolled:.9}, single-wrap {:.3e} m longer, refined {:.3e} m", single - unrolled, refined - unrolled);
        assert!(single >= unrolled - 1e-12, "no path is shorter than the geodesic");
        assert!(refined >= unrolled - 1e-12 && refined <= single + 1e-12, "refinement shortens the path");
        assert!(single - unrolled < 1e-2 * unrolled, "single {single} vs {unrolled}");
    }
}

fn quadrant_of(name: &serde_json::Value) -> Quadrant {
    match name.as_str().unwrap() {
        "all" => Quadrant::All,
        q => Quadrant::Half { axis: if q.ends_with('x') { 0 } else { 1 }, sign: if q.starts_with('-') { -1 } else { 1 } },
    }
}

/// The straight-line length when the segment does not wrap.
fn wrapped_or_straight(p1: &Vector3<f64>, p2: &Vector3<f64>, quadrant: Quadrant, single: bool) -> f64 {
    match total(p1, p2, quadrant, single) {
        (WrapCode::Wrapped | WrapCode::Mandatory, Some((l, ..))) => l,
        _ => (p2 - p1).norm(),
    }
}

#[test]
fn two_point_paths_match_opensim() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/opensim_wrap.json");
    let golden: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let v = |x: &serde_json::Value| Vector3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap());
    let mut worst = 0.0f64;
    let mut wrapped = 0;
    for case in golden["cases"].as_array().unwrap() {
        let (p1, p2) = (v(&case["p1"]), v(&case["p2"]));
        let quadrant = quadrant_of(&case["quadrant"]);
        let refine = case["refine"].as_bool().unwrap();
        let l = wrapped_or_straight(&p1, &p2, quadrant, !refine);
        let g = case["length"].as_f64().unwrap();
        wrapped += ((g - (p2 - p1).norm()).abs() > 1e-9) as usize;
        worst = worst.max((l - g).abs());
    }
    eprintln!("{} cases ({wrapped} wrapped): worst difference {worst:.2e} m", golden["cases"].as_array().unwrap().len());
    assert!(wrapped > 50);
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn sphere_wrap_is_a_great_circle_and_matches_opensim() {
    use motus_muscle::sphere::wrap_sphere;
    let p1: Vector3<f64> = Vector3::new(-2.0, 0.4, 0.3);
    let p2: Vector3<f64> = Vector3::new(1.5, 0.2, -0.4);
    let (code, s) = wrap_sphere(R, Quadrant::All, &p1, &p2);
    assert_eq!(code, WrapCode::Wrapped);
    let s = s.unwrap();
    let (d1, d2) = (p1.norm(), p2.norm());
    let great_circle = (p1.angle(&p2) - (R / d1).acos() - (R / d2).acos()) * R;
    assert!((s.length - great_circle).abs() < 1e-12, "{} vs {great_circle}", s.length);
    assert!(((s.r1 - p1).norm() - (d1 * d1 - R * R).sqrt()).abs() < 1e-12);
    assert!((s.r1.norm() - R).abs() < 1e-12 && (s.r2.norm() - R).abs() < 1e-12);
    assert!(s.r1.dot(&p1.cross(&p2)).abs() < 1e-12, "the path stays in the plane of the centre and both points");
    let miss = Vector3::new(-2.0, 3.0, 0.0);
    assert_eq!(wrap_sphere(R, Quadrant::All, &p1, &miss).0, WrapCode::NoWrap);
    assert_eq!(wrap_sphere(R, Quadrant::All, &Vector3::new(0.5, 0.0, 0.0), &p2).0, WrapCode::InsideRadius);

    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/opensim_wrap.json");
    let golden: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let v = |x: &serde_json::Value| Vector3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap());
    let (mut same, mut long_way, mut worst) = (0, 0, 0.0f64);
    for case in golden["sphere_cases"].as_array().unwrap() {
        let (p1, p2) = (v(&case["p1"]), v(&case["p2"]));
        let quadrant = quadrant_of(&case["quadrant"]);
        let g = case["length"].as_f64().unwrap();
        let (l, arc) = match wrap_sphere(R, quadrant, &p1, &p2) {
            (WrapCode::Wrapped | WrapCode::Mandatory, Some(s)) => ((s.r1 - p1).norm() + s.length + (p2 - s.r2).norm(), s.length),
            _ => ((p2 - p1).norm(), 0.0),
        };
        if (l - g).abs() < 1e-9 {
            same += 1;
            worst = worst.max((l - g).abs());
        } else {
            assert!((l - 2.0 * arc - g).abs() < 1e-9 && arc > PI * R, "only the long way round differs (OpenSim's negative arc): {l} vs {g}");
            long_way += 1;
        }
    }
    eprintln!("sphere: {same} cases equal to OpenSim within {worst:.1e} m, {long_way} long-way cases differ by OpenSim's sign of the arc");
    assert!(same > 100);
}

#[test]
fn ellipsoid_two_point_paths_match_opensim() {
    use motus_muscle::ellipsoid::wrap_ellipsoid;
    use motus_muscle::WrapMethod;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/opensim_wrap.json");
    let golden: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let v = |x: &serde_json::Value| Vector3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap());
    let r = v(&golden["ellipsoid_radii"]);
    let (mut worst, mut wrapped, mut n) = (0.0f64, 0, 0);
    for case in golden["ellipsoid_cases"].as_array().unwrap() {
        let (p1, p2) = (v(&case["p1"]), v(&case["p2"]));
        let method = match case["method"].as_str().unwrap() {
            "hybrid" => WrapMethod::Hybrid,
            "axial" => WrapMethod::Axial,
            _ => WrapMethod::Midpoint,
        };
        let l = match wrap_ellipsoid([r.x, r.y, r.z], quadrant_of(&case["quadrant"]), method, &p1, &p2) {
            (WrapCode::Wrapped | WrapCode::Mandatory, Some(s)) => (s.r1 - p1).norm() + s.length + (p2 - s.r2).norm(),
            _ => (p2 - p1).norm(),
        };
        let g = case["length"].as_f64().unwrap();
        wrapped += ((g - (p2 - p1).norm()).abs() > 1e-12) as usize;
        n += 1;
        if (l - g).abs() > 1e-9 {
            eprintln!("ELL {} {} {l} {g} straight {}", case["quadrant"], case["method"], (p2 - p1).norm());
        }
        worst = worst.max((l - g).abs());
    }
    eprintln!("ellipsoid: {n} cases ({wrapped} wrapped), worst difference {worst:.2e} m");
    assert!(wrapped > 50 && worst < 1e-9, "{worst}");
}

#[test]
fn torus_two_point_paths_match_opensim_to_its_solver_tolerance() {
    use motus_muscle::torus::wrap_torus;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/opensim_wrap.json");
    let golden: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let v = |x: &serde_json::Value| Vector3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap());
    let radii = &golden["torus_radii"];
    let (inner, outer) = (radii[0].as_f64().unwrap(), radii[1].as_f64().unwrap());
    let (mut worst, mut wrapped, mut n) = (0.0f64, 0, 0);
    for case in golden["torus_cases"].as_array().unwrap() {
        let (p1, p2) = (v(&case["p1"]), v(&case["p2"]));
        let l = match wrap_torus(inner, outer, quadrant_of(&case["quadrant"]), &p1, &p2, true) {
            (WrapCode::Wrapped | WrapCode::Mandatory, Some(s)) => (s.r1 - p1).norm() + s.length + (p2 - s.r2).norm(),
            _ => (p2 - p1).norm(),
        };
        let g = case["length"].as_f64().unwrap();
        wrapped += ((g - (p2 - p1).norm()).abs() > 1e-12) as usize;
        n += 1;
        worst = worst.max((l - g).abs() / g);
    }
    eprintln!("torus: {n} cases ({wrapped} wrapped), worst relative difference {worst:.2e}");
    assert!(wrapped > 20 && worst < 1e-4, "{worst}");
}

#[test]
fn ellipsoid_with_equal_radii_follows_the_great_circle() {
    use motus_muscle::ellipsoid::wrap_ellipsoid;
    use motus_muscle::sphere::wrap_sphere;
    use motus_muscle::WrapMethod;
    let r = 0.03;
    let cases = [
        (Vector3::new(-0.06, 0.012, 0.009), Vector3::new(0.045, 0.006, -0.012)),
        (Vector3::new(-0.05, -0.02, 0.01), Vector3::new(0.04, 0.03, 0.0)),
    ];
    for (p1, p2) in cases {
        let (_, s) = wrap_sphere(r, Quadrant::All, &p1, &p2);
        let s = s.unwrap();
        for method in [WrapMethod::Hybrid, WrapMethod::Midpoint] {
            let (code, e) = wrap_ellipsoid([r, r, r], Quadrant::All, method, &p1, &p2);
            assert_eq!(code, WrapCode::Mandatory);
            let e = e.unwrap();
            let (ls, le) = ((s.r1 - p1).norm() + s.length + (p2 - s.r2).norm(), (e.r1 - p1).norm() + e.length + (p2 - e.r2).norm());
            // the ellipsoid's surface path is a polyline with 1 mm chords: its shortfall is
            // about L Δφ²/24 with Δφ = 1 mm / r
            let chord_error = s.length * (0.001 / r).powi(2) / 24.0;
            assert!((ls - le).abs() < 2.0 * chord_error + 1e-7, "{method:?}: sphere {ls} vs ellipsoid {le} (chord error {chord_error:.1e})");
            assert!((e.r1 - s.r1).norm() < 1e-5 && (e.r2 - s.r2).norm() < 1e-5, "{method:?}: same tangent points");
        }
    }
}
