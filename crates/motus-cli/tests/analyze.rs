//! `motus analyze`: the whole pipeline in one process gives what the single tools give, and
//! the EMG comparison of Rusta et al. 2023 §2.8 runs on the Rajagopal walking trial.

use motus_io::table::read_table;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn motus(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motus")).args(args).current_dir(dir).output().unwrap()
}

/// The example pipeline with absolute paths and its results in `dir`.
fn pipeline(name: &str, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("examples/pipelines").join(name)).unwrap();
    let text = text.replace("\"../../", &format!("\"{}/", root().display()));
    let text = text.lines().map(|l| if l.starts_with("results =") { format!("results = \"{}\"", dir.join("out").display()) } else { l.to_string() }).collect::<Vec<_>>().join("\n");
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn max_difference(a: &Path, b: &Path) -> f64 {
    let (a, b) = (read_table(a).unwrap(), read_table(b).unwrap());
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.nrows(), b.nrows());
    a.data.iter().zip(&b.data).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn pipeline_equals_the_single_tools() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = pipeline("gait10dof_walk.toml", d);
    let o = motus(&["analyze", p.to_str().unwrap()], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = d.join("out");
    for f in ["ik.mot", "ik_marker_errors.sto", "inverse_dynamics.sto", "gait10dof_walk_StaticOptimization_activation.sto", "gait10dof_walk_StaticOptimization_force.sto", "gait10dof_walk_JointReaction_ReactionLoads.sto", "stage_times.csv", "summary.txt"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let data = root().join("tests/data/opensim");
    let model = root().join("tests/models/opensim/gait10dof18musc_subject01.osim");
    let ik = motus(
        &[
            "ik",
            data.join("gait10dof_Setup_IK.xml").to_str().unwrap(),
            "--model",
            model.to_str().unwrap(),
            "--markers",
            data.join("gait10dof_walk.trc").to_str().unwrap(),
            "--output",
            d.join("single_ik.mot").to_str().unwrap(),
        ],
        d,
    );
    assert!(ik.status.success(), "{}", String::from_utf8_lossy(&ik.stderr));
    let single = read_table(&d.join("single_ik.mot")).unwrap();
    let piped = read_table(&out.join("ik.mot")).unwrap();
    let first = single.time.iter().position(|t| (t - piped.time[0]).abs() < 1e-9).unwrap();
    let worst = (0..piped.nrows())
        .flat_map(|r| piped.row(r).iter().zip(single.row(first + r)).map(|(a, b)| (a - b).abs()).collect::<Vec<_>>())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "IK in the pipeline and alone (warm starts differ only before the window): {worst}");
    let setup = std::fs::read_to_string(data.join("gait10dof_Setup_SO.xml")).unwrap();
    let setup = setup
        .replace("../../models/opensim/", &format!("{}/tests/models/opensim/", root().display()))
        .replace(">gait10dof_Reserve_Actuators.xml<", &format!(">{}/gait10dof_Reserve_Actuators.xml<", data.display()))
        .replace(">gait10dof_walk_grf.xml<", &format!(">{}/gait10dof_walk_grf.xml<", data.display()))
        .replace(">gait10dof_walk_ik.mot<", &format!(">{}<", out.join("ik.mot").display()));
    std::fs::write(d.join("so.xml"), setup).unwrap();
    let so = motus(&["so", "so.xml", "--results", "single"], d);
    assert!(so.status.success(), "{}", String::from_utf8_lossy(&so.stderr));
    let diff = max_difference(&out.join("gait10dof_walk_StaticOptimization_activation.sto"), &d.join("single/walk_StaticOptimization_activation.sto"));
    assert!(diff < 1e-5, "SO in the pipeline and alone (the motion file holds 10 decimals): {diff}");
}

#[test]
fn emg_envelopes_correlate_with_activations() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p = pipeline("rajagopal_walk_emg.toml", d);
    let o = motus(&["analyze", p.to_str().unwrap()], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(d.join("out/emg_correlation.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 10);
    let mut strong = 0;
    for r in &rows {
        let (rv, pv): (f64, f64) = (r[2].parse().unwrap(), r[3].parse().unwrap());
        assert!((-1.0..=1.0).contains(&rv) && (0.0..=1.0).contains(&pv), "{r:?}");
        if rv > 0.4 && pv < 0.01 {
            strong += 1;
        }
    }
    assert!(strong >= 6, "most muscles' activations follow their EMG: {csv}");
    let env = read_table(&d.join("out/emg_envelopes.sto")).unwrap();
    assert!(env.data.iter().all(|x| (-0.05..=1.0 + 1e-12).contains(x)), "envelopes are normalized to the trial maximum");
    let svg = std::fs::read_to_string(d.join("out/emg_vs_activation.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.matches("<polyline").count() == 20);
}

#[test]
fn bad_pipelines_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("typo.toml"), "model = \"m.osim\"\nmotoin = \"x.mot\"\n").unwrap();
    let o = motus(&["analyze", "typo.toml"], d);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("typo.toml") && err.contains("motoin"), "{err}");
    let p = pipeline("rajagopal_walk_emg.toml", d);
    let text = std::fs::read_to_string(&p).unwrap().replace("SOL = \"soleus_r\"", "SOLX = \"soleus_r\"");
    std::fs::write(&p, text).unwrap();
    let o = motus(&["analyze", p.to_str().unwrap()], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("SOLX"), "{err}");
    assert!(!d.join("out").exists(), "nothing written after a failure");
}
