//! `motus analyze PIPELINE.toml`: a whole pipeline, run by `motus_analysis::pipeline`.

use crate::progress::{cancel_on_interrupt, print_written, Bar};
use anyhow::Result;
use clap::Args;
use motus_analysis::pipeline::Pipeline;
use std::path::PathBuf;

/// Arguments of `motus analyze`.
#[derive(Args, Debug)]
#[command(after_long_help = "PIPELINE (TOML; paths relative to the pipeline file):\n\
  model = \"subject.osim\"\n  results = \"results\"                 # output folder (default: results)\n  time_range = [0.5, 1.5]              # s (default: the whole trial)\n\n\
  [ik]                                 # or: motion = \"ik.mot\" at the top to start from coordinates\n  markers = \"walk.trc\"\n  setup = \"ik_setup.xml\"              # optional: OpenSim IK tasks and weights (default: every marker, weight 1)\n  rename = { \"R.ASIS\" = \"RASI\" }      # trial marker -> model marker\n  bad_frames = \"skip\"                 # frames with < 3 markers: skip, interpolate or fail\n\n\
  [id]\n  external_loads = \"grf.xml\"          # OpenSim ExternalLoads\n  lowpass_hz = 6                       # coordinate filter (negative: none)\n\n\
  [so]\n  force_set = [\"reserves.xml\"]         # OpenSim actuator files added to the model's\n  opensim_pennation = false\n\n\
  [jr]\n  joints = [\"knee_r\"]                  # or [\"ALL\"]\n  on = \"child\"                         # or parent\n  expressed_in = \"child\"               # ground, child, parent or a body\n\n\
  [emg]\n  file = \"emg.anc\"\n  band_hz = [20, 400]                  # band-pass before rectification\n  envelope_hz = 6                      # low-pass of the rectified signal\n  channels = { SOL = \"soleus_r\" }      # EMG channel -> muscle\n\n\
OUTPUT (results; NAME is the pipeline file's name): ik.mot, ik_marker_errors.sto, inverse_dynamics.sto,\n  NAME_StaticOptimization_activation.sto, NAME_StaticOptimization_force.sto,\n  NAME_JointReaction_ReactionLoads.sto (OpenSim's names), emg_envelopes.sto, emg_correlation.csv (r, p),\n  emg_vs_activation.svg, stage_times.csv, summary.txt")]
pub struct AnalyzeArgs {
    /// The pipeline file (TOML).
    pipeline: PathBuf,
    /// Write the results here instead of the pipeline's `results` folder.
    #[arg(long)]
    results: Option<PathBuf>,
    /// Also write report.html into the results folder.
    #[arg(long)]
    report: bool,
}

/// Runs `motus analyze`.
pub fn run(args: AnalyzeArgs) -> Result<()> {
    let mut pipeline = Pipeline::from_file(&args.pipeline)?;
    if let Some(results) = args.results {
        pipeline.spec.results = std::env::current_dir()?.join(results);
    }
    motus_io::results::check_folder(&pipeline.results())?;
    let outcome = pipeline.run(&mut Bar::default(), &cancel_on_interrupt())?;
    let written = outcome.write()?;
    outcome.summary.iter().for_each(|l| println!("{l}"));
    print_written(&written);
    if args.report {
        crate::report::write_for(&outcome.results)?;
    }
    Ok(())
}
