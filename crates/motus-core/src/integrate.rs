//! Time integration of `M(q) v̇ + b(q, v) = τ(t, q, v)` with forward dynamics by ABA, or by
//! [`ConstraintSet::acceleration`] when constraints are enforced:
//! semi-implicit (symplectic) Euler, classical RK4, and adaptive Dormand-Prince 5(4)
//! (Hairer, Nørsett & Wanner, Solving ODEs I, §II.5) with its embedded error estimate.
//! Quaternions are integrated through `q̇ = ½ q ⊗ (0, ω)` and renormalized after every step.

use crate::aba::aba;
use crate::constraints::ConstraintSet;
use crate::data::Data;
use crate::model::Model;
use crate::simulation_error::SimulationError;

/// Which integration scheme to use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integrator {
    /// `v ← v + h a(q, v)`, then `q ← q ⊕ h v` (first order, symplectic), fixed step.
    SemiImplicitEuler {
        /// Step (s).
        step: f64,
    },
    /// Classical fourth-order Runge-Kutta, fixed step.
    Rk4 {
        /// Step (s).
        step: f64,
    },
    /// Dormand-Prince 5(4) with step-size control.
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step (s).
        max_step: f64,
    },
}

/// Counters of one simulation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SimulationStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (adaptive only).
    pub rejected: usize,
    /// Calls to forward dynamics.
    pub evaluations: usize,
}

const A: [[f64; 6]; 6] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Fifth-order minus fourth-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The buffers and step size of the Dormand-Prince 5(4) pair, shared by [`Simulator`] and
/// [`OdeSolver`].
#[derive(Debug, Clone)]
struct Stages {
    k: [Vec<f64>; 7],
    y_stage: Vec<f64>,
    y_new: Vec<f64>,
    h: f64,
}

impl Stages {
    fn new(n: usize, h: f64) -> Self {
        Self { k: std::array::from_fn(|_| vec![0.0; n]), y_stage: vec![0.0; n], y_new: vec![0.0; n], h }
    }

    /// Stages 1–6 of a step of size `h` from `(t, y)`, with `k[0] = f(t, y)` already: the
    /// fifth-order solution goes to `y_new`; returns the RMS of the embedded error scaled by
    /// `atol + rtol·max(|y|, |y_new|)`.
    fn attempt<E>(&mut self, t: f64, h: f64, y: &[f64], (rtol, atol): (f64, f64), f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>) -> Result<f64, E> {
        let n = y.len();
        for s in 1..7 {
            for i in 0..n {
                let mut acc = 0.0;
                for (j, aij) in A[s - 1].iter().enumerate().take(s) {
                    acc += aij * self.k[j][i];
                }
                self.y_stage[i] = y[i] + h * acc;
            }
            f(t + C[s] * h, &self.y_stage, &mut self.k[s])?;
        }
        self.y_new.copy_from_slice(&self.y_stage);
        let mut err = 0.0;
        for i in 0..n {
            let mut e = 0.0;
            for (j, ej) in E.iter().enumerate() {
                e += ej * self.k[j][i];
            }
            let sc = atol + rtol * y[i].abs().max(self.y_new[i].abs());
            err += (h * e / sc).powi(2);
        }
        Ok((err / n.max(1) as f64).sqrt())
    }

    /// After [`Stages::attempt`] with step `h`: accepts (`y ← y_new`, the last stage becomes
    /// the next first, first same as last) when `err ≤ 1`, and adapts the step either way
    /// (factor `0.9 err^(−1/5)` within [0.2, 5], a tenth after a non-finite error).
    fn control(&mut self, h: f64, err: f64, y: &mut [f64]) -> bool {
        if !err.is_finite() {
            self.h = h * 0.1;
            return false;
        }
        let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
        if err <= 1.0 {
            y.copy_from_slice(&self.y_new);
            self.k.swap(0, 6);
            self.h = h * factor;
            true
        } else {
            self.h = h * factor.min(1.0);
            false
        }
    }
}

