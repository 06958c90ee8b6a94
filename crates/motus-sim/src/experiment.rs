//! A virtual experiment (Multon et al. 1997 §3): a model driven by a controller pattern,
//! with its constraints, external forces and muscles, simulated closed loop; the state
//! database and the result files come out.
//!
//! ```no_run
//! use motus_sim::{Experiment, Cancel, Silent};
//! let experiment = Experiment::from_file("examples/experiments/reach_computed_torque.toml".as_ref())?;
//! let outcome = experiment.run(&mut Silent, &Cancel::new())?;
//! println!("elbow at the end: {:?} deg", outcome.database.channel("elbow_flexion").and_then(|c| c.values.last()));
//! outcome.write()?;
//! # Ok::<(), anyhow::Error>(())
//! ```

use crate::assemble::{by_name, constraints, controller, forces, reference};
use crate::database::{rotational, Channel, Group, StateDatabase};
use crate::muscle_drive::MuscleDrive;
use crate::muscle_stage::muscle_stage;
use crate::plots::{motion_plot, muscle_plot};
use crate::six_muscle_arm::{six_muscle_arm, six_muscle_stage};
use crate::spec::{EnforcementSpec, ExperimentSpec, IntegratorSpec};
use anyhow::{anyhow, bail, Context, Result};
use motus_control::{simulate_with_progress, ConstraintSet, Enforcement, Record, Reference, SimulationOptions, WithForces};
use motus_core::{Cancel, Integrator, Model, Progress, SimulationError};
use motus_io::results::{check_folder, write_results, ResultFile};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A validated experiment: its spec, the folder its paths are relative to, and a label
/// (the file it came from) for messages.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// What to run.
    pub spec: ExperimentSpec,
    /// The folder relative paths start from.
    pub dir: PathBuf,
    /// How messages name the experiment (its file).
    pub label: String,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Every recorded channel.
    pub database: StateDatabase,
    /// The summary, one line each (what `motus run` prints).
    pub summary: Vec<String>,
    /// Why the run stopped early, if it did; the database holds the instants before.
    pub stopped: Option<SimulationError>,
    /// The result files beside the state database (plots, muscles, correlations).
    pub files: Vec<(String, ResultFile)>,
    /// The results folder.
    pub output: PathBuf,
}

impl Outcome {
    /// Writes every result file into [`Outcome::output`] (created if needed): the state
    /// database, plots, muscle tables and `summary.txt`; returns the paths written.
    pub fn write(&self) -> Result<Vec<PathBuf>> {
        let mut files = self.database.files();
        if let Some(k) = files.iter().position(|(n, _)| n == "channels.csv") {
            // Written last among the database files, after the muscle stage added its channels.
            files[k].1 = ResultFile::Text(self.database.channels_csv());
        }
        files.extend(self.files.iter().cloned());
        files.push(("summary.txt".into(), ResultFile::Text(self.summary.join("\n") + "\n")));
        Ok(write_results(&self.output, &files)?)
    }
}

