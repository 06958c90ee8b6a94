//! Inverse dynamics with external loads: the generalized forces
//! `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ Jᵀ f_ext` (RNEA, Featherstone 2008 §5.3), where each
//! external load is a force through a point plus a torque, each expressed in ground or in a
//! body, applied to one body (OpenSim's `ExternalForce`).

use motus_core::{forward_kinematics_position, rnea, BodyId, Data, Force, Model};
use nalgebra::{DVector, Vector3};

/// One external load at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalLoad {
    /// The body it acts on.
    pub body: BodyId,
    /// Frame of `force` and `torque` (ground when `None`).
    pub force_frame: Option<BodyId>,
    /// Frame of `point` (ground when `None`).
    pub point_frame: Option<BodyId>,
    /// Force (N).
    pub force: Vector3<f64>,
    /// Point of application (m).
    pub point: Vector3<f64>,
    /// Torque (N·m).
    pub torque: Vector3<f64>,
}

/// Workspace for inverse dynamics with external loads.
#[derive(Debug, Clone)]
pub struct InverseDynamics {
    data: Data<f64>,
    wrenches: Vec<Force<f64>>,
}

impl InverseDynamics {
    /// A workspace for `model`.
    pub fn new(model: &Model) -> Self {
        Self { data: Data::new(model), wrenches: vec![Force::zero(); model.nbodies()] }
    }

    /// Generalized forces (N·m or N, model velocity order) at `(q, v, a)` under `loads`.
    pub fn solve(&mut self, model: &Model, q: &[f64], v: &[f64], a: &[f64], loads: &[ExternalLoad]) -> &DVector<f64> {
        forward_kinematics_position(model, &mut self.data, q);
        self.wrenches.iter_mut().for_each(|w| *w = Force::zero());
        for load in loads {
            let rot = |frame: Option<BodyId>| frame.map_or(nalgebra::Matrix3::identity(), |b| self.data.world_from_body[b].rotation);
            let force_w = rot(load.force_frame) * load.force;
            let torque_w = rot(load.force_frame) * load.torque;
            let point_w = match load.point_frame {
                Some(b) => self.data.world_from_body[b].transform_point(&load.point),
                None => load.point,
            };
            let x = &self.data.world_from_body[load.body];
            let rt = x.rotation.transpose();
            let f_b = rt * force_w;
            let p_b = rt * (point_w - x.translation);
            self.wrenches[load.body].linear += f_b;
            self.wrenches[load.body].angular += p_b.cross(&f_b) + rt * torque_w;
        }
        rnea(model, &mut self.data, q, v, a, Some(&self.wrenches))
    }
}
