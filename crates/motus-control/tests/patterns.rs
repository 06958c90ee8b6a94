//! The controller patterns against closed forms: computed torque's error dynamics, PID's
//! equilibrium with and without integral action, torque-program playback reproducing a
//! motion, and LQR gains against SciPy's Riccati solution and the LQ cost identity.

use motus_control::{dlqr, linearize, simulate, ComputedTorque, Controller, Lqr, Pid, Reference, SimulationOptions, TorqueProgram};
use motus_core::{generalized_gravity, models::arm2, Data, Integrator};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

mod common;
use common::three_link;

/// No torques.
struct Passive;

impl Controller for Passive {
    fn torques(&mut self, _: &motus_core::Model, _: f64, _: &[f64], _: &[f64], tau: &mut [f64]) {
        tau.fill(0.0);
    }
}

fn options(duration: f64) -> SimulationOptions {
    SimulationOptions { duration, control_rate: 1000.0, integrator: Integrator::Rk4 { step: 2.5e-4 } }
}

#[test]
fn computed_torque_error_is_critically_damped() {
    let m = arm2();
    let target = vec![0.6, 0.9];
    let q0 = vec![0.2, 0.4];
    let omega = 8.0;
    let mut ct = ComputedTorque::critically_damped(&m, omega, Reference::Constant(target.clone()));
    let rec = simulate(&m, &mut ct, &q0, &[0.0, 0.0], &options(1.5)).unwrap();
    let mut worst = 0.0f64;
    for (t, q) in rec.time.iter().zip(&rec.q) {
        for j in 0..2 {
            let e0 = target[j] - q0[j];
            let exact = e0 * (1.0 + omega * t) * (-omega * t).exp();
            worst = worst.max(((target[j] - q[j]) - exact).abs() / e0.abs());
        }
    }
    // The torque is held for 1 ms between control instants: an O(h) departure.
    assert!(worst < 2e-3, "error against e0 (1 + ωt) e^(−ωt): {worst}");
}

#[test]
fn computed_torque_tracks_a_minimum_jerk_reach() {
    let m = arm2();
    let reference = Reference::MinimumJerk { from: vec![0.1, 0.2], to: vec![1.0, 1.4], start: 0.2, duration: 0.8 };
    let mut ct = ComputedTorque::critically_damped(&m, 20.0, reference.clone());
    let rec = simulate(&m, &mut ct, &[0.1, 0.2], &[0.0, 0.0], &options(1.5)).unwrap();
    let (mut qd, mut vd, mut ad) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    let mut worst = 0.0f64;
    for (t, q) in rec.time.iter().zip(&rec.q) {
        reference.at(*t, &mut qd, &mut vd, &mut ad);
        worst = worst.max((q[0] - qd[0]).abs()).max((q[1] - qd[1]).abs());
    }
    assert!(worst < 2e-3, "tracking error {worst} rad on a 1.2 rad reach");
    let last = rec.q.last().unwrap();
    assert!((last[0] - 1.0).abs() < 1e-5 && (last[1] - 1.4).abs() < 1e-5);
}

#[test]
fn pid_settles_where_stiffness_balances_gravity_and_integral_action_removes_the_offset() {
    let m = arm2();
    let target = vec![0.8, 0.5];
    let mut data = Data::new(&m);
    for (ki, tolerance) in [(0.0, None), (400.0, Some(1e-4))] {
        let mut pid = Pid::new(vec![300.0, 150.0], vec![30.0, 12.0], vec![ki, ki / 2.0], Reference::Constant(target.clone()));
        let rec = simulate(&m, &mut pid, &[0.0, 0.0], &[0.0, 0.0], &options(12.0)).unwrap();
        let q = rec.q.last().unwrap();
        let g = generalized_gravity(&m, &mut data, q).as_slice().to_vec();
        match tolerance {
            None => {
                for j in 0..2 {
                    let balance = pid.kp[j] * (target[j] - q[j]) - g[j];
                    assert!(balance.abs() < 1e-6 * g[j].abs().max(1.0), "k_p e = g(q) at rest: {balance}");
                    assert!((target[j] - q[j]).abs() > 1e-3, "a proportional servo leaves an offset");
                }
            }
            Some(tol) => assert!((target[0] - q[0]).abs() < tol && (target[1] - q[1]).abs() < tol, "integral action: {q:?}"),
        }
    }
}

