//! Closed kinematic loops and contact-like constraints (Multon et al. 1997 §2, eqs. 1-2): holonomic
//! constraints `Φ(q) = 0` enforced either by Lagrange multipliers with Baumgarte
//! stabilization, `Φ_q q̈ = −Φ̇_q q̇ − 2αΦ̇ − β²Φ` (Baumgarte 1972), or by a penalty spring
//! `λ = −kΦ − cΦ̇` (eq. 2, equivalent to the multipliers as `k → ∞`). Both act as generalized
//! forces `Φ_qᵀλ`; [`ConstraintSet::acceleration`] gives the constrained forward dynamics
//! that [`crate::Simulator::simulate_constrained`] integrates with any scheme.
//!
//! Point constraints use the point's Jacobian `J` and acceleration bias
//! `a₀ = (J̇q̇)_lin + (J̇q̇)_ang × x + ω × ẋ` (world frame).

use crate::aba::DynamicsError;
use crate::crba::crba_at_poses;
use crate::data::Data;
use crate::simulation_error::SimulationError;
use crate::kinematics::forward_kinematics;
use crate::linalg::{ltdl_in_place, ltdl_inverse_rows, ltdl_solve_in_place};
use crate::model::{BodyId, Model};
use crate::rnea::nonlinear_effects;
use crate::spatial::Motion;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// One holonomic constraint.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// A point of a body on an ellipsoid fixed in ground (Multon et al. 1997 appendix B, eq. 7:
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

impl Constraint {
    /// A short description naming the constraint's kind and bodies or coordinates.
    pub fn describe(&self, model: &Model) -> String {
        let body = |b: &BodyId| format!("'{}'", model.bodies[*b].name);
        match self {
            Constraint::PointOnEllipsoid { body: b, .. } => format!("point_on_ellipsoid on {}", body(b)),
            Constraint::PointToPoint { a, b } => format!("point_to_point between {} and {}", body(&a.0), b.0.as_ref().map_or("ground".into(), body)),
            Constraint::PointOnPlane { body: b, .. } => format!("point_on_plane on {}", body(b)),
            Constraint::Coupler { dependent, independent, .. } => format!("coupler of '{}' to '{}'", model.v_names[*dependent], model.v_names[*independent]),
        }
    }

