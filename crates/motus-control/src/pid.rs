//! PID servoing per coordinate, with the derivative on the measurement (Multon et al. 1997 §3.3):
//! `τ = k_p (θ_d − θ) − k_d θ̇ + k_i ∫ (θ_d − θ) dt`.
//!
//! With [`Pid::stable`], the proportional and derivative terms act on the state predicted one
//! control period `h` ahead, the stable PD of Tan, Liu & Turk (2011, IEEE CG&A 31(4)):
//! `τ = k_p (θ_d(t + h) − θ − h θ̇) − k_d (θ̇ + h θ̈) + k_i ∫ …`, with `θ̈ = θ̈₀ + P τ` the
//! model's (constrained) forward dynamics, so `(I + h K_d P) τ = r − h K_d θ̈₀`. Stiff gains
//! then stay stable at control periods far longer than the fastest closed-loop mode.

use crate::controller::Controller;
use crate::reference::Reference;
use motus_core::{Constraint, ConstraintSet, Enforcement, Model};
use nalgebra::{DMatrix, DVector};

/// A PID controller on every velocity index (models whose `q` and `v` match, no quaternions).
#[derive(Debug, Clone)]
pub struct Pid {
    /// Proportional gains (N·m/rad or N/m).
    pub kp: Vec<f64>,
    /// Derivative gains (N·m·s/rad).
    pub kd: Vec<f64>,
    /// Integral gains (N·m/(rad·s)).
    pub ki: Vec<f64>,
    /// The desired trajectory.
    pub reference: Reference,
    integral: Vec<f64>,
    last_t: Option<f64>,
    desired: (Vec<f64>, Vec<f64>, Vec<f64>),
    prediction: Option<Box<Prediction>>,
}

/// The stable-PD prediction: the model's dynamics (with its constraints) and buffers.
#[derive(Debug, Clone)]
struct Prediction {
    period: f64,
    dynamics: ConstraintSet,
    next: Vec<f64>,
    zero: Vec<f64>,
    free: Vec<f64>,
    mobility: DMatrix<f64>,
    system: DMatrix<f64>,
    rhs: DVector<f64>,
    gain: Vec<f64>,
}

impl Pid {
    /// A PID with these gains tracking `reference`.
    pub fn new(kp: Vec<f64>, kd: Vec<f64>, ki: Vec<f64>, reference: Reference) -> Self {
        let n = kp.len();
        Self { kp, kd, ki, reference, integral: vec![0.0; n], last_t: None, desired: (vec![0.0; n], vec![0.0; n], vec![0.0; n]), prediction: None }
    }

    /// Gains scaled by each joint's inertia `Mₖₖ` at `q` (at least 1e-3 kg·m²): natural
    /// frequency `omega` (rad/s), critical damping, and integral action `kᵢ = 2 k_p` for gravity.
    pub fn scaled_by_inertia(model: &Model, q: &[f64], omega: f64, reference: Reference) -> Self {
        let mut data = motus_core::Data::new(model);
        let mass = motus_core::crba(model, &mut data, q);
        let inertia: Vec<f64> = (0..model.nv).map(|k| mass[(k, k)].max(1e-3)).collect();
        let kp: Vec<f64> = inertia.iter().map(|i| omega * omega * i).collect();
        let kd = inertia.iter().map(|i| 2.0 * omega * i).collect();
        let ki = kp.iter().map(|k| 2.0 * k).collect();
        Self::new(kp, kd, ki, reference)
    }

    /// The stable PD (module docs) for control period `period` (s) on `model` with its
    /// `constraints`, enforced as in the simulation.
    pub fn stable(mut self, model: &Model, constraints: Vec<Constraint>, enforcement: Enforcement, period: f64) -> Self {
        let n = model.nv;
        self.prediction = Some(Box::new(Prediction {
            period,
            dynamics: ConstraintSet::new(model, constraints, enforcement),
            next: vec![0.0; n],
            zero: vec![0.0; n],
            free: vec![0.0; n],
            mobility: DMatrix::zeros(n, n),
            system: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            gain: vec![0.0; n],
        }));
        self
    }
}

impl Prediction {
    /// Overwrites `tau = r` with the solution of `(I + h K_d P) τ = r − h K_d θ̈₀`, by
    /// `τ = r' − h G (I + h G P G)⁻¹ G P r'` with `G = K_d^½` (an SPD solve); falls back to
    /// the unpredicted terms if the dynamics fail.
    fn solve(&mut self, model: &Model, q: &[f64], v: &[f64], kd: &[f64], tau: &mut [f64]) {
        let h = self.period;
        if self.dynamics.acceleration(model, q, v, &self.zero, &mut self.free).is_err() {
            return;
        }
        self.dynamics.mobility(model, &mut self.mobility);
        let n = tau.len();
        for (g, k) in self.gain.iter_mut().zip(kd) {
            *g = k.max(0.0).sqrt();
        }
        let g = &self.gain;
        for j in 0..n {
            tau[j] -= h * g[j] * g[j] * self.free[j];
        }
        for r in 0..n {
            self.rhs[r] = g[r] * (0..n).map(|c| self.mobility[(r, c)] * tau[c]).sum::<f64>();
            for c in 0..n {
                self.system[(r, c)] = h * g[r] * self.mobility[(r, c)] * g[c] + if r == c { 1.0 } else { 0.0 };
            }
        }
        let Some(chol) = nalgebra::Cholesky::new(std::mem::replace(&mut self.system, DMatrix::zeros(0, 0))) else {
            self.system = DMatrix::zeros(n, n);
            return;
        };
        chol.solve_mut(&mut self.rhs);
        self.system = chol.unpack();
        for j in 0..n {
            tau[j] -= h * g[j] * self.rhs[j];
        }
    }
}

impl Controller for Pid {
    fn torques(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let (qd, vd, ad) = (&mut self.desired.0, &mut self.desired.1, &mut self.desired.2);
        self.reference.at(t, qd, vd, ad);
        let dt = self.last_t.map_or(0.0, |l| t - l);
        self.last_t = Some(t);
        for j in 0..tau.len() {
            self.integral[j] += (qd[j] - q[j]) * dt;
        }
        match self.prediction.as_deref_mut() {
            None => {
                for j in 0..tau.len() {
                    tau[j] = self.kp[j] * (qd[j] - q[j]) - self.kd[j] * v[j] + self.ki[j] * self.integral[j];
                }
            }
            Some(p) => {
                let h = p.period;
                self.reference.at(t + h, &mut p.next, vd, ad);
                for j in 0..tau.len() {
                    tau[j] = self.kp[j] * (p.next[j] - q[j] - h * v[j]) - self.kd[j] * v[j] + self.ki[j] * self.integral[j];
                }
                p.solve(model, q, v, &self.kd, tau);
            }
        }
    }

    fn internals(&self) -> Vec<(String, f64)> {
        self.integral.iter().enumerate().map(|(j, x)| (format!("integral_{j}"), *x)).collect()
    }
}
