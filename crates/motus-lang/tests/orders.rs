//! Orders and queries: parsing, fuzzy defuzzification against the triangle centroid, planning
//! against the model's ranges, answers, and located errors with suggestions.

use motus_core::models::{arm2, arm5, human40};
use motus_lang::{parse, plan, BodyTable, Clause, Fuzzy, Movement, Order};

#[test]
fn fuzzy_terms_defuzzify_to_their_centroids() {
    let a = Fuzzy::amplitude();
    for (name, t) in &a.terms {
        let [x, y, z] = t.triangle;
        assert!((a.defuzzify(&[name]) - (x + y + z) / 3.0).abs() < 1e-3, "{name}");
    }
    assert!((a.defuzzify(&[]) - a.defuzzify(&["moderately"])).abs() < 1e-12, "the default term");
    let s = Fuzzy::speed();
    assert!(s.defuzzify(&["slowly"]) < s.defuzzify(&["normally"]) && s.defuzzify(&["normally"]) < s.defuzzify(&["rapidly"]));
    let both = s.defuzzify(&["slowly", "rapidly"]);
    assert!(both > s.defuzzify(&["slowly"]) && both < s.defuzzify(&["rapidly"]), "combined terms fall between");
}

#[test]
fn orders_of_the_paper_parse_into_steps() {
    let s = parse("abduct the arm rapidly, and flex the elbow").unwrap();
    assert_eq!(s.steps.len(), 1);
    assert_eq!(s.steps[0].len(), 2);
    match &s.steps[0][0] {
        Clause::Order(Order::Articular { movement, part, speed, .. }) => {
            assert_eq!((*movement, part.as_str(), speed.as_slice()), (Movement::Abduction, "arm", &["rapidly"][..]));
        }
        other => panic!("{other:?}"),
    }
    let mut s = parse("Flex the left knee slightly, then extend it... ").unwrap();
    assert_eq!(s.resolve_pronouns(None, "").unwrap(), Some(("knee".into(), Some('l'))), "'it' is the limb named before");
    match &s.steps[1][0] {
        Clause::Order(Order::Articular { movement: Movement::Extension, part, side: Some('l'), .. }) => assert_eq!(part, "knee"),
        other => panic!("{other:?}"),
    }
    let mut s = parse("lower it").unwrap();
    assert!(s.resolve_pronouns(None, "lower it").unwrap_err().message.contains("no limb was named"));
    let s = parse("flexion of the right elbow to 90 degrees, then move the wrist to the position 0.3 -0.2 0.4").unwrap();
    assert_eq!(s.steps.len(), 2);
    match &s.steps[0][0] {
        Clause::Order(Order::Articular { angle: Some(motus_lang::parser::Amount::To(a)), side: Some('r'), .. }) => assert!((a - 90f64.to_radians()).abs() < 1e-12),
        other => panic!("{other:?}"),
    }
    assert!(matches!(&s.steps[1][0], Clause::Order(Order::Cartesian { target, .. }) if *target == [0.3, -0.2, 0.4]));
    assert!(matches!(parse("is the elbow flexed?").unwrap().steps[0][0], Clause::Query(_)));
    assert!(matches!(parse("what is the elbow angle?").unwrap().steps[0][0], Clause::Query(_)));
    assert!(matches!(parse("rotate the arm internally slightly").unwrap().steps[0][0], Clause::Order(Order::Articular { movement: Movement::InternalRotation, .. })));
}

#[test]
fn errors_point_at_the_word_and_suggest() {
    let e = parse("abduct the arm rapidly, and flx the elbow").unwrap_err();
    assert!(e.message.contains("'flx'") && e.message.contains("did you mean 'flex'"), "{e}");
    assert_eq!(e.caret.trim_start().len(), 3);
    assert_eq!(e.caret.find('^'), Some("abduct the arm rapidly, and ".len()));
    let e = parse("flex the elbw").unwrap_err();
    assert!(e.message.contains("did you mean 'elbow'"), "{e}");
    let e = parse("flex the elbow $").unwrap_err();
    assert!(e.message.contains("unexpected character"), "{e}");
    assert!(parse("").is_err());
}

