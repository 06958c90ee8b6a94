//! The COMPAMM method: whole-body analysis in natural coordinates from marker trajectories.
//! Measured points are conditioned, a model script derives points, vectors and rigid
//! elements, and, when the script declares a multibody model, its kinematic simulation and
//! inverse dynamics by Lagrange multipliers give joint torques, joint reactions, energy,
//! momentum and the ground reaction, compared with force plates or with the plates applied
//! to the feet.

pub mod dynamics;
pub mod ground;
pub mod options;
pub mod points;

pub use options::CompammOptions;

use anyhow::{bail, Result};
use motus_core::{Cancel, Progress};
use motus_io::results::{write_results, ResultFile};
use std::path::PathBuf;

/// Frame numbers (0-based indices, shown 1-based) as runs: `56–71, 80`.
pub fn frame_runs(frames: &[usize]) -> String {
    let mut runs: Vec<(usize, usize)> = vec![];
    for &f in frames {
        match runs.last_mut() {
            Some((_, end)) if *end + 1 == f => *end = f,
            _ => runs.push((f, f)),
        }
    }
    runs.iter().map(|&(a, b)| if a == b { format!("{}", a + 1) } else { format!("{}–{}", a + 1, b + 1) }).collect::<Vec<_>>().join(", ")
}

/// A COMPAMM analysis.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Its inputs.
    pub options: CompammOptions,
}

/// What an analysis produced.
#[derive(Debug, Clone)]
pub struct CompammOutcome {
    /// Result files by name in the results folder.
    pub files: Vec<(String, ResultFile)>,
    /// The summary, one line each.
    pub summary: Vec<String>,
    /// The results folder.
    pub output: PathBuf,
}

impl CompammOutcome {
    /// Writes every file (and `summary.txt`) into the results folder; returns the paths.
    pub fn write(&self) -> Result<Vec<PathBuf>> {
        let mut files = self.files.clone();
        files.push(("summary.txt".into(), ResultFile::Text(self.summary.join("\n") + "\n")));
        Ok(write_results(&self.output, &files)?)
    }
}

impl Analysis {
    /// Checks the options' numbers.
    pub fn new(options: CompammOptions) -> Result<Self> {
        if let Some(h) = options.step.filter(|h| !(*h > 0.0 && h.is_finite())) {
            bail!("the simulation step must be a positive number of seconds, not {h}");
        }
        if !(options.mass > 0.0 && options.mass.is_finite()) {
            bail!("the body mass must be a positive number of kg, not {}", options.mass);
        }
        if !(options.cutoff_hz >= 0.0 && options.cutoff_hz.is_finite()) {
            bail!("the filter cut-off must be a non-negative frequency in Hz (0 for none), not {}", options.cutoff_hz);
        }
        if !options.apply_grf.is_empty() && options.grf.is_none() && options.external_loads.is_none() {
            bail!("plates to apply (--apply-grf) need the plates: --grf or --external-loads");
        }
        Ok(Self { options })
    }

    /// Runs the point stage and, for a multibody script, the dynamics; nothing is written
    /// (see [`CompammOutcome::write`]).
    pub fn run(&self, progress: &mut dyn Progress, cancel: &Cancel) -> Result<CompammOutcome> {
        let o = &self.options;
        let stage = points::process(o, progress, cancel)?;
        let (mut files, mut summary) = (stage.files, stage.summary);
        if let Some(spec) = &stage.spec {
            files.extend(dynamics::run(o, spec, &stage.times, &stage.markers, &mut summary, progress, cancel)?);
        }
        Ok(CompammOutcome { files, summary, output: o.output.clone() })
    }
}
