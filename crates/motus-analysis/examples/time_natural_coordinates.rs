//! Times the COMPAMM paper's kinematic simulation plus inverse dynamics of the 32-element whole-body
//! model (examples/compamm/whole_body_32.rhai: 249 natural coordinates, 274 constraint
//! equations, 40 driven degrees of freedom) on the 151 frames of Gait2354 subject01_walk1.
//!
//! Timed: the whole `analyse` pass (driving splines, positions by Newton-Raphson, velocities,
//! accelerations, multipliers, element energies and momenta, joint loads), repeated; the
//! script evaluation, loading and filtering are excluded. One thread.
//!
//! Run: cargo run --release -p motus-analysis --example time_natural_coordinates

use motus_analysis::natural::analysis::{analyse, spec_from_script, AnalysisOptions};
use motus_analysis::natural::Mechanism;
use motus_analysis::script::ModelScript;
use motus_signal::{Band, Filter};
use nalgebra::Vector3;
use std::path::Path;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut table = motus_io::table::read_table(&root.join("tests/data/opensim/subject01_walk1.trc"))?;
    let n = table.nrows();
    table.time = (0..n).map(|k| k as f64 / 60.0).collect();
    let filter = Filter::butterworth(3, Band::LowPass(6.0), 60.0)?;
    let cols = table.ncols();
    for c in 0..cols {
        let f = filter.filtfilt(&table.column_values(c))?;
        for (r, x) in f.iter().enumerate() {
            table.data[r * cols + c] = *x;
        }
    }
    let script = ModelScript::compile(&std::fs::read_to_string(root.join("examples/compamm/whole_body_32.rhai"))?)?;
    let names: Vec<String> = table.markers().iter().map(|s| s.to_string()).collect();
    let mut primaries = vec![];
    let mut evaluations = vec![];
    for r in 0..n {
        let row = table.row(r);
        let primary: Vec<(String, Vector3<f64>)> = names
            .iter()
            .map(|m| {
                let c = table.column(&format!("{m}.x")).unwrap_or(0);
                (m.clone(), Vector3::new(row[c], row[c + 1], row[c + 2]))
            })
            .collect();
        evaluations.push(script.evaluate_with(&primary, &[("BODY_MASS", 72.6)])?);
        primaries.push(primary);
    }
    let spec = spec_from_script(&primaries, &evaluations).ok_or("the script declares no mechanism")??;
    let mech = Mechanism::build(&spec)?;
    let gravity = Vector3::new(0.0, -9.81, 0.0);
    let mut rates = vec![];
    let mut iterations = 0;
    for _ in 0..21 {
        let start = Instant::now();
        let a = analyse(&mech, &spec, &table.time, &AnalysisOptions { step: None, gravity, loads: None }, |_| true)?;
        rates.push(n as f64 / start.elapsed().as_secs_f64());
        iterations = a.iterations;
    }
    rates.sort_by(f64::total_cmp);
    println!(
        "32-element model ({} coordinates, {} equations, {} driven degrees of freedom), {n} frames, {:.1} Newton-Raphson iterations per frame:",
        mech.ncoords(),
        mech.nconstraints(),
        mech.channels.len(),
        iterations as f64 / n as f64
    );
    println!("  kinematics + inverse dynamics: median {:.0} frames/s (min {:.0}, max {:.0}) over 21 runs; target 2000", rates[10], rates[0], rates[20]);
    Ok(())
}
