//! Body Jacobians `J(q)` with `v_body = J q̇`, and the velocity-product term `J̇ q̇`.

use crate::data::Data;
use crate::model::{BodyId, Model};
use crate::scalar::Real;
use nalgebra::DMatrix;

/// The frame in which a Jacobian or a spatial velocity is expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReferenceFrame {
    /// Body frame: twist of the body at its origin, body axes.
    Local,
    /// World frame: twist at the world origin, world axes.
    World,
    /// Velocity of the body origin, world axes.
    LocalWorldAligned,
}

/// Jacobian of body `body` (6 × nv, rows `[ω; v]`) in `data.jacobian`. Call
/// [`forward_kinematics_position`](crate::kinematics::forward_kinematics_position) (or any
/// full kinematic pass) first. Columns of joints not supporting the body are zero.
pub fn body_jacobian<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    body: BodyId,
    frame: ReferenceFrame,
) -> &'d DMatrix<T> {
    data.jacobian.fill(T::zero());
    let target = data.world_from_body[body];
    let mut b = Some(body);
    while let Some(i) = b {
        let j = &model.joints[i];
        for k in 0..j.nv {
            let col = j.idx_v + k;
            let world = data.world_from_body[i].act_motion(&data.s[col]);
            let m = match frame {
                ReferenceFrame::World => world,
                ReferenceFrame::Local => target.inv_act_motion(&world),
                ReferenceFrame::LocalWorldAligned => crate::spatial::Motion::new(
                    world.angular,
                    world.linear + world.angular.cross(&target.translation),
                ),
            };
            for r in 0..3 {
                data.jacobian[(r, col)] = m.angular[r];
                data.jacobian[(r + 3, col)] = m.linear[r];
            }
        }
        b = model.bodies[i].parent;
    }
    &data.jacobian
}

/// `J̇(q, q̇) q̇` for body `body` in `frame`: the body's acceleration when `q̈ = 0`, without
/// gravity. For `Local` and `World` it is the spatial acceleration; for `LocalWorldAligned`
/// it is `[ω̇; p̈]` with `p̈` the classical acceleration of the body origin. Runs forward
/// kinematics.
pub fn jacobian_time_variation_times_v<T: Real>(
    model: &Model,
    data: &mut Data<T>,
    q: &[T],
    v: &[T],
    body: BodyId,
    frame: ReferenceFrame,
) -> crate::spatial::Motion<T> {
    let zeros = std::mem::take(&mut data.zeros_v);
    crate::kinematics::forward_kinematics(model, data, q, v, &zeros);
    data.zeros_v = zeros;
    let a = data.a[body];
    let x = data.world_from_body[body];
    match frame {
        ReferenceFrame::Local => a,
        ReferenceFrame::World => x.act_motion(&a),
        ReferenceFrame::LocalWorldAligned => {
            let vb = data.v[body];
            crate::spatial::Motion::new(
                x.rotation * a.angular,
                x.rotation * (a.linear + vb.angular.cross(&vb.linear)),
            )
        }
    }
}
