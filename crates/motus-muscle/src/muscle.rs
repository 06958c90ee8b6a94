//! Muscles and path actuators as read from a model: their path and Hill-type parameters.

use crate::path::GeometryPath;

/// The force model family of a muscle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MuscleKind {
    /// Thelen (2003), J Biomech Eng 125:70-77.
    Thelen2003,
    /// Millard et al. (2013), J Biomech Eng 135:021005 (OpenSim's Millard2012EquilibriumMuscle).
    Millard2012,
    /// De Groote et al. (2016), Ann Biomed Eng 44:2922-2936.
    DeGroote2016,
}

impl MuscleKind {
    /// The OpenSim element name.
    pub fn type_name(&self) -> &'static str {
        match self {
            MuscleKind::Thelen2003 => "Thelen2003Muscle",
            MuscleKind::Millard2012 => "Millard2012EquilibriumMuscle",
            MuscleKind::DeGroote2016 => "DeGrooteFregly2016Muscle",
        }
    }
}

/// A muscle-tendon unit: its path and the parameters common to Hill-type models.
#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    /// Name, unique in the model.
    pub name: String,
    /// Force model.
    pub kind: MuscleKind,
    /// The element type in the source file (differs from `kind` when mapped to the closest
    /// supported model).
    pub source_type: String,
    /// Path from origin to insertion.
    pub path: GeometryPath,
    /// Maximum isometric force F₀ (N).
    pub max_isometric_force: f64,
    /// Optimal fiber length l₀ᴹ (m).
    pub optimal_fiber_length: f64,
    /// Tendon slack length lₛᵀ (m).
    pub tendon_slack_length: f64,
    /// Pennation angle at optimal fiber length (rad).
    pub pennation_angle_at_optimal: f64,
    /// Maximum contraction velocity (optimal fiber lengths per second).
    pub max_contraction_velocity: f64,
    /// Activation time constant (s).
    pub activation_time_constant: f64,
    /// Deactivation time constant (s).
    pub deactivation_time_constant: f64,
}
