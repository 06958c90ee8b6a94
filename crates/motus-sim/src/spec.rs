//! The experiment file (TOML): what a virtual experiment runs, as plain data. Paths are
//! relative to the experiment file's folder; angles are in degrees; everything else is SI.
//!
//! [`crate::Experiment`] validates a spec against its model and runs it; a spec can also be
//! built in code and given to [`crate::Experiment::new`].

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A whole experiment file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// `builtin:NAME`, or a `.osim`, `.toml` or `.urdf` file.
    pub model: String,
    /// Simulated time (s).
    pub duration: f64,
    /// Control rate (Hz); torques are held between control instants.
    #[serde(default = "default_rate")]
    pub control_rate: f64,
    /// Integrator step (s; the largest step for Dormand-Prince).
    #[serde(default = "default_step")]
    pub step: f64,
    /// Integrator between control instants.
    #[serde(default)]
    pub integrator: IntegratorSpec,
    /// Relative and absolute tolerance of Dormand-Prince.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Results folder.
    #[serde(default = "default_output")]
    pub output: PathBuf,
    /// Initial coordinates and speeds (deg, deg/s, m, m/s).
    #[serde(default)]
    pub initial: Initial,
    /// The controller pattern.
    pub controller: ControllerSpec,
    /// Closed loops and contacts, added to the model's own.
    #[serde(default)]
    pub constraints: Vec<ConstraintSpec>,
    /// How constraints are enforced (Lagrange multipliers with Baumgarte stabilization by
    /// default).
    pub enforcement: Option<EnforcementSpec>,
    /// Forces applied at body points.
    #[serde(default)]
    pub external_forces: Vec<ForceSpec>,
    /// The model's own muscles along the motion.
    pub muscles: Option<MuscleSpec>,
    /// The six-muscle arm stage of Rusta et al. 2023 after the run.
    pub six_muscle_arm: Option<SixMuscleArmSpec>,
}

/// The muscle stage of Rusta et al. 2023 (eqs. 42-45) after the run, on a two-coordinate
/// (shoulder, elbow flexion) model: `parameters` names a file of the six muscles'
/// attachments (eq. 1), PCSAs and Hill parameters.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SixMuscleArmSpec {
    /// The parameter file.
    pub parameters: PathBuf,
}

/// Muscle quantities in the state database (models with muscles): lengths and lengthening
/// speeds along the motion, and, with `static_optimization`, the activations and forces that
/// produce the applied joint torques (Rusta et al. 2023 §2.7.2), with a reserve actuator per
/// coordinate so that torques the muscles cannot make show up.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleSpec {
    /// Activations and forces by static optimization at every instant.
    #[serde(default)]
    pub static_optimization: bool,
    /// The muscles make the torques: demand → static optimization → excitations →
    /// activation dynamics → forces (+ reserves).
    #[serde(default)]
    pub drive: bool,
    /// Reserve actuator strength (N·m or N per unit control).
    #[serde(default = "default_reserve")]
    pub reserve: f64,
}

/// The integrator between control instants: fixed steps of `step`, or adaptive
/// Dormand-Prince 5(4) with relative and absolute `tolerance`, steps of at most `step`.
#[derive(Debug, Deserialize, Serialize, Default, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorSpec {
    /// Classical Runge-Kutta 4.
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler.
    SemiImplicitEuler,
    /// Adaptive Dormand-Prince 5(4).
    DormandPrince,
}

/// A closed loop or contact.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ConstraintSpec {
    /// A body point stays on a plane `n·x = offset` (offset: from the start).
    PointOnPlane {
        /// The body.
        body: String,
        /// The point in the body frame (m).
        point: [f64; 3],
        /// The plane's normal in the world frame.
        normal: [f64; 3],
        /// The plane's offset along the normal (m).
        offset: Option<f64>,
    },
    /// A body point stays at another body's point, or where it starts.
    PointToPoint {
        /// The body.
        body: String,
        /// The point in the body frame (m).
        point: [f64; 3],
        /// The other body (the world when absent).
        other_body: Option<String>,
        /// The point on the other body (m).
        other_point: Option<[f64; 3]>,
    },
    /// A body point stays on an ellipsoid fixed in the world.
    PointOnEllipsoid {
        /// The body.
        body: String,
        /// The point in the body frame (m).
        point: [f64; 3],
        /// The centre (m); by default such that the point starts on the first axis.
        center: Option<[f64; 3]>,
        /// The semi-axes (m).
        radii: [f64; 3],
        /// The axes' orientation, X-Y-Z angles (deg).
        #[serde(default)]
        rotation_deg: [f64; 3],
    },
    /// `dependent = ratio · independent + offset`.
    Coupler {
        /// The driven coordinate.
        dependent: String,
        /// The driving coordinate.
        independent: String,
        /// The ratio.
        ratio: f64,
        /// The offset (deg or m).
        #[serde(default)]
        offset: f64,
    },
}

/// How constraints are enforced.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum EnforcementSpec {
    /// Lagrange multipliers with Baumgarte stabilization gains α, β (1/s).
    Lagrange {
        /// Velocity gain.
        #[serde(default = "baumgarte")]
        alpha: f64,
        /// Position gain.
        #[serde(default = "baumgarte")]
        beta: f64,
    },
    /// A spring-damper penalty.
    Penalty {
        /// Stiffness (N/m).
        stiffness: f64,
        /// Damping (N·s/m).
        damping: f64,
    },
}

