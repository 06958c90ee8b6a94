//! Composite rigid-body algorithm (Featherstone 2008, table 6.2) for the joint-space inertia
//! matrix `M(q)`, computed in the world frame: with world-frame motion subspaces `sₖ` and
//! composite inertias `Iᶜⱼ = Σ_{b ∈ subtree(j)} I_b`, `M_rk = s_rᵀ Iᶜ_{j(k)} s_k` for every
//! dof `k` in the subtree of `r` (a contiguous range, bodies being stored depth first), so no
//! transform is applied along the path.

use crate::data::Data;
use crate::kinematics::forward_kinematics_position;
use crate::joint::JointModel;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::Inertia;
use nalgebra::DMatrix;

/// Joint-space inertia matrix (both triangles) in `data.mass_matrix`.
pub fn crba<'d, T: Real>(model: &Model, data: &'d mut Data<T>, q: &[T]) -> &'d DMatrix<T> {
    forward_kinematics_position(model, data, q);
    crba_at_poses(model, data)
}

/// CRBA from the body poses `data.world_from_body` and motion subspaces `data.s` already
/// computed for the configuration.
pub(crate) fn crba_at_poses<'d, T: Real>(model: &Model, data: &'d mut Data<T>) -> &'d DMatrix<T> {
    let n = model.nbodies();
    for i in 0..n {
        data.composite[i] = if model.bodies[i].massless {
            Inertia::zero()
        } else {
            let b = &model.bodies[i];
            Inertia::from_com_transformed(b.mass, &b.com, &b.inertia_com, &data.world_from_body[i])
        };
    }
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let x = data.world_from_body[i];
        for k in j.idx_v..j.idx_v + j.nv {
            let s = x.act_motion(&data.s[k]);
            data.s_world[k] = s;
            data.f_crb[k] = data.composite[i].mul_motion(&s);
        }
        if let Some(p) = model.bodies[i].parent {
            let c = data.composite[i];
            data.composite[p] += c;
        }
    }
    for (i, j) in model.joints.iter().enumerate() {
        let end = model.subtree_v_end[i];
        if j.child_is_identity && matches!(j.model, JointModel::Free | JointModel::Spherical) {
            // The columns are the body's unit twists, so the joint's rows of M are the body-frame
            // components of each `Iᶜ s_k`: one force transform instead of a dot product per row.
            let x = data.world_from_body[i];
            for k in j.idx_v..end {
                let f = x.inv_act_force(&data.f_crb[k]);
                let components = [f.angular.x, f.angular.y, f.angular.z, f.linear.x, f.linear.y, f.linear.z];
                for (c, &m) in components.iter().enumerate().take(j.nv).filter(|&(c, _)| j.idx_v + c <= k) {
                    data.mass_matrix[(k, j.idx_v + c)] = m;
                    data.mass_matrix[(j.idx_v + c, k)] = m;
                }
            }
            continue;
        }
        for r in j.idx_v..j.idx_v + j.nv {
            let s = data.s_world[r];
            for k in r..end {
                let m = s.dot(&data.f_crb[k]);
                data.mass_matrix[(k, r)] = m;
                data.mass_matrix[(r, k)] = m;
            }
        }
    }
    &data.mass_matrix
}
