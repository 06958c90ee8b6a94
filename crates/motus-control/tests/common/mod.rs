//! Models shared by the tests.

/// A planar three-link arm (redundant for a 2-D point task), links 0.3 m, 1 kg, tip marker.
pub fn three_link() -> motus_core::Model {
    use motus_core::{BodySpec, Coordinate, CoordinateKind, JointKind, JointSpec, ModelBuilder, Pose};
    use nalgebra::{Matrix3, Vector3};
    let mut b = ModelBuilder::new("three_link");
    b.gravity = Vector3::new(0.0, -9.81, 0.0);
    for k in 0..3 {
        let mut c = Coordinate::new(format!("q{k}"), CoordinateKind::Rotational);
        c.range = [-2.5, 2.5];
        b.bodies.push(BodySpec {
            name: format!("link{k}"),
            parent: if k == 0 { "ground".into() } else { format!("link{}", k - 1) },
            mass: 1.0,
            com: Vector3::new(0.0, -0.15, 0.0),
            inertia_com: Matrix3::from_diagonal(&Vector3::new(0.0075, 0.001, 0.0075)),
            massless: false,
            joint: JointSpec {
                name: format!("j{k}"),
                kind: JointKind::Revolute { axis: Vector3::z() },
                placement: if k == 0 { Pose::identity() } else { Pose::new(Matrix3::identity(), Vector3::new(0.0, -0.3, 0.0)) },
                child_placement: Pose::identity(),
                coordinates: vec![c],
            },
        });
    }
    b.markers.push(("tip".into(), "link2".into(), Vector3::new(0.0, -0.3, 0.0)));
    b.compile().unwrap()
}
