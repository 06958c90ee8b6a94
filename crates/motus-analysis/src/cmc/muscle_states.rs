//! The states of muscles with activation dynamics, as OpenSim's equilibrium muscles carry
//! them: the activation `a` (first-order dynamics, Thelen 2003 eq. 1 with OpenSim's time
//! constants) and, for an elastic tendon, the fiber length `lᴹ`, whose rate comes from the
//! equilibrium of fiber and tendon forces through the inverse force-velocity curve (Thelen
//! 2003 eqs. 6-7; Millard et al. 2013 with fiber damping). A rigid tendon has the activation
//! alone. The fiber length stops at the model's minimum fiber length while shortening.

use motus_muscle::force::activation_rate;
use motus_muscle::{Muscle, MuscleCurves, MuscleError};

/// The largest pennation angle of OpenSim's fixed-width pennation model, `acos(0.1)`.
const MAXIMUM_PENNATION_COS: f64 = 0.1;

/// Where each muscle's states sit in a state vector: its activation, then its fiber length
/// when the tendon is elastic.
#[derive(Debug, Clone)]
pub struct MuscleLayout {
    offsets: Vec<usize>,
    elastic: Vec<bool>,
    minimum_fiber_length: Vec<f64>,
    len: usize,
}

impl MuscleLayout {
    /// The layout of `muscles`' states.
    pub fn new(muscles: &[Muscle]) -> Self {
        let mut offsets = vec![];
        let mut len = 0;
        for m in muscles {
            offsets.push(len);
            len += if m.rigid_tendon { 1 } else { 2 };
        }
        Self { offsets, elastic: muscles.iter().map(|m| !m.rigid_tendon).collect(), minimum_fiber_length: muscles.iter().map(minimum_fiber_length).collect(), len }
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no states.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The states of muscle `k` within `z`.
    pub fn of<'z>(&self, z: &'z [f64], k: usize) -> &'z [f64] {
        let o = self.offsets[k];
        &z[o..o + if self.elastic[k] { 2 } else { 1 }]
    }

    /// The mutable states of muscle `k` within `z`.
    pub fn of_mut<'z>(&self, z: &'z mut [f64], k: usize) -> &'z mut [f64] {
        let o = self.offsets[k];
        &mut z[o..o + if self.elastic[k] { 2 } else { 1 }]
    }

    /// The minimum fiber length of muscle `k` (m).
    pub fn minimum_fiber_length(&self, k: usize) -> f64 {
        self.minimum_fiber_length[k]
    }
}

/// The shortest fiber OpenSim's muscle allows: the fiber at the largest pennation angle and,
/// for Millard's model, the end of the active force-length curve.
pub fn minimum_fiber_length(m: &Muscle) -> f64 {
    let width = m.optimal_fiber_length * m.pennation_angle_at_optimal.sin();
    let pennated = width / (1.0 - MAXIMUM_PENNATION_COS * MAXIMUM_PENNATION_COS).sqrt();
    let active = match m.curves {
        MuscleCurves::Millard2012(c) => c.active.min_norm_active_fiber_length * m.optimal_fiber_length,
        _ => 0.01 * m.optimal_fiber_length,
    };
    pennated.max(active).max(1e-9)
}

/// The tendon force (N) of muscle `m` with states `s` at path length `length` (m) and
/// lengthening speed `speed` (m/s), and the states' rates under `excitation` into `rates`.
pub fn force_and_rates(m: &Muscle, minimum_fiber_length: f64, s: &[f64], length: f64, speed: f64, excitation: f64, rates: &mut [f64]) -> Result<f64, MuscleError> {
    let a = s[0].clamp(m.minimum_activation, 1.0);
    rates[0] = activation_rate(excitation, s[0], m.activation_time_constant, m.deactivation_time_constant, m.minimum_activation);
    if m.rigid_tendon {
        return Ok(m.rigid_tendon(a, length, speed)?.tendon_force);
    }
    let fiber_length = s[1].max(minimum_fiber_length);
    let state = m.equilibrium_velocity(a, fiber_length, length)?;
    rates[1] = if s[1] <= minimum_fiber_length && state.fiber_velocity < 0.0 { 0.0 } else { state.fiber_velocity };
    Ok(state.tendon_force)
}

/// The tendon force (N) of muscle `m` with states `s` at path length `length` (m) and
/// lengthening speed `speed` (m/s).
pub fn tendon_force(m: &Muscle, minimum_fiber_length: f64, s: &[f64], length: f64, speed: f64) -> Result<f64, MuscleError> {
    let mut rates = [0.0; 2];
    force_and_rates(m, minimum_fiber_length, s, length, speed, 0.0, &mut rates[..s.len()])
}

/// Initial states of muscle `m` at activation `activation` and path length `length` (m): the
/// fiber length at static equilibrium for an elastic tendon.
pub fn initial_states(m: &Muscle, activation: f64, length: f64, out: &mut [f64]) -> Result<(), MuscleError> {
    out[0] = activation;
    if !m.rigid_tendon {
        out[1] = m.static_equilibrium(activation, length)?.fiber_length.max(minimum_fiber_length(m));
    }
    Ok(())
}

/// The active fiber force (N) at full activation with a rigid tendon, `F₀ f_L f_V cos α`,
/// at path length `length` (m) and speed `speed` (m/s): OpenSim's
/// `calcInextensibleTendonActiveFiberForce`, which scales a muscle's force in CMC's
/// objective. A path shorter than the tendon gives zero.
pub fn rigid_tendon_active_force(m: &Muscle, length: f64, speed: f64) -> f64 {
    match m.rigid_tendon(1.0, length, speed) {
        Ok(s) => m.max_isometric_force * s.active_force_length * s.force_velocity * s.pennation_angle.cos(),
        Err(_) => 0.0,
    }
}
