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

/// The setup's applied marker tasks that name a model marker.
fn marker_tasks(setup: &motus_io::setup::IkSetup, m: &motus_core::Model) -> Vec<MarkerTask> {
    setup
        .marker_tasks
        .iter()
        .filter(|t| t.apply && t.weight > 0.0)
        .filter_map(|t| m.markers.iter().position(|mk| mk.name == t.name).map(|marker| MarkerTask { marker, weight: t.weight }))
        .collect()
}

/// Per-coordinate RMS differences (deg for rotations, m for translations) of a solved motion
/// against a pipeline's OutputReference motion, on frames at the same time (within 1 ms).
fn against_reference(solved: &[(f64, Vec<f64>)], labels: &[String], reference: &str) -> Vec<(String, f64)> {
    let r = read_table(&root().join("tests/data/opensim").join(reference)).unwrap();
    labels
        .iter()
        .enumerate()
        .filter_map(|(k, l)| {
            let c = r.column(l)?;
            let d: Vec<f64> = solved
                .iter()
                .filter_map(|(t, q)| r.time.iter().position(|rt| (rt - t).abs() < 1e-3).map(|row| q[k] - r.row(row)[c]))
                .collect();
            Some((l.clone(), (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt()))
        })
        .collect()
}

fn check(case: &str, model: &str, setup: &str, trc: &str, reference: &str, angle_tol_deg: f64, length_tol: f64) {
    let setup = read_ik_setup(&root().join("tests/data/opensim").join(setup)).unwrap();
    let system = motus_io::osim::read_file(&root().join("tests/models/opensim").join(model)).unwrap().system;
    let m = &system.model;
    let trial = read_table(&root().join("tests/data/opensim").join(trc)).unwrap();
    let golden = read_table(&root().join(format!("tests/golden/opensim_ik_{case}.mot"))).unwrap();
    let errors = read_table(&root().join(format!("tests/golden/opensim_ik_{case}_marker_errors.sto"))).unwrap();
    let markers = marker_tasks(&setup, m);
    let coordinates: Vec<CoordinateTask> = setup
        .coordinate_tasks
        .iter()
        .filter(|t| t.apply && t.weight > 0.0)
        .filter_map(|t| {
            let v = m.v_index(&t.name)?;
            let c = m.coordinates().find(|c| c.name == t.name)?;
            let target = match t.value {
                CoordinateValue::Default => c.default,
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
    let mut solved = vec![];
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
        solved.push((
            t,
            golden
                .labels
                .iter()
                .map(|l| {
                    let x = q[m.q_index(l).unwrap()];
                    if m.coordinates().find(|c| &c.name == l).unwrap().kind == CoordinateKind::Rotational { x.to_degrees() } else { x }
                })
                .collect::<Vec<f64>>(),
        ));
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
    let rms = against_reference(&solved, &golden.labels, reference);
    assert_eq!(rms.len(), golden.labels.len(), "{case}: every coordinate in {reference}");
    let worst = rms.iter().fold(("", 0.0f64), |w, (l, e)| if *e > w.1 { (l.as_str(), *e) } else { w });
    eprintln!("{case}: largest RMS against {reference}: {} {:.3}", worst.0, worst.1);
    for (label, e) in &rms {
        let translation = m.coordinates().find(|c| &c.name == label).unwrap().kind != CoordinateKind::Rotational;
        assert!(if translation { *e < 5e-4 } else { *e < 0.5 }, "{case} {label}: RMS {e} against the OutputReference IK");
    }
    assert!(worst_angle < angle_tol_deg && worst_length < length_tol, "{case}: {worst_angle} deg, {worst_length} m");
}

#[test]
fn gait2354_walk_matches_opensim_ik_and_the_output_reference() {
    check("gait2354", "gait2354_subject01.osim", "gait2354_Setup_IK.xml", "subject01_walk1.trc", "subject01_walk1_ik.mot", 0.2, 1e-4);
}

#[test]
fn gait10dof_walk_matches_opensim_ik_and_the_output_reference() {
    check("gait10dof", "gait10dof18musc_subject01.osim", "gait10dof_Setup_IK.xml", "gait10dof_walk.trc", "gait10dof_walk_ik.mot", 0.2, 1e-4);
}

#[test]
fn clamped_coordinates_stay_in_their_range() {
    let mut system = motus_io::osim::read_file(&root().join("tests/models/opensim/gait10dof18musc_subject01.osim")).unwrap().system;
    let setup = read_ik_setup(&root().join("tests/data/opensim/gait10dof_Setup_IK.xml")).unwrap();
    let trial = read_table(&root().join("tests/data/opensim/gait10dof_walk.trc")).unwrap();
    let range = [-0.3, 0.1];
    for j in &mut system.model.joints {
        for c in &mut j.coordinates {
            if c.name == "knee_angle_r" {
                c.range = range;
                c.clamped = true;
            }
        }
    }
    let m = &system.model;
    let k = m.q_index("knee_angle_r").unwrap();
    let markers = marker_tasks(&setup, m);
    let mut bounded = InverseKinematics::new(&system, markers.clone(), vec![]);
    let mut free = InverseKinematics::new(&system, markers, vec![]);
    free.bounds.clear();
    let (mut q, mut p) = (m.default_q(), m.default_q());
    let mut at_bound = 0;
    for r in (0..trial.nrows()).step_by(5) {
        let observed: Vec<Vector3<f64>> = m
            .markers
            .iter()
            .map(|mk| match ["x", "y", "z"].map(|a| trial.column(&format!("{}.{a}", mk.name))) {
                [Some(x), Some(y), Some(z)] => Vector3::new(trial.row(r)[x], trial.row(r)[y], trial.row(r)[z]),
                _ => Vector3::repeat(f64::NAN),
            })
            .collect();
        let with = bounded.solve(&system, &mut q, &observed);
        let without = free.solve(&system, &mut p, &observed);
        assert!(q[k] >= range[0] - 1e-12 && q[k] <= range[1] + 1e-12, "knee {} outside {range:?}", q[k]);
        assert!(with.cost >= without.cost * (1.0 - 1e-9), "a bound cannot lower the objective");
        if p[k] < range[0] {
            at_bound += 1;
            assert!((q[k] - range[0]).abs() < 1e-9, "the bounded solution sits on the bound: {}", q[k]);
        }
    }
    assert!(at_bound > 5, "frames where the free knee leaves the range: {at_bound}");
}