#[test]
fn plans_use_ranges_fuzzy_amplitude_and_speed() {
    let m = arm2();
    let table = BodyTable::builtin("arm2").unwrap();
    let q = vec![0.0, 0.0];
    let text = "flex the elbow completely rapidly, and raise the arm slightly";
    let p = plan(&m, &table, &parse(text).unwrap(), &q, text).unwrap();
    let step = &p.steps[0];
    let elbow = step.joints.iter().find(|j| j.name == "elbow_flexion").unwrap();
    let limit = m.coordinates().find(|c| c.name == "elbow_flexion").unwrap().range[1];
    let fraction = Fuzzy::amplitude().defuzzify(&["completely"]);
    assert!((elbow.to - fraction * limit).abs() < 1e-12);
    let peak = (30.0 + 270.0 * Fuzzy::speed().defuzzify(&["rapidly"])).to_radians();
    assert!((elbow.duration - 1.875 * elbow.to / peak).abs() < 1e-12, "minimum-jerk peak speed");
    let shoulder = step.joints.iter().find(|j| j.name == "shoulder_flexion").unwrap();
    assert!(shoulder.to > 0.0 && shoulder.to < 0.4 * m.coordinates().find(|c| c.name == "shoulder_flexion").unwrap().range[1]);
    assert!((step.duration - elbow.duration.max(shoulder.duration)).abs() < 1e-12);
    let text = "extend the elbow";
    let p = plan(&m, &table, &parse(text).unwrap(), &[0.0, 1.0], text).unwrap();
    assert!(p.steps[0].joints[0].to < 1.0 && p.steps[0].joints[0].to >= 0.0, "extension moves toward the lower limit");
    let text = "abduct the arm";
    let e = plan(&m, &table, &parse(text).unwrap(), &q, text).unwrap_err();
    assert!(e.message.contains("no abduction of the arm"), "{e}");
}

#[test]
fn queries_answer_from_the_state_and_sides_select_coordinates() {
    let m = arm5();
    let table = BodyTable::builtin("arm5").unwrap();
    let mut q = m.default_q();
    q[m.q_index("elbow_flexion").unwrap()] = 90f64.to_radians();
    let text = "is the elbow flexed? what is the elbow angle?";
    let p = plan(&m, &table, &parse(text).unwrap(), &q, text).unwrap();
    assert!(p.steps[0].answers[0].starts_with("yes") && p.steps[0].answers[0].contains("90.0°"), "{:?}", p.steps[0].answers);
    assert!(p.steps[0].answers[1].contains("elbow_flexion 90.0°"));
    let text = "is the arm abducted?";
    let p = plan(&m, &table, &parse(text).unwrap(), &m.default_q(), text).unwrap();
    assert!(p.steps[0].answers[0].starts_with("no"));
    let h = human40();
    let t = BodyTable::builtin("human40").unwrap();
    let text = "flex the left knee slightly";
    let p = plan(&h, &t, &parse(text).unwrap(), &h.default_q(), text).unwrap();
    assert_eq!(p.steps[0].joints[0].name, "knee_flexion_l");
}

#[test]
fn opensim_gait_models_get_tables_from_their_coordinates() {
    for (file, knee_sign) in [("gait2354_subject01.osim", -1.0), ("Rajagopal2016.osim", 1.0)] {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/models/opensim/").to_string() + file;
        let m = osim_model(&path);
        let t = BodyTable::for_model(&m).unwrap();
        assert_eq!(t.lookup("knee", Some('l'), Movement::Flexion), Some(("knee_angle_l".into(), knee_sign)), "{file}");
        assert_eq!(t.lookup("hip", None, Movement::Abduction), Some(("hip_adduction_r".into(), -1.0)), "{file}");
        let text = "flex the right knee moderately";
        let p = plan(&m, &t, &parse(text).unwrap(), &m.default_q(), text).unwrap();
        assert!(p.steps[0].joints[0].to * knee_sign > 0.5, "{file}: the knee flexes toward its flexion limit");
    }
}

