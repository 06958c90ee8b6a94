//! Markers at exactly (0, 0, 0), how many capture systems write a lost marker, are taken as
//! missing: inverse kinematics solves those frames as if the marker were not seen, and the
//! COMPAMM point stage says which markers and how many frames.

use motus_analysis::tools::ik_tool::{solve_trial, tasks, BadFrames};
use motus_core::{Cancel, Silent};
use motus_io::table::{read_table, Table};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `trial` with marker `name` set to `value` in rows `rows`.
fn with_marker(trial: &Table, name: &str, rows: std::ops::Range<usize>, value: f64) -> Table {
    let mut t = trial.clone();
    let n = t.ncols();
    for a in ["x", "y", "z"] {
        let c = t.column(&format!("{name}.{a}")).expect("marker column");
        for r in rows.clone() {
            t.data[r * n + c] = value;
        }
    }
    t
}

#[test]
fn ik_takes_a_marker_at_the_origin_as_missing() {
    let data = root().join("tests/data/opensim");
    let system = motus_io::load_system(root().join("tests/models/opensim/gait10dof18musc_subject01.osim").to_str().expect("path")).expect("model").system;
    let setup = motus_io::setup::read_ik_setup(&data.join("gait10dof_Setup_IK.xml")).expect("setup");
    let trial = read_table(&data.join("gait10dof_walk.trc")).expect("trial");
    let marker = "R.Heel";
    let solve = |t: &Table| {
        let (m, c, _) = tasks(&system, &setup, t, &data).expect("tasks");
        solve_trial(&system, m, c, t, [0.4, 0.8], BadFrames::Fail, &data, &mut Silent, &Cancel::new()).expect("ik").motion
    };
    let zeroed = solve(&with_marker(&trial, marker, 40..56, 0.0));
    let missing = solve(&with_marker(&trial, marker, 40..56, f64::NAN));
    let seen = solve(&trial);
    assert_eq!(zeroed.data, missing.data, "a zero marker is a missing marker");
    assert_ne!(zeroed.data, seen.data, "the marker mattered in those frames");
}

#[test]
fn compamm_says_which_markers_were_at_the_origin() {
    let tmp = tempfile::tempdir().expect("temp");
    let data = root().join("tests/data/opensim");
    let trial = read_table(&data.join("subject01_walk1.trc")).expect("trial");
    let points = tmp.path().join("walk.trc");
    motus_io::table::write_table(&with_marker(&trial, "R.Toe.Lat", 30..46, 0.0), &points).expect("write");
    let options = motus_analysis::compamm::CompammOptions {
        script: root().join("examples/compamm/gait2354_markers.rhai"),
        points,
        cutoff_hz: 6.0,
        order: 3,
        output: tmp.path().join("out"),
        step: None,
        mass: 72.6,
        gravity: nalgebra::Vector3::new(0.0, -9.81, 0.0),
        grf: None,
        apply_grf: vec![],
        external_loads: None,
        static_trial: None,
        rename: vec![],
        contact_threshold_n: 20.0,
        time_range: None,
    };
    let outcome = motus_analysis::compamm::Analysis::new(options).expect("options").run(&mut Silent, &Cancel::new()).expect("run");
    let summary = outcome.summary.join("\n");
    assert!(summary.contains("taken as missing: R.Toe.Lat (16 frames)"), "{summary}");
}
