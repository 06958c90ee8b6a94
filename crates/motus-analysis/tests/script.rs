//! The model script: a corpus of valid scripts with their expected derived points and vectors
//! (closed forms), invalid ones with their located errors, and the sandbox limits.

use motus_analysis::script::{identifier, member_length, ModelScript};
use nalgebra::Vector3;

fn primary() -> Vec<(String, Vector3<f64>)> {
    vec![
        ("LowerNeckP".into(), Vector3::new(0.0, 0.0, 1.5)),
        ("LHipP".into(), Vector3::new(0.1, 0.0, 1.0)),
        ("RHipP".into(), Vector3::new(-0.1, 0.0, 1.0)),
        ("LKneeP".into(), Vector3::new(0.1, 0.05, 0.55)),
        ("LAnkleP".into(), Vector3::new(0.1, 0.0, 0.1)),
        ("R.ASIS".into(), Vector3::new(-0.12, 0.1, 1.05)),
    ]
}

fn get(list: &[(String, Vector3<f64>)], name: &str) -> Vector3<f64> {
    list.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name}")).1
}

#[test]
fn valid_scripts_compute_their_points_and_vectors() {
    let s = ModelScript::compile(
        r#"
        // the COMPAMM paper's examples
        point("CentreTrunkP", (-LowerNeckP + LHipP/2.0 + RHipP/2.0)*0.75 + LowerNeckP);
        vector("LKneeV", unit((LHipP - LKneeP) ^ (LAnkleP - LKneeP)));
        let mid = (LHipP + RHipP) / 2.0;
        point("MidHipP", mid);
        let total = 0.0;
        for k in 0..3 { total += k; }
        if norm(mid - LowerNeckP) > 0.4 && dot(LKneeP - LHipP, LAnkleP - LKneeP) > 0.0 {
            point("BelowP", mid - vec3(0.0, 0.0, total));
        }
        point("Asis", R_ASIS);
        element("LThigh", "LHipP", "LKneeP");
        "#,
    )
    .unwrap();
    let e = s.evaluate(&primary()).unwrap();
    let p = primary();
    let trunk = (-get(&p, "LowerNeckP") + get(&p, "LHipP") / 2.0 + get(&p, "RHipP") / 2.0) * 0.75 + get(&p, "LowerNeckP");
    assert!((get(&e.points, "CentreTrunkP") - trunk).norm() < 1e-15);
    let knee = (get(&p, "LHipP") - get(&p, "LKneeP")).cross(&(get(&p, "LAnkleP") - get(&p, "LKneeP"))).normalize();
    assert!((get(&e.vectors, "LKneeV") - knee).norm() < 1e-15);
    assert!((get(&e.points, "BelowP") - Vector3::new(0.0, 0.0, -2.0)).norm() < 1e-15, "loops and conditions");
    assert_eq!(get(&e.points, "Asis"), get(&p, "R.ASIS"));
    assert_eq!(identifier("R.Thigh.Upper"), "R_Thigh_Upper");
    assert_eq!(e.elements, [("LThigh".to_string(), "LHipP".to_string(), "LKneeP".to_string())]);
    let mut occluded = primary();
    occluded[1].1 = Vector3::repeat(f64::NAN);
    let e = s.evaluate(&occluded).unwrap();
    assert!(get(&e.points, "CentreTrunkP").x.is_nan(), "occluded points propagate as NaN");
}

