//! Computed-torque control (inverse dynamics servoing, Craig 2005 §10.5):
//! `τ = M(q)(q̈_d + k_d (q̇_d − q̇) + k_p (q_d − q)) + h(q, q̇)` by one RNEA call, so that the
//! tracking error obeys `ë + k_d ė + k_p e = 0` whatever the model.

use crate::controller::Controller;
use crate::reference::Reference;
use motus_core::{rnea, Data, Model};

/// A computed-torque controller.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    /// Stiffness of the error dynamics (1/s²), per coordinate.
    pub kp: Vec<f64>,
    /// Damping of the error dynamics (1/s), per coordinate.
    pub kd: Vec<f64>,
    /// The desired trajectory.
    pub reference: Reference,
    data: Data<f64>,
    desired: (Vec<f64>, Vec<f64>, Vec<f64>),
    command: Vec<f64>,
}

impl ComputedTorque {
    /// Gains for a critically damped error with natural frequency `omega` (rad/s):
    /// `k_p = ω²`, `k_d = 2ω`.
    pub fn critically_damped(model: &Model, omega: f64, reference: Reference) -> Self {
        let n = model.nv;
        Self::new(model, vec![omega * omega; n], vec![2.0 * omega; n], reference)
    }

    /// A controller with these gains.
    pub fn new(model: &Model, kp: Vec<f64>, kd: Vec<f64>, reference: Reference) -> Self {
        let n = model.nv;
        Self { kp, kd, reference, data: Data::new(model), desired: (vec![0.0; n], vec![0.0; n], vec![0.0; n]), command: vec![0.0; n] }
    }
}

impl Controller for ComputedTorque {
    fn torques(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let (qd, vd, ad) = (&mut self.desired.0, &mut self.desired.1, &mut self.desired.2);
        self.reference.at(t, qd, vd, ad);
        for j in 0..model.nv {
            self.command[j] = ad[j] + self.kd[j] * (vd[j] - v[j]) + self.kp[j] * (qd[j] - q[j]);
        }
        tau.copy_from_slice(rnea(model, &mut self.data, q, v, &self.command, None).as_slice());
    }

    fn internals(&self) -> Vec<(String, f64)> {
        self.desired.0.iter().enumerate().map(|(j, x)| (format!("desired_{j}"), *x)).collect()
    }
}
