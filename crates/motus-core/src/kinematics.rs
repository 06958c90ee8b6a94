//! Forward kinematics: pose, velocity and acceleration of every body (Featherstone 2008,
//! §3.3: `vᵢ = ⁱX_λ v_λ + S q̇`, `aᵢ = ⁱX_λ a_λ + S q̈ + c_J + vᵢ × v_J`), and of markers.

use crate::data::Data;
use crate::joint::Velocity;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{Motion, Pose};

/// Computes the joint transform, motion subspace, joint velocity and bias of body `i`, and
/// its `parent_from_body` transform.
#[inline(always)]
pub(crate) fn joint_step<T: Real>(model: &Model, data: &mut Data<T>, i: usize, q: &[T], v: &[T]) {
    joint_step_with(model, data, i, q, v, Velocity::With);
}

#[inline(always)]
fn joint_step_with<T: Real>(model: &Model, data: &mut Data<T>, i: usize, q: &[T], v: &[T], velocity: Velocity) {
    let j = &model.joints[i];
    let qj = &q[j.idx_q..j.idx_q + j.nq];
    let vj = &v[j.idx_v..j.idx_v + j.nv];
    let (mut pose, mut vjoint, mut cjoint) = j.model.pose_motion(qj, vj, &mut data.s[j.idx_v..j.idx_v + j.nv], velocity);
    if !j.child_is_identity {
        let body_from_child = Pose::<T>::cast_from(&j.child_placement);
        pose = pose.compose(&body_from_child.inverse());
        for s in &mut data.s[j.idx_v..j.idx_v + j.nv] {
            *s = body_from_child.act_motion(s);
        }
        vjoint = body_from_child.act_motion(&vjoint);
        cjoint = body_from_child.act_motion(&cjoint);
    }
    data.joint_pose[i] = pose;
    data.parent_from_body[i] = if j.placement_rotation_is_identity {
        Pose::new(pose.rotation, pose.translation + crate::spatial::cast3::<T>(&j.placement.translation))
    } else {
        Pose::<T>::cast_from(&j.placement).compose(&pose)
    };
    data.v_joint[i] = vjoint;
    data.c_joint[i] = cjoint;
}

fn check_sizes<T: Real>(model: &Model, q: &[T], v: Option<&[T]>, a: Option<&[T]>) {
    debug_assert_eq!(q.len(), model.nq, "q has the wrong size");
    debug_assert!(v.is_none_or(|v| v.len() == model.nv), "v has the wrong size");
    debug_assert!(a.is_none_or(|a| a.len() == model.nv), "a has the wrong size");
}

/// Body poses in the world frame (`data.world_from_body`) and motion subspaces.
pub fn forward_kinematics_position<T: Real>(model: &Model, data: &mut Data<T>, q: &[T]) {
    check_sizes(model, q, None, None);
    let zeros = std::mem::take(&mut data.zeros_v);
    for i in 0..model.nbodies() {
        joint_step_with(model, data, i, q, &zeros, Velocity::Without);
        data.world_from_body[i] = match model.bodies[i].parent {
            Some(p) => data.world_from_body[p].compose(&data.parent_from_body[i]),
            None => data.parent_from_body[i],
        };
    }
    data.zeros_v = zeros;
}

/// Body poses, velocities `data.v` and accelerations `data.a` (body frame, no gravity).
pub fn forward_kinematics<T: Real>(model: &Model, data: &mut Data<T>, q: &[T], v: &[T], a: &[T]) {
    check_sizes(model, q, Some(v), Some(a));
    for i in 0..model.nbodies() {
        joint_step(model, data, i, q, v);
        let j = &model.joints[i];
        let x = data.parent_from_body[i];
        let (vp, ap, wp) = match model.bodies[i].parent {
            Some(p) => (data.v[p], data.a[p], data.world_from_body[p].compose(&x)),
            None => (Motion::zero(), Motion::zero(), x),
        };
        data.world_from_body[i] = wp;
        let vi = x.inv_act_motion(&vp) + data.v_joint[i];
        let mut ai = x.inv_act_motion(&ap) + data.c_joint[i] + vi.cross_motion(&data.v_joint[i]);
        for k in 0..j.nv {
            ai.add_scaled(&data.s[j.idx_v + k], a[j.idx_v + k]);
        }
        data.v[i] = vi;
        data.a[i] = ai;
    }
}

/// Marker positions, velocities and classical accelerations in the world frame:
/// `ṗ = v_O + ω × r`, `p̈ = a_O + α × r + ω × ṗ` from the body's spatial velocity and
/// acceleration. Call [`forward_kinematics`] first.
pub fn marker_kinematics<T: Real>(model: &Model, data: &mut Data<T>) {
    for (k, m) in model.markers.iter().enumerate() {
        let r = crate::spatial::cast3::<T>(&m.offset);
        match m.body {
            None => {
                data.marker_position[k] = r;
                data.marker_velocity[k] = nalgebra::Vector3::zeros();
                data.marker_acceleration[k] = nalgebra::Vector3::zeros();
            }
            Some(b) => {
                let x = &data.world_from_body[b];
                let v = &data.v[b];
                let a = &data.a[b];
                let vel = v.linear + v.angular.cross(&r);
                let acc = a.linear + a.angular.cross(&r) + v.angular.cross(&vel);
                data.marker_position[k] = x.transform_point(&r);
                data.marker_velocity[k] = x.rotation * vel;
                data.marker_acceleration[k] = x.rotation * acc;
            }
        }
    }
}
