//! Derivatives of inverse and forward dynamics by forward-mode automatic differentiation.
//!
//! Each column of `∂τ/∂q` and `∂τ/∂v` is one RNEA pass on dual numbers (`Dual64`), seeded
//! with a unit tangent direction: configuration directions live in the tangent space
//! (`q ⊕ ε eₖ`), so quaternion joints get 3 columns, not 4. Forward-dynamics derivatives
//! follow from `M(q) a + b(q, v) = τ`: `∂a/∂x = −M⁻¹ ∂τ/∂x` at `a = FD(q, v, τ)`, `∂a/∂τ = M⁻¹`.

use crate::aba::{aba, DynamicsError};
use crate::crba::crba;
use crate::data::Data;
use crate::linalg::{cholesky_in_place, cholesky_solve_in_place};
use crate::model::Model;
use crate::rnea::rnea;
use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// Reusable workspace and results for dynamics derivatives.
#[derive(Debug, Clone)]
pub struct DynamicsDerivatives {
    dual: Data<Dual64>,
    q0: Vec<Dual64>,
    q: Vec<Dual64>,
    v: Vec<Dual64>,
    a: Vec<Dual64>,
    tangent: Vec<Dual64>,
    data: Data<f64>,
    factor: DMatrix<f64>,
    column: DVector<f64>,
    /// `∂τ/∂q` (nv × nv, tangent directions); written by both functions.
    pub dtau_dq: DMatrix<f64>,
    /// `∂τ/∂v` (nv × nv); written by both functions.
    pub dtau_dv: DMatrix<f64>,
    /// `∂a/∂q` (nv × nv); written by [`aba_derivatives`](Self::aba_derivatives).
    pub dddq_dq: DMatrix<f64>,
    /// `∂a/∂v` (nv × nv); written by [`aba_derivatives`](Self::aba_derivatives).
    pub dddq_dv: DMatrix<f64>,
    /// `∂a/∂τ = M⁻¹` (nv × nv); written by [`aba_derivatives`](Self::aba_derivatives).
    pub dddq_dtau: DMatrix<f64>,
    /// Forward-dynamics result at the point; written by [`aba_derivatives`](Self::aba_derivatives).
    pub ddq: DVector<f64>,
}

impl DynamicsDerivatives {
    /// Allocates the workspace for `model`.
    pub fn new(model: &Model) -> Self {
        let (nq, nv) = (model.nq, model.nv);
        let z = Dual64::from_re(0.0);
        Self {
            dual: Data::new(model),
            q0: vec![z; nq],
            q: vec![z; nq],
            v: vec![z; nv],
            a: vec![z; nv],
            tangent: vec![z; nv],
            data: Data::new(model),
            factor: DMatrix::zeros(nv, nv),
            column: DVector::zeros(nv),
            dtau_dq: DMatrix::zeros(nv, nv),
            dtau_dv: DMatrix::zeros(nv, nv),
            dddq_dq: DMatrix::zeros(nv, nv),
            dddq_dv: DMatrix::zeros(nv, nv),
            dddq_dtau: DMatrix::zeros(nv, nv),
            ddq: DVector::zeros(nv),
        }
    }

    /// `∂τ/∂q` and `∂τ/∂v` of RNEA at `(q, v, a)` (no external forces).
    pub fn rnea_derivatives(&mut self, model: &Model, q: &[f64], v: &[f64], a: &[f64]) {
        let nv = model.nv;
        for k in 0..model.nq {
            self.q0[k] = Dual64::from_re(q[k]);
        }
        for k in 0..nv {
            self.v[k] = Dual64::from_re(v[k]);
            self.a[k] = Dual64::from_re(a[k]);
            self.tangent[k] = Dual64::from_re(0.0);
        }
        for k in 0..nv {
            self.tangent[k] = Dual64::new(0.0, 1.0);
            model.integrate(&self.q0, &self.tangent, Dual64::from_re(1.0), &mut self.q);
            self.tangent[k] = Dual64::from_re(0.0);
            let tau = rnea(model, &mut self.dual, &self.q, &self.v, &self.a, None);
            for r in 0..nv {
                self.dtau_dq[(r, k)] = tau[r].eps;
            }
        }
        for k in 0..model.nq {
            self.q[k] = self.q0[k];
        }
        for k in 0..nv {
            self.v[k].eps = 1.0;
            let tau = rnea(model, &mut self.dual, &self.q, &self.v, &self.a, None);
            for r in 0..nv {
                self.dtau_dv[(r, k)] = tau[r].eps;
            }
            self.v[k].eps = 0.0;
        }
    }

    /// Derivatives of forward dynamics at `(q, v, τ)`: `∂a/∂q`, `∂a/∂v`, `∂a/∂τ`.
    pub fn aba_derivatives(&mut self, model: &Model, q: &[f64], v: &[f64], tau: &[f64]) -> Result<(), DynamicsError> {
        let nv = model.nv;
        let ddq = aba(model, &mut self.data, q, v, tau, None)?;
        self.ddq.copy_from(ddq);
        let ddq = std::mem::replace(&mut self.ddq, DVector::zeros(0));
        self.rnea_derivatives(model, q, v, ddq.as_slice());
        self.ddq = ddq;
        self.factor.copy_from(crba(model, &mut self.data, q));
        cholesky_in_place(&mut self.factor).map_err(|k| DynamicsError::SingularJoint {
            joint: model.joints[model.dof_body[k]].name.clone(),
        })?;
        for k in 0..nv {
            self.column.fill(0.0);
            self.column[k] = 1.0;
            cholesky_solve_in_place(&self.factor, &mut self.column);
            self.dddq_dtau.set_column(k, &self.column);
        }
        for (src, dst) in [(&self.dtau_dq, &mut self.dddq_dq), (&self.dtau_dv, &mut self.dddq_dv)] {
            for k in 0..nv {
                for r in 0..nv {
                    self.column[r] = -src[(r, k)];
                }
                cholesky_solve_in_place(&self.factor, &mut self.column);
                dst.set_column(k, &self.column);
            }
        }
        Ok(())
    }
}
