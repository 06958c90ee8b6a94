//! Composite rigid-body algorithm (Featherstone 2008, table 6.2) for the joint-space inertia
//! matrix `M(q)`, computed in the world frame: with world-frame motion subspaces `sₖ` and
//! composite inertias `Iᶜⱼ = Σ_{b ∈ subtree(j)} I_b`, `M_lk = s_lᵀ Iᶜ_{j(k)} s_k` for every
//! dof `l` on the path from `k` to ground, so no transform is applied along the path.

use crate::data::Data;
use crate::kinematics::forward_kinematics_position;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::Inertia;
use nalgebra::DMatrix;

/// Joint-space inertia matrix (both triangles) in `data.mass_matrix`.
pub fn crba<'d, T: Real>(model: &Model, data: &'d mut Data<T>, q: &[T]) -> &'d DMatrix<T> {
    forward_kinematics_position(model, data, q);
    let n = model.nbodies();
    for i in 0..n {
        data.composite[i] = if model.bodies[i].massless {
            Inertia::zero()
        } else {
            Inertia::<T>::cast_from(&model.bodies[i].inertia).transformed(&data.world_from_body[i])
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
    for k in 0..model.nv {
        let f = data.f_crb[k];
        let mut l = Some(k);
        while let Some(r) = l {
            let m = data.s_world[r].dot(&f);
            data.mass_matrix[(r, k)] = m;
            data.mass_matrix[(k, r)] = m;
            l = model.dof_parent[r];
        }
    }
    &data.mass_matrix
}
