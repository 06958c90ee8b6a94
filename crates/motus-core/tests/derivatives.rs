//! Automatic-differentiation derivatives of RNEA and ABA against central finite differences
//! in the tangent space (q ⊕ h eₖ).

mod common;
use common::{axis_chains, random_q, Rng};
use motus_core::{aba, models, rnea, Data, DynamicsDerivatives, Model};
use nalgebra::DMatrix;

type Evaluate<'a> = dyn FnMut(&[f64], &[f64], &[f64]) -> Vec<f64> + 'a;

fn fd_columns(model: &Model, n_out: usize, f: &mut Evaluate, q: &[f64], v: &[f64], u: &[f64]) -> [DMatrix<f64>; 3] {
    let h = 1e-6;
    let nv = model.nv;
    let mut out = [DMatrix::zeros(n_out, nv), DMatrix::zeros(n_out, nv), DMatrix::zeros(n_out, nv)];
    let mut qp = vec![0.0; model.nq];
    let mut qm = vec![0.0; model.nq];
    for k in 0..nv {
        let mut e = vec![0.0; nv];
        e[k] = 1.0;
        model.integrate(q, &e, h, &mut qp);
        model.integrate(q, &e, -h, &mut qm);
        let d: Vec<f64> = f(&qp, v, u).iter().zip(f(&qm, v, u)).map(|(a, b)| (a - b) / (2.0 * h)).collect();
        out[0].set_column(k, &nalgebra::DVector::from_vec(d));
        for (which, slot) in [(1usize, 1usize), (2, 2)] {
            let (mut vp, mut vm, mut up, mut um) = (v.to_vec(), v.to_vec(), u.to_vec(), u.to_vec());
            if which == 1 {
                vp[k] += h;
                vm[k] -= h;
            } else {
                up[k] += h;
                um[k] -= h;
            }
            let d: Vec<f64> = f(q, &vp, &up).iter().zip(f(q, &vm, &um)).map(|(a, b)| (a - b) / (2.0 * h)).collect();
            out[slot].set_column(k, &nalgebra::DVector::from_vec(d));
        }
    }
    out
}

#[test]
fn rnea_and_aba_derivatives_match_finite_differences() {
    let mut rng = Rng(31);
    for model in [models::arm2(), models::human40(), axis_chains()] {
        let mut ws = DynamicsDerivatives::new(&model);
        let mut data = Data::<f64>::new(&model);
        for _ in 0..3 {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -1.0, 1.0);
            let a = rng.vec(model.nv, -1.0, 1.0);
            ws.rnea_derivatives(&model, &q, &v, &a);
            let mut f = |q: &[f64], v: &[f64], a: &[f64]| rnea(&model, &mut data, q, v, a, None).as_slice().to_vec();
            let [dq, dv, _] = fd_columns(&model, model.nv, &mut f, &q, &v, &a);
            let scale = 1.0 + dq.abs().max();
            assert!((&ws.dtau_dq - &dq).abs().max() < 1e-6 * scale, "{}: ∂τ/∂q", model.name);
            assert!((&ws.dtau_dv - &dv).abs().max() < 1e-6 * scale, "{}: ∂τ/∂v", model.name);

            let tau = rng.vec(model.nv, -5.0, 5.0);
            ws.aba_derivatives(&model, &q, &v, &tau).unwrap();
            let mut g = |q: &[f64], v: &[f64], t: &[f64]| aba(&model, &mut data, q, v, t, None).unwrap().as_slice().to_vec();
            let [dq, dv, dt] = fd_columns(&model, model.nv, &mut g, &q, &v, &tau);
            let scale = 1.0 + dq.abs().max().max(dt.abs().max());
            for (name, ad, fd) in [("∂a/∂q", &ws.dddq_dq, &dq), ("∂a/∂v", &ws.dddq_dv, &dv), ("∂a/∂τ", &ws.dddq_dtau, &dt)] {
                let err = (ad - fd).abs().max();
                assert!(err < 1e-5 * scale, "{}: {name} differs from finite differences by {err:e}", model.name);
            }
        }
    }
}

/// The analytic derivatives equal the automatic-differentiation ones on models with every
/// supported joint type.
#[test]
fn analytic_rnea_derivatives_equal_automatic_differentiation() {
    let mut rng = Rng(41);
    let mut free_sphere = motus_core::ModelBuilder::new("free_sphere");
    let inertia = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.1, 0.2, 0.15));
    for (k, kind) in [motus_core::JointKind::Free, motus_core::JointKind::Spherical, motus_core::JointKind::Prismatic { axis: nalgebra::Vector3::new(0.2, 1.0, 0.3) }, motus_core::JointKind::Weld, motus_core::JointKind::Spherical].into_iter().enumerate() {
        let coordinates = if matches!(kind, motus_core::JointKind::Prismatic { .. }) { vec![motus_core::Coordinate::new("p", motus_core::CoordinateKind::Translational)] } else { vec![] };
        free_sphere.bodies.push(motus_core::BodySpec {
            name: format!("b{k}"),
            parent: if k == 4 { "b1".into() } else if k == 0 { "ground".into() } else { format!("b{}", k - 1) },
            mass: 1.0 + k as f64,
            com: nalgebra::Vector3::new(0.1, 0.05 * k as f64, -0.2),
            inertia_com: inertia,
            massless: false,
            joint: motus_core::JointSpec {
                name: format!("j{k}"),
                kind,
                placement: motus_core::Pose::new(motus_core::spatial::rotation_xyz_body(&[0.3, -0.2, 0.1 * k as f64]), nalgebra::Vector3::new(0.1, -0.3, 0.2)),
                child_placement: if k == 2 {
                    motus_core::Pose::new(motus_core::spatial::rotation_xyz_body(&[0.5, 0.2, -0.3]), nalgebra::Vector3::new(0.02, 0.05, -0.01))
                } else {
                    motus_core::Pose::identity()
                },
                coordinates,
            },
        });
    }
    let free_sphere = free_sphere.compile().unwrap();
    for model in [models::arm2(), models::human40(), free_sphere, axis_chains()] {
        assert!(DynamicsDerivatives::analytic_applies(&model));
        let mut analytic = DynamicsDerivatives::new(&model);
        let mut ad = DynamicsDerivatives::new(&model);
        for _ in 0..5 {
            let q = random_q(&model, &mut rng);
            let v = rng.vec(model.nv, -2.0, 2.0);
            let a = rng.vec(model.nv, -2.0, 2.0);
            analytic.rnea_derivatives(&model, &q, &v, &a);
            ad.rnea_derivatives_ad(&model, &q, &v, &a);
            let scale = 1.0 + ad.dtau_dq.abs().max().max(ad.dtau_dv.abs().max());
            let eq = (&analytic.dtau_dq - &ad.dtau_dq).abs().max();
            let ev = (&analytic.dtau_dv - &ad.dtau_dv).abs().max();
            assert!(eq < 1e-11 * scale && ev < 1e-11 * scale, "{}: ∂τ/∂q {eq:e}, ∂τ/∂v {ev:e}", model.name);
        }
    }
}

