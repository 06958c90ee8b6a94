//! The model the dynamics are traced on: every multi-axis joint ([`AxisChain`]) unrolled into
//! single-axis joints through massless links, Featherstone's form. The generic loop runs
//! faster on one multi-axis joint per body, but straight-line code is shorter when each
//! motion-subspace column is a constant coordinate axis: the folded products `Sᵀ f`, `Iᴬ S`
//! and `Sᵀ Iᴬ S` then keep one term each.

use motus_core::model::{BodySpec, Coordinate, JointKind, JointSpec, Model};
use motus_core::spatial::Pose;
use motus_core::{AxisChain, AxisMotion, JointModel};
use nalgebra::{Matrix3, Vector3};

/// A model with the same coordinates in the same order and, for each of its bodies, the
/// index of that body in the unrolled model.
pub(crate) struct Unrolled {
    /// The unrolled model.
    pub model: Model,
    /// `bodies[i]`: the unrolled index of the original body `i`.
    pub bodies: Vec<usize>,
}

/// `model` with its axis chains unrolled where their axes follow the coordinates' order (so
/// `q` and `v` keep their layout); the model itself when none does.
pub(crate) fn unrolled(model: &Model) -> Unrolled {
    let same = || Unrolled { model: model.clone(), bodies: (0..model.nbodies()).collect() };
    let mut builder = model.to_builder();
    let mut bodies = Vec::with_capacity(builder.bodies.len());
    let mut changed = false;
    for (spec, joint) in std::mem::take(&mut builder.bodies).into_iter().zip(&model.joints) {
        match &joint.model {
            JointModel::Axes(chain) if in_order(chain) => {
                bodies.extend(links(spec, chain));
                changed = true;
            }
            _ => bodies.push(spec),
        }
    }
    if !changed {
        return same();
    }
    builder.bodies = bodies;
    let Ok(unrolled) = builder.compile() else { return same() };
    if unrolled.q_names != model.q_names {
        return same();
    }
    let index: Option<Vec<usize>> = model.bodies.iter().map(|b| unrolled.body_id(&b.name)).collect();
    match index {
        Some(bodies) => Unrolled { model: unrolled, bodies },
        None => same(),
    }
}

fn in_order(chain: &AxisChain) -> bool {
    chain.axes.iter().enumerate().all(|(k, a)| a.coordinate == k)
}

/// The body `spec` on its chain's axes: one massless link per axis but the last, which carries
/// the body with the joint's child placement.
fn links(spec: BodySpec, chain: &AxisChain) -> Vec<BodySpec> {
    let n = chain.axes.len();
    let mut out = Vec::with_capacity(n);
    let mut parent = spec.parent.clone();
    for (k, a) in chain.axes.iter().enumerate() {
        let kind = match a.motion {
            AxisMotion::Rotation => JointKind::Revolute { axis: a.axis },
            AxisMotion::Translation => JointKind::Prismatic { axis: a.axis },
        };
        let coordinates: Vec<Coordinate> = vec![spec.joint.coordinates[a.coordinate].clone()];
        let placement = if k == 0 { spec.joint.placement } else { Pose::identity() };
        if k + 1 == n {
            let joint = JointSpec { name: spec.joint.name.clone(), kind, placement, child_placement: spec.joint.child_placement, coordinates };
            out.push(BodySpec { parent, joint, ..spec });
            break;
        }
        let name = format!("{}__axis{}", spec.name, k + 1);
        out.push(BodySpec {
            name: name.clone(),
            parent,
            mass: 0.0,
            com: Vector3::zeros(),
            inertia_com: Matrix3::zeros(),
            massless: true,
            joint: JointSpec { name: format!("{}__axis{}", spec.joint.name, k + 1), kind, placement, child_placement: Pose::identity(), coordinates },
        });
        parent = name;
    }
    out
}