    fn rows(&self) -> usize {
        if matches!(self, Constraint::PointToPoint { .. }) { 3 } else { 1 }
    }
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

/// A set of constraints and a workspace to enforce them; enforcing them allocates nothing
/// after the first call.
#[derive(Debug, Clone)]
pub struct ConstraintSet {
    /// The constraints.
    pub constraints: Vec<Constraint>,
    /// How they are enforced.
    pub enforcement: Enforcement,
    data: Data<f64>,
    /// Last multipliers (one per constraint row; N, N·m or their penalty equivalents).
    pub multipliers: Vec<f64>,
    /// The largest violation `|Φ|` [`Self::check`] accepts under Lagrange multipliers (m, rad,
    /// or dimensionless for the ellipsoid); 1e-3 by default.
    pub tolerance: f64,
    work: Work,
}

/// Buffers: rows `Φ`, `Φ_q`, `Φ̇_q q̇`; a point's Jacobian; the factored mass matrix and the
/// solves.
#[derive(Debug, Clone)]
struct Work {
    phi: Vec<f64>,
    jac: DMatrix<f64>,
    bias: Vec<f64>,
    point_jac: DMatrix<f64>,
    other_jac: DMatrix<f64>,
    factor: DMatrix<f64>,
    minv_jt: DMatrix<f64>,
    s: DMatrix<f64>,
    rhs: DMatrix<f64>,
    phidot: DVector<f64>,
    y: DMatrix<f64>,
    subtree_end: Vec<usize>,
    free: Vec<f64>,
    zero: Vec<f64>,
}

fn row_count(constraints: &[Constraint]) -> usize {
    constraints.iter().map(Constraint::rows).sum()
}

/// World position, point Jacobian (into `jac`, 3 × nv), velocity and acceleration bias of a
/// body point, from the poses, world-frame motion subspaces `s_world`, velocities and
/// zero-`q̈` accelerations (no gravity) in `data`: column `k` on the body's path is
/// `s_k,lin + s_k,ang × x`.
fn point(model: &Model, data: &Data<f64>, v: &[f64], body: BodyId, p: &Vector3<f64>, jac: &mut DMatrix<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let pose = &data.world_from_body[body];
    let x = pose.transform_point(p);
    let omega = pose.rotation * data.v[body].angular;
    let b = pose.act_motion(&data.a[body]);
    jac.fill(0.0);
    let mut xdot = Vector3::zeros();
    let mut on_path = Some(body);
    while let Some(i) = on_path {
        let j = &model.joints[i];
        for k in j.idx_v..j.idx_v + j.nv {
            let s = &data.s_world[k];
            let col = s.linear + s.angular.cross(&x);
            for r in 0..3 {
                jac[(r, k)] = col[r];
            }
            xdot += col * v[k];
        }
        on_path = model.bodies[i].parent;
    }
    (x, xdot, b.linear + b.angular.cross(&x) + omega.cross(&xdot))
}

/// Row `r` of the constraint Jacobian: `gᵀ J_p` for a point Jacobian `J_p` (3 × nv).
fn project(jac: &mut DMatrix<f64>, r: usize, g: &Vector3<f64>, point_jac: &DMatrix<f64>) {
    for k in 0..point_jac.ncols() {
        jac[(r, k)] = g.x * point_jac[(0, k)] + g.y * point_jac[(1, k)] + g.z * point_jac[(2, k)];
    }
}

/// Solves `S X = B` in place for `S = Φ_q M⁻¹ Φ_qᵀ` (in `s`, overwritten by its factor):
/// by Cholesky, or with the pseudo-inverse (the least-norm solution, allocating) when the
/// constraints are redundant.
fn solve_schur(s: &mut DMatrix<f64>, jac: &DMatrix<f64>, minv_jt: &DMatrix<f64>, b: &mut DMatrix<f64>) {
    let m = s.nrows();
    match nalgebra::Cholesky::new(std::mem::replace(s, DMatrix::zeros(0, 0))) {
        Some(c) => {
            c.solve_mut(b);
            *s = c.unpack();
        }
        None => {
            *s = DMatrix::zeros(m, m);
            jac.mul_to(minv_jt, s);
            let p = s.clone().pseudo_inverse(1e-12).unwrap_or_else(|_| DMatrix::zeros(m, m));
            *b = &p * &*b;
        }
    }
}

impl ConstraintSet {
    /// Constraints on `model`.
    pub fn new(model: &Model, constraints: Vec<Constraint>, enforcement: Enforcement) -> Self {
        let (m, n) = (row_count(&constraints), model.nv);
        let work = Work {
            phi: vec![0.0; m],
            jac: DMatrix::zeros(m, n),
            bias: vec![0.0; m],
            point_jac: DMatrix::zeros(3, n),
            other_jac: DMatrix::zeros(3, n),
            factor: DMatrix::zeros(n, n),
            minv_jt: DMatrix::zeros(n, m),
            s: DMatrix::zeros(m, m),
            rhs: DMatrix::zeros(m, 1),
            phidot: DVector::zeros(m),
            y: DMatrix::zeros(m, n),
            subtree_end: (0..n).map(|k| model.subtree_v_end[model.dof_body[k]]).collect(),
            free: vec![0.0; n],
            zero: vec![0.0; n],
        };
        Self { constraints, enforcement, data: Data::new(model), multipliers: Vec::with_capacity(m), tolerance: 1e-3, work }
    }

