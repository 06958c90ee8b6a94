//! The built-in 11-DOF shoulder-arm (Multon et al. 1997 §5 and appendix B): the scapula's two contact
//! points stay on the thorax ellipsoid within 1e-8 m for 10 s under Lagrange multipliers with
//! Baumgarte stabilization while computed torque abducts the arm, PID abduction reaches its
//! goal within 1° (the plain servo at 20 kHz, the stable PD at 50 Hz), the penalty scheme approaches the multipliers as k grows, and energy is
//! conserved in passive motion.

use motus_control::{simulate_constrained, ComputedTorque, ConstraintSet, Controller, Enforcement, Pid, Reference, SimulationOptions};
use motus_core::models::{shoulder11, shoulder11_constraints};
use motus_core::{kinetic_energy, potential_energy, Data, Integrator, Model};
use nalgebra::DMatrix;

struct Passive;

impl Controller for Passive {
    fn torques(&mut self, _: &Model, _: f64, _: &[f64], _: &[f64], tau: &mut [f64]) {
        tau.fill(0.0);
    }
}

const LAGRANGE: Enforcement = Enforcement::Lagrange { alpha: 20.0, beta: 20.0 };

fn energy(m: &Model, q: &[f64], v: &[f64]) -> f64 {
    let mut d = Data::new(m);
    motus_core::forward_kinematics(m, &mut d, q, v, &vec![0.0; m.nv]);
    kinetic_energy(m, &d) + potential_energy(m, &d)
}

/// The default posture, the abduction's index, and the posture abducted to 60°.
fn abduction_to_60(m: &Model) -> (Vec<f64>, usize, Vec<f64>) {
    let q0 = m.default_q();
    let abduction = m.q_index("shoulder_abduction").unwrap();
    let mut goal = q0.clone();
    goal[abduction] = 60f64.to_radians();
    (q0, abduction, goal)
}

#[test]
fn default_posture_is_on_the_thorax() {
    let m = shoulder11();
    assert_eq!((m.nq, m.nv), (11, 11));
    let q0 = m.default_q();
    let mut set = ConstraintSet::new(&m, shoulder11_constraints(&m), LAGRANGE);
    let phi = set.violations(&m, &q0);
    assert_eq!(phi.len(), 2);
    assert!(phi.iter().all(|x| x.abs() < 1e-12), "{phi:?}");
    // The clavicle is 0.125 m long, the upper arm hangs: elbow 0.29 m below the shoulder.
    let mut d = Data::new(&m);
    motus_core::forward_kinematics_position(&m, &mut d, &q0);
    let at = |name: &str| {
        let mk = m.markers.iter().find(|k| k.name == name).unwrap();
        d.world_from_body[mk.body.unwrap()].transform_point(&mk.offset)
    };
    assert!((at("elbow").y - (-0.007 - 0.2904)).abs() < 1e-4);
    assert!(at("wrist").y < at("elbow").y - 0.2);
}

#[test]
fn abduction_keeps_the_scapula_on_the_thorax_for_ten_seconds() {
    let m = shoulder11();
    let (q0, abduction, goal) = abduction_to_60(&m);
    let reference = Reference::MinimumJerk { from: q0.clone(), to: goal.clone(), start: 0.0, duration: 1.0 };
    let mut ctrl = ComputedTorque::critically_damped(&m, 20.0, reference);
    let mut set = ConstraintSet::new(&m, shoulder11_constraints(&m), LAGRANGE);
    let opts = SimulationOptions { duration: 10.0, control_rate: 1000.0, integrator: Integrator::Rk4 { step: 2.5e-4 } };
    let rec = simulate_constrained(&m, &mut ctrl, Some(&mut set), &q0, &vec![0.0; m.nv], &opts).unwrap();
    let drift = rec.q.iter().map(|q| set.largest_violation(&m, q)).fold(0.0, f64::max);
    assert!(drift < 1e-8, "largest |φ| over 10 s: {drift:e}");
    let error = (rec.q.last().unwrap()[abduction] - goal[abduction]).abs().to_degrees();
    assert!(error < 0.1, "abduction error {error}°");
    eprintln!("computed torque: largest |φ| {drift:.1e}, abduction error {error:.4}°");
}

