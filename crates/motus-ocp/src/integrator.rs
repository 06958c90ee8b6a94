//! The forced variational integrator: the discrete Euler-Lagrange equations solved forward,
//! `D₁L_d(q_k, q_{k+1}) + D₂L_d(q_{k−1}, q_k) + f⁺_{k−1} + f⁻_k + h G(q_k)ᵀ λ_k = 0` with
//! `g(q_{k+1}) = 0` (the unit norm of every quaternion), by Newton's method on
//! `(q_{k+1}, λ_k)` (Marsden & West 2001, §3.2; Leyendecker, Marsden & Ortiz 2008). It
//! conserves the momentum maps of the discrete Lagrangian's symmetries exactly and keeps the
//! energy error bounded (Marsden & West 2001, §4.3). The step's generalized force `τ_k` (on
//! the quasi-velocities) is held over the interval: `f⁻_k = f⁺_k = h/2 N(q_k)ᵀ τ_k`.

use crate::discrete::{embedded_momentum, slot_derivatives, Mechanics, Quadrature, Workspace};
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// Why a step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// Newton's method did not converge.
    #[error("the discrete Euler-Lagrange equations did not converge at step {step} (residual {residual:.3e})")]
    NoConvergence {
        /// The step.
        step: usize,
        /// The last residual norm.
        residual: f64,
    },
}

/// A variational integrator for one model and step.
#[derive(Debug)]
pub struct VariationalIntegrator<'m> {
    mech: &'m Mechanics,
    quadrature: Quadrature,
    h: f64,
    ws: Workspace<f64>,
    ws_dual: Workspace<Dual64>,
    d1: Vec<f64>,
    d2: Vec<f64>,
    rhs: Vec<f64>,
    force: Vec<f64>,
    embedded: Vec<f64>,
    residual: Vec<f64>,
    jac: DMatrix<f64>,
    qa_dual: Vec<Dual64>,
    qb_dual: Vec<Dual64>,
    d1_dual: Vec<Dual64>,
    d2_dual: Vec<Dual64>,
    /// The constraint multipliers of the last step.
    pub lambda: Vec<f64>,
    trial: Vec<f64>,
    trial_lambda: Vec<f64>,
    sum: Vec<f64>,
}

impl<'m> VariationalIntegrator<'m> {
    /// An integrator with step `h` (s).
    pub fn new(mech: &'m Mechanics, quadrature: Quadrature, h: f64) -> Self {
        let (nq, nv, nc) = (mech.nq(), mech.nv(), mech.quaternions.len());
        Self {
            mech,
            quadrature,
            h,
            ws: Workspace::new(mech),
            ws_dual: Workspace::new(mech),
            d1: vec![0.0; nq],
            d2: vec![0.0; nq],
            rhs: vec![0.0; nq],
            force: vec![0.0; nv],
            embedded: vec![0.0; nq],
            residual: vec![0.0; nq + nc],
            jac: DMatrix::zeros(nq + nc, nq + nc),
            qa_dual: vec![Dual64::from(0.0); nq],
            qb_dual: vec![Dual64::from(0.0); nq],
            d1_dual: vec![Dual64::from(0.0); nq],
            d2_dual: vec![Dual64::from(0.0); nq],
            lambda: vec![0.0; nc],
            trial: vec![0.0; nq],
            trial_lambda: vec![0.0; nc],
            sum: vec![0.0; nv],
        }
    }

    /// Adds `N(q)ᵀ (scale·a + b)` to `rhs`.
    fn add_force(&mut self, q: &[f64], a: &[f64], scale: f64, b: &[f64]) {
        for i in 0..self.force.len() {
            self.force[i] = scale * a[i] + b[i];
        }
        self.mech.embed_force(q, &self.force, &mut self.embedded);
        for i in 0..self.rhs.len() {
            self.rhs[i] += self.embedded[i];
        }
    }