    /// `Φ`, `Φ_q` and `Φ̇_q q̇` stacked over the constraints, into the workspace, from the
    /// kinematics of `(q, v)` already in its data (poses, `s_world`, velocities, zero-`q̈`
    /// accelerations).
    fn rows_at_kinematics(&mut self, model: &Model, q: &[f64], v: &[f64]) {
        let n = model.nv;
        let Self { constraints, data, work, .. } = self;
        let mut r = 0;
        for c in constraints.iter() {
            match c {
                Constraint::PointOnEllipsoid { body, point: p, center, axes, radii } => {
                    let (x, xdot, a0) = point(model, data, v, *body, p, &mut work.point_jac);
                    let w = axes * Matrix3::from_diagonal(&radii.map(|r| 1.0 / (r * r))) * axes.transpose();
                    let d = x - center;
                    let g = (w * d) * 2.0;
                    work.phi[r] = d.dot(&(w * d)) - 1.0;
                    project(&mut work.jac, r, &g, &work.point_jac);
                    work.bias[r] = 2.0 * xdot.dot(&(w * xdot)) + g.dot(&a0);
                    r += 1;
                }
                Constraint::PointToPoint { a, b } => {
                    let (xa, _, aa) = point(model, data, v, a.0, &a.1, &mut work.point_jac);
                    let (xb, ab) = match b.0 {
                        Some(body) => {
                            let (x, _, a0) = point(model, data, v, body, &b.1, &mut work.other_jac);
                            (x, a0)
                        }
                        None => {
                            work.other_jac.fill(0.0);
                            (b.1, Vector3::zeros())
                        }
                    };
                    for i in 0..3 {
                        work.phi[r] = xa[i] - xb[i];
                        for k in 0..n {
                            work.jac[(r, k)] = work.point_jac[(i, k)] - work.other_jac[(i, k)];
                        }
                        work.bias[r] = aa[i] - ab[i];
                        r += 1;
                    }
                }
                Constraint::PointOnPlane { body, point: p, normal, offset } => {
                    let (x, _, a0) = point(model, data, v, *body, p, &mut work.point_jac);
                    work.phi[r] = normal.dot(&x) - offset;
                    project(&mut work.jac, r, normal, &work.point_jac);
                    work.bias[r] = normal.dot(&a0);
                    r += 1;
                }
                Constraint::Coupler { dependent, independent, ratio, offset } => {
                    work.phi[r] = q[*dependent] - ratio * q[*independent] - offset;
                    for k in 0..n {
                        work.jac[(r, k)] = 0.0;
                    }
                    work.jac[(r, *dependent)] += 1.0;
                    work.jac[(r, *independent)] -= ratio;
                    work.bias[r] = 0.0;
                    r += 1;
                }
            }
        }
    }

    /// Fails if a violation `|Φ|` at the state of the last [`Self::acceleration`] exceeds
    /// [`Self::tolerance`], naming the constraint. Penalty springs are compliant by design
    /// and pass.
    pub fn check(&self, model: &Model, time: f64) -> Result<(), SimulationError> {
        if matches!(self.enforcement, Enforcement::Penalty { .. }) {
            return Ok(());
        }
        let mut row = 0;
        for c in &self.constraints {
            let rows = &self.work.phi[row..row + c.rows()];
            let violation = if rows.iter().any(|x| x.is_nan()) { f64::NAN } else { rows.iter().fold(0.0f64, |a, x| a.max(x.abs())) };
            if violation.is_nan() || violation > self.tolerance {
                return Err(SimulationError::ConstraintFailure { time, constraint: c.describe(model), violation, tolerance: self.tolerance });
            }
            row += c.rows();
        }
        Ok(())
    }

    /// Constraint violations `Φ(q)`.
    pub fn violations(&mut self, model: &Model, q: &[f64]) -> Vec<f64> {
        self.rows_at_rest(model, q);
        self.work.phi.clone()
    }

    /// The largest `|Φ(q)|` over the constraint rows (0 without constraints), without
    /// allocating.
    pub fn largest_violation(&mut self, model: &Model, q: &[f64]) -> f64 {
        self.rows_at_rest(model, q);
        self.work.phi.iter().fold(0.0, |a, x| a.max(x.abs()))
    }

    /// The rows at `q` with zero speeds.
    fn rows_at_rest(&mut self, model: &Model, q: &[f64]) {
        let zero = std::mem::take(&mut self.work.zero);
        forward_kinematics(model, &mut self.data, q, &zero, &zero);
        let data = &mut self.data;
        for k in 0..model.nv {
            data.s_world[k] = data.world_from_body[model.dof_body[k]].act_motion(&data.s[k]);
        }
        self.rows_at_kinematics(model, q, &zero);
        self.work.zero = zero;
    }