/// A force in the world frame at a body point: constant, or sampled from a file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSpec {
    /// The body.
    pub body: String,
    /// The point in the body frame (m).
    pub point: [f64; 3],
    /// A constant force (N).
    pub force: Option<[f64; 3]>,
    /// A table of forces over time (N).
    pub file: Option<PathBuf>,
    /// The file's three force columns.
    #[serde(default = "fxyz")]
    pub columns: [String; 3],
    /// The force is a pushrim reaction (radial, tangential, axial) about this wheel axle
    /// (Rusta et al. 2023 eqs. 30-32).
    pub pushrim_axle: Option<[f64; 3]>,
}

/// Initial coordinates and speeds by name (deg or m; deg/s or m/s).
#[derive(Debug, Clone, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Coordinates.
    #[serde(default)]
    pub q: BTreeMap<String, f64>,
    /// Speeds.
    #[serde(default)]
    pub v: BTreeMap<String, f64>,
}

/// One gain for every coordinate, or one per named coordinate.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Gains {
    /// The same value everywhere.
    All(f64),
    /// Per coordinate (others 0).
    Each(BTreeMap<String, f64>),
}

/// A reference motion.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(untagged, deny_unknown_fields)]
pub enum ReferenceSpec {
    /// Hold `to`, or move there from the initial posture on a minimum-jerk profile.
    Target {
        /// Targets by coordinate (deg or m).
        to: BTreeMap<String, f64>,
        /// Start of the motion (s).
        start: Option<f64>,
        /// Duration of the motion (s).
        duration: Option<f64>,
    },
    /// Recorded angles played back.
    File {
        /// The motion file.
        file: PathBuf,
        /// Time scaling.
        #[serde(default = "one")]
        time_scale: f64,
        /// Amplitude scaling.
        #[serde(default = "one")]
        amplitude: f64,
    },
}

/// A controller pattern (Multon et al. 1997 §3; the NMPC of Rusta et al. 2023).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Computed torque with critically damped error dynamics of natural frequency `omega`.
    ComputedTorque {
        /// Natural frequency (rad/s).
        omega: f64,
        /// The reference.
        reference: ReferenceSpec,
    },
    /// PID servoing per coordinate.
    Pid {
        /// Proportional gains.
        kp: Option<Gains>,
        /// Derivative gains.
        kd: Option<Gains>,
        /// Integral gains.
        ki: Option<Gains>,
        /// Gains scaled by each joint's inertia instead.
        omega: Option<f64>,
        /// The reference.
        reference: ReferenceSpec,
        /// The stable PD of Tan, Liu & Turk 2011.
        #[serde(default)]
        stable: bool,
    },
    /// Discrete LQR scheduled over postures.
    Lqr {
        /// Operating postures (deg or m).
        postures: Vec<BTreeMap<String, f64>>,
        /// State weight on coordinates.
        q_weight: f64,
        /// State weight on speeds.
        v_weight: f64,
        /// Control weight.
        r_weight: f64,
    },
    /// A motor program: recorded torques played back.
    TorqueProgram {
        /// The torque file.
        file: PathBuf,
        /// Time scaling.
        #[serde(default = "one")]
        time_scale: f64,
        /// Amplitude scaling.
        #[serde(default = "one")]
        amplitude: f64,
    },
    /// A marker driven to a goal by inverse kinematics with a secondary task.
    KinematicTask {
        /// The marker.
        marker: String,
        /// The goal (m, world frame).
        goal: [f64; 3],
        /// Start of the motion (s).
        start: f64,
        /// Duration (s).
        duration: f64,
        /// The secondary task in the null space.
        #[serde(default)]
        criterion: Option<String>,
        /// Task-space gain (1/s).
        omega: Option<f64>,
    },
    /// Constraint-based control of a contact point.
    Contact {
        /// The body.
        body: String,
        /// The point in the body frame (m).
        point: [f64; 3],
        /// The goal (m).
        goal: [f64; 3],
        /// Natural frequency (rad/s).
        omega: f64,
    },
    /// Nonlinear model predictive control by Levenberg-Marquardt (Rusta et al. 2023).
    Nmpc {
        /// The reference.
        reference: ReferenceSpec,
        /// Prediction horizon (steps).
        horizon: usize,
        /// Prediction step (s).
        step: f64,
        /// Torque bounds (N·m).
        torque_bounds: Gains,
    },
    /// No actuation.
    None,
}

impl ControllerSpec {
    /// The pattern's name, as people say it.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::ComputedTorque { .. } => "computed torque",
            ControllerSpec::Pid { .. } => "PID",
            ControllerSpec::Lqr { .. } => "scheduled LQR",
            ControllerSpec::TorqueProgram { .. } => "torque program",
            ControllerSpec::KinematicTask { .. } => "kinematic task",
            ControllerSpec::Contact { .. } => "contact point",
            ControllerSpec::Nmpc { .. } => "NMPC",
            ControllerSpec::None => "no controller",
        }
    }

    /// The reference it tracks, for the patterns that track one.
    pub fn reference(&self) -> Option<&ReferenceSpec> {
        match self {
            ControllerSpec::ComputedTorque { reference, .. } | ControllerSpec::Pid { reference, .. } | ControllerSpec::Nmpc { reference, .. } => Some(reference),
            _ => None,
        }
    }
}

fn default_tolerance() -> f64 {
    1e-8
}
fn default_reserve() -> f64 {
    1.0
}
fn baumgarte() -> f64 {
    20.0
}
fn fxyz() -> [String; 3] {
    ["fx".into(), "fy".into(), "fz".into()]
}
fn default_rate() -> f64 {
    1000.0
}
fn default_step() -> f64 {
    2.5e-4
}
fn default_output() -> PathBuf {
    PathBuf::from("results")
}
fn one() -> f64 {
    1.0
}
