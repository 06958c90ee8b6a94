//! The controller interface.

use motus_core::Model;

/// A controller: joint torques from the time and the state, called at the control rate.
pub trait Controller {
    /// Writes the torques (velocity order, N·m or N) for time `t` and state `(q, v)`.
    fn torques(&mut self, model: &Model, t: f64, q: &[f64], v: &[f64], tau: &mut [f64]);

    /// Names and values of internal signals to record (errors, integrals, targets).
    fn internals(&self) -> Vec<(String, f64)> {
        vec![]
    }
}