/// A reusable simulator: state `y = (q, v)` of size nq + nv and all stage buffers.
#[derive(Debug, Clone)]
pub struct Simulator {
    /// The integration scheme.
    pub integrator: Integrator,
    data: Data<f64>,
    tau: Vec<f64>,
    stages: Stages,
    fsal_valid: bool,
}

impl Simulator {
    /// Allocates the buffers for `model`.
    pub fn new(model: &Model, integrator: Integrator) -> Self {
        let n = model.nq + model.nv;
        let h0 = match integrator {
            Integrator::SemiImplicitEuler { step } | Integrator::Rk4 { step } => step,
            Integrator::DormandPrince { max_step, .. } => max_step.min(1e-3),
        };
        Self {
            integrator,
            data: Data::new(model),
            tau: vec![0.0; model.nv],
            stages: Stages::new(n, h0),
            fsal_valid: false,
        }
    }

    /// `dy/dt = (q̇(q, v), a(q, v, τ))` into `out`, with `data` and `tau` as workspace.
    #[allow(clippy::too_many_arguments)]
    fn derivative<F>(
        data: &mut Data<f64>,
        tau: &mut [f64],
        model: &Model,
        t: f64,
        y: &[f64],
        out: &mut [f64],
        torque: &mut F,
        constraints: &mut Option<&mut ConstraintSet>,
    ) -> Result<(), SimulationError>
    where
        F: FnMut(f64, &[f64], &[f64], &mut [f64]),
    {
        Self::check_finite(model, t, y)?;
        let (q, v) = y.split_at(model.nq);
        tau.fill(0.0);
        torque(t, q, v, tau);
        if let Some(i) = tau.iter().position(|x| !x.is_finite()) {
            return Err(SimulationError::NotFinite { time: t, coordinate: format!("{} (applied force)", model.v_names[i]) });
        }
        match constraints {
            Some(c) => c.acceleration(model, q, v, tau, &mut out[model.nq..]),
            None => aba(model, data, q, v, tau, None).map(|ddq| out[model.nq..].copy_from_slice(ddq.as_slice())),
        }
        .map_err(|source| SimulationError::Dynamics { time: t, source })?;
        model.qdot(q, v, &mut out[..model.nq]);
        Ok(())
    }

    fn check_finite(model: &Model, t: f64, y: &[f64]) -> Result<(), SimulationError> {
        if let Some(i) = y.iter().position(|x| !x.is_finite()) {
            let coordinate = if i < model.nq { model.q_names[i].clone() } else { format!("{} (speed)", model.v_names[i - model.nq]) };
            return Err(SimulationError::NotFinite { time: t, coordinate });
        }
        Ok(())
    }

    /// Integrates from `t0` to `t1`, with the state `y = [q; v]` updated in place. `torque`
    /// writes the joint torques for `(t, q, v)` (pre-zeroed). `observe(t, y)` is called at
    /// the start and after every accepted step.
    pub fn simulate<F, O>(&mut self, model: &Model, t0: f64, t1: f64, y: &mut [f64], torque: F, observe: O) -> Result<SimulationStats, SimulationError>
    where
        F: FnMut(f64, &[f64], &[f64], &mut [f64]),
        O: FnMut(f64, &[f64]),
    {
        self.run(model, t0, t1, y, torque, observe, None)
    }

    /// As [`Self::simulate`], with `constraints` enforced at every stage by
    /// [`ConstraintSet::acceleration`] (its multipliers are those of the last stage).
    #[allow(clippy::too_many_arguments)]
    pub fn simulate_constrained<F, O>(
        &mut self,
        model: &Model,
        constraints: &mut ConstraintSet,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        torque: F,
        observe: O,
    ) -> Result<SimulationStats, SimulationError>
    where
        F: FnMut(f64, &[f64], &[f64], &mut [f64]),
        O: FnMut(f64, &[f64]),
    {
        self.run(model, t0, t1, y, torque, observe, Some(constraints))
    }

