//! # motus-control
//!
//! The controller design patterns of Multon et al. 1997 (§3) for virtual experiments: every controller
//! turns the time and state into joint torques through [`Controller`], and
//! [`simulate`] runs one in closed loop with the multibody dynamics at a control rate
//! (zero-order hold), recording a state database.
//!
//! - closed loops and contacts ([`motus_core::constraints`]) enforced during [`simulate_constrained`].
//! - [`reference`]: desired trajectories (constant, minimum-jerk, sampled with time and
//!   amplitude scaling).
//! - [`motor_program`]: playback of recorded torques, which the dynamics filter into a motion.
//! - [`pid`]: `τ = k_p(θ_d − θ) − k_d θ̇ + k_i ∫(θ_d − θ)dt` per coordinate.
//! - [`computed_torque`]: `τ = M(q)(q̈_d + k_d ė + k_p e) + h(q, q̇)`, which makes the error
//!   obey `ë + k_d ė + k_p e = 0`.
//! - [`kinematic_task`]: a marker on a Cartesian path by the damped pseudo-inverse, with a
//!   secondary criterion (joint-limit comfort, minimum torque change) in the null space.
//! - [`contact`]: a virtual contact point driven to a goal as a constraint (Gauss's
//!   principle), reporting the joint torques `Jᵀλ` that produce the constrained motion.
//! - [`external`]: force profiles at body points (e.g. a pushrim reaction) added as `Jᵀf`.
//! - [`nmpc`]: Rusta et al. 2023's nonlinear model predictive control of joint angles by bounded
//!   Levenberg-Marquardt (eqs. 35-41).
//! - [`lqr`]: discrete LQR (H2) gains on linearizations `(A, B)` from the dynamics
//!   derivatives at operating points, scheduled by the nearest operating point.

#![warn(clippy::unwrap_used)]

pub mod computed_torque;
pub mod contact;
pub mod controller;
pub mod external;
pub mod kinematic_task;
pub mod lqr;
pub mod motor_program;
pub mod nmpc;
pub mod pid;
pub mod reference;
pub mod simulate;

pub use computed_torque::ComputedTorque;
pub use motus_core::{Constraint, ConstraintSet, Enforcement};
pub use contact::ContactPoint;
pub use kinematic_task::{Criterion, KinematicTask};
pub use controller::Controller;
pub use external::{ExternalForce, WithForces};
pub use lqr::{dlqr, linearize, Lqr, LqrError, OperatingPoint};
pub use motor_program::TorqueProgram;
pub use nmpc::Nmpc;
pub use pid::Pid;
pub use reference::Reference;
pub use simulate::{simulate, simulate_constrained, simulate_with_progress, Record, SimulationOptions};
