//! `motus id SETUP.xml`: OpenSim's inverse dynamics from its own setup file.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_analysis::tools::{inverse_dynamics_tool, IdOverrides};
use std::path::PathBuf;

/// Arguments of `motus id`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus id subject01_Setup_InverseDynamics.xml            # as OpenSim would run it\n  motus id setup.xml --coordinates ik.mot --output id.sto\n\n\
METHOD (as OpenSim's InverseDynamicsTool):\n  coordinates padded by half their length, resampled at the smallest step if uneven, low-pass\n  filtered (3rd-order Butterworth, forward and backward) when lowpass_cutoff_frequency_for_coordinates\n  is positive, fitted with natural quintic splines whose derivatives give speeds and accelerations;\n  external forces interpolated by natural cubic splines; residual forces by recursive Newton-Euler.\n\n\
OUTPUT:\n  generalized forces (.sto): COORDINATE_moment (N·m) or COORDINATE_force (N), in OpenSim 4's\n  multibody-tree order")]
pub struct IdArgs {
    /// An OpenSim InverseDynamicsTool setup file; its relative paths are resolved from its folder.
    setup: PathBuf,
    /// Use this model instead of the setup's model_file.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Use this coordinates file (.mot/.sto) instead of the setup's coordinates_file.
    #[arg(long)]
    coordinates: Option<PathBuf>,
    /// Write the generalized forces here instead of results_directory/output_gen_force_file.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Use this OpenSim ExternalLoads file instead of the setup's external_loads_file.
    #[arg(long)]
    external_loads: Option<PathBuf>,
}

/// Runs `motus id`.
pub fn run(args: IdArgs) -> Result<()> {
    let overrides = IdOverrides { model: args.model, coordinates: args.coordinates, output: args.output, external_loads: args.external_loads };
    let outcome = inverse_dynamics_tool(&args.setup, &overrides, &mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.lines.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    Ok(())
}
