//! # motus-analysis
//!
//! Motion analysis on a [`motus_muscle::Musculoskeletal`] model: inverse kinematics from
//! markers and coordinate tasks ([`ik`]), inverse dynamics with external loads ([`id`]) from filtered, spline-differentiated coordinates ([`trajectory`]), static optimization ([`so`]) and Rusta et al. 2023's six-muscle stage ([`six_muscle_arm`]), joint reaction loads ([`jr`]), DLT camera calibration and 3-D reconstruction ([`dlt`]), the sandboxed model script of
//! derived points, vectors and rigid elements ([`script`]), consistent positions and velocities
//! in natural coordinates ([`natural`]).

#![warn(clippy::unwrap_used)]

pub mod anthropometry;
pub mod cmc;
pub mod compamm;
pub mod dlt;
pub mod id;
pub mod ik;
pub mod jr;
pub mod natural;
pub mod pipeline;
pub mod script;
pub mod six_muscle_arm;
pub mod so;
pub mod tools;
pub mod trajectory;

pub use dlt::{calibrate, reconstruct, Calibration, Camera, DltError, Reconstruction};
pub use id::{ExternalLoad, ExternalLoadTrajectory, InverseDynamics, SampledVector};
pub use ik::{CoordinateTask, FrameResult, InverseKinematics, MarkerTask};
pub use jr::{ExpressedIn, JointReactions, Reaction, ReactionError, ReactionRequest};
pub use six_muscle_arm::{SixMuscleArm, SixMuscleFrame, SixMuscleWorkspace};
pub use so::{allocate, allocate_power, Actuator, ActuatorKind, AllocationError, Allocator, IdealActuator, StaticOptimization, StaticOptimizationFrame, StaticOptimizationOptions};
pub use trajectory::{CoordinateTrajectories, Lowpass, TrajectoryError};
