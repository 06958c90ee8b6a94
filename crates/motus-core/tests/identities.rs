//! Identities that must hold between the algorithms, on the built-in models and a model with
//! every joint type.

mod common;
use common::{axis_chains, max_abs, max_abs_diff, random_q, Rng};
use motus_core::{
    aba, body_jacobian, center_of_mass, com_jacobian, crba, forward_kinematics, forward_kinematics_position,
    generalized_gravity, jacobian_time_variation_times_v, kinetic_energy, models, momentum, nonlinear_effects, rnea,
    BodySpec, Coordinate, CoordinateKind, CustomJoint, Data, Force, Function, JointKind, JointSpec, Model, ModelBuilder,
    NaturalCubicSpline, Pose, ReferenceFrame, TransformAxis,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// A model with one joint of every type, used to exercise all the joint code paths.
pub fn every_joint_model() -> Model {
    let mut b = ModelBuilder::new("every_joint");
    let inertia = Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.025));
    let coord = |n: &str| Coordinate::new(n, CoordinateKind::Rotational);
    let spline = NaturalCubicSpline::new(vec![-2.0, -1.0, 0.0, 1.0, 2.5], vec![0.01, -0.02, 0.0, 0.03, -0.01]).unwrap();
    let kinds: Vec<(JointKind, Vec<Coordinate>)> = vec![
        (JointKind::Free, vec![]),
        (JointKind::Revolute { axis: Vector3::new(0.3, -0.5, 0.8) }, vec![coord("rev")]),
        (JointKind::Prismatic { axis: Vector3::new(1.0, 0.2, -0.1) }, vec![coord("pri")]),
        (JointKind::Spherical, vec![]),
        (JointKind::Universal { axis1: Vector3::x(), axis2: Vector3::new(0.0, 0.6, 0.8) }, vec![coord("u1"), coord("u2")]),
        (JointKind::Planar, vec![coord("px"), coord("py"), coord("pth")]),
        (JointKind::Weld, vec![]),
        (
            JointKind::Custom(CustomJoint {
                rotations: vec![
                    TransformAxis { axis: Vector3::z(), coordinate: Some(0), function: Function::identity() },
                    TransformAxis { axis: Vector3::x(), coordinate: Some(1), function: Function::Polynomial(vec![0.1, -0.3, 0.7, 0.05]) },
                    TransformAxis { axis: Vector3::y(), coordinate: Some(0), function: Function::Multiplier { scale: -0.4, function: Box::new(Function::identity()) } },
                ],
                translations: vec![
                    TransformAxis { axis: Vector3::x(), coordinate: Some(0), function: Function::NaturalCubicSpline(spline.clone()) },
                    TransformAxis { axis: Vector3::y(), coordinate: Some(1), function: Function::Linear { slope: 0.02, intercept: -0.4 } },
                    TransformAxis { axis: Vector3::z(), coordinate: None, function: Function::Constant(0.01) },
                ],
            }),
            vec![coord("c1"), coord("c2")],
        ),
    ];
    let mut parent = "ground".to_string();
    for (k, (kind, coordinates)) in kinds.into_iter().enumerate() {
        let name = format!("b{k}");
        b.bodies.push(BodySpec {
            name: name.clone(),
            parent: if k == 4 { "b1".into() } else { parent.clone() },
            mass: 1.0 + 0.3 * k as f64,
            com: Vector3::new(0.05, -0.1 * k as f64, 0.02),
            inertia_com: inertia,
            massless: false,
            joint: JointSpec {
                name: format!("j{k}"),
                kind,
                placement: Pose::new(motus_core::spatial::rotation_xyz_body(&[0.1 * k as f64, -0.2, 0.3]), Vector3::new(0.0, -0.3, 0.05 * k as f64)),
                child_placement: if k == 5 {
                    Pose::new(motus_core::spatial::rotation_xyz_body(&[0.4, 0.1, -0.7]), Vector3::new(0.02, 0.1, -0.05))
                } else {
                    Pose::identity()
                },
                coordinates,
            },
        });
        parent = name;
    }
    b.markers.push(("m".into(), "b7".into(), Vector3::new(0.1, 0.2, 0.3)));
    b.compile().unwrap()
}

fn models_under_test() -> Vec<Model> {
    vec![models::arm2(), models::human40(), every_joint_model(), axis_chains()]
}

