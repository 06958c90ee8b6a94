//! Centre of mass, its Jacobian, and the system's momentum.

use crate::data::Data;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{cast3, Force, Inertia};
use nalgebra::{DMatrix, Vector3};

/// Centre of mass of the whole model in the world frame (m), after a kinematic pass that set
/// `data.world_from_body`. Also fills `data.subtree_mass` and `data.subtree_com`.
pub fn center_of_mass<T: Real>(model: &Model, data: &mut Data<T>) -> Vector3<T> {
    let n = model.nbodies();
    for i in 0..n {
        let b = &model.bodies[i];
        let m = T::c(b.mass);
        data.subtree_mass[i] = m;
        data.subtree_com[i] = data.world_from_body[i].transform_point(&cast3(&b.com)) * m;
    }
    let mut total_m = T::zero();
    let mut total = Vector3::zeros();
    for i in (0..n).rev() {
        let (mi, ci) = (data.subtree_mass[i], data.subtree_com[i]);
        match model.bodies[i].parent {
            Some(p) => {
                data.subtree_mass[p] += mi;
                data.subtree_com[p] += ci;
            }
            None => {
                total_m += mi;
                total += ci;
            }
        }
        if mi.value() > 0.0 {
            data.subtree_com[i] = ci / mi;
        }
    }
    total / total_m
}

/// Centre-of-mass Jacobian `J_com` (3 × nv, `ċ = J_com q̇`) in `data.com_jacobian`, after a
/// kinematic pass. Column k of a joint of body i: `(m_sub(i)/M) (v_k + ω_k × c_sub(i))` with
/// `[ω_k; v_k]` the world-frame motion subspace column.
pub fn com_jacobian<'d, T: Real>(model: &Model, data: &'d mut Data<T>) -> &'d DMatrix<T> {
    center_of_mass(model, data);
    let total = T::c(model.total_mass());
    for i in 0..model.nbodies() {
        let j = &model.joints[i];
        let ratio = data.subtree_mass[i] / total;
        for k in 0..j.nv {
            let col = j.idx_v + k;
            let s = data.world_from_body[i].act_motion(&data.s[col]);
            let c = (s.linear + s.angular.cross(&data.subtree_com[i])) * ratio;
            for r in 0..3 {
                data.com_jacobian[(r, col)] = c[r];
            }
        }
    }
    &data.com_jacobian
}

/// Spatial momentum of the system in the world frame about the world origin:
/// `[angular (kg·m²/s); linear (kg·m/s)]`, after [`forward_kinematics`](crate::kinematics::forward_kinematics).
pub fn momentum<T: Real>(model: &Model, data: &Data<T>) -> Force<T> {
    let mut h = Force::zero();
    for i in 0..model.nbodies() {
        let hi = Inertia::<T>::cast_from(&model.bodies[i].inertia).mul_motion(&data.v[i]);
        h += data.world_from_body[i].act_force(&hi);
    }
    h
}

/// Angular momentum about the centre of mass `c` (world axes): `L_c = L_O − c × p`.
pub fn centroidal_angular_momentum<T: Real>(h: &Force<T>, com: &Vector3<T>) -> Vector3<T> {
    h.angular - com.cross(&h.linear)
}

/// Kinetic energy `½ Σ vᵢᵀ Iᵢ vᵢ` (J), after a velocity kinematic pass.
pub fn kinetic_energy<T: Real>(model: &Model, data: &Data<T>) -> T {
    let mut e = T::zero();
    for i in 0..model.nbodies() {
        let hi = Inertia::<T>::cast_from(&model.bodies[i].inertia).mul_motion(&data.v[i]);
        e += data.v[i].dot(&hi);
    }
    e * 0.5
}

/// Potential energy `−Σ mᵢ g · cᵢ` (J) relative to the world origin, after a kinematic pass.
pub fn potential_energy<T: Real>(model: &Model, data: &Data<T>) -> T {
    let g = cast3::<T>(&model.gravity);
    let mut e = T::zero();
    for i in 0..model.nbodies() {
        let b = &model.bodies[i];
        let c = data.world_from_body[i].transform_point(&cast3(&b.com));
        e -= g.dot(&c) * b.mass;
    }
    e
}
