//! Closed kinematic loops and contact-like constraints (seed 000 §2, eqs. 1-2): holonomic
//! constraints `Φ(q) = 0` enforced either by Lagrange multipliers with Baumgarte
//! stabilization, `Φ_q q̈ = −Φ̇_q q̇ − 2αΦ̇ − β²Φ` (Baumgarte 1972), or by a penalty spring
//! `λ = −kΦ − cΦ̇` (eq. 2, equivalent to the multipliers as `k → ∞`). Both act as generalized
//! forces `Φ_qᵀλ` added to the applied torques, so any integrator runs the constrained system.
//!
//! Point constraints use the point's Jacobian `J` and acceleration bias
//! `a₀ = (J̇q̇)_lin + (J̇q̇)_ang × x + ω × ẋ` (world frame).

use crate::aba::aba;
use crate::data::Data;
use crate::jacobian::{body_jacobian, jacobian_time_variation_times_v, ReferenceFrame};
use crate::kinematics::forward_kinematics;
use crate::model::{BodyId, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// One holonomic constraint.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// A point of a body on an ellipsoid fixed in ground (seed 000 appendix B, eq. 7:
    /// `x_e²/a² + y_e²/b² + z_e²/c² − 1 = 0` in the ellipsoid's principal frame).
    PointOnEllipsoid {
        /// Body carrying the point.
        body: BodyId,
        /// The point in the body frame (m).
        point: Vector3<f64>,
        /// Ellipsoid centre in ground (m).
        center: Vector3<f64>,
        /// Principal axes in ground (columns).
        axes: Matrix3<f64>,
        /// Semi-axes `a, b, c` (m).
        radii: Vector3<f64>,
    },
    /// A point of one body coincides with a point of another body or of ground (a loop
    /// closed by a spherical joint).
    PointToPoint {
        /// First body and point in its frame.
        a: (BodyId, Vector3<f64>),
        /// Second body (ground when `None`) and point in its frame.
        b: (Option<BodyId>, Vector3<f64>),
    },
    /// A point of a body on the plane `n · x = d` of ground.
    PointOnPlane {
        /// Body carrying the point.
        body: BodyId,
        /// The point in the body frame (m).
        point: Vector3<f64>,
        /// Unit normal.
        normal: Vector3<f64>,
        /// Offset `d` (m).
        offset: f64,
    },
    /// `v_dependent = ratio · v_independent + offset` on two scalar coordinates (velocity
    /// indices of models with `nq = nv`).
    Coupler {
        /// Dependent coordinate.
        dependent: usize,
        /// Independent coordinate.
        independent: usize,
        /// Ratio.
        ratio: f64,
        /// Offset (rad or m).
        offset: f64,
    },
}

/// How constraints are enforced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Enforcement {
    /// Lagrange multipliers with Baumgarte stabilization gains `α` (1/s) and `β` (1/s).
    Lagrange {
        /// Velocity feedback.
        alpha: f64,
        /// Position feedback.
        beta: f64,
    },
    /// Penalty spring and damper on every constraint row.
    Penalty {
        /// Stiffness `k`.
        stiffness: f64,
        /// Damping `c`.
        damping: f64,
    },
}

/// A set of constraints and a workspace to enforce them.
#[derive(Debug, Clone)]
pub struct ConstraintSet {
    /// The constraints.
    pub constraints: Vec<Constraint>,
    /// How they are enforced.
    pub enforcement: Enforcement,
    data: Data<f64>,
    /// Last multipliers (one per constraint row; N, N·m or their penalty equivalents).
    pub multipliers: Vec<f64>,
}

struct Rows {
    phi: Vec<f64>,
    jac: DMatrix<f64>,
    bias: Vec<f64>,
}

impl ConstraintSet {
    /// Constraints on `model`.
    pub fn new(model: &Model, constraints: Vec<Constraint>, enforcement: Enforcement) -> Self {
        Self { constraints, enforcement, data: Data::new(model), multipliers: vec![] }
    }

    /// World position, point Jacobian (3 × nv), velocity and acceleration bias of a body point.
    fn point(&mut self, model: &Model, q: &[f64], v: &[f64], body: BodyId, p: &Vector3<f64>) -> (Vector3<f64>, DMatrix<f64>, Vector3<f64>, Vector3<f64>) {
        let n = model.nv;
        let x = self.data.world_from_body[body].transform_point(p);
        let omega = self.data.world_from_body[body].rotation * self.data.v[body].angular;
        let j6 = body_jacobian(model, &mut self.data, body, ReferenceFrame::World).clone();
        let jac = DMatrix::from_fn(3, n, |r, c| (Vector3::new(j6[(3, c)], j6[(4, c)], j6[(5, c)]) + Vector3::new(j6[(0, c)], j6[(1, c)], j6[(2, c)]).cross(&x))[r]);
        let xdot = Vector3::from_iterator((&jac * DVector::from_column_slice(v)).iter().copied());
        let b = jacobian_time_variation_times_v(model, &mut self.data, q, v, body, ReferenceFrame::World);
        let bias = b.linear + b.angular.cross(&x) + omega.cross(&xdot);
        (x, jac, xdot, bias)
    }