    /// Constrained forward dynamics into `ddq`: `q̈ = M⁻¹ (τ − C v − g + Φ_qᵀλ)` with, for
    /// Lagrange multipliers, `λ = (Φ_q M⁻¹ Φ_qᵀ)⁻¹ (−Φ̇_q q̇ − 2αΦ̇ − β²Φ − Φ_q q̈_free)`,
    /// `q̈_free = M⁻¹ (τ − C v − g)` (the pseudo-inverse when the constraints are redundant),
    /// and for the penalty `λ = −kΦ − cΦ̇`. One kinematic sweep serves the nonlinear effects
    /// (RNEA), the inertia matrix (CRBA, factored as `LᵀDL` along the tree, Featherstone 2005)
    /// and the constraint rows; the multipliers stay in [`Self::multipliers`].
    pub fn acceleration(&mut self, model: &Model, q: &[f64], v: &[f64], tau: &[f64], ddq: &mut [f64]) -> Result<(), DynamicsError> {
        let nle = nonlinear_effects(model, &mut self.data, q, v);
        for k in 0..model.nv {
            self.work.free[k] = tau[k] - nle[k];
        }
        let data = &mut self.data;
        let a0 = Motion::new(Vector3::zeros(), -model.gravity);
        for i in 0..model.nbodies() {
            data.world_from_body[i] = match model.bodies[i].parent {
                Some(p) => data.world_from_body[p].compose(&data.parent_from_body[i]),
                None => data.parent_from_body[i],
            };
            data.a[i] = data.a_gf[i] - data.world_from_body[i].inv_act_motion(&a0);
        }
        self.work.factor.copy_from(crba_at_poses(model, data));
        ltdl_in_place(&mut self.work.factor, &model.dof_parent)
            .map_err(|k| DynamicsError::SingularJoint { joint: model.joints[model.dof_body[k]].name.clone() })?;
        ltdl_solve_in_place(&self.work.factor, &model.dof_parent, &mut self.work.free);
        ddq.copy_from_slice(&self.work.free);
        self.multipliers.clear();
        if self.constraints.is_empty() {
            return Ok(());
        }
        self.rows_at_kinematics(model, q, v);
        let w = &mut self.work;
        let n = model.nv;
        let m = w.phi.len();
        w.jac.mul_to(&nalgebra::DVectorView::from_slice(v, n), &mut w.phidot);
        w.jac.transpose_to(&mut w.minv_jt);
        for c in 0..m {
            ltdl_solve_in_place(&w.factor, &model.dof_parent, &mut w.minv_jt.as_mut_slice()[c * n..(c + 1) * n]);
        }
        match self.enforcement {
            Enforcement::Penalty { stiffness, damping } => {
                for r in 0..m {
                    w.rhs[r] = -stiffness * w.phi[r] - damping * w.phidot[r];
                }
            }
            Enforcement::Lagrange { alpha, beta } => {
                w.jac.mul_to(&w.minv_jt, &mut w.s);
                for r in 0..m {
                    let jfree: f64 = (0..n).map(|k| w.jac[(r, k)] * w.free[k]).sum();
                    w.rhs[r] = -w.bias[r] - 2.0 * alpha * w.phidot[r] - beta * beta * w.phi[r] - jfree;
                }
                solve_schur(&mut w.s, &w.jac, &w.minv_jt, &mut w.rhs);
            }
        }
        for (k, a) in ddq.iter_mut().enumerate() {
            *a += (0..m).map(|r| w.minv_jt[(k, r)] * w.rhs[r]).sum::<f64>();
        }
        self.multipliers.extend(w.rhs.iter());
        Ok(())
    }

    /// The constrained mobility `P = ∂q̈/∂τ` at the state of the last
    /// [`Self::acceleration`], into `out` (nv × nv, symmetric positive semi-definite):
    /// `P = M⁻¹ − M⁻¹Φ_qᵀ (Φ_q M⁻¹ Φ_qᵀ)⁻¹ Φ_q M⁻¹` for Lagrange multipliers, `M⁻¹` for the
    /// penalty (whose forces do not depend on `τ`).
    pub fn mobility(&mut self, model: &Model, out: &mut DMatrix<f64>) {
        let w = &mut self.work;
        ltdl_inverse_rows(&w.factor, &model.dof_parent, &w.subtree_end, out.as_mut_slice());
        if self.constraints.is_empty() || matches!(self.enforcement, Enforcement::Penalty { .. }) {
            return;
        }
        w.jac.mul_to(&w.minv_jt, &mut w.s);
        w.minv_jt.transpose_to(&mut w.y);
        solve_schur(&mut w.s, &w.jac, &w.minv_jt, &mut w.y);
        out.gemm(-1.0, &w.minv_jt, &w.y, 1.0);
    }
}
