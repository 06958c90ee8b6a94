//! `motus sweep SWEEP.toml`: one experiment over a design of parameters, in parallel
//! (`motus_sim::sweep`).

use crate::progress::{cancel_on_interrupt, Bar};
use anyhow::Result;
use clap::Args;
use motus_sim::sweep::Sweep;
use std::path::PathBuf;

/// Arguments of `motus sweep`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus sweep examples/sweeps/reach_gains.toml\n\n\
SWEEP (TOML; paths relative to the file):\n  base = \"experiment.toml\"      output = \"results/sweep\"     (or a pipeline; its metrics name FILE:COLUMN,\n                                                             e.g. inverse_dynamics.sto:knee_angle_r_moment)\n  [design]  kind = \"grid\"   (or kind = \"random\"  runs = 50  seed = 1)\n  [[parameter]]  name = \"controller.omega\"  values = [4, 8, 12]     (random: range = [4, 12])\n  [[metric]]     name = \"elbow_final_deg\"  channel = \"elbow_flexion\"  statistic = \"final\"   (final, max, min, mean, rms)\n\n\
OUTPUT (output): run_0000/ ... (each run's results), runs.csv and sweep.sqlite (tables runs,\n  parameters, metrics). Run again to resume: runs already done with the same parameters are kept.\n  A failed run is recorded with its error; the others go on. Results do not depend on --threads.\n\n\
ON A CLUSTER (Slurm):\n  motus sweep SWEEP.toml --emit-slurm jobs/    # jobs/sweep.sbatch, an array job of one task per run\n  sbatch jobs/sweep.sbatch                       # each task: motus sweep SWEEP.toml --task $SLURM_ARRAY_TASK_ID\n  motus sweep SWEEP.toml --collect               # runs.csv and sweep.sqlite from the tasks' records")]
pub struct SweepArgs {
    /// The sweep file.
    sweep: PathBuf,
    /// Threads (0: every core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Write a Slurm array job (sweep.sbatch, one task per run) into this folder instead of
    /// running; submit it with sbatch, then collect.
    #[arg(long, value_name = "DIR")]
    emit_slurm: Option<PathBuf>,
    /// Run one run of the design (a cluster task); its folder gets a record.json.
    #[arg(long, value_name = "K")]
    task: Option<usize>,
    /// Gather the tasks' records into runs.csv and sweep.sqlite.
    #[arg(long)]
    collect: bool,
    /// Also write report.html (the runs, each metric against each parameter).
    #[arg(long)]
    report: bool,
}

/// Runs `motus sweep`.
pub fn run(args: SweepArgs) -> Result<()> {
    let sweep = Sweep::from_file(&args.sweep)?;
    if let Some(dir) = &args.emit_slurm {
        let script = sweep.emit_slurm(&args.sweep, &std::env::current_exe()?, dir)?;
        println!("wrote {} ({} tasks); submit with: sbatch {}; then: motus sweep {} --collect", script.display(), sweep.design()?.len(), script.display(), args.sweep.display());
        return Ok(());
    }
    if let Some(k) = args.task {
        let r = sweep.run_task(k)?;
        println!("run {k}: {}{}", r.status, r.error.map(|e| format!(": {e}")).unwrap_or_default());
        return Ok(());
    }
    if args.collect {
        let (outcome, missing) = sweep.collect()?;
        println!("collected {} runs into {}; missing: {}", outcome.runs.len(), outcome.output.display(), if missing.is_empty() { "none".to_string() } else { format!("{missing:?}") });
        return Ok(());
    }
    let outcome = sweep.run(args.threads, &mut Bar::default(), &cancel_on_interrupt())?;
    let failed = outcome.runs.iter().filter(|r| r.status == "failed").count();
    println!(
        "{}: {} runs of {} ({} computed now, {} done before), {failed} failed; results in {}",
        args.sweep.display(),
        outcome.runs.len(),
        sweep.design()?.len(),
        outcome.computed,
        outcome.resumed,
        outcome.output.display()
    );
    for r in outcome.runs.iter().filter(|r| r.status == "failed") {
        println!("  run {}: {}", r.run, r.error.as_deref().unwrap_or(""));
    }
    println!("wrote in {}: runs.csv, sweep.sqlite, summary.txt and one folder per run", outcome.output.display());
    if args.report {
        crate::report::write_for(&outcome.output)?;
    }
    Ok(())
}
