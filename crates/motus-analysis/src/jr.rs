//! Joint reaction loads: the force and moment a joint transmits between its parent and child
//! bodies when given muscle tensions, actuator forces and external loads act (OpenSim's
//! `JointReaction` analysis, Steele et al. 2012).
//!
//! Per instant: the applied loads become body wrenches (muscle tensions at their path and
//! wrap points, point and torque actuators, external loads) and mobility forces (coordinate
//! actuators, and the coordinate dependence of moving path points); forward dynamics (ABA)
//! gives the accelerations they produce; the recursive Newton-Euler backward pass then gives
//! the spatial force `f_i` each joint transmits to its child (Featherstone 2008, §5.3), which
//! is moved to the joint frame, and for the parent side negated and moved to the parent
//! frame.

use crate::id::{add_load, ExternalLoad, InverseDynamics};
use crate::so::{ActuatorKind, IdealActuator};
use motus_core::{aba, forward_kinematics_position, rnea, BodyId, Data, Force, Model};
use motus_muscle::{MomentArms, Musculoskeletal, PathError, PointForce};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Frame in which a reaction is expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExpressedIn {
    /// Ground.
    Ground,
    /// A body's frame.
    Body(BodyId),
}

/// One requested reaction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReactionRequest {
    /// The joint, by its child body (joints are indexed by child body).
    pub joint: BodyId,
    /// The load on the child (at the joint's child frame) or on the parent (at its parent
    /// frame).
    pub on_child: bool,
    /// Frame of the force, moment and point.
    pub expressed_in: ExpressedIn,
}

/// A reaction: force (N), moment (N·m) about `point`, and `point` (m), all in the requested
/// frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reaction {
    /// Force.
    pub force: Vector3<f64>,
    /// Moment about `point`.
    pub moment: Vector3<f64>,
    /// The joint frame origin on the loaded body.
    pub point: Vector3<f64>,
}

/// Why reactions cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReactionError {
    /// A muscle path failed.
    #[error(transparent)]
    Path(#[from] PathError),
    /// Forward dynamics failed (singular mass matrix).
    #[error("forward dynamics: {0}")]
    Dynamics(String),
    /// Inputs of the wrong size.
    #[error("{0}")]
    BadInput(String),
}

/// Workspace for joint reactions on one model.
#[derive(Debug)]
pub struct JointReactions {
    data: Data<f64>,
    geometry: MomentArms,
    id: InverseDynamics,
    arms: DMatrix<f64>,
    point_forces: Vec<PointForce>,
    wrenches: Vec<Force<f64>>,
    point_wrenches: Vec<Force<f64>>,
    tau: Vec<f64>,
}

impl JointReactions {
    /// A workspace for `system`.
    pub fn new(system: &Musculoskeletal) -> Self {
        let m = &system.model;
        Self {
            data: Data::new(m),
            geometry: MomentArms::new(system),
            id: InverseDynamics::new(m),
            arms: DMatrix::zeros(system.muscles.len(), m.nv),
            point_forces: vec![],
            wrenches: vec![Force::zero(); m.nbodies()],
            point_wrenches: vec![Force::zero(); m.nbodies()],
            tau: vec![0.0; m.nv],
        }
    }

