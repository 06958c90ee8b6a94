//! Derivatives of inverse and forward dynamics with respect to `q` (tangent directions
//! `q ⊕ ε eₖ`, so quaternion joints get 3 columns), `v` and `τ`.
//!
//! - Models whose joints have a constant motion subspace in the child frame (revolute,
//!   prismatic, spherical, free, weld) use the analytic algorithm below, in the world frame
//!   (after Carpentier & Mansard, *Analytical derivatives of rigid body dynamics algorithms*,
//!   RSS 2018). Perturbing dof `m` rigidly turns the subtree of its joint by `sₘ`, plus a
//!   non-rigid part: with `p` the joint's parent body, `wₘ = v_p × sₘ`,
//!   `uₘ = a_p × sₘ − wₘ × v_p`, `cₘ = (v_{j(m)} + v_p) × sₘ`, composite inertias `Iᶜ` and
//!   composite velocity-product operators `Bᶜ = Σ_b (x ↦ I_b(x × v_b) + x ×* h_b + v_b ×* I_b x)`:
//!   `∂τₖ/∂qₘ = (Iᶜ sₖ)·uₘ + (Bᶜᵀ sₖ)·wₘ` and `∂τₖ/∂q̇ₘ = (Iᶜ sₖ)·cₘ + (Bᶜᵀ sₖ)·sₘ` for `k` in
//!   the subtree of `m`'s joint (composites of `k`'s body), and
//!   `∂τₖ/∂qₘ = sₖ·(sₘ ×* Fᶜ + Iᶜ uₘ + Bᶜ wₘ)`, `∂τₖ/∂q̇ₘ = sₖ·(Iᶜ cₘ + Bᶜ sₘ)` for `k` above
//!   it (composites of `m`'s body).
//! - An axis chain ([`crate::AxisChain`]: universal, planar, identity custom joints, the
//!   built-in multi-axis joints) is taken axis by axis as if massless links stood between the
//!   axes: `v_p`, `a_p` and `v_{j(m)}` are the world velocities and accelerations reached
//!   before and after axis `m` (`v ← v + sₘ q̇ₘ`, `a ← a + sₘ q̈ₘ + v × sₘ q̇ₘ`), the later axes of
//!   the chain count as its subtree and the earlier ones as above it; the composites are the
//!   body's, the links carrying no mass.
//! - Other models (custom joints with non-identity functions) use forward-mode automatic
//!   differentiation: one RNEA pass on dual numbers per column.
//!
//! Forward-dynamics derivatives follow from `M(q) a + b(q, v) = τ`: `∂a/∂x = −M⁻¹ ∂τ/∂x` at
//! `a = FD(q, v, τ)` and `∂a/∂τ = M⁻¹`.

use crate::aba::DynamicsError;
use crate::crba::crba;
use crate::data::Data;
use crate::linalg::{ltdl_in_place, ltdl_inverse_rows, ltdl_solve_in_place, ltdl_solve_rows_in_place};
use crate::model::Model;
use crate::joint::JointModel;
use crate::rnea::{nonlinear_effects, rnea};
use crate::spatial::{cast3, Force, Inertia, Motion};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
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
    /// Row-major right-hand sides `[−∂τ/∂q | −∂τ/∂v]`, nv × 2nv.
    rows: Vec<f64>,
    /// Row-major `M⁻¹`, nv × nv.
    inverse: Vec<f64>,
    /// End of each dof's subtree range, len nv.
    dof_subtree_end: Vec<usize>,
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
    analytic: Option<AnalyticWorkspace>,
}

/// World-frame buffers of the analytic algorithm.
#[derive(Debug, Clone)]
struct AnalyticWorkspace {
    /// Body twists, world frame, len nbodies.
    v: Vec<Motion<f64>>,
    /// Body accelerations including gravity, world frame, len nbodies.
    a: Vec<Motion<f64>>,
    /// Composite inertias, world frame, len nbodies.
    inertia: Vec<Inertia<f64>>,
    /// Composite velocity-product operators `Bᶜ`, len nbodies.
    b: Vec<Matrix6<f64>>,
    /// Composite body forces `Σ f_b`, world frame, len nbodies.
    force: Vec<Force<f64>>,
    /// Motion subspace columns, world frame, len nv.
    s: Vec<Motion<f64>>,
    /// `Iᶜ s` per dof, len nv.
    ic_s: Vec<Force<f64>>,
    /// `Bᶜᵀ s` per dof, len nv.
    bt_s: Vec<Vector6<f64>>,
}

#[inline(always)]
fn to6(m: &Motion<f64>) -> Vector6<f64> {
    Vector6::new(m.angular.x, m.angular.y, m.angular.z, m.linear.x, m.linear.y, m.linear.z)
}

