//! # motus-analysis
//!
//! Motion analysis on a [`motus_muscle::Musculoskeletal`] model: inverse kinematics from
//! markers and coordinate tasks ([`ik`]).

#![warn(clippy::unwrap_used)]

pub mod ik;

pub use ik::{CoordinateTask, FrameResult, InverseKinematics, MarkerTask};
