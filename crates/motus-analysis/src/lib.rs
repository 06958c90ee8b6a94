//! # motus-analysis
//!
//! Motion analysis on a [`motus_muscle::Musculoskeletal`] model: inverse kinematics from
//! markers and coordinate tasks ([`ik`]), inverse dynamics with external loads ([`id`]).

#![warn(clippy::unwrap_used)]

pub mod id;
pub mod ik;

pub use id::{ExternalLoad, InverseDynamics};
pub use ik::{CoordinateTask, FrameResult, InverseKinematics, MarkerTask};
