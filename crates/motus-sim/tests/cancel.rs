//! The cancel contract: a run cancelled at control instant k stops within one control
//! period, keeps the instants up to k exactly as an uncancelled run computes them, and
//! writes only whole files.

use motus_sim::{Cancel, Experiment, Progress, Silent};
use std::path::{Path, PathBuf};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/experiments").join(name)
}

/// Cancels when instant `at` has been recorded.
struct CancelAt {
    at: u64,
    cancel: Cancel,
}

impl Progress for CancelAt {
    fn stage(&mut self, _: &str, _: u64, _: &str) {}
    fn advance(&mut self, done: u64) {
        if done == self.at {
            self.cancel.cancel();
        }
    }
}

#[test]
fn a_cancelled_run_keeps_the_instants_before_and_writes_whole_files() {
    for (name, at) in [("reach_computed_torque.toml", 400u64), ("shoulder11_abduction.toml", 250), ("arm26_reach_muscle_driven.toml", 120)] {
        let tmp = tempfile::tempdir().expect("temp dir");
        let mut experiment = Experiment::from_file(&example(name)).expect("experiment");
        experiment.spec.output = tmp.path().join("out");
        let full = experiment.run(&mut Silent, &Cancel::new()).expect("full run");
        let cancel = Cancel::new();
        let cut = experiment.run(&mut CancelAt { at, cancel: cancel.clone() }, &cancel).expect("cancelled run");
        let period = 1.0 / experiment.spec.control_rate;
        match &cut.stopped {
            Some(motus_core::SimulationError::Cancelled { time }) => assert!((time - (at - 1) as f64 * period).abs() < 1e-12, "{name}: {time}"),
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!(cut.database.len() as u64, at, "{name}: stopped within one control period");
        for (a, b) in cut.database.channels.iter().zip(&full.database.channels) {
            assert_eq!(a.name, b.name);
            assert_eq!(a.values[..], b.values[..at as usize], "{name}: {} up to the cancel", a.name);
        }
        let written = cut.write().expect("write");
        let states = motus_io::table::read_table(&tmp.path().join("out/states.sto")).expect("whole states.sto");
        assert_eq!(states.nrows() as u64, at);
        let mut names: Vec<String> = std::fs::read_dir(tmp.path().join("out")).expect("out").map(|e| e.expect("entry").file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        let mut expected: Vec<String> = written.iter().map(|p| p.file_name().expect("name").to_string_lossy().into_owned()).collect();
        expected.sort();
        assert_eq!(names, expected, "{name}: no temporary or half-written file left");
        let summary = std::fs::read_to_string(tmp.path().join("out/summary.txt")).expect("summary");
        assert!(summary.contains("cancelled at t ="), "{summary}");
    }
}

#[test]
fn a_cancelled_order_keeps_the_motion_before() {
    let mut session = motus_sim::Session::new("builtin:arm2", None).expect("session");
    let cancel = Cancel::new();
    let reply = session.say("flex the elbow to 90 degrees", &mut CancelAt { at: 200, cancel: cancel.clone() }, &cancel).expect("reply");
    assert!(reply.stopped.as_deref().is_some_and(|s| s.contains("cancelled")), "{reply:?}");
    assert_eq!(session.record.time.len(), 200);
    assert!(session.state_text().contains("elbow_flexion"));
    cancel.reset();
    let reply = session.say("flex the elbow to 90 degrees", &mut Silent, &cancel).expect("reply");
    assert!(reply.stopped.is_none());
    let elbow = session.database().channel("elbow_flexion").expect("channel").values.last().copied().expect("value");
    assert!((elbow - 90.0).abs() < 0.05, "the next order starts from where the cancelled one stopped and reaches 90°: {elbow}");
}

#[test]
fn a_cancelled_muscle_control_stops_at_its_window_and_writes_nothing() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let setup = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/opensim/arm26_Setup_CMC.xml");
    let overrides = motus_analysis::tools::CmcOverrides { results: Some(tmp.path().join("out")), ..Default::default() };
    let cancel = Cancel::new();
    let started = std::time::Instant::now();
    let e = motus_analysis::tools::cmc_tool(&setup, &overrides, &mut CancelAt { at: 10, cancel: cancel.clone() }, &cancel).expect_err("cancelled");
    assert!(format!("{e:#}").contains("cancelled at t = 0.13"), "stops at the end of window 10: {e:#}");
    assert!(started.elapsed().as_secs_f64() < 5.0);
    assert!(!tmp.path().join("out").exists(), "nothing written");
}
