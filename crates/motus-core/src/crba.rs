//! Composite rigid-body algorithm (Featherstone 2008, table 6.2) for the joint-space inertia
//! matrix `M(q)`.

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
        data.composite[i] = Inertia::cast_from(&model.bodies[i].inertia);
    }
    for i in (0..n).rev() {
        let ji = &model.joints[i];
        for k in 0..ji.nv {
            let col = ji.idx_v + k;
            let mut f = data.composite[i].mul_motion(&data.s[col]);
            for l in 0..ji.nv {
                data.mass_matrix[(ji.idx_v + l, col)] = data.s[ji.idx_v + l].dot(&f);
            }
            let mut b = i;
            while let Some(p) = model.bodies[b].parent {
                f = data.parent_from_body[b].act_force(&f);
                b = p;
                let jp = &model.joints[b];
                for l in 0..jp.nv {
                    let row = jp.idx_v + l;
                    let m = data.s[row].dot(&f);
                    data.mass_matrix[(row, col)] = m;
                    data.mass_matrix[(col, row)] = m;
                }
            }
        }
        if let Some(p) = model.bodies[i].parent {
            let c = data.composite[i].transformed(&data.parent_from_body[i]);
            data.composite[p] += c;
        }
    }
    &data.mass_matrix
}
