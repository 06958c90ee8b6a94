//! The states of muscles with activation dynamics, as OpenSim's equilibrium muscles carry
//! them: the activation `a` (first-order dynamics, Thelen 2003 eq. 1 with OpenSim's time
//! constants) and, for an elastic tendon, the fiber length `lᴹ`, whose rate comes from the
//! equilibrium of fiber and tendon forces through the inverse force-velocity curve (Thelen
//! 2003 eqs. 6-7; Millard et al. 2013 with fiber damping). A rigid tendon has the activation
//! alone. The fiber length stops at the model's minimum fiber length while shortening.

use motus_muscle::force::activation_rate;
use motus_muscle::{Muscle, MuscleCurves, MuscleError, MuscleKind};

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
/// objective. A path shorter than the tendon gives zero. With `opensim_pennation`, a
/// Millard muscle's `cos α` is taken at the normalized fiber length `lᴹ/l₀ᴹ` (in metres), as
/// OpenSim 4.6's `calcActiveFiberForceAlongTendon` does.
pub fn rigid_tendon_active_force(m: &Muscle, length: f64, speed: f64, opensim_pennation: bool) -> f64 {
    let Ok(s) = m.rigid_tendon(1.0, length, speed) else { return 0.0 };
    let cos = if opensim_pennation && m.kind == MuscleKind::Millard2012 {
        let width = m.optimal_fiber_length * m.pennation_angle_at_optimal.sin();
        (1.0 - (width / (s.fiber_length / m.optimal_fiber_length)).min(1.0).powi(2)).sqrt()
    } else {
        s.pennation_angle.cos()
    };
    m.max_isometric_force * s.active_force_length * s.force_velocity * cos
}

#[cfg(test)]
mod tests {
    use super::*;
    use motus_muscle::millard::MillardCurves;
    use motus_muscle::{GeometryPath, MuscleKind};

    fn muscle(kind: MuscleKind, curves: MuscleCurves) -> Muscle {
        Muscle {
            name: "test".into(),
            kind,
            curves,
            source_type: kind.type_name().into(),
            path: GeometryPath::default(),
            max_isometric_force: 1000.0,
            optimal_fiber_length: 0.1,
            tendon_slack_length: 0.2,
            pennation_angle_at_optimal: 0.3,
            max_contraction_velocity: 10.0,
            activation_time_constant: 0.01,
            deactivation_time_constant: 0.04,
            minimum_activation: 0.01,
            rigid_tendon: false,
        }
    }

    /// Held at a constant length and excitation, the states settle where the activation
    /// equals the excitation and the fiber is at the static equilibrium of fiber and tendon.
    #[test]
    fn states_settle_at_static_equilibrium() {
        for m in [muscle(MuscleKind::Thelen2003, MuscleCurves::THELEN_DEFAULT), muscle(MuscleKind::Millard2012, MuscleCurves::Millard2012(MillardCurves::default()))] {
            let (length, excitation) = (0.31, 0.4);
            let lmin = minimum_fiber_length(&m);
            let mut s = [0.0; 2];
            initial_states(&m, 0.05, length, &mut s).unwrap();
            let mut solver = motus_core::OdeSolver::new(2, 1e-10, 1e-12, 0.01);
            solver.integrate(0.0, 1.5, &mut s, |_, y, dy| force_and_rates(&m, lmin, y, length, 0.0, excitation, dy).map(|_| ())).unwrap();
            let expected = m.static_equilibrium(excitation, length).unwrap();
            assert!((s[0] - excitation).abs() < 1e-8, "{:?}: activation {}", m.kind, s[0]);
            assert!((s[1] - expected.fiber_length).abs() < 1e-7, "{:?}: fiber {} against {}", m.kind, s[1], expected.fiber_length);
            let force = tendon_force(&m, lmin, &s, length, 0.0).unwrap();
            assert!((force - expected.tendon_force).abs() < 1e-3, "{:?}: force {force} against {}", m.kind, expected.tendon_force);
        }
    }

    /// A rigid-tendon muscle's only state is its activation, whose rate is Thelen's eq. 1.
    #[test]
    fn rigid_tendons_carry_the_activation_alone() {
        let mut m = muscle(MuscleKind::Thelen2003, MuscleCurves::THELEN_DEFAULT);
        m.rigid_tendon = true;
        assert_eq!(MuscleLayout::new(std::slice::from_ref(&m)).len(), 1);
        let mut rate = [0.0];
        let force = force_and_rates(&m, minimum_fiber_length(&m), &[0.2], 0.3, 0.0, 1.0, &mut rate).unwrap();
        assert!((rate[0] - (1.0 - 0.2) / (0.01 * (0.5 + 1.5 * 0.2))).abs() < 1e-12);
        assert!((force - m.rigid_tendon(0.2, 0.3, 0.0).unwrap().tendon_force).abs() < 1e-12);
    }
}