    /// `Φ`, `Φ_q` and `Φ̇_q q̇` stacked over the constraints.
    fn rows(&mut self, model: &Model, q: &[f64], v: &[f64]) -> Rows {
        let n = model.nv;
        let zero = vec![0.0; n];
        forward_kinematics(model, &mut self.data, q, v, &zero);
        let mut phi = vec![];
        let mut jrows: Vec<Vec<f64>> = vec![];
        let mut bias = vec![];
        let constraints = self.constraints.clone();
        for c in &constraints {
            match c {
                Constraint::PointOnEllipsoid { body, point, center, axes, radii } => {
                    let (x, jac, xdot, a0) = self.point(model, q, v, *body, point);
                    let w = axes * Matrix3::from_diagonal(&radii.map(|r| 1.0 / (r * r))) * axes.transpose();
                    let d = x - center;
                    phi.push(d.dot(&(w * d)) - 1.0);
                    let g = (w * d) * 2.0;
                    jrows.push((0..n).map(|k| g.dot(&Vector3::new(jac[(0, k)], jac[(1, k)], jac[(2, k)]))).collect());
                    bias.push(2.0 * xdot.dot(&(w * xdot)) + g.dot(&a0));
                }
                Constraint::PointToPoint { a, b } => {
                    let (xa, ja, _, aa) = self.point(model, q, v, a.0, &a.1);
                    let (xb, jb, ab) = match b.0 {
                        Some(body) => {
                            let (x, j, _, a0) = self.point(model, q, v, body, &b.1);
                            (x, j, a0)
                        }
                        None => (b.1, DMatrix::zeros(3, n), Vector3::zeros()),
                    };
                    for r in 0..3 {
                        phi.push(xa[r] - xb[r]);
                        jrows.push((0..n).map(|k| ja[(r, k)] - jb[(r, k)]).collect());
                        bias.push(aa[r] - ab[r]);
                    }
                }
                Constraint::PointOnPlane { body, point, normal, offset } => {
                    let (x, jac, _, a0) = self.point(model, q, v, *body, point);
                    phi.push(normal.dot(&x) - offset);
                    jrows.push((0..n).map(|k| normal.dot(&Vector3::new(jac[(0, k)], jac[(1, k)], jac[(2, k)]))).collect());
                    bias.push(normal.dot(&a0));
                }
                Constraint::Coupler { dependent, independent, ratio, offset } => {
                    phi.push(q[*dependent] - ratio * q[*independent] - offset);
                    let mut row = vec![0.0; n];
                    row[*dependent] += 1.0;
                    row[*independent] -= ratio;
                    jrows.push(row);
                    bias.push(0.0);
                }
            }
        }
        let jac = DMatrix::from_fn(jrows.len(), n, |r, c| jrows[r][c]);
        Rows { phi, jac, bias }
    }

    /// Constraint violations `Φ(q)`.
    pub fn violations(&mut self, model: &Model, q: &[f64]) -> Vec<f64> {
        self.rows(model, q, &vec![0.0; model.nv]).phi
    }

    /// The generalized constraint forces `Φ_qᵀλ` at `(q, v)` under the applied torques `tau`
    /// (added to `out`). For Lagrange multipliers,
    /// `λ = (Φ_q M⁻¹ Φ_qᵀ)⁺ (−Φ̇_q q̇ − 2αΦ̇ − β²Φ − Φ_q q̈_free)`, `q̈_free` = ABA(τ).
    pub fn add_forces(&mut self, model: &Model, q: &[f64], v: &[f64], tau: &[f64], out: &mut [f64]) {
        if self.constraints.is_empty() {
            return;
        }
        let rows = self.rows(model, q, v);
        let vq = DVector::from_column_slice(v);
        let phidot = &rows.jac * &vq;
        let lambda: DVector<f64> = match self.enforcement {
            Enforcement::Penalty { stiffness, damping } => DVector::from_iterator(rows.phi.len(), rows.phi.iter().zip(phidot.iter()).map(|(p, d)| -stiffness * p - damping * d)),
            Enforcement::Lagrange { alpha, beta } => {
                let Ok(free) = aba(model, &mut self.data, q, v, tau, None).cloned() else { return };
                let mass = crate::crba::crba(model, &mut self.data, q).clone();
                let Some(chol) = mass.cholesky() else { return };
                let minv_jt = chol.solve(&rows.jac.transpose());
                let s = &rows.jac * &minv_jt;
                let target = DVector::from_iterator(rows.phi.len(), (0..rows.phi.len()).map(|r| -rows.bias[r] - 2.0 * alpha * phidot[r] - beta * beta * rows.phi[r]));
                let rhs = target - &rows.jac * free;
                match s.pseudo_inverse(1e-12) {
                    Ok(p) => p * rhs,
                    Err(_) => return,
                }
            }
        };
        let f = rows.jac.transpose() * &lambda;
        for (o, x) in out.iter_mut().zip(f.iter()) {
            *o += x;
        }
        self.multipliers = lambda.iter().copied().collect();
    }
}
