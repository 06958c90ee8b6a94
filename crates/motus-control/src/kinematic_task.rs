//! The kinematic-task pattern (Multon et al. 1997 §3.2): a marker follows a Cartesian path through the
//! damped pseudo-inverse of its Jacobian, with a secondary criterion in the null space,
//! `Δq = J⁺Δx + α (I − J⁺J) ∇C(q)`, `J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹` (Liégeois 1977; Nakamura 1991);
//! the resulting joint path is tracked by computed torque.

use crate::controller::Controller;
use motus_core::{body_jacobian, forward_kinematics_position, generalized_gravity, rnea, Data, DynamicsDerivatives, Model, ReferenceFrame};
use nalgebra::{DMatrix, DVector, Vector3};

/// The secondary criterion `C(q)` whose gradient is followed in the null space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// None: the minimum-norm joint step.
    None,
    /// Joint-limit comfort, `C = −Σ ((qᵢ − mᵢ)/(uᵢ − lᵢ))²` with `mᵢ` the middle of the range.
    JointLimitComfort,
    /// Minimum torque change, `C = −½‖g(q) − g(q₀)‖²`: the static (gravity) torques stay as
    /// close as the task allows to those at the start (a static form of Uno, Kawato & Suzuki
    /// 1989).
    MinimumTorqueChange,
}

/// A marker following a straight-line, minimum-jerk path to a goal.
#[derive(Debug, Clone)]
pub struct KinematicTask {
    /// The model marker that carries the task.
    pub marker: usize,
    /// Goal position in ground (m).
    pub goal: Vector3<f64>,
    /// Start time and duration of the motion (s).
    pub timing: [f64; 2],
    /// Damping `λ` of the pseudo-inverse (m).
    pub damping: f64,
    /// Gain `α` of the secondary criterion.
    pub alpha: f64,
    /// Largest null-space step per control instant (rad), so that criteria in any units
    /// (rad², N²·m²) cannot destabilize the servo.
    pub max_null_step: f64,
    /// The criterion.
    pub criterion: Criterion,
    /// Natural frequency of the joint servo (rad/s), critically damped.
    pub omega: f64,
    start: Option<Vector3<f64>>,
    q_desired: Vec<f64>,
    v_desired: Vec<f64>,
    last_t: Option<f64>,
    g_start: Vec<f64>,
    data: Data<f64>,
    derivatives: DynamicsDerivatives,
    command: Vec<f64>,
    error: f64,
}

impl KinematicTask {
    /// A task for `marker` to reach `goal` between `timing[0]` and `timing[0] + timing[1]`.
    pub fn new(model: &Model, marker: usize, goal: Vector3<f64>, timing: [f64; 2], criterion: Criterion) -> Self {
        Self {
            marker,
            goal,
            timing,
            damping: 0.01,
            alpha: 0.5,
            max_null_step: 2e-3,
            criterion,
            omega: 30.0,
            start: None,
            q_desired: vec![],
            v_desired: vec![0.0; model.nv],
            last_t: None,
            g_start: vec![],
            data: Data::new(model),
            derivatives: DynamicsDerivatives::new(model),
            command: vec![0.0; model.nv],
            error: 0.0,
        }
    }

    /// The marker's target on its path at `t`.
    fn target(&self, t: f64) -> Vector3<f64> {
        let start = self.start.unwrap_or(self.goal);
        let s = ((t - self.timing[0]) / self.timing[1]).clamp(0.0, 1.0);
        start + (self.goal - start) * (s * s * s * (10.0 - 15.0 * s + 6.0 * s * s))
    }

    fn gradient(&mut self, model: &Model, q: &[f64]) -> DVector<f64> {
        let n = model.nv;
        match self.criterion {
            Criterion::None => DVector::zeros(n),
            Criterion::JointLimitComfort => {
                let mut g = DVector::zeros(n);
                for c in model.coordinates() {
                    if let (Some(k), Some(v)) = (model.q_index(&c.name), model.v_index(&c.name)) {
                        let width = (c.range[1] - c.range[0]).max(1e-9);
                        if width.is_finite() {
                            g[v] = -2.0 * (q[k] - 0.5 * (c.range[0] + c.range[1])) / (width * width);
                        }
                    }
                }
                g
            }
            Criterion::MinimumTorqueChange => {
                let gq = generalized_gravity(model, &mut self.data, q).as_slice().to_vec();
                if self.g_start.is_empty() {
                    self.g_start = gq.clone();
                }
                let zero = vec![0.0; n];
                self.derivatives.rnea_derivatives_ad(model, q, &zero, &zero);
                let diff = DVector::from_iterator(n, gq.iter().zip(&self.g_start).map(|(a, b)| a - b));
                -(self.derivatives.dtau_dq.transpose() * diff)
            }
        }
    }
}

impl Controller for KinematicTask {
    fn torques(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let n = model.nv;
        if self.q_desired.is_empty() {
            self.q_desired = q.to_vec();
        }
        forward_kinematics_position(model, &mut self.data, &self.q_desired);
        let mk = &model.markers[self.marker];
        let (point, jac) = match mk.body {
            Some(b) => {
                let p = self.data.world_from_body[b].transform_point(&mk.offset);
                let j = body_jacobian(model, &mut self.data, b, ReferenceFrame::World);
                let jp = DMatrix::from_fn(3, n, |r, c| {
                    let w = Vector3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
                    let lin = Vector3::new(j[(3, c)], j[(4, c)], j[(5, c)]);
                    (lin + w.cross(&p))[r]
                });
                (p, jp)
            }
            None => (mk.offset, DMatrix::zeros(3, n)),
        };
        if self.start.is_none() {
            self.start = Some(point);
        }
        let dx = self.target(t) - point;
        let jjt = &jac * jac.transpose() + DMatrix::identity(3, 3) * (self.damping * self.damping);
        let pinv = jac.transpose() * jjt.try_inverse().unwrap_or_else(|| DMatrix::zeros(3, 3));
        let null = DMatrix::identity(n, n) - &pinv * &jac;
        let grad = self.gradient(model, &self.q_desired.clone());
        let mut secondary = null * grad * self.alpha;
        let size = secondary.norm();
        if size > self.max_null_step {
            secondary *= self.max_null_step / size;
        }
        let step = &pinv * DVector::from_column_slice(dx.as_slice()) + secondary;
        let dt = self.last_t.map_or(0.0, |l| t - l);
        self.last_t = Some(t);
        let previous = self.q_desired.clone();
        model.integrate(&previous, step.as_slice(), 1.0, &mut self.q_desired);
        for k in 0..n {
            self.v_desired[k] = if dt > 0.0 { step[k] / dt } else { 0.0 };
        }
        self.error = dx.norm();
        let w = self.omega;
        for k in 0..n {
            let qi = model.q_index(&model.v_names[k]).unwrap_or(k);
            self.command[k] = 2.0 * w * (self.v_desired[k] - v[k]) + w * w * (self.q_desired[qi] - q[qi]);
        }
        tau.copy_from_slice(rnea(model, &mut self.data, q, v, &self.command, None).as_slice());
    }

    fn internals(&self) -> Vec<(String, f64)> {
        vec![("task_error_m".into(), self.error)]
    }
}
