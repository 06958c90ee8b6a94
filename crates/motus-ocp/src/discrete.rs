//! Discrete mechanics (Marsden & West 2001, Acta Numerica 10:357–514): the discrete
//! Lagrangian `L_d(q_a, q_b) ≈ ∫ L dt` over one step `h`, its slot derivatives `D₁L_d`,
//! `D₂L_d`, and the forced discrete Euler-Lagrange equations
//! `D₂L_d(q_{k−1}, q_k) + D₁L_d(q_k, q_{k+1}) + f⁺_{k−1} + f⁻_k = 0`
//! (Leyendecker, Ober-Blöbaum, Marsden & Ortiz 2010, Optim. Control Appl. Meth. 31:505–528).
//!
//! The slot derivatives need `∂L/∂q̇ = M(q) q̇` and `∂L/∂q = ∂T/∂q − g(q)` of the continuous
//! Lagrangian `L = ½ q̇ᵀM(q)q̇ − V(q)`. Both come from recursive passes, never from `M(q)`:
//! with the Christoffel-consistent `C(q, q̇)`, `Ṁ = C + Cᵀ` and `∂T/∂q = Cᵀq̇`, hence
//! `∂T/∂q = Ṁq̇ − C q̇`. `M q̇` is the inverse dynamics without gravity at zero velocity and
//! acceleration `q̇`; its derivative along `q̇` (one forward-mode dual direction through the
//! same pass) is `Ṁq̇`; `C q̇` is the inverse dynamics without gravity at velocity `q̇` and zero
//! acceleration; `g(q)` is the generalized gravity. Each is one O(n) pass
//! (Björkenstam et al. 2018, J. Comput. Nonlinear Dynam. 13:101001, evaluate the same
//! quantities recursively).
//!
//! Spherical and free joints keep their unit quaternions in the configuration (the
//! redundant-coordinate approach of Leyendecker, Marsden & Ortiz 2008, ZAMM 88:677–708):
//! the Lagrangian is extended to `L̃(q, q̇) = L(q̂, N(q) q̇)` on the embedding space, where
//! `q̂` normalizes each quaternion and `N` maps quaternion rates to the joint's child-frame
//! angular velocity, `ω = 2 Im(Q* ⊗ Q̇)/|Q|²` (and `v_O = R̂ᵀ ṗ` for a free joint), and the
//! unit norm is a holonomic constraint at every node. Rotations act linearly on quaternions
//! and the midpoint rule is equivariant under linear maps, so angular momentum is still a
//! momentum map of the discrete Lagrangian. The slot derivatives stay recursive (see
//! [`lagrangian_gradient`]).

use motus_core::{generalized_gravity, rnea, Data, JointModel, Model, Real};
use nalgebra::Vector3;
use num_dual::Dual;
use serde::{Deserialize, Serialize};

/// The quadrature of the discrete Lagrangian.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Quadrature {
    /// `L_d = h L((q_a + q_b)/2, (q_b − q_a)/h)`: the implicit midpoint rule.
    #[default]
    Midpoint,
    /// `L_d = h/2 [L(q_a, v) + L(q_b, v)]`, `v = (q_b − q_a)/h`: Störmer-Verlet.
    Trapezoidal,
}

/// A quaternion joint's place in `q` and `v`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QuaternionJoint {
    /// First quaternion entry in `q` (`w, x, y, z`).
    pub q: usize,
    /// First angular-velocity entry in `v`.
    pub v: usize,
    /// A free joint (translation follows the quaternion in `q`, `v_O` follows `ω` in `v`).
    pub free: bool,
}

/// A model prepared for discrete mechanics: the model itself and a copy without gravity
/// for the kinetic terms.
#[derive(Debug, Clone)]
pub struct Mechanics {
    /// The model (with gravity).
    pub model: Model,
    weightless: Model,
    /// Spherical and free joints.
    pub quaternions: Vec<QuaternionJoint>,
}

impl Mechanics {
    /// Prepares `model`.
    pub fn new(model: Model) -> Self {
        let quaternions = model
            .joints
            .iter()
            .filter(|j| matches!(j.model, JointModel::Spherical | JointModel::Free))
            .map(|j| QuaternionJoint { q: j.idx_q, v: j.idx_v, free: matches!(j.model, JointModel::Free) })
            .collect();
        let mut weightless = model.clone();
        weightless.gravity = nalgebra::Vector3::zeros();
        Self { model, weightless, quaternions }
    }

