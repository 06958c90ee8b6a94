//! Constraint-based control (Multon et al. 1997 §3.4, figure 8): a virtual contact point on a body is
//! driven to a Cartesian goal as a constraint on the motion. By Gauss's principle the
//! constrained acceleration is the free one corrected in the mass metric,
//! `q̈ = q̈_free + M⁻¹Jᵀλ`, `λ = (JM⁻¹Jᵀ)⁻¹(ẍ_d − J̇q̇ − J q̈_free)`, with the desired point
//! acceleration `ẍ_d = k_p(x_g − x) − k_d ẋ`; the joint torques that produce it are
//! `τ = Jᵀλ`, reported as the controller's output. On redundant arms the free directions can
//! be held by gravity compensation and damping projected into the dynamically consistent null
//! space (Khatib 1987), which does not change the point's motion.

use crate::controller::Controller;
use motus_core::{aba, body_jacobian, crba, forward_kinematics, jacobian_time_variation_times_v, Data, Model, ReferenceFrame};
use nalgebra::{DMatrix, DVector, Vector3};

/// A contact point driven to a goal.
#[derive(Debug, Clone)]
pub struct ContactPoint {
    /// Body carrying the point.
    pub body: usize,
    /// Point in the body frame (m).
    pub point: Vector3<f64>,
    /// Goal in ground (m).
    pub goal: Vector3<f64>,
    /// Stiffness of the point's error dynamics (1/s²).
    pub kp: f64,
    /// Damping (1/s).
    pub kd: f64,
    /// Joint damping (N·m·s/rad) with gravity compensation in the redundant directions; 0 leaves
    /// them free (the reported torques are then exactly `Jᵀλ`).
    pub null_space_damping: f64,
    data: Data<f64>,
    force: Vector3<f64>,
}

impl ContactPoint {
    /// A critically damped contact at natural frequency `omega`.
    pub fn new(model: &Model, body: usize, point: Vector3<f64>, goal: Vector3<f64>, omega: f64) -> Self {
        Self { body, point, goal, kp: omega * omega, kd: 2.0 * omega, null_space_damping: 0.0, data: Data::new(model), force: Vector3::zeros() }
    }
}

impl Controller for ContactPoint {
    fn torques(&mut self, model: &Model, _t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let n = model.nv;
        let zero = vec![0.0; n];
        forward_kinematics(model, &mut self.data, q, v, &zero);
        let x = self.data.world_from_body[self.body].transform_point(&self.point);
        let j6 = body_jacobian(model, &mut self.data, self.body, ReferenceFrame::World).clone();
        let jac = DMatrix::from_fn(3, n, |r, c| (Vector3::new(j6[(3, c)], j6[(4, c)], j6[(5, c)]) + Vector3::new(j6[(0, c)], j6[(1, c)], j6[(2, c)]).cross(&x))[r]);
        let xdot = &jac * DVector::from_column_slice(v);
        let bias = jacobian_time_variation_times_v(model, &mut self.data, q, v, self.body, ReferenceFrame::World);
        // Acceleration of the point from J̇q̇ (spatial, world frame) and the point velocity.
        let w = Vector3::new(bias.angular[0], bias.angular[1], bias.angular[2]);
        let omega_body = {
            forward_kinematics(model, &mut self.data, q, v, &zero);
            self.data.world_from_body[self.body].rotation * self.data.v[self.body].angular
        };
        let point_bias = bias.linear + w.cross(&x) + omega_body.cross(&Vector3::new(xdot[0], xdot[1], xdot[2]));
        let free = match aba(model, &mut self.data, q, v, &zero, None) {
            Ok(a) => a.clone(),
            Err(_) => return,
        };
        let mass = crba(model, &mut self.data, q).clone();
        let Some(minv) = mass.try_inverse() else { return };
        let desired = (self.goal - x) * self.kp - Vector3::new(xdot[0], xdot[1], xdot[2]) * self.kd;
        let rhs = DVector::from_column_slice(desired.as_slice()) - DVector::from_column_slice(point_bias.as_slice()) - &jac * free;
        // Singular values below 1e-4 of the largest (a straight arm cannot move along itself)
        // carry no force.
        let s = &jac * &minv * jac.transpose();
        let Ok(lambda_matrix) = s.clone().pseudo_inverse(1e-4 * s.norm()) else { return };
        let lambda = &lambda_matrix * rhs;
        self.force = Vector3::new(lambda[0], lambda[1], lambda[2]);
        let mut out = jac.transpose() * &lambda;
        if self.null_space_damping > 0.0 {
            // Redundant directions: gravity compensation and damping through the dynamically
            // consistent null-space projector Nᵀ = I − Jᵀ Λ J M⁻¹, which leaves the point's
            // acceleration unchanged (J M⁻¹ Nᵀ = 0).
            let gravity = motus_core::generalized_gravity(model, &mut self.data, q).clone();
            let posture = gravity - DVector::from_column_slice(v) * self.null_space_damping;
            let projector = DMatrix::identity(n, n) - jac.transpose() * &lambda_matrix * &jac * &minv;
            out += projector * posture;
        }
        tau.copy_from_slice(out.as_slice());
    }

    fn internals(&self) -> Vec<(String, f64)> {
        vec![("contact_fx_N".into(), self.force.x), ("contact_fy_N".into(), self.force.y), ("contact_fz_N".into(), self.force.z)]
    }
}
