//! Articulated-body algorithm (Featherstone 2008, table 7.1): forward dynamics
//! `a = M(q)⁻¹ (τ − C(q, v) v − g(q) + Σ Jᵢᵀ fᵢ)` in O(n).

use crate::data::Data;
use crate::kinematics::joint_step;
use crate::linalg::invert_spd_small;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{cast3, ArticulatedInertia, Force, Inertia, Motion};
use nalgebra::DVector;

/// Why forward dynamics failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A joint's articulated inertia `Sᵀ Iᴬ S` is not positive definite.
    #[error("the articulated inertia of joint '{joint}' is singular (massless subtree or degenerate axis)")]
    SingularJoint {
        /// Joint name.
        joint: String,
    },
}

/// Forward dynamics. `f_ext`: one wrench per body, body frame, about the body origin.
/// Result in `data.ddq`.
pub fn aba<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
) -> Result<&'d DVector<T>, DynamicsError> {
    debug_assert_eq!(q.len(), model.nq);
    debug_assert_eq!(v.len(), model.nv);
    debug_assert_eq!(tau.len(), model.nv);
    let n = model.nbodies();
    for i in 0..n {
        joint_step(model, data, i, q, v);
        let x = data.parent_from_body[i];
        let vp = match model.bodies[i].parent {
            Some(p) => data.v[p],
            None => Motion::zero(),
        };
        let vi = x.inv_act_motion(&vp) + data.v_joint[i];
        data.c_joint[i] = data.c_joint[i] + vi.cross_motion(&data.v_joint[i]);
        let mut pa = if model.bodies[i].massless {
            data.ia[i] = ArticulatedInertia::zero();
            Force::zero()
        } else {
            let inertia = Inertia::<T>::cast_from(&model.bodies[i].inertia);
            data.ia[i] = ArticulatedInertia::from_inertia(&inertia);
            vi.cross_force(&inertia.mul_motion(&vi))
        };
        if let Some(fe) = f_ext {
            pa -= fe[i];
        }
        data.pa[i] = pa;
        data.v[i] = vi;
    }
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv);
        for k in 0..nvj {
            data.u_cols[iv + k] = data.ia[i].mul_motion(&data.s[iv + k]);
            data.u[iv + k] = tau[iv + k] - data.s[iv + k].dot(&data.pa[i]);
        }
        let mut d = [T::zero(); 36];
        for r in 0..nvj {
            for c in 0..nvj {
                d[r * 6 + c] = data.s[iv + r].dot(&data.u_cols[iv + c]);
            }
        }
        if !invert_spd_small(&mut d, nvj) {
            return Err(DynamicsError::SingularJoint { joint: j.name.clone() });
        }
        data.d_inv[i] = d;
        if let Some(p) = model.bodies[i].parent {
            let mut ia = data.ia[i];
            let mut pa = data.pa[i];
            for r in 0..nvj {
                let mut w = Force::zero();
                let mut du = T::zero();
                for c in 0..nvj {
                    w += data.u_cols[iv + c].scale(d[r * 6 + c]);
                    du += d[r * 6 + c] * data.u[iv + c];
                }
                ia.sub_outer(&data.u_cols[iv + r], &w);
                pa += data.u_cols[iv + r].scale(du);
            }
            pa += ia.mul_motion(&data.c_joint[i]);
            let x = data.parent_from_body[i];
            let ia_p = ia.transformed(&x);
            data.ia[p] += ia_p;
            let pa_p = x.act_force(&pa);
            data.pa[p] += pa_p;
        }
    }
    let a0 = Motion::new(nalgebra::Vector3::zeros(), -cast3::<T>(&model.gravity));
    for i in 0..n {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv);
        let ap = match model.bodies[i].parent {
            Some(p) => data.a[p],
            None => a0,
        };
        let mut ai = data.parent_from_body[i].inv_act_motion(&ap) + data.c_joint[i];
        let mut rhs = [T::zero(); 6];
        for k in 0..nvj {
            rhs[k] = data.u[iv + k] - ai.dot(&data.u_cols[iv + k]);
        }
        let d = &data.d_inv[i];
        for r in 0..nvj {
            let mut qdd = T::zero();
            for c in 0..nvj {
                qdd += d[r * 6 + c] * rhs[c];
            }
            data.ddq[iv + r] = qdd;
        }
        for k in 0..nvj {
            ai.add_scaled(&data.s[iv + k], data.ddq[iv + k]);
        }
        data.a[i] = ai;
    }
    Ok(&data.ddq)
}