    /// Configuration size.
    pub fn nq(&self) -> usize {
        self.model.nq
    }

    /// Velocity size.
    pub fn nv(&self) -> usize {
        self.model.nv
    }

    /// Scales every quaternion of a first guess to unit norm (the identity when it is zero).
    pub fn normalize_guess(&self, q: &mut [f64]) {
        for j in &self.quaternions {
            let x = &mut q[j.q..j.q + 4];
            let s = x.iter().map(|c| c * c).sum::<f64>().sqrt();
            if s > 1e-12 {
                x.iter_mut().for_each(|c| *c /= s);
            } else {
                x.copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
            }
        }
    }

    /// `q` with every quaternion scaled to unit norm, into `out`.
    pub fn normalized<S: Real>(&self, q: &[S], out: &mut [S]) {
        out.copy_from_slice(q);
        for j in &self.quaternions {
            let x = &mut out[j.q..j.q + 4];
            let s = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3]).sqrt();
            x.iter_mut().for_each(|c| *c /= s);
        }
    }

    /// The quasi-velocities `v = N(q) q̇` (len nv) of configuration rates `q̇` (len nq).
    pub fn quasi_velocity<S: Real>(&self, q: &[S], qd: &[S], v: &mut [S]) {
        if self.quaternions.is_empty() {
            v.copy_from_slice(qd);
            return;
        }
        for jt in &self.model.joints {
            let (iq, iv) = (jt.idx_q, jt.idx_v);
            match jt.model {
                JointModel::Spherical | JointModel::Free => {
                    let free = matches!(jt.model, JointModel::Free);
                    let (omega, vo) = quaternion_joint_velocity(&q[iq..iq + 4], &qd[iq..iq + 4], free.then(|| &qd[iq + 4..iq + 7]));
                    v[iv..iv + 3].copy_from_slice(omega.as_slice());
                    if let Some(vo) = vo {
                        v[iv + 3..iv + 6].copy_from_slice(vo.as_slice());
                    }
                }
                _ => v[iv..iv + jt.nv].copy_from_slice(&qd[iq..iq + jt.nq]),
            }
        }
    }

    /// `out = N(q)ᵀ f`: a generalized force `f` on the quasi-velocities (len nv) as a force on
    /// the configuration entries (len nq), by virtual power `f·v = (Nᵀf)·q̇`.
    pub fn embed_force<S: Real>(&self, q: &[S], f: &[S], out: &mut [S]) {
        if self.quaternions.is_empty() {
            out.copy_from_slice(f);
            return;
        }
        for jt in &self.model.joints {
            let (iq, iv) = (jt.idx_q, jt.idx_v);
            match jt.model {
                JointModel::Spherical | JointModel::Free => {
                    let (w, u) = (q[iq], nalgebra::Vector3::new(q[iq + 1], q[iq + 2], q[iq + 3]));
                    let s2 = w * w + u.dot(&u);
                    let k = S::c(2.0) / s2;
                    let fa = nalgebra::Vector3::new(f[iv], f[iv + 1], f[iv + 2]);
                    out[iq] = -u.dot(&fa) * k;
                    let rest = (fa * w + u.cross(&fa)) * k;
                    out[iq + 1..iq + 4].copy_from_slice(rest.as_slice());
                    if matches!(jt.model, JointModel::Free) {
                        let s = s2.sqrt();
                        let r = motus_core::spatial::quat_to_matrix(w / s, u[0] / s, u[1] / s, u[2] / s);
                        let fl = r * nalgebra::Vector3::new(f[iv + 3], f[iv + 4], f[iv + 5]);
                        out[iq + 4..iq + 7].copy_from_slice(fl.as_slice());
                    }
                }
                _ => out[iq..iq + jt.nq].copy_from_slice(&f[iv..iv + jt.nv]),
            }
        }
    }

    /// The model without gravity.
    pub fn weightless(&self) -> &Model {
        &self.weightless
    }

}

