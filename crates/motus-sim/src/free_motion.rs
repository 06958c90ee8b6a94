//! A model released from a posture and left to move under gravity, with viscous joint
//! damping and the model's own closed loops (`motus simulate`): the quickest check of a
//! model's dynamics, with the total energy as a conservation check.

use crate::database::rotational;
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{forward_kinematics, kinetic_energy, potential_energy, Cancel, ConstraintSet, Data, Enforcement, Integrator, Progress, SimulationError, SimulationStats, Simulator};
use motus_io::table::Table;

/// Longest simulated time (s).
pub const MAX_DURATION: f64 = 1e5;
/// Most output rows.
pub const MAX_ROWS: f64 = 1e7;

/// What to simulate.
#[derive(Debug, Clone)]
pub struct FreeMotion {
    /// `builtin:NAME` or a model file.
    pub model: String,
    /// Simulated time (s).
    pub duration: f64,
    /// Initial coordinates by name (deg for rotations, m for translations).
    pub initial: Vec<(String, f64)>,
    /// Viscous damping on every degree of freedom (N·m·s/rad), at least 0.
    pub damping: f64,
    /// The integrator (steps, tolerance).
    pub integrator: Integrator,
    /// Output sampling interval (s).
    pub sample: f64,
}

/// What came out.
#[derive(Debug, Clone)]
pub struct FreeMotionOutcome {
    /// Coordinates (deg or m), speeds (deg/s or m/s) and `total_energy_J` at every sample.
    pub table: Table,
    /// What to tell people: steps, energy drift, final coordinates with units.
    pub lines: Vec<String>,
    /// Why the motion stopped early, if it did (the table holds the samples before).
    pub stopped: Option<SimulationError>,
}

