//! [`Data`]: the preallocated workspace that every algorithm writes into. Allocate it once
//! per model with [`Data::new`] and reuse it; no algorithm allocates.

use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{ArticulatedInertia, Force, Inertia, Motion, Pose};
use nalgebra::{DMatrix, DVector, Vector3};

/// Workspace for one model, generic over the scalar (`f64` or a dual number).
#[derive(Debug, Clone)]
pub struct Data<T: Real> {
    /// Joint transforms `joint_frame_from_body` (the joint's motion composed with the inverse
    /// child placement), len nbodies; written by every kinematic pass.
    pub joint_pose: Vec<Pose<T>>,
    /// `parent_from_body` = placement · joint transform, len nbodies; written by every pass.
    pub parent_from_body: Vec<Pose<T>>,
    /// `world_from_body`, len nbodies; written by forward kinematics, CRBA and Jacobians.
    pub world_from_body: Vec<Pose<T>>,
    /// Motion subspace columns in the body frame, len nv; written by every pass.
    pub s: Vec<Motion<T>>,
    /// Joint velocity `S q̇` in the body frame, len nbodies.
    pub v_joint: Vec<Motion<T>>,
    /// Joint bias `Ṡ q̇` in the body frame, len nbodies (ABA stores the world-frame
    /// `X c_J + v × X v_J` here).
    pub c_joint: Vec<Motion<T>>,
    /// Body spatial velocities in the body frame, len nbodies; written by forward kinematics
    /// and RNEA.
    pub v: Vec<Motion<T>>,
    /// Body spatial accelerations in the body frame, without gravity, len nbodies; written by
    /// forward kinematics.
    pub a: Vec<Motion<T>>,
    /// Body spatial velocities in the world frame (at the world origin), len nbodies; written
    /// by ABA.
    pub v_world: Vec<Motion<T>>,
    /// Body spatial accelerations in the world frame including the gravity field (`a − g`),
    /// len nbodies; written by ABA.
    pub a_world: Vec<Motion<T>>,
    /// Body accelerations including the gravity field (`a − g`), len nbodies; written by RNEA.
    pub a_gf: Vec<Motion<T>>,
    /// Body forces in the body frame, len nbodies; written by RNEA (net joint wrench
    /// transmitted from the parent after the backward pass).
    pub f: Vec<Force<T>>,
    /// Joint torques, len nv; written by [`rnea`](crate::rnea::rnea).
    pub tau: DVector<T>,
    /// Nonlinear effects `C(q, v) v + g(q)`, len nv; written by
    /// [`nonlinear_effects`](crate::rnea::nonlinear_effects).
    pub nle: DVector<T>,
    /// Generalized gravity `g(q)`, len nv; written by
    /// [`generalized_gravity`](crate::rnea::generalized_gravity).
    pub g: DVector<T>,
    /// Joint accelerations, len nv; written by [`aba`](crate::aba::aba).
    pub ddq: DVector<T>,
    /// Joint-space inertia matrix, nv × nv, both triangles; written by
    /// [`crba`](crate::crba::crba).
    pub mass_matrix: DMatrix<T>,
    /// Composite rigid-body inertias in the world frame, len nbodies; written by CRBA.
    pub composite: Vec<Inertia<T>>,
    /// Motion subspace columns in the world frame (at the world origin), len nv; written by
    /// CRBA, ABA and the analytic derivatives.
    pub s_world: Vec<Motion<T>>,
    /// `Iᶜ S` per degree of freedom in the world frame, len nv; written by CRBA.
    pub f_crb: Vec<Force<T>>,
    /// Articulated-body inertias in the world frame, len nbodies; written by ABA.
    pub ia: Vec<ArticulatedInertia<T>>,
    /// Articulated bias forces in the world frame, len nbodies; written by ABA.
    pub pa: Vec<Force<T>>,
    /// `U = Iᴬ S` columns in the world frame, len nv; written by ABA.
    pub u_cols: Vec<Force<T>>,
    /// `u = τ − Sᵀ pᴬ`, len nv; written by ABA.
    pub u: Vec<T>,
    /// `D⁻¹ = (Sᵀ Iᴬ S)⁻¹` per body, row-major nv_i × nv_i in a 6 × 6 block; written by ABA.
    pub d_inv: Vec<[T; 36]>,
    /// Body or frame Jacobian, 6 × nv, rows `[ω; v]`; written by
    /// [`body_jacobian`](crate::jacobian::body_jacobian).
    pub jacobian: DMatrix<T>,
    /// Centre-of-mass Jacobian, 3 × nv; written by [`com_jacobian`](crate::com::com_jacobian).
    pub com_jacobian: DMatrix<T>,
    /// Subtree masses, len nbodies; written by the centre-of-mass functions.
    pub subtree_mass: Vec<T>,
    /// Subtree centres of mass in the world frame, len nbodies; written by the
    /// centre-of-mass functions.
    pub subtree_com: Vec<Vector3<T>>,
    /// Marker positions in the world frame, len nmarkers; written by
    /// [`marker_kinematics`](crate::kinematics::marker_kinematics).
    pub marker_position: Vec<Vector3<T>>,
    /// Marker velocities in the world frame, len nmarkers.
    pub marker_velocity: Vec<Vector3<T>>,
    /// Marker accelerations in the world frame, len nmarkers.
    pub marker_acceleration: Vec<Vector3<T>>,
    /// Zeros, len nv, used where an algorithm needs a null velocity or acceleration.
    pub zeros_v: Vec<T>,
}

