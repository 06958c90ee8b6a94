//! Why a simulation stopped early: divergence, a step-size collapse, a violated constraint,
//! singular dynamics, or the caller's cancel.

use crate::aba::DynamicsError;

/// Why a simulation stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulationError {
    /// The state became NaN or infinite.
    #[error("at t = {time:.6} s the state of '{coordinate}' is not finite")]
    NotFinite {
        /// Time (s).
        time: f64,
        /// Name of the first non-finite entry.
        coordinate: String,
    },
    /// The adaptive step fell below its floor.
    #[error("at t = {time:.6} s the step size fell to {step:.3e} s (stiff or singular dynamics)")]
    StepSizeUnderflow {
        /// Time (s).
        time: f64,
        /// The step (s).
        step: f64,
    },
    /// A constraint drifted beyond its tolerance.
    #[error("at t = {time:.6} s the constraint {constraint} is violated by {violation:.3e} (tolerance {tolerance:.1e}): the constraints conflict, or the motion diverges faster than their stabilization follows")]
    ConstraintFailure {
        /// Time (s).
        time: f64,
        /// Which constraint, e.g. `point_on_ellipsoid on 'scapula'`.
        constraint: String,
        /// Its violation `|Φ|` (m, rad, or dimensionless for the ellipsoid).
        violation: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The caller cancelled the run.
    #[error("cancelled at t = {time:.6} s")]
    Cancelled {
        /// Time of the last completed instant (s).
        time: f64,
    },
    /// Forward dynamics failed.
    #[error("at t = {time:.6} s: {source}")]
    Dynamics {
        /// Time (s).
        time: f64,
        /// Cause.
        source: DynamicsError,
    },
}

