//! OpenSim 4.6 goldens (tools/oracle/opensim_models.py) on OpenSim's example models: body
//! poses and marker positions (≤ 1e-9 m), mass matrix and gravity-only inverse dynamics
//! (≤ 1e-9 relative to max(1, |value|)) at 50 random poses each.

use motus_core::{crba, forward_kinematics_position, generalized_gravity, Data};
use motus_io::osim::{self, OsimModel};
use serde_json::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn load(golden: &Value) -> OsimModel {
    let dir = root().join("tests/models/opensim");
    let model = dir.join(golden["model"].as_str().unwrap());
    match golden["marker_set"].as_str() {
        Some(set) => osim::read_file_with_markers(&model, &dir.join(set)),
        None => osim::read_file(&model),
    }
    .unwrap_or_else(|e| panic!("{e}"))
}

fn golden(name: &str) -> Value {
    let path = root().join("tests/golden").join(format!("opensim_{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("golden file present")).expect("valid JSON")
}

fn f(x: &Value) -> f64 {
    x.as_f64().unwrap()
}

fn check_dynamics(name: &str) {
    let golden = golden(name);
    let m = load(&golden);
    let model = &m.system.model;
    let names: Vec<&str> = golden["coordinates"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    assert_eq!(names.len(), model.nv, "{name}: coordinate count");
    let idx: Vec<usize> = names.iter().map(|n| model.v_index(n).unwrap_or_else(|| panic!("{n} missing"))).collect();
    let file_order: Vec<&str> = m.system.coordinate_order.iter().map(|&k| model.v_names[k].as_str()).collect();
    assert_eq!(file_order, names, "{name}: coordinate_order is OpenSim's coordinate order");
    let mut data = Data::<f64>::new(model);
    let (mut pose_err, mut marker_err, mut m_err, mut g_err) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let poses = golden["poses"].as_array().unwrap();
    assert!(poses.len() >= 50);
    for pose in poses {
        let mut q = model.default_q();
        for (c, x) in pose["q"].as_object().unwrap() {
            q[model.q_index(c).unwrap()] = f(x);
        }
        forward_kinematics_position(model, &mut data, &q);
        for (body, g) in pose["bodies"].as_object().unwrap() {
            let b = model.body_id(body).unwrap_or_else(|| panic!("body {body}"));
            let x = &data.world_from_body[b];
            for k in 0..3 {
                pose_err = pose_err.max((x.translation[k] - f(&g["position"][k])).abs());
                for l in 0..3 {
                    pose_err = pose_err.max((x.rotation[(k, l)] - f(&g["rotation"][k][l])).abs());
                }
            }
        }
        let golden_markers = pose["markers"].as_object().unwrap();
        assert_eq!(golden_markers.len(), model.markers.len(), "{name}: marker count");
        for marker in &model.markers {
            let p = match marker.body {
                Some(b) => data.world_from_body[b].transform_point(&marker.offset),
                None => marker.offset,
            };
            let g = &golden_markers[&marker.name];
            for k in 0..3 {
                marker_err = marker_err.max((p[k] - f(&g[k])).abs());
            }
        }
        let mm = crba(model, &mut data, &q).clone();
        for i in 0..names.len() {
            for j in 0..names.len() {
                let g = f(&pose["mass_matrix"][i][j]);
                m_err = m_err.max((mm[(idx[i], idx[j])] - g).abs() / g.abs().max(1.0));
            }
        }
        let g = generalized_gravity(model, &mut data, &q).clone();
        for i in 0..names.len() {
            let r = f(&pose["gravity"][i]);
            g_err = g_err.max((g[idx[i]] - r).abs() / r.abs().max(1.0));
        }
    }
    eprintln!("{name}: body poses {pose_err:.2e}, markers {marker_err:.2e} m, M {m_err:.2e}, gravity {g_err:.2e}");
    assert!(pose_err < 1e-9, "{name}: body poses differ by {pose_err:e}");
    assert!(marker_err < 1e-9, "{name}: markers differ by {marker_err:e} m");
    assert!(m_err < 1e-9, "{name}: mass matrix differs by {m_err:e}");
    assert!(g_err < 1e-9, "{name}: gravity differs by {g_err:e}");
}

#[test]
fn arm26_kinematics_and_dynamics_match_opensim() {
    check_dynamics("arm26");
}

#[test]
fn gait2354_with_scale_markers_matches_opensim() {
    check_dynamics("gait2354");
}

#[test]
fn gait10dof18musc_kinematics_and_dynamics_match_opensim() {
    check_dynamics("gait10dof18musc");
}

#[test]
fn rajagopal2016_kinematics_and_dynamics_match_opensim() {
    check_dynamics("rajagopal2016");
}

/// Muscle-tendon lengths against OpenSim's paths (same tangent points, measured from fresh
/// positions: OpenSim 4.6's `getLength` reuses stale tangent points on multi-surface wraps,
/// see tools/oracle/opensim_models.py), and AD moment arms against central differences of
/// those lengths (h = 1e-6).
fn check_muscles(name: &str, length_tol: f64, arm_tol: f64) {
    use motus_muscle::{MomentArms, PathError};
    let golden = golden(name);
    let m = load(&golden);
    let system = &m.system;
    let model = &system.model;
    let mut ws = MomentArms::new(system);
    let mut lengths = vec![0.0; system.muscles.len()];
    let mut arms = nalgebra::DMatrix::zeros(system.muscles.len(), model.nv);
    let (mut l_err, mut fd_err, mut solver_gap, mut stale_gap) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut worst = String::new();
    let mut pairs = 0;
    for pose in golden["poses"].as_array().unwrap() {
        let mut q = model.default_q();
        for (c, x) in pose["q"].as_object().unwrap() {
            q[model.q_index(c).unwrap()] = f(x);
        }
        match ws.lengths(system, &q, &mut lengths) {
            Ok(()) => {}
            Err(e @ PathError::UnsupportedWrap { .. }) => panic!("{name}: {e}"),
            Err(e) => panic!("{name}: {e}"),
        }
        ws.moment_arms(system, &q, &mut arms).unwrap();
        for (k, muscle) in system.muscles.iter().enumerate() {
            let g = f(&pose["path_lengths"][&muscle.name]);
            l_err = l_err.max((lengths[k] - g).abs());
            stale_gap = stale_gap.max((f(&pose["muscle_lengths"][&muscle.name]) - g).abs());
            for c in 0..model.nv {
                let cname = &model.v_names[c];
                let golden_pair = &pose["moment_arms"][&muscle.name][cname];
                let (fd, solver) = if golden_pair.is_null() { (0.0, 0.0) } else { (f(&golden_pair[2]), f(&golden_pair[1])) };
                if model.joints[model.dof_body[c]].coordinates.iter().any(|x| x.name == *cname && x.locked) {
                    continue;
                }
                pairs += 1;
                let e = (arms[(k, c)] - fd).abs();
                if e > fd_err {
                    fd_err = e;
                    worst = format!("{} about {cname}: {} vs {fd}", muscle.name, arms[(k, c)]);
                }
                solver_gap = solver_gap.max((fd - solver).abs());
            }
        }
    }
    eprintln!(
        "{name}: lengths {l_err:.2e} m (OpenSim's getLength differs from its own path by up to {stale_gap:.2e} m), \
         moment arms vs FD {fd_err:.2e} m ({pairs} pairs; worst {worst}), FD vs OpenSim's MomentArmSolver up to {solver_gap:.2e} m"
    );
    assert!(l_err < length_tol, "{name}: lengths differ by {l_err:e} m");
    assert!(fd_err < arm_tol, "{name}: moment arms differ by {fd_err:e} m ({worst})");
}

#[test]
fn gait2354_muscle_paths_match_opensim() {
    check_muscles("gait2354", 1e-9, 1e-6);
}

#[test]
fn gait10dof18musc_muscle_paths_match_opensim() {
    check_muscles("gait10dof18musc", 1e-9, 1e-6);
}

#[test]
fn rajagopal2016_muscle_paths_with_cylinders_match_opensim() {
    check_muscles("rajagopal2016", 1e-6, 1e-5);
}