#[test]
fn torque_programs_replay_motions_and_keep_relative_timing() {
    let m = arm2();
    let reference = Reference::MinimumJerk { from: vec![0.0, 0.0], to: vec![0.7, 1.1], start: 0.1, duration: 0.6 };
    let mut ct = ComputedTorque::critically_damped(&m, 15.0, reference);
    let opts = options(1.0);
    let rec = simulate(&m, &mut ct, &[0.0, 0.0], &[0.0, 0.0], &opts).unwrap();
    let mut program = TorqueProgram { times: rec.time.clone(), torques: rec.tau.clone(), time_scale: 1.0, amplitude: 1.0 };
    let replay = simulate(&m, &mut program, &[0.0, 0.0], &[0.0, 0.0], &opts).unwrap();
    let worst = rec.q.iter().zip(&replay.q).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max);
    assert!(worst < 1e-9, "the dynamics filter the same torques into the same motion: {worst}");
    let mut slow = TorqueProgram { time_scale: 2.0, amplitude: 0.5, ..program };
    let (mut a, mut b) = (vec![0.0; 2], vec![0.0; 2]);
    for k in [100, 400, 650] {
        let t = rec.time[k];
        slow.torques(&m, 2.0 * t, &[0.0; 2], &[0.0; 2], &mut a);
        b.copy_from_slice(&rec.tau[k]);
        assert!((a[0] - 0.5 * b[0]).abs() < 1e-12 && (a[1] - 0.5 * b[1]).abs() < 1e-12, "event at {t} s plays at {} s", 2.0 * t);
    }
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[test]
fn discrete_lqr_matches_scipy_and_the_lq_cost() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/golden/scipy_dare.json");
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for case in golden["cases"].as_array().unwrap() {
        let (a, b, q, r) = (matrix(&case["A"]), matrix(&case["B"]), matrix(&case["Q"]), matrix(&case["R"]));
        let (k, p) = dlqr(&a, &b, &q, &r).unwrap();
        let (pg, kg) = (matrix(&case["P"]), matrix(&case["K"]));
        assert!((&p - &pg).amax() / pg.amax() < 1e-9 && (&k - &kg).amax() / kg.amax() < 1e-9, "P and K against SciPy");
        // Σ xᵀQx + uᵀRu along the closed loop from x₀ equals x₀ᵀPx₀.
        let mut x = DVector::from_element(a.nrows(), 1.0);
        let expected = (x.transpose() * &p * &x)[0];
        let mut cost = 0.0;
        for _ in 0..5000 {
            let u = -(&k * &x);
            cost += (x.transpose() * &q * &x)[0] + (u.transpose() * &r * &u)[0];
            x = &a * &x + &b * u;
        }
        assert!((cost - expected).abs() < 1e-9 * expected, "{cost} vs {expected}");
    }
}

#[test]
fn scheduled_lqr_holds_postures_away_from_hanging() {
    let m = arm2();
    let h = 1e-3;
    let q_weight = DMatrix::from_diagonal(&DVector::from_vec(vec![100.0, 100.0, 1.0, 1.0]));
    let r_weight = DMatrix::identity(2, 2) * 0.01;
    let postures = vec![vec![0.8, 0.6], vec![1.6, 1.2]];
    let (a, b) = linearize(&m, &postures[0], &[0.0, 0.0], &{
        let mut d = Data::new(&m);
        generalized_gravity(&m, &mut d, &postures[0]).as_slice().to_vec()
    }, h)
    .unwrap();
    let (k, _) = dlqr(&a, &b, &q_weight, &r_weight).unwrap();
    let closed = &a - &b * &k;
    let radius = closed.complex_eigenvalues().iter().map(|e| e.norm()).fold(0.0, f64::max);
    assert!(radius < 1.0, "closed-loop spectral radius {radius}");
    for (start, expect) in [(vec![0.9, 0.5], 0usize), (vec![1.5, 1.3], 1)] {
        let mut lqr = Lqr::scheduled(&m, &postures, &q_weight, &r_weight, h).unwrap();
        let rec = simulate(&m, &mut lqr, &start, &[0.0, 0.0], &SimulationOptions { duration: 3.0, control_rate: 1.0 / h, integrator: Integrator::Rk4 { step: 2.5e-4 } }).unwrap();
        assert_eq!(lqr.active(), expect, "the nearest operating point is used");
        let q = rec.q.last().unwrap();
        let target = &postures[expect];
        assert!((q[0] - target[0]).abs() < 1e-6 && (q[1] - target[1]).abs() < 1e-6, "settles at {target:?}: {q:?}");
    }
}

