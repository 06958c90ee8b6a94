//! An order session (Multon et al. 1997 §4): a model, its current state and the motion so
//! far; each order in natural language is parsed, planned against the current state, and
//! run closed loop (joint orders by computed torque or PID, Cartesian orders by a kinematic
//! task or constraint-based control), under the model's own constraints.
//!
//! ```
//! use motus_sim::{Session, Silent, Cancel};
//! let mut session = Session::new("builtin:arm2", None)?;
//! let reply = session.say("flex the elbow to 90 degrees", &mut Silent, &Cancel::new())?;
//! assert!(!reply.steps.is_empty());
//! # Ok::<(), anyhow::Error>(())
//! ```

use crate::database::{rotational, StateDatabase};
use anyhow::{anyhow, bail, Context, Result};
use motus_control::{simulate_with_progress, ComputedTorque, ConstraintSet, Controller, Criterion, Enforcement, KinematicTask, Record, Reference, SimulationOptions};
use motus_core::{Cancel, Integrator, Model, Progress, SimulationError};
use motus_io::results::{write_results, ResultFile};
use motus_lang::{parse, plan, BodyTable};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// Baumgarte gains α = β (1/s) of the built-in constraints.
const BAUMGARTE: f64 = 20.0;
/// Time the motion is left to settle after each step (s).
const SETTLE: f64 = 0.3;

/// Which controller pattern runs joint orders and which runs Cartesian orders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Controllers {
    /// PID (stable PD on closed-loop models) instead of computed torque for joint orders.
    pub joint_pid: bool,
    /// Constraint-based contact control instead of the kinematic task for Cartesian orders.
    pub cartesian_contact: bool,
}

impl Controllers {
    /// From the CLI's names: `computed_torque` or `pid`, `kinematic_task` or `contact`.
    pub fn from_names(names: &[String]) -> Result<Self> {
        if let Some(bad) = names.iter().find(|c| !matches!(c.as_str(), "pid" | "computed_torque" | "kinematic_task" | "contact")) {
            bail!("controller '{bad}': choose computed_torque or pid (joint orders), kinematic_task or contact (Cartesian orders)");
        }
        Ok(Self { joint_pid: names.iter().any(|c| c == "pid"), cartesian_contact: names.iter().any(|c| c == "contact") })
    }
}

/// One planned and executed step of an order.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// Planned duration (s).
    pub duration: f64,
    /// What was understood, one line per motion (targets, durations, peak speeds).
    pub plan: Vec<String>,
    /// What happened, one line per motion (reached angles, peak torques, distances).
    pub outcome: Vec<String>,
}

/// The reply to one order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Reply {
    /// Answers to queries, in order.
    pub answers: Vec<String>,
    /// The steps that moved the model.
    pub steps: Vec<StepReport>,
    /// Why the motion stopped early, if it did (the motion before it is kept).
    pub stopped: Option<String>,
}

impl Reply {
    /// The reply as people read it: answers, then each step's plan and outcome.
    pub fn text(&self) -> String {
        let mut lines: Vec<String> = self.answers.iter().map(|a| format!("  {a}")).collect();
        for (k, s) in self.steps.iter().enumerate() {
            lines.push(format!("step {} ({:.2} s):", k + 1, s.duration));
            lines.extend(s.plan.iter().map(|l| format!("  {l}")));
            lines.extend(s.outcome.iter().map(|l| format!("  → {l}")));
        }
        if let Some(why) = &self.stopped {
            lines.push(format!("  the motion stopped: {why}"));
        }
        lines.join("\n")
    }
}

/// A model, its current state, and everything said and done so far.
#[derive(Debug, Clone)]
pub struct Session {
    /// The model.
    pub model: Model,
    /// Its body table: which coordinate each part and movement names.
    pub table: BodyTable,
    /// The current configuration (rad or m).
    pub q: Vec<f64>,
    /// The current speeds.
    pub v: Vec<f64>,
    /// The motion so far, one row per control instant.
    pub record: Record,
    /// The controller patterns.
    pub controllers: Controllers,
    /// The orders that ran, with their replies.
    pub history: Vec<(String, String)>,
    /// What was done to load the model for orders (e.g. its free base held), for people.
    pub notes: Vec<String>,
    /// The limb the last order named, for "it".
    last_limb: Option<(String, Option<char>)>,
    /// The state before each order, for `undo`: (q, v, instants recorded, orders in history).
    checkpoints: Vec<(Vec<f64>, Vec<f64>, usize, usize)>,
}