/// PID per coordinate, gains scaled by each joint's inertia `Mₖₖ` (ω = 20 rad/s, critically
/// damped, integral action for gravity). The scapula's own inertia is small (1e-4 kg·m²
/// against 0.44 for the arm about the shoulder), so the derivative gains of the arm joints
/// make its counter-rotation modes fast: the plain servo must run at 20 kHz (at 1 kHz it
/// diverges). The stable PD (Tan et al. 2011) with the same gains runs at 50 Hz, follows the
/// 20 kHz servo's motion, and tends to it as its period shrinks.
#[test]
fn pid_abduction_reaches_its_goal() {
    let m = shoulder11();
    let (q0, abduction, goal) = abduction_to_60(&m);
    let pid = || Pid::scaled_by_inertia(&m, &q0, 20.0, Reference::MinimumJerk { from: q0.clone(), to: goal.clone(), start: 0.0, duration: 1.0 });
    let run = |ctrl: &mut Pid, duration: f64, rate: f64| {
        let mut set = ConstraintSet::new(&m, shoulder11_constraints(&m), LAGRANGE);
        let opts = SimulationOptions { duration, control_rate: rate, integrator: Integrator::Rk4 { step: 1.0 / rate } };
        let rec = simulate_constrained(&m, ctrl, Some(&mut set), &q0, &vec![0.0; m.nv], &opts).unwrap();
        let drift = rec.q.iter().map(|q| set.largest_violation(&m, q)).fold(0.0, f64::max);
        (rec, drift)
    };
    let (fast, drift) = run(&mut pid(), 3.0, 20000.0);
    let error = (fast.q.last().unwrap()[abduction] - goal[abduction]).abs().to_degrees();
    assert!(error < 1.0, "abduction error at steady state {error}°");
    assert!(drift < 1e-8, "largest |φ|: {drift:e}");

    let (slow, slow_drift) = run(&mut pid().stable(&m, shoulder11_constraints(&m), LAGRANGE, 0.02), 3.0, 50.0);
    let slow_error = (slow.q.last().unwrap()[abduction] - goal[abduction]).abs().to_degrees();
    assert!(slow_error < 1.0, "stable PD at 50 Hz: abduction error at steady state {slow_error}°");
    // φ = dᵀWd − 1 is dimensionless: 1e-5 is under 1 µm off the thorax. RK4 at 20 ms
    // integrates the Baumgarte-stabilized constraint less exactly than at 50 µs.
    assert!(slow_drift < 1e-5, "stable PD at 50 Hz: largest |φ| {slow_drift:e}");
    let apart = slow.q.iter().zip(fast.q.iter().step_by(400)).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max).to_degrees();
    assert!(apart < 1.5, "stable PD at 50 Hz vs PID at 20 kHz: largest joint-angle difference {apart}°");

    let (spd, _) = run(&mut pid().stable(&m, shoulder11_constraints(&m), LAGRANGE, 5e-5), 0.5, 20000.0);
    let converged = spd.q.iter().zip(&fast.q).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max).to_degrees();
    assert!(converged < 0.05, "stable PD vs PID, both at 20 kHz: largest difference {converged}°");
    eprintln!("PID at 20 kHz: abduction error {error:.3}°, largest |φ| {drift:.1e}; stable PD at 50 Hz: error {slow_error:.3}°, |φ| {slow_drift:.1e}, {apart:.3}° from the 20 kHz PID; at 20 kHz {converged:.1e}° from it");
}

#[test]
fn passive_motion_conserves_energy_and_penalty_approaches_multipliers() {
    let m = shoulder11();
    let mut q0 = m.default_q();
    q0[m.q_index("shoulder_abduction").unwrap()] = 0.5;
    q0[m.q_index("elbow_flexion").unwrap()] = 0.8;
    let mut set = ConstraintSet::new(&m, shoulder11_constraints(&m), LAGRANGE);
    // A velocity in the constraints' null space (finite-difference Jacobian).
    let phi0 = set.violations(&m, &q0);
    let h = 1e-7;
    let jac = DMatrix::from_fn(2, m.nv, |r, c| {
        let mut qp = q0.clone();
        qp[c] += h;
        (set.violations(&m, &qp)[r] - phi0[r]) / h
    });
    let u = nalgebra::DVector::from_iterator(m.nv, (0..m.nv).map(|k| 0.5 + 0.1 * k as f64));
    let w = &u - jac.clone().pseudo_inverse(1e-12).unwrap() * (&jac * &u);
    let v0: Vec<f64> = w.iter().copied().collect();
    let opts = SimulationOptions { duration: 1.0, control_rate: 1000.0, integrator: Integrator::Rk4 { step: 2.5e-4 } };
    let rec = simulate_constrained(&m, &mut Passive, Some(&mut set), &q0, &v0, &opts).unwrap();
    let e0 = energy(&m, &q0, &v0);
    let de = rec.q.iter().zip(&rec.v).map(|(q, v)| (energy(&m, q, v) - e0).abs()).fold(0.0, f64::max);
    assert!(de < 1e-4 * (1.0 + e0.abs()), "energy change {de} J of {e0} J");
    let reference = rec.q.last().unwrap().clone();
    // The scapula's own inertia is small (1e-4 kg·m²): stiff springs need short steps.
    let short = SimulationOptions { duration: 0.3, control_rate: 1000.0, integrator: Integrator::Rk4 { step: 2e-5 } };
    let mut lag = ConstraintSet::new(&m, shoulder11_constraints(&m), LAGRANGE);
    let ql = simulate_constrained(&m, &mut Passive, Some(&mut lag), &q0, &v0, &short).unwrap().q.last().unwrap().clone();
    let mut errors = vec![];
    for k in [1e3, 1e5] {
        let mut pen = ConstraintSet::new(&m, shoulder11_constraints(&m), Enforcement::Penalty { stiffness: k, damping: 0.005 * k.sqrt() });
        let q = simulate_constrained(&m, &mut Passive, Some(&mut pen), &q0, &v0, &short).unwrap().q.last().unwrap().clone();
        errors.push(q.iter().zip(&ql).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
    }
    assert!(errors[1] < 0.1 * errors[0], "penalty error against the multipliers falls with k: {errors:?}");
    assert!(reference.iter().all(|x| x.is_finite()));
}
