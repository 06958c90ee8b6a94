//! `.osim` export against OpenSim 4.6 (tools/oracle/opensim_export.py): OpenSim loads the
//! file Motus writes for each built-in model, a URDF, Motus TOML files and OpenSim files
//! written back, and gives the same body poses, marker positions (1e-9 m), mass matrix (1e-9
//! relative to max(1, |M|)) and muscle path lengths (1e-9 m) as Motus on the original model.
//!
//! Quaternion joints are written as OpenSim's FreeJoint and BallJoint: their coordinates are
//! x-y-z body-fixed angles and their speeds angular and linear velocities in the parent
//! joint frame, so the test maps OpenSim's pose to Motus's quaternion and compares
//! `Jᵀ M J`, with `J` taking OpenSim's speeds to Motus's (child-frame) velocities.

use motus_core::spatial::rotation_xyz_body;
use motus_core::{crba, forward_kinematics_position, Data, JointModel};
use motus_muscle::MomentArms;
use nalgebra::{DMatrix, UnitQuaternion};
use serde_json::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn f(x: &Value) -> f64 {
    x.as_f64().unwrap()
}

fn check(name: &str) {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root().join(format!("tests/golden/opensim_export_{name}.json"))).unwrap()).unwrap();
    let source = golden["model"].as_str().unwrap();
    let spec = if source.starts_with("builtin:") { source.to_string() } else { root().join(source).to_string_lossy().into_owned() };
    let loaded = motus_io::load_system(&spec).unwrap_or_else(|e| panic!("{e}"));
    let system = loaded.system;
    let export = motus_io::osim_write::to_string_with(&system, source, &loaded.meshes);
    assert_eq!(
        motus_io::osim_write::fingerprint(&export.text),
        golden["fnv1a64"].as_str().unwrap(),
        "{name}: the .osim text changed since OpenSim checked it; run tools/oracle/opensim_export.py {name}"
    );
    let model = &system.model;
    let names: Vec<&str> = golden["coordinates"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    let mut data = Data::<f64>::new(model);
    let mut ws = MomentArms::new(&system);
    let mut lengths = vec![0.0; system.muscles.len()];
    let (mut pose_err, mut marker_err, mut m_err, mut l_err) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for pose in golden["poses"].as_array().unwrap() {
        let value = |n: &str| f(&pose["q"][n]);
        let mut q = model.default_q();
        let mut jac = DMatrix::<f64>::zeros(model.nv, names.len());
        let column = |n: String| names.iter().position(|c| *c == n).unwrap_or_else(|| panic!("{name}: OpenSim has no coordinate {n}"));
        for j in &model.joints {
            match &j.model {
                JointModel::Free | JointModel::Spherical => {
                    let angles = [value(&format!("{}_rx", j.name)), value(&format!("{}_ry", j.name)), value(&format!("{}_rz", j.name))];
                    let r = rotation_xyz_body(&angles);
                    let quat = UnitQuaternion::from_matrix(&r);
                    q[j.idx_q..j.idx_q + 4].copy_from_slice(&[quat.w, quat.i, quat.j, quat.k]);
                    let mut blocks = vec![("r", 0)];
                    if matches!(j.model, JointModel::Free) {
                        for (k, axis) in ["tx", "ty", "tz"].iter().enumerate() {
                            q[j.idx_q + 4 + k] = value(&format!("{}_{axis}", j.name));
                        }
                        blocks.push(("t", 3));
                    }
                    for (prefix, offset) in blocks {
                        for (c, axis) in ["x", "y", "z"].iter().enumerate() {
                            let col = column(format!("{}_{prefix}{axis}", j.name));
                            for row in 0..3 {
                                jac[(j.idx_v + offset + row, col)] = r[(c, row)];
                            }
                        }
                    }
                }
                _ => {
                    for (k, c) in j.coordinates.iter().enumerate() {
                        q[j.idx_q + k] = value(&c.name);
                        jac[(j.idx_v + k, column(c.name.clone()))] = 1.0;
                    }
                }
            }
        }
        forward_kinematics_position(model, &mut data, &q);
        for (body, g) in pose["bodies"].as_object().unwrap() {
            let x = &data.world_from_body[model.body_id(body).unwrap_or_else(|| panic!("{name}: body {body}"))];
            for k in 0..3 {
                pose_err = pose_err.max((x.translation[k] - f(&g["position"][k])).abs());
                for l in 0..3 {
                    pose_err = pose_err.max((x.rotation[(k, l)] - f(&g["rotation"][k][l])).abs());
                }
            }
        }
        assert_eq!(pose["markers"].as_object().unwrap().len(), model.markers.len(), "{name}: marker count");
        for m in &model.markers {
            let p = m.body.map_or(m.offset, |b| data.world_from_body[b].transform_point(&m.offset));
            for k in 0..3 {
                marker_err = marker_err.max((p[k] - f(&pose["markers"][&m.name][k])).abs());
            }
        }
        let mapped = jac.transpose() * crba(model, &mut data, &q) * &jac;
        for i in 0..names.len() {
            for j in 0..names.len() {
                let g = f(&pose["mass_matrix"][i][j]);
                m_err = m_err.max((mapped[(i, j)] - g).abs() / g.abs().max(1.0));
            }
        }
        ws.lengths(&system, &q, &mut lengths).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(pose["path_lengths"].as_object().unwrap().len(), system.muscles.len(), "{name}: muscle count");
        for (k, m) in system.muscles.iter().enumerate() {
            l_err = l_err.max((lengths[k] - f(&pose["path_lengths"][&m.name])).abs());
        }
    }
    eprintln!("{name}: body poses {pose_err:.1e}, markers {marker_err:.1e} m, M {m_err:.1e}, muscle lengths {l_err:.1e} m");
    read_back(name, &golden, &export.text);
    assert!(pose_err < 1e-9, "{name}: body poses differ by {pose_err:e}");
    assert!(marker_err < 1e-9, "{name}: markers differ by {marker_err:e} m");
    assert!(m_err < 1e-9, "{name}: mass matrix differs by {m_err:e}");
    assert!(l_err < 1e-9, "{name}: muscle lengths differ by {l_err:e} m");
}

