//! `motus scale` against OpenSim 4.6's ScaleTool (tools/oracle/opensim_scale.py) on the
//! Gait2354 pipeline's own setup and on a Gait10dof18musc setup with non-uniform and manual
//! scales: measurement factors, the scaled model (masses, centres of mass, inertias, muscle
//! fiber and tendon slack lengths, markers, body poses), the final model's mass matrix, the
//! static pose and the placed markers, and OpenSim's reading of the model Motus writes.
//!
//! On muscles over several wrap surfaces (Rajagopal's gastrocnemii) OpenSim scales the fiber
//! and tendon slack lengths by a path-length ratio measured with stale tangent points (see
//! tools/oracle/opensim_models.py's `path_length`); there the test compares with the ratio
//! of OpenSim's own paths measured with fresh tangent points, and reports the gap.
//!
//! The static pose is compared with OpenSim's marker placement solved to convergence (the
//! oracle's `converged_placement`): the ScaleTool's own run stops short of the least-squares
//! minimum (by up to 0.085 rad and 1.5 cm on placed markers here; its objective is higher than
//! at Motus's pose), so its output is only checked to that looseness. OpenSim's converged
//! solution keeps clamped coordinates about 3e-6 rad inside their bounds, where Motus's
//! active-set steps put them on the bound: the pose is compared to 1e-5.

use motus_analysis::tools::{scale_tool, ScaleOverrides};
use motus_core::{crba, forward_kinematics_position, Cancel, Data, Silent};
use motus_io::results::ResultFile;
use motus_muscle::Musculoskeletal;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn f(x: &Value) -> f64 {
    x.as_f64().unwrap()
}

struct Run {
    golden: Value,
    texts: Vec<(String, String)>,
    tables: Vec<(String, motus_io::table::Table)>,
    lines: Vec<String>,
}

impl Run {
    fn text(&self, name: &str) -> &str {
        &self.texts.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name} not written")).1
    }
    fn model(&self, name: &str) -> Musculoskeletal {
        motus_io::osim::parse(self.text(name), Path::new(name)).unwrap_or_else(|e| panic!("{e}")).system
    }
}

fn run(case: &str, scaled_only: &str, final_model: &str) -> Run {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(root().join(format!("tests/golden/opensim_scale_{case}.json"))).unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let overrides = ScaleOverrides { model: Some(root().join("tests/models/opensim").join(golden["model"].as_str().unwrap())), results: Some(dir.path().to_path_buf()) };
    let setup = root().join("tests/data/opensim/scale").join(golden["setup"].as_str().unwrap());
    let outcome = scale_tool(&setup, &overrides, &mut Silent, &Cancel::default()).unwrap_or_else(|e| panic!("{case}: {e:#}"));
    let (mut texts, mut tables) = (vec![], vec![]);
    for (p, f) in outcome.files {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        match f {
            ResultFile::Text(t) => texts.push((name, t)),
            ResultFile::Table(t) => tables.push((name, t)),
        }
    }
    let r = Run { golden, texts, tables, lines: outcome.lines };
    r.text(scaled_only);
    r.text(final_model);
    r
}

fn pose_q(model: &motus_core::Model, pose: &Value) -> Vec<f64> {
    let mut q = model.default_q();
    for (c, x) in pose.as_object().unwrap() {
        q[model.q_index(c).unwrap()] = f(x);
    }
    q
}

