//! `motus cmc` against OpenSim 4.6's CMCTool (goldens from tools/oracle/opensim_cmc.py, same
//! setup files): the CMC tutorial's arm26 and the Gait10dof18musc walk.

use motus_io::table::{read_table, Table};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn data(file: &str) -> PathBuf {
    root().join("tests/data/opensim").join(file)
}

/// Runs `motus cmc SETUP --results DIR EXTRA…`; returns the folder and the command's output.
fn run_cmc(setup: &Path, extra: &[&str]) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let mut args = vec!["cmc".to_string(), setup.display().to_string(), "--results".into(), out.display().to_string()];
    args.extend(extra.iter().map(|s| s.to_string()));
    let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(&args).output().unwrap();
    (dir, o)
}

fn table(dir: &tempfile::TempDir, file: &str) -> Table {
    read_table(&dir.path().join("results").join(file)).unwrap()
}

/// One column compared with the golden's at the same times.
struct Agreement {
    label: String,
    rms: f64,
    max: f64,
    r: f64,
    spread: f64,
}

/// Each golden column of `ours` against `golden` (rows matched by time).
fn against(ours: &Table, golden: &str) -> Vec<Agreement> {
    compare(ours, &read_table(&root().join("tests/golden").join(golden)).unwrap(), golden)
}

/// Each column of `ours` found in `theirs` (rows matched by time).
fn compare(ours: &Table, theirs: &Table, golden: &str) -> Vec<Agreement> {
    let rows: Vec<(usize, usize)> = (0..ours.nrows())
        .filter_map(|i| theirs.time.iter().position(|&t| (t - ours.time[i]).abs() < 1e-9).map(|j| (i, j)))
        .collect();
    assert!(rows.len() + 1 >= ours.nrows().min(theirs.nrows()), "{golden}: only {} of {} times match", rows.len(), ours.nrows());
    ours.labels
        .iter()
        .enumerate()
        .filter_map(|(c, label)| {
            let k = theirs.column(label)?;
            let a: Vec<f64> = rows.iter().map(|&(i, _)| ours.row(i)[c]).collect();
            let b: Vec<f64> = rows.iter().map(|&(_, j)| theirs.row(j)[k]).collect();
            let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
            let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
            let max = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let mean = b.iter().sum::<f64>() / b.len() as f64;
            let spread = (b.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / b.len() as f64).sqrt();
            let r = motus_signal::pearson(&a, &b).map_or(f64::NAN, |c| c.r);
            Some(Agreement { label: label.clone(), rms, max, r, spread })
        })
        .collect()
}

