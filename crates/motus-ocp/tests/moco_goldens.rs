//! Motus against OpenSim Moco 4.6 on the same problems (goldens from
//! tools/oracle/moco_ocp.py: MocoCasADiSolver, Hermite-Simpson): objectives within 0.5 % at
//! matched resolution and closer together as both refine; coordinates and controls along
//! the motion.
//!
//! Matched resolution is the same number of time points carrying states and controls:
//! Hermite-Simpson with `N` mesh intervals collocates at the `2N + 1` mesh points and
//! interval midpoints, so Motus runs `2N` intervals. Each refinement starts from the
//! previous Motus solution (as a user refining a mesh would), which keeps IPOPT on the same
//! local optimum.

use motus_core::{Cancel, Silent};
use motus_ocp::problem::ProblemSpec;
use motus_ocp::{solve, Setup, Solution};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn golden() -> Value {
    serde_json::from_str(&std::fs::read_to_string(root().join("tests/golden/moco_ocp.json")).unwrap()).unwrap()
}

fn motus(name: &str, intervals: usize, previous: Option<&Solution>) -> Solution {
    let dir = root().join("examples/ocp");
    let mut spec: ProblemSpec = toml::from_str(&std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap()).unwrap();
    spec.phases[0].intervals = intervals;
    let model = motus_io::load_model(dir.join(&spec.model).to_str().unwrap()).unwrap();
    let mut setup = Setup::new(&spec, motus_muscle::Musculoskeletal::from_model(model), &dir).unwrap();
    if let Some(p) = previous {
        setup.guess_from(p).unwrap();
    }
    let sol = solve(setup, &mut Silent, &Cancel::new(), &mut |_| {}).unwrap();
    assert!(sol.status.is_optimal(), "{name}: {}", sol.status.describe());
    sol
}

/// Linear interpolation of node values `y` at times `t` (the Motus nodes) at `at`.
fn interp(t: &[f64], y: &[f64], at: f64) -> f64 {
    let k = t.partition_point(|&x| x <= at).clamp(1, t.len() - 1);
    let s = (at - t[k - 1]) / (t[k] - t[k - 1]);
    y[k - 1] + s * (y[k] - y[k - 1])
}

/// Objective (or final time), largest coordinate error relative to the motion's range, and
/// RMS control error relative to the largest control, for one problem at each resolution.
fn compare(name: &str, use_time: bool, coordinates: &[(&str, &str)], controls: &[(&str, usize)]) {
    let g = golden();
    let runs = g["problems"][name].as_array().unwrap();
    let mut gaps = vec![];
    let mut previous: Option<Solution> = None;
    for run in runs {
        let n = 2 * run["intervals"].as_u64().unwrap() as usize;
        let sol = motus(name, n, previous.as_ref());
        let ph = &sol.phases[0];
        let (ours, theirs) = if use_time {
            (ph.duration, run["final_time"].as_f64().unwrap())
        } else {
            (sol.objective, run["objective"].as_f64().unwrap())
        };
        let rel = (ours - theirs).abs() / theirs.abs();
        eprintln!("{name} N = {n}: Motus {ours:.8}, Moco {theirs:.8}, {:.4} %", 100.0 * rel);
        assert!(rel < 5e-3, "{name} N = {n}: Motus {ours} vs Moco {theirs}");
        gaps.push(rel);
        let times: Vec<f64> = run["time"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let scale_t = ph.duration / times[times.len() - 1];
        for (path, ours_name) in coordinates {
            let d = sol.coordinates.iter().position(|c| c == ours_name).unwrap();
            let ys: Vec<f64> = ph.q.iter().map(|q| q[d]).collect();
            let theirs: Vec<f64> = run["states"][path].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let range = theirs.iter().cloned().fold(f64::MIN, f64::max) - theirs.iter().cloned().fold(f64::MAX, f64::min);
            let worst = times.iter().zip(&theirs).map(|(&t, &y)| (interp(&ph.time, &ys, t * scale_t) - y).abs()).fold(0.0, f64::max);
            eprintln!("  {ours_name}: largest error {:.3} % of its range", 100.0 * worst / range);
            assert!(worst < 0.01 * range, "{name} N = {n} {ours_name}: {worst} of {range}");
        }
        for (path, c) in controls {
            let theirs: Vec<f64> = run["controls"][path].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let peak = theirs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            // Motus's control is constant over each interval; compare at interval midpoints.
            let h = ph.duration / ph.u.len() as f64;
            let sq: f64 = ph
                .u
                .iter()
                .enumerate()
                .map(|(k, u)| {
                    let t = (k as f64 + 0.5) * h / scale_t;
                    let y = interp(&times, &theirs, t);
                    (u[*c] - y).powi(2)
                })
                .sum();
            let rms = (sq / ph.u.len() as f64).sqrt();
            eprintln!("  control {c}: RMS difference {:.3} % of its peak", 100.0 * rms / peak);
            if !use_time {
                assert!(rms < 0.02 * peak, "{name} N = {n} control {c}: RMS {rms} of peak {peak}");
            }
        }
        previous = Some(sol);
    }
    assert!(gaps[2] <= gaps[0] + 1e-9, "{name}: the objectives do not come together under refinement: {gaps:?}");
}

#[test]
fn sliding_mass_matches_moco() {
    compare("sliding_mass", false, &[("/slider/x/value", "x")], &[("/x_actuator", 0)]);
}

#[test]
fn sliding_mass_minimum_time_matches_moco() {
    compare("sliding_mass_min_time", true, &[("/slider/x/value", "x")], &[("/x_actuator", 0)]);
}

#[test]
fn bryson_denham_matches_moco() {
    compare("bryson_denham", false, &[("/slider/x/value", "x")], &[("/x_actuator", 0)]);
}

#[test]
fn pendulum_swing_up_matches_moco() {
    compare("pendulum_swing_up", false, &[("/pin1/q1/value", "q")], &[("/q1_actuator", 0)]);
}

#[test]
fn double_pendulum_reach_matches_moco() {
    compare(
        "double_pendulum_reach",
        false,
        &[("/pin1/q1/value", "q1"), ("/pin2/q2/value", "q2")],
        &[("/q1_actuator", 0), ("/q2_actuator", 1)],
    );
}
