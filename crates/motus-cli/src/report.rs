//! `motus report RESULTS_DIR`: one self-contained HTML file for a results folder.

use anyhow::Result;
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `motus report`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus run examples/experiments/reach_computed_torque.toml\n  motus report examples/experiments/results/reach_computed_torque\n\n\
The report reads the folder written by `motus run`, `say`, `analyze`, `compamm` or `cmc` and shows the\n\
summary, stage times, coordinates, torques, muscle excitations, activations and forces, tracking, EMG against\n\
activations (r, p), ground reactions, energy, constraint forces and the method's figures. It needs\n\
no network: plots are inline SVG, with their data embedded as JSON.")]
pub struct ReportArgs {
    /// A results folder.
    results: PathBuf,
    /// Where to write the report (default RESULTS/report.html).
    #[arg(long, short)]
    output: Option<PathBuf>,
}

/// Writes `dir/report.html` and names it.
pub fn write_for(dir: &Path) -> Result<()> {
    let path = motus_sim::report::write_report(dir, None)?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Runs `motus report`.
pub fn run(args: ReportArgs) -> Result<()> {
    let path = motus_sim::report::write_report(&args.results, args.output.as_deref())?;
    println!("wrote {}", path.display());
    Ok(())
}
