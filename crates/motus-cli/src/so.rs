//! `motus so SETUP.xml`: OpenSim's static optimization from its AnalyzeTool setup file.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_analysis::tools::{static_optimization_tool, AnalyzeOverrides};
use std::path::PathBuf;

/// Arguments of `motus so`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus so subject01_Setup_StaticOptimization.xml       # as OpenSim would run it\n\n\
METHOD (as OpenSim's StaticOptimization):\n  coordinates filtered and differentiated as in `motus id` (accelerations from a spline of\n  the speeds, as OpenSim's AnalyzeTool); at every frame minimize the sum of\n  muscle activations and actuator controls to the power activation_exponent such that muscles (activation x active\n  force at full activation, rigid tendon, force-length-velocity) and actuators (reserves,\n  residuals) produce the inverse-dynamics generalized forces; a quadratic program for the usual\n  activation_exponent 2, a power-cone program for others (3 after Crowninshield & Brand), by Clarabel. As in OpenSim, passive fiber forces are left out.\n\n\
OUTPUT (results_directory):\n  NAME_StaticOptimization_activation.sto   muscle activations and actuator controls\n  NAME_StaticOptimization_force.sto        muscle forces (N) and actuator forces (N or N·m)")]
pub struct SoArgs {
    #[command(flatten)]
    inputs: AnalyzeInputs,
    /// Reproduce OpenSim 4.6's Millard2012EquilibriumMuscle active force, whose pennation
    /// angle is evaluated at the normalized fiber length (cos φ ≈ 1, pennate muscles 5-10 %
    /// stronger); by default Motus uses the pennation of the actual fiber length.
    #[arg(long)]
    opensim_pennation: bool,
}

/// What `motus so` and `motus jr` take: an AnalyzeTool setup and overrides of its files.
#[derive(Args, Debug)]
pub struct AnalyzeInputs {
    /// An OpenSim AnalyzeTool setup file; its relative paths are resolved from its folder.
    pub setup: PathBuf,
    /// Use this model instead of the setup's model_file.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Use this coordinates file instead of the setup's coordinates_file.
    #[arg(long)]
    pub coordinates: Option<PathBuf>,
    /// Write into this folder instead of the setup's results_directory.
    #[arg(long)]
    pub results: Option<PathBuf>,
}

impl AnalyzeInputs {
    /// The overrides of the setup's files.
    pub fn overrides(&self) -> AnalyzeOverrides {
        AnalyzeOverrides { model: self.model.clone(), coordinates: self.coordinates.clone(), results: self.results.clone() }
    }
}

/// Runs `motus so`.
pub fn run(args: SoArgs) -> Result<()> {
    let outcome = static_optimization_tool(&args.inputs.setup, &args.inputs.overrides(), args.opensim_pennation, &mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.lines.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    Ok(())
}