    /// The first step from `(q₀, v₀)` under `τ₀`, by the forced discrete Legendre transform
    /// `N(q₀)ᵀ M(q₀) v₀ = −D₁L_d(q₀, q₁) − f⁻₀ − h/2 G(q₀)ᵀ λ₀`. `node` is a generalized
    /// impulse at `q₀` on the quasi-velocities (a held point's `h/2 Jᵀ F`; zeros when nothing
    /// is held).
    ///
    /// # Errors
    /// Newton's method does not converge.
    pub fn first_step(&mut self, q0: &[f64], v0: &[f64], tau0: &[f64], node: &[f64], q1: &mut [f64]) -> Result<(), StepError> {
        self.mech.model.qdot(q0, v0, &mut self.embedded);
        for i in 0..q0.len() {
            q1[i] = q0[i] + self.h * self.embedded[i];
        }
        self.first_step_from(q0, v0, tau0, node, q1)
    }

    /// [`first_step`](Self::first_step) with Newton started from `q1` as given.
    ///
    /// # Errors
    /// Newton's method does not converge.
    pub fn first_step_from(&mut self, q0: &[f64], v0: &[f64], tau0: &[f64], node: &[f64], q1: &mut [f64]) -> Result<(), StepError> {
        embedded_momentum(self.mech, &mut self.ws, q0, v0, &mut self.rhs);
        self.add_force(q0, tau0, 0.5 * self.h, node);
        self.solve(q0, q1, 0.5, 0)
    }

    /// One step: `q_{k+1}` from `q_{k−1}`, `q_k`, the forces of the two intervals and a
    /// generalized impulse `node` at `q_k` (a held point's `h Jᵀ F`), all on the
    /// quasi-velocities.
    ///
    /// # Errors
    /// Newton's method does not converge.
    #[allow(clippy::too_many_arguments)]
    pub fn step(&mut self, q_prev: &[f64], q: &[f64], tau_prev: &[f64], tau: &[f64], node: &[f64], q_next: &mut [f64], k: usize) -> Result<(), StepError> {
        for i in 0..self.mech.nq() {
            q_next[i] = 2.0 * q[i] - q_prev[i];
        }
        self.step_from(q_prev, q, tau_prev, tau, node, q_next, k)
    }

    /// [`step`](Self::step) with Newton started from `q_next` as given.
    ///
    /// # Errors
    /// Newton's method does not converge.
    #[allow(clippy::too_many_arguments)]
    pub fn step_from(&mut self, q_prev: &[f64], q: &[f64], tau_prev: &[f64], tau: &[f64], node: &[f64], q_next: &mut [f64], k: usize) -> Result<(), StepError> {
        slot_derivatives(self.mech, &mut self.ws, self.quadrature, q_prev, q, self.h, &mut self.d1, &mut self.d2);
        self.rhs.copy_from_slice(&self.d2);
        for i in 0..self.force.len() {
            self.sum[i] = tau_prev[i] + tau[i];
        }
        let sum = std::mem::take(&mut self.sum);
        self.add_force(q, &sum, 0.5 * self.h, node);
        self.sum = sum;
        self.solve(q, q_next, 1.0, k)
    }

    /// The residual of the step's equations at `(x, λ)` into `self.residual`; its max norm.
    fn residual_at(&mut self, q: &[f64], x: &[f64], lambda: &[f64], w: f64) -> f64 {
        let nq = self.mech.nq();
        slot_derivatives(self.mech, &mut self.ws, self.quadrature, q, x, self.h, &mut self.d1, &mut self.d2);
        for i in 0..nq {
            self.residual[i] = self.d1[i] + self.rhs[i];
        }
        for (c, j) in self.mech.quaternions.iter().enumerate() {
            for a in 0..4 {
                self.residual[j.q + a] += w * self.h * 2.0 * q[j.q + a] * lambda[c];
            }
            self.residual[nq + c] = (0..4).map(|a| x[j.q + a] * x[j.q + a]).sum::<f64>() - 1.0;
        }
        self.residual.iter().fold(0.0, |m, r| if r.is_finite() { m.max(r.abs()) } else { f64::INFINITY })
    }

