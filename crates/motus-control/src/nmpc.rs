//! Nonlinear model predictive control of joint angles (Rusta et al. 2023 §2.7.1, eqs. 35-41): at every
//! control instant the joint torques over a horizon of `N_p + 1` steps of `Δt` minimize the
//! predicted tracking error `Σₙ Σᵢ (θ̂ᵢ(t + nΔt) − θ̄ᵢ(t + nΔt))²` within torque bounds, by
//! Levenberg-Marquardt with the `λ diag(ΓᵀΓ)` damping of eq. 38, the bound projection `Ω` of
//! eq. 40 and the projected first-order stopping test of eq. 41; the first torque is applied
//! and the rest warm-starts the next instant.
//!
//! The prediction holds torque `Tₙ` on `[t + nΔt, t + (n+1)Δt]` and integrates the model with
//! RK4, under the known external forces (`known_forces`, eqs. 29-34's `τ = Jᵀ R_T`); the residuals are the errors at `t + (n+1)Δt`, `n = 0 … N_p` (the error at `t` itself
//! does not depend on the torques), so `Γ` is square. Eq. 37 writes `ψ = e²`, but eqs. 35-36
//! sum `e²` = `Σψ²`, so `ψ = e`. `Γ` is by forward differences.

use crate::controller::Controller;
use crate::external::ExternalForce;
use crate::reference::Reference;
use motus_core::{aba, body_jacobian, forward_kinematics_position, Data, Model, ReferenceFrame};
use nalgebra::{DMatrix, DVector, Vector3};

/// An NMPC joint-angle tracker.
#[derive(Debug, Clone)]
pub struct Nmpc {
    /// The measured (desired) joint angles.
    pub reference: Reference,
    /// Prediction horizon `N_p` (the horizon has `N_p + 1` torque steps).
    pub horizon: usize,
    /// Prediction step `Δt` (s).
    pub step: f64,
    /// RK4 sub-steps per prediction step.
    pub substeps: usize,
    /// Torque bounds per coordinate (N·m).
    pub bounds: Vec<[f64; 2]>,
    /// Optimality tolerance `ε` of eq. 41.
    pub tolerance: f64,
    /// Iteration limit per control instant.
    pub max_iterations: usize,
    /// External forces the prediction model includes, `τ += Jᵀ f(t)` (Rusta et al. 2023 eqs. 29-34:
    /// the measured pushrim reaction at the hand).
    pub known_forces: Vec<ExternalForce>,
    plan: Vec<f64>,
    data: Data<f64>,
    iterations: usize,
    cost: f64,
}

impl Nmpc {
    /// A controller for `model` tracking `reference` with torque bounds `bounds`.
    pub fn new(model: &Model, reference: Reference, horizon: usize, step: f64, bounds: Vec<[f64; 2]>) -> Self {
        Self {
            reference,
            horizon,
            step,
            substeps: 4,
            bounds,
            tolerance: 1e-8,
            max_iterations: 30,
            known_forces: vec![],
            plan: vec![0.0; model.nv * (horizon + 1)],
            data: Data::new(model),
            iterations: 0,
            cost: 0.0,
        }
    }

    fn project(&self, plan: &mut [f64], n: usize) {
        for (k, x) in plan.iter_mut().enumerate() {
            let [lo, hi] = self.bounds[k % n];
            *x = x.clamp(lo, hi);
        }
    }

