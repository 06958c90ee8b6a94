//! `motus jr` against OpenSim 4.6's JointReaction on the Gait10dof18musc walk (goldens from
//! tools/oracle/opensim_so_jr.py, same setup file).

use motus_io::table::{read_table, Table};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn motus(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_motus")).args(args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Largest difference per column, and the largest magnitude in the reference.
fn worst(ours: &Table, theirs: &Table) -> Vec<(String, f64, f64)> {
    assert_eq!(ours.nrows(), theirs.nrows());
    ours.labels
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let b = theirs.column_values(theirs.column(l).unwrap_or_else(|| panic!("{l} missing")));
            let d = ours.column_values(j).iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
            (l.clone(), d, b.iter().map(|x| x.abs()).fold(0.0, f64::max))
        })
        .collect()
}

#[test]
fn joint_reactions_equal_opensim_for_the_same_forces() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let setup = root().join("tests/data/opensim/gait10dof_Setup_JR.xml");
    let forces = root().join("tests/golden/opensim_so_gait10dof_force.sto");
    motus(&["jr", setup.to_str().unwrap(), "--forces", forces.to_str().unwrap(), "--results", d]);
    let ours = read_table(&dir.path().join("walk_JointReaction_ReactionLoads.sto")).unwrap();
    let theirs = read_table(&root().join("tests/golden/opensim_jr_gait10dof.sto")).unwrap();
    assert_eq!(ours.labels, theirs.labels);
    for (label, d, _) in worst(&ours, &theirs) {
        assert!(d < 1e-6, "{label}: {d} (the file prints 8 decimals)");
    }
}

#[test]
fn motus_static_optimization_then_joint_reactions_track_opensim() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let data = root().join("tests/data/opensim");
    motus(&["so", data.join("gait10dof_Setup_SO.xml").to_str().unwrap(), "--results", d, "--opensim-pennation"]);
    let forces = dir.path().join("walk_StaticOptimization_force.sto");
    motus(&["jr", data.join("gait10dof_Setup_JR.xml").to_str().unwrap(), "--forces", forces.to_str().unwrap(), "--results", d]);
    let ours = read_table(&dir.path().join("walk_JointReaction_ReactionLoads.sto")).unwrap();
    for (label, d, peak) in worst(&ours, &read_table(&root().join("tests/golden/opensim_jr_gait10dof.sto")).unwrap()) {
        assert!(d <= 0.01 * peak + 1e-9, "{label}: {d} of {peak}");
    }
}

#[test]
fn parent_side_is_the_opposite_load() {
    let dir = tempfile::tempdir().unwrap();
    let data = root().join("tests/data/opensim");
    let text = std::fs::read_to_string(data.join("gait10dof_Setup_JR.xml")).unwrap();
    let absolute = |t: &str| t.replace("../../models", &format!("{}/tests/models", root().display())).replace("<force_set_files>", &format!("<force_set_files>{}/", data.display()));
    let files = ["gait10dof_walk_grf.xml", "gait10dof_walk_ik.mot"];
    let mut text = absolute(&text);
    for f in files {
        text = text.replace(&format!(">{f}<"), &format!(">{}/{f}<", data.display()));
    }
    let forces = root().join("tests/golden/opensim_so_gait10dof_force.sto");
    let run = |on: &str, name: &str| {
        let setup = dir.path().join(name);
        std::fs::write(&setup, text.replace("<apply_on_bodies>child", &format!("<apply_on_bodies>{on}")).replace("<express_in_frame>child", "<express_in_frame>ground")).unwrap();
        motus(&["jr", setup.to_str().unwrap(), "--forces", forces.to_str().unwrap(), "--results", dir.path().join(on).to_str().unwrap()]);
        read_table(&dir.path().join(on).join("walk_JointReaction_ReactionLoads.sto")).unwrap()
    };
    let child = run("child", "child.xml");
    let parent = run("parent", "parent.xml");
    assert!(parent.labels[0].starts_with("hip_r_on_pelvis_in_ground"), "{:?}", parent.labels);
    for r in 0..child.nrows() {
        for j in 0..3 {
            for k in [0, 1, 2] {
                let (c, p) = (child.row(r)[9 * j + k], parent.row(r)[9 * j + k]);
                assert!((c + p).abs() < 1e-9 * c.abs().max(1.0), "force on parent = −force on child");
            }
        }
    }
}

/// `step_interval` 10 records the frames OpenSim records (tools/oracle/opensim_analyze_setups.py):
/// the first and last frames and those whose index on the padded grid is a multiple of 10.
/// Their values equal OpenSim's every-frame run at those times; OpenSim's own step-10 run
/// differs from its every-frame run by up to 0.28 N there, so it is matched more loosely.
#[test]
fn joint_reactions_keep_opensims_step_interval() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let setup = root().join("tests/data/opensim/gait10dof_Setup_JR_step10.xml");
    let forces = root().join("tests/golden/opensim_so_gait10dof_force.sto");
    motus(&["jr", setup.to_str().unwrap(), "--forces", forces.to_str().unwrap(), "--results", d]);
    let ours = read_table(&dir.path().join("walk_JointReaction_ReactionLoads.sto")).unwrap();
    let step10 = read_table(&root().join("tests/golden/opensim_jr_step10_gait10dof.sto")).unwrap();
    let every = read_table(&root().join("tests/golden/opensim_jr_gait10dof.sto")).unwrap();
    assert_eq!(ours.nrows(), 8);
    for (r, (a, b)) in ours.time.iter().zip(&step10.time).enumerate() {
        assert!((a - b).abs() < 1e-6, "frame times {a} and {b}");
        let k = every.time.iter().position(|t| (t - a).abs() < 1e-6).expect("an every-frame row");
        let same = ours.row(r).iter().zip(every.row(k)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(same < 1e-6, "t = {a}: {same} from OpenSim's every-frame run");
    }
    for (label, d, peak) in worst(&ours, &step10) {
        assert!(d < 0.3 && d < 1e-3 * peak.max(1.0), "{label}: {d} of {peak}");
    }
}
