//! `motus ocp`: an optimal control problem solved from its file, its result files, and
//! bad input (a missing IPOPT library, an unknown coordinate, a TOML error, an infeasible
//! problem) answered with a located message and a non-zero exit.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("root")
}

fn motus(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_motus"));
    c.args(args).current_dir(root());
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("motus runs")
}

fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// The example with its model path made absolute and `edit` applied, in `dir`.
fn problem(dir: &Path, example: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join("examples/ocp").join(example)).expect("example");
    let text = text.replace("model = \"models/", &format!("model = \"{}/", root().join("examples/ocp/models").display()));
    let path = dir.join(example);
    std::fs::write(&path, edit(text)).expect("write");
    path
}

#[test]
fn the_sliding_mass_is_solved_and_its_files_written() {
    let tmp = tempfile::tempdir().expect("temp");
    let out = tmp.path().join("out");
    let o = motus(&["ocp", "examples/ocp/sliding_mass.toml", "-o", out.to_str().expect("path"), "--report"], &[]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("status: optimal solution found"), "{stdout}");
    let report = std::fs::read_to_string(out.join("report.html")).expect("report");
    for title in ["Optimal control by discrete mechanics", "<h2>Coordinates</h2>", "<h2>Controls (torques, forces, activations)</h2>"] {
        assert!(report.contains(title), "{title} missing from the report");
    }
    let series = report.split("<script type=\"application/json\" class=\"series\">").nth(2).and_then(|s| s.split("</script>").next()).expect("controls series");
    let series: serde_json::Value = serde_json::from_str(series).expect("json");
    assert_eq!(series["file"], "controls.sto");
    let plotted: Vec<f64> = series["series"]["x_force_N"].as_array().expect("column").iter().map(|v| v.as_f64().expect("number")).collect();
    let j: f64 = stdout.lines().find_map(|l| l.strip_prefix("objective: ")).expect("objective line").parse().expect("number");
    assert!((j - 48.0300187617).abs() < 1e-6, "J = {j}");
    assert!(stderr.contains("objective") && stderr.lines().count() >= 3, "IPOPT's iterations are shown: {stderr}");
    let states = motus_io::table::read_table(&out.join("states.sto")).expect("states");
    assert_eq!(states.nrows(), 41);
    assert_eq!(states.labels, ["x", "x_speed"]);
    let last = states.row(40);
    assert!((last[0] - 1.0).abs() < 1e-9 && last[1].abs() < 1e-9, "ends at 1 m at rest: {last:?}");
    let controls = motus_io::table::read_table(&out.join("controls.sto")).expect("controls");
    assert_eq!(controls.labels, ["x_force_N"]);
    assert_eq!(plotted.len(), controls.nrows());
    for (k, v) in plotted.iter().enumerate() {
        assert!((v - controls.row(k)[0]).abs() < 1e-6 * (1.0 + v.abs()), "the report plots the file's controls");
    }
    // the picture series: the block's centre starts at 0 m and ends at 1 m along x
    let frames = std::fs::read_to_string(out.join("frames.svg")).expect("frames");
    assert!(report.contains("Frames of the motion"), "the report shows the picture series");
    let data = frames.split("class=\"frames\">").nth(1).and_then(|s| s.split("</script>").next()).expect("frames data");
    let data: serde_json::Value = serde_json::from_str(data).expect("json");
    assert_eq!(data["axes"][0], "x");
    let first = data["frames"][0]["points"][0][0].as_f64().expect("x");
    let last = data["frames"].as_array().expect("frames").last().expect("a frame")["points"][0][0].as_f64().expect("x");
    assert!(first.abs() < 1e-9 && (last - 1.0).abs() < 1e-9, "block from {first} to {last}");
    let summary = std::fs::read_to_string(out.join("summary.txt")).expect("summary");
    assert!(summary.contains("re-simulation by the variational integrator: largest deviation"), "{summary}");
}

#[test]
fn a_missing_ipopt_library_is_named() {
    let tmp = tempfile::tempdir().expect("temp");
    let out = tmp.path().join("out");
    let o = motus(&["ocp", "examples/ocp/sliding_mass.toml", "-o", out.to_str().expect("path")], &[("MOTUS_IPOPT_LIBRARY", "/nonexistent/libipopt.so")]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr.contains("IPOPT library was not found") && stderr.contains("coinor-libipopt1v5") && stderr.contains("MOTUS_IPOPT_LIBRARY"), "{stderr}");
    assert!(!out.exists(), "nothing is written");
}