impl Experiment {
    /// Reads an experiment file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Self::from_toml(&text, dir, path.display().to_string())
    }

    /// Parses an experiment from TOML text whose relative paths start at `dir`.
    pub fn from_toml(text: &str, dir: PathBuf, label: String) -> Result<Self> {
        let spec: ExperimentSpec = toml::from_str(text).map_err(|e| anyhow!("{label}: {e}"))?;
        Self::new(spec, dir, label)
    }

    /// Checks a spec's numbers (the model and names are checked when it runs).
    pub fn new(spec: ExperimentSpec, dir: PathBuf, label: String) -> Result<Self> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !(positive(spec.duration) && positive(spec.control_rate) && positive(spec.step)) || spec.duration * spec.control_rate > 1e7 {
            bail!("{label}: duration, control_rate and step must be positive (and at most 1e7 control instants)");
        }
        if spec.integrator == IntegratorSpec::DormandPrince && !positive(spec.tolerance) {
            bail!("{label}: tolerance must be positive");
        }
        if spec.muscles.is_some() && spec.six_muscle_arm.is_some() {
            bail!("{label}: give [muscles] (the model's own muscles) or [six_muscle_arm], not both: each writes muscles.sto");
        }
        Ok(Self { spec, dir, label })
    }

    /// The results folder.
    pub fn output(&self) -> PathBuf {
        self.dir.join(&self.spec.output)
    }

    /// Checks before any work that the results folder can be made and written, so that a
    /// folder that cannot is reported first; returns it.
    pub fn prepare_output(&self) -> Result<PathBuf> {
        let out = self.output();
        check_folder(&out)?;
        Ok(out)
    }

    /// Number of control instants.
    pub fn instants(&self) -> u64 {
        (self.spec.duration * self.spec.control_rate).round() as u64 + 1
    }

    /// Runs the experiment. Errors in the experiment (unknown names, a bad file) come back
    /// as `Err`; a run that stops early (divergence, a violated constraint, `cancel`) comes
    /// back as an [`Outcome`] with [`Outcome::stopped`] set and the instants before it.
    pub fn run(&self, progress: &mut dyn Progress, cancel: &Cancel) -> Result<Outcome> {
        let started = Instant::now();
        let (spec, dir, label) = (&self.spec, &self.dir, &self.label);
        let model_spec = if spec.model.starts_with("builtin:") { spec.model.clone() } else { dir.join(&spec.model).to_string_lossy().into_owned() };
        let system = motus_io::load_system(&model_spec).with_context(|| format!("loading the model {model_spec}"))?.system;
        let m: &Model = &system.model;
        if spec.muscles.is_some() && system.muscles.is_empty() {
            bail!("{label}: [muscles] needs a model with muscles (an .osim or Motus model file); '{}' has none", m.name);
        }
        let arm = match &spec.six_muscle_arm {
            Some(_) if m.nv != 2 || m.nq != 2 => bail!("{label}: [six_muscle_arm] needs a model with two coordinates, shoulder and elbow flexion (e.g. builtin:arm2); '{}' has {}", m.name, m.nv),
            Some(s) => Some(six_muscle_arm(&dir.join(&s.parameters))?),
            None => None,
        };
        let q0 = by_name(m, &spec.initial.q, &m.default_q(), "initial.q")?;
        let v0 = by_name(m, &spec.initial.v, &vec![0.0; m.nv], "initial.v")?;
        let loads = forces(m, &spec.external_forces, dir)?;
        let enforcement = match spec.enforcement {
            None => Enforcement::Lagrange { alpha: 20.0, beta: 20.0 },
            Some(EnforcementSpec::Lagrange { alpha, beta }) => Enforcement::Lagrange { alpha, beta },
            Some(EnforcementSpec::Penalty { stiffness, damping }) => Enforcement::Penalty { stiffness, damping },
        };
        let mut all = motus_core::models::builtin_constraints(m);
        all.extend(constraints(m, &spec.constraints, &q0)?);
        let mut constraint_set = ConstraintSet::new(m, all, enforcement);
        let mut ctrl = controller(m, &spec.controller, &q0, dir, spec.control_rate, &loads, &constraint_set)?;
        if let Some(s) = spec.muscles.as_ref().filter(|s| s.drive) {
            ctrl = Box::new(MuscleDrive::new(ctrl, system.clone(), s.reserve));
        }
        if !loads.is_empty() {
            ctrl = Box::new(WithForces::new(m, ctrl, loads));
        }
        let tracked = spec.controller.reference().map(|r| reference(m, r, &q0, dir)).transpose()?;
        let step = spec.step.min(1.0 / spec.control_rate);
        let integrator = match spec.integrator {
            IntegratorSpec::Rk4 => Integrator::Rk4 { step },
            IntegratorSpec::SemiImplicitEuler => Integrator::SemiImplicitEuler { step },
            IntegratorSpec::DormandPrince => Integrator::DormandPrince { rtol: spec.tolerance, atol: spec.tolerance, max_step: step },
        };
        let options = SimulationOptions { duration: spec.duration, control_rate: spec.control_rate, integrator };
        let set = (!constraint_set.constraints.is_empty()).then_some(&mut constraint_set);
        let (rec, stopped) = simulate_with_progress(m, ctrl.as_mut(), set, &q0, &v0, &options, progress, cancel);
        if rec.time.is_empty() {
            if let Some(e) = stopped {
                bail!("{label}: {e}");
            }
        }
        let mut database = StateDatabase::from_record(m, &rec);
        let mut files = vec![("motion.svg".to_string(), ResultFile::Text(motion_plot(&m.name, &database)))];
        if let Some(plot) = muscle_plot(&system, &database) {
            files.push(("muscle_activity.svg".into(), ResultFile::Text(plot)));
        }
        let output = self.output();
        if let Some(e) = stopped {
            let t = rec.time.last().copied().unwrap_or(0.0);
            let summary = vec![format!("{label}: the simulation stopped: {e}"), format!("  results up to t = {t:.6} s written")];
            return Ok(Outcome { database, summary, stopped: Some(e), files, output });
        }
        let mut muscle_lines = vec![];
        if let Some(s) = &spec.muscles {
            let (more, lines) = muscle_stage(&system, s, &rec)?;
            add_muscle_channels(&mut database, &more);
            files.extend(more);
            muscle_lines.extend(lines);
        }
        if let Some(arm) = &arm {
            let (more, lines) = six_muscle_stage(arm, &rec)?;
            add_muscle_channels(&mut database, &more);
            files.extend(more);
            muscle_lines.extend(lines);
        }
        let mut summary = vec![format!("{label}: {} on '{}', {} s at {} Hz", spec.controller.name(), m.name, spec.duration, spec.control_rate)];
        summary.extend(coordinate_lines(m, &database, &rec, tracked.as_ref()));
        if !constraint_set.constraints.is_empty() {
            let violation: Vec<f64> = rec.q.iter().map(|q| constraint_set.largest_violation(m, q)).collect();
            let worst = violation.iter().copied().fold(0.0, f64::max);
            database.channels.push(Channel { name: "constraint_violation".into(), unit: "m, rad or 1 (ellipsoid)".into(), group: Group::ConstraintForce, values: violation });
            summary.push(format!("  {} constraints, largest violation {worst:.3e} (m, rad, or unitless for ellipsoids)", constraint_set.constraints.len()));
        }
        for c in database.group(Group::Internal).chain(database.group(Group::ConstraintForce)) {
            summary.push(format!("  {}: final {:.6} {}", c.name, c.values.last().copied().unwrap_or(f64::NAN), c.unit));
        }
        summary.extend(muscle_lines);
        summary.push(format!("  {} control instants in {:.3} s; results in {}", rec.time.len(), started.elapsed().as_secs_f64(), output.display()));
        Ok(Outcome { database, summary, stopped: None, files, output })
    }
}