    #[allow(clippy::too_many_arguments)]
    fn run<F, O>(
        &mut self,
        model: &Model,
        t0: f64,
        t1: f64,
        y: &mut [f64],
        mut torque: F,
        mut observe: O,
        mut constraints: Option<&mut ConstraintSet>,
    ) -> Result<SimulationStats, SimulationError>
    where
        F: FnMut(f64, &[f64], &[f64], &mut [f64]),
        O: FnMut(f64, &[f64]),
    {
        assert_eq!(y.len(), model.nq + model.nv, "state must be [q; v]");
        let mut stats = SimulationStats::default();
        let mut t = t0;
        self.fsal_valid = false;
        observe(t, y);
        while t < t1 - 1e-14 * t1.abs().max(1.0) {
            match self.integrator {
                Integrator::SemiImplicitEuler { step } => {
                    let h = step.min(t1 - t);
                    let Stages { k, y_new, .. } = &mut self.stages;
                    Self::derivative(&mut self.data, &mut self.tau, model, t, y, &mut k[0], &mut torque, &mut constraints)?;
                    stats.evaluations += 1;
                    let (q, v) = y.split_at_mut(model.nq);
                    for (vi, ai) in v.iter_mut().zip(&k[0][model.nq..]) {
                        *vi += h * ai;
                    }
                    y_new[..model.nq].copy_from_slice(q);
                    model.integrate(&y_new[..model.nq], v, h, q);
                    t += h;
                }
                Integrator::Rk4 { step } => {
                    let h = step.min(t1 - t);
                    self.rk4_step(model, t, h, y, &mut torque, &mut constraints)?;
                    stats.evaluations += 4;
                    t += h;
                }
                Integrator::DormandPrince { rtol, atol, max_step } => {
                    let accepted = self.dopri_step(model, t, t1, y, (rtol, atol, max_step), &mut torque, &mut stats, &mut constraints)?;
                    t = accepted;
                }
            }
            model.normalize(&mut y[..model.nq]);
            Self::check_finite(model, t, y)?;
            stats.steps += 1;
            observe(t, y);
        }
        Ok(stats)
    }

    fn rk4_step<F>(&mut self, model: &Model, t: f64, h: f64, y: &mut [f64], torque: &mut F, constraints: &mut Option<&mut ConstraintSet>) -> Result<(), SimulationError>
    where
        F: FnMut(f64, &[f64], &[f64], &mut [f64]),
    {
        let n = y.len();
        let Stages { k, y_stage, .. } = &mut self.stages;
        Self::derivative(&mut self.data, &mut self.tau, model, t, y, &mut k[0], torque, constraints)?;
        for (stage, (frac, src)) in [(0.5, 0), (0.5, 1), (1.0, 2)].into_iter().enumerate() {
            for i in 0..n {
                y_stage[i] = y[i] + frac * h * k[src][i];
            }
            Self::derivative(&mut self.data, &mut self.tau, model, t + frac * h, y_stage, &mut k[stage + 1], torque, constraints)?;
        }
        for i in 0..n {
            y[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        }
        Ok(())
    }

    /// One accepted Dormand-Prince step (retrying smaller steps as needed); returns the new time.
    #[allow(clippy::too_many_arguments)]
    fn dopri_step<F>(
        &mut self,
        model: &Model,
        t: f64,
        t1: f64,
        y: &mut [f64],
        (rtol, atol, max_step): (f64, f64, f64),
        torque: &mut F,
        stats: &mut SimulationStats,
        constraints: &mut Option<&mut ConstraintSet>,
    ) -> Result<f64, SimulationError>
    where
        F: FnMut(f64, &[f64], &[f64], &mut [f64]),
    {
        let (data, tau) = (&mut self.data, &mut self.tau);
        let mut f = |t: f64, y: &[f64], out: &mut [f64]| Self::derivative(data, tau, model, t, y, out, torque, constraints);
        if !self.fsal_valid {
            f(t, y, &mut self.stages.k[0])?;
            stats.evaluations += 1;
            self.fsal_valid = true;
        }
        loop {
            let h = self.stages.h.min(max_step).min(t1 - t);
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(SimulationError::StepSizeUnderflow { time: t, step: h });
            }
            let err = self.stages.attempt(t, h, y, (rtol, atol), &mut f)?;
            stats.evaluations += 6;
            if self.stages.control(h, err, y) {
                return Ok(t + h);
            }
            stats.rejected += 1;
        }
    }
}