#[test]
fn aba_inverts_rnea() {
    let mut rng = Rng(7);
    for model in models_under_test() {
        let mut data = Data::<f64>::new(&model);
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -2.0, 2.0);
            let a = rng.vec(model.nv, -5.0, 5.0);
            let fext: Vec<Force<f64>> = (0..model.nbodies())
                .map(|_| Force::new(Vector3::from_vec(rng.vec(3, -1.0, 1.0)), Vector3::from_vec(rng.vec(3, -5.0, 5.0))))
                .collect();
            let tau = rnea(&model, &mut data, &q, &v, &a, Some(&fext)).clone();
            let ddq = aba(&model, &mut data, &q, &v, tau.as_slice(), Some(&fext)).unwrap().clone();
            let err = max_abs_diff(ddq.as_slice(), &a);
            assert!(err < 1e-9 * (1.0 + max_abs(&a)), "{}: ABA(RNEA(a)) - a = {err:e}", model.name);
        }
    }
}

#[test]
fn crba_is_symmetric_positive_definite_and_matches_rnea_columns() {
    let mut rng = Rng(11);
    for model in models_under_test() {
        let mut data = Data::<f64>::new(&model);
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            let m = crba(&model, &mut data, &q).clone();
            assert!((&m - m.transpose()).abs().max() < 1e-12 * m.abs().max());
            assert!(m.clone().cholesky().is_some(), "{}: M not positive definite", model.name);
            let g = generalized_gravity(&model, &mut data, &q).clone();
            for k in 0..model.nv {
                let mut e = vec![0.0; model.nv];
                e[k] = 1.0;
                let col = rnea(&model, &mut data, &q, &vec![0.0; model.nv], &e, None).clone() - &g;
                let err = (col - m.column(k)).abs().max();
                assert!(err < 1e-10 * (1.0 + m.abs().max()), "{}: M column {k} differs from RNEA by {err:e}", model.name);
            }
        }
    }
}

#[test]
fn rnea_with_zero_acceleration_is_nonlinear_effects() {
    let mut rng = Rng(5);
    for model in models_under_test() {
        let mut data = Data::<f64>::new(&model);
        let q = random_q(&model, &mut rng);
        let v = rng.vec(model.nv, -2.0, 2.0);
        let tau = rnea(&model, &mut data, &q, &v, &vec![0.0; model.nv], None).clone();
        let nle = nonlinear_effects(&model, &mut data, &q, &v).clone();
        assert!(max_abs_diff(tau.as_slice(), nle.as_slice()) < 1e-13 * (1.0 + max_abs(tau.as_slice())));
        // C(q, v) v is quadratic in v: nle(2v) - g = 4 (nle(v) - g).
        let g = generalized_gravity(&model, &mut data, &q).clone();
        let v2: Vec<f64> = v.iter().map(|x| 2.0 * x).collect();
        let nle2 = nonlinear_effects(&model, &mut data, &q, &v2).clone();
        let err = ((nle2 - &g) - (nle - &g) * 4.0).abs().max();
        assert!(err < 1e-9 * (1.0 + max_abs(tau.as_slice())), "{}: {err:e}", model.name);
    }
}

/// Kinetic energy is ½ vᵀ M v, the Jacobian maps v to body twists, and the momentum's linear
/// part is the total mass times the centre-of-mass velocity.
#[test]
fn energy_jacobians_and_momentum_agree() {
    let mut rng = Rng(13);
    for model in models_under_test() {
        let mut data = Data::<f64>::new(&model);
        let q = random_q(&model, &mut rng);
        let v = rng.vec(model.nv, -2.0, 2.0);
        let m = crba(&model, &mut data, &q).clone();
        let vv = DVector::from_vec(v.clone());
        let expected = 0.5 * vv.dot(&(&m * &vv));
        forward_kinematics(&model, &mut data, &q, &v, &vec![0.0; model.nv]);
        let ke = kinetic_energy(&model, &data);
        assert!((ke - expected).abs() < 1e-11 * (1.0 + expected), "{}: KE {ke} vs {expected}", model.name);
        for body in 0..model.nbodies() {
            let twist = data.v[body];
            let jac = body_jacobian(&model, &mut data, body, ReferenceFrame::Local).clone();
            let jv = &jac * &vv;
            for r in 0..3 {
                assert!((jv[r] - twist.angular[r]).abs() < 1e-11 && (jv[r + 3] - twist.linear[r]).abs() < 1e-11);
            }
            let jw = body_jacobian(&model, &mut data, body, ReferenceFrame::World).clone() * &vv;
            let world = data.world_from_body[body].act_motion(&twist);
            assert!((jw[3] - world.linear[0]).abs() < 1e-11);
        }
        let h = momentum(&model, &data);
        let jc = com_jacobian(&model, &mut data).clone();
        let com_vel = &jc * &vv;
        for r in 0..3 {
            assert!((h.linear[r] - model.total_mass() * com_vel[r]).abs() < 1e-10, "{}", model.name);
        }
    }
}

