//! Discrete mechanics checked independently of its own formulas: the slot derivatives
//! against finite differences of the discrete Lagrangian's value (computed from kinetic and
//! potential energies), the variational integrator's exact momentum conservation for a
//! cyclic coordinate, its bounded energy error over 10⁴ steps, and its second-order
//! convergence to a fine reference.

use motus_core::{models, Data, Model};
use motus_ocp::discrete::{discrete_lagrangian, slot_derivatives, Mechanics, Quadrature, Workspace};
use motus_ocp::integrator::simulate;
use std::path::Path;

fn custom_knee() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/custom_knee.toml");
    motus_io::load_model(path.to_str().unwrap()).unwrap()
}

fn check_slots(model: Model, qa: &[f64], qb: &[f64], h: f64) {
    let mech = Mechanics::new(model);
    let n = mech.nv();
    let mut ws = Workspace::<f64>::new(&mech);
    let mut data = Data::<f64>::new(&mech.model);
    for quadrature in [Quadrature::Midpoint, Quadrature::Trapezoidal] {
        let (mut d1, mut d2) = (vec![0.0; n], vec![0.0; n]);
        slot_derivatives(&mech, &mut ws, quadrature, qa, qb, h, &mut d1, &mut d2);
        let eps = 1e-6;
        for i in 0..n {
            let mut fd = |which: usize| {
                let (mut a, mut b) = (qa.to_vec(), qb.to_vec());
                let x = if which == 0 { &mut a } else { &mut b };
                x[i] += eps;
                let plus = discrete_lagrangian(&mech, &mut data, quadrature, &a, &b, h);
                let x = if which == 0 { &mut a } else { &mut b };
                x[i] -= 2.0 * eps;
                let minus = discrete_lagrangian(&mech, &mut data, quadrature, &a, &b, h);
                (plus - minus) / (2.0 * eps)
            };
            let (f1, f2) = (fd(0), fd(1));
            let scale = 1.0 + f1.abs().max(f2.abs());
            assert!((d1[i] - f1).abs() < 1e-6 * scale, "{quadrature:?} D1[{i}] = {} vs {f1}", d1[i]);
            assert!((d2[i] - f2).abs() < 1e-6 * scale, "{quadrature:?} D2[{i}] = {} vs {f2}", d2[i]);
        }
    }
}

#[test]
fn slot_derivatives_equal_finite_differences_of_the_discrete_lagrangian() {
    check_slots(models::arm2(), &[0.3, 0.9], &[0.35, 0.8], 0.01);
    check_slots(custom_knee(), &[0.4, -0.7], &[0.45, -0.75], 0.02);
    let arm5 = models::arm5();
    let n = arm5.nv;
    let qa: Vec<f64> = (0..n).map(|i| 0.2 + 0.1 * i as f64).collect();
    let qb: Vec<f64> = (0..n).map(|i| 0.25 + 0.08 * i as f64).collect();
    check_slots(arm5, &qa, &qb, 0.01);
}

fn weightless(mut model: Model) -> Model {
    model.gravity = nalgebra::Vector3::zeros();
    model
}

#[test]
fn momentum_of_a_cyclic_coordinate_is_conserved_exactly() {
    // Without gravity the shoulder angle of the two-link arm is cyclic: its conjugate
    // momentum (the angular momentum about the shoulder axis) is a momentum map of the
    // discrete Lagrangian's symmetry and the integrator keeps it to round-off: about 1e-15
    // of it per step, over 2000 steps here.
    let mech = Mechanics::new(weightless(models::arm2()));
    for quadrature in [Quadrature::Midpoint, Quadrature::Trapezoidal] {
        let h = 0.01;
        let qs = simulate(&mech, quadrature, h, &[0.2, 0.4], &[1.5, -2.0], 2000, |_, f| f.fill(0.0)).unwrap();
        let mut ws = Workspace::<f64>::new(&mech);
        let (mut d1, mut d2) = (vec![0.0; 2], vec![0.0; 2]);
        let mut p0 = None;
        for w in qs.windows(2) {
            slot_derivatives(&mech, &mut ws, quadrature, &w[0], &w[1], h, &mut d1, &mut d2);
            let p = d2[0];
            let p0 = *p0.get_or_insert(p);
            assert!((p - p0).abs() < 5e-12 * p0.abs().max(1.0), "{quadrature:?}: momentum drifted from {p0} to {p}");
        }
    }
}

