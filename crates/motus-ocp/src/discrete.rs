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

use motus_core::{generalized_gravity, rnea, Data, JointModel, Model, Real};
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

/// Why a model cannot be discretised.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DiscreteError {
    /// Quaternion joints (spherical, free) are not in the transcription.
    #[error("joint '{joint}' ({kind}) has a quaternion; discrete mechanics in motus-ocp covers revolute, prismatic, custom (planar, universal, OpenSim CustomJoint) and weld joints")]
    QuaternionJoint {
        /// The joint's name.
        joint: String,
        /// Its kind.
        kind: &'static str,
    },
}

/// A model prepared for discrete mechanics: the model itself and a copy without gravity
/// for the kinetic terms.
#[derive(Debug, Clone)]
pub struct Mechanics {
    /// The model (with gravity).
    pub model: Model,
    weightless: Model,
}

impl Mechanics {
    /// Prepares `model`.
    ///
    /// # Errors
    /// The model has a spherical or free joint.
    pub fn new(model: Model) -> Result<Self, DiscreteError> {
        for j in &model.joints {
            let kind = match j.model {
                JointModel::Spherical => "spherical",
                JointModel::Free => "free",
                _ => continue,
            };
            return Err(DiscreteError::QuaternionJoint { joint: j.name.clone(), kind });
        }
        let mut weightless = model.clone();
        weightless.gravity = nalgebra::Vector3::zeros();
        Ok(Self { model, weightless })
    }

    /// The model without gravity.
    pub fn weightless(&self) -> &Model {
        &self.weightless
    }

    /// Number of coordinates (`nq = nv`).
    pub fn n(&self) -> usize {
        self.model.nv
    }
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
}

impl<S: Real> Workspace<S> {
    /// Buffers for `mech`.
    pub fn new(mech: &Mechanics) -> Self {
        let n = mech.n();
        Self {
            data: Data::new(&mech.model),
            data_dual: Data::new(&mech.model),
            q_dual: vec![Dual::from_re(S::zero()); n],
            zero_dual: vec![Dual::from_re(S::zero()); n],
            v_dual: vec![Dual::from_re(S::zero()); n],
            q: vec![S::zero(); n],
            v: vec![S::zero(); n],
            zero: vec![S::zero(); n],
            dq: vec![S::zero(); n],
            dv: vec![S::zero(); n],
            dq_b: vec![S::zero(); n],
            dv_b: vec![S::zero(); n],
        }
    }
}

/// `∂L/∂q` into `dq` and `∂L/∂q̇ = M(q)q̇` into `dv` at `(q, q̇)`.
pub fn lagrangian_gradient<S: Real>(mech: &Mechanics, ws: &mut Workspace<S>, q: &[S], qd: &[S], dq: &mut [S], dv: &mut [S]) {
    let n = mech.n();
    for i in 0..n {
        ws.q_dual[i] = Dual::new(q[i], qd[i]);
        ws.v_dual[i] = Dual::from_re(qd[i]);
    }
    let p = rnea(&mech.weightless, &mut ws.data_dual, &ws.q_dual, &ws.zero_dual, &ws.v_dual, None);
    for i in 0..n {
        dv[i] = p[i].re;
        dq[i] = p[i].eps;
    }
    let cv = rnea(&mech.weightless, &mut ws.data, q, qd, &ws.zero, None);
    for i in 0..n {
        dq[i] -= cv[i];
    }
    let g = generalized_gravity(&mech.model, &mut ws.data, q);
    for i in 0..n {
        dq[i] -= g[i];
    }
}

/// Generalized momentum `p = M(q) q̇` into `out`, one pass.
pub fn momentum<S: Real>(mech: &Mechanics, ws: &mut Workspace<S>, q: &[S], qd: &[S], out: &mut [S]) {
    let p = rnea(&mech.weightless, &mut ws.data, q, &ws.zero, qd, None);
    out.copy_from_slice(p.as_slice());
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
    let n = mech.n();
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
    let n = mech.n();
    let v: Vec<f64> = (0..n).map(|i| (qb[i] - qa[i]) / h).collect();
    let zero = vec![0.0; n];
    let lagrangian = |data: &mut Data<f64>, q: &[f64]| {
        motus_core::forward_kinematics(&mech.model, data, q, &v, &zero);
        motus_core::kinetic_energy(&mech.model, data) - motus_core::potential_energy(&mech.model, data)
    };
    match quadrature {
        Quadrature::Midpoint => {
            let q: Vec<f64> = (0..n).map(|i| 0.5 * (qa[i] + qb[i])).collect();
            h * lagrangian(data, &q)
        }
        Quadrature::Trapezoidal => 0.5 * h * (lagrangian(data, qa) + lagrangian(data, qb)),
    }
}
