//! `motus jr SETUP.xml`: OpenSim's joint reaction analysis from its AnalyzeTool setup file.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use crate::so::AnalyzeInputs;
use anyhow::Result;
use clap::Args;
use motus_analysis::tools::joint_reaction_tool;
use std::path::PathBuf;

/// Arguments of `motus jr`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus so walk_Setup_SO.xml && motus jr walk_Setup_JR.xml\n\n\
METHOD (as OpenSim's JointReaction):\n  at every frame the forces_file's muscle tensions and actuator forces, the external loads and\n  gravity act on the model; forward dynamics gives the accelerations, and Newton-Euler the\n  force and moment each requested joint transmits, on its child (at the child joint frame)\n  or its parent (at the parent joint frame), in ground, child, parent or a named body.\n\n\
OUTPUT (results_directory):\n  NAME_JointReaction_ReactionLoads.sto   JOINT_on_BODY_in_FRAME_fx fy fz (N), mx my mz (N·m), px py pz (m)")]
pub struct JrArgs {
    #[command(flatten)]
    inputs: AnalyzeInputs,
    /// Use this actuator forces file instead of the analysis's forces_file.
    #[arg(long)]
    forces: Option<PathBuf>,
}

/// Runs `motus jr`.
pub fn run(args: JrArgs) -> Result<()> {
    let outcome = joint_reaction_tool(&args.inputs.setup, &args.inputs.overrides(), args.forces.as_deref(), &mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.lines.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    Ok(())
}
