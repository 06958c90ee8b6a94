//! # motus-core
//!
//! Rigid-body dynamics for human models, in Featherstone's spatial-vector formulation
//! (R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008).
//!
//! A [`Model`] is immutable; a [`Data`] workspace is allocated once per model and reused, and
//! every algorithm is a free function `algo(&model, &mut data, q, v, …)` writing its result
//! into a documented `data` field:
//!
//! | stage | function | result |
//! |---|---|---|
//! | 1. poses | [`forward_kinematics_position`] | `data.world_from_body` |
//! | 2. velocities, accelerations | [`forward_kinematics`], [`marker_kinematics`] | `data.v`, `data.a`, `data.marker_*` |
//! | 3. Jacobians | [`body_jacobian`], [`com_jacobian`] | `data.jacobian`, `data.com_jacobian` |
//! | 4. inverse dynamics | [`rnea()`], [`nonlinear_effects`], [`generalized_gravity`] | `data.tau`, `data.nle`, `data.g` |
//! | 5. mass matrix | [`crba()`] | `data.mass_matrix` |
//! | 6. forward dynamics | [`aba()`] | `data.ddq` |
//! | 7. derivatives | [`DynamicsDerivatives`] | `∂τ/∂q`, `∂τ/∂v`, `∂a/∂q`, `∂a/∂v`, `∂a/∂τ` |
//! | 8. time integration | [`Simulator`] | the state `[q; v]` |
//!
//! Algorithms are generic over the scalar ([`Real`]: `f64` or `num_dual::Dual64`), so
//! derivatives come from forward-mode automatic differentiation.
//!
//! ```
//! use motus_core::{models, Data, rnea};
//! let model = models::arm2();
//! let mut data = Data::<f64>::new(&model);
//! let q = [0.3, 0.5];
//! let tau = rnea(&model, &mut data, &q, &[0.0; 2], &[0.0; 2], None);
//! assert!(tau[0] > 0.0); // holding the arm forward against gravity
//! ```

#![warn(clippy::unwrap_used)]

pub mod aba;
pub mod com;
pub mod constraints;
pub mod crba;
pub mod data;
pub mod derivatives;
pub mod format;
pub mod function;
pub mod integrate;
pub mod jacobian;
pub mod joint;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod models;
pub mod progress;
pub mod rnea;
pub mod scalar;
pub mod simulation_error;
pub mod spatial;

pub use aba::{aba, DynamicsError};
pub use com::{center_of_mass, centroidal_angular_momentum, com_jacobian, kinetic_energy, momentum, potential_energy};
pub use constraints::{Constraint, ConstraintSet, Enforcement};
pub use crba::crba;
pub use data::Data;
pub use derivatives::DynamicsDerivatives;
pub use function::{FmmSpline, Function, FunctionError, NaturalCubicSpline};
pub use integrate::{Integrator, OdeSolver, SimulationStats, Simulator};
pub use simulation_error::SimulationError;
pub use progress::{Cancel, Progress, Silent};
pub use jacobian::{body_jacobian, jacobian_time_variation_times_v, ReferenceFrame};
pub use joint::{AxisChain, AxisMotion, ChainAxis, CustomJoint, JointModel, TransformAxis};
pub use kinematics::{forward_kinematics, forward_kinematics_position, marker_kinematics};
pub use model::{Body, BodyId, BodySpec, Coordinate, CoordinateKind, Joint, JointKind, JointSpec, Marker, Model, ModelBuilder, ModelError};
pub use rnea::{generalized_gravity, nonlinear_effects, rnea};
pub use scalar::Real;
pub use spatial::{Force, Inertia, Motion, Pose};