#[test]
fn kinematic_task_reaches_with_the_secondary_criterion_in_the_null_space() {
    use motus_control::{Criterion, KinematicTask};
    let m = three_link();
    let goal = nalgebra::Vector3::new(0.35, -0.55, 0.0);
    let q0 = vec![0.3, 0.4, 0.5];
    let opts = options(2.0);
    let mut finals = vec![];
    for criterion in [Criterion::None, Criterion::JointLimitComfort, Criterion::MinimumTorqueChange] {
        let mut task = KinematicTask::new(&m, 0, goal, [0.1, 1.0], criterion);
        let rec = simulate(&m, &mut task, &q0, &[0.0; 3], &opts).unwrap();
        let q = rec.q.last().unwrap().clone();
        let mut d = Data::new(&m);
        motus_core::forward_kinematics_position(&m, &mut d, &q);
        let tip = d.world_from_body[2].transform_point(&nalgebra::Vector3::new(0.0, -0.3, 0.0));
        assert!((tip - goal).norm() < 1e-3, "{criterion:?}: tip {tip:?}");
        finals.push((q, rec));
    }
    let comfort = |q: &[f64]| -> f64 { q.iter().map(|x| (x / 5.0).powi(2)).sum() };
    assert!(comfort(&finals[1].0) < comfort(&finals[0].0) - 1e-4, "comfort criterion moves toward mid-range: {:?} vs {:?}", finals[1].0, finals[0].0);
    let mut d = Data::new(&m);
    let g0 = generalized_gravity(&m, &mut d, &q0).as_slice().to_vec();
    let mut change = |q: &[f64]| -> f64 { generalized_gravity(&m, &mut d, q).iter().zip(&g0).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt() };
    let (plain, smooth) = (change(&finals[0].0), change(&finals[2].0));
    assert!(smooth < 0.95 * plain, "minimum torque change keeps the static torques nearer their start: {smooth} vs {plain} N·m");
}

#[test]
fn contact_point_follows_its_error_dynamics_with_minimal_torques() {
    use motus_control::ContactPoint;
    let m = arm2();
    let hand = m.markers.iter().position(|k| k.name == "hand").unwrap();
    let (body, point) = (m.markers[hand].body.unwrap(), m.markers[hand].offset);
    let q0 = vec![0.4, 0.6];
    let mut d = Data::new(&m);
    motus_core::forward_kinematics_position(&m, &mut d, &q0);
    let x0 = d.world_from_body[body].transform_point(&point);
    let goal = x0 + nalgebra::Vector3::new(0.08, 0.05, 0.0);
    let omega = 6.0;
    let mut contact = ContactPoint::new(&m, body, point, goal, omega);
    let rec = simulate(&m, &mut contact, &q0, &[0.0, 0.0], &SimulationOptions { duration: 1.5, control_rate: 2000.0, integrator: Integrator::Rk4 { step: 2.5e-4 } }).unwrap();
    let e0 = (goal - x0).norm();
    let mut worst = 0.0f64;
    for (t, q) in rec.time.iter().zip(&rec.q) {
        motus_core::forward_kinematics_position(&m, &mut d, q);
        let e = (goal - d.world_from_body[body].transform_point(&point)).norm();
        worst = worst.max((e - e0 * (1.0 + omega * t) * (-omega * t).exp()).abs() / e0);
    }
    assert!(worst < 2e-3, "point error against e0 (1 + ωt) e^(−ωt): {worst}");
    assert_eq!(rec.internal_names, ["contact_fx_N", "contact_fy_N", "contact_fz_N"]);
}

#[test]
fn nmpc_tracks_within_torque_bounds() {
    use motus_control::Nmpc;
    let m = arm2();
    let reference = Reference::MinimumJerk { from: vec![0.2, 0.4], to: vec![0.9, 1.3], start: 0.1, duration: 0.8 };
    let (mut qd, mut vd, mut ad) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    let opts = SimulationOptions { duration: 1.2, control_rate: 100.0, integrator: Integrator::Rk4 { step: 2.5e-3 } };
    let mut results = vec![];
    for bound in [50.0, 4.0] {
        let mut nmpc = Nmpc::new(&m, reference.clone(), 5, 0.01, vec![[-bound, bound]; 2]);
        let rec = simulate(&m, &mut nmpc, &[0.2, 0.4], &[0.0, 0.0], &opts).unwrap();
        let mut sq = 0.0;
        for (t, q) in rec.time.iter().zip(&rec.q) {
            reference.at(*t, &mut qd, &mut vd, &mut ad);
            sq += (q[0] - qd[0]).powi(2) + (q[1] - qd[1]).powi(2);
        }
        let rms = (sq / (2 * rec.time.len()) as f64).sqrt();
        let peak = rec.tau.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(peak <= bound + 1e-12, "torques within ±{bound}: {peak}");
        results.push((rms, peak));
    }
    eprintln!("NMPC (RMS rad, peak N·m) with ±50 and ±4 N·m: {results:?}");
    assert!(results[0].0 < 2e-3, "tracking RMS with loose bounds: {} rad", results[0].0);
    assert!(results[1].0 > results[0].0 && (results[1].1 - 4.0).abs() < 1e-9, "tight bounds saturate and track worse: {results:?}");
}