impl Session {
    /// A session on `model` (`builtin:NAME` or a model file) with its body table, extended
    /// by a Motus model file's own `[vocabulary]` and by `vocabulary`.
    pub fn new(model: &str, vocabulary: Option<&Path>) -> Result<Self> {
        let mut m = motus_io::load_system(model).with_context(|| format!("loading the model {model}"))?.system.model;
        let mut notes = vec![];
        if let Some(fixed) = m.with_fixed_base() {
            notes.push(format!("the floating base of '{}' is held where it stands; orders move the limbs", m.name));
            m = fixed;
        }
        if m.nq != m.nv {
            let balls: Vec<&str> = m.joints.iter().filter(|j| j.nq != j.nv).map(|j| j.name.as_str()).collect();
            bail!("model '{}' has ball joints ({}); orders name single-axis coordinates (flexion, abduction, rotation), which a ball joint does not have", m.name, balls.join(", "));
        }
        let own_vocabulary = model.ends_with(".toml");
        let mut table = match BodyTable::for_model(&m) {
            Some(t) => t,
            None if vocabulary.is_some() || own_vocabulary => BodyTable::default(),
            None => bail!("model '{}' has no body table yet (built in: arm2, arm5, shoulder11, arm26, human40, and OpenSim's gait models); give a vocabulary file", m.name),
        };
        let mut sources: Vec<PathBuf> = vec![];
        if own_vocabulary {
            sources.push(PathBuf::from(model));
        }
        sources.extend(vocabulary.map(Path::to_path_buf));
        for path in sources {
            let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
            table.extend_from_toml(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        }
        if table.entries.is_empty() {
            bail!("model '{}' has no body table: give a vocabulary file", m.name);
        }
        let (q, v) = (m.default_q(), vec![0.0; m.nv]);
        Ok(Self { model: m, table, q, v, record: Record::default(), controllers: Controllers::default(), history: vec![], notes, last_limb: None, checkpoints: vec![] })
    }

    /// Understands, plans and runs `text` from the current state. Every step is planned
    /// before anything moves, so that a mistake anywhere in the order moves nothing.
    pub fn say(&mut self, text: &str, progress: &mut dyn Progress, cancel: &Cancel) -> Result<Reply> {
        let mut sentence = parse(text).map_err(|e| anyhow!("{e}"))?;
        let last_limb = sentence.resolve_pronouns(self.last_limb.clone(), text).map_err(|e| anyhow!("{e}"))?;
        let whole = plan(&self.model, &self.table, &sentence, &self.q, text).map_err(|e| anyhow!("{e}"))?;
        if whole.steps.iter().any(|st| st.cartesian.len() > 1 || (!st.cartesian.is_empty() && !st.joints.is_empty())) {
            bail!("a step can hold one Cartesian motion and nothing else (use 'then')");
        }
        self.last_limb = last_limb;
        if whole.steps.iter().any(|st| !st.joints.is_empty() || !st.cartesian.is_empty()) {
            self.checkpoints.push((self.q.clone(), self.v.clone(), self.record.time.len(), self.history.len()));
        }
        let mut reply = Reply::default();
        for clauses in &sentence.steps {
            let single = motus_lang::Sentence { steps: vec![clauses.clone()] };
            let p = plan(&self.model, &self.table, &single, &self.q, text).map_err(|e| anyhow!("{e}"))?;
            let step = &p.steps[0];
            reply.answers.extend(step.answers.iter().cloned());
            if step.joints.is_empty() && step.cartesian.is_empty() {
                continue;
            }
            let planned = step.joints.iter().map(|j| j.description.clone()).chain(step.cartesian.iter().map(|c| c.description.clone())).collect();
            let (rec, stopped) = self.run_step(step, progress, cancel);
            self.append(&rec);
            let mut report = StepReport { duration: step.duration, plan: planned, outcome: self.outcome(step, &rec) };
            if let Some(e) = stopped {
                report.outcome.clear();
                reply.steps.push(report);
                reply.stopped = Some(e.to_string());
                break;
            }
            reply.steps.push(report);
        }
        self.history.push((text.to_string(), reply.text()));
        Ok(reply)
    }

    /// Goes back to the state before the last order, dropping its motion; says what it undid.
    pub fn undo(&mut self) -> Result<String> {
        let Some((q, v, instants, orders)) = self.checkpoints.pop() else { bail!("nothing to undo") };
        self.q = q;
        self.v = v;
        for column in [&mut self.record.q, &mut self.record.v, &mut self.record.a, &mut self.record.tau, &mut self.record.internals] {
            column.truncate(instants);
        }
        self.record.time.truncate(instants);
        let undone = self.history.get(orders).map(|(o, _)| o.clone()).unwrap_or_default();
        self.history.truncate(orders);
        self.last_limb = None;
        Ok(format!("undid \"{undone}\"; back to {}", self.state_text()))
    }

    /// Back to the model's default posture at rest, with no motion recorded.
    pub fn reset(&mut self) {
        self.q = self.model.default_q();
        self.v = vec![0.0; self.model.nv];
        self.record = Record::default();
        self.history.clear();
        self.checkpoints.clear();
        self.last_limb = None;
    }

    /// Runs one planned step from the current state.
    fn run_step(&self, step: &motus_lang::Step, progress: &mut dyn Progress, cancel: &Cancel) -> (Record, Option<SimulationError>) {
        let m = &self.model;
        let (q, v) = (&self.q, &self.v);
        let options = SimulationOptions { duration: step.duration + SETTLE, control_rate: 1000.0, integrator: Integrator::Rk4 { step: 2.5e-4 } };
        let constraints = motus_core::models::builtin_constraints(m);
        let constrained = !constraints.is_empty();
        let enforcement = Enforcement::Lagrange { alpha: BAUMGARTE, beta: BAUMGARTE };
        let mut set = ConstraintSet::new(m, constraints.clone(), enforcement);
        let mut go = |controller: &mut dyn Controller, options: SimulationOptions| {
            let set = constrained.then_some(&mut set);
            simulate_with_progress(m, controller, set, q, v, &options, progress, cancel)
        };
        if let Some(c) = step.cartesian.first() {
            let mk = &m.markers[c.marker];
            match (self.controllers.cartesian_contact, mk.body) {
                (true, Some(body)) => {
                    let mut contact = motus_control::ContactPoint::new(m, body, mk.offset, Vector3::from(c.target), 4.0 / c.duration.max(0.3));
                    contact.null_space_damping = 2.0;
                    go(&mut contact, SimulationOptions { duration: options.duration + 1.0, ..options })
                }
                _ => {
                    let mut task = KinematicTask::new(m, c.marker, Vector3::from(c.target), [0.0, c.duration], Criterion::JointLimitComfort);
                    go(&mut task, options)
                }
            }
        } else {
            let mut to = q.clone();
            for j in &step.joints {
                to[m.q_index(&j.name).unwrap_or(j.coordinate)] = j.to;
            }
            let reference = Reference::MinimumJerk { from: q.clone(), to, start: 0.0, duration: step.duration };
            if self.controllers.joint_pid {
                let mut pid = motus_control::Pid::scaled_by_inertia(m, q, 20.0, reference);
                // A model with closed loops (the shoulder's light scapula) has closed-loop
                // modes far faster than a 1 kHz diagonal PID can follow: the stable PD's
                // one-period prediction keeps it stable.
                if constrained {
                    pid = pid.stable(m, constraints, enforcement, 1.0 / options.control_rate);
                }
                go(&mut pid, SimulationOptions { duration: options.duration + 1.5, ..options })
            } else {
                let mut ct = ComputedTorque::critically_damped(m, 20.0, reference);
                go(&mut ct, options)
            }
        }
    }

    /// Appends a step's record to the session's motion, in session time, and moves the
    /// current state to its end.
    fn append(&mut self, rec: &Record) {
        let t0 = self.record.time.last().copied().unwrap_or(0.0);
        let skip = usize::from(!self.record.time.is_empty());
        for i in skip..rec.time.len() {
            self.record.time.push(t0 + rec.time[i]);
            self.record.q.push(rec.q[i].clone());
            self.record.v.push(rec.v[i].clone());
            self.record.a.push(rec.a[i].clone());
            self.record.tau.push(rec.tau[i].clone());
            self.record.internals.push(vec![]);
        }
        if let (Some(q), Some(v)) = (rec.q.last(), rec.v.last()) {
            self.q = q.clone();
            self.v = v.clone();
        }
    }

    /// What the step (its record `rec`) achieved, at the current state.
    fn outcome(&self, step: &motus_lang::Step, rec: &Record) -> Vec<String> {
        let m = &self.model;
        let constrained = !motus_core::models::builtin_constraints(m).is_empty();
        let mut lines = vec![];
        for j in &step.joints {
            let qi = m.q_index(&j.name).unwrap_or(j.coordinate);
            let peak = rec.tau.iter().map(|t| t[j.coordinate].abs()).fold(0.0, f64::max);
            let limited = constrained && (self.q[qi] - j.to).abs().to_degrees() > 2.0;
            let note = if limited { " — held back by the model's constraints (e.g. the scapula on the thorax)" } else { "" };
            lines.push(format!("{} reached {} (target {}), peak torque {peak:.2} N·m{note}", j.name, degrees2(self.q[qi]), degrees2(j.to)));
        }
        for c in &step.cartesian {
            let mut d = motus_core::Data::new(m);
            motus_core::forward_kinematics_position(m, &mut d, &self.q);
            let mk = &m.markers[c.marker];
            let x = mk.body.map_or(mk.offset, |b| d.world_from_body[b].transform_point(&mk.offset));
            lines.push(format!("{} at [{:.3}, {:.3}, {:.3}] m, {:.1} mm from the target", mk.name, x.x, x.y, x.z, 1e3 * (x - Vector3::from(c.target)).norm()));
        }
        lines
    }

    /// The current value of every coordinate, with its unit.
    pub fn state_text(&self) -> String {
        let rot = rotational(&self.model);
        let m = &self.model;
        m.v_names
            .iter()
            .enumerate()
            .map(|(j, n)| {
                let x = self.q[m.q_index(n).unwrap_or(j)];
                if rot[j] {
                    format!("{n} {}", motus_lang::planner::deg(x))
                } else {
                    format!("{n} {x:.3} m")
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The motion so far as a state database.
    pub fn database(&self) -> StateDatabase {
        StateDatabase::from_record(&self.model, &self.record)
    }

    /// The session's result files: `states.sto`, `torques.sto` and `summary.txt` (every
    /// order with its reply); nothing before anything moved.
    pub fn files(&self, summary: &str) -> Vec<(String, ResultFile)> {
        if self.record.time.is_empty() {
            return vec![];
        }
        let db = self.database();
        vec![
            ("states.sto".into(), ResultFile::Table(db.states())),
            ("torques.sto".into(), ResultFile::Table(db.torques())),
            ("channels.csv".into(), ResultFile::Text(db.channels_csv())),
            ("summary.txt".into(), ResultFile::Text(summary.to_string())),
        ]
    }

    /// Writes [`Session::files`] into `dir`; returns the paths written.
    pub fn write(&self, dir: &Path, summary: &str) -> Result<Vec<PathBuf>> {
        let files = self.files(summary);
        if files.is_empty() {
            return Ok(vec![]);
        }
        Ok(write_results(dir, &files)?)
    }
}

/// An angle (rad) in degrees with two decimals, without a sign on a rounded zero.
fn degrees2(x: f64) -> String {
    format!("{}°", motus_core::format::fixed(x.to_degrees(), 2))
}