fn energy(mech: &Mechanics, data: &mut Data<f64>, q: &[f64], v: &[f64]) -> f64 {
    motus_core::forward_kinematics(&mech.model, data, q, v, &vec![0.0; q.len()]);
    motus_core::kinetic_energy(&mech.model, data) + motus_core::potential_energy(&mech.model, data)
}

#[test]
fn energy_error_stays_bounded_over_ten_thousand_steps() {
    // The double pendulum with gravity, a chaotic system: a variational integrator's energy
    // error oscillates without drift (Marsden & West 2001, §4.3).
    let mech = Mechanics::new(models::arm2());
    let h = 0.005;
    let qs = simulate(&mech, Quadrature::Midpoint, h, &[1.0, 0.5], &[0.0, 0.0], 10_000, |_, f| f.fill(0.0)).unwrap();
    let mut data = Data::<f64>::new(&mech.model);
    let e0 = energy(&mech, &mut data, &[1.0, 0.5], &[0.0, 0.0]);
    let mut worst_first = 0.0f64;
    let mut worst_last = 0.0f64;
    for (k, w) in qs.windows(3).enumerate() {
        let v: Vec<f64> = (0..2).map(|i| (w[2][i] - w[0][i]) / (2.0 * h)).collect();
        let e = (energy(&mech, &mut data, &w[1], &v) - e0).abs();
        if k < 1000 {
            worst_first = worst_first.max(e);
        } else if k >= qs.len() - 1002 {
            worst_last = worst_last.max(e);
        }
    }
    let scale = e0.abs().max(1.0);
    assert!(worst_last < 2e-3 * scale, "energy error {worst_last} J after 10⁴ steps");
    assert!(worst_last < 3.0 * worst_first + 1e-9, "energy error grew from {worst_first} to {worst_last}");
}

#[test]
fn the_integrator_converges_at_second_order() {
    let mech = Mechanics::new(models::arm2());
    let t = 1.0;
    let run = |steps: usize, quadrature| {
        let qs = simulate(&mech, quadrature, t / steps as f64, &[0.8, -0.3], &[0.5, 1.0], steps, |_, f| {
            f[0] = 2.0;
            f[1] = -1.0;
        })
        .unwrap();
        qs[steps].clone()
    };
    for quadrature in [Quadrature::Midpoint, Quadrature::Trapezoidal] {
        let reference = run(4096, quadrature);
        let errors: Vec<f64> = [32, 64, 128]
            .iter()
            .map(|&s| run(s, quadrature).iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max))
            .collect();
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((1.8..2.3).contains(&order), "{quadrature:?}: observed order {order} from {errors:?}");
        }
    }
}

fn free_box() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ocp/models/free_box.toml");
    motus_io::load_model(path.to_str().unwrap()).unwrap()
}

/// The discrete momentum maps of world rotations and translations, `⟨D₂L_d(q_k, q_{k+1}),
/// ξ_Q(q_{k+1})⟩`, with the generators acting on the free joint's quaternion (`½ (0, ξ) ⊗ Q`)
/// and translation (`ξ × p`, or `e` for a translation).
fn momentum_maps(d2: &[f64], q: &[f64]) -> [f64; 6] {
    let (w, u) = (q[0], nalgebra::Vector3::new(q[1], q[2], q[3]));
    let p = nalgebra::Vector3::new(q[4], q[5], q[6]);
    let mut out = [0.0; 6];
    for a in 0..3 {
        let xi = nalgebra::Vector3::ith(a, 1.0);
        // (0, ξ) ⊗ (w, u) = (−ξ·u, w ξ + ξ × u)
        let gw = -0.5 * xi.dot(&u);
        let gu = (xi * w + xi.cross(&u)) * 0.5;
        let gp = xi.cross(&p);
        out[a] = d2[0] * gw + d2[1] * gu[0] + d2[2] * gu[1] + d2[3] * gu[2] + d2[4] * gp[0] + d2[5] * gp[1] + d2[6] * gp[2];
        out[3 + a] = d2[4 + a];
    }
    out
}