impl FreeMotion {
    /// Simulates, reporting every sample and checking `cancel` between samples.
    pub fn run(&self, progress: &mut dyn Progress, cancel: &Cancel) -> Result<FreeMotionOutcome> {
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !positive(self.duration) || self.duration > MAX_DURATION {
            bail!("the duration must be a positive number of seconds up to {MAX_DURATION}, not {}", self.duration);
        }
        if !positive(self.sample) || self.duration / self.sample > MAX_ROWS {
            bail!("the sampling interval must be positive and give at most {MAX_ROWS} rows, not {} s", self.sample);
        }
        if !(self.damping >= 0.0 && self.damping.is_finite()) {
            bail!("the damping must be zero or positive (N·m·s/rad), not {}: negative damping feeds energy into the model without bound", self.damping);
        }
        let steps_ok = match self.integrator {
            Integrator::SemiImplicitEuler { step } | Integrator::Rk4 { step } => positive(step) && self.duration / step <= 1e9,
            Integrator::DormandPrince { rtol, atol, .. } => positive(rtol) && positive(atol),
        };
        if !steps_ok {
            bail!("the integrator step must be positive (at most 1e9 steps) and tolerances positive");
        }
        let model = motus_io::load_model(&self.model).with_context(|| format!("loading the model {}", self.model))?;
        let mut q = model.default_q();
        if self.initial.is_empty() && model.name == "arm2" {
            q[0] = 45f64.to_radians();
            q[1] = 30f64.to_radians();
        }
        for (name, x) in &self.initial {
            let k = model.q_index(name).ok_or_else(|| anyhow!("'{name}' is not a coordinate of '{}' (known: {})", model.name, model.q_names.join(", ")))?;
            let rotational = model.coordinates().find(|c| &c.name == name).is_some_and(|c| c.kind == motus_core::CoordinateKind::Rotational);
            q[k] = if rotational { x.to_radians() } else { *x };
        }
        let (nq, nv) = (model.nq, model.nv);
        let mut constraints = ConstraintSet::new(&model, motus_core::models::builtin_constraints(&model), Enforcement::Lagrange { alpha: 20.0, beta: 20.0 });
        let constrained = !constraints.constraints.is_empty();
        let mut y = q;
        y.extend(vec![0.0; nv]);
        let mut sim = Simulator::new(&model, self.integrator);
        let mut data = Data::<f64>::new(&model);
        let zero = vec![0.0; nv];
        if let Err(e) = motus_core::aba(&model, &mut data, &y[..nq], &zero, &zero, None) {
            let why = if model.warnings.is_empty() { String::new() } else { format!(" ({})", model.warnings.join("; ")) };
            bail!("{}: cannot simulate: {e}{why}", self.model);
        }
        let energy = |data: &mut Data<f64>, y: &[f64]| {
            forward_kinematics(&model, data, &y[..nq], &y[nq..], &zero);
            kinetic_energy(&model, data) + potential_energy(&model, data)
        };
        let samples = (self.duration / self.sample).round().max(1.0) as usize;
        let damping = self.damping;
        let mut rows: Vec<(f64, Vec<f64>, f64)> = vec![(0.0, y.clone(), energy(&mut data, &y))];
        let (mut stats, mut stopped, mut t) = (SimulationStats::default(), None, 0.0);
        progress.stage("simulation", samples as u64, "samples");
        for k in 1..=samples {
            if cancel.is_cancelled() {
                stopped = Some(SimulationError::Cancelled { time: t });
                break;
            }
            let t1 = (k as f64 * self.sample).min(self.duration);
            let torque = |_: f64, _: &[f64], v: &[f64], tau: &mut [f64]| tau.iter_mut().zip(v).for_each(|(t, v)| *t = -damping * v);
            let step = if constrained { sim.simulate_constrained(&model, &mut constraints, t, t1, &mut y, torque, |_, _| {}) } else { sim.simulate(&model, t, t1, &mut y, torque, |_, _| {}) };
            match step {
                Ok(s) => {
                    stats.steps += s.steps;
                    stats.rejected += s.rejected;
                    stats.evaluations += s.evaluations;
                }
                Err(e) => {
                    stopped = Some(e);
                    break;
                }
            }
            t = t1;
            rows.push((t, y.clone(), energy(&mut data, &y)));
            progress.advance(k as u64);
        }
        progress.finish();
        // Angles in degrees where every configuration entry is a coordinate (no quaternions).
        let degrees = nq == nv;
        let rot = rotational(&model);
        let labels: Vec<String> = model.q_names.iter().cloned().chain(model.v_names.iter().map(|n| format!("{n}_speed"))).chain(std::iter::once("total_energy_J".to_string())).collect();
        let mut table = Table::new(format!("{}_simulation", model.name), labels);
        table.in_degrees = Some(degrees);
        let mut row = Vec::with_capacity(nq + nv + 1);
        for (t, y, e) in &rows {
            row.clear();
            row.extend(y.iter().enumerate().map(|(k, x)| if degrees && rot[k % nv] { x.to_degrees() } else { *x }));
            row.push(*e);
            table.push_row(*t, &row);
        }
        let (e0, e1) = (rows[0].2, rows[rows.len() - 1].2);
        let mut lines = vec![format!("simulated {} for {t:.3} s: {} steps ({} rejected), {} dynamics evaluations{}", model.name, stats.steps, stats.rejected, stats.evaluations, if constrained { format!(", {} built-in constraints", constraints.constraints.len()) } else { String::new() })];
        lines.push(format!("total energy {e0:.6} J -> {e1:.6} J (change {:.3e} J)", e1 - e0));
        let last = &rows[rows.len() - 1].1;
        for c in model.coordinates() {
            if let Some(k) = model.q_index(&c.name) {
                let (v, unit) = if c.kind == motus_core::CoordinateKind::Rotational { (last[k].to_degrees(), "deg") } else { (last[k], "m") };
                lines.push(format!("  final {:<24} {:>10.3} {unit}", c.name, v));
            }
        }
        Ok(FreeMotionOutcome { table, lines, stopped })
    }
}
