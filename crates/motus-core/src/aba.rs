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
///
/// The recursion runs in the world frame (as Pinocchio's does): each body's inertia is
/// turned into the world frame once, so articulated inertias are summed without a transform
/// per joint. With world-frame columns `S`, twists `vᵢ = v_λ + X vⱼ` and biases
/// `cᵢ = X c_J + vᵢ × X vⱼ` (X = world_from_body), the passes are Featherstone's:
/// `U = Iᴬ S`, `D = Sᵀ U`, `u = τ − Sᵀ pᴬ`, `Iᴬ_λ += Iᴬ − U D⁻¹ Uᵀ`,
/// `pᴬ_λ += pᴬ + Iᵃ c + U D⁻¹ u`, then `q̈ = D⁻¹ (u − Uᵀ (a_λ + c))`, `a = a_λ + c + S q̈`.
/// Afterwards `data.world_from_body`, `data.s_world`, and the world-frame twists and
/// accelerations `data.v_world`, `data.a_world` hold the state's kinematics.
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
        let j = &model.joints[i];
        let (x, vp) = match model.bodies[i].parent {
            Some(p) => (data.world_from_body[p].compose(&data.parent_from_body[i]), data.v_world[p]),
            None => (data.parent_from_body[i], Motion::zero()),
        };
        data.world_from_body[i] = x;
        for k in j.idx_v..j.idx_v + j.nv {
            data.s_world[k] = x.act_motion(&data.s[k]);
        }
        let vj = x.act_motion(&data.v_joint[i]);
        let vi = vp + vj;
        data.c_joint[i] = x.act_motion(&data.c_joint[i]) + vi.cross_motion(&vj);
        let b = &model.bodies[i];
        let mut pa = if b.massless {
            data.ia[i] = ArticulatedInertia::zero();
            Force::zero()
        } else {
            let inertia = Inertia::from_com_transformed(b.mass, &b.com, &b.inertia_com, &x);
            data.ia[i] = ArticulatedInertia::from_inertia(&inertia);
            vi.cross_force(&inertia.mul_motion(&vi))
        };
        if let Some(fe) = f_ext {
            pa -= x.act_force(&fe[i]);
        }
        data.pa[i] = pa;
        data.v_world[i] = vi;
    }
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv);
        for k in 0..nvj {
            data.u_cols[iv + k] = data.ia[i].mul_motion(&data.s_world[iv + k]);
            data.u[iv + k] = tau[iv + k] - data.s_world[iv + k].dot(&data.pa[i]);
        }
        let mut d = [T::zero(); 36];
        for r in 0..nvj {
            for c in r..nvj {
                let dot = data.s_world[iv + r].dot(&data.u_cols[iv + c]);
                d[r * 6 + c] = dot;
                d[c * 6 + r] = dot;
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
            data.ia[p] += ia;
            data.pa[p] += pa;
        }
    }
    let a0 = Motion::new(nalgebra::Vector3::zeros(), -cast3::<T>(&model.gravity));
    for i in 0..n {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv);
        let ap = match model.bodies[i].parent {
            Some(p) => data.a_world[p],
            None => a0,
        };
        let mut ai = ap + data.c_joint[i];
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
            ai.add_scaled(&data.s_world[iv + k], data.ddq[iv + k]);
        }
        data.a_world[i] = ai;
    }
    Ok(&data.ddq)
}