impl<T: Real> Data<T> {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.nbodies();
        let nv = model.nv;
        let nm = model.markers.len();
        Self {
            joint_pose: vec![Pose::identity(); nb],
            parent_from_body: vec![Pose::identity(); nb],
            world_from_body: vec![Pose::identity(); nb],
            s: vec![Motion::zero(); nv],
            v_joint: vec![Motion::zero(); nb],
            c_joint: vec![Motion::zero(); nb],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            v_world: vec![Motion::zero(); nb],
            a_world: vec![Motion::zero(); nb],
            a_gf: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            tau: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            g: DVector::zeros(nv),
            ddq: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            composite: vec![Inertia::zero(); nb],
            s_world: vec![Motion::zero(); nv],
            f_crb: vec![Force::zero(); nv],
            ia: vec![ArticulatedInertia::zero(); nb],
            pa: vec![Force::zero(); nb],
            u_cols: vec![Force::zero(); nv],
            u: vec![T::zero(); nv],
            d_inv: vec![[T::zero(); 36]; nb],
            jacobian: DMatrix::zeros(6, nv),
            com_jacobian: DMatrix::zeros(3, nv),
            subtree_mass: vec![T::zero(); nb],
            subtree_com: vec![Vector3::zeros(); nb],
            marker_position: vec![Vector3::zeros(); nm],
            marker_velocity: vec![Vector3::zeros(); nm],
            marker_acceleration: vec![Vector3::zeros(); nm],
            zeros_v: vec![T::zero(); nv],
        }
    }

    /// Heap bytes held by this workspace (buffers only).
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        let nb = self.v.len();
        let nv = self.tau.len();
        let nm = self.marker_position.len();
        nb * (3 * size_of::<Pose<T>>()
            + 8 * size_of::<Motion<T>>()
            + 2 * size_of::<Force<T>>()
            + size_of::<Inertia<T>>()
            + size_of::<ArticulatedInertia<T>>()
            + size_of::<[T; 36]>()
            + size_of::<T>()
            + size_of::<Vector3<T>>())
            + nv * (2 * size_of::<Motion<T>>() + 2 * size_of::<Force<T>>() + 6 * size_of::<T>())
            + (nv * nv + 9 * nv) * size_of::<T>()
            + nm * 3 * size_of::<Vector3<T>>()
    }
}
