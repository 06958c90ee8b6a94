//! Sweeps: the same results whatever the number of threads, failed runs recorded without
//! stopping the others, resumption after an interruption, the SQLite tables, and the design
//! errors named.

use motus_sim::sweep::Sweep;
use motus_sim::{Cancel, Progress, Silent};
use std::path::{Path, PathBuf};

fn example_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").canonicalize().expect("examples")
}

/// A sweep file in `dir` over the reach experiment, with `body` as its design.
fn sweep_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let text = format!("base = \"{}\"\noutput = \"{}\"\n{body}", example_dir().join("experiments/reach_computed_torque.toml").display(), dir.join(name).display());
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write");
    path
}

const GRID: &str = "[design]\nkind = \"grid\"\n[[parameter]]\nname = \"controller.omega\"\nvalues = [4, 8, 12]\n[[parameter]]\nname = \"initial.q.elbow_flexion\"\nvalues = [0, 40]\n[[metric]]\nname = \"elbow_final_deg\"\nchannel = \"elbow_flexion\"\nstatistic = \"final\"\n[[metric]]\nname = \"peak\"\nchannel = \"elbow_flexion_moment\"\nstatistic = \"max\"\n";

#[test]
fn results_do_not_depend_on_the_threads() {
    let tmp = tempfile::tempdir().expect("temp");
    let one = Sweep::from_file(&sweep_file(tmp.path(), "one", GRID)).expect("sweep").run(1, &mut Silent, &Cancel::new()).expect("run");
    let two = Sweep::from_file(&sweep_file(tmp.path(), "two", GRID)).expect("sweep").run(2, &mut Silent, &Cancel::new()).expect("run");
    assert_eq!(one.runs.len(), 6);
    assert_eq!(one.runs, two.runs, "bit-identical records");
    assert_eq!(std::fs::read(tmp.path().join("one/runs.csv")).expect("csv"), std::fs::read(tmp.path().join("two/runs.csv")).expect("csv"));
    assert!(one.runs.iter().all(|r| r.status == "done" && (r.metrics[0] - 80.0).abs() < 0.2), "{:?}", one.runs);
    for k in 0..6 {
        assert!(tmp.path().join(format!("one/run_{k:04}/states.sto")).exists());
    }
    let conn = rusqlite::Connection::open(tmp.path().join("one/sweep.sqlite")).expect("sqlite");
    let count: i64 = conn.query_row("SELECT COUNT(*) FROM metrics WHERE name = 'elbow_final_deg'", [], |r| r.get(0)).expect("query");
    let omega: f64 = conn.query_row("SELECT value FROM parameters WHERE run = 5 AND name = 'controller.omega'", [], |r| r.get(0)).expect("query");
    assert_eq!((count, omega), (6, 12.0));
    let report = motus_sim::report::build_report(&tmp.path().join("one")).expect("sweep report");
    assert!(report.contains("<section id=\"runs\">") && report.contains("elbow_final_deg against controller.omega") && report.contains("6 of 6 runs recorded, 0 failed"), "the sweep report");
}

#[test]
fn a_failed_run_is_recorded_and_the_others_go_on() {
    let tmp = tempfile::tempdir().expect("temp");
    let body = "[design]\nkind = \"grid\"\n[[parameter]]\nname = \"duration\"\nvalues = [0.5, -1, 0.8]\n[[metric]]\nname = \"elbow\"\nchannel = \"elbow_flexion\"\nstatistic = \"final\"\n";
    let out = Sweep::from_file(&sweep_file(tmp.path(), "fail", body)).expect("sweep").run(2, &mut Silent, &Cancel::new()).expect("run");
    let status: Vec<&str> = out.runs.iter().map(|r| r.status.as_str()).collect();
    assert_eq!(status, ["done", "failed", "done"]);
    assert!(out.runs[1].error.as_deref().expect("error").contains("must be positive"), "{:?}", out.runs[1]);
    let csv = std::fs::read_to_string(tmp.path().join("fail/runs.csv")).expect("csv");
    assert!(csv.lines().nth(2).expect("row").contains("failed") && csv.contains("must be positive"), "{csv}");
}

/// Cancels once `after` runs are done.
struct StopAfter {
    after: u64,
    cancel: Cancel,
}

impl Progress for StopAfter {
    fn stage(&mut self, _: &str, _: u64, _: &str) {}
    fn advance(&mut self, done: u64) {
        if done >= self.after {
            self.cancel.cancel();
        }
    }
}

