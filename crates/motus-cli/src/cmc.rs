//! `motus cmc SETUP.xml`: OpenSim's computed muscle control from its CMCTool setup file.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_analysis::tools::{cmc_tool, CmcOverrides};
use std::path::PathBuf;

/// Arguments of `motus cmc`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus cmc walk_Setup_CMC.xml                          # as OpenSim would run it\n  motus cmc walk_Setup_CMC.xml --kinematics ik.mot      # track other kinematics\n  motus cmc walk_Setup_CMC.xml --report                 # and report.html with the plots\n\n\
METHOD (Thelen, Anderson & Delp 2003; Thelen & Anderson 2006; OpenSim's CMCTool, fast target):\n  desired kinematics low-pass filtered (lowpass_cutoff_frequency) and splined; in every\n  window of cmc_time_window seconds:\n  1. PD tracking: desired accelerations  ka q̈(t+T) + kv (q̇e − q̇) + kp (qe − q)  of the\n     CMC_Joint tasks;\n  2. the forces each muscle can reach at t+T, from its activation and fiber-length dynamics\n     integrated along the desired kinematics at the lowest and highest excitation;\n  3. static optimization at t+T: actuator forces minimizing Σ (F / F_active,max)² for muscles\n     and Σ (F / optimal_force)² for reserves, with the tracked accelerations met exactly\n     (a quadratic program, Clarabel);\n  4. the excitation of each muscle that reaches its force at t+T (a bracketed root);\n  5. forward integration of the muscle-driven model over the window (Dormand-Prince at\n     the setup's integrator_error_tolerance), external loads applied.\n  Initial muscle states as OpenSim: equilibration at excitation 0.01, a first 30 ms window;\n  tracking starts 0.03 s after initial_time and ends one window before final_time.\n  Muscle excitations are bounded to [0.02, 1], unbounded reserves to ±10000, unless the\n  constraints_file (a ControlSet) says otherwise.\n\n\
OUTPUT (results_directory):\n  NAME_controls.sto         muscle excitations and actuator controls, per window\n  NAME_states.sto           coordinates (rad, m), speeds, activations, fiber lengths (m)\n  NAME_pErr.sto             tracking errors  qe − q  at each window start (rad, m)\n  NAME_Actuation_force.sto  tendon forces (N) and actuator forces (N or N·m)\n  NAME_Kinematics_q.sto     coordinates (degrees, m)\n  summary.txt               what the run reports; report.html with --report")]
pub struct CmcArgs {
    /// An OpenSim CMCTool setup file; its relative paths are resolved from its folder.
    pub setup: PathBuf,
    /// Use this model instead of the setup's model_file.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Track these kinematics (.mot or .sto) instead of the setup's desired_kinematics_file.
    #[arg(long)]
    pub kinematics: Option<PathBuf>,
    /// Write into this folder instead of the setup's results_directory.
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Weigh Millard muscles in the objective as OpenSim 4.6 does, with the pennation angle
    /// evaluated at the normalized fiber length (pennate muscles look 5-10 % stronger); by
    /// default Motus uses the pennation of the actual fiber length (as `motus so`).
    #[arg(long)]
    pub opensim_pennation: bool,
    /// Also write report.html into the results folder: excitations, tracking errors,
    /// activations, coordinates and forces as plots.
    #[arg(long)]
    pub report: bool,
}

/// Runs `motus cmc`.
pub fn run(args: CmcArgs) -> Result<()> {
    let overrides = CmcOverrides { model: args.model, kinematics: args.kinematics, results: args.results, opensim_pennation: args.opensim_pennation };
    let outcome = cmc_tool(&args.setup, &overrides, &mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.lines.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    if args.report {
        if let Some(dir) = written.first().and_then(|p| p.parent()) {
            crate::report::write_for(dir)?;
        }
    }
    Ok(())
}
