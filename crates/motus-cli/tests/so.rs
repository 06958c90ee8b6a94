//! `motus so` against OpenSim 4.6's StaticOptimization on the Gait10dof18musc walk (goldens
//! from tools/oracle/opensim_so_jr.py, same setup file).

use motus_io::table::{read_table, Table};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run_so(extra: &[&str]) -> (Table, Table) {
    let dir = tempfile::tempdir().unwrap();
    let setup = root().join("tests/data/opensim/gait10dof_Setup_SO.xml");
    let mut args = vec!["so", setup.to_str().unwrap(), "--results", dir.path().to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (read_table(&dir.path().join("walk_StaticOptimization_activation.sto")).unwrap(), read_table(&dir.path().join("walk_StaticOptimization_force.sto")).unwrap())
}

/// Per column of `ours`: (label, RMS difference, largest difference, Pearson r).
fn against(ours: &Table, golden: &str) -> Vec<(String, f64, f64, f64)> {
    let theirs = read_table(&root().join("tests/golden").join(golden)).unwrap();
    assert_eq!(ours.nrows(), theirs.nrows());
    for (a, b) in ours.time.iter().zip(&theirs.time) {
        assert!((a - b).abs() < 1e-6);
    }
    ours.labels
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let a = ours.column_values(j);
            let b = theirs.column_values(theirs.column(l).unwrap_or_else(|| panic!("{l} missing")));
            let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
            let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
            let max = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let r = motus_signal::pearson(&a, &b).map_or(f64::NAN, |c| c.r);
            (l.clone(), rms, max, r)
        })
        .collect()
}

#[test]
fn static_optimization_agrees_with_opensim() {
    let (act, _) = run_so(&[]);
    assert_eq!(act.ncols(), 28, "18 muscles and 10 reserve/residual actuators");
    for (label, rms, _, r) in against(&act, "opensim_so_gait10dof_activation.sto").iter().take(18) {
        assert!(*rms <= 0.03 && *r >= 0.95, "{label}: RMS {rms}, r {r}");
    }
}

#[test]
fn static_optimization_reproduces_opensim_with_its_millard_pennation() {
    let (act, force) = run_so(&["--opensim-pennation"]);
    let rows = against(&act, "opensim_so_gait10dof_activation.sto");
    for (label, rms, max, r) in &rows[..18] {
        assert!(*rms < 2e-3 && *max < 1e-2 && *r > 0.999, "{label}: RMS {rms}, max {max}, r {r} (OpenSim solves to 1e-4)");
    }
    for (label, _, max, _) in rows.iter().filter(|(l, ..)| ["FX", "FY", "MZ", "lumbar_extension_reserve"].contains(&l.as_str())) {
        assert!(*max < 1e-5, "{label}: residuals depend on the dynamics only; {max}");
    }
    for (label, rms, _, _) in against(&force, "opensim_so_gait10dof_force.sto").iter().take(18) {
        assert!(*rms < 2.0, "{label}: force RMS {rms} N");
    }
}

#[test]
fn cubic_static_optimization_agrees_with_opensim() {
    let dir = tempfile::tempdir().unwrap();
    let data = root().join("tests/data/opensim");
    let text = std::fs::read_to_string(data.join("gait10dof_Setup_SO.xml")).unwrap().replace("<activation_exponent>2<", "<activation_exponent>3<");
    let text = text
        .replace("../../models/opensim/", &format!("{}/tests/models/opensim/", root().display()))
        .replace(">gait10dof_", &format!(">{}/gait10dof_", data.display()));
    std::fs::write(dir.path().join("so3.xml"), text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(["so", "so3.xml", "--results", "out", "--opensim-pennation"]).current_dir(dir.path()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let act = read_table(&dir.path().join("out/walk_StaticOptimization_activation.sto")).unwrap();
    for (label, rms, max, r) in against(&act, "opensim_so3_gait10dof_activation.sto").iter().take(18) {
        assert!(*rms < 0.01 && *max < 0.03 && *r > 0.999, "{label}: RMS {rms}, max {max}, r {r}");
    }
}

/// The force file ends with each external force as OpenSim records it (`calcn_r_right_Fx`
/// … force and torque in ground, point in the foot's frame), equal to OpenSim's columns.
#[test]
fn static_optimization_force_file_records_the_external_forces() {
    let (_, force) = run_so(&[]);
    let theirs = read_table(&root().join("tests/golden/opensim_so_gait10dof_force.sto")).unwrap();
    let loads: Vec<&String> = theirs.labels.iter().filter(|l| l.starts_with("calcn_")).collect();
    assert_eq!(loads.len(), 18, "two forces, nine columns each");
    assert_eq!(force.labels[force.ncols() - 18..].iter().collect::<Vec<_>>(), loads, "OpenSim's labels, in its order, at the end");
    let mut worst = [0.0f64; 3];
    for l in &loads {
        let (a, b) = (force.column_values(force.column(l).unwrap()), theirs.column_values(theirs.column(l).unwrap()));
        let kind = ["_F", "_p", "_T"].iter().position(|k| l.contains(k)).expect("force, point or torque");
        for (x, y) in a.iter().zip(&b) {
            worst[kind] = worst[kind].max((x - y).abs());
        }
    }
    eprintln!("external forces vs OpenSim: force {:.1e} N, point {:.1e} m, torque {:.1e} N·m", worst[0], worst[1], worst[2]);
    assert!(worst.iter().all(|w| *w < 1e-6), "the file prints 8 decimals: {worst:?}");
}

/// An AnalyzeTool setup that gives a `states_file` (OpenSim's StatesReporter output, value
/// and speed columns by component path) instead of a `coordinates_file`: the coordinates
/// are read from its `/value` columns, and the activations agree with OpenSim's run of the
/// same setup (tools/oracle/opensim_analyze_setups.py).
#[test]
fn static_optimization_reads_a_states_file() {
    let dir = tempfile::tempdir().unwrap();
    let setup = root().join("tests/data/opensim/gait10dof_Setup_SO_states.xml");
    let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(["so", setup.to_str().unwrap(), "--results", dir.path().to_str().unwrap()]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let act = read_table(&dir.path().join("walk_StaticOptimization_activation.sto")).unwrap();
    let rows = against(&act, "opensim_so_states_gait10dof_activation.sto");
    for (label, rms, _, r) in rows.iter().take(18) {
        assert!(*rms <= 0.03 && *r >= 0.95, "{label}: RMS {rms}, r {r}");
    }
}
