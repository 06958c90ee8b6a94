//! A knee-like custom joint whose translations follow a spline and a polynomial of its angle:
//! CRBA and RNEA against the Lagrangian of the same mechanism derived independently from
//! finite differences of its kinematics (M = Σ Jᵢᵀ Iᵢ Jᵢ with Jᵢ from pose differences;
//! C q̇ from the Christoffel symbols of M; g from the gradient of the potential energy).

#![allow(clippy::approx_constant)] // the knots are the knee spline of OpenSim's gait models

mod common;
use common::Rng;
use motus_core::{
    crba, forward_kinematics_position, nonlinear_effects, potential_energy, BodySpec, Coordinate, CoordinateKind,
    CustomJoint, Data, Function, Inertia, JointKind, JointSpec, Model, ModelBuilder, Motion, NaturalCubicSpline, Pose,
    TransformAxis,
};
use nalgebra::{DMatrix, Matrix3, Vector3};

fn knee_model() -> Model {
    let mut b = ModelBuilder::new("knee");
    b.gravity = Vector3::new(0.0, -9.81, 0.0);
    let inertia = Matrix3::from_diagonal(&Vector3::new(0.1, 0.02, 0.1));
    let rot = |k: &str| Coordinate::new(k, CoordinateKind::Rotational);
    b.bodies.push(BodySpec {
        name: "thigh".into(),
        parent: "ground".into(),
        mass: 8.0,
        com: Vector3::new(0.0, -0.18, 0.0),
        inertia_com: inertia,
        massless: false,
        joint: JointSpec {
            name: "hip".into(),
            kind: JointKind::Revolute { axis: Vector3::z() },
            placement: Pose::identity(),
            child_placement: Pose::identity(),
            coordinates: vec![rot("hip_flexion")],
        },
    });
    let x = vec![-2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344, 0.337395, 0.490178, 1.52146, 2.0944];
    let tx = vec![-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435, -0.005574, -0.005435, -0.00525];
    let spline = NaturalCubicSpline::new(x, tx).unwrap();
    b.bodies.push(BodySpec {
        name: "shank".into(),
        parent: "thigh".into(),
        mass: 3.5,
        com: Vector3::new(0.01, -0.19, 0.0),
        inertia_com: Matrix3::from_diagonal(&Vector3::new(0.05, 0.006, 0.05)),
        massless: false,
        joint: JointSpec {
            name: "knee".into(),
            kind: JointKind::Custom(CustomJoint {
                rotations: vec![TransformAxis { axis: Vector3::z(), coordinate: Some(0), function: Function::identity() }],
                translations: vec![
                    TransformAxis { axis: Vector3::x(), coordinate: Some(0), function: Function::NaturalCubicSpline(spline) },
                    TransformAxis { axis: Vector3::y(), coordinate: Some(0), function: Function::Polynomial(vec![0.002, -0.004, 0.003, -0.40]) },
                ],
            }),
            placement: Pose::identity(),
            child_placement: Pose::identity(),
            coordinates: vec![rot("knee_angle")],
        },
    });
    b.compile().unwrap()
}

fn poses(model: &Model, data: &mut Data<f64>, q: &[f64]) -> Vec<Pose<f64>> {
    forward_kinematics_position(model, data, q);
    data.world_from_body.clone()
}

/// World-frame twists (at the world origin) of every body for q̇ = e_k, by central differences.
fn fd_jacobian_columns(model: &Model, data: &mut Data<f64>, q: &[f64], k: usize, h: f64) -> Vec<Motion<f64>> {
    let mut qp = q.to_vec();
    let mut qm = q.to_vec();
    qp[k] += h;
    qm[k] -= h;
    let (xp, xm, x0) = (poses(model, data, &qp), poses(model, data, &qm), poses(model, data, q));
    (0..model.nbodies())
        .map(|i| {
            let rdot = (xp[i].rotation - xm[i].rotation) / (2.0 * h);
            let w = rdot * x0[i].rotation.transpose();
            let omega = Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5;
            let pdot = (xp[i].translation - xm[i].translation) / (2.0 * h);
            Motion::new(omega, pdot - omega.cross(&x0[i].translation))
        })
        .collect()
}

fn fd_mass_matrix(model: &Model, data: &mut Data<f64>, q: &[f64]) -> DMatrix<f64> {
    let h = 1e-6;
    let n = model.nv;
    let x0 = poses(model, data, q);
    let cols: Vec<Vec<Motion<f64>>> = (0..n).map(|k| fd_jacobian_columns(model, data, q, k, h)).collect();
    let mut m = DMatrix::zeros(n, n);
    for i in 0..model.nbodies() {
        let iw = model.bodies[i].inertia.transformed(&x0[i]);
        for r in 0..n {
            for c in 0..n {
                m[(r, c)] += cols[r][i].dot(&iw.mul_motion(&cols[c][i]));
            }
        }
    }
    m
}

#[test]
fn custom_joint_dynamics_equal_the_lagrangian_from_kinematics() {
    let model = knee_model();
    let mut data = Data::<f64>::new(&model);
    let mut rng = Rng(99);
    let n = model.nv;
    for _ in 0..8 {
        let q = vec![rng.uniform(-1.0, 1.0), rng.uniform(-1.8, 1.8)];
        let v = vec![rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let m = crba(&model, &mut data, &q).clone();
        let m_fd = fd_mass_matrix(&model, &mut data, &q);
        let err = (&m - &m_fd).abs().max();
        assert!(err < 1e-7, "mass matrix: CRBA vs Σ JᵀIJ differ by {err:e}");

        let h = 1e-4;
        let mut dm = vec![DMatrix::<f64>::zeros(n, n); n];
        let mut dpe = vec![0.0; n];
        for j in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[j] += h;
            qm[j] -= h;
            dm[j] = (fd_mass_matrix(&model, &mut data, &qp) - fd_mass_matrix(&model, &mut data, &qm)) / (2.0 * h);
            forward_kinematics_position(&model, &mut data, &qp);
            let ep = potential_energy(&model, &data);
            forward_kinematics_position(&model, &mut data, &qm);
            let em = potential_energy(&model, &data);
            dpe[j] = (ep - em) / (2.0 * h);
        }
        let nle = nonlinear_effects(&model, &mut data, &q, &v).clone();
        for k in 0..n {
            let mut c = 0.0;
            for i in 0..n {
                for j in 0..n {
                    c += (dm[j][(k, i)] - 0.5 * dm[k][(i, j)]) * v[i] * v[j];
                }
            }
            let expected = c + dpe[k];
            assert!((nle[k] - expected).abs() < 1e-5 * (1.0 + expected.abs()), "coordinate {k}: RNEA {} vs Lagrange {expected}", nle[k]);
        }
    }
    let _ = Inertia::<f64>::zero();
}
