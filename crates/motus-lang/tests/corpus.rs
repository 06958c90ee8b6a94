//! A corpus of orders on every model `motus say` offers (the built-in arm2, arm5, shoulder11
//! and human40, and OpenSim's Arm26, Gait2354, Gait10dof18musc and Rajagopal2016), each with
//! its expected plan or its expected message.
//!
//! The generated part says every movement of every body-table row both ways ("flex the left
//! knee to 40 degrees", "extend it by 10 degrees", one beyond the range): the expected target
//! is the anatomical meaning — N degrees of that movement from neutral, on the coordinate and
//! with the sign of the row, which `anatomy.rs` checks against each model's geometry.

use motus_core::{CoordinateKind, Model};
use motus_lang::vocabulary::{BodyTable, Movement};
use motus_lang::{parse, plan};
use std::path::Path;

fn models() -> Vec<Model> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/opensim");
    let mut out: Vec<Model> = ["arm2", "arm5", "shoulder11", "human40"]
        .iter()
        .map(|n| {
            let m = motus_io::load_model(&format!("builtin:{n}")).expect("builtin");
            m.with_fixed_base().unwrap_or(m)
        })
        .collect();
    for f in ["arm26.osim", "gait2354_simbody.osim", "gait10dof18musc_subject01.osim", "Rajagopal2016.osim"] {
        out.push(motus_io::load_model(root.join(f).to_str().expect("path")).expect("model"));
    }
    out
}

/// An imperative for a movement, and the words that follow the limb.
fn verb(m: Movement) -> (&'static str, &'static str) {
    use Movement::*;
    match m {
        Flexion => ("flex", ""),
        Extension => ("extend", ""),
        Abduction => ("abduct", ""),
        Adduction => ("adduct", ""),
        InternalRotation => ("rotate", " internally"),
        ExternalRotation => ("rotate", " externally"),
        Pronation => ("pronate", ""),
        Supination => ("supinate", ""),
        Elevation => ("raise", ""),
        Depression => ("lower", ""),
        Protraction => ("protract", ""),
        Retraction => ("retract", ""),
        Dorsiflexion => ("dorsiflex", ""),
        Plantarflexion => ("plantarflex", ""),
        Inversion => ("invert", ""),
        Eversion => ("evert", ""),
    }
}

/// Plans `text` from the default posture: the (coordinate, target) pairs, or the message.
fn planned(m: &Model, t: &BodyTable, text: &str) -> Result<Vec<(String, f64)>, String> {
    let sentence = parse(text).map_err(|e| e.message)?;
    let p = plan(m, t, &sentence, &m.default_q(), text).map_err(|e| e.message)?;
    Ok(p.steps.iter().flat_map(|s| s.joints.iter().map(|j| (j.name.clone(), j.to))).collect())
}

#[test]
fn every_movement_of_every_model_both_ways() {
    let mut checked = 0;
    let mut failures = vec![];
    for m in models() {
        let t = BodyTable::for_model(&m).expect("a body table");
        let q0 = m.default_q();
        for e in &t.entries {
            let c = m.coordinates().find(|c| c.name == e.coordinate).expect("coordinate");
            if c.kind != CoordinateKind::Rotational {
                continue;
            }
            let qi = m.q_index(&e.coordinate).expect("q index");
            let side = match e.side {
                Some('l') => "left ",
                Some(_) => "right ",
                None => "",
            };
            for movement in [e.movement, e.movement.opposite()] {
                let sign = if movement == e.movement { e.sign } else { -e.sign };
                // How far the range goes in this movement's direction from neutral (deg).
                let most = if sign > 0.0 { c.range[1] } else { -c.range[0] }.to_degrees();
                let (verb, after) = verb(movement);
                let limb = format!("the {side}{}", e.parts[0]);
                let mut expect = |text: String, want: Result<f64, &str>| {
                    checked += 1;
                    let got = planned(&m, &t, &text);
                    let ok = match (&got, want) {
                        (Ok(moves), Ok(target)) => moves.iter().any(|(n, to)| *n == e.coordinate && (to - target).abs() < 1e-9),
                        (Err(msg), Err(needle)) => msg.contains(needle),
                        _ => false,
                    };
                    if !ok {
                        failures.push(format!("{}: {text:?}: expected {want:?}, got {got:?}", m.name));
                    }
                };
                if most > 1.0 {
                    let n = (0.5 * most).round().max(1.0);
                    expect(format!("{verb} {limb}{after} to {n} degrees"), Ok(sign * n.to_radians()));
                    expect(format!("{verb} {limb}{after} by {n} degrees"), Ok(q0[qi] + sign * n.to_radians()));
                }
                expect(format!("{verb} {limb}{after} to {} degrees", (most + 10.0).round()), Err("is out of range"));
            }
        }
    }
    assert!(failures.is_empty(), "{} of {checked} orders:\n{}", failures.len(), failures.join("\n"));
    assert!(checked >= 400, "{checked} orders");
}

