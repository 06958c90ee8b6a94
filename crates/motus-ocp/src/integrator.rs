//! The forced variational integrator: the discrete Euler-Lagrange equations solved forward,
//! `D₁L_d(q_k, q_{k+1}) = −D₂L_d(q_{k−1}, q_k) − f⁺_{k−1} − f⁻_k`, by Newton's method on
//! `q_{k+1}` (Marsden & West 2001, §3.2). It conserves the momentum maps of the discrete
//! Lagrangian's symmetries exactly and keeps the energy error bounded (§4.3). The step's
//! generalized force `τ_k` is held over the interval: `f⁻_k = f⁺_k = h/2 τ_k`.

use crate::discrete::{momentum, slot_derivatives, Mechanics, Quadrature, Workspace};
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
    jac: DMatrix<f64>,
    qa_dual: Vec<Dual64>,
    qb_dual: Vec<Dual64>,
    d1_dual: Vec<Dual64>,
    d2_dual: Vec<Dual64>,
}

impl<'m> VariationalIntegrator<'m> {
    /// An integrator with step `h` (s).
    pub fn new(mech: &'m Mechanics, quadrature: Quadrature, h: f64) -> Self {
        let n = mech.n();
        Self {
            mech,
            quadrature,
            h,
            ws: Workspace::new(mech),
            ws_dual: Workspace::new(mech),
            d1: vec![0.0; n],
            d2: vec![0.0; n],
            rhs: vec![0.0; n],
            jac: DMatrix::zeros(n, n),
            qa_dual: vec![Dual64::from(0.0); n],
            qb_dual: vec![Dual64::from(0.0); n],
            d1_dual: vec![Dual64::from(0.0); n],
            d2_dual: vec![Dual64::from(0.0); n],
        }
    }

    /// The first step from `(q₀, v₀)` under `τ₀`, by the forced discrete Legendre transform
    /// `p₀ = −D₁L_d(q₀, q₁) − f⁻₀` with `p₀ = M(q₀) v₀`.
    ///
    /// # Errors
    /// Newton's method does not converge.
    /// `node` is a generalized impulse added at `q₀` (a held point's `h/2 Jᵀ F`; zeros when
    /// nothing is held).
    pub fn first_step(&mut self, q0: &[f64], v0: &[f64], tau0: &[f64], node: &[f64], q1: &mut [f64]) -> Result<(), StepError> {
        let n = self.mech.n();
        momentum(self.mech, &mut self.ws, q0, v0, &mut self.rhs);
        for i in 0..n {
            self.rhs[i] += 0.5 * self.h * tau0[i] + node[i];
            q1[i] = q0[i] + self.h * v0[i];
        }
        self.solve(q0, q1, 0)
    }

    /// One step: `q_{k+1}` from `q_{k−1}`, `q_k`, the forces of the two intervals and a
    /// generalized impulse `node` at `q_k` (a held point's `h Jᵀ F`).
    ///
    /// # Errors
    /// Newton's method does not converge.
    #[allow(clippy::too_many_arguments)]
    pub fn step(&mut self, q_prev: &[f64], q: &[f64], tau_prev: &[f64], tau: &[f64], node: &[f64], q_next: &mut [f64], k: usize) -> Result<(), StepError> {
        let n = self.mech.n();
        slot_derivatives(self.mech, &mut self.ws, self.quadrature, q_prev, q, self.h, &mut self.d1, &mut self.d2);
        for i in 0..n {
            self.rhs[i] = self.d2[i] + 0.5 * self.h * (tau_prev[i] + tau[i]) + node[i];
            q_next[i] = 2.0 * q[i] - q_prev[i];
        }
        self.solve(q, q_next, k)
    }

    /// The momentum at the end of the step `(q_a, q_b)` under `τ`: `p_b = D₂L_d + f⁺`.
    pub fn end_momentum(&mut self, qa: &[f64], qb: &[f64], tau: &[f64], p: &mut [f64]) {
        slot_derivatives(self.mech, &mut self.ws, self.quadrature, qa, qb, self.h, &mut self.d1, &mut self.d2);
        for i in 0..self.mech.n() {
            p[i] = self.d2[i] + 0.5 * self.h * tau[i];
        }
    }

    /// Newton on `D₁L_d(q, x) + rhs = 0`, starting from `x`.
    fn solve(&mut self, q: &[f64], x: &mut [f64], step: usize) -> Result<(), StepError> {
        let n = self.mech.n();
        let scale = 1.0 + self.rhs.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        let mut residual = f64::INFINITY;
        let mut polished = false;
        for _ in 0..50 {
            slot_derivatives(self.mech, &mut self.ws, self.quadrature, q, x, self.h, &mut self.d1, &mut self.d2);
            residual = 0.0;
            for i in 0..n {
                self.d1[i] += self.rhs[i];
                residual = residual.max(self.d1[i].abs());
            }
            // One Newton step past the tolerance takes the residual to round-off, so that
            // conserved momenta do not drift by the tolerance at every step.
            if polished || residual == 0.0 {
                return Ok(());
            }
            polished = residual <= 1e-12 * scale;
            for j in 0..n {
                for i in 0..n {
                    self.qa_dual[i] = Dual64::from(q[i]);
                    self.qb_dual[i] = Dual64::new(x[i], if i == j { 1.0 } else { 0.0 });
                }
                slot_derivatives(
                    self.mech,
                    &mut self.ws_dual,
                    self.quadrature,
                    &self.qa_dual,
                    &self.qb_dual,
                    Dual64::from(self.h),
                    &mut self.d1_dual,
                    &mut self.d2_dual,
                );
                for i in 0..n {
                    self.jac[(i, j)] = self.d1_dual[i].eps;
                }
            }
            let Some(dx) = self.jac.clone().lu().solve(&DVector::from_column_slice(&self.d1)) else {
                break;
            };
            for i in 0..n {
                x[i] -= dx[i];
            }
        }
        if residual <= 1e-10 * scale {
            return Ok(());
        }
        Err(StepError::NoConvergence { step, residual })
    }
}

/// Integrates from `(q₀, v₀)` over `steps` steps under the generalized forces
/// `tau(k, out)` held over each interval; returns the configurations `q₀ … q_steps`.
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
    let n = mech.n();
    let mut vi = VariationalIntegrator::new(mech, quadrature, h);
    let mut out = vec![q0.to_vec()];
    if steps == 0 {
        return Ok(out);
    }
    let mut tau_prev = vec![0.0; n];
    let mut tau_k = vec![0.0; n];
    tau(0, &mut tau_prev);
    let mut q1 = vec![0.0; n];
    let zero = vec![0.0; n];
    vi.first_step(q0, v0, &tau_prev, &zero, &mut q1)?;
    out.push(q1);
    for k in 1..steps {
        tau(k, &mut tau_k);
        let mut next = vec![0.0; n];
        vi.step(&out[k - 1], &out[k], &tau_prev, &tau_k, &zero, &mut next, k)?;
        out.push(next);
        std::mem::swap(&mut tau_prev, &mut tau_k);
    }
    Ok(out)
}
