//! Sweeps: one base experiment run over a design of parameter values (a full grid, or a
//! seeded random design), in parallel on all cores, one results folder per run, and a
//! results table of parameters, outcome metrics and run status, as CSV and as an SQLite
//! database that a resumed sweep updates. A run that fails is recorded with its error and
//! does not stop the others; results do not depend on the number of threads.
//!
//! ```toml
//! base = "reach_computed_torque.toml"     # an experiment or a pipeline (paths relative to this file)
//! output = "results/sweep"                # run_0000/, run_0001/, ..., runs.csv, sweep.sqlite
//! [design]
//! kind = "grid"                           # or "random" with runs = 20 and seed = 1
//! [[parameter]]
//! name = "controller.omega"               # a dotted path into the experiment file
//! values = [4, 8, 12]                     # grid values (random: range = [4, 12])
//! [[metric]]
//! name = "elbow_final_deg"
//! channel = "elbow_flexion"               # a channel of the state database
//! statistic = "final"                     # final, max, min, mean or rms
//! ```

use crate::experiment::Experiment;
pub use crate::sweep_db::RunRecord;
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, Progress, Silent};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The sweep file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The base experiment file.
    pub base: PathBuf,
    /// The sweep's folder.
    pub output: PathBuf,
    /// How parameter values are combined.
    pub design: Design,
    /// The parameters that vary.
    #[serde(rename = "parameter")]
    pub parameters: Vec<Parameter>,
    /// What is measured on each run.
    #[serde(rename = "metric", default)]
    pub metrics: Vec<Metric>,
}

/// A design of runs.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Design {
    /// Every combination of the parameters' `values`.
    Grid,
    /// `runs` draws, uniform in each parameter's `range`, from a seeded generator (ChaCha8).
    Random {
        /// Number of runs.
        runs: usize,
        /// Generator seed.
        seed: u64,
    },
}

/// A parameter: a dotted path into the experiment file, and its values or range.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// E.g. `controller.omega`, `initial.q.elbow_flexion`, `duration`.
    pub name: String,
    /// Grid values.
    #[serde(default)]
    pub values: Vec<f64>,
    /// Random range `[low, high]`.
    pub range: Option<[f64; 2]>,
}

/// An outcome measured on a run's state database.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metric {
    /// Column name in the results.
    pub name: String,
    /// The channel it is computed from.
    pub channel: String,
    /// `final`, `max`, `min`, `mean` or `rms`.
    pub statistic: String,
}

/// A sweep read from its file.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// What to run.
    pub spec: SweepSpec,
    /// The folder the sweep file's paths are relative to.
    pub dir: PathBuf,
    base_text: String,
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// Every run of the design, in run order (those of earlier sessions included).
    pub runs: Vec<RunRecord>,
    /// Runs computed now.
    pub computed: usize,
    /// Runs found done by an earlier session and not run again.
    pub resumed: usize,
    /// The results folder.
    pub output: PathBuf,
}