/// Jacobians, the centre-of-mass Jacobian and J̇q̇ against central finite differences of
/// positions along q ⊕ h v.
#[test]
fn jacobians_match_finite_differences() {
    let mut rng = Rng(17);
    let h = 1e-6;
    for model in models_under_test() {
        let mut data = Data::<f64>::new(&model);
        let q = random_q(&model, &mut rng);
        let v = rng.vec(model.nv, -1.0, 1.0);
        let mut qp = vec![0.0; model.nq];
        let mut qm = vec![0.0; model.nq];
        model.integrate(&q, &v, h, &mut qp);
        model.integrate(&q, &v, -h, &mut qm);
        forward_kinematics_position(&model, &mut data, &qp);
        let pp: Vec<Vector3<f64>> = data.world_from_body.iter().map(|x| x.translation).collect();
        let cp = center_of_mass(&model, &mut data);
        forward_kinematics_position(&model, &mut data, &qm);
        let pm: Vec<Vector3<f64>> = data.world_from_body.iter().map(|x| x.translation).collect();
        let cm = center_of_mass(&model, &mut data);
        forward_kinematics_position(&model, &mut data, &q);
        let vv = DVector::from_vec(v.clone());
        let jc = com_jacobian(&model, &mut data).clone();
        let fd = (cp - cm) / (2.0 * h);
        assert!((&jc * &vv - fd).abs().max() < 1e-7, "{}: com jacobian", model.name);
        for body in 0..model.nbodies() {
            let j = body_jacobian(&model, &mut data, body, ReferenceFrame::LocalWorldAligned).clone();
            let lin = (&j * &vv).rows(3, 3).into_owned();
            let fd = (pp[body] - pm[body]) / (2.0 * h);
            assert!((lin - fd).abs().max() < 1e-7, "{}: body {body} jacobian", model.name);
        }
        // J̇ q̇ in the world-aligned frame: the origin's classical acceleration along q ⊕ t v
        // (constant v) is the second difference of positions, for joints with constant tangent.
        if model.name == "arm2" {
            let body = 1;
            let dj = jacobian_time_variation_times_v(&model, &mut data, &q, &v, body, ReferenceFrame::LocalWorldAligned);
            forward_kinematics_position(&model, &mut data, &q);
            let p0 = data.world_from_body[body].translation;
            let h2 = 1e-4;
            model.integrate(&q, &v, h2, &mut qp);
            model.integrate(&q, &v, -h2, &mut qm);
            forward_kinematics_position(&model, &mut data, &qp);
            let p_plus = data.world_from_body[body].translation;
            forward_kinematics_position(&model, &mut data, &qm);
            let p_minus = data.world_from_body[body].translation;
            let acc = (p_plus - 2.0 * p0 + p_minus) / (h2 * h2);
            assert!((dj.linear - acc).abs().max() < 1e-5, "J̇q̇ {:?} vs {:?}", dj.linear, acc);
        }
    }
}

/// The velocity product of a custom joint (from the functions' second derivatives) against a
/// finite difference of the body velocity along a trajectory with q̈ = 0.
#[test]
fn custom_joint_bias_matches_finite_differences() {
    // Only the chain before the spherical/free joints has q̈ = 0 along q ⊕ t v exactly: body 1
    // (revolute) hangs from the free joint, whose tangent is body-fixed and constant.
    let chains = axis_chains();
    for (model, bodies) in [(every_joint_model(), vec![1usize, 2, 4, 5, 7]), (chains.clone(), (0..chains.nbodies()).collect())] {
        let mut data = Data::<f64>::new(&model);
        let mut rng = Rng(23);
        let h = 1e-6;
        for _ in 0..10 {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -1.0, 1.0);
            let zero = vec![0.0; model.nv];
            forward_kinematics(&model, &mut data, &q, &v, &zero);
            let a0: Vec<_> = data.a.clone();
            let x0: Vec<_> = data.world_from_body.clone();
            let mut qp = vec![0.0; model.nq];
            let mut qm = vec![0.0; model.nq];
            model.integrate(&q, &v, h, &mut qp);
            model.integrate(&q, &v, -h, &mut qm);
            forward_kinematics(&model, &mut data, &qp, &v, &zero);
            let vp: Vec<_> = data.v.iter().zip(&data.world_from_body).map(|(v, x)| x.act_motion(v)).collect();
            forward_kinematics(&model, &mut data, &qm, &v, &zero);
            let vm: Vec<_> = data.v.iter().zip(&data.world_from_body).map(|(v, x)| x.act_motion(v)).collect();
            // Spatial acceleration in world coordinates is the time derivative of the world twist.
            for &b in &bodies {
                let fd = (vp[b] - vm[b]).scale(0.5 / h);
                let an = x0[b].act_motion(&a0[b]);
                let err = (fd.angular - an.angular).abs().max().max((fd.linear - an.linear).abs().max());
                assert!(err < 1e-6, "{} body {b}: spatial acceleration {err:e}", model.name);
            }
        }
    }
}

