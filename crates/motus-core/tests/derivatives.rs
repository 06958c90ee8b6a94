//! Automatic-differentiation derivatives of RNEA and ABA against central finite differences
//! in the tangent space (q ⊕ h eₖ).

mod common;
use common::{random_q, Rng};
use motus_core::{aba, models, rnea, Data, DynamicsDerivatives, Model};
use nalgebra::DMatrix;

fn fd_columns(model: &Model, n_out: usize, f: &mut dyn FnMut(&[f64], &[f64], &[f64]) -> Vec<f64>, q: &[f64], v: &[f64], u: &[f64]) -> [DMatrix<f64>; 3] {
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
    for model in [models::arm2(), models::human40()] {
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
