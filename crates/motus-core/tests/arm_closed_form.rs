//! Rusta et al. 2023, appendix A: M(θ), C(θ, θ̇)θ̇ and G(θ) of the two-segment arm in closed form
//! against CRBA and RNEA on the built-in model.

mod common;
use common::Rng;
use motus_core::models::{arm2, ArmParameters};
use motus_core::{crba, generalized_gravity, nonlinear_effects, Data};

#[test]
fn crba_and_rnea_match_appendix_a_to_1e12() {
    let model = arm2();
    let p = ArmParameters::winter(70.0, 1.70);
    let g = 9.81;
    let mut data = Data::<f64>::new(&model);
    let mut rng = Rng(2024);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let (t1, t2) = (rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
        let (w1, w2) = (rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
        let m11 = p.i1 + p.i2 + p.l1 * p.l1 * p.m2 + p.d1 * p.d1 * p.m1 + p.d2 * p.d2 * p.m2 + 2.0 * p.l1 * p.d2 * p.m2 * t2.cos();
        let m12 = p.i2 + p.m2 * p.d2 * p.d2 + p.l1 * p.d2 * p.m2 * t2.cos();
        let m22 = p.i2 + p.m2 * p.d2 * p.d2;
        let h = p.l1 * p.d2 * p.m2 * t2.sin();
        let c = [[-h * w2, -h * (w1 + w2)], [h * w1, 0.0]];
        let cv = [c[0][0] * w1 + c[0][1] * w2, c[1][0] * w1 + c[1][1] * w2];
        let g1 = g * p.m2 * (p.d2 * (t1 + t2).sin() + p.l1 * t1.sin()) + g * p.d1 * p.m1 * t1.sin();
        let g2 = g * p.d2 * p.m2 * (t1 + t2).sin();

        let q = [t1, t2];
        let mm = crba(&model, &mut data, &q).clone();
        for (r, row) in [[m11, m12], [m12, m22]].iter().enumerate() {
            for (k, expected) in row.iter().enumerate() {
                worst = worst.max((mm[(r, k)] - expected).abs() / expected.abs().max(1.0));
            }
        }
        let gg = generalized_gravity(&model, &mut data, &q).clone();
        let nle = nonlinear_effects(&model, &mut data, &q, &[w1, w2]).clone();
        for k in 0..2 {
            let g_expected = [g1, g2][k];
            worst = worst.max((gg[k] - g_expected).abs() / g_expected.abs().max(1.0));
            let c_expected = cv[k];
            worst = worst.max((nle[k] - gg[k] - c_expected).abs() / c_expected.abs().max(1.0));
        }
    }
    assert!(worst < 1e-12, "worst relative error {worst:e}");
}