#[test]
fn invalid_scripts_name_their_line_and_column() {
    let cases = [
        ("point(\"A\", LHipP);\nlet x = ;\n", 2, "Unexpected"),
        ("point(\"A\", LHipP);\npoint(\"B\", NOPE);\n", 2, "NOPE"),
        ("\n\npoint(\"A\", LHipP + 1.0);\n", 3, "+"),
        ("point(\"A\", LHipP);\npoint(\"A\", RHipP);\n", 2, "defined twice"),
        ("\nelement(\"thigh\", \"LHipP\", \"Nowhere\");\n", 2, "no point 'Nowhere'"),
        ("element(\"thigh\", \"LHipP\", \"LKneP\");\n", 1, "no point 'LKneP'; did you mean 'LKneeP'"),
        ("point(\"A\", LHipP);\npoint(\"B\", LKneP);\n", 2, "no variable or marker 'LKneP'; did you mean 'LKneeP'"),
        ("fn mid(a, b) {\n  let m = (a + b) / 2.0;\n  unit(m - m)\n}\n\nvector(\"V\", mid(LHipP, RHipP));\n", 3, "in function 'mid' (called at line 6): unit(): the vector has zero length"),
        ("let shift = vec3(0.0, 0.0, 0.1);\nfn up(p) {\n  p + shift\n}\npoint(\"U\", up(LHipP));\n", 3, "'shift' is a variable of the script's top level, which functions do not see"),
        ("\nfloating(\"A\");\nfloating(\"B\");", 3, "only one element"),
        ("import \"fs\" as fs;\n", 1, ""),
        ("let f = open(\"/etc/passwd\");\n", 1, "open"),
        ("let a = LHipP;\n\nvector(\"V\", unit((LHipP - LKneeP) ^ (LHipP - LKneeP) * 2.0));\n", 3, "zero length"),
    ];
    for (src, line, needle) in cases {
        let err = ModelScript::compile(src).and_then(|s| s.evaluate(&primary()).map(|_| ())).unwrap_err();
        assert_eq!(err.line, line, "{src:?}: {err}");
        assert!(err.message.contains(needle), "{src:?}: {err}");
    }
}

#[test]
fn endless_loops_and_unbounded_allocation_are_stopped() {
    let err = ModelScript::compile("while true { }\n").unwrap().evaluate(&primary()).unwrap_err();
    assert!(err.message.contains("100 000 operations"), "{err}");
    let err = ModelScript::compile("let a = [];\nloop { a.push(1.0); }\n").unwrap().evaluate(&primary()).unwrap_err();
    assert!(err.line == 2, "{err}");
    let err = ModelScript::compile("let s = \"x\";\nloop { s += s; }\n").unwrap().evaluate(&primary()).unwrap_err();
    assert!(err.line == 2, "{err}");
    let err = ModelScript::compile("fn f(n) { f(n + 1) }\nf(0);\n").unwrap().evaluate(&primary()).unwrap_err();
    assert!(err.message.contains("more than 32 deep"), "{err}");
    assert!(err.line >= 1, "{err}");
}

/// Functions see the markers and `BODY_MASS`; integers act as scalars next to vectors.
#[test]
fn functions_see_the_markers_and_integers_scale_vectors() {
    let script = ModelScript::compile("fn below_hips(depth) {\n  (LHipP + RHipP) / 2 - vec3(0.0, 0.0, depth * BODY_MASS / 80)\n}\npoint(\"Low\", below_hips(0.5));\npoint(\"Twice\", 2 * LHipP);\npoint(\"Half\", LHipP * 1 / 2);\n").unwrap();
    let e = script.evaluate_with(&primary(), &[("BODY_MASS", 80.0)]).unwrap();
    let p = primary();
    assert_eq!(get(&e.points, "Low"), (get(&p, "LHipP") + get(&p, "RHipP")) / 2.0 - Vector3::new(0.0, 0.0, 0.5));
    assert_eq!(get(&e.points, "Twice"), 2.0 * get(&p, "LHipP"));
    assert_eq!(get(&e.points, "Half"), get(&p, "LHipP") / 2.0);
}

#[test]
fn member_lengths_report_the_raw_error() {
    let raw = [0.40, 0.41, 0.39, f64::NAN, 0.40];
    let m = member_length("thigh", &raw);
    assert_eq!(m.frames, 4);
    assert!((m.length - 0.4).abs() < 1e-12);
    let rms = (2.0 * 2.5f64.powi(2) / 4.0).sqrt();
    assert!((m.rms_percent - rms).abs() < 1e-9 && (m.max_percent - 2.5).abs() < 1e-9);
}

#[test]
fn degrees_of_freedom_from_three_points() {
    let s = ModelScript::compile(
        r#"
        dof("right", angle(vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0)));
        dof("plus", signed_angle(vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 0.0), vec3(1.0, 1.0, 0.0), vec3(0.0, 0.0, 1.0)));
        dof("minus", signed_angle(vec3(1.0, 0.0, 0.0), vec3(0.0, 0.0, 0.0), vec3(1.0, 1.0, 0.0), vec3(0.0, 0.0, -1.0)));
        dof("straight", angle(LHipP, LKneeP, LKneeP + (LKneeP - LHipP)));
        "#,
    )
    .unwrap();
    let e = s.evaluate(&primary()).unwrap();
    let a: Vec<f64> = e.angles.iter().map(|(_, x)| *x).collect();
    let q = std::f64::consts::FRAC_PI_4;
    assert!((a[0] - 2.0 * q).abs() < 1e-15 && (a[1] - q).abs() < 1e-15 && (a[2] + q).abs() < 1e-15 && (a[3] - 4.0 * q).abs() < 1e-7, "{a:?}");
    let err = ModelScript::compile("dof(\"k\", 1.0);\ndof(\"k\", 2.0);\n").unwrap().evaluate(&primary()).unwrap_err();
    assert!(err.message.contains("defined twice"));
}