fn statistic(values: &[f64], kind: &str) -> f64 {
    let n = values.len().max(1) as f64;
    match kind {
        "final" => values.last().copied().unwrap_or(f64::NAN),
        "max" => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        "min" => values.iter().copied().fold(f64::INFINITY, f64::min),
        "mean" => values.iter().sum::<f64>() / n,
        _ => (values.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
    }
}

/// Sets the value at a dotted path of a TOML table, which must exist (so that a misspelt
/// parameter is an error, not a new key).
fn set_path(table: &mut toml::Table, path: &str, value: f64) -> Result<()> {
    let mut parts = path.split('.').peekable();
    let mut node = table;
    while let Some(key) = parts.next() {
        if parts.peek().is_none() {
            let slot = node.get_mut(key).ok_or_else(|| anyhow!("parameter '{path}': the experiment has no '{key}' there"))?;
            *slot = match slot {
                toml::Value::Integer(_) if value.fract() == 0.0 => toml::Value::Integer(value as i64),
                toml::Value::Integer(_) | toml::Value::Float(_) => toml::Value::Float(value),
                other => bail!("parameter '{path}': '{key}' is {}, not a number", other.type_str()),
            };
            return Ok(());
        }
        node = match node.get_mut(key) {
            Some(toml::Value::Table(t)) => t,
            _ => bail!("parameter '{path}': the experiment has no table '{key}'"),
        };
    }
    bail!("parameter '{path}' is empty")
}

impl Sweep {
    /// Reads a sweep file and its base experiment, and checks the design.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let spec: SweepSpec = toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let base_text = std::fs::read_to_string(dir.join(&spec.base)).with_context(|| format!("reading the base experiment {}", dir.join(&spec.base).display()))?;
        let sweep = Self { spec, dir, base_text };
        let design = sweep.design()?;
        if design.is_empty() {
            bail!("{}: the design has no runs", path.display());
        }
        let mut probe: toml::Table = toml::from_str(&sweep.base_text).map_err(|e| anyhow!("{}: {e}", sweep.spec.base.display()))?;
        for p in &sweep.spec.parameters {
            set_path(&mut probe, &p.name, design[0][0]).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        }
        for m in &sweep.spec.metrics {
            if !["final", "max", "min", "mean", "rms"].contains(&m.statistic.as_str()) {
                bail!("{}: metric '{}': statistic '{}' must be final, max, min, mean or rms", path.display(), m.name, m.statistic);
            }
        }
        Ok(sweep)
    }

    /// The parameter values of every run, in run order.
    pub fn design(&self) -> Result<Vec<Vec<f64>>> {
        let ps = &self.spec.parameters;
        if ps.is_empty() {
            bail!("a sweep needs at least one [[parameter]]");
        }
        Ok(match &self.spec.design {
            Design::Grid => {
                if let Some(p) = ps.iter().find(|p| p.values.is_empty()) {
                    bail!("parameter '{}': a grid needs values = [...]", p.name);
                }
                let mut runs = vec![vec![]];
                for p in ps {
                    runs = runs.into_iter().flat_map(|r| p.values.iter().map(move |v| r.iter().copied().chain([*v]).collect::<Vec<f64>>())).collect();
                }
                runs
            }
            Design::Random { runs, seed } => {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(*seed);
                let ranges: Vec<[f64; 2]> = ps.iter().map(|p| p.range.filter(|r| r[0] <= r[1] && r.iter().all(|x| x.is_finite())).ok_or_else(|| anyhow!("parameter '{}': a random design needs range = [low, high]", p.name))).collect::<Result<_>>()?;
                (0..*runs).map(|_| ranges.iter().map(|r| r[0] + (r[1] - r[0]) * rng.random::<f64>()).collect()).collect()
            }
        })
    }

    /// The parameters' names, in order.
    pub fn parameter_names(&self) -> Vec<String> {
        self.spec.parameters.iter().map(|p| p.name.clone()).collect()
    }

    /// The metrics' names, in order.
    pub fn metric_names(&self) -> Vec<String> {
        self.spec.metrics.iter().map(|m| m.name.clone()).collect()
    }

    /// The results folder.
    pub fn output(&self) -> PathBuf {
        self.dir.join(&self.spec.output)
    }

    /// One run: the base experiment with the run's parameters, in its own folder.
    fn run_one(&self, run: usize, values: &[f64]) -> RunRecord {
        let result = (|| -> Result<Vec<f64>> {
            let mut table: toml::Table = toml::from_str(&self.base_text)?;
            for (p, v) in self.spec.parameters.iter().zip(values) {
                set_path(&mut table, &p.name, *v)?;
            }
            let folder = self.output().join(format!("run_{run:04}"));
            let base_dir = self.dir.join(&self.spec.base).parent().map(Path::to_path_buf).unwrap_or_default();
            if !table.contains_key("controller") {
                return self.pipeline_run(table, folder, base_dir, run);
            }
            table.insert("output".into(), toml::Value::String(folder.to_string_lossy().into_owned()));
            let experiment = Experiment::from_toml(&toml::to_string(&table)?, base_dir, format!("run {run}"))?;
            let outcome = experiment.run(&mut Silent, &Cancel::new())?;
            outcome.write()?;
            if let Some(e) = &outcome.stopped {
                bail!("the simulation stopped: {e}");
            }
            self.spec
                .metrics
                .iter()
                .map(|m| outcome.database.channel(&m.channel).map(|c| statistic(&c.values, &m.statistic)).ok_or_else(|| anyhow!("metric '{}': no channel '{}'", m.name, m.channel)))
                .collect()
        })();
        match result {
            Ok(metrics) => RunRecord { run, parameters: values.to_vec(), status: "done".into(), error: None, metrics },
            Err(e) => RunRecord { run, parameters: values.to_vec(), status: "failed".into(), error: Some(format!("{e:#}")), metrics: vec![f64::NAN; self.spec.metrics.len()] },
        }
    }

    /// Runs the design on `threads` threads (0: all cores), skipping the runs an earlier
    /// session recorded as done with the same parameters; stops starting runs once `cancel`
    /// is set. Writes `runs.csv` and `sweep.sqlite` as runs finish.
    pub fn run(&self, threads: usize, progress: &mut (dyn Progress + Send), cancel: &Cancel) -> Result<SweepOutcome> {
        let design = self.design()?;
        let out = self.output();
        std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
        let db = crate::sweep_db::SweepDb::open(&out.join("sweep.sqlite"))?;
        let earlier = db.done_runs()?;
        let mut records: Vec<Option<RunRecord>> = design.iter().enumerate().map(|(k, v)| earlier.iter().find(|r| r.run == k && r.parameters == *v).cloned()).collect();
        let resumed = records.iter().filter(|r| r.is_some()).count();
        let todo: Vec<usize> = (0..design.len()).filter(|&k| records[k].is_none()).collect();
        progress.stage("sweep", design.len() as u64, "runs");
        progress.advance(resumed as u64);
        let shared = Mutex::new((progress, db, resumed as u64));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        let fresh: Vec<RunRecord> = pool.install(|| {
            todo.par_iter()
                .filter_map(|&k| {
                    if cancel.is_cancelled() {
                        return None;
                    }
                    let record = self.run_one(k, &design[k]);
                    if let Ok(mut s) = shared.lock() {
                        let _ = s.1.record(&record, &self.parameter_names(), &self.metric_names());
                        s.2 += 1;
                        let done = s.2;
                        s.0.advance(done);
                    }
                    Some(record)
                })
                .collect()
        });
        let computed = fresh.len();
        for r in fresh {
            let k = r.run;
            records[k] = Some(r);
        }
        let runs: Vec<RunRecord> = records.into_iter().flatten().collect();
        let (progress, _, _) = shared.into_inner().map_err(|_| anyhow!("a run panicked"))?;
        progress.finish();
        motus_io::atomic::write_atomic(&out.join("runs.csv"), self.csv(&runs).as_bytes())?;
        motus_io::atomic::write_atomic(&out.join("summary.txt"), self.summary(&runs, design.len()).as_bytes())?;
        Ok(SweepOutcome { runs, computed, resumed, output: out })
    }

    /// One run of a pipeline base: its metrics name a result file and a column,
    /// `channel = "inverse_dynamics.sto:knee_angle_r_moment"`.
    fn pipeline_run(&self, mut table: toml::Table, folder: PathBuf, dir: PathBuf, run: usize) -> Result<Vec<f64>> {
        table.insert("results".into(), toml::Value::String(folder.to_string_lossy().into_owned()));
        let spec: motus_analysis::pipeline::PipelineSpec = toml::from_str(&toml::to_string(&table)?)?;
        let pipeline = motus_analysis::pipeline::Pipeline { spec, dir, label: format!("run {run}"), name: self.spec.base.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "pipeline".into()) };
        let outcome = pipeline.run(&mut Silent, &Cancel::new())?;
        outcome.write()?;
        self.spec
            .metrics
            .iter()
            .map(|m| {
                let (file, column) = m.channel.split_once(':').ok_or_else(|| anyhow!("metric '{}': a pipeline's metric names FILE:COLUMN, e.g. inverse_dynamics.sto:knee_angle_r_moment", m.name))?;
                let t = outcome.table(file).ok_or_else(|| anyhow!("metric '{}': the pipeline wrote no table '{file}'", m.name))?;
                let c = t.column(column).ok_or_else(|| anyhow!("metric '{}': '{file}' has no column '{column}'", m.name))?;
                Ok(statistic(&t.column_values(c), &m.statistic))
            })
            .collect()
    }

    /// Runs run `k` of the design alone (one task of a cluster array job) and leaves its
    /// record in `run_K/record.json` for [`Sweep::collect`].
    pub fn run_task(&self, k: usize) -> Result<RunRecord> {
        let design = self.design()?;
        let values = design.get(k).ok_or_else(|| anyhow!("task {k}: the design has runs 0 to {}", design.len() - 1))?;
        let record = self.run_one(k, values);
        let folder = self.output().join(format!("run_{k:04}"));
        std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
        motus_io::atomic::write_atomic(&folder.join("record.json"), record.to_json().to_string().as_bytes())?;
        Ok(record)
    }

    /// Gathers the records the tasks left into `runs.csv` and `sweep.sqlite`; runs without a
    /// record are reported missing.
    pub fn collect(&self) -> Result<(SweepOutcome, Vec<usize>)> {
        let design = self.design()?;
        let out = self.output();
        let mut db = crate::sweep_db::SweepDb::open(&out.join("sweep.sqlite"))?;
        let (mut runs, mut missing) = (vec![], vec![]);
        for (k, values) in design.iter().enumerate() {
            let path = out.join(format!("run_{k:04}/record.json"));
            match std::fs::read_to_string(&path).ok().and_then(|t| RunRecord::from_json(&t)) {
                Some(r) if r.run == k && r.parameters == *values => {
                    db.record(&r, &self.parameter_names(), &self.metric_names())?;
                    runs.push(r);
                }
                _ => missing.push(k),
            }
        }
        motus_io::atomic::write_atomic(&out.join("runs.csv"), self.csv(&runs).as_bytes())?;
        motus_io::atomic::write_atomic(&out.join("summary.txt"), self.summary(&runs, design.len()).as_bytes())?;
        Ok((SweepOutcome { computed: 0, resumed: runs.len(), runs, output: out }, missing))
    }

    /// Writes a Slurm array job into `dir`: `sweep.sbatch`, whose task `SLURM_ARRAY_TASK_ID`
    /// runs one run of the design with `motus` (the binary at `motus`), and says how to
    /// collect; returns the script's path.
    pub fn emit_slurm(&self, sweep_file: &Path, motus: &Path, dir: &Path) -> Result<PathBuf> {
        let n = self.design()?.len();
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let sweep = sweep_file.canonicalize().with_context(|| format!("{}", sweep_file.display()))?;
        let script = format!(
            r#"#!/bin/bash
# A Slurm array job of {n} runs of {sweep}, one per task; each task writes its run folder
# and record. When all are done: motus sweep {sweep} --collect
#SBATCH --job-name=motus-sweep
#SBATCH --array=0-{last}
#SBATCH --cpus-per-task=1
#SBATCH --output={logs}/task_%a.log
set -euo pipefail
exec "{motus}" sweep "{sweep}" --task "${{SLURM_ARRAY_TASK_ID:?set by Slurm, or by hand to run one task}}"
"#,
            last = n - 1,
            sweep = sweep.display(),
            motus = motus.display(),
            logs = dir.display()
        );
        let path = dir.join("sweep.sbatch");
        motus_io::atomic::write_atomic(&path, script.as_bytes())?;
        Ok(path)
    }

    /// The sweep's summary: the base, the design, and how many runs are done or failed.
    pub fn summary(&self, runs: &[RunRecord], planned: usize) -> String {
        let failed = runs.iter().filter(|r| r.status == "failed").count();
        let design = match &self.spec.design {
            Design::Grid => "grid".to_string(),
            Design::Random { runs, seed } => format!("random, {runs} runs, seed {seed}"),
        };
        format!(
            "sweep of {} over {} ({design}): {} of {planned} runs recorded, {failed} failed\nmetrics: {}\n",
            self.spec.base.display(),
            self.parameter_names().join(", "),
            runs.len(),
            self.metric_names().join(", ")
        )
    }

    /// The results table: run, status, parameters, metrics, error.
    pub fn csv(&self, runs: &[RunRecord]) -> String {
        let mut head = vec!["run".to_string(), "status".into()];
        head.extend(self.spec.parameters.iter().map(|p| p.name.clone()));
        head.extend(self.spec.metrics.iter().map(|m| m.name.clone()));
        head.push("error".into());
        let mut csv = head.join(",") + "\n";
        for r in runs {
            let mut row = vec![r.run.to_string(), r.status.clone()];
            row.extend(r.parameters.iter().chain(&r.metrics).map(|x| format!("{x}")));
            row.push(r.error.as_deref().unwrap_or("").replace([',', '\n'], ";"));
            csv.push_str(&(row.join(",") + "\n"));
        }
        csv
    }
}
