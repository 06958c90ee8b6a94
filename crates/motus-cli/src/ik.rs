//! `motus ik SETUP.xml`: OpenSim's inverse kinematics from its own setup file.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_analysis::tools::{inverse_kinematics_tool, BadFrames, IkOverrides};
use std::path::PathBuf;

/// What to do with frames that cannot be solved (fewer than three observed markers, or a
/// solution that is not finite).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BadFramesArg {
    /// Leave them out of the motion.
    Skip,
    /// Interpolate their coordinates linearly between the solved neighbours.
    Interpolate,
    /// Stop with an error naming the first one.
    Fail,
}

/// Arguments of `motus ik`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus ik subject01_Setup_IK.xml                      # as OpenSim would run it\n  motus ik setup.xml --model scaled.osim --output ik.mot\n\nOUTPUT:\n  the motion (.mot, OpenSim's layout: every coordinate in file order, rotations in degrees)\n  at output_motion_file (from the setup's folder, as OpenSim resolves it), and in results_directory\n  TOOL_ik_marker_errors.sto (total_squared_error m², marker_error_RMS m, marker_error_max m) and,\n  with <report_marker_locations>true, TOOL_ik_model_marker_locations.sto (MARKER_tx/ty/tz m);\n  TOOL is the setup's tool name. With --output the reports go beside the motion.")]
pub struct IkArgs {
    /// An OpenSim InverseKinematicsTool setup file; its relative paths are resolved from its folder.
    setup: PathBuf,
    /// Use this model instead of the setup's model_file.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Use this marker file instead of the setup's marker_file.
    #[arg(long)]
    markers: Option<PathBuf>,
    /// Write the motion here instead of the setup's output_motion_file.
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Frames with fewer than three observed markers (gaps, NaN) or no finite solution.
    #[arg(long, value_enum, default_value_t = BadFramesArg::Skip)]
    bad_frames: BadFramesArg,
    /// Accept a .trc whose rows stop early (the missing samples become gaps) or that has fewer
    /// frames than its header says; by default such a file is refused, naming the line, as
    /// OpenSim refuses it.
    #[arg(long)]
    lenient_markers: bool,
}

/// Runs `motus ik`.
pub fn run(args: IkArgs) -> Result<()> {
    let bad_frames = match args.bad_frames {
        BadFramesArg::Skip => BadFrames::Skip,
        BadFramesArg::Interpolate => BadFrames::Interpolate,
        BadFramesArg::Fail => BadFrames::Fail,
    };
    let overrides = IkOverrides { model: args.model, markers: args.markers, output: args.output, bad_frames, lenient_markers: args.lenient_markers };
    let outcome = inverse_kinematics_tool(&args.setup, &overrides, &mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.lines.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    Ok(())
}