fn osim_model(path: &str) -> motus_core::Model {
    motus_io::osim::read_file(std::path::Path::new(path)).unwrap().system.model
}

#[test]
fn vocabulary_files_add_words_and_tune_the_fuzzy_sets() {
    let m = arm2();
    let mut t = BodyTable::builtin("arm2").unwrap();
    t.extend_from_toml(
        r#"
        [vocabulary]
        [[vocabulary.joint]]
        parts = ["hand"]
        movement = "extension"
        coordinate = "elbow_flexion"
        sign = 1
        [vocabulary.fuzzy]
        amplitude = { slightly = [0.0, 0.05, 0.1] }
        angular_speed_deg_s = [10, 100]
        "#,
    )
    .unwrap();
    assert_eq!(t.lookup("hand", None, Movement::Flexion), Some(("elbow_flexion".into(), -1.0)), "'extension +1' is 'flexion −1'");
    let text = "flex the elbow slightly";
    let p = plan(&m, &t, &parse(text).unwrap(), &[0.0, 0.0], text).unwrap();
    let limit = m.coordinates().find(|c| c.name == "elbow_flexion").unwrap().range[1];
    assert!((p.steps[0].joints[0].to - 0.05 * limit).abs() < 1e-3 * limit, "the tuned term's centroid");
    let peak = (10.0 + 90.0 * Fuzzy::speed().defuzzify(&[])).to_radians();
    assert!((p.steps[0].joints[0].duration - (1.875 * p.steps[0].joints[0].to / peak).max(0.2)).abs() < 1e-12, "the tuned speed range");
    for bad in ["[[joint]]\nparts = [\"tail\"]\nmovement = \"flexion\"\ncoordinate = \"x\"\n", "[fuzzy]\namplitude = { slightly = [0.3, 0.1, 0.2] }\n", "[[joint]]\nparts = [\"arm\"]\nmovement = \"wiggle\"\ncoordinate = \"x\"\n"] {
        assert!(BodyTable::default().extend_from_toml(bad).is_err(), "{bad}");
    }
}

#[test]
fn cartesian_targets_in_a_named_frame() {
    let m = arm5();
    let t = BodyTable::builtin("arm5").unwrap();
    let mut q = m.default_q();
    q[m.q_index("shoulder_flexion").unwrap()] = 0.7;
    let text = "move the wrist to the position 0.1 0.0 -0.2 in the upper_arm frame rapidly";
    let p = plan(&m, &t, &parse(text).unwrap(), &q, text).unwrap();
    let mut d = motus_core::Data::new(&m);
    motus_core::forward_kinematics_position(&m, &mut d, &q);
    let expect = d.world_from_body[m.body_id("upper_arm").unwrap()].transform_point(&nalgebra::Vector3::new(0.1, 0.0, -0.2));
    let got = nalgebra::Vector3::from(p.steps[0].cartesian[0].target);
    assert!((got - expect).norm() < 1e-12, "{got:?} vs {expect:?}");
    let text = format!("move the wrist to the position {} {} {} in ground", expect.x, expect.y, expect.z);
    let p = plan(&m, &t, &parse(&text).unwrap(), &q, &text).unwrap();
    assert_eq!(p.steps[0].cartesian[0].target, [expect.x, expect.y, expect.z]);
    let text = "move the wrist to the position 0.1 0.0 -0.2 in ground";
    let e = plan(&m, &t, &parse(text).unwrap(), &q, text).unwrap_err();
    assert!(e.message.contains("out of reach") && e.message.contains("at most 0.55 m from the joint 'shoulder'"), "{e}");
    let text = "move the wrist to 0 0 0 in the tibia frame";
    assert!(plan(&m, &t, &parse(text).unwrap(), &q, text).unwrap_err().message.contains("no frame 'tibia'"));
}

