//! `motus eval`: model quantities at given states, JSON in and out (`motus_sim::eval`).

use anyhow::{anyhow, Context, Result};
use clap::Args;
use motus_sim::eval::{evaluate, SCHEMA};
use serde_json::Value;
use std::path::PathBuf;

/// Arguments of `motus eval`.
#[derive(Args, Debug)]
#[command(after_long_help = SCHEMA)]
pub struct EvalArgs {
    /// Model: a .osim, .toml or .urdf file, or builtin:NAME.
    model: String,
    /// JSON file with the quantities and states (see --help for the schema); `-` for stdin.
    #[arg(long, short)]
    input: PathBuf,
    /// Where to write the JSON results (written atomically); stdout when omitted.
    #[arg(long, short)]
    output: Option<PathBuf>,
}

/// Runs `motus eval`.
pub fn run(args: EvalArgs) -> Result<()> {
    let loaded = motus_io::load_system(&args.model)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let text = if args.input.as_os_str() == "-" {
        std::io::read_to_string(std::io::stdin()).context("reading standard input")?
    } else {
        std::fs::read_to_string(&args.input).with_context(|| format!("{}: cannot read", args.input.display()))?
    };
    let input: Value = serde_json::from_str(&text)
        .map_err(|e| anyhow!("{}:{}:{}: malformed JSON: {e}", args.input.display(), e.line(), e.column()))?;
    let output = evaluate(&loaded.system, &input).with_context(|| format!("{}", args.input.display()))?;
    let mut bytes = serde_json::to_vec_pretty(&output)?;
    bytes.push(b'\n');
    match args.output {
        Some(path) => motus_io::atomic::write_atomic(&path, &bytes)?,
        None => {
            use std::io::Write;
            std::io::stdout().write_all(&bytes)?;
        }
    }
    Ok(())
}
