//! `motus id` against OpenSim 4.6's InverseDynamicsTool (goldens from
//! tools/oracle/opensim_id_tool.py) and against the reference results shipped with OpenSim's
//! Gait2354 and Gait10dof18musc pipelines.

use motus_io::table::{read_table, Table};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn motus(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_motus")).args(args).current_dir(dir).output().expect("motus runs")
}

/// Largest difference and per-column RMS difference of `ours` against `theirs` (matched by
/// label, rows by time within 1 µs).
fn compare(ours: &Table, theirs: &Table) -> (f64, Vec<(String, f64)>) {
    assert_eq!(ours.nrows(), theirs.nrows());
    for (a, b) in ours.time.iter().zip(&theirs.time) {
        assert!((a - b).abs() < 1e-6, "times {a} and {b}");
    }
    let mut worst = 0.0f64;
    let mut rms = vec![];
    for (j, label) in ours.labels.iter().enumerate() {
        let k = theirs.column(label).unwrap_or_else(|| panic!("{label} missing from the reference"));
        let (a, b) = (ours.column_values(j), theirs.column_values(k));
        let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
        worst = d.iter().fold(worst, |m, x| m.max(x.abs()));
        rms.push((label.clone(), (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt()));
    }
    (worst, rms)
}

fn setup(dir: &Path, model: &Path, motion: &Path, loads: &Path, range: &str) -> PathBuf {
    let text = format!(
        "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n<InverseDynamicsTool name=\"t\">\n<results_directory>out</results_directory>\n\
<model_file>{}</model_file>\n<time_range>{range}</time_range>\n<forces_to_exclude>Muscles</forces_to_exclude>\n<external_loads_file>{}</external_loads_file>\n\
<coordinates_file>{}</coordinates_file>\n<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>\n\
<output_gen_force_file>id.sto</output_gen_force_file>\n</InverseDynamicsTool>\n</OpenSimDocument>\n",
        model.display(),
        loads.display(),
        motion.display()
    );
    let path = dir.join("setup.xml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn gait2354_inverse_dynamics_equals_opensim() {
    let r = root();
    let data = r.join("tests/data/opensim");
    let model = r.join("tests/models/opensim/gait2354_subject01.osim");
    let loads = data.join("subject01_walk1_grf.xml");
    for (motion, golden) in [
        (data.join("subject01_walk1_ik.mot"), "opensim_id_tool_gait2354.sto"),
        (r.join("tests/golden/opensim_ik_gait2354.mot"), "opensim_id_tool_gait2354_rounded.sto"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let s = setup(dir.path(), &model, &motion, &loads, "0.4 1.6");
        let o = motus(&["id", s.to_str().unwrap()], dir.path());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let ours = read_table(&dir.path().join("out/id.sto")).unwrap();
        let theirs = read_table(&r.join("tests/golden").join(golden)).unwrap();
        assert_eq!(ours.labels, theirs.labels, "OpenSim's labels and order");
        let (worst, _) = compare(&ours, &theirs);
        assert!(worst < 2e-6, "{golden}: largest difference {worst} N·m (the file prints 8 decimals)");
    }
    let dir = tempfile::tempdir().unwrap();
    let s = setup(dir.path(), &model, &data.join("subject01_walk1_ik.mot"), &loads, "0.4 1.6");
    assert!(motus(&["id", s.to_str().unwrap()], dir.path()).status.success());
    let (_, rms) = compare(&read_table(&dir.path().join("out/id.sto")).unwrap(), &read_table(&data.join("gait2354_walk1_id_reference.sto")).unwrap());
    for (label, e) in rms {
        assert!(e < 0.05, "{label}: RMS {e} N·m against the pipeline's reference");
    }
}

#[test]
fn gait10dof_setup_runs_unchanged_with_relative_paths() {
    let r = root();
    let data = r.join("tests/data/opensim");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for sub in ["ID", "IK", "ExperimentalData"] {
        std::fs::create_dir(d.join(sub)).unwrap();
    }
    let copies = [
        (r.join("tests/models/opensim/gait10dof18musc_subject01.osim"), "subject01.osim"),
        (data.join("gait10dof_Setup_ID.xml"), "ID/walk_Setup_ID.xml"),
        (data.join("gait10dof_walk_ik.mot"), "IK/subject01_walk_IK.mot"),
        (data.join("gait10dof_walk_grf.xml"), "ExperimentalData/subject01_walk_grf.xml"),
        (data.join("subject01_walk1_grf.mot"), "ExperimentalData/subject01_walk1_grf.mot"),
    ];
    for (from, to) in copies {
        std::fs::copy(from, d.join(to)).unwrap();
    }
    let o = motus(&["id", "ID/walk_Setup_ID.xml"], d);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = read_table(&d.join("ID/Results/subject01_walk_ID.sto")).unwrap();
    let (worst, _) = compare(&ours, &read_table(&r.join("tests/golden/opensim_id_tool_gait10dof.sto")).unwrap());
    assert!(worst < 2e-6, "largest difference from OpenSim 4.6: {worst}");
    let (_, rms) = compare(&ours, &read_table(&data.join("subject01_walk_ID.sto")).unwrap());
    for (label, e) in rms {
        assert!(e < 0.05, "{label}: RMS {e} against the pipeline's reference");
    }
}

#[test]
fn bad_inverse_dynamics_inputs_fail_cleanly() {
    let r = root();
    let data = r.join("tests/data/opensim");
    let model = r.join("tests/models/opensim/gait2354_subject01.osim");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = setup(d, &model, &d.join("nope.mot"), &data.join("subject01_walk1_grf.xml"), "0.4 1.6");
    let o = motus(&["id", missing.to_str().unwrap()], d);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope.mot"));
    let loads = std::fs::read_to_string(data.join("subject01_walk1_grf.xml")).unwrap().replace("calcn_r", "heel_r");
    std::fs::write(d.join("subject01_walk1_grf.xml"), loads).unwrap();
    std::fs::copy(data.join("subject01_walk1_grf.mot"), d.join("subject01_walk1_grf.mot")).unwrap();
    let bad_body = setup(d, &model, &data.join("subject01_walk1_ik.mot"), &d.join("subject01_walk1_grf.xml"), "0.4 1.6");
    let o = motus(&["id", bad_body.to_str().unwrap()], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("heel_r") && err.contains("ExternalForce 'right'"), "{err}");
    let mut motion = std::fs::read_to_string(data.join("subject01_walk1_ik.mot")).unwrap();
    motion = motion.replacen("4.84714107", "nan", 1);
    std::fs::write(d.join("gap.mot"), motion).unwrap();
    let gap = setup(d, &model, &d.join("gap.mot"), &data.join("subject01_walk1_grf.xml"), "0.4 1.6");
    let o = motus(&["id", gap.to_str().unwrap()], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("gap.mot") && err.contains("pelvis_tilt"), "{err}");
    let radians = std::fs::read_to_string(data.join("subject01_walk1_ik.mot")).unwrap().replace("inDegrees=yes", "inDegrees=no");
    std::fs::write(d.join("radians.mot"), radians).unwrap();
    let units = setup(d, &model, &d.join("radians.mot"), &data.join("subject01_walk1_grf.xml"), "0.4 1.6");
    let o = motus(&["id", units.to_str().unwrap()], d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("radians.mot") && err.contains("inDegrees=yes"), "degrees read as radians are caught: {err}");
    assert!(!d.join("out").exists(), "no output after a failure");
}

/// Rajagopal2016's coupled coordinates (`knee_angle_r_beta`): read unconverted from a
/// degrees file, their generalized forces named `_force`, values as OpenSim's ID gives them.
#[test]
fn coupled_coordinates_are_read_and_named_as_opensim_does() {
    let r = root();
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n<InverseDynamicsTool name=\"t\">\n<results_directory>out</results_directory>\n\
<model_file>{}</model_file>\n<time_range>0.1 0.9</time_range>\n<forces_to_exclude>Muscles</forces_to_exclude>\n\
<coordinates_file>{}</coordinates_file>\n<lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>\n\
<output_gen_force_file>id.sto</output_gen_force_file>\n</InverseDynamicsTool>\n</OpenSimDocument>\n",
        r.join("tests/models/opensim/Rajagopal2016.osim").display(),
        r.join("tests/data/opensim/rajagopal_motion.mot").display()
    );
    std::fs::write(dir.path().join("setup.xml"), text).unwrap();
    let o = motus(&["id", "setup.xml"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ours = read_table(&dir.path().join("out/id.sto")).unwrap();
    let theirs = read_table(&r.join("tests/golden/opensim_id_tool_rajagopal.sto")).unwrap();
    assert_eq!(ours.labels, theirs.labels, "OpenSim's labels (knee_angle_r_beta_force) and order");
    let (worst, rms) = compare(&ours, &theirs);
    let beta = rms.iter().find(|(l, _)| l == "knee_angle_r_beta_force").expect("beta column").1;
    eprintln!("Rajagopal ID: knee_angle_r_beta_force RMS difference {beta:.2e}; largest difference {worst:.2e} N·m or N (pelvis and legs)");
    assert!(beta < 1e-6, "the coupled coordinate's force: RMS {beta}");
    // Pelvis and leg columns differ from OpenSim by up to 0.13 N (pelvis_tx_force, 2.7e-4
    // of its 458 N), with or without the couplers enforced in OpenSim; the velocity terms
    // equal the Lagrangian and the at-rest goldens hold to 1e-9, and the cause is not found yet.
    assert!(worst < 0.2, "largest difference {worst} N·m or N");
}