#[inline(always)]
fn force_of(x: &Vector6<f64>) -> Force<f64> {
    Force::new(x.fixed_rows::<3>(0).into_owned(), x.fixed_rows::<3>(3).into_owned())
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
            rows: vec![0.0; 2 * nv * nv],
            inverse: vec![0.0; nv * nv],
            dof_subtree_end: (0..nv).map(|k| model.subtree_v_end[model.dof_body[k]]).collect(),
            dtau_dq: DMatrix::zeros(nv, nv),
            dtau_dv: DMatrix::zeros(nv, nv),
            dddq_dq: DMatrix::zeros(nv, nv),
            dddq_dv: DMatrix::zeros(nv, nv),
            dddq_dtau: DMatrix::zeros(nv, nv),
            ddq: DVector::zeros(nv),
            analytic: Self::analytic_applies(model).then(|| AnalyticWorkspace {
                v: vec![Motion::zero(); model.nbodies()],
                a: vec![Motion::zero(); model.nbodies()],
                inertia: vec![Inertia::zero(); model.nbodies()],
                b: vec![Matrix6::zeros(); model.nbodies()],
                force: vec![Force::zero(); model.nbodies()],
                s: vec![Motion::zero(); nv],
                ic_s: vec![Force::zero(); nv],
                bt_s: vec![Vector6::zeros(); nv],
            }),
        }
    }

    /// True when every joint has a constant child-frame motion subspace or is an axis chain,
    /// so the analytic algorithm applies.
    pub fn analytic_applies(model: &Model) -> bool {
        model.joints.iter().all(|j| !matches!(j.model, JointModel::Custom(_)))
    }

    /// `∂τ/∂q` and `∂τ/∂v` of RNEA at `(q, v, a)` (no external forces): analytic when
    /// [`analytic_applies`](Self::analytic_applies), else by automatic differentiation.
    pub fn rnea_derivatives(&mut self, model: &Model, q: &[f64], v: &[f64], a: &[f64]) {
        if self.analytic.is_some() {
            self.rnea_derivatives_analytic(model, q, v, a);
        } else {
            self.rnea_derivatives_ad(model, q, v, a);
        }
    }

    fn rnea_derivatives_analytic(&mut self, model: &Model, q: &[f64], v: &[f64], a: &[f64]) {
        let Some(w) = self.analytic.as_mut() else { return };
        let data = &mut self.data;
        rnea(model, data, q, v, a, None);
        let n = model.nbodies();
        for i in 0..n {
            let x = match model.bodies[i].parent {
                Some(p) => data.world_from_body[p].compose(&data.parent_from_body[i]),
                None => data.parent_from_body[i],
            };
            data.world_from_body[i] = x;
            let vw = x.act_motion(&data.v[i]);
            let aw = x.act_motion(&data.a_gf[i]);
            w.v[i] = vw;
            w.a[i] = aw;
            let j = &model.joints[i];
            for k in j.idx_v..j.idx_v + j.nv {
                w.s[k] = x.act_motion(&data.s[k]);
            }
            if model.bodies[i].massless {
                w.inertia[i] = Inertia::zero();
                w.b[i] = Matrix6::zeros();
                w.force[i] = Force::zero();
                continue;
            }
            let iw = model.bodies[i].inertia.transformed(&x);
            let h = iw.mul_motion(&vw);
            w.force[i] = iw.mul_motion(&aw) + vw.cross_force(&h);
            w.inertia[i] = iw;
            let b = &mut w.b[i];
            for col in 0..6 {
                let mut e = Motion::zero();
                if col < 3 {
                    e.angular[col] = 1.0;
                } else {
                    e.linear[col - 3] = 1.0;
                }
                let bx = iw.mul_motion(&e.cross_motion(&vw)) + e.cross_force(&h) + vw.cross_force(&iw.mul_motion(&e));
                for r in 0..3 {
                    b[(r, col)] = bx.angular[r];
                    b[(r + 3, col)] = bx.linear[r];
                }
            }
        }
        for i in (0..n).rev() {
            if let Some(p) = model.bodies[i].parent {
                let (ic, bc, fc) = (w.inertia[i], w.b[i], w.force[i]);
                w.inertia[p] += ic;
                w.b[p] += bc;
                w.force[p] += fc;
            }
        }
        for k in 0..model.nv {
            let body = model.dof_body[k];
            w.ic_s[k] = w.inertia[body].mul_motion(&w.s[k]);
            w.bt_s[k] = w.b[body].tr_mul(&to6(&w.s[k]));
        }
        let a0 = Motion::new(nalgebra::Vector3::zeros(), -cast3::<f64>(&model.gravity));
        for body in 0..n {
            let j = &model.joints[body];
            if j.nv == 0 {
                continue;
            }
            let (mut vp, mut ap) = match model.bodies[body].parent {
                Some(p) => (w.v[p], w.a[p]),
                None => (Motion::zero(), a0),
            };
            let mut column = |m: usize, vp: &Motion<f64>, ap: &Motion<f64>, v_after: &Motion<f64>, below: &[usize], above: &[usize]| {
                let sm = w.s[m];
                let wm = vp.cross_motion(&sm);
                let um = ap.cross_motion(&sm) - wm.cross_motion(vp);
                let cm = (*v_after + *vp).cross_motion(&sm);
                let (w6, s6) = (to6(&wm), to6(&sm));
                for k in below.iter().copied().chain(j.idx_v + j.nv..model.subtree_v_end[body]) {
                    self.dtau_dq[(k, m)] = um.dot(&w.ic_s[k]) + w6.dot(&w.bt_s[k]);
                    self.dtau_dv[(k, m)] = cm.dot(&w.ic_s[k]) + s6.dot(&w.bt_s[k]);
                }
                let ic = &w.inertia[body];
                let bc = &w.b[body];
                let dm = sm.cross_force(&w.force[body]) + ic.mul_motion(&um) + force_of(&(bc * w6));
                let hm = ic.mul_motion(&cm) + force_of(&(bc * s6));
                let mut l = model.dof_parent[j.idx_v];
                for &r in above {
                    self.dtau_dq[(r, m)] = w.s[r].dot(&dm);
                    self.dtau_dv[(r, m)] = w.s[r].dot(&hm);
                }
                while let Some(r) = l {
                    self.dtau_dq[(r, m)] = w.s[r].dot(&dm);
                    self.dtau_dv[(r, m)] = w.s[r].dot(&hm);
                    l = model.dof_parent[r];
                }
            };
            match &j.model {
                JointModel::Axes(chain) => {
                    let mut dofs = [0usize; 6];
                    for (p, axis) in chain.axes.iter().enumerate() {
                        dofs[p] = j.idx_v + axis.coordinate;
                    }
                    let dofs = &dofs[..chain.axes.len()];
                    for (p, &m) in dofs.iter().enumerate() {
                        let sm = w.s[m];
                        let v_after = vp + sm.scale(v[m]);
                        column(m, &vp, &ap, &v_after, &dofs[p..], &dofs[..p]);
                        ap = ap + sm.scale(a[m]) + v_after.cross_motion(&sm.scale(v[m]));
                        vp = v_after;
                    }
                }
                _ => {
                    let dofs: [usize; 6] = std::array::from_fn(|k| j.idx_v + k);
                    for m in j.idx_v..j.idx_v + j.nv {
                        column(m, &vp, &ap, &w.v[body], &dofs[..j.nv], &[]);
                    }
                }
            }
        }
    }

    /// `∂τ/∂q` and `∂τ/∂v` by forward-mode automatic differentiation (any joint type).
    pub fn rnea_derivatives_ad(&mut self, model: &Model, q: &[f64], v: &[f64], a: &[f64]) {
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

    /// Derivatives of forward dynamics at `(q, v, τ)`: `∂a/∂q`, `∂a/∂v`, `∂a/∂τ`, and the
    /// acceleration itself in [`ddq`](Self::ddq). `M` is factored once as `Lᵀ D L` (sparse,
    /// no fill-in), `[−∂τ/∂q | −∂τ/∂v]` is solved as one row-major block and `M⁻¹` by a solve that
    /// skips the structural zeros of its first half.
    pub fn aba_derivatives(&mut self, model: &Model, q: &[f64], v: &[f64], tau: &[f64]) -> Result<(), DynamicsError> {
        let nv = model.nv;
        self.factor.copy_from(crba(model, &mut self.data, q));
        ltdl_in_place(&mut self.factor, &model.dof_parent).map_err(|k| DynamicsError::SingularJoint {
            joint: model.joints[model.dof_body[k]].name.clone(),
        })?;
        let nle = nonlinear_effects(model, &mut self.data, q, v);
        for k in 0..nv {
            self.ddq[k] = tau[k] - nle[k];
        }
        ltdl_solve_in_place(&self.factor, &model.dof_parent, self.ddq.as_mut_slice());
        let ddq = std::mem::replace(&mut self.ddq, DVector::zeros(0));
        self.rnea_derivatives(model, q, v, ddq.as_slice());
        self.ddq = ddq;
        let w = 2 * nv;
        let rows = &mut self.rows;
        for (c, (dq, dv)) in self.dtau_dq.as_slice().chunks_exact(nv).zip(self.dtau_dv.as_slice().chunks_exact(nv)).enumerate() {
            for (r, (x, y)) in dq.iter().zip(dv).enumerate() {
                rows[r * w + c] = -x;
                rows[r * w + nv + c] = -y;
            }
        }
        ltdl_solve_rows_in_place(&self.factor, &model.dof_parent, rows, w);
        ltdl_inverse_rows(&self.factor, &model.dof_parent, &self.dof_subtree_end, &mut self.inverse);
        let (dq, dv, dt) = (self.dddq_dq.as_mut_slice(), self.dddq_dv.as_mut_slice(), self.dddq_dtau.as_mut_slice());
        for (r, (row, inverse)) in rows.chunks_exact(w).zip(self.inverse.chunks_exact(nv)).enumerate() {
            for c in 0..nv {
                dq[c * nv + r] = row[c];
                dv[c * nv + r] = row[nv + c];
                dt[c * nv + r] = inverse[c];
            }
        }
        Ok(())
    }
}
