//! LQR (H2-optimal state feedback) on linearized dynamics, with gain scheduling between
//! operating points (Multon et al. 1997 §3.3).
//!
//! At an operating point `(q₀, v₀, τ₀)` the dynamics `ẋ = f(x, τ)`, `x = (q, v)`, linearize to
//! `δẋ = A δx + B δτ` with `A = [0 I; ∂a/∂q ∂a/∂v]`, `B = [0; M⁻¹]` (the ABA derivatives).
//! Sampled with a zero-order hold over the control period `h`,
//! `[A_d B_d; 0 I] = exp([A B; 0 0] h)`, the discrete LQR gain minimizing
//! `Σ δxᵀQδx + δτᵀRδτ` is `K = (R + B_dᵀPB_d)⁻¹ B_dᵀ P A_d` with `P` the stabilizing solution of
//! the discrete algebraic Riccati equation, found by iterating
//! `P ← Q + A_dᵀPA_d − A_dᵀPB_d (R + B_dᵀPB_d)⁻¹ B_dᵀPA_d` from `P = Q` (Bertsekas 2005, §4.1).

use crate::controller::Controller;
use motus_core::{DynamicsDerivatives, DynamicsError, Model};
use nalgebra::{DMatrix, DVector};

/// Why a gain cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LqrError {
    /// The dynamics could not be linearized.
    #[error("linearization: {0}")]
    Dynamics(String),
    /// The Riccati iteration did not converge (the pair is not stabilizable, or weights are
    /// not positive definite).
    #[error("the Riccati iteration did not converge after {0} iterations")]
    NotConverged(usize),
    /// Matrices of inconsistent sizes.
    #[error("{0}")]
    Size(String),
}

/// `(A_d, B_d)`: the dynamics linearized at `(q₀, v₀, τ₀)` and sampled every `h` seconds
/// with a zero-order hold. Models whose `q` and `v` match (no quaternion joints).
pub fn linearize(model: &Model, q0: &[f64], v0: &[f64], tau0: &[f64], h: f64) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let n = model.nv;
    if model.nq != n {
        return Err(LqrError::Size("linearization needs a model without quaternion joints (nq = nv)".into()));
    }
    let mut d = DynamicsDerivatives::new(model);
    d.aba_derivatives(model, q0, v0, tau0).map_err(|e: DynamicsError| LqrError::Dynamics(e.to_string()))?;
    let mut big = DMatrix::zeros(3 * n, 3 * n);
    for i in 0..n {
        big[(i, n + i)] = 1.0;
        for j in 0..n {
            big[(n + i, j)] = d.dddq_dq[(i, j)];
            big[(n + i, n + j)] = d.dddq_dv[(i, j)];
            big[(n + i, 2 * n + j)] = d.dddq_dtau[(i, j)];
        }
    }
    let e = (big * h).exp();
    Ok((e.view((0, 0), (2 * n, 2 * n)).into_owned(), e.view((0, 2 * n), (2 * n, n)).into_owned()))
}

/// The discrete LQR gain `K` and Riccati solution `P` for `(A, B, Q, R)`.
pub fn dlqr(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let (nx, nu) = (a.nrows(), b.ncols());
    if a.ncols() != nx || b.nrows() != nx || q.shape() != (nx, nx) || r.shape() != (nu, nu) {
        return Err(LqrError::Size(format!("A {:?}, B {:?}, Q {:?}, R {:?} do not fit", a.shape(), b.shape(), q.shape(), r.shape())));
    }
    let mut p = q.clone();
    let limit = 100_000;
    for _ in 0..limit {
        let btp = b.transpose() * &p;
        let s = r + &btp * b;
        let Some(chol) = s.clone().cholesky() else { return Err(LqrError::Size("R + BᵀPB is not positive definite".into())) };
        let k = chol.solve(&(&btp * a));
        let next = q + a.transpose() * &p * a - a.transpose() * &p * b * &k;
        let next = (&next + next.transpose()) * 0.5;
        let change = (&next - &p).amax() / next.amax().max(1e-300);
        p = next;
        if change < 1e-13 {
            let btp = b.transpose() * &p;
            let k = (r + &btp * b).cholesky().ok_or_else(|| LqrError::Size("R + BᵀPB is not positive definite".into()))?.solve(&(&btp * a));
            return Ok((k, p));
        }
    }
    Err(LqrError::NotConverged(limit))
}

/// An operating point with its gain.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// Configuration (rad or m).
    pub q: Vec<f64>,
    /// Speeds.
    pub v: Vec<f64>,
    /// Torques that hold the point (e.g. gravity compensation).
    pub tau: Vec<f64>,
    /// Feedback gain, nv × 2nv.
    pub gain: DMatrix<f64>,
}

/// LQR regulation scheduled over operating points: at each call the point nearest to the
/// current configuration is used, `τ = τ₀ − K (x − x₀)`.
#[derive(Debug, Clone)]
pub struct Lqr {
    /// The operating points.
    pub points: Vec<OperatingPoint>,
    active: usize,
}

impl Lqr {
    /// Gains for each static operating point `q` (torques from gravity compensation) with
    /// weights `Q`, `R` at control period `h`.
    pub fn scheduled(model: &Model, configurations: &[Vec<f64>], q_weight: &DMatrix<f64>, r_weight: &DMatrix<f64>, h: f64) -> Result<Self, LqrError> {
        let mut data = motus_core::Data::new(model);
        let zero = vec![0.0; model.nv];
        let mut points = vec![];
        for q in configurations {
            let tau = motus_core::generalized_gravity(model, &mut data, q).as_slice().to_vec();
            let (a, b) = linearize(model, q, &zero, &tau, h)?;
            let (gain, _) = dlqr(&a, &b, q_weight, r_weight)?;
            points.push(OperatingPoint { q: q.clone(), v: zero.clone(), tau, gain });
        }
        Ok(Self { points, active: 0 })
    }

    /// Index of the operating point used last.
    pub fn active(&self) -> usize {
        self.active
    }
}

impl Controller for Lqr {
    fn torques(&mut self, _model: &Model, _t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let distance = |p: &OperatingPoint| p.q.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum::<f64>();
        self.active = (0..self.points.len()).min_by(|&i, &j| distance(&self.points[i]).total_cmp(&distance(&self.points[j]))).unwrap_or(0);
        let Some(p) = self.points.get(self.active) else { return };
        let n = q.len();
        let dx = DVector::from_iterator(2 * n, (0..n).map(|i| q[i] - p.q[i]).chain((0..n).map(|i| v[i] - p.v[i])));
        let u = &p.gain * dx;
        for i in 0..n {
            tau[i] = p.tau[i] - u[i];
        }
    }

    fn internals(&self) -> Vec<(String, f64)> {
        vec![("operating_point".into(), self.active as f64)]
    }
}
