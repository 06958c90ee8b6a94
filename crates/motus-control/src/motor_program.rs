//! Motor-program playback (Multon et al. 1997 §3.1): recorded joint torques replayed with time and
//! amplitude scaling; the dynamics act as the filter that turns them into a motion.

use crate::controller::Controller;
use motus_core::Model;

/// A recorded torque program.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueProgram {
    /// Sample times (s), increasing.
    pub times: Vec<f64>,
    /// Torques per sample (velocity order).
    pub torques: Vec<Vec<f64>>,
    /// Time scale `s`: the torque at `t` is the recording's at `t / s`.
    pub time_scale: f64,
    /// Amplitude scale.
    pub amplitude: f64,
}

impl Controller for TorqueProgram {
    fn torques(&mut self, _model: &Model, t: f64, _q: &[f64], _v: &[f64], tau: &mut [f64]) {
        let n = self.times.len();
        let x = (t / self.time_scale).clamp(self.times[0], self.times[n - 1]);
        let i = self.times.partition_point(|&s| s <= x).clamp(1, n - 1);
        let w = if n > 1 { (x - self.times[i - 1]) / (self.times[i] - self.times[i - 1]) } else { 0.0 };
        for (j, out) in tau.iter_mut().enumerate() {
            let a = self.torques[i - 1][j];
            let b = self.torques[i.min(n - 1)][j];
            *out = self.amplitude * (a * (1.0 - w) + b * w);
        }
    }
}