/// Adds a muscle stage's `muscles.sto` columns to the database.
fn add_muscle_channels(database: &mut StateDatabase, files: &[(String, ResultFile)]) {
    for (name, file) in files {
        if let (true, ResultFile::Table(t)) = (name == "muscles.sto", file) {
            database.add_table(t, Group::Muscle);
        }
    }
}

/// One summary line per coordinate: final value, peak torque and, for tracking patterns,
/// the tracking RMS, each with its unit.
fn coordinate_lines(m: &Model, db: &StateDatabase, rec: &Record, tracked: Option<&Reference>) -> Vec<String> {
    let rot = rotational(m);
    let rms = tracked.map(|r| tracking_rms(m, r, rec));
    db.group(Group::Coordinate)
        .zip(db.group(Group::Torque))
        .enumerate()
        .map(|(j, (q, tau))| {
            let peak = tau.values.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let tracking = rms.as_ref().map_or(String::new(), |e| {
                let (x, unit) = if rot[j] { (e[j].to_degrees(), "deg") } else { (e[j], "m") };
                format!(", tracking RMS {x:.4} {unit}")
            });
            format!("  {}: final {:.4} {}, peak torque {peak:.3} {}{tracking}", q.name, q.values.last().copied().unwrap_or(f64::NAN), q.unit, tau.unit)
        })
        .collect()
}

/// Root-mean-square difference of each coordinate from the reference over the run (rad or m).
fn tracking_rms(m: &Model, reference: &Reference, rec: &Record) -> Vec<f64> {
    let (mut qd, mut vd, mut ad) = (vec![0.0; m.nv], vec![0.0; m.nv], vec![0.0; m.nv]);
    let mut sum = vec![0.0; m.nv];
    for (t, q) in rec.time.iter().zip(&rec.q) {
        reference.at(*t, &mut qd, &mut vd, &mut ad);
        for j in 0..m.nv {
            sum[j] += (q[j] - qd[j]).powi(2);
        }
    }
    sum.iter().map(|s| (s / rec.time.len().max(1) as f64).sqrt()).collect()
}