    /// Reactions at `(q, v)` with muscle `tensions` (N, one per muscle), `actuator_forces`
    /// (N or N·m, one per entry of `actuators`) and external `loads`; one result per request.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        system: &Musculoskeletal,
        actuators: &[IdealActuator],
        q: &[f64],
        v: &[f64],
        tensions: &[f64],
        actuator_forces: &[f64],
        loads: &[ExternalLoad],
        requests: &[ReactionRequest],
    ) -> Result<Vec<Reaction>, ReactionError> {
        let m = &system.model;
        if tensions.len() != system.muscles.len() || actuator_forces.len() != actuators.len() {
            return Err(ReactionError::BadInput(format!(
                "expected {} muscle tensions and {} actuator forces, got {} and {}",
                system.muscles.len(),
                actuators.len(),
                tensions.len(),
                actuator_forces.len()
            )));
        }
        forward_kinematics_position(m, &mut self.data, q);
        self.wrenches.iter_mut().for_each(|w| *w = Force::zero());
        self.point_wrenches.iter_mut().for_each(|w| *w = Force::zero());
        self.tau.iter_mut().for_each(|t| *t = 0.0);
        for load in loads {
            add_load(&self.data, load, &mut self.wrenches);
        }
        for (a, &f) in actuators.iter().zip(actuator_forces) {
            let control = f / a.optimal_force;
            match &a.kind {
                ActuatorKind::Coordinate(k) => self.tau[*k] += f,
                ActuatorKind::Point { body, point, point_in_ground, direction, force_in_ground } => add_load(
                    &self.data,
                    &ExternalLoad {
                        body: *body,
                        force_frame: (!force_in_ground).then_some(*body),
                        point_frame: (!point_in_ground).then_some(*body),
                        force: direction * (control * a.optimal_force),
                        point: *point,
                        torque: Vector3::zeros(),
                    },
                    &mut self.wrenches,
                ),
                ActuatorKind::Torque { body_a, body_b, axis, in_ground } => {
                    let torque = axis * (control * a.optimal_force);
                    let frame = (!in_ground).then_some(*body_a);
                    for (body, t) in [(Some(*body_a), torque), (*body_b, -torque)] {
                        if let Some(body) = body {
                            let load = ExternalLoad { body, force_frame: frame, point_frame: None, force: Vector3::zeros(), point: Vector3::zeros(), torque: t };
                            add_load(&self.data, &load, &mut self.wrenches);
                        }
                    }
                }
            }
        }
        // Muscles: point forces on bodies, plus whatever of `tension · r` they do not
        // account for (moving path points) as mobility forces.
        self.geometry.lengths_and_tension_moment_arms(system, q, None, &mut self.arms)?;
        for (k, &tension) in tensions.iter().enumerate() {
            if tension == 0.0 {
                continue;
            }
            self.geometry.point_forces(system, k, q, tension, &mut self.point_forces)?;
            for pf in &self.point_forces {
                let Some(body) = pf.body else { continue };
                let load = ExternalLoad { body, force_frame: None, point_frame: None, force: pf.force, point: pf.point, torque: Vector3::zeros() };
                add_load(&self.data, &load, &mut self.point_wrenches);
            }
            for (c, t) in self.tau.iter_mut().enumerate() {
                *t += tension * self.arms[(k, c)];
            }
        }
        let zero = vec![0.0; m.nv];
        let rest = self.id.solve(m, q, &zero, &zero, &[]).as_slice().to_vec();
        let loaded = rnea(m, &mut self.data, q, &zero, &zero, Some(&self.point_wrenches)).as_slice().to_vec();
        for (c, t) in self.tau.iter_mut().enumerate() {
            // The point forces' generalized force Jᵀf = rest − loaded is applied as wrenches.
            *t -= rest[c] - loaded[c];
        }
        for (w, p) in self.wrenches.iter_mut().zip(&self.point_wrenches) {
            *w += *p;
        }
        let a = aba(m, &mut self.data, q, v, &self.tau, Some(&self.wrenches)).map_err(|e| ReactionError::Dynamics(e.to_string()))?.as_slice().to_vec();
        rnea(m, &mut self.data, q, v, &a, Some(&self.wrenches));
        Ok(requests.iter().map(|r| self.reaction(m, r)).collect())
    }

    fn reaction(&self, m: &Model, r: &ReactionRequest) -> Reaction {
        let c = r.joint;
        let joint = &m.joints[c];
        let world_c = &self.data.world_from_body[c];
        let f = &self.data.f[c];
        let force_w = world_c.rotation * f.linear;
        let origin_w = world_c.translation;
        let moment_origin_w = world_c.rotation * f.angular;
        let child_point = world_c.transform_point(&joint.child_placement.translation);
        let (force, moment, point) = if r.on_child {
            (force_w, moment_origin_w + (origin_w - child_point).cross(&force_w), child_point)
        } else {
            let parent_point = match m.bodies[c].parent {
                Some(p) => self.data.world_from_body[p].transform_point(&joint.placement.translation),
                None => joint.placement.translation,
            };
            (-force_w, -(moment_origin_w + (origin_w - parent_point).cross(&force_w)), parent_point)
        };
        let (rotation, origin) = match r.expressed_in {
            ExpressedIn::Ground => (Matrix3::identity(), Vector3::zeros()),
            ExpressedIn::Body(b) => (self.data.world_from_body[b].rotation, self.data.world_from_body[b].translation),
        };
        let rt = rotation.transpose();
        Reaction { force: rt * force, moment: rt * moment, point: rt * (point - origin) }
    }
}