fn check(case: &str, [scaled_only, scale_set_file, final_model, static_file]: [&str; 4]) {
    let r = run(case, scaled_only, final_model);
    let g = &r.golden;
    // Measurement factors, at OpenSim's full precision.
    for (name, factor) in g["measurements"].as_object().unwrap() {
        let line = r.lines.iter().find(|l| l.starts_with(&format!("measurement {name}:"))).unwrap_or_else(|| panic!("{case}: {name} not measured"));
        let ours: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
        assert!((ours - f(factor)).abs() < 1e-6, "{case}: {name} {ours} vs {factor}");
    }
    let scale_set = r.text(scale_set_file).to_string();
    let mut factor_err = 0.0f64;
    let bodies: Vec<&str> = g["scaled_only"]["bodies"].as_object().unwrap().keys().map(String::as_str).chain(["ground"]).collect();
    for (body, factors) in g["scale_set"].as_object().unwrap().iter().filter(|(b, _)| bodies.contains(&b.as_str())) {
        let at = scale_set.find(&format!("<segment>{body}</segment>")).unwrap_or_else(|| panic!("{case}: {body} not in the scale set"));
        let scales = &scale_set[..at].rsplit("<scales>").next().unwrap();
        let ours: Vec<f64> = scales.split("</scales>").next().unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect();
        for k in 0..3 {
            factor_err = factor_err.max((ours[k] - f(&factors[k])).abs() / f(&factors[k]));
        }
    }
    // The scaled model before marker placement.
    let scaled = r.model(scaled_only);
    let model = &scaled.model;
    let (mut mass_err, mut com_err, mut inertia_err, mut fiber_err, mut marker_err, mut pose_err) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (name, b) in g["scaled_only"]["bodies"].as_object().unwrap() {
        let ours = &model.bodies[model.body_id(name).unwrap()];
        mass_err = mass_err.max((ours.mass - f(&b["mass"])).abs() / f(&b["mass"]).max(1e-12));
        let i = &ours.inertia_com;
        let mine = [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]];
        let largest = (0..3).map(|k| f(&b["inertia"][k]).abs()).fold(1e-12, f64::max);
        for k in 0..6 {
            inertia_err = inertia_err.max((mine[k] - f(&b["inertia"][k])).abs() / largest);
        }
        for k in 0..3 {
            com_err = com_err.max((ours.com[k] - f(&b["com"][k])).abs());
        }
    }
    let mut stale_gap = 0.0f64;
    for (name, lengths) in g["scaled_only"]["muscles"].as_object().unwrap() {
        let m = scaled.muscles.iter().find(|m| &m.name == name).unwrap();
        let theirs = if m.path.wraps.len() > 1 {
            let ratio = f(&g["fresh_length_ratios"][name]);
            let generic = &g["generic_muscles"][name];
            let fresh = [f(&generic[0]) * ratio, f(&generic[1]) * ratio];
            stale_gap = stale_gap.max((fresh[0] - f(&lengths[0])).abs()).max((fresh[1] - f(&lengths[1])).abs());
            fresh
        } else {
            [f(&lengths[0]), f(&lengths[1])]
        };
        fiber_err = fiber_err.max((m.optimal_fiber_length - theirs[0]).abs()).max((m.tendon_slack_length - theirs[1]).abs());
    }
    for (name, mk) in g["scaled_only"]["markers"].as_object().unwrap() {
        let ours = model.markers.iter().find(|m| &m.name == name).unwrap();
        for k in 0..3 {
            marker_err = marker_err.max((ours.offset[k] - f(&mk["location"][k])).abs());
        }
    }
    let mut data = Data::<f64>::new(model);
    for (pose, bodies) in g["poses"].as_array().unwrap().iter().zip(g["scaled_only_bodies"].as_array().unwrap()) {
        forward_kinematics_position(model, &mut data, &pose_q(model, pose));
        for (body, x) in bodies.as_object().unwrap() {
            let ours = &data.world_from_body[model.body_id(body).unwrap()];
            for k in 0..3 {
                pose_err = pose_err.max((ours.translation[k] - f(&x["position"][k])).abs());
                for l in 0..3 {
                    pose_err = pose_err.max((ours.rotation[(k, l)] - f(&x["rotation"][k][l])).abs());
                }
            }
        }
    }
    eprintln!(
        "{case}: scale set {factor_err:.1e}, masses {mass_err:.1e}, com {com_err:.1e} m, inertias {inertia_err:.1e}, fiber/slack lengths {fiber_err:.1e} m (OpenSim's own on paths over several wrap surfaces differ from the fresh-path ratio by {stale_gap:.1e} m), markers {marker_err:.1e} m, body poses {pose_err:.1e}"
    );
    assert!(factor_err < 5e-6, "{case}: scale factors differ from OpenSim's six-digit scale set by {factor_err:e}");
    assert!(mass_err < 1e-9 && com_err < 1e-9 && inertia_err < 1e-9, "{case}: masses {mass_err:e}, com {com_err:e}, inertias {inertia_err:e}");
    assert!(fiber_err < 1e-9, "{case}: optimal fiber / tendon slack lengths differ by {fiber_err:e} m");
    assert!(marker_err < 1e-9 && pose_err < 1e-9, "{case}: markers {marker_err:e} m, body poses {pose_err:e}");

    // The final model: mass matrix, static pose, placed markers.
    let placed = r.model(final_model);
    let model = &placed.model;
    let names: Vec<&str> = g["coordinates"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    let mut data = Data::<f64>::new(model);
    let mut m_err = 0.0f64;
    for (pose, mm) in g["poses"].as_array().unwrap().iter().zip(g["mass_matrix"].as_array().unwrap()) {
        let ours = crba(model, &mut data, &pose_q(model, pose)).clone();
        for (i, a) in names.iter().enumerate() {
            for (j, b) in names.iter().enumerate() {
                let theirs = f(&mm[i][j]);
                m_err = m_err.max((ours[(model.v_index(a).unwrap(), model.v_index(b).unwrap())] - theirs).abs() / theirs.abs().max(1.0));
            }
        }
    }
    assert!(m_err < 1e-9, "{case}: the scaled mass matrix differs by {m_err:e}");
    // Display meshes: the generic model's, their scale factors times their bodies' (OpenSim's
    // Frame::scaleAttachedGeometry), in both written models.
    for (file, key) in [(scaled_only, "scaled_only"), (final_model, "final")] {
        let path = tempfile::NamedTempFile::new().unwrap();
        std::fs::write(path.path(), r.text(file)).unwrap();
        let mut ours = motus_io::geometry::attached_meshes(path.path()).unwrap();
        ours.sort_by(|a, b| (&a.body, &a.file).cmp(&(&b.body, &b.file)));
        let mut theirs = g["meshes"][key].as_array().unwrap().clone();
        theirs.sort_by(|a, b| (a[0].as_str(), a[1].as_str()).cmp(&(b[0].as_str(), b[1].as_str())));
        assert_eq!(ours.len(), theirs.len(), "{case}: {file} meshes");
        let mut err = 0.0f64;
        for (m, t) in ours.iter().zip(theirs) {
            assert_eq!((m.body.as_deref(), m.file.as_str()), (t[0].as_str(), t[1].as_str().unwrap()), "{case}: {file}");
            for k in 0..3 {
                err = err.max((m.scale[k] - f(&t[2][k])).abs() / f(&t[2][k]));
            }
        }
        assert!(err < 1e-12, "{case}: {file} mesh scale factors differ by {err:e}");
    }
    let motus = &g["motus"];
    std::fs::write(format!("/tmp/scale_{case}_{}.osim", std::env::var("TAG").unwrap_or_default()), r.text(final_model)).unwrap();
    assert_eq!(motus_io::osim_write::fingerprint(r.text(final_model)), motus["fnv1a64"].as_str().unwrap(), "{case}: the written model changed since OpenSim read it; run tools/oracle/opensim_scale.py");
    let mut written_err = 0.0f64;
    for (mine, theirs) in motus["mass_matrix"].as_array().unwrap().iter().zip(g["mass_matrix"].as_array().unwrap()) {
        for i in 0..names.len() {
            for j in 0..names.len() {
                written_err = written_err.max((f(&mine[i][j]) - f(&theirs[i][j])).abs() / f(&theirs[i][j]).abs().max(1.0));
            }
        }
    }
    assert!(written_err < 1e-9, "{case}: OpenSim's mass matrix of the model Motus wrote differs from its own scaled model's by {written_err:e}");
    let static_pose = &r.tables.iter().find(|(n, _)| n == static_file).unwrap().1;
    let pose_gap = |reference: &Value| -> f64 {
        let mut err = 0.0f64;
        for (name, value) in reference.as_object().unwrap() {
            let c = static_pose.labels.iter().position(|l| l.ends_with(&format!("/{name}/value"))).unwrap_or_else(|| panic!("{case}: {name} not in the static pose"));
            err = err.max((static_pose.row(0)[c] - f(value)).abs());
        }
        err
    };
    let marker_gap = |reference: &Value, nested: bool| -> f64 {
        assert_eq!(model.markers.len(), reference.as_object().unwrap().len(), "{case}: the markers the trial lacks are removed, as OpenSim removes them");
        let mut err = 0.0f64;
        for (name, mk) in reference.as_object().unwrap() {
            let ours = model.markers.iter().find(|m| &m.name == name).unwrap_or_else(|| panic!("{case}: marker {name} missing"));
            let location = if nested {
                assert_eq!(model.bodies[ours.body.unwrap()].name, mk["body"].as_str().unwrap(), "{case}: {name}'s body");
                &mk["location"]
            } else {
                mk
            };
            err = err.max((ours.offset - nalgebra::Vector3::from_fn(|k, _| f(&location[k]))).norm());
        }
        err
    };
    let (q_err, placed_err) = (pose_gap(&g["converged"]["static_pose"]), marker_gap(&g["converged"]["markers"], false));
    let (q_gap, placed_gap) = (pose_gap(&g["static_pose"]), marker_gap(&g["final"]["markers"], true));
    eprintln!(
        "{case}: final mass matrix {m_err:.1e}, the written file read by OpenSim {written_err:.1e}; against OpenSim's placement solved to convergence: static pose {q_err:.1e}, placed markers {placed_err:.1e} m; against the ScaleTool's default accuracy: {q_gap:.1e}, {placed_gap:.1e} m"
    );
    assert!(q_err < 1e-5 && placed_err < 1e-6, "{case}: static pose {q_err:e}, placed markers {placed_err:e} m from OpenSim's converged placement");
    assert!(q_gap < 0.1 && placed_gap < 0.02, "{case}: static pose {q_gap:e}, placed markers {placed_gap:e} m from OpenSim's ScaleTool output");
}

#[test]
fn gait2354_pipeline_scale_setup_matches_opensim() {
    check("gait2354", ["subject01_scaledOnly.osim", "subject01_scaleSet_applied.xml", "subject01_simbody.osim", "subject01_static_output.mot"]);
}

#[test]
fn non_uniform_and_manual_scales_match_opensim() {
    check("gait10dof", ["gait10dof_scaled_only.osim", "gait10dof_scale_set.xml", "gait10dof_scaled.osim", "gait10dof_static_output.mot"]);
}

/// Rajagopal et al. (2016): its 40 wrap surfaces, patellae and couplers scaled with their
/// bodies, a torso scaled across only, markers renamed by a marker set.
#[test]
fn rajagopal_full_body_scale_matches_opensim() {
    check("rajagopal", ["rajagopal_scaled_only.osim", "rajagopal_scale_set.xml", "rajagopal_scaled.osim", "rajagopal_static_output.mot"]);
}
