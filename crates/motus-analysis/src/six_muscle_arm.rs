//! Rusta et al. 2023's muscle stage (§2.7.2): at each instant, the six muscle forces of the sagittal
//! arm minimizing `½ Σ fᵢ²` (eq. 42) subject to `T = −W(θ) F` (eq. 43, `W = ∂l/∂θ` from the
//! lengths of eq. 1) and `0 ≤ fᵢ ≤ σ_max PCSAᵢ` (eq. 44): the quadratic program of eq. 45
//! (`P = I`, `Q = 0`), solved by Clarabel's interior-point method. The activations follow by
//! inverting the visco-elastic Hill law (eqs. 9-12) at each muscle's contraction speed
//! `vᵢ = −Σⱼ Wⱼᵢ θ̇ⱼ`: `α = (f + p c₀ v) / (p (1 − c v) f₀)`, with `f₀ = σ_max PCSA`.

use crate::so::{Actuator, AllocationError, Allocator};
use motus_muscle::paper_models::{SixMuscleGeometry, ViscoHill};

/// The six-muscle arm of Rusta et al. 2023: the attachments of eq. 1 and one Hill law per muscle
/// (AD, PD, PM, LBB, LOTB, LATB), each with `max_force = σ_max · PCSA`.
#[derive(Debug, Clone, PartialEq)]
pub struct SixMuscleArm {
    /// Attachments and upper-arm length (eq. 1).
    pub geometry: SixMuscleGeometry,
    /// Hill laws in the order of [`SixMuscleGeometry::MUSCLES`].
    pub muscles: [ViscoHill; 6],
}

/// One solved instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixMuscleFrame {
    /// Muscle forces `f` (N).
    pub forces: [f64; 6],
    /// Activations `α`, clamped to `[0, 1]`.
    pub activations: [f64; 6],
    /// Contraction (shortening) speeds `v` (m/s).
    pub speeds: [f64; 6],
    /// Largest `|T + W F|` (N·m).
    pub residual: f64,
}

/// The reusable workspace of [`SixMuscleArm::solve`]: the QP solver and its six columns.
#[derive(Debug, Default)]
pub struct SixMuscleWorkspace {
    allocator: Allocator,
    columns: Vec<Actuator>,
}

impl SixMuscleArm {
    /// Muscle forces and activations at angles `theta`, angular speeds `theta_dot` (rad,
    /// rad/s) for the joint torques `torque` (N·m), in `work`.
    pub fn solve(&self, work: &mut SixMuscleWorkspace, theta: [f64; 2], theta_dot: [f64; 2], torque: [f64; 2]) -> Result<SixMuscleFrame, AllocationError> {
        let w = self.geometry.w(theta);
        work.columns.resize_with(6, || Actuator { column: vec![0.0; 2], weight: 1.0, bounds: [0.0, 0.0] });
        for (i, a) in work.columns.iter_mut().enumerate() {
            a.column.copy_from_slice(&[-w[0][i], -w[1][i]]);
            a.bounds = [0.0, self.muscles[i].max_force];
        }
        let solution = work.allocator.solve(&work.columns, &torque)?;
        let mut frame = SixMuscleFrame { forces: [0.0; 6], activations: [0.0; 6], speeds: [0.0; 6], residual: 0.0 };
        for i in 0..6 {
            let (f, hill) = (solution[i].clamp(0.0, self.muscles[i].max_force), &self.muscles[i]);
            let v = -(w[0][i] * theta_dot[0] + w[1][i] * theta_dot[1]);
            let p = hill.p(v);
            let active = p * (1.0 - hill.c(v) * v) * hill.max_force;
            frame.forces[i] = f;
            frame.speeds[i] = v;
            frame.activations[i] = if active > 0.0 { ((f + p * hill.viscosity * v) / active).clamp(0.0, 1.0) } else { 1.0 };
        }
        let made = self.geometry.torques(theta, frame.forces);
        frame.residual = (made[0] - torque[0]).abs().max((made[1] - torque[1]).abs());
        Ok(frame)
    }
}
