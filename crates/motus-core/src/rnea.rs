//! Recursive Newton-Euler algorithm (Featherstone 2008, table 5.1) for inverse dynamics
//! `τ = M(q) a + C(q, v) v + g(q) − Σ Jᵢᵀ fᵢ`, and its special cases.

use crate::data::Data;
use crate::kinematics::joint_step;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{cast3, Force, Motion};
use nalgebra::DVector;

/// Inverse dynamics. `f_ext`, if given, holds one external wrench per body, in the body frame
/// about the body origin (len nbodies). Result in `data.tau`.
pub fn rnea<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    a: &[T],
    f_ext: Option<&[Force<T>]>,
) -> &'d DVector<T> {
    debug_assert_eq!(q.len(), model.nq);
    debug_assert_eq!(v.len(), model.nv);
    debug_assert_eq!(a.len(), model.nv);
    debug_assert!(f_ext.is_none_or(|f| f.len() == model.nbodies()));
    let a0 = Motion::new(nalgebra::Vector3::zeros(), -cast3::<T>(&model.gravity));
    for i in 0..model.nbodies() {
        joint_step(model, data, i, q, v);
        let j = &model.joints[i];
        let x = data.parent_from_body[i];
        let (vp, ap) = match model.bodies[i].parent {
            Some(p) => (data.v[p], data.a_gf[p]),
            None => (Motion::zero(), a0),
        };
        let vi = x.inv_act_motion(&vp) + data.v_joint[i];
        let mut ai = x.inv_act_motion(&ap) + data.c_joint[i] + vi.cross_motion(&data.v_joint[i]);
        for k in 0..j.nv {
            ai.add_scaled(&data.s[j.idx_v + k], a[j.idx_v + k]);
        }
        let mut fi = if model.bodies[i].massless {
            Force::zero()
        } else {
            let inertia = crate::spatial::Inertia::<T>::cast_from(&model.bodies[i].inertia);
            let h = inertia.mul_motion(&vi);
            inertia.mul_motion(&ai) + vi.cross_force(&h)
        };
        if let Some(fe) = f_ext {
            fi -= fe[i];
        }
        data.v[i] = vi;
        data.a_gf[i] = ai;
        data.f[i] = fi;
    }
    for i in (0..model.nbodies()).rev() {
        let j = &model.joints[i];
        let fi = data.f[i];
        for k in 0..j.nv {
            data.tau[j.idx_v + k] = data.s[j.idx_v + k].dot(&fi);
        }
        if let Some(p) = model.bodies[i].parent {
            let fp = data.parent_from_body[i].act_force(&fi);
            data.f[p] += fp;
        }
    }
    &data.tau
}

/// Nonlinear effects `C(q, v) v + g(q)` = RNEA with zero acceleration. Result in `data.nle`.
pub fn nonlinear_effects<'d, T: Real>(model: &Model, data: &'d mut Data<T>, q: &[T], v: &[T]) -> &'d DVector<T> {
    let zeros = std::mem::take(&mut data.zeros_v);
    rnea(model, data, q, v, &zeros, None);
    data.zeros_v = zeros;
    std::mem::swap(&mut data.nle, &mut data.tau);
    &data.nle
}

/// Generalized gravity `g(q)` = RNEA with zero velocity and acceleration. Result in `data.g`.
pub fn generalized_gravity<'d, T: Real>(model: &Model, data: &'d mut Data<T>, q: &[T]) -> &'d DVector<T> {
    let zeros = std::mem::take(&mut data.zeros_v);
    rnea(model, data, q, &zeros, &zeros, None);
    data.zeros_v = zeros;
    std::mem::swap(&mut data.g, &mut data.tau);
    &data.g
}
