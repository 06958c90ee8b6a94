//! URDF import (through the `urdf-rs` parser). Links become bodies whose frame is the joint
//! frame; a link's `<inertial>` (centre-of-mass frame and inertia) is expressed in link axes;
//! the root link is welded to ground. A link without mass becomes a massless virtual body,
//! except a massless link that only joins two revolute joints at one point (how URDF writes a
//! two- or three-axis joint): it is folded into one multi-axis joint on its child
//! ([`ModelBuilder::fold_massless_links`]), named as the first joint, the coordinates keeping
//! the joints' names. Gravity is `(0, 0, −9.81)`.
//!
//! URDF `rpy` angles are fixed-axis roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`.

use crate::IoError;
use motus_core::spatial::axis_angle;
use motus_core::{BodySpec, Coordinate, CoordinateKind, JointKind, JointSpec, Model, ModelBuilder, Pose};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashSet;
use std::path::Path;

/// Rotation of URDF roll-pitch-yaw angles.
pub fn rpy_to_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    axis_angle(&Vector3::z(), rpy[2]) * axis_angle(&Vector3::y(), rpy[1]) * axis_angle(&Vector3::x(), rpy[0])
}

/// Reads a URDF file.
pub fn read_file(path: &Path) -> Result<Model, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    read_str(&text, path)
}

/// Parses URDF text; `path` is used in messages.
pub fn read_str(text: &str, path: &Path) -> Result<Model, IoError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| IoError::Parse {
        path: path.to_path_buf(),
        line: None,
        message: format!("not a valid URDF document: {e}"),
    })?;
    let mut b = ModelBuilder::new(robot.name.clone());
    let children: HashSet<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    let roots: Vec<&urdf_rs::Link> = robot.links.iter().filter(|l| !children.contains(l.name.as_str())).collect();
    if roots.len() != 1 {
        return Err(IoError::Parse {
            path: path.to_path_buf(),
            line: None,
            message: format!(
                "a URDF needs exactly one root link (a link that is no joint's child), found {}: {:?}",
                roots.len(),
                roots.iter().map(|l| &l.name).collect::<Vec<_>>()
            ),
        });
    }
    let link_spec = |link: &urdf_rs::Link| {
        let i = &link.inertial;
        let r = rpy_to_matrix(i.origin.rpy.0);
        let ic = Matrix3::new(
            i.inertia.ixx, i.inertia.ixy, i.inertia.ixz, i.inertia.ixy, i.inertia.iyy, i.inertia.iyz, i.inertia.ixz,
            i.inertia.iyz, i.inertia.izz,
        );
        let rotated = r * ic * r.transpose();
        let inertia = Matrix3::from_fn(|i, j| rotated[(i.min(j), i.max(j))]);
        let massless = i.mass.value == 0.0 && inertia.abs().max() == 0.0;
        (i.mass.value, Vector3::from(i.origin.xyz.0), inertia, massless)
    };
    let root = roots[0];
    let (mass, com, inertia_com, massless) = link_spec(root);
    b.bodies.push(BodySpec {
        name: root.name.clone(),
        parent: "ground".into(),
        mass,
        com,
        inertia_com,
        massless,
        joint: JointSpec { name: format!("{}_ground", root.name), kind: JointKind::Weld, placement: Pose::identity(), child_placement: Pose::identity(), coordinates: vec![] },
    });
    for j in &robot.joints {
        let el = format!("/robot/joint[name={}]", j.name);
        let link = robot.links.iter().find(|l| l.name == j.child.link).ok_or_else(|| IoError::Parse {
            path: path.to_path_buf(),
            line: None,
            message: format!("{el}: child link '{}' is not defined", j.child.link),
        })?;
        let axis = Vector3::from(j.axis.xyz.0);
        let range = [j.limit.lower, j.limit.upper];
        let coordinate = |kind| {
            let mut c = Coordinate::new(j.name.clone(), kind);
            if range[0] < range[1] {
                c.range = range;
            }
            c
        };
        let (kind, coordinates) = match j.joint_type {
            urdf_rs::JointType::Revolute => (JointKind::Revolute { axis }, vec![coordinate(CoordinateKind::Rotational)]),
            urdf_rs::JointType::Continuous => {
                (JointKind::Revolute { axis }, vec![Coordinate::new(j.name.clone(), CoordinateKind::Rotational)])
            }
            urdf_rs::JointType::Prismatic => (JointKind::Prismatic { axis }, vec![coordinate(CoordinateKind::Translational)]),
            urdf_rs::JointType::Fixed => (JointKind::Weld, vec![]),
            urdf_rs::JointType::Floating => (JointKind::Free, vec![]),
            urdf_rs::JointType::Spherical => (JointKind::Spherical, vec![]),
            urdf_rs::JointType::Planar => {
                if (axis - Vector3::z()).norm() > 1e-12 {
                    return Err(IoError::Unsupported {
                        path: path.to_path_buf(),
                        element: el,
                        message: "planar joints are supported with axis 0 0 1 only".into(),
                    });
                }
                let names = ["x", "y", "rz"];
                let kinds = [CoordinateKind::Translational, CoordinateKind::Translational, CoordinateKind::Rotational];
                (JointKind::Planar, names.iter().zip(kinds).map(|(n, k)| Coordinate::new(format!("{}_{n}", j.name), k)).collect())
            }
        };
        let (mass, com, inertia_com, massless) = link_spec(link);
        b.bodies.push(BodySpec {
            name: link.name.clone(),
            parent: j.parent.link.clone(),
            mass,
            com,
            inertia_com,
            massless,
            joint: JointSpec {
                name: j.name.clone(),
                kind,
                placement: Pose::new(rpy_to_matrix(j.origin.rpy.0), Vector3::from(j.origin.xyz.0)),
                child_placement: Pose::identity(),
                coordinates,
            },
        });
    }
    b.fold_massless_links();
    b.compile().map_err(|source| IoError::Model { path: path.to_path_buf(), line: None, source })
}
