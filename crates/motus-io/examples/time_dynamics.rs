//! Times RNEA, CRBA, ABA, forward kinematics and the dynamics derivatives of a model on
//! states read from a JSON file, for side-by-side comparison with a peer
//! (`tools/bench/compare_pinocchio.py` runs it).
//!
//! Usage: `time_dynamics MODEL STATES.json REPETITIONS` (MODEL: .toml, .urdf or builtin:NAME), where STATES.json is
//! `[{"q": {name: value}, "v": {...}, "a": {...}, "tau": {...}}, ...]`. Prints JSON with the
//! mean time per call in nanoseconds.

use motus_core::{aba, crba, forward_kinematics, rnea, Data, DynamicsDerivatives, Model};
use std::time::Instant;

/// One state: q, v, a, tau.
type State = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        return Err("usage: time_dynamics MODEL.toml STATES.json REPETITIONS".into());
    }
    let model: Model = motus_io::load_model(&args[1])?;
    let states: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&args[2])?)?;
    let reps: usize = args[3].parse()?;
    let mut qs = vec![];
    for s in states.as_array().ok_or("states must be an array")? {
        let mut q = model.default_q();
        for (n, x) in s["q"].as_object().ok_or("q")? {
            q[model.q_index(n).ok_or("q name")?] = x.as_f64().ok_or("q value")?;
        }
        let vec_of = |key: &str| -> Result<Vec<f64>, Box<dyn std::error::Error>> {
            let mut out = vec![0.0; model.nv];
            for (n, x) in s[key].as_object().ok_or("v")? {
                out[model.v_index(n).ok_or("v name")?] = x.as_f64().ok_or("value")?;
            }
            Ok(out)
        };
        qs.push((q, vec_of("v")?, vec_of("a")?, vec_of("tau")?));
    }
    let mut data = Data::<f64>::new(&model);
    let mut deriv = DynamicsDerivatives::new(&model);
    let mut sink = 0.0;
    let mut time = |name: &str, reps: usize, f: &mut dyn FnMut(&State) -> f64| {
        for s in &qs {
            sink += f(s);
        }
        let start = Instant::now();
        for _ in 0..reps {
            for s in &qs {
                sink += f(s);
            }
        }
        let ns = start.elapsed().as_nanos() as f64 / (reps * qs.len()) as f64;
        format!("\"{name}\": {ns:.1}")
    };
    let mut out = vec![];
    out.push(time("forward_kinematics", reps, &mut |(q, v, a, _)| {
        forward_kinematics(&model, &mut data, q, v, a);
        data.v[1].angular[0]
    }));
    out.push(time("rnea", reps, &mut |(q, v, a, _)| rnea(&model, &mut data, q, v, a, None)[0]));
    out.push(time("crba", reps, &mut |(q, _, _, _)| crba(&model, &mut data, q)[(0, 0)]));
    out.push(time("aba", reps, &mut |(q, v, _, t)| aba(&model, &mut data, q, v, t, None).map(|x| x[0]).unwrap_or(0.0)));
    let dreps = (reps / 20).max(1);
    out.push(time("rnea_derivatives", dreps, &mut |(q, v, a, _)| {
        deriv.rnea_derivatives(&model, q, v, a);
        deriv.dtau_dq[(0, 0)]
    }));
    out.push(time("aba_derivatives", dreps, &mut |(q, v, _, t)| {
        deriv.aba_derivatives(&model, q, v, t).map(|_| deriv.dddq_dq[(0, 0)]).unwrap_or(0.0)
    }));
    out.push(format!("\"data_heap_bytes\": {}", data.heap_bytes()));
    println!("{{{}}}", out.join(", "));
    eprintln!("(checksum {sink:e})");
    Ok(())
}
