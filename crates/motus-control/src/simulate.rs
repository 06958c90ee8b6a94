//! The closed loop of Multon et al. 1997 (figure 2): at every control instant the controller reads the
//! state and sets the torques, held constant (zero-order hold) while the multibody dynamics
//! are integrated to the next instant; the state database records time, coordinates,
//! speeds, accelerations, torques, the controller's internals and the constraint forces.

use crate::controller::Controller;
use motus_core::{aba, Cancel, ConstraintSet, Data, Integrator, Model, Progress, SimulationError, Silent, Simulator};

/// How to run a closed-loop simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationOptions {
    /// Duration (s).
    pub duration: f64,
    /// Control rate (Hz).
    pub control_rate: f64,
    /// Integrator between control instants.
    pub integrator: Integrator,
}

/// The state database of a run, one row per control instant.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Record {
    /// Times (s).
    pub time: Vec<f64>,
    /// Configurations.
    pub q: Vec<Vec<f64>>,
    /// Speeds.
    pub v: Vec<Vec<f64>>,
    /// Accelerations under the torques of the instant (and the constraints).
    pub a: Vec<Vec<f64>>,
    /// Torques applied from this instant to the next.
    pub tau: Vec<Vec<f64>>,
    /// Names of the controller's internal signals.
    pub internal_names: Vec<String>,
    /// Their values.
    pub internals: Vec<Vec<f64>>,
}

/// Runs `controller` on `model` from `(q0, v0)`.
pub fn simulate(model: &Model, controller: &mut dyn Controller, q0: &[f64], v0: &[f64], options: &SimulationOptions) -> Result<Record, SimulationError> {
    simulate_constrained(model, controller, None, q0, v0, options)
}

/// Runs `controller` on `model` from `(q0, v0)` with `constraints` enforced at every
/// integrator stage; their multipliers are recorded after the controller's internals.
pub fn simulate_constrained(
    model: &Model,
    controller: &mut dyn Controller,
    constraints: Option<&mut ConstraintSet>,
    q0: &[f64],
    v0: &[f64],
    options: &SimulationOptions,
) -> Result<Record, SimulationError> {
    match simulate_with_progress(model, controller, constraints, q0, v0, options, &mut Silent, &Cancel::new()) {
        (record, None) => Ok(record),
        (_, Some(e)) => Err(e),
    }
}

/// As [`simulate_constrained`], but a failure (divergence, singular dynamics, a constraint
/// beyond its tolerance) keeps the record up to the last completed control instant, returned
/// with the error. `progress` hears of every control instant (one stage, "simulation");
/// `cancel` is checked before each instant after the first, and a cancelled run ends with
/// [`SimulationError::Cancelled`] and the instants done so far.
pub fn simulate_with_progress(
    model: &Model,
    controller: &mut dyn Controller,
    mut constraints: Option<&mut ConstraintSet>,
    q0: &[f64],
    v0: &[f64],
    options: &SimulationOptions,
    progress: &mut dyn Progress,
    cancel: &Cancel,
) -> (Record, Option<SimulationError>) {
    let period = 1.0 / options.control_rate;
    let steps = (options.duration * options.control_rate).round() as usize;
    let mut sim = Simulator::new(model, options.integrator);
    let mut data = Data::new(model);
    let mut y: Vec<f64> = q0.iter().chain(v0).copied().collect();
    let mut tau = vec![0.0; model.nv];
    let mut acc = vec![0.0; model.nv];
    let mut record = Record::default();
    progress.stage("simulation", steps as u64 + 1, "control instants");
    for k in 0..=steps {
        let t = k as f64 * period;
        if k > 0 && cancel.is_cancelled() {
            progress.finish();
            return (record, Some(SimulationError::Cancelled { time: (k - 1) as f64 * period }));
        }
        let (q, v) = y.split_at(model.nq);
        tau.fill(0.0);
        controller.torques(model, t, q, v, &mut tau);
        let mut internals = controller.internals();
        let dynamics = match constraints.as_deref_mut() {
            Some(c) => {
                let solved = c.acceleration(model, q, v, &tau, &mut acc).map_err(|source| SimulationError::Dynamics { time: t, source });
                internals.extend(c.multipliers.iter().enumerate().map(|(k, x)| (format!("constraint_{k}"), *x)));
                solved.and_then(|_| c.check(model, t))
            }
            None => aba(model, &mut data, q, v, &tau, None).map(|a| acc.copy_from_slice(a.as_slice())).map_err(|source| SimulationError::Dynamics { time: t, source }),
        };
        if let Err(e) = dynamics {
            progress.finish();
            return (record, Some(e));
        }
        if record.internal_names.is_empty() {
            record.internal_names = internals.iter().map(|(n, _)| n.clone()).collect();
        }
        record.time.push(t);
        record.q.push(q.to_vec());
        record.v.push(v.to_vec());
        record.a.push(acc.clone());
        record.tau.push(tau.clone());
        record.internals.push(internals.iter().map(|(_, x)| *x).collect());
        progress.advance(k as u64 + 1);
        if k == steps {
            break;
        }
        let held = &tau;
        let step = match constraints.as_deref_mut() {
            Some(c) => sim.simulate_constrained(model, c, t, t + period, &mut y, |_, _, _, out| out.copy_from_slice(held), |_, _| {}),
            None => sim.simulate(model, t, t + period, &mut y, |_, _, _, out| out.copy_from_slice(held), |_, _| {}),
        };
        if let Err(e) = step {
            progress.finish();
            return (record, Some(e));
        }
    }
    progress.finish();
    (record, None)
}
