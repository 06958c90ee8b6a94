//! Times loading an `.osim` file and computing every muscle-tendon length and every moment
//! arm at given poses, for side-by-side comparison with OpenSim
//! (`tools/bench/compare_opensim_muscles.py` runs it).
//!
//! Usage: `time_muscles MODEL.osim POSES.json REPETITIONS`, where POSES.json is
//! `[{coordinate: value, ...}, ...]`. Prints JSON: median load time and mean time per pose of
//! all lengths, and of all lengths plus the full moment-arm matrix, in microseconds.

use motus_muscle::MomentArms;
use nalgebra::DMatrix;
use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        return Err("usage: time_muscles MODEL.osim POSES.json REPETITIONS".into());
    }
    let path = Path::new(&args[1]);
    let mut loads = vec![];
    for _ in 0..7 {
        let t = Instant::now();
        let m = motus_io::osim::read_file(path)?;
        loads.push(t.elapsed().as_secs_f64() * 1e6);
        std::hint::black_box(m);
    }
    loads.sort_by(f64::total_cmp);
    let system = motus_io::osim::read_file(path)?.system;
    let model = &system.model;
    let poses: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&args[2])?)?;
    let reps: usize = args[3].parse()?;
    let mut qs = vec![];
    for p in poses.as_array().ok_or("poses must be an array")? {
        let mut q = model.default_q();
        for (n, x) in p.as_object().ok_or("pose must be an object")? {
            q[model.q_index(n).ok_or("unknown coordinate")?] = x.as_f64().ok_or("value")?;
        }
        qs.push(q);
    }
    let mut ws = MomentArms::new(&system);
    let mut lengths = vec![0.0; system.muscles.len()];
    let mut arms = DMatrix::zeros(system.muscles.len(), model.nv);
    let t = Instant::now();
    for _ in 0..reps {
        for q in &qs {
            ws.lengths(&system, q, &mut lengths)?;
        }
    }
    let per_lengths = t.elapsed().as_secs_f64() * 1e6 / (reps * qs.len()) as f64;
    let t = Instant::now();
    for _ in 0..reps {
        for q in &qs {
            ws.lengths(&system, q, &mut lengths)?;
            ws.moment_arms(&system, q, &mut arms)?;
        }
    }
    let per_all = t.elapsed().as_secs_f64() * 1e6 / (reps * qs.len()) as f64;
    std::hint::black_box((&lengths, &arms));
    println!(
        "{}",
        serde_json::json!({"load_us": loads[loads.len() / 2], "lengths_us": per_lengths, "lengths_and_moment_arms_us": per_all,
                           "muscles": system.muscles.len(), "coordinates": model.nv})
    );
    Ok(())
}
