//! `motus simulate`: a model released under gravity (`motus_sim::free_motion`), as .sto.

use crate::progress::{cancel_on_interrupt, Bar};
use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use motus_core::Integrator;
use motus_sim::free_motion::FreeMotion;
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
#[command(after_long_help = "EXAMPLE:\n  motus simulate                       # built-in arm, released from 45° shoulder, 30° elbow\n  motus simulate builtin:arm2 --duration 5 --damping 0.5 --output swing.sto\n  motus simulate builtin:shoulder11     # the scapula stays on the thorax (built-in constraints)\n\nOUTPUT: coordinates (deg or m), speeds (deg/s or m/s), total_energy_J")]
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
    /// Viscous joint damping (N·m·s/rad) on every degree of freedom, zero or positive.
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
    let mut initial = vec![];
    for s in &args.set {
        let Some((name, value)) = s.split_once('=') else { bail!("--set {s}: expected NAME=VALUE") };
        let x: f64 = value.trim().parse().map_err(|_| anyhow::anyhow!("--set {s}: '{value}' is not a number"))?;
        initial.push((name.trim().to_string(), x));
    }
    let integrator = match args.integrator {
        Scheme::Euler => Integrator::SemiImplicitEuler { step: args.step },
        Scheme::Rk4 => Integrator::Rk4 { step: args.step },
        Scheme::Dopri => Integrator::DormandPrince { rtol: args.tolerance, atol: args.tolerance, max_step: args.sample },
    };
    let motion = FreeMotion { model: args.model, duration: args.duration, initial, damping: args.damping, integrator, sample: args.sample };
    let outcome = motion.run(&mut Bar::default(), &cancel_on_interrupt())?;
    motus_io::table::write_table(&outcome.table, &args.output)?;
    outcome.lines.iter().for_each(|l| println!("{l}"));
    let units = if outcome.table.in_degrees == Some(true) { "angles in deg, speeds in deg/s" } else { "angles in rad (quaternion joints), speeds in rad/s" };
    println!("wrote {} ({} rows; time in s, {units}, energy in J)", args.output.display(), outcome.table.nrows());
    if let Some(e) = outcome.stopped {
        bail!("the simulation stopped early: {e} (results up to t = {:.6} s were written)", outcome.table.time.last().copied().unwrap_or(0.0));
    }
    Ok(())
}