/// A quaternion joint's child-frame angular velocity `ω = 2 Im(Q* ⊗ Q̇)/|Q|²` and, for a
/// free joint, its child-frame origin velocity `v_O = R̂ᵀ ṗ`.
fn quaternion_joint_velocity<T: Real>(q: &[T], qd: &[T], pd: Option<&[T]>) -> (Vector3<T>, Option<Vector3<T>>) {
    let (w, u) = (q[0], Vector3::new(q[1], q[2], q[3]));
    let (wd, ud) = (qd[0], Vector3::new(qd[1], qd[2], qd[3]));
    let s2 = w * w + u.dot(&u);
    let omega = (ud * w - u * wd - u.cross(&ud)) * (T::c(2.0) / s2);
    let vo = pd.map(|pd| {
        let s = s2.sqrt();
        let r = motus_core::spatial::quat_to_matrix(w / s, u[0] / s, u[1] / s, u[2] / s);
        r.transpose() * Vector3::new(pd[0], pd[1], pd[2])
    });
    (omega, vo)
}

/// Workspace for the discrete Lagrangian in scalar `S`; allocate once and reuse.
#[derive(Debug, Clone)]
pub struct Workspace<S: Real> {
    /// Dynamics workspace in `S`.
    pub data: Data<S>,
    data_dual: Data<Dual<S>>,
    q_dual: Vec<Dual<S>>,
    zero_dual: Vec<Dual<S>>,
    v_dual: Vec<Dual<S>>,
    q: Vec<S>,
    v: Vec<S>,
    zero: Vec<S>,
    dq: Vec<S>,
    dv: Vec<S>,
    dq_b: Vec<S>,
    dv_b: Vec<S>,
    qn: Vec<S>,
    p: Vec<S>,
    vq: Vec<S>,
    dl: Vec<S>,
    qa_dual: Vec<Dual<S>>,
}

impl<S: Real> Workspace<S> {
    /// Buffers for `mech`.
    pub fn new(mech: &Mechanics) -> Self {
        let (nq, nv) = (mech.nq(), mech.nv());
        let zd = || vec![Dual::from_re(S::zero()); nq.max(nv)];
        Self {
            data: Data::new(&mech.model),
            data_dual: Data::new(&mech.model),
            q_dual: vec![Dual::from_re(S::zero()); nq],
            zero_dual: vec![Dual::from_re(S::zero()); nv],
            v_dual: vec![Dual::from_re(S::zero()); nv],
            q: vec![S::zero(); nq],
            v: vec![S::zero(); nq.max(nv)],
            zero: vec![S::zero(); nv],
            dq: vec![S::zero(); nq],
            dv: vec![S::zero(); nq],
            dq_b: vec![S::zero(); nq],
            dv_b: vec![S::zero(); nq],
            qn: vec![S::zero(); nq],
            p: vec![S::zero(); nv],
            vq: vec![S::zero(); nv],
            dl: vec![S::zero(); nv],
            qa_dual: zd(),
        }
    }
}