    /// Newton on `D₁L_d(q, x) + rhs + w h G(q)ᵀ λ = 0`, `g(x) = 0`, starting from `x`, with
    /// backtracking on the residual's norm (long steps of a stiff model can throw a full
    /// Newton step far off).
    fn solve(&mut self, q: &[f64], x: &mut [f64], w: f64, step: usize) -> Result<(), StepError> {
        let (nq, nc) = (self.mech.nq(), self.mech.quaternions.len());
        let scale = 1.0 + self.rhs.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        let lambda = std::mem::take(&mut self.lambda);
        let mut residual = self.residual_at(q, x, &lambda, w);
        self.lambda = lambda;
        let mut polished = false;
        for _ in 0..50 {
            // One Newton step past the tolerance takes the residual to round-off, so that
            // conserved momenta do not drift by the tolerance at every step.
            if polished || residual == 0.0 {
                return Ok(());
            }
            polished = residual <= 1e-12 * scale;
            self.jac.fill(0.0);
            for col in 0..nq {
                for i in 0..nq {
                    self.qa_dual[i] = Dual64::from(q[i]);
                    self.qb_dual[i] = Dual64::new(x[i], if i == col { 1.0 } else { 0.0 });
                }
                slot_derivatives(self.mech, &mut self.ws_dual, self.quadrature, &self.qa_dual, &self.qb_dual, Dual64::from(self.h), &mut self.d1_dual, &mut self.d2_dual);
                for i in 0..nq {
                    self.jac[(i, col)] = self.d1_dual[i].eps;
                }
            }
            for (c, j) in self.mech.quaternions.iter().enumerate() {
                for a in 0..4 {
                    self.jac[(j.q + a, nq + c)] = w * self.h * 2.0 * q[j.q + a];
                    self.jac[(nq + c, j.q + a)] = 2.0 * x[j.q + a];
                }
            }
            let Some(dx) = self.jac.clone().lu().solve(&DVector::from_column_slice(&self.residual)) else {
                break;
            };
            let mut alpha = 1.0;
            loop {
                for i in 0..nq {
                    self.trial[i] = x[i] - alpha * dx[i];
                }
                for c in 0..nc {
                    self.trial_lambda[c] = self.lambda[c] - alpha * dx[nq + c];
                }
                let (trial, trial_lambda) = (std::mem::take(&mut self.trial), std::mem::take(&mut self.trial_lambda));
                let r = self.residual_at(q, &trial, &trial_lambda, w);
                self.trial = trial;
                self.trial_lambda = trial_lambda;
                if r < residual || alpha < 1e-6 || polished {
                    x.copy_from_slice(&self.trial);
                    self.lambda.copy_from_slice(&self.trial_lambda);
                    residual = r;
                    break;
                }
                alpha *= 0.5;
            }
        }
        if residual <= 1e-10 * scale {
            return Ok(());
        }
        Err(StepError::NoConvergence { step, residual })
    }
}

/// Integrates from `(q₀, v₀)` over `steps` steps under the generalized forces on the
/// quasi-velocities `tau(k, out)` held over each interval; returns `q₀ … q_steps`.
///
/// # Errors
/// A step does not converge.
pub fn simulate(
    mech: &Mechanics,
    quadrature: Quadrature,
    h: f64,
    q0: &[f64],
    v0: &[f64],
    steps: usize,
    mut tau: impl FnMut(usize, &mut [f64]),
) -> Result<Vec<Vec<f64>>, StepError> {
    let (nq, nv) = (mech.nq(), mech.nv());
    let mut vi = VariationalIntegrator::new(mech, quadrature, h);
    let mut out = vec![q0.to_vec()];
    if steps == 0 {
        return Ok(out);
    }
    let mut tau_prev = vec![0.0; nv];
    let mut tau_k = vec![0.0; nv];
    tau(0, &mut tau_prev);
    let mut q1 = vec![0.0; nq];
    let zero = vec![0.0; nv];
    vi.first_step(q0, v0, &tau_prev, &zero, &mut q1)?;
    out.push(q1);
    for k in 1..steps {
        tau(k, &mut tau_k);
        let mut next = vec![0.0; nq];
        vi.step(&out[k - 1], &out[k], &tau_prev, &tau_k, &zero, &mut next, k)?;
        out.push(next);
        std::mem::swap(&mut tau_prev, &mut tau_k);
    }
    Ok(out)
}