#[test]
fn bad_problems_get_located_messages() {
    let tmp = tempfile::tempdir().expect("temp");
    type Case<'a> = (&'a str, &'a dyn Fn(String) -> String, &'a [&'a str]);
    let cases: [Case; 7] = [
        ("sliding_mass.toml", &|t: String| t.replace("coordinate = \"x\"", "coordinate = \"elbow\""), &["controls[0].coordinate", "no coordinate 'elbow'", "coordinates: x"]),
        ("sliding_mass.toml", &|t: String| t.replace("intervals = 40", "intervals = forty"), &["sliding_mass.toml", "line"]),
        ("sliding_mass.toml", &|t: String| t.replace("duration = 1.0", "duration = -1.0"), &["phases[0].duration", "positive"]),
        ("block_on_platform.toml", &|t: String| t.replace("body = \"block\"", "body = \"brick\""), &["phases[0].contacts[0].body", "no body 'brick'"]),
        ("sliding_mass.toml", &|t: String| t + "\n[guess]\nfrom = \"file\"\npath = \"no_such_guess.sto\"\n", &["no_such_guess.sto", "cannot read"]),
        ("sliding_mass.toml", &|t: String| t + "\n[[phases]]\nintervals = 10\nduration = 1.0\ntransition = { velocities = { y = 0.0 } }\n", &["phases[1].transition.velocities.y", "no coordinate 'y'"]),
        ("sliding_mass.toml", &|t: String| t.replace("[[phases]]", "[[phases]]\ntransition = { velocities = { x = 0.0 } }"), &["phases[0].transition", "first phase"]),
    ];
    for (example, edit, expected) in cases {
        let path = problem(tmp.path(), example, edit);
        let o = motus(&["ocp", path.to_str().expect("path"), "-o", tmp.path().join("out").to_str().expect("path")], &[]);
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        for e in expected {
            assert!(stderr.contains(e), "expected '{e}' in: {stderr}");
        }
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn a_malformed_guess_file_is_named() {
    let tmp = tempfile::tempdir().expect("temp");
    std::fs::write(tmp.path().join("guess.sto"), "guess\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\tz\n0\t1\n1\t2\n").expect("write");
    let path = problem(tmp.path(), "sliding_mass.toml", |t| t + "\n[guess]\nfrom = \"file\"\npath = \"guess.sto\"\n");
    let o = motus(&["ocp", path.to_str().expect("path"), "-o", tmp.path().join("out").to_str().expect("path")], &[]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("guess.sto") && stderr.contains("no column is named after a coordinate"), "{stderr}");
}

#[test]
fn an_unbounded_objective_cannot_be_written() {
    // Every objective term is ≥ 0 for weights ≥ 0, so the objective is bounded below; a
    // negative weight (what would make it unbounded) is refused before any work.
    let tmp = tempfile::tempdir().expect("temp");
    let path = problem(tmp.path(), "sliding_mass_min_time.toml", |t| {
        t.replace("duration = { min = 0.1, max = 5.0, guess = 1.5 }", "duration = { min = 0.1, max = 1e9, guess = 1.5 }").replace("type = \"final_time\"", "type = \"final_time\"\nweight = 0.0\n[[objective]]\ntype = \"effort\"\nweight = -1.0")
    });
    let o = motus(&["ocp", path.to_str().expect("path"), "-o", tmp.path().join("out").to_str().expect("path"), "-q"], &[]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("objective[1].weight") && stderr.contains("≥ 0"), "negative weights (an unbounded objective) are refused: {stderr}");
}

#[test]
fn an_infeasible_problem_is_reported_in_words_with_the_last_iterate() {
    // Carrying the block 1 m in 0.8 s needs 6.25 m/s², beyond friction's μg = 4.9 m/s².
    let tmp = tempfile::tempdir().expect("temp");
    let path = problem(tmp.path(), "block_on_platform.toml", |t| {
        t.replace("duration = { min = 0.2, max = 5.0, guess = 1.5 }", "duration = 0.8").replace("type = \"final_time\"", "type = \"effort\"").replace("intervals = 40", "intervals = 10")
            + "\n[solver]\nmax_iterations = 150\n"
    });
    let out = tmp.path().join("out");
    let o = motus(&["ocp", path.to_str().expect("path"), "-o", out.to_str().expect("path"), "-q"], &[]);
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stdout}{stderr}");
    assert!(stderr.contains("infeasible"), "{stderr}");
    assert!(stderr.contains("the most violated constraint is the") && stderr.contains("in phase 'phase1'"), "the violated constraint is named: {stderr}");
    assert!(out.join("states.sto").is_file() && out.join("summary.txt").is_file(), "the last iterate is written");
}
