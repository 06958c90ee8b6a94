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

/// An OpenSim 3.x file (joints inside bodies, `<body>` sockets, wrapped functions), read as
/// OpenSim 4.6 upgrades it.
#[test]
fn opensim_3_model_files_read_as_opensim_upgrades_them() {
    check_dynamics("leg_v3");
    check_muscles("leg_v3", 1e-9, 1e-6);
    let m = load(&golden("leg_v3"));
    assert_eq!(m.system.couplers.len(), 1, "the 3.x coordinate coupler");
    assert_eq!(m.system.actuators.len(), 1, "the 3.x coordinate actuator");
}

/// Scoped element names (`<HuntCrossleyForce::ContactParametersSet>`), a point mass, a body
/// with two zero principal moments and one breaking the triangle inequality: OpenSim 4.6
/// loads them, so does Motus, with one warning per body.
#[test]
fn degenerate_inertias_and_scoped_names_load_as_in_opensim() {
    check_dynamics("odd_mass");
    let m = load(&golden("odd_mass"));
    for (body, what) in [("rod", "degenerate"), ("toes", "degenerate"), ("flat", "triangle inequality")] {
        let hits: Vec<&String> = m.warnings.iter().filter(|w| w.contains(&format!("body[{body}]"))).collect();
        assert!(hits.len() == 1 && hits[0].contains(what), "{body}: {:?}", m.warnings);
    }
    assert!(m.unsupported.iter().any(|u| u.ends_with("HuntCrossleyForce[name=contact]")), "{:?}", m.unsupported);
}

