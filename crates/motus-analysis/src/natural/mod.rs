//! Natural coordinates (the COMPAMM paper; García de Jalón & Bayo 1994): consistent point positions
//! on rods ([`rods`]), and a full multibody mechanism of points and unit vectors with
//! revolute, Cardan and floating joints ([`mechanism`]), its kinematic simulation and inverse
//! dynamics with Lagrange multipliers ([`solve`], [`dynamics`]), and the whole the COMPAMM paper
//! analysis from measured trajectories ([`analysis`]), frames with missing points solved by
//! least squares over the entities present ([`gaps`]).

pub mod analysis;
pub mod dynamics;
pub mod gaps;
pub mod mechanism;
pub mod rods;
pub mod solve;

pub use dynamics::{add_external_loads, dynamic_residual, element_states, joint_loads, ElementState, ExternalLoad, JointLoad};
pub use mechanism::{BodySpec, Channel, Dir, Element, ElementInertia, ElementSpec, Joint, JointKind, JointSpec, Mechanism, MechanismError, MechanismSpec};
pub use rods::{consistent_positions, consistent_velocities, NaturalError, Rod};
pub use solve::{KinematicsError, Workspace};
