//! Muscle geometry allocates nothing once its workspace has seen a pose: lengths, speeds and
//! moment arms of every Rajagopal2016 muscle (80, with cylinder wrapping) under a counting
//! global allocator.
#![allow(unsafe_code)]

use motus_muscle::MomentArms;
use std::path::PathBuf;
#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::count;

#[test]
fn muscle_geometry_does_not_allocate_after_warm_up() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/opensim/Rajagopal2016.osim");
    let system = motus_io::osim::read_file(&path).unwrap().system;
    let model = &system.model;
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/opensim_rajagopal2016.json")).unwrap(),
    )
    .unwrap();
    let poses: Vec<Vec<f64>> = golden["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let mut q = model.default_q();
            for (c, x) in p["q"].as_object().unwrap() {
                q[model.q_index(c).unwrap()] = x.as_f64().unwrap();
            }
            q
        })
        .collect();
    let v = vec![0.5; model.nv];
    let mut ws = MomentArms::new(&system);
    let mut out = vec![0.0; system.muscles.len()];
    let mut arms = nalgebra::DMatrix::zeros(system.muscles.len(), model.nv);
    for q in &poses {
        ws.lengths(&system, q, &mut out).unwrap();
        ws.moment_arms(&system, q, &mut arms).unwrap();
    }
    for q in &poses {
        assert_eq!(count(|| ws.lengths(&system, q, &mut out).unwrap()), 0, "lengths");
        assert_eq!(count(|| ws.speeds(&system, q, &v, &mut out).unwrap()), 0, "speeds");
        assert_eq!(count(|| ws.moment_arms(&system, q, &mut arms).unwrap()), 0, "moment arms");
        assert_eq!(count(|| ws.tension_moment_arms(&system, q, &mut arms).unwrap()), 0, "tension moment arms");
    }
}
