//! PID servoing per coordinate, with the derivative on the measurement (seed 000 §3.3):
//! `τ = k_p (θ_d − θ) − k_d θ̇ + k_i ∫ (θ_d − θ) dt`.

use crate::controller::Controller;
use crate::reference::Reference;
use motus_core::Model;

/// A PID controller on every velocity index (models whose `q` and `v` match, no quaternions).
#[derive(Debug, Clone)]
pub struct Pid {
    /// Proportional gains (N·m/rad or N/m).
    pub kp: Vec<f64>,
    /// Derivative gains (N·m·s/rad).
    pub kd: Vec<f64>,
    /// Integral gains (N·m/(rad·s)).
    pub ki: Vec<f64>,
    /// The desired trajectory.
    pub reference: Reference,
    integral: Vec<f64>,
    last_t: Option<f64>,
    desired: (Vec<f64>, Vec<f64>, Vec<f64>),
}

impl Pid {
    /// A PID with these gains tracking `reference`.
    pub fn new(kp: Vec<f64>, kd: Vec<f64>, ki: Vec<f64>, reference: Reference) -> Self {
        let n = kp.len();
        Self { kp, kd, ki, reference, integral: vec![0.0; n], last_t: None, desired: (vec![0.0; n], vec![0.0; n], vec![0.0; n]) }
    }

    /// Gains scaled by each joint's inertia `Mₖₖ` at `q` (at least 1e-3 kg·m²): natural
    /// frequency `omega` (rad/s), critical damping, and integral action `kᵢ = 2 k_p` for gravity.
    pub fn scaled_by_inertia(model: &Model, q: &[f64], omega: f64, reference: Reference) -> Self {
        let mut data = motus_core::Data::new(model);
        let mass = motus_core::crba(model, &mut data, q);
        let inertia: Vec<f64> = (0..model.nv).map(|k| mass[(k, k)].max(1e-3)).collect();
        let kp: Vec<f64> = inertia.iter().map(|i| omega * omega * i).collect();
        let kd = inertia.iter().map(|i| 2.0 * omega * i).collect();
        let ki = kp.iter().map(|k| 2.0 * k).collect();
        Self::new(kp, kd, ki, reference)
    }
}

impl Controller for Pid {
    fn torques(&mut self, _model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]) {
        let (qd, vd, ad) = (&mut self.desired.0, &mut self.desired.1, &mut self.desired.2);
        self.reference.at(t, qd, vd, ad);
        let dt = self.last_t.map_or(0.0, |l| t - l);
        self.last_t = Some(t);
        for j in 0..tau.len() {
            let e = qd[j] - q[j];
            self.integral[j] += e * dt;
            tau[j] = self.kp[j] * e - self.kd[j] * v[j] + self.ki[j] * self.integral[j];
        }
    }

    fn internals(&self) -> Vec<(String, f64)> {
        self.integral.iter().enumerate().map(|(j, x)| (format!("integral_{j}"), *x)).collect()
    }
}