#[test]
fn mechanism_declarations_are_collected_and_checked() {
    let script = ModelScript::compile(
        "element(\"Arm\", [\"A\", \"B\"], [\"AxisV\"]);\nbody(\"Arm\", 0.05 * BODY_MASS, (LHipP + LKneeP) / 2.0, LHipP, LKneeP, 0.1, 0.3);\nfloating(\"Arm\");\nrevolute(\"Elbow\", \"Arm\", \"Forearm\", \"B\", \"AxisV\");\ncardan(\"Wrist\", \"Forearm\", \"Hand\", \"C\", \"U\", \"V\");\n",
    )
    .unwrap();
    let e = script.evaluate_with(&primary(), &[("BODY_MASS", 80.0)]).unwrap();
    let m = &e.mechanism;
    assert_eq!(m.bodies, vec![("Arm".to_string(), vec!["A".to_string(), "B".to_string()], vec!["AxisV".to_string()])]);
    assert!((m.masses[0].mass - 4.0).abs() < 1e-12);
    assert_eq!(m.base.as_deref(), Some("Arm"));
    assert_eq!(m.joints[0].4, vec!["AxisV".to_string()]);
    assert_eq!(m.joints[1].4.len(), 2);
    for (source, expected) in [
        ("element(\"Arm\", [\"A\", 3], []);", "lists of names"),
        ("floating(\"A\");\nfloating(\"B\");", "only one element"),
        ("element(\"Arm\", [\"A\"], []);\nelement(\"Arm\", [\"B\"], []);", "defined twice"),
    ] {
        let err = ModelScript::compile(source).unwrap().evaluate(&primary()).unwrap_err();
        assert!(err.message.contains(expected), "{source}: {}", err.message);
    }
}

#[test]
fn mean_length_and_local_coordinates_condition_a_frame() {
    let script = ModelScript::compile("let a = MeanLength(\"LHipP\", \"RHipP\");\nlocal_point(\"Pelvis\", \"LHipP\", a / 2.0, 0.0, 0.0);\nlocal_vector(\"Pelvis\", \"V\", 0.0, 0.0, 1.0);\n").unwrap();
    // Before the trajectories are known, the average is NaN.
    let first = script.evaluate(&primary()).unwrap();
    assert!(first.mechanism.locals[0].3.x.is_nan());
    let mut t = std::collections::HashMap::new();
    t.insert("LHipP".to_string(), vec![Vector3::new(0.1, 0.0, 1.0), Vector3::new(0.2, 0.0, 1.0), Vector3::repeat(f64::NAN)]);
    t.insert("RHipP".to_string(), vec![Vector3::new(-0.1, 0.0, 1.0), Vector3::new(-0.2, 0.0, 1.0), Vector3::zeros()]);
    script.set_trajectories(t);
    let e = script.evaluate(&primary()).unwrap();
    let (element, name, vector, x) = &e.mechanism.locals[0];
    assert_eq!((element.as_str(), name.as_str(), *vector), ("Pelvis", "LHipP", false));
    assert!((x.x - 0.15).abs() < 1e-15, "mean of 0.2 and 0.4 over the seen frames, halved: {}", x.x);
    assert!(e.mechanism.locals[1].2);
}