/// A three-axis joint on one body gives the poses, mass matrix, inverse and forward dynamics
/// of the same axes carried by two massless links.
#[test]
fn axis_chain_equals_massless_links() {
    let axes = [Vector3::new(0.0, -1.0, 0.0), Vector3::new(1.0, 0.2, 0.0), Vector3::new(0.1, 0.0, 1.0)];
    let inertia = Matrix3::from_diagonal(&Vector3::new(0.02, 0.03, 0.025));
    let coord = |k: usize| Coordinate::new(format!("q{k}"), CoordinateKind::Rotational);
    let placement = Pose::new(motus_core::spatial::rotation_xyz_body(&[0.2, -0.1, 0.3]), Vector3::new(0.0, 0.1, -0.3));
    let root = |b: &mut ModelBuilder| {
        b.bodies.push(BodySpec {
            name: "trunk".into(),
            parent: "ground".into(),
            mass: 30.0,
            com: Vector3::new(0.0, 0.0, 0.2),
            inertia_com: inertia * 40.0,
            massless: false,
            joint: JointSpec { name: "root".into(), kind: JointKind::Free, placement: Pose::identity(), child_placement: Pose::identity(), coordinates: vec![] },
        });
    };
    let mut fused = ModelBuilder::new("fused");
    root(&mut fused);
    fused.bodies.push(BodySpec {
        name: "arm".into(),
        parent: "trunk".into(),
        mass: 2.0,
        com: Vector3::new(0.02, 0.0, -0.15),
        inertia_com: inertia,
        massless: false,
        joint: JointSpec {
            name: "shoulder".into(),
            kind: JointKind::Custom(CustomJoint {
                rotations: (0..3).map(|k| TransformAxis { axis: axes[k], coordinate: Some(k), function: Function::identity() }).collect(),
                translations: vec![],
            }),
            placement,
            child_placement: Pose::identity(),
            coordinates: (0..3).map(coord).collect(),
        },
    });
    let mut links = ModelBuilder::new("links");
    root(&mut links);
    for k in 0..3 {
        let last = k == 2;
        links.bodies.push(BodySpec {
            name: if last { "arm".into() } else { format!("link{k}") },
            parent: if k == 0 { "trunk".into() } else { format!("link{}", k - 1) },
            mass: if last { 2.0 } else { 0.0 },
            com: if last { Vector3::new(0.02, 0.0, -0.15) } else { Vector3::zeros() },
            inertia_com: if last { inertia } else { Matrix3::zeros() },
            massless: !last,
            joint: JointSpec {
                name: format!("axis{k}"),
                kind: JointKind::Revolute { axis: axes[k] },
                placement: if k == 0 { placement } else { Pose::identity() },
                child_placement: Pose::identity(),
                coordinates: vec![coord(k)],
            },
        });
    }
    let (fused, links) = (fused.compile().unwrap(), links.compile().unwrap());
    assert!(matches!(fused.joints[1].model, motus_core::JointModel::Axes(_)));
    assert_eq!((fused.nbodies(), links.nbodies(), &fused.q_names, fused.nv), (2, 4, &links.q_names, links.nv));
    let (mut df, mut dl) = (Data::<f64>::new(&fused), Data::<f64>::new(&links));
    let mut rng = Rng(57);
    let arm = (fused.body_id("arm").unwrap(), links.body_id("arm").unwrap());
    for _ in 0..10 {
        let q = random_q(&fused, &mut rng);
        let v = rng.vec(fused.nv, -2.0, 2.0);
        let a = rng.vec(fused.nv, -2.0, 2.0);
        forward_kinematics(&fused, &mut df, &q, &v, &a);
        forward_kinematics(&links, &mut dl, &q, &v, &a);
        let (xf, xl) = (df.world_from_body[arm.0], dl.world_from_body[arm.1]);
        assert!((xf.rotation - xl.rotation).abs().max() < 1e-14 && (xf.translation - xl.translation).abs().max() < 1e-14);
        let (af, al) = (xf.act_motion(&df.a[arm.0]), xl.act_motion(&dl.a[arm.1]));
        assert!((af.angular - al.angular).abs().max().max((af.linear - al.linear).abs().max()) < 1e-12, "accelerations");
        let mf = crba(&fused, &mut df, &q).clone();
        assert!(max_abs_diff(mf.as_slice(), crba(&links, &mut dl, &q).as_slice()) < 1e-13, "mass matrix");
        let tf = rnea(&fused, &mut df, &q, &v, &a, None).clone();
        assert!(max_abs_diff(tf.as_slice(), rnea(&links, &mut dl, &q, &v, &a, None).as_slice()) < 1e-12, "inverse dynamics");
        let af = aba(&fused, &mut df, &q, &v, tf.as_slice(), None).unwrap().clone();
        let al = aba(&links, &mut dl, &q, &v, tf.as_slice(), None).unwrap();
        assert!(max_abs_diff(af.as_slice(), al.as_slice()) < 1e-10 && max_abs_diff(af.as_slice(), &a) < 1e-10, "forward dynamics");
    }
}

