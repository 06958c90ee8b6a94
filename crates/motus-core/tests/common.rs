//! Shared helpers for the motus-core integration tests.
#![allow(dead_code, missing_docs)]

use motus_core::Model;

/// A small deterministic generator (SplitMix64) so tests are seeded and repeatable.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// A random configuration: coordinates uniform in [-1, 1] rad or m, random unit quaternions.
pub fn random_q(model: &Model, rng: &mut Rng) -> Vec<f64> {
    let mut q = rng.vec(model.nq, -1.0, 1.0);
    model.normalize(&mut q);
    q
}

pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().map(|x| x.abs()).fold(0.0, f64::max)
}

/// Universal, planar and identity custom joints (translations, permuted coordinates, a constant
/// zero axis dropped), all compiled to axis chains, with placements and child placements.
pub fn axis_chains() -> Model {
    use motus_core::{BodySpec, Coordinate, CoordinateKind, CustomJoint, Function, JointKind, JointModel, JointSpec, Pose, TransformAxis};
    use nalgebra::Vector3;
    let axis = |axis: Vector3<f64>, c: usize| TransformAxis { axis, coordinate: Some(c), function: Function::identity() };
    let coords = |names: &[&str]| names.iter().map(|n| Coordinate::new(*n, CoordinateKind::Rotational)).collect::<Vec<_>>();
    let kinds = [
        (JointKind::Universal { axis1: Vector3::new(0.3, 1.0, -0.2), axis2: Vector3::new(0.0, 0.6, 0.8) }, coords(&["u1", "u2"])),
        (JointKind::Planar, coords(&["px", "py", "pth"])),
        (
            JointKind::Custom(CustomJoint {
                rotations: vec![axis(Vector3::new(0.0, 1.0, 0.2), 2), axis(Vector3::x(), 0), axis(Vector3::new(0.1, -0.3, 1.0), 4)],
                translations: vec![
                    axis(Vector3::x(), 1),
                    TransformAxis { axis: Vector3::y(), coordinate: None, function: Function::Constant(0.0) },
                    axis(Vector3::new(0.2, 0.1, 1.0), 3),
                ],
            }),
            coords(&["c0", "c1", "c2", "c3", "c4"]),
        ),
        (JointKind::Custom(CustomJoint { rotations: vec![axis(Vector3::z(), 0), axis(Vector3::y(), 1), axis(Vector3::x(), 2)], translations: vec![] }), coords(&["r0", "r1", "r2"])),
    ];
    let mut b = motus_core::ModelBuilder::new("axis_chains");
    let inertia = nalgebra::Matrix3::from_diagonal(&Vector3::new(0.1, 0.2, 0.15));
    for (k, (kind, coordinates)) in kinds.into_iter().enumerate() {
        b.bodies.push(BodySpec {
            name: format!("b{k}"),
            parent: if k == 0 { "ground".into() } else if k == 3 { "b1".into() } else { format!("b{}", k - 1) },
            mass: 1.0 + k as f64,
            com: Vector3::new(0.1, 0.05 * k as f64, -0.2),
            inertia_com: inertia,
            massless: false,
            joint: JointSpec {
                name: format!("j{k}"),
                kind,
                placement: Pose::new(motus_core::spatial::rotation_xyz_body(&[0.3, -0.2, 0.1 * k as f64]), Vector3::new(0.1, -0.3, 0.2)),
                child_placement: if k == 1 {
                    Pose::new(motus_core::spatial::rotation_xyz_body(&[0.5, 0.2, -0.3]), Vector3::new(0.02, 0.05, -0.01))
                } else {
                    Pose::identity()
                },
                coordinates,
            },
        });
    }
    let model = b.compile().unwrap();
    assert!(model.joints.iter().all(|j| matches!(j.model, JointModel::Axes(_))), "every joint compiles to an axis chain");
    model
}
