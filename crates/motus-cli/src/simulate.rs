//! `motus simulate`: a forward simulation under gravity, written as an OpenSim-style .sto.

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use motus_core::{forward_kinematics, kinetic_energy, potential_energy, Data, Integrator, Simulator};
use std::path::PathBuf;

/// Integration schemes.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Scheme {
    /// Semi-implicit Euler with fixed step --step.
    Euler,
    /// Classical Runge-Kutta 4 with fixed step --step.
    Rk4,
    /// Adaptive Dormand-Prince 5(4) with tolerance --tolerance.
    Dopri,
}

/// Arguments of `motus simulate`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus simulate                       # built-in arm, released from 45° shoulder, 30° elbow\n  motus simulate builtin:arm2 --duration 5 --damping 0.5 --output swing.sto")]
pub struct SimulateArgs {
    /// Model: a .toml or .urdf file, or builtin:NAME.
    #[arg(default_value = "builtin:arm2")]
    model: String,
    /// Simulated time (s).
    #[arg(long, default_value_t = 2.0)]
    duration: f64,
    /// Initial coordinates as NAME=DEGREES (rotational) or NAME=METRES, repeatable;
    /// for the built-in arm the default is shoulder 45°, elbow 30°.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Viscous joint damping (N·m·s/rad) on every degree of freedom.
    #[arg(long, default_value_t = 0.0)]
    damping: f64,
    /// Integrator.
    #[arg(long, value_enum, default_value_t = Scheme::Dopri)]
    integrator: Scheme,
    /// Fixed step for euler and rk4 (s).
    #[arg(long, default_value_t = 1e-3)]
    step: f64,
    /// Relative and absolute tolerance for dopri.
    #[arg(long, default_value_t = 1e-9)]
    tolerance: f64,
    /// Output sampling interval (s).
    #[arg(long, default_value_t = 0.01)]
    sample: f64,
    /// Output .sto file (written atomically).
    #[arg(long, short, default_value = "motus_simulation.sto")]
    output: PathBuf,
}

/// Runs `motus simulate`.
pub fn run(args: SimulateArgs) -> Result<()> {
    if !(args.duration > 0.0 && args.duration.is_finite()) {
        bail!("--duration must be a positive number of seconds, got {}", args.duration);
    }
    let positive = |x: f64| x > 0.0 && x.is_finite();
    if !(positive(args.sample) && positive(args.step) && positive(args.tolerance)) {
        bail!("--sample, --step and --tolerance must be positive");
    }
    let model = motus_io::load_model(&args.model)?;
    let mut q = model.default_q();
    if args.set.is_empty() && model.name == "arm2" {
        q[0] = 45f64.to_radians();
        q[1] = 30f64.to_radians();
    }
    for s in &args.set {
        let Some((name, value)) = s.split_once('=') else { bail!("--set {s}: expected NAME=VALUE") };
        let Some(k) = model.q_index(name.trim()) else {
            bail!("--set {s}: '{name}' is not a coordinate of '{}' (known: {})", model.name, model.q_names.join(", "))
        };
        let x: f64 = value.trim().parse().map_err(|_| anyhow::anyhow!("--set {s}: '{value}' is not a number"))?;
        let rotational = model.coordinates().find(|c| c.name == name.trim()).is_some_and(|c| c.kind == motus_core::CoordinateKind::Rotational);
        q[k] = if rotational { x.to_radians() } else { x };
    }
    let integrator = match args.integrator {
        Scheme::Euler => Integrator::SemiImplicitEuler { step: args.step },
        Scheme::Rk4 => Integrator::Rk4 { step: args.step },
        Scheme::Dopri => Integrator::DormandPrince { rtol: args.tolerance, atol: args.tolerance, max_step: args.sample },
    };
    let mut y = q;
    y.extend(vec![0.0; model.nv]);
    let mut sim = Simulator::new(&model, integrator);
    let mut data = Data::<f64>::new(&model);
    let mut rows: Vec<(f64, Vec<f64>, f64)> = vec![];
    let (nq, nv) = (model.nq, model.nv);
    let n_samples = (args.duration / args.sample).round() as usize;
    let damping = args.damping;
    let mut t = 0.0;
    let energy = |data: &mut Data<f64>, y: &[f64]| {
        forward_kinematics(&model, data, &y[..nq], &y[nq..], &vec![0.0; nv]);
        kinetic_energy(&model, data) + potential_energy(&model, data)
    };
    rows.push((0.0, y.clone(), energy(&mut data, &y)));
    let mut stats = motus_core::SimulationStats::default();
    let mut failure = None;
    for k in 1..=n_samples {
        let t1 = (k as f64 * args.sample).min(args.duration);
        match sim.simulate(&model, t, t1, &mut y, |_, _, v, tau| tau.iter_mut().zip(v).for_each(|(t, v)| *t = -damping * v), |_, _| {}) {
            Ok(s) => {
                stats.steps += s.steps;
                stats.rejected += s.rejected;
                stats.evaluations += s.evaluations;
            }
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
        t = t1;
        rows.push((t, y.clone(), energy(&mut data, &y)));
    }
    let labels: Vec<String> = model
        .q_names
        .iter()
        .cloned()
        .chain(model.v_names.iter().map(|n| format!("{n}_speed")))
        .chain(std::iter::once("total_energy_J".to_string()))
        .collect();
    let mut table = motus_io::table::Table::new(format!("{}_simulation", model.name), labels);
    table.in_degrees = Some(false);
    let mut row = Vec::with_capacity(nq + nv + 1);
    for (t, y, e) in &rows {
        row.clear();
        row.extend_from_slice(y);
        row.push(*e);
        table.push_row(*t, &row);
    }
    motus_io::table::write_table(&table, &args.output)?;
    let (e0, e1) = (rows[0].2, rows[rows.len() - 1].2);
    println!("simulated {} for {:.3} s: {} steps ({} rejected), {} dynamics evaluations", model.name, t, stats.steps, stats.rejected, stats.evaluations);
    println!("total energy {e0:.6} J -> {e1:.6} J (change {:.3e} J)", e1 - e0);
    let last = &rows[rows.len() - 1].1;
    for c in model.coordinates() {
        if let Some(k) = model.q_index(&c.name) {
            let (v, unit) = if c.kind == motus_core::CoordinateKind::Rotational { (last[k].to_degrees(), "deg") } else { (last[k], "m") };
            println!("  final {:<24} {:>10.3} {unit}", c.name, v);
        }
    }
    println!("wrote {} ({} rows; time in s, angles in rad)", args.output.display(), rows.len());
    if let Some(e) = failure {
        bail!("simulation stopped early: {e} (results up to t = {t:.6} s were written)");
    }
    Ok(())
}
