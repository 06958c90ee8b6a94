//! OpenSim's tools run from their own setup files, as OpenSim runs them: scaling,
//! inverse kinematics, inverse dynamics, static optimization, computed muscle control and
//! joint reactions. Each takes a
//! setup path and overrides, reports progress per frame, honours a cancel token, and returns
//! a [`ToolOutcome`] of tables and report lines that the caller writes.

pub mod cmc_tool;
pub mod id_tool;
pub mod ik_tool;
pub mod inputs;
pub mod jr_tool;
pub mod outcome;
pub mod scale_tool;
pub mod so_tool;

pub use cmc_tool::{cmc_tool, CmcOverrides};
pub use id_tool::{inverse_dynamics_tool, IdOverrides};
pub use ik_tool::{inverse_kinematics_tool, BadFrames, IkOverrides};
pub use jr_tool::joint_reaction_tool;
pub use outcome::ToolOutcome;
pub use scale_tool::{scale_tool, ScaleOverrides};
pub use so_tool::{static_optimization_tool, AnalyzeOverrides};