/// A geometry-only model (every body massless): kinematics as with mass (against the
/// OpenSim golden of the massive model), one warning naming the bodies, and forward dynamics
/// refused with the singular joint named.
#[test]
fn massless_models_load_for_kinematics_and_refuse_forward_dynamics() {
    let golden = golden("odd_mass");
    let text = std::fs::read_to_string(root().join("tests/models/opensim/synthetic/odd_mass.osim")).unwrap();
    let mut massless = text.clone();
    for line in text.lines().filter(|l| l.contains("<mass>") || l.contains("<inertia>")) {
        let tag = if line.contains("<mass>") { "<mass>0</mass>" } else { "<inertia>0 0 0 0 0 0</inertia>" };
        massless = massless.replacen(line, &format!("\t\t\t\t\t{tag}"), 1);
    }
    let m = osim::parse(&massless, std::path::Path::new("massless.osim")).expect("a massless model loads");
    let leaves: Vec<&String> = m.warnings.iter().filter(|w| w.contains("massless")).collect();
    assert!(leaves.len() == 1 && leaves[0].contains("rod, toes, flat") && leaves[0].contains("forward dynamics fails"), "{:?}", m.warnings);
    let model = &m.system.model;
    let mut data = Data::<f64>::new(model);
    let mut worst = 0.0f64;
    for pose in golden["poses"].as_array().unwrap() {
        let mut q = model.default_q();
        for (c, x) in pose["q"].as_object().unwrap() {
            q[model.q_index(c).unwrap()] = f(x);
        }
        forward_kinematics_position(model, &mut data, &q);
        for marker in &model.markers {
            let p = data.world_from_body[marker.body.unwrap()].transform_point(&marker.offset);
            for k in 0..3 {
                worst = worst.max((p[k] - f(&pose["markers"][&marker.name][k])).abs());
            }
        }
    }
    assert!(worst < 1e-12, "massless kinematics differ from OpenSim's by {worst:e} m");
    let zeros = vec![0.0; model.nv];
    let err = motus_core::aba(model, &mut data, &model.default_q(), &zeros, &zeros, None).expect_err("singular");
    assert!(err.to_string().contains("singular"), "{err}");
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
fn arm26_muscle_paths_with_ellipsoids_and_cylinders_match_opensim() {
    check_muscles("arm26", 1e-9, 1e-4);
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
    check_muscles("rajagopal2016", 1e-9, 1e-6);
}

fn arm26_text() -> String {
    std::fs::read_to_string(root().join("tests/models/opensim/arm26.osim")).unwrap()
}

fn parse_error(text: &str) -> String {
    match osim::parse(text, std::path::Path::new("bad.osim")) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_osim_files_name_the_line_and_the_element() {
    let good = arm26_text();
    let e = parse_error(&good.replacen("</Body>", "</Bdy>", 1));
    assert!(e.starts_with("bad.osim:") && e.contains("malformed XML"), "{e}");
    let e = parse_error(&good.replacen("<socket_parent_frame>base_offset</socket_parent_frame>", "<socket_parent_frame>nowhere</socket_parent_frame>", 1));
    assert!(e.contains("frame 'nowhere' does not exist") && e.contains("CustomJoint[name=r_shoulder]"), "{e}");
    let e = parse_error(&good.replacen("<socket_parent>/bodyset/r_humerus</socket_parent>", "<socket_parent>/bodyset/femur</socket_parent>", 1));
    assert!(e.contains("/bodyset/femur"), "{e}");
    let e = parse_error(&good.replacen("<optimal_fiber_length>0.13400000000000001</optimal_fiber_length>", "<optimal_fiber_length>-0.134</optimal_fiber_length>", 1));
    assert!(e.contains("Thelen2003Muscle[name=TRIlong]") && e.contains("optimal_fiber_length> must be positive"), "{e}");
    let e = parse_error(&good.replacen("<wrap_object>TRI</wrap_object>", "<wrap_object>TRX</wrap_object>", 1));
    assert!(e.contains("wrap object 'TRX' does not exist"), "{e}");
    let e = parse_error(&good.replacen("<mass>1.8645719999999999</mass>", "<mass>-1</mass>", 1));
    assert!(e.contains("body[r_humerus]") && e.contains("mass"), "{e}");
    let gait = std::fs::read_to_string(root().join("tests/models/opensim/gait2354_simbody.osim")).unwrap();
    let e = parse_error(&gait.replacen("<x> -2.0944 -1.74533", "<x> -1.74533 -2.0944", 1));
    assert!(e.contains("SimmSpline") && e.contains("strictly increasing"), "{e}");
    let e = parse_error(&gait.replacen("<coordinates>knee_angle_r</coordinates>", "<coordinates>knee_angle_q</coordinates>", 1));
    assert!(e.contains("coordinate 'knee_angle_q' is not one of this joint's coordinates"), "{e}");
    let e = parse_error(r#"<?xml version="1.0"?><OpenSimDocument Version="20302"><Model name="old"/></OpenSimDocument>"#);
    assert!(e.contains("from OpenSim 3 (Version 30000) on"), "{e}");
    let v3 = std::fs::read_to_string(root().join("tests/models/opensim/synthetic/leg_v3.osim")).unwrap();
    let e = parse_error(&v3.replacen("<parent_body>pelvis</parent_body>", "<parent_body>hips</parent_body>", 1));
    assert!(e.contains("CustomJoint[name=hip]") && e.contains("parent body 'hips' does not exist"), "{e}");
    let e = parse_error(&v3.replacen("<body>foot</body>", "<body>feet</body>", 1));
    assert!(e.contains("PathPoint[name=soleus-P2]") && e.contains("frame 'feet' does not exist"), "{e}");
}

#[test]
fn empty_optional_numbers_take_their_defaults_as_in_opensim() {
    let text = arm26_text()
        .replacen("<pennation_angle_at_optimal>0.20943951</pennation_angle_at_optimal>", "<pennation_angle_at_optimal></pennation_angle_at_optimal>", 1)
        .replacen("<max_contraction_velocity>10</max_contraction_velocity>", "<max_contraction_velocity>  </max_contraction_velocity>", 1);
    let m = osim::parse(&text, std::path::Path::new("a.osim")).expect("loads");
    let tri = &m.system.muscles[m.system.muscle_index("TRIlong").expect("TRIlong")];
    assert_eq!((tri.pennation_angle_at_optimal, tri.max_contraction_velocity), (0.0, 10.0), "OpenSim's defaults");
    let e = parse_error(&arm26_text().replacen("<max_contraction_velocity>10</max_contraction_velocity>", "<max_contraction_velocity>10 11</max_contraction_velocity>", 1));
    assert!(e.contains("TRIlong") && e.contains("expected 1 numbers, got 2"), "a malformed value is still an error: {e}");
}

#[test]
fn unsupported_elements_are_listed_by_xml_path() {
    let m = osim::read_file(&root().join("tests/models/opensim/Rajagopal2016.osim")).unwrap();
    assert!(m.unsupported.is_empty(), "{:?}", m.unsupported);
    assert_eq!((m.system.couplers.len(), m.system.actuators.len(), m.system.muscles.len()), (2, 17, 80));
    let text = arm26_text().replacen(
        "<ForceSet name=\"forceset\">\n\t\t\t<objects>",
        "<ForceSet name=\"forceset\">\n\t\t\t<objects><PointActuator name=\"push\"><body>r_humerus</body></PointActuator>",
        1,
    );
    let m = osim::parse(&text, std::path::Path::new("a.osim")).unwrap();
    assert_eq!(m.unsupported, vec!["/OpenSimDocument/Model[name=arm26]/ForceSet[name=forceset]/objects/PointActuator[name=push]".to_string()]);
}

#[test]
fn truncated_and_mutated_osim_files_never_panic() {
    let good = arm26_text();
    let lines: Vec<&str> = good.lines().collect();
    let mut failures = 0;
    for cut in (0..good.len()).step_by(good.len() / 97) {
        let cut = (0..=cut).rev().find(|&c| good.is_char_boundary(c)).unwrap();
        failures += osim::parse(&good[..cut], std::path::Path::new("t.osim")).is_err() as usize;
    }
    assert!(failures > 90, "truncated files are rejected");
    for skip in (0..lines.len()).step_by(7) {
        let text: String = lines.iter().enumerate().filter(|(k, _)| *k != skip).map(|(_, l)| format!("{l}\n")).collect();
        let _ = osim::parse(&text, std::path::Path::new("m.osim"));
    }
}

/// Roller et al.'s point forces: applied to the skeleton through the body Jacobians they give the
/// generalized force `r · F` (virtual work), for every muscle whose points are fixed on their
/// bodies and whose path does not wrap (wrapped paths: see the next test).
fn check_point_forces(name: &str, tol: f64) {
    use motus_core::{rnea, Force};
    use motus_muscle::{MomentArms, PointKind};
    let golden = golden(name);
    let m = load(&golden);
    let system = &m.system;
    let model = &system.model;
    let mut ws = MomentArms::new(system);
    let mut data = Data::<f64>::new(model);
    let mut arms = nalgebra::DMatrix::zeros(system.muscles.len(), model.nv);
    let mut forces = vec![];
    let mut fext = vec![Force::<f64>::zero(); model.nbodies()];
    let zeros = vec![0.0; model.nv];
    let (mut worst, mut checked) = (0.0f64, 0);
    for pose in golden["poses"].as_array().unwrap().iter().take(10) {
        let mut q = model.default_q();
        for (c, x) in pose["q"].as_object().unwrap() {
            q[model.q_index(c).unwrap()] = f(x);
        }
        ws.moment_arms(system, &q, &mut arms).unwrap();
        let g = generalized_gravity(model, &mut data, &q).clone();
        for (k, muscle) in system.muscles.iter().enumerate() {
            if muscle.path.points.iter().any(|p| matches!(p.kind, PointKind::Moving { .. })) {
                continue;
            }
            let tension = 100.0;
            ws.point_forces(system, k, &q, tension, &mut forces).unwrap();
            forward_kinematics_position(model, &mut data, &q);
            fext.iter_mut().for_each(|w| *w = Force::zero());
            for pf in &forces {
                let Some(b) = pf.body else { continue };
                let x = &data.world_from_body[b];
                let f_body = x.rotation.transpose() * pf.force;
                let p_body = x.rotation.transpose() * (pf.point - x.translation);
                fext[b].linear += f_body;
                fext[b].angular += p_body.cross(&f_body);
            }
            let tau = rnea(model, &mut data, &q, &zeros, &zeros, Some(&fext)).clone();
            for c in 0..model.nv {
                let generalized = g[c] - tau[c];
                let e = (generalized - arms[(k, c)] * tension).abs();
                worst = worst.max(e);
            }
            checked += 1;
        }
    }
    eprintln!("{name}: point forces vs r·F over {checked} muscle poses: {worst:.2e} N·m at F = 100 N");
    assert!(checked > 0 && worst < tol, "{worst}");
}

#[test]
fn point_forces_do_the_virtual_work_of_the_tension_gait2354() {
    check_point_forces("gait2354", 1e-9);
}

/// The generalized force per newton of tension (point forces through the Jacobians, plus the
/// motion of moving points, with coordinate couplers applied) equals OpenSim's
/// MomentArmSolver on every muscle and coordinate, wrapped paths included, except
/// multi-surface wraps where OpenSim uses stale tangent points.
fn check_tension_moment_arms(name: &str) {
    use motus_muscle::MomentArms;
    let golden = golden(name);
    let m = load(&golden);
    let system = &m.system;
    let model = &system.model;
    let mut ws = MomentArms::new(system);
    let mut arms = nalgebra::DMatrix::zeros(system.muscles.len(), model.nv);
    let mut partial = arms.clone();
    let (mut worst, mut worst_ad, mut worst_multi, mut pairs) = (0.0f64, 0.0f64, 0.0f64, 0);
    for pose in golden["poses"].as_array().unwrap() {
        let mut q = model.default_q();
        for (c, x) in pose["q"].as_object().unwrap() {
            q[model.q_index(c).unwrap()] = f(x);
        }
        ws.tension_moment_arms(system, &q, &mut partial).unwrap();
        let mut lengths = vec![0.0; system.muscles.len()];
        let mut separate = vec![0.0; system.muscles.len()];
        let mut again = partial.clone();
        ws.lengths_and_tension_moment_arms(system, &q, Some(&mut lengths), &mut again).unwrap();
        ws.lengths(system, &q, &mut separate).unwrap();
        assert_eq!(lengths, separate, "{name}: lengths from the moment-arm pass");
        assert_eq!(again, partial);
        arms.copy_from(&partial);
        system.couple_moment_arms(&q, &mut arms);
        for (k, muscle) in system.muscles.iter().enumerate() {
            if muscle.path.wraps.len() > 1 {
                // OpenSim's solver uses the stale tangent points of multi-surface wraps.
                for (c, cname) in model.v_names.iter().enumerate() {
                    let g = &pose["moment_arms"][&muscle.name][cname];
                    if !g.is_null() {
                        worst_multi = worst_multi.max((arms[(k, c)] - f(&g[1])).abs());
                    }
                }
                continue;
            }
            for (c, cname) in model.v_names.iter().enumerate() {
                let g = &pose["moment_arms"][&muscle.name][cname];
                if g.is_null() {
                    continue;
                }
                pairs += 1;
                worst = worst.max((arms[(k, c)] - f(&g[1])).abs());
                worst_ad = worst_ad.max((partial[(k, c)] - f(&g[2])).abs());
            }
        }
    }
    eprintln!(
        "{name}: tension moment arms vs OpenSim's MomentArmSolver {worst:.2e} m ({pairs} pairs; multi-surface wraps {worst_multi:.2e} m); vs -dl/dq up to {worst_ad:.2e} m"
    );
    assert!(pairs > 100 && worst < 1e-9, "{worst}");
}

#[test]
fn tension_moment_arms_match_opensim_moment_arm_solver() {
    for name in ["arm26", "gait2354", "gait10dof18musc", "rajagopal2016"] {
        check_tension_moment_arms(name);
    }
}

#[test]
fn osim_models_round_trip_through_the_motus_format() {
    for name in ["arm26", "gait2354", "gait10dof18musc", "rajagopal2016"] {
        let m = load(&golden(name));
        let text = motus_io::model_toml::system_to_string(&m.system);
        let back = motus_io::model_toml::read_system_str(&text, std::path::Path::new("round.toml")).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(back, m.system, "{name}: write then read gives the same model, muscles and wraps");
        assert_eq!(motus_io::model_toml::system_to_string(&back), text, "{name}: writing is idempotent");
    }
}

#[test]
fn anatomy_matrix_equals_minus_dl_dq_on_straight_paths() {
    use motus_muscle::{MomentArms, PointKind};
    for name in ["gait2354", "gait10dof18musc"] {
        let golden = golden(name);
        let m = load(&golden);
        let system = &m.system;
        let model = &system.model;
        let mut ws = MomentArms::new(system);
        let mut a = nalgebra::DMatrix::zeros(system.muscles.len(), model.nv);
        let mut r = a.clone();
        let (mut worst, mut entries) = (0.0f64, 0);
        for pose in golden["poses"].as_array().unwrap() {
            let mut q = model.default_q();
            for (c, x) in pose["q"].as_object().unwrap() {
                q[model.q_index(c).unwrap()] = f(x);
            }
            ws.anatomy_matrix(system, &q, &mut a).unwrap();
            ws.moment_arms(system, &q, &mut r).unwrap();
            for (k, muscle) in system.muscles.iter().enumerate() {
                if muscle.path.points.iter().any(|p| matches!(p.kind, PointKind::Moving { .. })) {
                    continue;
                }
                for c in 0..model.nv {
                    let pure_rotation = match &model.joints[model.dof_body[c]].kind {
                        motus_core::JointKind::Revolute { .. } => true,
                        motus_core::JointKind::Custom(j) => {
                            j.translations.iter().all(|t| t.coordinate.is_none()) && !j.rotations.is_empty()
                        }
                        _ => false,
                    };
                    if pure_rotation {
                        worst = worst.max((a[(k, c)] - r[(k, c)]).abs());
                        entries += (r[(k, c)] != 0.0) as usize;
                    }
                }
            }
        }
        eprintln!("{name}: anatomy matrix vs -dl/dq on rotational joints: {worst:.2e} m over {entries} non-zero entries");
        assert!(entries > 100 && worst < 1e-12, "{worst}");
    }
}

/// Every coordinate's motion type as OpenSim 4.6 gives it (tools/oracle/opensim_motion_types.py):
/// rotational, translational, or coupled (a first transform axis that is not linear with slope ±1).
#[test]
fn coordinate_motion_types_are_opensims() {
    use motus_core::CoordinateKind;
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root().join("tests/golden/opensim_motion_types.json")).unwrap()).unwrap();
    let mut checked = 0;
    for (file, types) in golden["models"].as_object().unwrap() {
        let m = osim::read_file(&root().join("tests/models/opensim").join(file)).unwrap_or_else(|e| panic!("{e}"));
        for (name, kind) in types.as_object().unwrap() {
            let c = m.system.model.coordinates().find(|c| c.name == *name).unwrap_or_else(|| panic!("{file}: {name}"));
            let ours = match c.kind {
                CoordinateKind::Rotational => "rotational",
                CoordinateKind::Translational => "translational",
                CoordinateKind::Coupled => "coupled",
                CoordinateKind::Other => "other",
            };
            assert_eq!(ours, kind.as_str().unwrap(), "{file}: {name}");
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} coordinates");
}

/// Velocity terms on OpenSim's joints (custom joints whose axes turn with spline functions,
/// such as Rajagopal's walker knee): the bias forces minus gravity equal the Lagrangian
/// `c(q, q̇) = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q`, with M's derivatives by central differences.
#[test]
fn velocity_terms_on_opensim_joints_equal_the_lagrangian() {
    for name in ["rajagopal2016", "gait2354", "leg_v3"] {
        let golden = golden(name);
        let m = load(&golden);
        let model = &m.system.model;
        let mut data = Data::<f64>::new(model);
        let pose = &golden["poses"][3];
        let mut q = model.default_q();
        for (c, x) in pose["q"].as_object().unwrap() {
            q[model.q_index(c).unwrap()] = f(x);
        }
        let qd: Vec<f64> = (0..model.nv).map(|k| 0.8 * ((k as f64) * 1.7).sin()).collect();
        let zero = vec![0.0; model.nv];
        let bias = nalgebra::DVector::from_column_slice(motus_core::nonlinear_effects(model, &mut data, &q, &qd).as_slice());
        let g = generalized_gravity(model, &mut data, &q).clone();
        let ours = bias - g;
        let h = 1e-6;
        let mass = |q: &[f64], data: &mut Data<f64>| crba(model, data, q).clone();
        let mut mdot = nalgebra::DMatrix::zeros(model.nv, model.nv);
        let mut grad = nalgebra::DVector::zeros(model.nv);
        let qdv = nalgebra::DVector::from_column_slice(&qd);
        for k in 0..model.nv {
            let (mut up, mut down) = (q.clone(), q.clone());
            up[k] += h;
            down[k] -= h;
            let dm = (mass(&up, &mut data) - mass(&down, &mut data)) / (2.0 * h);
            mdot += &dm * qd[k];
            grad[k] = 0.5 * qdv.dot(&(&dm * &qdv));
        }
        let lagrange = &mdot * &qdv - grad;
        let worst = (&ours - &lagrange).abs().max() / lagrange.abs().max().max(1.0);
        eprintln!("{name}: velocity terms vs the Lagrangian {worst:.2e} (relative)");
        assert!(worst < 1e-6, "{name}: {worst:e}");
        let _ = zero;
    }
}

/// OpenSim reads `<NaturalCubicSpline>` as an old name of `SimmSpline` (a knee translation
/// here), and so must Motus: the natural spline through the same knots differs by up to
/// 0.9 mm.
#[test]
fn natural_cubic_spline_elements_are_read_as_opensim_reads_them() {
    check_dynamics("natural_spline");
}