#[test]
fn free_joint_momenta_are_conserved_exactly_and_quaternions_stay_unit() {
    // A tumbling box (three different moments of inertia, a flapping link) floating without
    // gravity: angular and linear momentum are momentum maps of the discrete Lagrangian on
    // the quaternion embedding.
    let mech = Mechanics::new(free_box());
    let h = 0.01;
    let mut q0 = vec![0.0; mech.nq()];
    q0[..4].copy_from_slice(&[0.9, 0.1, -0.3, 0.3]);
    let s: f64 = q0[..4].iter().map(|x| x * x).sum::<f64>().sqrt();
    q0[..4].iter_mut().for_each(|x| *x /= s);
    q0[4..7].copy_from_slice(&[0.1, -0.2, 0.3]);
    q0[7] = 0.4;
    let v0 = [1.5, -0.7, 2.0, 0.3, 0.1, -0.2, 3.0];
    for quadrature in [Quadrature::Midpoint, Quadrature::Trapezoidal] {
        let qs = simulate(&mech, quadrature, h, &q0, &v0, 1000, |_, f| f.fill(0.0)).unwrap();
        let mut ws = Workspace::<f64>::new(&mech);
        let (mut d1, mut d2) = (vec![0.0; mech.nq()], vec![0.0; mech.nq()]);
        let mut first = None;
        for w in qs.windows(2) {
            let norm: f64 = w[1][..4].iter().map(|x| x * x).sum();
            assert!((norm - 1.0).abs() < 1e-13, "{quadrature:?}: |Q|² = {norm}");
            slot_derivatives(&mech, &mut ws, quadrature, &w[0], &w[1], h, &mut d1, &mut d2);
            let j = momentum_maps(&d2, &w[1]);
            let j0 = *first.get_or_insert(j);
            for a in 0..6 {
                // round-off only: a few 1e-15 per step over the 1000 steps
                assert!((j[a] - j0[a]).abs() < 5e-12 * (1.0 + j0[a].abs()), "{quadrature:?}: momentum {a} drifted from {} to {}", j0[a], j[a]);
            }
        }
        // the box really tumbles: its quaternion moves far from the start
        let last = &qs[qs.len() - 1];
        let dot: f64 = (0..4).map(|a| last[a] * q0[a]).sum();
        assert!(dot.abs() < 0.9, "{quadrature:?}: the box barely turned");
    }
}

#[test]
fn free_joint_slot_derivatives_equal_finite_differences() {
    let mech = Mechanics::new(free_box());
    let mut qa = vec![0.9, 0.1, -0.3, 0.3, 0.1, -0.2, 0.3, 0.4];
    let s: f64 = qa[..4].iter().map(|x: &f64| x * x).sum::<f64>().sqrt();
    qa[..4].iter_mut().for_each(|x| *x /= s);
    let qb: Vec<f64> = qa.iter().enumerate().map(|(i, x)| x + 0.01 * (i as f64 - 3.0) / 4.0).collect();
    let mut ws = Workspace::<f64>::new(&mech);
    let mut data = Data::<f64>::new(&mech.model);
    let n = mech.nq();
    for quadrature in [Quadrature::Midpoint, Quadrature::Trapezoidal] {
        let (mut d1, mut d2) = (vec![0.0; n], vec![0.0; n]);
        slot_derivatives(&mech, &mut ws, quadrature, &qa, &qb, 0.01, &mut d1, &mut d2);
        for i in 0..n {
            let eps = 1e-6;
            let fd = |which: usize, data: &mut Data<f64>| {
                let (mut a, mut b) = (qa.clone(), qb.clone());
                if which == 0 { a[i] += eps } else { b[i] += eps }
                let plus = discrete_lagrangian(&mech, data, quadrature, &a, &b, 0.01);
                if which == 0 { a[i] -= 2.0 * eps } else { b[i] -= 2.0 * eps }
                let minus = discrete_lagrangian(&mech, data, quadrature, &a, &b, 0.01);
                (plus - minus) / (2.0 * eps)
            };
            let (f1, f2) = (fd(0, &mut data), fd(1, &mut data));
            let scale = 1.0 + f1.abs().max(f2.abs());
            assert!((d1[i] - f1).abs() < 1e-6 * scale, "{quadrature:?} D1[{i}] = {} vs {f1}", d1[i]);
            assert!((d2[i] - f2).abs() < 1e-6 * scale, "{quadrature:?} D2[{i}] = {} vs {f2}", d2[i]);
        }
    }
}
