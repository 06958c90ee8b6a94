//! Inverse kinematics against OpenSim 4.6's InverseKinematicsTool (tools/oracle/opensim_ik.py)
//! on the Gait2354 and Gait10dof18musc walking trials, with the pipelines' own setup files.
//! OpenSim stops at its accuracy setting (1e-5); Motus converges further, so at every frame
//! its weighted objective is at or below OpenSim's, and the coordinates differ by what that
//! tolerance allows along the objective's flat directions.

use motus_analysis::{CoordinateTask, InverseKinematics, MarkerTask};
use motus_core::CoordinateKind;
use motus_io::setup::{read_ik_setup, CoordinateValue};
use motus_io::table::read_table;
use nalgebra::Vector3;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn check(case: &str, model: &str, setup: &str, trc: &str, angle_tol_deg: f64, length_tol: f64) {
    let setup = read_ik_setup(&root().join("tests/data/opensim").join(setup)).unwrap();
    let system = motus_io::osim::read_file(&root().join("tests/models/opensim").join(model)).unwrap().system;
    let m = &system.model;
    let trial = read_table(&root().join("tests/data/opensim").join(trc)).unwrap();
    let golden = read_table(&root().join(format!("tests/golden/opensim_ik_{case}.mot"))).unwrap();
    let errors = read_table(&root().join(format!("tests/golden/opensim_ik_{case}_marker_errors.sto"))).unwrap();
    let markers: Vec<MarkerTask> = setup
        .marker_tasks
        .iter()
        .filter(|t| t.apply && t.weight > 0.0)
        .filter_map(|t| m.markers.iter().position(|mk| mk.name == t.name).map(|marker| MarkerTask { marker, weight: t.weight }))
        .collect();
    let coordinates: Vec<CoordinateTask> = setup
        .coordinate_tasks
        .iter()
        .filter(|t| t.apply && t.weight > 0.0)
        .filter_map(|t| {
            let v = m.v_index(&t.name)?;
            let c = m.coordinates().find(|c| c.name == t.name)?;
            let target = match t.value {
                CoordinateValue::Default => c.default,
                CoordinateValue::Manual(x) if c.kind == CoordinateKind::Rotational => x.to_radians(),
                CoordinateValue::Manual(x) => x,
                CoordinateValue::FromFile => return None,
            };
            Some(CoordinateTask { coordinate: v, weight: t.weight, target })
        })
        .collect();
    let columns: Vec<Option<[usize; 3]>> =
        m.markers.iter().map(|mk| Some(["x", "y", "z"].map(|a| trial.column(&format!("{}.{a}", mk.name))).map(|c| c.unwrap_or(usize::MAX)))).map(|c| c.filter(|c| c[0] != usize::MAX)).collect();
    let mut ik = InverseKinematics::new(&system, markers.clone(), coordinates.clone());
    let mut probe = InverseKinematics::new(&system, markers, coordinates);
    let mut best_gain = 0.0f64;
    let mut q = m.default_q();
    let (mut worst_angle, mut worst_length, mut worst_rms, mut frames, mut iterations) = (0.0f64, 0.0f64, 0.0f64, 0, 0);
    for r in 0..trial.nrows() {
        let t = trial.time[r];
        if t < setup.time_range[0] - 1e-9 || t > setup.time_range[1] + 1e-9 {
            continue;
        }
        let observed: Vec<Vector3<f64>> = columns
            .iter()
            .map(|c| match c {
                Some(c) => Vector3::new(trial.row(r)[c[0]], trial.row(r)[c[1]], trial.row(r)[c[2]]),
                None => Vector3::repeat(f64::NAN),
            })
            .collect();
        let res = ik.solve(&system, &mut q, &observed);
        iterations += res.iterations;
        let g = golden.time.iter().position(|gt| (gt - t).abs() < 1e-6).unwrap_or_else(|| panic!("{case}: no golden frame at {t}"));
        for (c, label) in golden.labels.iter().enumerate() {
            let k = m.q_index(label).unwrap();
            let coord = m.coordinates().find(|x| &x.name == label).unwrap();
            let theirs = golden.row(g)[c];
            if coord.kind == CoordinateKind::Rotational {
                worst_angle = worst_angle.max((q[k].to_degrees() - theirs).abs());
            } else {
                worst_length = worst_length.max((q[k] - theirs).abs());
            }
        }
        let mut theirs_q = q.clone();
        for (c, label) in golden.labels.iter().enumerate() {
            let k = m.q_index(label).unwrap();
            let coord = m.coordinates().find(|x| &x.name == label).unwrap();
            theirs_q[k] = if coord.kind == CoordinateKind::Rotational { golden.row(g)[c].to_radians() } else { golden.row(g)[c] };
        }
        probe.max_iterations = 0;
        let theirs = probe.solve(&system, &mut theirs_q, &observed).cost;
        assert!(res.cost <= theirs * (1.0 + 1e-9), "{case} t = {t}: our objective {} above OpenSim's {theirs}", res.cost);
        best_gain = best_gain.max((theirs - res.cost) / theirs);
        let e = errors.time.iter().position(|et| (et - t).abs() < 1e-6).unwrap();
        worst_rms = worst_rms.max((res.rms - errors.row(e)[1]).abs());
        frames += 1;
    }
    eprintln!(
        "{case}: {frames} frames, {:.1} iterations per frame; vs OpenSim: angles {worst_angle:.2e} deg, translations {worst_length:.2e} m, \
         marker RMS {worst_rms:.2e} m; objective never above OpenSim's, up to {best_gain:.1e} (relative) below",
        iterations as f64 / frames as f64
    );
    assert_eq!(frames, golden.nrows(), "{case}: every OpenSim frame");
    assert!(worst_angle < angle_tol_deg && worst_length < length_tol, "{case}: {worst_angle} deg, {worst_length} m");
}

#[test]
fn gait2354_walk_matches_opensim_ik() {
    check("gait2354", "gait2354_subject01.osim", "gait2354_Setup_IK.xml", "subject01_walk1.trc", 0.2, 1e-4);
}

#[test]
fn gait10dof_walk_matches_opensim_ik() {
    check("gait10dof", "gait10dof18musc_subject01.osim", "gait10dof_Setup_IK.xml", "gait10dof_walk.trc", 0.2, 1e-4);
}