#[test]
fn hand_written_orders_and_their_messages() {
    let all = models();
    let by_name = |n: &str| all.iter().find(|m| m.name == n).expect("model");
    let (arm5, human) = (by_name("arm5"), by_name("human40"));
    let t5 = BodyTable::for_model(arm5).expect("table");
    let th = BodyTable::for_model(human).expect("table");
    let good: &[(&Model, &BodyTable, &str, &[(&str, f64)])] = &[
        (arm5, &t5, "abduct the arm to 30 degrees", &[("shoulder_adduction", -30.0)]),
        (arm5, &t5, "adduct the arm to 30 degrees", &[("shoulder_adduction", 30.0)]),
        (arm5, &t5, "extend the arm to 30 degrees", &[("shoulder_flexion", -30.0)]),
        (arm5, &t5, "supinate the forearm to 30 degrees", &[("pronation", -30.0)]),
        (arm5, &t5, "rotate the arm externally to 30 degrees", &[("shoulder_rotation", -30.0)]),
        (arm5, &t5, "flex the elbow by 30 degrees", &[("elbow_flexion", 30.0)]),
        (arm5, &t5, "flex the right elbow to 45°", &[("elbow_flexion", 45.0)]),
        (arm5, &t5, "flex the elbow to 1.5 rad", &[("elbow_flexion", 1.5f64.to_degrees())]),
        (arm5, &t5, "raise the arm to 90 degrees, then lower it by 30 degrees", &[("shoulder_flexion", 90.0), ("shoulder_flexion", 60.0)]),
        (arm5, &t5, "strongly and rapidly flex the elbow to 100 degrees", &[("elbow_flexion", 100.0)]),
        (human, &th, "flex both knees to 60 degrees", &[("knee_flexion_l", 60.0), ("knee_flexion_r", 60.0)]),
        (human, &th, "flex the left knee and the right knee to 30 degrees", &[("knee_flexion_l", 30.0), ("knee_flexion_r", 30.0)]),
        (human, &th, "flex the left knee to 20 degrees and the right elbow", &[("knee_flexion_l", 20.0), ("elbow_flexion_r", 20.0)]),
        (human, &th, "abduct both arms to 45 degrees", &[("shoulder_adduction_l", -45.0), ("shoulder_adduction_r", -45.0)]),
        (human, &th, "flex the trunk to 30 degrees", &[("lumbar_extension", -30.0)]),
        (human, &th, "dorsiflex the left ankle to 10 degrees", &[("ankle_dorsiflexion_l", 10.0)]),
        (human, &th, "invert the right foot to 10 degrees", &[("subtalar_inversion_r", 10.0)]),
    ];
    for (m, t, text, want) in good {
        let mut sentence = parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        sentence.resolve_pronouns(None, text).unwrap_or_else(|e| panic!("{text}: {e}"));
        let p = plan(m, t, &sentence, &m.default_q(), text).unwrap_or_else(|e| panic!("{text}: {e}"));
        let got: Vec<(String, f64)> = p.steps.iter().flat_map(|s| s.joints.iter().map(|j| (j.name.clone(), j.to.to_degrees()))).collect();
        assert_eq!(got.len(), want.len(), "{text}: {got:?}");
        for ((n, x), (wn, wx)) in got.iter().zip(want.iter()) {
            assert!(n == wn && (x - wx).abs() < 1e-9, "{text}: {got:?} against {want:?}");
        }
    }
    let bad: &[(&Model, &BodyTable, &str, &str)] = &[
        (arm5, &t5, "flex the left elbow", "no left elbow; it has the right one only"),
        (arm5, &t5, "flex the elbow to 200 degrees", "allows 0.0° to 150.0° of flexion"),
        (arm5, &t5, "extend the elbow to 10 degrees", "no extension at all"),
        (arm5, &t5, "abduct the elbow", "the elbow can do flexion/extension"),
        (arm5, &t5, "move the wrist to the position 3 3 3", "out of reach"),
        (arm5, &t5, "move the wrist to the position 3, 3, 3 m", "out of reach"),
        (arm5, &t5, "move the wrist 3 m forward", "out of reach"),
        (arm5, &t5, "move the wrist 10 cm sideways", "expected a direction"),
        (arm5, &t5, "stop", "unknown word 'stop'"),
        (arm5, &t5, "flex the elbw", "did you mean 'elbow'"),
        (arm5, &t5, "fléchir le coude", "only English"),
        (arm5, &t5, "beuge den Ellbogen", "only English"),
        (arm5, &t5, "flex the elbow to 90 degrees by 10 degrees", "one angle per movement"),
        (arm5, &t5, "flex the elbow to 1e300 degrees", "not an angle people move by"),
        (arm5, &t5, "where are both hands", "'both' goes with a movement"),
        (human, &th, "flex the knee to 150 degrees", "out of range"),
        (human, &th, "pronate the knee", "no pronation of the knee"),
    ];
    for (m, t, text, needle) in bad {
        let got = planned(m, t, text);
        assert!(got.as_ref().is_err_and(|e| e.contains(needle)), "{text}: expected '{needle}', got {got:?}");
        assert!(!got.as_ref().is_err_and(|e| e.contains("did you mean 'to'")), "{text}: no nonsense suggestion");
    }
}
