//! A joint child frame offset on the body (OpenSim's child `PhysicalOffsetFrame`) gives the
//! same dynamics as the model whose body frames are the joint child frames, with inertias,
//! centres of mass, markers and child joint placements re-expressed.

mod common;
use common::{max_abs_diff, random_q, Rng};
use motus_core::spatial::rotation_xyz_body;
use motus_core::{
    crba, forward_kinematics, marker_kinematics, rnea, BodySpec, Coordinate, CoordinateKind, Data, JointKind, JointSpec,
    Model, ModelBuilder, Pose,
};
use nalgebra::{Matrix3, Vector3};

struct Link {
    kind: JointKind,
    coords: Vec<&'static str>,
    placement: Pose<f64>,
    child: Pose<f64>,
}

fn build(links: &[Link], re_express: bool) -> Model {
    let mut b = ModelBuilder::new(if re_express { "re_expressed" } else { "offsets" });
    let inertia = Matrix3::new(0.05, 0.004, -0.002, 0.004, 0.07, 0.001, -0.002, 0.001, 0.04);
    for (k, link) in links.iter().enumerate() {
        let com = Vector3::new(0.03, -0.12, 0.02 * k as f64);
        let marker = Vector3::new(0.05, -0.2, 0.01);
        // Frame change: C = joint child frame, B = body frame, child = B_from_C.
        let c_from_b = link.child.inverse();
        let parent_fix = if k == 0 || !re_express { Pose::identity() } else { links[k - 1].child.inverse() };
        let (com, inertia_com, placement, child, marker) = if re_express {
            (
                c_from_b.transform_point(&com),
                c_from_b.rotation * inertia * c_from_b.rotation.transpose(),
                parent_fix.compose(&link.placement),
                Pose::identity(),
                c_from_b.transform_point(&marker),
            )
        } else {
            (com, inertia, link.placement, link.child, marker)
        };
        b.bodies.push(BodySpec {
            name: format!("b{k}"),
            parent: if k == 0 { "ground".into() } else { format!("b{}", k - 1) },
            mass: 2.0 + k as f64,
            com,
            inertia_com,
            massless: false,
            joint: JointSpec {
                name: format!("j{k}"),
                kind: link.kind.clone(),
                placement,
                child_placement: child,
                coordinates: link.coords.iter().map(|c| Coordinate::new(*c, CoordinateKind::Rotational)).collect(),
            },
        });
        b.markers.push((format!("m{k}"), format!("b{k}"), marker));
    }
    b.compile().unwrap()
}

#[test]
fn child_offsets_equal_re_expressed_bodies() {
    let offset = |a: [f64; 3], t: [f64; 3]| Pose::new(rotation_xyz_body(&a), Vector3::from(t));
    let links = vec![
        Link { kind: JointKind::Free, coords: vec![], placement: offset([0.1, 0.0, 0.2], [0.0, 0.0, 1.0]), child: offset([0.3, -0.2, 0.5], [0.01, 0.05, -0.02]) },
        Link { kind: JointKind::Revolute { axis: Vector3::z() }, coords: vec!["r1"], placement: offset([0.0, 0.4, 0.0], [0.0, -0.3, 0.0]), child: offset([-0.2, 0.1, 0.0], [0.0, 0.02, 0.03]) },
        Link { kind: JointKind::Spherical, coords: vec![], placement: offset([0.2, 0.0, -0.1], [0.02, -0.25, 0.0]), child: offset([0.0, 0.0, 0.9], [0.0, 0.1, 0.0]) },
        Link { kind: JointKind::Universal { axis1: Vector3::x(), axis2: Vector3::y() }, coords: vec!["u1", "u2"], placement: offset([0.0, 0.0, 0.0], [0.0, -0.2, 0.0]), child: offset([0.5, 0.5, 0.0], [0.03, 0.0, 0.0]) },
    ];
    let (a, b) = (build(&links, false), build(&links, true));
    let (mut da, mut db) = (Data::<f64>::new(&a), Data::<f64>::new(&b));
    let mut rng = Rng(77);
    for _ in 0..10 {
        let q = random_q(&a, &mut rng);
        let v = rng.vec(a.nv, -2.0, 2.0);
        let acc = rng.vec(a.nv, -2.0, 2.0);
        let ta = rnea(&a, &mut da, &q, &v, &acc, None).clone();
        let tb = rnea(&b, &mut db, &q, &v, &acc, None).clone();
        assert!(max_abs_diff(ta.as_slice(), tb.as_slice()) < 1e-11, "inverse dynamics differ");
        let ma = crba(&a, &mut da, &q).clone();
        let mb = crba(&b, &mut db, &q).clone();
        assert!((ma - mb).abs().max() < 1e-12, "mass matrices differ");
        forward_kinematics(&a, &mut da, &q, &v, &acc);
        forward_kinematics(&b, &mut db, &q, &v, &acc);
        marker_kinematics(&a, &mut da);
        marker_kinematics(&b, &mut db);
        for k in 0..a.markers.len() {
            assert!((da.marker_position[k] - db.marker_position[k]).norm() < 1e-12);
            assert!((da.marker_velocity[k] - db.marker_velocity[k]).norm() < 1e-11);
            assert!((da.marker_acceleration[k] - db.marker_acceleration[k]).norm() < 1e-10);
        }
        for (k, link) in links.iter().enumerate() {
            // world_from_body(a) = world_from_childframe(b) · childframe_from_body
            let expected = db.world_from_body[k].compose(&link.child.inverse());
            assert!((da.world_from_body[k].translation - expected.translation).norm() < 1e-12);
            assert!((da.world_from_body[k].rotation - expected.rotation).abs().max() < 1e-12);
        }
    }
}