/// `∂L/∂q` into `dq` and `∂L/∂q̇` into `dv` at `(q, q̇)` (all len nq) of the extended
/// Lagrangian `L̃(q, q̇) = L(q̂, v)`, `v = N(q) q̇`, by recursive passes. On the
/// quasi-velocities, Hamel's (Euler-Poincaré) equations give the left-trivialized
/// configuration derivative of `T`: `∂ᴸT = Ṁv − Cv + ad*` with, for each quaternion joint's
/// twist `(ω, v_O)` and momentum `(π, ρ)`, `ad* = (ω × π + v_O × ρ, ω × ρ)` (`ω × π` alone for
/// a spherical joint) and zero elsewhere; `Ṁv` is the derivative of `M(q) v` along `q ⊕ εv`
/// by one dual direction. Then `∂L̃/∂q = N(q)ᵀ(∂ᴸT − g) + ∂_q(N(q)q̇)ᵀ p` (the last term joint
/// by joint) and `∂L̃/∂q̇ = N(q)ᵀ p`. Without quaternion joints `N = I` and this is
/// `∂T/∂q = Ṁq̇ − Cq̇`, `∂L/∂q̇ = M q̇`.
pub fn lagrangian_gradient<S: Real>(mech: &Mechanics, ws: &mut Workspace<S>, q: &[S], qd: &[S], dq: &mut [S], dv: &mut [S]) {
    let nv = mech.nv();
    let (mut qn, mut v, mut p, mut dl) = (std::mem::take(&mut ws.qn), std::mem::take(&mut ws.vq), std::mem::take(&mut ws.p), std::mem::take(&mut ws.dl));
    mech.normalized(q, &mut qn);
    mech.quasi_velocity(q, qd, &mut v);
    for (i, x) in qn.iter().enumerate() {
        ws.qa_dual[i] = Dual::from_re(*x);
    }
    for i in 0..nv {
        ws.zero_dual[i] = Dual::new(S::zero(), v[i]);
        ws.v_dual[i] = Dual::from_re(v[i]);
    }
    mech.model.integrate(&ws.qa_dual[..mech.nq()], &ws.zero_dual, Dual::from_re(S::one()), &mut ws.q_dual);
    ws.zero_dual.iter_mut().for_each(|z| *z = Dual::from_re(S::zero()));
    let pm = rnea(&mech.weightless, &mut ws.data_dual, &ws.q_dual, &ws.zero_dual, &ws.v_dual, None);
    for i in 0..nv {
        p[i] = pm[i].re;
        dl[i] = pm[i].eps;
    }
    let cv = rnea(&mech.weightless, &mut ws.data, &qn, &v, &ws.zero, None);
    for i in 0..nv {
        dl[i] -= cv[i];
    }
    let g = generalized_gravity(&mech.model, &mut ws.data, &qn);
    for i in 0..nv {
        dl[i] -= g[i];
    }
    for j in &mech.quaternions {
        let w = Vector3::new(v[j.v], v[j.v + 1], v[j.v + 2]);
        let pi = Vector3::new(p[j.v], p[j.v + 1], p[j.v + 2]);
        let mut ang = w.cross(&pi);
        if j.free {
            let vo = Vector3::new(v[j.v + 3], v[j.v + 4], v[j.v + 5]);
            let rho = Vector3::new(p[j.v + 3], p[j.v + 4], p[j.v + 5]);
            ang += vo.cross(&rho);
            let lin = w.cross(&rho);
            for a in 0..3 {
                dl[j.v + 3 + a] += lin[a];
            }
        }
        for a in 0..3 {
            dl[j.v + a] += ang[a];
        }
    }
    mech.embed_force(q, &dl, dq);
    mech.embed_force(q, &p, dv);
    // ∂_Q (N(Q) Q̇)·p, one dual direction per quaternion entry
    for j in &mech.quaternions {
        let qd_q: [Dual<S>; 4] = std::array::from_fn(|a| Dual::from_re(qd[j.q + a]));
        let pd: Option<[Dual<S>; 3]> = j.free.then(|| std::array::from_fn(|a| Dual::from_re(qd[j.q + 4 + a])));
        for c in 0..4 {
            let qq: [Dual<S>; 4] = std::array::from_fn(|a| Dual::new(q[j.q + a], if a == c { S::one() } else { S::zero() }));
            let (omega, vo) = quaternion_joint_velocity(&qq, &qd_q, pd.as_ref().map(|x| &x[..]));
            let mut d = S::zero();
            for a in 0..3 {
                d += omega[a].eps * p[j.v + a];
            }
            if let Some(vo) = vo {
                for a in 0..3 {
                    d += vo[a].eps * p[j.v + 3 + a];
                }
            }
            dq[j.q + c] += d;
        }
    }
    ws.qn = qn;
    ws.vq = v;
    ws.p = p;
    ws.dl = dl;
}

/// Generalized momentum on the quasi-velocities, `p = M(q) v` (len nv), into `out`, one
/// pass.
pub fn momentum<S: Real>(mech: &Mechanics, ws: &mut Workspace<S>, q: &[S], v: &[S], out: &mut [S]) {
    let mut qn = std::mem::take(&mut ws.qn);
    mech.normalized(q, &mut qn);
    let p = rnea(&mech.weightless, &mut ws.data, &qn, &ws.zero, v, None);
    out.copy_from_slice(p.as_slice());
    ws.qn = qn;
}

/// The embedded momentum `∂L̃/∂q̇ = N(q)ᵀ M(q) v` (len nq) into `out`: the momentum that
/// balances the slot derivatives in the discrete Legendre transforms.
pub fn embedded_momentum<S: Real>(mech: &Mechanics, ws: &mut Workspace<S>, q: &[S], v: &[S], out: &mut [S]) {
    let mut p = std::mem::take(&mut ws.dl);
    momentum(mech, ws, q, v, &mut p);
    mech.embed_force(q, &p, out);
    ws.dl = p;
}

