//! Inverse dynamics with an external force, point and torque on a body against OpenSim 4.6's
//! InverseDynamicsSolver (tools/oracle/opensim_id.py) at 20 random states of Gait2354.

use motus_analysis::{ExternalLoad, InverseDynamics};
use nalgebra::Vector3;
use serde_json::Value;
use std::path::PathBuf;

#[test]
fn external_loads_match_opensim_inverse_dynamics() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let g: Value = serde_json::from_str(&std::fs::read_to_string(root.join("tests/golden/opensim_id_states.json")).unwrap()).unwrap();
    let system = motus_io::osim::read_file(&root.join("tests/models/opensim").join(g["model"].as_str().unwrap())).unwrap().system;
    let m = &system.model;
    let body = m.body_id(g["body"].as_str().unwrap()).unwrap();
    let names: Vec<&str> = g["coordinates"].as_array().unwrap().iter().map(|n| n.as_str().unwrap()).collect();
    let mut id = InverseDynamics::new(m);
    let v3 = |x: &Value| Vector3::new(x[0].as_f64().unwrap(), x[1].as_f64().unwrap(), x[2].as_f64().unwrap());
    let mut worst = 0.0f64;
    for s in g["states"].as_array().unwrap() {
        let vec_of = |key: &str, n: usize, idx: &dyn Fn(&str) -> Option<usize>| {
            let mut out = vec![0.0; n];
            for (name, x) in s[key].as_object().unwrap() {
                out[idx(name).unwrap()] = x.as_f64().unwrap();
            }
            out
        };
        let q = vec_of("q", m.nq, &|n| m.q_index(n));
        let v = vec_of("u", m.nv, &|n| m.v_index(n));
        let a = vec_of("udot", m.nv, &|n| m.v_index(n));
        let load = ExternalLoad { body, force_frame: None, point_frame: None, force: v3(&s["force"]), point: v3(&s["point"]), torque: v3(&s["torque"]) };
        let tau = id.solve(m, &q, &v, &a, &[load]).clone();
        for (k, name) in names.iter().enumerate() {
            let theirs = s["tau"][k].as_f64().unwrap();
            worst = worst.max((tau[m.v_index(name).unwrap()] - theirs).abs() / theirs.abs().max(1.0));
        }
    }
    eprintln!("inverse dynamics with an external load: {worst:.2e} relative to OpenSim");
    assert!(worst < 1e-9, "{worst}");
}