#[test]
fn arm26_excitations_states_and_errors_agree_with_opensim() {
    let (dir, o) = run_cmc(&data("arm26_Setup_CMC.xml"), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let controls = table(&dir, "arm26_controls.sto");
    assert_eq!(controls.ncols(), 8, "6 muscles and 2 reserves");
    assert!((controls.time[0] - 0.03).abs() < 1e-12 && (controls.time[controls.nrows() - 1] - 0.99).abs() < 1e-9, "tracking from 0.03 s to final − T");
    let rows = against(&controls, "opensim_cmc_arm26_controls.sto");
    assert_eq!(rows.len(), 8);
    for a in &rows {
        if a.spread > 1e-3 {
            assert!(a.r >= 0.995 && a.rms <= 3e-3, "{}: r {}, RMS {}", a.label, a.r, a.rms);
        } else {
            assert!(a.max <= 1e-3, "{}: held at its bound by OpenSim, differs by {}", a.label, a.max);
        }
    }
    for a in against(&table(&dir, "arm26_states.sto"), "opensim_cmc_arm26_states.sto") {
        let bound = if a.label.ends_with("/activation") { 3e-3 } else if a.label.ends_with("/fiber_length") { 5e-5 } else if a.label.ends_with("/speed") { 5e-3 } else { 5e-4 };
        assert!(a.rms <= bound, "{}: RMS {} (bound {bound})", a.label, a.rms);
    }
    for a in against(&table(&dir, "arm26_pErr.sto"), "opensim_cmc_arm26_pErr.sto") {
        // The errors themselves reach 2.6e-3 rad (0.15°); Motus tracks slightly closer.
        assert!(a.rms <= 6e-4 && a.max <= 1.2e-3, "{}: tracking error differs by RMS {} rad, max {}", a.label, a.rms, a.max);
    }
}

#[test]
fn gait10dof_walk_agrees_with_opensim() {
    let (dir, o) = run_cmc(&data("gait10dof_Setup_CMC.xml"), &["--opensim-pennation"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = String::from_utf8_lossy(&o.stdout);
    assert!(report.contains("18 muscles, 10 actuators, 253 windows of 0.005 s"), "{report}");
    let controls = table(&dir, "walk_controls.sto");
    let rows = against(&controls, "opensim_cmc_gait10dof_controls.sto");
    assert_eq!(rows.len(), 28);
    for a in rows.iter().filter(|a| ["FX", "FY", "MZ", "lumbar_extension_reserve"].contains(&a.label.as_str())) {
        assert!(a.r >= 0.9999 && a.rms <= 0.05, "{}: residuals follow from the kinematics and loads; r {}, RMS {}", a.label, a.r, a.rms);
    }
    // CMC's excitations chatter from window to window: OpenSim run again with a tighter
    // integrator tolerance (1e-6 instead of 1e-5) agrees with itself only to r 0.84 and RMS
    // 0.12 per 5 ms window. Compared raw, Motus is within RMS 0.092 of OpenSim; averaged over
    // 20 ms (four windows, half the deactivation time constant), r ≥ 0.976 and RMS ≤ 0.026 on
    // every muscle but rect_fem_l (r 0.91, RMS 0.008: one burst at 1.23 s), where OpenSim agrees
    // with itself to r ≥ 0.978 and RMS ≤ 0.029.
    let smoothed = |t: &Table| {
        let mut s = Table::new("smoothed", t.labels.clone());
        for r in 3..t.nrows() {
            let row: Vec<f64> = (0..t.ncols()).map(|c| (r - 3..=r).map(|k| t.row(k)[c]).sum::<f64>() / 4.0).collect();
            s.push_row(t.time[r], &row);
        }
        s
    };
    for a in rows.iter().take(18) {
        assert!(a.rms <= 0.1, "{}: raw excitations within OpenSim's own reproducibility; RMS {}", a.label, a.rms);
    }
    let golden = read_table(&root().join("tests/golden/opensim_cmc_gait10dof_controls.sto")).unwrap();
    for a in compare(&smoothed(&controls), &smoothed(&golden), "the averaged controls").iter().take(18) {
        assert!(a.rms <= 0.03 && (a.r >= 0.95 || a.rms <= 0.01), "{}: 20 ms averages r {}, RMS {}", a.label, a.r, a.rms);
    }
    for a in against(&table(&dir, "walk_states.sto"), "opensim_cmc_gait10dof_states.sto") {
        let bound = if a.label.ends_with("/activation") { 0.02 } else if a.label.ends_with("/fiber_length") { 5e-4 } else if a.label.ends_with("/speed") { 0.01 } else { 1e-3 };
        assert!(a.rms <= bound, "{}: RMS {} (bound {bound})", a.label, a.rms);
        if a.label.ends_with("/activation") {
            assert!(a.r >= 0.95 || a.rms <= 0.015, "{}: activation r {}, RMS {}", a.label, a.r, a.rms);
        }
    }
    // Tracking errors stay below 0.1° in both; Motus's largest are within 1.5 times OpenSim's.
    let ours = table(&dir, "walk_pErr.sto");
    let theirs = read_table(&root().join("tests/golden/opensim_cmc_gait10dof_pErr.sto")).unwrap();
    for (c, label) in ours.labels.iter().enumerate() {
        let largest = |t: &Table, c: usize| t.column_values(c).iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let (a, b) = (largest(&ours, c), largest(&theirs, theirs.column(label).unwrap()));
        assert!(a <= 1.5 * b + 2e-4 && a < 2e-3, "{label}: largest tracking error {a} against OpenSim's {b}");
    }
}

#[test]
fn control_constraints_bound_the_reserves() {
    let dir = tempfile::tempdir().unwrap();
    let setup = std::fs::read_to_string(data("arm26_Setup_CMC.xml")).unwrap();
    let setup = setup
        .replace("<constraints_file />", "<constraints_file>limits.xml</constraints_file>")
        .replace("../../models/opensim/", &format!("{}/tests/models/opensim/", root().display()))
        .replace(">arm26_", &format!(">{}/arm26_", data("").display()));
    std::fs::write(dir.path().join("setup.xml"), setup).unwrap();
    std::fs::write(
        dir.path().join("limits.xml"),
        r#"<OpenSimDocument Version="40000"><ControlSet name="limits"><objects>
<ControlLinear name="r_shoulder_elev_reserve.excitation"><default_min>-0.04</default_min><default_max>0.04</default_max></ControlLinear>
<ControlLinear name="BRA.excitation"><default_min>0.3</default_min><default_max>1</default_max></ControlLinear>
</objects></ControlSet></OpenSimDocument>"#,
    )
    .unwrap();
    let (out, o) = run_cmc(&dir.path().join("setup.xml"), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let controls = table(&out, "arm26_controls.sto");
    let reserve = controls.column_values(controls.column("r_shoulder_elev_reserve").unwrap());
    assert!(reserve.iter().all(|x| x.abs() <= 0.04 + 1e-9), "reserve within ±0.04: {:?}", reserve.iter().fold(0.0f64, |m, x| m.max(x.abs())));
    assert!(reserve.iter().any(|x| x.abs() > 0.039), "the bound is reached (unbounded, the reserve reaches 0.07)");
    let bra = controls.column_values(controls.column("BRA").unwrap());
    assert!(bra.iter().skip(1).all(|&x| (0.3 - 1e-9..=1.0).contains(&x)), "BRA within [0.3, 1]");
}

#[test]
fn bad_setups_are_refused_by_name_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(data("arm26_Setup_CMC.xml"))
        .unwrap()
        .replace("../../models/opensim/", &format!("{}/tests/models/opensim/", root().display()))
        .replace(">arm26_", &format!(">{}/arm26_", data("").display()));
    let tasks = std::fs::read_to_string(data("arm26_CMC_Tasks.xml")).unwrap();
    let cases: Vec<(&str, String, Option<String>, &str)> = vec![
        ("window", base.replace("<cmc_time_window>0.01<", "<cmc_time_window>0<"), None, "cmc_time_window> must be a positive number"),
        ("slow", base.replace("<use_fast_optimization_target>true<", "<use_fast_optimization_target>false<"), None, "the slow target) is not supported"),
        ("times", base.replace("<final_time>1<", "<final_time>5<"), None, "outside the desired kinematics"),
        ("task", base.replace(&format!("{}/arm26_CMC_Tasks.xml", data("").display()), "tasks.xml"), Some(tasks.replace("<coordinate> r_elbow_flex </coordinate>", "<coordinate> r_elbow </coordinate>")), "'r_elbow' is not a coordinate"),
        ("point", base.replace(&format!("{}/arm26_CMC_Tasks.xml", data("").display()), "tasks.xml"), Some(tasks.replace("<CMC_Joint name=\"r_elbow_flex\">", "<CMC_Point name=\"r_elbow_flex\">").replace("</CMC_Joint>\n    </objects>", "</CMC_Point>\n    </objects>")), "<CMC_Point> is not supported"),
    ];
    for (name, setup, tasks, expected) in cases {
        let case = dir.path().join(name);
        std::fs::create_dir_all(&case).unwrap();
        std::fs::write(case.join("setup.xml"), &setup).unwrap();
        if let Some(t) = tasks {
            std::fs::write(case.join("tasks.xml"), t).unwrap();
        }
        let (out, o) = run_cmc(&case.join("setup.xml"), &[]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && stderr.contains(expected), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        assert!(!out.path().join("results").exists(), "{name}: nothing written");
    }
}