/// Motus reads its own `.osim` file back as OpenSim reads it: the same poses, mass matrix and
/// muscle lengths at OpenSim's coordinates, with no mapping. Quaternion joints come back as
/// x-y-z angle joints whose speeds are the angle rates (OpenSim's are angular velocities), so
/// their mass matrix is compared only through the export above.
fn read_back(name: &str, golden: &Value, text: &str) {
    let read = motus_io::osim::parse(text, std::path::Path::new(&format!("{name}.osim"))).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(read.unsupported.is_empty(), "{name}: {:?}", read.unsupported);
    let system = &read.system;
    let model = &system.model;
    let names: Vec<&str> = golden["coordinates"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    let order: Vec<&str> = system.coordinate_order.iter().map(|&k| model.v_names[k].as_str()).collect();
    assert_eq!(order, names, "{name}: coordinate order");
    let mut data = Data::<f64>::new(model);
    let mut ws = MomentArms::new(system);
    let mut lengths = vec![0.0; system.muscles.len()];
    let mut err = 0.0f64;
    for pose in golden["poses"].as_array().unwrap() {
        let mut q = model.default_q();
        for (c, x) in pose["q"].as_object().unwrap() {
            q[model.q_index(c).unwrap()] = f(x);
        }
        forward_kinematics_position(model, &mut data, &q);
        for (body, g) in pose["bodies"].as_object().unwrap() {
            let x = &data.world_from_body[model.body_id(body).unwrap()];
            for k in 0..3 {
                err = err.max((x.translation[k] - f(&g["position"][k])).abs());
            }
        }
        let mm = crba(model, &mut data, &q).clone();
        let angle_rates = text.contains("<FreeJoint") || text.contains("<BallJoint");
        for (i, a) in names.iter().enumerate().filter(|_| !angle_rates) {
            for (j, b) in names.iter().enumerate() {
                let g = f(&pose["mass_matrix"][i][j]);
                err = err.max((mm[(model.v_index(a).unwrap(), model.v_index(b).unwrap())] - g).abs() / g.abs().max(1.0));
            }
        }
        ws.lengths(system, &q, &mut lengths).unwrap();
        for (k, m) in system.muscles.iter().enumerate() {
            err = err.max((lengths[k] - f(&pose["path_lengths"][&m.name])).abs());
        }
    }
    assert!(err < 1e-9, "{name}: read back, the model differs from OpenSim's reading by {err:e}");
}

#[test]
fn built_in_models_written_as_osim_match_opensim() {
    for name in ["arm2", "arm5", "human40", "human40_hill", "driver", "shoulder11"] {
        check(name);
    }
}

#[test]
fn urdf_and_toml_models_written_as_osim_match_opensim() {
    for name in ["arm7_urdf", "custom_knee_toml", "tree30_toml"] {
        check(name);
    }
}

#[test]
fn opensim_models_written_back_match_opensim() {
    for name in ["arm26", "gait2354", "rajagopal2016", "leg_v3"] {
        check(name);
    }
}

/// Display meshes go with the model: every mesh the source attaches to a body or to ground is
/// written on the same frame with the same file and scale factors.
#[test]
fn written_models_keep_their_meshes() {
    for source in ["tests/models/opensim/arm26.osim", "tests/models/opensim/Rajagopal2016.osim"] {
        let spec = root().join(source).to_string_lossy().into_owned();
        let loaded = motus_io::load_system(&spec).unwrap();
        let (system, meshes) = (loaded.system, loaded.meshes);
        assert!(meshes.len() > 20, "{source}");
        assert_eq!(meshes, motus_io::geometry::attached_meshes(std::path::Path::new(&spec)).unwrap(), "{source}: read with the model as on their own");
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("written.osim");
        let warnings = motus_io::osim_write::write_file(&system, source, &meshes, &out).unwrap();
        assert!(warnings.iter().all(|w| !w.contains("mesh")), "{warnings:?}");
        let key = |m: &motus_io::geometry::MeshRef| (m.body.clone(), m.name.clone(), m.file.clone());
        let (mut theirs, mut ours) = (meshes.clone(), motus_io::geometry::attached_meshes(&out).unwrap());
        theirs.sort_by_key(key);
        ours.sort_by_key(key);
        assert_eq!(ours, theirs, "{source}");
    }
}