    /// The residuals `ψ` (predicted minus reference angles) for a torque plan.
    fn residuals(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], plan: &[f64]) -> Vec<f64> {
        let n = model.nv;
        let (mut q, mut v) = (q.to_vec(), v.to_vec());
        let (mut qd, mut vd, mut ad) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let h = self.step / self.substeps as f64;
        let mut out = Vec::with_capacity(n * (self.horizon + 1));
        let Self { data, known_forces: forces, reference, .. } = self;
        let mut total = vec![0.0; n];
        // Accelerations at (time, q, v) under `tau` and the known forces, into `a`.
        let mut accel = |time: f64, q: &[f64], v: &[f64], tau: &[f64], a: &mut [f64]| {
            total.copy_from_slice(tau);
            if !forces.is_empty() {
                forward_kinematics_position(model, data, q);
                for f in forces.iter() {
                    let x = data.world_from_body[f.body].transform_point(&f.point);
                    let force = f.in_ground(time, &x);
                    let j = body_jacobian(model, data, f.body, ReferenceFrame::World);
                    for (c, out) in total.iter_mut().enumerate() {
                        let lin = Vector3::new(j[(3, c)], j[(4, c)], j[(5, c)]) + Vector3::new(j[(0, c)], j[(1, c)], j[(2, c)]).cross(&x);
                        *out += lin.dot(&force);
                    }
                }
            }
            match aba(model, data, q, v, &total, None) {
                Ok(acc) => a.copy_from_slice(acc.as_slice()),
                Err(_) => a.fill(f64::NAN),
            }
        };
        let [mut a1, mut a2, mut a3, mut a4, mut qs, mut v2, mut v3, mut v4] = std::array::from_fn(|_| vec![0.0; n]);
        for step in 0..=self.horizon {
            let tau = &plan[step * n..(step + 1) * n];
            for sub in 0..self.substeps {
                let t0 = t + step as f64 * self.step + sub as f64 * h;
                accel(t0, &q, &v, tau, &mut a1);
                for k in 0..n {
                    qs[k] = q[k] + 0.5 * h * v[k];
                    v2[k] = v[k] + 0.5 * h * a1[k];
                }
                accel(t0 + 0.5 * h, &qs, &v2, tau, &mut a2);
                for k in 0..n {
                    qs[k] = q[k] + 0.5 * h * v2[k];
                    v3[k] = v[k] + 0.5 * h * a2[k];
                }
                accel(t0 + 0.5 * h, &qs, &v3, tau, &mut a3);
                for k in 0..n {
                    qs[k] = q[k] + h * v3[k];
                    v4[k] = v[k] + h * a3[k];
                }
                accel(t0 + h, &qs, &v4, tau, &mut a4);
                for k in 0..n {
                    q[k] += h / 6.0 * (v[k] + 2.0 * v2[k] + 2.0 * v3[k] + v4[k]);
                    v[k] += h / 6.0 * (a1[k] + 2.0 * a2[k] + 2.0 * a3[k] + a4[k]);
                }
            }
            reference.at(t + (step + 1) as f64 * self.step, &mut qd, &mut vd, &mut ad);
            out.extend((0..n).map(|k| q[k] - qd[k]));
        }
        out
    }
}

impl Controller for Nmpc {
    fn torques(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let n = model.nv;
        let m = self.plan.len();
        let mut plan = self.plan.clone();
        self.project(&mut plan, n);
        let mut psi = self.residuals(model, t, q, v, &plan);
        let mut cost: f64 = psi.iter().map(|x| x * x).sum();
        let mut lambda = 1e-3;
        let mut iterations = 0;
        while iterations < self.max_iterations {
            iterations += 1;
            let mut gamma = DMatrix::zeros(m, m);
            for j in 0..m {
                let h = 1e-6 * plan[j].abs().max(1.0);
                let mut probe = plan.clone();
                probe[j] += h;
                let r = self.residuals(model, t, q, v, &probe);
                for i in 0..m {
                    gamma[(i, j)] = (r[i] - psi[i]) / h;
                }
            }
            let r = DVector::from_column_slice(&psi);
            let gtg = gamma.transpose() * &gamma;
            let grad = gamma.transpose() * &r * 2.0;
            // Eq. 41: projected gradient step against the gradient size.
            let mut projected: Vec<f64> = plan.iter().zip(grad.iter()).map(|(x, g)| x - g).collect();
            self.project(&mut projected, n);
            let pg = plan.iter().zip(&projected).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
            if pg * pg <= self.tolerance * grad.amax().max(f64::MIN_POSITIVE) || cost < 1e-24 {
                break;
            }
            let mut improved = false;
            for _ in 0..12 {
                let mut a = gtg.clone();
                for k in 0..m {
                    a[(k, k)] += lambda * gtg[(k, k)].max(1e-12);
                }
                let Some(chol) = a.cholesky() else {
                    lambda *= 10.0;
                    continue;
                };
                let d = chol.solve(&(-(gamma.transpose() * &r)));
                let mut trial: Vec<f64> = plan.iter().zip(d.iter()).map(|(x, dx)| x + dx).collect();
                self.project(&mut trial, n);
                let tpsi = self.residuals(model, t, q, v, &trial);
                let tcost: f64 = tpsi.iter().map(|x| x * x).sum();
                if tcost < cost {
                    plan = trial;
                    psi = tpsi;
                    cost = tcost;
                    lambda = (lambda * 0.3).max(1e-12);
                    improved = true;
                    break;
                }
                lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
        tau.copy_from_slice(&plan[..n]);
        // Receding horizon: shift the plan one step for the next instant's warm start.
        self.plan = plan[n..].iter().chain(&plan[m - n..]).copied().collect();
        self.iterations = iterations;
        self.cost = cost;
    }

    fn internals(&self) -> Vec<(String, f64)> {
        vec![("nmpc_iterations".into(), self.iterations as f64), ("nmpc_predicted_cost_rad2".into(), self.cost)]
    }
}