/// Rusta et al. 2023 eqs. 29-34: a known hand force (a push-like profile rising to 40 N forward and 30 N
/// down over 0.5 s) enters the NMPC's prediction as `τ = Jᵀ f`; the plant feels it either way.
/// Tracking with the force in the model is far better than treating it as a disturbance.
#[test]
fn nmpc_predicts_with_known_hand_forces() {
    use motus_control::{ExternalForce, Nmpc, WithForces};
    let m = arm2();
    let forearm = m.body_id("forearm").unwrap();
    let push = ExternalForce {
        body: forearm,
        point: nalgebra::Vector3::new(0.0, -0.3411, 0.0),
        times: vec![0.0, 0.2, 0.7, 1.2],
        forces: vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::new(10.0, -5.0, 0.0), nalgebra::Vector3::new(40.0, -30.0, 0.0), nalgebra::Vector3::zeros()],
        pushrim_axle: None,
    };
    let reference = Reference::MinimumJerk { from: vec![0.2, 0.4], to: vec![0.9, 1.3], start: 0.1, duration: 0.8 };
    let (mut qd, mut vd, mut ad) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    let opts = SimulationOptions { duration: 1.2, control_rate: 100.0, integrator: Integrator::Rk4 { step: 2.5e-3 } };
    let mut rms = vec![];
    for known in [false, true] {
        let mut nmpc = Nmpc::new(&m, reference.clone(), 5, 0.01, vec![[-60.0, 60.0]; 2]);
        if known {
            nmpc.known_forces = vec![push.clone()];
        }
        let mut plant = WithForces::new(&m, Box::new(nmpc), vec![push.clone()]);
        let rec = simulate(&m, &mut plant, &[0.2, 0.4], &[0.0, 0.0], &opts).unwrap();
        let mut sq = 0.0;
        for (t, q) in rec.time.iter().zip(&rec.q) {
            reference.at(*t, &mut qd, &mut vd, &mut ad);
            sq += (q[0] - qd[0]).powi(2) + (q[1] - qd[1]).powi(2);
        }
        rms.push((sq / (2 * rec.time.len()) as f64).sqrt());
    }
    eprintln!("NMPC tracking RMS under a hand force: unknown {:.2e} rad, known {:.2e} rad", rms[0], rms[1]);
    assert!(rms[1] < 2e-3 && rms[1] < 0.2 * rms[0], "known forces {} rad, unknown {} rad", rms[1], rms[0]);
}

/// Rusta et al. 2023 eqs. 29-32: a pushrim reaction given by its radial and tangential components is
/// rotated by the hand's angle `φ` about the axle (`R_x = R_r cos φ − R_t sin φ`,
/// `R_y = R_r sin φ + R_t cos φ`), and its joint torques are those of that ground force.
#[test]
fn pushrim_reaction_follows_the_hand_around_the_axle() {
    use motus_control::{ExternalForce, WithForces};
    use nalgebra::Vector3;
    let m = arm2();
    let forearm = m.body_id("forearm").unwrap();
    let hand = Vector3::new(0.0, -0.3411, 0.0);
    let axle = Vector3::new(0.05, -0.55, 0.0);
    let (rr, rt) = (-12.0, 35.0);
    let pushrim = ExternalForce { body: forearm, point: hand, times: vec![0.0], forces: vec![Vector3::new(rr, rt, 0.0)], pushrim_axle: Some(axle) };
    for q in [[-0.87, 0.9], [-0.3, 1.4], [0.2, 0.6]] {
        let mut d = motus_core::Data::new(&m);
        motus_core::forward_kinematics_position(&m, &mut d, &q);
        let x = d.world_from_body[forearm].transform_point(&hand);
        let phi = (x.y - axle.y).atan2(x.x - axle.x);
        let expected = Vector3::new(rr * phi.cos() - rt * phi.sin(), rr * phi.sin() + rt * phi.cos(), 0.0);
        assert!((pushrim.in_ground(0.3, &x) - expected).norm() < 1e-12);
        let ground = ExternalForce { pushrim_axle: None, forces: vec![expected], ..pushrim.clone() };
        let torques = |f: ExternalForce| {
            let mut w = WithForces::new(&m, Box::new(Passive), vec![f]);
            let mut tau = [0.0; 2];
            w.torques(&m, 0.3, &q, &[0.0, 0.0], &mut tau);
            tau
        };
        let (a, b) = (torques(pushrim.clone()), torques(ground));
        assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12, "{a:?} vs {b:?}");
        assert!((expected.norm() - (rr * rr + rt * rt).sqrt()).abs() < 1e-12);
    }
}
