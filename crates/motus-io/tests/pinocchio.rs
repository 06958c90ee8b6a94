//! Pinocchio goldens (tools/oracle/pinocchio_dynamics.py): RNEA, CRBA, ABA, body poses and
//! local body Jacobians on a 7-DOF arm (URDF), a random 30-body tree and the 40-DOF human,
//! to relative error ≤ 1e-9.

use motus_core::{aba, body_jacobian, crba, forward_kinematics_position, rnea, Data, Model, ReferenceFrame};
use serde_json::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn rel_err(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1.0)
}

fn check(golden_name: &str) {
    let path = root().join("tests/golden").join(golden_name);
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(&path).expect("golden file present")).expect("valid JSON");
    let model_path = root().join(golden["model"].as_str().unwrap());
    let model: Model = motus_io::load_model(model_path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<String> = golden["v_names"].as_array().unwrap().iter().map(|n| n.as_str().unwrap().to_string()).collect();
    assert_eq!(names.len(), model.nv);
    let perm: Vec<usize> = names.iter().map(|n| model.v_index(n).unwrap_or_else(|| panic!("{n} not in the model"))).collect();
    let mut data = Data::<f64>::new(&model);
    let mut worst = [0.0f64; 5];
    for state in golden["states"].as_array().unwrap() {
        let mut q = model.default_q();
        for (name, x) in state["q"].as_object().unwrap() {
            q[model.q_index(name).unwrap_or_else(|| panic!("q name {name}"))] = x.as_f64().unwrap();
        }
        let vec_of = |key: &str| {
            let mut out = vec![0.0; model.nv];
            for (name, x) in state[key].as_object().unwrap() {
                out[model.v_index(name).unwrap()] = x.as_f64().unwrap();
            }
            out
        };
        let (v, a, tau) = (vec_of("v"), vec_of("a"), vec_of("tau"));
        let list = |key: &str| -> Vec<f64> { state[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };

        let expected = list("rnea");
        let scale = expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let got = rnea(&model, &mut data, &q, &v, &a, None).clone();
        for (k, e) in expected.iter().enumerate() {
            worst[0] = worst[0].max(rel_err(got[perm[k]], *e, scale));
        }
        let expected = list("aba");
        let scale = expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let got = aba(&model, &mut data, &q, &v, &tau, None).unwrap().clone();
        for (k, e) in expected.iter().enumerate() {
            worst[1] = worst[1].max(rel_err(got[perm[k]], *e, scale));
        }
        let m = crba(&model, &mut data, &q).clone();
        let rows = state["crba"].as_array().unwrap();
        let scale = m.abs().max();
        for (r, row) in rows.iter().enumerate() {
            for (c, x) in row.as_array().unwrap().iter().enumerate() {
                worst[2] = worst[2].max(rel_err(m[(perm[r], perm[c])], x.as_f64().unwrap(), scale));
            }
        }
        forward_kinematics_position(&model, &mut data, &q);
        for (body, g) in state["bodies"].as_object().unwrap() {
            let id = model.body_id(body).unwrap_or_else(|| panic!("body {body}"));
            let x = data.world_from_body[id];
            for k in 0..3 {
                worst[3] = worst[3].max((x.translation[k] - g["position"][k].as_f64().unwrap()).abs());
                for c in 0..3 {
                    worst[3] = worst[3].max((x.rotation[(k, c)] - g["rotation"][k][c].as_f64().unwrap()).abs());
                }
            }
            let jac = body_jacobian(&model, &mut data, id, ReferenceFrame::Local).clone();
            for r in 0..6 {
                for (c, x) in g["jacobian_local"][r].as_array().unwrap().iter().enumerate() {
                    worst[4] = worst[4].max((jac[(r, perm[c])] - x.as_f64().unwrap()).abs());
                }
            }
        }
    }
    let labels = ["RNEA", "ABA", "CRBA", "poses", "Jacobians"];
    for (label, w) in labels.iter().zip(worst) {
        assert!(w <= 1e-9, "{golden_name}: {label} relative error {w:e} > 1e-9");
    }
    eprintln!("{golden_name}: worst relative errors {:?}", labels.iter().zip(worst).collect::<Vec<_>>());
}

#[test]
fn arm7_urdf_matches_pinocchio() {
    check("pinocchio_arm7.json");
}

#[test]
fn random_tree30_matches_pinocchio() {
    check("pinocchio_tree30.json");
}

#[test]
fn human40_matches_pinocchio() {
    check("pinocchio_human40.json");
}

/// The committed human40.toml is the built-in model, so the golden checks the built-in one.
#[test]
fn committed_human40_is_the_builtin_model() {
    let file = motus_io::load_model(root().join("tests/models/human40.toml").to_str().unwrap()).unwrap();
    assert_eq!(file, motus_core::models::human40());
}
