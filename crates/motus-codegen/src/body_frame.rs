//! Body-frame forms of the composite rigid-body and articulated-body algorithms, traced in
//! place of motus-core's world-frame ones: the generic loop is faster in the world frame (no
//! transform per joint), but in the body frame the constant inertias, axes and placements fold
//! into the traced program, which is then shorter (on the human: CRBA 4,169 operations,
//! ABA 11,196 against 15,852 traced from the world-frame ABA).

use motus_core::kinematics::{forward_kinematics, forward_kinematics_position};
use motus_core::linalg::invert_spd_small;
use motus_core::model::Model;
use motus_core::spatial::{cast3, ArticulatedInertia, Force, Inertia, Motion, Pose};
use motus_core::{Data, Real};

/// The joint-space inertia matrix (row-major) by the composite rigid-body algorithm in body
/// frames (Featherstone 2008, table 6.2): composite inertias carried to each parent, then each
/// `Iᶜ S` carried up the path to the root. motus-core computes it in the world frame, which
/// needs no transform along the path; here the constant body inertias, axes and placements
/// fold into the traced program, which makes it shorter.
pub(crate) fn crba<T: Real>(model: &Model, q: &[T]) -> Vec<T> {
    let mut data = Data::<T>::new(model);
    forward_kinematics_position(model, &mut data, q);
    let (n, nv) = (model.nbodies(), model.nv);
    let mut composite: Vec<Inertia<T>> = model.bodies.iter().map(|b| if b.massless { Inertia::zero() } else { Inertia::cast_from(&b.inertia) }).collect();
    let mut m = vec![T::zero(); nv * nv];
    for i in (0..n).rev() {
        let j = &model.joints[i];
        for k in j.idx_v..j.idx_v + j.nv {
            let mut f = composite[i].mul_motion(&data.s[k]);
            let mut body = i;
            loop {
                let jb = &model.joints[body];
                for r in jb.idx_v..jb.idx_v + jb.nv {
                    if r <= k || body != i {
                        let e = data.s[r].dot(&f);
                        m[r * nv + k] = e;
                        m[k * nv + r] = e;
                    }
                }
                match model.bodies[body].parent {
                    Some(p) => {
                        f = data.parent_from_body[body].act_force(&f);
                        body = p;
                    }
                    None => break,
                }
            }
        }
        if let Some(p) = model.bodies[i].parent {
            let c = transformed_symmetric(&composite[i], &data.parent_from_body[i]);
            composite[p] += c;
        }
    }
    m
}

/// `Inertia::transformed` computing each symmetric entry once: with `h = R c m` and the
/// parallel-axis identity `[a]×[b]× = b aᵀ − (a·b) 1`, the rotational part is
/// `R I Rᵀ − (p hᵀ + h pᵀ − 2 (h·p) 1) − m (p pᵀ − (p·p) 1)`.
fn transformed_symmetric<T: Real>(inertia: &Inertia<T>, pose: &Pose<T>) -> Inertia<T> {
    let (r, p, m) = (&pose.rotation, &pose.translation, inertia.mass);
    let h = r * inertia.first_moment;
    let ri = r * inertia.rotational;
    let (hp, pp) = (h.dot(p), p.dot(p));
    let mut rot = nalgebra::Matrix3::zeros();
    for a in 0..3 {
        for b in a..3 {
            let mut e = ri[(a, 0)] * r[(b, 0)] + ri[(a, 1)] * r[(b, 1)] + ri[(a, 2)] * r[(b, 2)] - (p[a] * h[b] + h[a] * p[b]) - m * p[a] * p[b];
            if a == b {
                e += T::c(2.0) * hp + m * pp;
            }
            rot[(a, b)] = e;
            rot[(b, a)] = e;
        }
    }
    Inertia { mass: m, first_moment: h + p * m, rotational: rot }
}

/// Forward dynamics by the articulated-body algorithm in body frames (Featherstone 2008,
/// table 7.1): `Iᴬ` and `pᴬ` carried to each parent by `X*ᵀ Iᴬ X`; `None` when a joint's
/// `Sᵀ Iᴬ S` is not positive definite.
pub(crate) fn aba<T: Real>(model: &Model, q: &[T], v: &[T], tau: &[T]) -> Option<Vec<T>> {
    let mut data = Data::<T>::new(model);
    let zeros = vec![T::zero(); model.nv];
    forward_kinematics(model, &mut data, q, v, &zeros);
    let n = model.nbodies();
    let mut ia = vec![ArticulatedInertia::zero(); n];
    let mut pa = vec![Force::zero(); n];
    let mut c = vec![Motion::zero(); n];
    for i in 0..n {
        c[i] = data.c_joint[i] + data.v[i].cross_motion(&data.v_joint[i]);
        if !model.bodies[i].massless {
            let inertia = Inertia::<T>::cast_from(&model.bodies[i].inertia);
            ia[i] = ArticulatedInertia::from_inertia(&inertia);
            pa[i] = data.v[i].cross_force(&inertia.mul_motion(&data.v[i]));
        }
    }
    let mut u_cols = vec![Force::zero(); model.nv];
    let mut u = vec![T::zero(); model.nv];
    let mut d_inv = vec![[T::zero(); 36]; n];
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv);
        for k in 0..nvj {
            u_cols[iv + k] = ia[i].mul_motion(&data.s[iv + k]);
            u[iv + k] = tau[iv + k] - data.s[iv + k].dot(&pa[i]);
        }
        let mut d = [T::zero(); 36];
        for r in 0..nvj {
            for col in 0..nvj {
                d[r * 6 + col] = data.s[iv + r].dot(&u_cols[iv + col]);
            }
        }
        if !invert_spd_small(&mut d, nvj) {
            return None;
        }
        d_inv[i] = d;
        if let Some(p) = model.bodies[i].parent {
            let (mut a, mut b) = (ia[i], pa[i]);
            for r in 0..nvj {
                let mut w = Force::zero();
                let mut du = T::zero();
                for col in 0..nvj {
                    w += u_cols[iv + col].scale(d[r * 6 + col]);
                    du += d[r * 6 + col] * u[iv + col];
                }
                a.sub_outer(&u_cols[iv + r], &w);
                b += u_cols[iv + r].scale(du);
            }
            b += a.mul_motion(&c[i]);
            let x = data.parent_from_body[i];
            ia[p] += a.transformed(&x);
            pa[p] += x.act_force(&b);
        }
    }
    let a0 = Motion::new(nalgebra::Vector3::zeros(), -cast3::<T>(&model.gravity));
    let mut acc = vec![Motion::zero(); n];
    let mut ddq = vec![T::zero(); model.nv];
    for i in 0..n {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv);
        let ap = model.bodies[i].parent.map_or(a0, |p| acc[p]);
        let mut ai = data.parent_from_body[i].inv_act_motion(&ap) + c[i];
        let mut rhs = [T::zero(); 6];
        for k in 0..nvj {
            rhs[k] = u[iv + k] - ai.dot(&u_cols[iv + k]);
        }
        for r in 0..nvj {
            ddq[iv + r] = (0..nvj).fold(T::zero(), |s, col| s + d_inv[i][r * 6 + col] * rhs[col]);
        }
        for k in 0..nvj {
            ai.add_scaled(&data.s[iv + k], ddq[iv + k]);
        }
        acc[i] = ai;
    }
    Some(ddq)
}