#[test]
fn an_interrupted_sweep_resumes_where_it_stopped() {
    let tmp = tempfile::tempdir().expect("temp");
    let path = sweep_file(tmp.path(), "resume", GRID);
    let sweep = Sweep::from_file(&path).expect("sweep");
    let cancel = Cancel::new();
    let first = sweep.run(1, &mut StopAfter { after: 2, cancel: cancel.clone() }, &cancel).expect("run");
    assert_eq!((first.computed, first.runs.len()), (2, 2), "stopped after two runs");
    let second = sweep.run(1, &mut Silent, &Cancel::new()).expect("run");
    assert_eq!((second.resumed, second.computed, second.runs.len()), (2, 4, 6));
    let fresh = Sweep::from_file(&sweep_file(tmp.path(), "fresh", GRID)).expect("sweep").run(2, &mut Silent, &Cancel::new()).expect("run");
    assert_eq!(second.runs, fresh.runs, "a resumed sweep ends as an uninterrupted one");
    let third = sweep.run(2, &mut Silent, &Cancel::new()).expect("run");
    assert_eq!((third.resumed, third.computed), (6, 0));
}

#[test]
fn bad_designs_are_named() {
    let tmp = tempfile::tempdir().expect("temp");
    let cases = [
        ("typo", "[design]\nkind = \"grid\"\n[[parameter]]\nname = \"controller.omgea\"\nvalues = [1]\n", "controller.omgea"),
        ("table", "[design]\nkind = \"grid\"\n[[parameter]]\nname = \"control.omega\"\nvalues = [1]\n", "no table 'control'"),
        ("text", "[design]\nkind = \"grid\"\n[[parameter]]\nname = \"model\"\nvalues = [1]\n", "not a number"),
        ("empty", "[design]\nkind = \"random\"\nruns = 0\nseed = 1\n[[parameter]]\nname = \"duration\"\nrange = [1, 2]\n", "no runs"),
        ("novalues", "[design]\nkind = \"grid\"\n[[parameter]]\nname = \"duration\"\n", "needs values"),
        ("norange", "[design]\nkind = \"random\"\nruns = 3\nseed = 1\n[[parameter]]\nname = \"duration\"\n", "range = [low, high]"),
        ("statistic", "[design]\nkind = \"grid\"\n[[parameter]]\nname = \"duration\"\nvalues = [1]\n[[metric]]\nname = \"x\"\nchannel = \"elbow_flexion\"\nstatistic = \"median\"\n", "median"),
    ];
    for (name, body, needle) in cases {
        let e = Sweep::from_file(&sweep_file(tmp.path(), name, body)).expect_err(name);
        assert!(format!("{e:#}").contains(needle), "{name}: {e:#}");
        assert!(!tmp.path().join(name).exists(), "{name}: nothing written");
    }
    let random = "[design]\nkind = \"random\"\nruns = 5\nseed = 7\n[[parameter]]\nname = \"controller.omega\"\nrange = [4, 16]\n";
    let a = Sweep::from_file(&sweep_file(tmp.path(), "ra", random)).expect("sweep").design().expect("design");
    let b = Sweep::from_file(&sweep_file(tmp.path(), "rb", random)).expect("sweep").design().expect("design");
    assert_eq!(a, b, "a seeded design is reproducible");
    assert!(a.iter().all(|r| (4.0..=16.0).contains(&r[0])) && a.len() == 5);
}

#[test]
fn a_pipeline_can_be_swept() {
    let tmp = tempfile::tempdir().expect("temp");
    let base = example_dir().join("pipelines/gait10dof_walk.toml");
    let text = format!(
        "base = \"{}\"\noutput = \"{}\"\n[design]\nkind = \"grid\"\n[[parameter]]\nname = \"id.lowpass_hz\"\nvalues = [4, 6]\n[[metric]]\nname = \"knee_peak\"\nchannel = \"inverse_dynamics.sto:knee_angle_r_moment\"\nstatistic = \"max\"\n",
        base.display(),
        tmp.path().join("p").display()
    );
    std::fs::write(tmp.path().join("p.toml"), text).expect("write");
    let out = Sweep::from_file(&tmp.path().join("p.toml")).expect("sweep").run(2, &mut Silent, &Cancel::new()).expect("run");
    assert!(out.runs.iter().all(|r| r.status == "done"), "{:?}", out.runs);
    let mut p = motus_analysis::pipeline::Pipeline::from_file(&base).expect("pipeline");
    p.spec.results = tmp.path().join("direct");
    let direct = p.run(&mut Silent, &Cancel::new()).expect("run");
    let t = direct.table("inverse_dynamics.sto").expect("table");
    let peak = t.column_values(t.column("knee_angle_r_moment").expect("column")).into_iter().fold(f64::MIN, f64::max);
    assert_eq!(out.runs[1].metrics[0], peak, "the 6 Hz run is the pipeline as written");
    assert_ne!(out.runs[0].metrics[0], peak, "the 4 Hz run filters differently");
}
