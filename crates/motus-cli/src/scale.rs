//! `motus scale SETUP_Scale.xml`: OpenSim's ScaleTool from its own setup file.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_analysis::tools::{scale_tool, ScaleOverrides};
use std::path::PathBuf;

/// Arguments of `motus scale`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus scale subject01_Setup_Scale.xml                 # as OpenSim would run it\n  motus scale tests/data/opensim/scale/subject01_Setup_Scale.xml \\\n      --model tests/models/opensim/gait2354_simbody.osim --results results/scale\n\nWHAT IT DOES (OpenSim's ScaleTool, step by step):\n  GenericModelMaker  loads model_file and, if given, marker_set_file (replacing or adding markers);\n  ModelScaler        scales each body by measurements (mean ratio of marker-pair distances in the\n                     static trial over time_range to the same distances on the model at its default\n                     pose, set on the axes each measurement names) and manual scales, in scaling_order;\n                     masses follow the segment volume unless preserve_mass_distribution, then sum to\n                     the subject's mass; muscle optimal fiber and tendon slack lengths follow their\n                     path lengths;\n  MarkerPlacer       averages the static trial over its time_range, solves the static pose by IK\n                     (its marker and coordinate tasks; manual values are in rad or m, as OpenSim takes\n                     them) and moves every model marker onto its measured position.\n\nOUTPUT (each where the setup names it, from its folder, or in --results):\n  ModelScaler output_model_file (.osim, scaled), output_scale_file (scale set, full precision);\n  MarkerPlacer output_model_file (.osim, scaled with placed markers), output_marker_file (marker\n  set), output_motion_file (the static pose, /jointset/J/C/value in rad and m).\n  The .osim files are written by Motus's OpenSim writer: the bodies' display meshes come along,\n  scaled with their bodies; elements Motus does not model (see `motus model info`) are not.")]
pub struct ScaleArgs {
    /// An OpenSim ScaleTool setup file; its relative paths are resolved from its folder.
    setup: PathBuf,
    /// Use this generic model instead of the setup's GenericModelMaker model_file.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Write every output file in this folder (under the setup's file names).
    #[arg(long)]
    results: Option<PathBuf>,
}

/// Runs `motus scale`.
pub fn run(args: ScaleArgs) -> Result<()> {
    let overrides = ScaleOverrides { model: args.model, results: args.results };
    let outcome = scale_tool(&args.setup, &overrides, &mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.lines.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    Ok(())
}