/// The sparse LTDL factorization: its solves and inverse reproduce M exactly (to rounding).
#[test]
fn ltdl_solves_and_inverse_match_the_mass_matrix() {
    use motus_core::linalg::{ltdl_in_place, ltdl_inverse_rows, ltdl_solve_in_place, ltdl_solve_rows_in_place};
    let mut rng = Rng(19);
    for model in models_under_test() {
        let mut data = Data::<f64>::new(&model);
        let q = random_q(&model, &mut rng);
        let m = crba(&model, &mut data, &q).clone();
        let mut f = m.clone();
        ltdl_in_place(&mut f, &model.dof_parent).unwrap();
        let n = model.nv;
        let b = rng.vec(n, -1.0, 1.0);
        let mut x = b.clone();
        ltdl_solve_in_place(&f, &model.dof_parent, &mut x);
        let r = &m * DVector::from_vec(x) - DVector::from_vec(b);
        assert!(r.abs().max() < 1e-10, "{}: solve residual {:e}", model.name, r.abs().max());
        let ends: Vec<usize> = (0..n).map(|k| model.subtree_v_end[model.dof_body[k]]).collect();
        let mut inv = vec![0.0; n * n];
        ltdl_inverse_rows(&f, &model.dof_parent, &ends, &mut inv);
        let inv = DMatrix::from_row_slice(n, n, &inv);
        let err = (&inv * &m - DMatrix::identity(n, n)).abs().max();
        assert!(err < 1e-10, "{}: M⁻¹ M − I = {err:e}", model.name);
        let mut rows = DMatrix::<f64>::identity(n, n).as_slice().to_vec();
        ltdl_solve_rows_in_place(&f, &model.dof_parent, &mut rows, n);
        let block = DMatrix::from_row_slice(n, n, &rows);
        assert!((&block - &inv).abs().max() < 1e-10, "{}: block solve differs from the inverse", model.name);
    }
}

/// The small SPD inverse used by ABA, closed form up to 3 × 3 and Cholesky above: `D D⁻¹ = 1`
/// on random SPD matrices of every size, and indefinite matrices refused, also when every
/// diagonal entry is positive.
#[test]
fn small_spd_inverse_inverts_and_refuses_indefinite_matrices() {
    let mut rng = Rng(71);
    for n in 1..=6 {
        for _ in 0..20 {
            let a = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
            let spd = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
            let mut d = [0.0; 36];
            for r in 0..n {
                for c in 0..n {
                    d[r * 6 + c] = spd[(r, c)];
                }
            }
            assert!(motus_core::linalg::invert_spd_small(&mut d, n), "n = {n}");
            let inv = DMatrix::from_fn(n, n, |r, c| d[r * 6 + c]);
            let err = (&spd * inv - DMatrix::<f64>::identity(n, n)).abs().max();
            assert!(err < 1e-10, "n = {n}: D D⁻¹ − 1 = {err:e}");
        }
        let mut indefinite = [0.0; 36];
        for k in 0..n {
            indefinite[k * 6 + k] = 1.0;
        }
        if n >= 2 {
            indefinite[n - 1] = 2.0;
            indefinite[(n - 1) * 6] = 2.0;
        } else {
            indefinite[0] = -1.0;
        }
        assert!(!motus_core::linalg::invert_spd_small(&mut indefinite, n), "n = {n}: indefinite accepted");
    }
}
