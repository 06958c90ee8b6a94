//! External forces on the model during an experiment (e.g. Rusta et al. 2023's pushrim reaction at the
//! hand): a force in ground at a body point, sampled over time, applied as `τ += Jᵀf`; or a
//! pushrim reaction given by its radial and tangential components (Rusta et al. 2023 eqs. 30-32):
//! `R_x = R_r cos φ − R_t sin φ`, `R_y = R_r sin φ + R_t cos φ`, with `φ` the angle of the
//! point about the wheel's axle in the ground's x-y plane.

use crate::controller::Controller;
use motus_core::{body_jacobian, forward_kinematics_position, BodyId, Data, Model, ReferenceFrame};
use nalgebra::Vector3;

/// A force profile at a body point.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForce {
    /// Body.
    pub body: BodyId,
    /// Point in the body frame (m).
    pub point: Vector3<f64>,
    /// Sample times (s), increasing.
    pub times: Vec<f64>,
    /// Force in ground at each time (N), or with [`Self::pushrim_axle`] its radial,
    /// tangential and lateral (z) components; linear interpolation, held at the ends.
    pub forces: Vec<Vector3<f64>>,
    /// The wheel's axle in ground (m), for a pushrim reaction given as `(R_r, R_t, R_z)`.
    pub pushrim_axle: Option<Vector3<f64>>,
}

impl ExternalForce {
    /// The force at `t`.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let n = self.times.len();
        if n == 1 {
            return self.forces[0];
        }
        let x = t.clamp(self.times[0], self.times[n - 1]);
        let i = self.times.partition_point(|&s| s <= x).clamp(1, n - 1);
        let w = (x - self.times[i - 1]) / (self.times[i] - self.times[i - 1]);
        self.forces[i - 1] * (1.0 - w) + self.forces[i] * w
    }

    /// The force in ground (N) at `t` on the point at `x` (ground, m).
    pub fn in_ground(&self, t: f64, x: &Vector3<f64>) -> Vector3<f64> {
        let f = self.at(t);
        match self.pushrim_axle {
            None => f,
            Some(axle) => {
                let phi = (x.y - axle.y).atan2(x.x - axle.x);
                let (s, c) = phi.sin_cos();
                Vector3::new(f.x * c - f.y * s, f.x * s + f.y * c, f.z)
            }
        }
    }
}

/// A controller with external forces added to its torques (`τ + Σ Jᵢᵀ fᵢ(t)`).
pub struct WithForces {
    /// The controller.
    pub controller: Box<dyn Controller>,
    /// The forces.
    pub forces: Vec<ExternalForce>,
    data: Data<f64>,
    applied: Vec<Vector3<f64>>,
}

impl WithForces {
    /// `controller` with `forces` on `model`.
    pub fn new(model: &Model, controller: Box<dyn Controller>, forces: Vec<ExternalForce>) -> Self {
        let applied = vec![Vector3::zeros(); forces.len()];
        Self { controller, forces, data: Data::new(model), applied }
    }
}

impl Controller for WithForces {
    fn torques(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        self.controller.torques(model, t, q, v, tau);
        forward_kinematics_position(model, &mut self.data, q);
        for (k, f) in self.forces.iter().enumerate() {
            let x = self.data.world_from_body[f.body].transform_point(&f.point);
            let force = f.in_ground(t, &x);
            self.applied[k] = force;
            let j = body_jacobian(model, &mut self.data, f.body, ReferenceFrame::World);
            for (c, out) in tau.iter_mut().enumerate() {
                let w = Vector3::new(j[(0, c)], j[(1, c)], j[(2, c)]);
                let lin = Vector3::new(j[(3, c)], j[(4, c)], j[(5, c)]);
                *out += (lin + w.cross(&x)).dot(&force);
            }
        }
    }

    fn internals(&self) -> Vec<(String, f64)> {
        let mut out = self.controller.internals();
        for (k, f) in self.applied.iter().enumerate() {
            out.extend([("x", f.x), ("y", f.y), ("z", f.z)].map(|(a, v)| (format!("external_{k}_f{a}_N"), v)));
        }
        out
    }
}