/// Dormand-Prince 5(4) for any first-order system `ẏ = f(t, y)` (the same tableau and step
/// control as [`Simulator`]), with its stage buffers allocated once: for states that are not
/// a multibody `(q, v)` alone, e.g. muscle activations and fiber lengths.
#[derive(Debug, Clone)]
pub struct OdeSolver {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step (s).
    pub max_step: f64,
    stages: Stages,
}

impl OdeSolver {
    /// A solver for states of size `n`.
    pub fn new(n: usize, rtol: f64, atol: f64, max_step: f64) -> Self {
        Self { rtol, atol, max_step, stages: Stages::new(n, max_step.min(1e-3)) }
    }

    /// Integrates `y` from `t0` to `t1` in place; `f(t, y, ẏ)` writes the derivative and may
    /// fail. Returns the accepted and rejected steps, or the error of `f`, or `Err(None)`
    /// when the step size underflows.
    pub fn integrate<E>(&mut self, t0: f64, t1: f64, y: &mut [f64], mut f: impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>) -> Result<SimulationStats, Option<E>> {
        assert_eq!(y.len(), self.stages.y_new.len(), "state size differs from the solver's");
        let mut stats = SimulationStats::default();
        let mut t = t0;
        if t1 <= t0 {
            return Ok(stats);
        }
        f(t, y, &mut self.stages.k[0]).map_err(Some)?;
        stats.evaluations += 1;
        while t < t1 - 1e-14 * t1.abs().max(1.0) {
            let h = self.stages.h.min(self.max_step).min(t1 - t);
            if h < 1e-14 * t.abs().max(1.0) {
                return Err(None);
            }
            let err = self.stages.attempt(t, h, y, (self.rtol, self.atol), &mut f).map_err(Some)?;
            stats.evaluations += 6;
            if self.stages.control(h, err, y) {
                t += h;
                stats.steps += 1;
            } else {
                stats.rejected += 1;
            }
        }
        Ok(stats)
    }
}

#[cfg(test)]
mod ode_tests {
    use super::OdeSolver;

    #[test]
    fn ode_solver_follows_closed_forms() {
        let mut decay = OdeSolver::new(1, 1e-10, 1e-12, 0.1);
        let mut y = [1.0];
        decay.integrate(0.0, 2.0, &mut y, |_, y, dy| -> Result<(), ()> {
            dy[0] = -3.0 * y[0];
            Ok(())
        }).unwrap();
        assert!((y[0] - (-6.0f64).exp()).abs() < 1e-10, "exp(−3t): {}", y[0] - (-6.0f64).exp());
        let mut spring = OdeSolver::new(2, 1e-10, 1e-12, 0.05);
        let mut y = [1.0, 0.0];
        let stats = spring.integrate(0.0, 10.0, &mut y, |_, y, dy| -> Result<(), ()> {
            dy.copy_from_slice(&[y[1], -4.0 * y[0]]);
            Ok(())
        }).unwrap();
        assert!((y[0] - 20.0f64.cos()).abs() < 1e-8 && (y[1] + 2.0 * 20.0f64.sin()).abs() < 2e-8, "cos 2t: {y:?}");
        assert!(stats.steps > 0);
        let fails = spring.integrate(0.0, 1.0, &mut y, |t, _, _| if t > 0.5 { Err("stop") } else { Ok(()) });
        assert_eq!(fails.unwrap_err(), Some("stop"));
    }
}