/// The extended Lagrangian `L̃(q, q̇) = T(q̂, N(q)q̇) − V(q̂)` by forward kinematics.
fn embedded_lagrangian<S: Real>(mech: &Mechanics, data: &mut Data<S>, q: &[S], qd: &[S], qn: &mut [S], v: &mut [S], zero: &[S]) -> S {
    mech.normalized(q, qn);
    mech.quasi_velocity(q, qd, v);
    motus_core::forward_kinematics(&mech.model, data, qn, v, zero);
    motus_core::kinetic_energy(&mech.model, data) - motus_core::potential_energy(&mech.model, data)
}

/// `L_d(q_a, q_b)` of the extended Lagrangian, in any scalar.
#[allow(clippy::too_many_arguments)]
fn embedded_discrete_lagrangian<S: Real>(mech: &Mechanics, quadrature: Quadrature, data: &mut Data<S>, qa: &[S], qb: &[S], h: S, scratch: [&mut [S]; 4], zero: &[S]) -> S {
    let nq = mech.nq();
    let [qm, qd, qn, v] = scratch;
    for i in 0..nq {
        qd[i] = (qb[i] - qa[i]) / h;
    }
    match quadrature {
        Quadrature::Midpoint => {
            for i in 0..nq {
                qm[i] = (qa[i] + qb[i]) * S::c(0.5);
            }
            h * embedded_lagrangian(mech, data, qm, qd, qn, v, zero)
        }
        Quadrature::Trapezoidal => {
            let la = embedded_lagrangian(mech, data, qa, qd, qn, v, zero);
            let lb = embedded_lagrangian(mech, data, qb, qd, qn, v, zero);
            h * S::c(0.5) * (la + lb)
        }
    }
}

/// Slot derivatives of the discrete Lagrangian over one step: `D₁L_d(q_a, q_b)` into `d1`,
/// `D₂L_d(q_a, q_b)` into `d2`.
#[allow(clippy::too_many_arguments)]
pub fn slot_derivatives<S: Real>(
    mech: &Mechanics,
    ws: &mut Workspace<S>,
    quadrature: Quadrature,
    qa: &[S],
    qb: &[S],
    h: S,
    d1: &mut [S],
    d2: &mut [S],
) {
    let n = mech.nq();
    let half = S::c(0.5);
    let (mut q, mut v, mut dq, mut dv) =
        (std::mem::take(&mut ws.q), std::mem::take(&mut ws.v), std::mem::take(&mut ws.dq), std::mem::take(&mut ws.dv));
    for i in 0..n {
        v[i] = (qb[i] - qa[i]) / h;
    }
    match quadrature {
        Quadrature::Midpoint => {
            for i in 0..n {
                q[i] = (qa[i] + qb[i]) * half;
            }
            lagrangian_gradient(mech, ws, &q, &v, &mut dq, &mut dv);
            for i in 0..n {
                d1[i] = half * h * dq[i] - dv[i];
                d2[i] = half * h * dq[i] + dv[i];
            }
        }
        Quadrature::Trapezoidal => {
            let (mut dqb, mut dvb) = (std::mem::take(&mut ws.dq_b), std::mem::take(&mut ws.dv_b));
            lagrangian_gradient(mech, ws, qa, &v, &mut dq, &mut dv);
            lagrangian_gradient(mech, ws, qb, &v, &mut dqb, &mut dvb);
            for i in 0..n {
                let p = half * (dv[i] + dvb[i]);
                d1[i] = half * h * dq[i] - p;
                d2[i] = half * h * dqb[i] + p;
            }
            ws.dq_b = dqb;
            ws.dv_b = dvb;
        }
    }
    ws.q = q;
    ws.v = v;
    ws.dq = dq;
    ws.dv = dv;
}

/// The discrete Lagrangian's value (for energy and tests): `h L(q̄, v)` (midpoint) or
/// `h/2 [L(q_a, v) + L(q_b, v)]` (trapezoidal).
pub fn discrete_lagrangian(mech: &Mechanics, data: &mut Data<f64>, quadrature: Quadrature, qa: &[f64], qb: &[f64], h: f64) -> f64 {
    let (nq, nv) = (mech.nq(), mech.nv());
    let (mut qm, mut qd, mut qn, mut v) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq], vec![0.0; nv]);
    embedded_discrete_lagrangian(mech, quadrature, data, qa, qb, h, [&mut qm, &mut qd, &mut qn, &mut v], &vec![0.0; nv])
}
