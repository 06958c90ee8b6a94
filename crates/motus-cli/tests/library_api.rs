//! Every example under `examples/` run twice, by the `motus` binary and through the library
//! API that the studio and Python use (`motus_sim::Experiment`, `motus_analysis::pipeline`,
//! `motus_analysis::compamm`): the result files must be identical byte for byte (the
//! summaries differ only in their wall-time lines).

use motus_sim::{Cancel, Silent};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("repository root")
}

fn motus(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(args).current_dir(root()).output().expect("motus runs");
    assert!(o.status.success(), "motus {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

/// Lines that report wall time (they differ between two runs).
fn timed(line: &str) -> bool {
    line.contains(" in ") && (line.contains(" s;") || line.contains(" s (") || line.contains(" s,") || line.contains(" s ") || line.starts_with("total")) || line.contains("ms per frame")
}

/// Asserts that two result folders hold the same files with the same bytes.
fn same_folders(cli: &Path, lib: &Path, what: &str) {
    let names = |d: &Path| {
        let mut n: Vec<String> = std::fs::read_dir(d).expect("results folder").map(|e| e.expect("entry").file_name().to_string_lossy().into_owned()).collect();
        n.sort();
        n
    };
    let files = names(cli);
    assert_eq!(files, names(lib), "{what}: the same files");
    assert!(files.len() >= 3, "{what}: {files:?}");
    for f in &files {
        let (a, b) = (std::fs::read(cli.join(f)).expect("cli file"), std::fs::read(lib.join(f)).expect("library file"));
        if f == "summary.txt" {
            let keep = |bytes: &[u8]| String::from_utf8_lossy(bytes).lines().filter(|l| !timed(l)).map(|l| l.replace(&cli.display().to_string(), "OUT").replace(&lib.display().to_string(), "OUT")).collect::<Vec<_>>();
            assert_eq!(keep(&a), keep(&b), "{what}: {f}");
        } else if f == "stage_times.csv" {
            let stages = |bytes: &[u8]| String::from_utf8_lossy(bytes).lines().map(|l| l.split(',').next().unwrap_or("").to_string()).collect::<Vec<_>>();
            assert_eq!(stages(&a), stages(&b), "{what}: {f}");
        } else {
            assert!(a == b, "{what}: {f} differs between the CLI and the library");
        }
    }
}

#[test]
fn every_example_experiment_gives_the_cli_files_through_the_library() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let examples = root().join("examples/experiments");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&examples).expect("examples").map(|e| e.expect("entry").path()).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    names.sort();
    assert!(names.len() >= 15, "{names:?}");
    for path in names {
        let stem = path.file_stem().expect("stem").to_string_lossy().into_owned();
        let (cli, lib) = (tmp.path().join("cli").join(&stem), tmp.path().join("lib").join(&stem));
        motus(&["run", path.to_str().expect("path"), "--output", cli.to_str().expect("path")]);
        let mut experiment = motus_sim::Experiment::from_file(&path).expect("experiment");
        experiment.spec.output = lib.clone();
        let outcome = experiment.run(&mut Silent, &Cancel::new()).expect("run");
        assert!(outcome.stopped.is_none(), "{stem}");
        outcome.write().expect("write");
        same_folders(&cli, &lib, &stem);
    }
}

#[test]
fn every_example_pipeline_gives_the_cli_files_through_the_library() {
    let tmp = tempfile::tempdir().expect("temp dir");
    for name in ["gait10dof_walk.toml", "rajagopal_walk_emg.toml"] {
        let path = root().join("examples/pipelines").join(name);
        let (cli, lib) = (tmp.path().join("cli").join(name), tmp.path().join("lib").join(name));
        motus(&["analyze", path.to_str().expect("path"), "--results", cli.to_str().expect("path")]);
        let mut pipeline = motus_analysis::pipeline::Pipeline::from_file(&path).expect("pipeline");
        pipeline.spec.results = lib.clone();
        pipeline.run(&mut Silent, &Cancel::new()).expect("run").write().expect("write");
        same_folders(&cli, &lib, name);
    }
}

#[test]
fn every_example_script_gives_the_cli_files_through_the_library() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let data = root().join("tests/data/opensim");
    for script in ["gait2354_markers.rhai", "whole_body_32.rhai"] {
        let path = root().join("examples/compamm").join(script);
        let (cli, lib) = (tmp.path().join("cli").join(script), tmp.path().join("lib").join(script));
        let (points, grf) = (data.join("subject01_walk1.trc"), data.join("subject01_walk1_grf.mot"));
        motus(&["compamm", path.to_str().expect("path"), "--points", points.to_str().expect("path"), "--mass", "72.6", "--grf", grf.to_str().expect("path"), "-o", cli.to_str().expect("path")]);
        let options = motus_analysis::compamm::CompammOptions {
            script: path.clone(),
            points,
            cutoff_hz: 6.0,
            order: 3,
            output: lib.clone(),
            step: None,
            mass: 72.6,
            gravity: nalgebra::Vector3::new(0.0, -9.81, 0.0),
            grf: Some(grf),
            apply_grf: vec![],
            external_loads: None,
            static_trial: None,
            rename: vec![],
            contact_threshold_n: 20.0,
            time_range: None,
        };
        motus_analysis::compamm::Analysis::new(options).expect("options").run(&mut Silent, &Cancel::new()).expect("run").write().expect("write");
        same_folders(&cli, &lib, script);
    }
}