/// A corpus of generated sentences (valid and invalid) with their expected plans or errors.
#[test]
fn corpus_of_sentences() {
    let m = arm5();
    let t = BodyTable::builtin("arm5").unwrap();
    let q = {
        let mut q = m.default_q();
        q[m.q_index("elbow_flexion").unwrap()] = 0.5;
        q[m.q_index("shoulder_flexion").unwrap()] = 0.3;
        q
    };
    let orders = [
        ("flex the elbow", "elbow_flexion", 1.0),
        ("extend the elbow", "elbow_flexion", -1.0),
        ("flexion of the elbow", "elbow_flexion", 1.0),
        ("bend the elbow", "elbow_flexion", 1.0),
        ("straighten the elbow", "elbow_flexion", -1.0),
        ("abduct the arm", "shoulder_adduction", -1.0),
        ("adduct the arm", "shoulder_adduction", 1.0),
        ("raise the arm", "shoulder_flexion", 1.0),
        ("lower the arm", "shoulder_flexion", -1.0),
        ("flex the shoulder", "shoulder_flexion", 1.0),
        ("rotate the arm internally", "shoulder_rotation", 1.0),
        ("rotate the arm externally", "shoulder_rotation", -1.0),
        ("pronate the forearm", "pronation", 1.0),
        ("supinate the forearm", "pronation", -1.0),
    ];
    let amplitudes = ["slightly", "moderately", "strongly", "completely"];
    let speeds = ["slowly", "normally", "rapidly"];
    let mut checked = 0;
    for (order, coordinate, sign) in orders {
        let mut last_amp = 0.0;
        for a in amplitudes {
            let text = format!("{order} {a}");
            let p = plan(&m, &t, &parse(&text).unwrap(), &q, &text).unwrap();
            let j = &p.steps[0].joints[0];
            assert_eq!(j.name, coordinate, "{text}");
            let moved = (j.to - j.from) * sign;
            assert!(moved >= 0.0, "{text}: moves in its direction");
            assert!(moved >= last_amp - 1e-12, "{text}: larger qualifiers move farther");
            last_amp = moved;
            checked += 1;
        }
        let mut last_duration = f64::INFINITY;
        for s in speeds {
            let text = format!("{order} strongly {s}");
            let p = plan(&m, &t, &parse(&text).unwrap(), &q, &text).unwrap();
            let d = p.steps[0].duration;
            assert!(d < last_duration || d == 0.2, "{text}: faster words give shorter motions");
            last_duration = d;
            checked += 1;
        }
    }
    let errors = [
        ("flx the elbow", "did you mean 'flex'"),
        ("flex the elbw", "did you mean 'elbow'"),
        ("abdct the arm", "did you mean 'abduct'"),
        ("flex the elbow rapidy", "did you mean 'rapidly'"),
        ("flex the elbow slighty", "did you mean 'slightly'"),
        ("pronate the knee", "no pronation of the knee"),
        ("flex the tail", "unknown word 'tail'"),
        ("flex the", "expected a body part"),
        ("flex the elbow to", "expected a number"),
        ("flex the elbow to ninety degrees", "expected a number"),
        ("move the wrist to 1 2", "expected a number"),
        ("move the wrist 1 2 3", "expected a direction"),
        ("is the elbow", "expected a state"),
        ("flex the elbow, and extend the elbow", "contradictory"),
        ("flex and extend the elbow", "not expected here"),
        ("flex the elbow # now", "unexpected character"),
        ("", "empty order"),
        ("   ", "empty order"),
        ("rotate the arm sideways", "internally"),
        ("move the knee to 0 0 0", "no point for the knee"),
    ];
    for (text, needle) in errors {
        let err = parse(text).and_then(|s| plan(&m, &t, &s, &q, text)).unwrap_err();
        assert!(err.message.contains(needle), "{text:?}: {}", err.message);
        checked += 1;
    }
    let long = "flex the elbow, and ".repeat(300);
    assert!(parse(&long).unwrap_err().message.contains("at most 4096"));
    let binary = String::from_utf8_lossy(&[0xff, 0x00, 0x13, 0x80, b'f', 0xfe]).into_owned();
    assert!(parse(&binary).is_err());
    checked += 2;
    assert!(checked >= 100, "{checked} sentences");
}
