//! # motus-sim
//!
//! The application layer every front-end shares (the `motus` CLI, the studio, Python):
//!
//! | what | type | result |
//! |---|---|---|
//! | a virtual experiment (Multon et al. 1997 §3; Rusta et al. 2023) | [`Experiment`] | [`Outcome`]: a [`StateDatabase`] and result files |
//! | orders in natural language (Multon et al. 1997 §4) | [`Session`] | a [`Reply`] per order: plan, answers, outcome |
//! | the state database | [`StateDatabase`] | named channels with units, `.sto`/CSV files |
//! | an HTML report of a results folder | [`report::write_report`] | one self-contained HTML file |
//! | every reader on raw bytes (fuzzing) | [`readers::Reader`] | a value or a located error |
//!
//! Long calls take a [`Progress`] sink and a [`Cancel`] token: a cancelled call stops
//! within one control instant and returns what it had.

#![warn(clippy::unwrap_used)]

mod assemble;
pub mod database;
pub mod eval;
pub mod experiment;
pub mod free_motion;
pub mod model_info;
mod muscle_drive;
mod muscle_stage;
pub mod plots;
pub mod readers;
pub mod report;
pub mod session;
mod six_muscle_arm;
pub mod spec;
pub mod sweep;
mod sweep_db;

pub use database::{Channel, Group, StateDatabase};
pub use experiment::{Experiment, Outcome};
pub use motus_core::{Cancel, Progress, Silent};
pub use session::{Controllers, Reply, Session, StepReport};
pub use spec::ExperimentSpec;
