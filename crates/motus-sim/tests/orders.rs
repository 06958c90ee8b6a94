//! Orders run on the models `motus say` offers, checked against the model's geometry.

use motus_core::{forward_kinematics_position, Data};
use motus_sim::{Cancel, Session, Silent};

/// The world position of a marker at the session's current state.
fn marker(session: &Session, name: &str) -> nalgebra::Vector3<f64> {
    let m = &session.model;
    let mut d = Data::new(m);
    forward_kinematics_position(m, &mut d, &session.q);
    let mk = m.markers.iter().find(|k| k.name == name).expect("marker");
    mk.body.map_or(mk.offset, |b| d.world_from_body[b].transform_point(&mk.offset))
}

/// The README's first order: the right elbow goes laterally (away from the midline, −y on
/// the built-in models whose y points left), not across the body.
#[test]
fn abducting_the_arm_moves_the_elbow_away_from_the_midline() {
    for model in ["builtin:arm5", "builtin:human40"] {
        let mut s = Session::new(model, None).expect("session");
        let elbow = if model.ends_with("human40") { "wrist_r" } else { "elbow" };
        let before = marker(&s, elbow);
        let reply = s.say("abduct the arm rapidly, and flex the elbow", &mut Silent, &Cancel::new()).expect("order");
        assert!(reply.stopped.is_none());
        let after = marker(&s, elbow);
        assert!(after.y < before.y - 0.05, "{model}: lateral, y from {:.3} to {:.3} m", before.y, after.y);
    }
}

#[test]
fn the_human_takes_orders_and_answers_with_its_base_held() {
    let mut s = Session::new("builtin:human40", None).expect("session");
    assert!(s.notes.iter().any(|n| n.contains("held")), "{:?}", s.notes);
    let reply = s.say("flex both knees to 45 degrees slowly, then is the left knee flexed? where is the right hand?", &mut Silent, &Cancel::new()).expect("order");
    assert!(reply.stopped.is_none());
    let db = s.database();
    for knee in ["knee_flexion_l", "knee_flexion_r"] {
        let last = *db.channel(knee).expect("channel").values.last().expect("value");
        assert!((last - 45.0).abs() < 0.05, "{knee}: {last}");
    }
    assert!(reply.answers.iter().any(|a| a.starts_with("yes, the knee is")), "{:?}", reply.answers);
    assert!(reply.answers.iter().any(|a| a.contains("marker wrist_r") && a.contains(" m in the lab frame")), "{:?}", reply.answers);
}

#[test]
fn explicit_angles_are_of_the_movement_said() {
    let cases = [
        ("builtin:arm5", "adduct the arm to 20 degrees", "shoulder_adduction", 20.0),
        ("builtin:arm5", "abduct the arm to 30 degrees", "shoulder_adduction", -30.0),
        ("builtin:arm5", "supinate the forearm to 30 degrees", "pronation", -30.0),
        ("builtin:arm5", "flex the elbow to 60 degrees, then flex it by 30 degrees", "elbow_flexion", 90.0),
    ];
    for (model, order, coordinate, want) in cases {
        let mut s = Session::new(model, None).expect("session");
        s.say(order, &mut Silent, &Cancel::new()).expect("order");
        let last = *s.database().channel(coordinate).expect("channel").values.last().expect("value");
        assert!((last - want).abs() < 0.05, "{order}: {coordinate} {last}");
    }
    let gait = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/models/opensim/gait2354_simbody.osim");
    let mut s = Session::new(gait, None).expect("session");
    s.say("flex the knee to 60 degrees", &mut Silent, &Cancel::new()).expect("order");
    let knee = *s.database().channel("knee_angle_r").expect("channel").values.last().expect("value");
    assert!((knee + 60.0).abs() < 0.05, "Gait2354's knee flexes toward negative knee_angle_r: {knee}");
}

#[test]
fn undo_and_reset_restore_the_state() {
    let mut s = Session::new("builtin:arm2", None).expect("session");
    s.say("flex the elbow to 90 degrees", &mut Silent, &Cancel::new()).expect("order");
    let after_first = s.record.time.len();
    s.say("raise the arm to 45 degrees", &mut Silent, &Cancel::new()).expect("order");
    let text = s.undo().expect("undo");
    assert!(text.contains("raise the arm"), "{text}");
    assert_eq!(s.record.time.len(), after_first);
    assert!((s.q[1].to_degrees() - 90.0).abs() < 0.05 && s.q[0].abs() < 1e-3);
    s.reset();
    assert!(s.record.time.is_empty() && s.q.iter().all(|x| *x == 0.0));
    assert!(s.undo().is_err(), "nothing to undo after reset");
}
