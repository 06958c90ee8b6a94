//! # motus-analysis
//!
//! Motion analysis on a [`motus_muscle::Musculoskeletal`] model: inverse kinematics from
//! markers and coordinate tasks ([`ik`]), inverse dynamics with external loads ([`id`]), static optimization ([`so`]).

#![warn(clippy::unwrap_used)]

pub mod id;
pub mod ik;
pub mod so;

pub use id::{ExternalLoad, InverseDynamics};
pub use ik::{CoordinateTask, FrameResult, InverseKinematics, MarkerTask};
pub use so::{allocate, Actuator, AllocationError};