/// Static calibration: a point expressed in a marker triad on the static pose is rebuilt, in
/// a pose moved rigidly, where the rigid motion takes it (its own markers absent there).
#[test]
fn calibrated_points_follow_their_triad() {
    use motus_analysis::script::calibration::Mode;
    let script = ModelScript::compile("point(\"KneeJC\", calibrate(\"KneeJC\", (Knee_Lat + Knee_Med) / 2, A, B, C));\n").unwrap();
    let still = [("A", [0.1, 0.9, 0.05]), ("B", [0.12, 0.7, 0.1]), ("C", [0.05, 0.75, 0.02]), ("Knee.Lat", [0.15, 0.5, 0.05]), ("Knee.Med", [0.05, 0.5, 0.04])];
    let frame = |pose: &dyn Fn(Vector3<f64>) -> Vector3<f64>, with_knee: bool| -> Vec<(String, Vector3<f64>)> {
        still.iter().filter(|(n, _)| with_knee || !n.starts_with("Knee")).map(|(n, p)| (n.to_string(), pose(Vector3::from(*p)))).collect()
    };
    script.set_calibration_mode(Mode::Static);
    script.evaluate(&frame(&|p| p, true)).unwrap();
    script.set_calibration_mode(Mode::Dynamic);
    script.set_absent(vec!["Knee.Lat".into(), "Knee.Med".into()]);
    let rotation = nalgebra::Rotation3::from_euler_angles(0.4, -0.7, 1.1);
    let moved = |p: Vector3<f64>| rotation * p + Vector3::new(0.3, -0.2, 1.0);
    let e = script.evaluate(&frame(&moved, false)).unwrap();
    let expected = moved(Vector3::new(0.10, 0.5, 0.045));
    assert!((get(&e.points, "KneeJC") - expected).norm() < 1e-12, "{:?}", get(&e.points, "KneeJC") - expected);
    let mut occluded = frame(&moved, false);
    occluded[1].1 = Vector3::repeat(f64::NAN);
    assert!(get(&script.evaluate(&occluded).unwrap().points, "KneeJC").x.is_nan(), "a triad marker missing: the point is missing");
    let fresh = ModelScript::compile("point(\"K\", calibrate(\"K\", A, A, B, C));\n").unwrap();
    let err = fresh.evaluate(&frame(&|p| p, false)).unwrap_err();
    assert!(err.line == 1 && err.message.contains("calibrate('K'): the static trial did not calibrate this point"), "{err}");
    fresh.set_calibration_mode(Mode::Static);
    let err = fresh.evaluate(&[("A".into(), Vector3::zeros()), ("B".into(), Vector3::x()), ("C".into(), 2.0 * Vector3::x())]).unwrap_err();
    assert!(err.message.contains("collinear"), "{err}");
}

/// `de_leva` declares a body from de Leva (1996): mass fraction, centre of mass and radii of
/// the table row; the male segments' masses sum to the body (100 %), the three trunk parts to
/// the trunk; unknown segments and sexes are refused with the list.
#[test]
fn de_leva_bodies_come_from_the_table() {
    use motus_analysis::anthropometry::{de_leva, Sex};
    for sex in [Sex::Male, Sex::Female] {
        let m = |s: &str| de_leva(s, sex).unwrap().mass;
        let total = m("head") + m("trunk") + 2.0 * (m("upper_arm") + m("forearm") + m("hand") + m("thigh") + m("shank") + m("foot"));
        assert!((total - 1.0).abs() < 2e-4, "{sex:?}: {total}");
        assert!((m("upper_trunk") + m("middle_trunk") + m("lower_trunk") - m("trunk")).abs() < 1e-12, "{sex:?}");
    }
    let script = ModelScript::compile("de_leva(\"RThigh\", \"thigh\", \"male\", LHipP, LKneeP);\n").unwrap();
    let e = script.evaluate_with(&primary(), &[("BODY_MASS", 80.0)]).unwrap();
    let body = &e.mechanism.masses[0];
    let (hip, knee) = (get(&primary(), "LHipP"), get(&primary(), "LKneeP"));
    assert!((body.mass - 0.1416 * 80.0).abs() < 1e-12);
    assert!((body.com - (hip + (knee - hip) * 0.4095)).norm() < 1e-15);
    assert!((body.k_long - 0.149).abs() < 1e-15 && (body.k_transverse - 0.329).abs() < 1e-15);
    for (source, expected) in [("de_leva(\"X\", \"tigh\", \"male\", LHipP, LKneeP);", "no segment 'tigh'; its segments (origin-other endpoint): head (VERT-CERV)"), ("de_leva(\"X\", \"thigh\", \"man\", LHipP, LKneeP);", "\"male\" or \"female\"")] {
        let err = ModelScript::compile(source).unwrap().evaluate_with(&primary(), &[("BODY_MASS", 80.0)]).unwrap_err();
        assert!(err.line == 1 && err.message.contains(expected), "{err}");
    }
}
