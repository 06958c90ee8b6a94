//! Closed loops and contacts: constraint drift and energy conservation of passive constrained
//! systems (constraint forces do no work), the penalty scheme converging to the multipliers as
//! the stiffness grows (Multon et al. 1997 eq. 2), on a point-on-plane, a four-bar loop, a point on an
//! ellipse of an ellipsoid, and a coupler.

use motus_control::{simulate_constrained, Constraint, ConstraintSet, Controller, Enforcement, SimulationOptions};
use motus_core::{kinetic_energy, models::arm2, potential_energy, Data, Integrator, Model};
use nalgebra::{DMatrix, Vector3};

mod common;
use common::three_link;

struct Passive;

impl Controller for Passive {
    fn torques(&mut self, _: &Model, _: f64, _: &[f64], _: &[f64], tau: &mut [f64]) {
        tau.fill(0.0);
    }
}

const TIP: Vector3<f64> = Vector3::new(0.0, -0.3, 0.0);

fn tip(m: &Model, q: &[f64]) -> Vector3<f64> {
    let mut d = Data::new(m);
    motus_core::forward_kinematics_position(m, &mut d, q);
    d.world_from_body[m.nbodies() - 1].transform_point(&TIP)
}

fn energy(m: &Model, q: &[f64], v: &[f64]) -> f64 {
    let mut d = Data::new(m);
    motus_core::forward_kinematics(m, &mut d, q, v, &vec![0.0; m.nv]);
    kinetic_energy(m, &d) + potential_energy(m, &d)
}

/// Runs a passive constrained motion; returns (largest |Φ|, largest energy change, final q).
fn passive(m: &Model, set: &mut ConstraintSet, q0: &[f64], v0: &[f64], duration: f64) -> (f64, f64, Vec<f64>) {
    let opts = SimulationOptions { duration, control_rate: 500.0, integrator: Integrator::Rk4 { step: 2.5e-4 } };
    let rec = simulate_constrained(m, &mut Passive, Some(set), q0, v0, &opts).unwrap();
    let e0 = energy(m, q0, v0);
    let (mut drift, mut de) = (0.0f64, 0.0f64);
    for (q, v) in rec.q.iter().zip(&rec.v) {
        drift = drift.max(set.largest_violation(m, q));
        de = de.max((energy(m, q, v) - e0).abs());
    }
    eprintln!("{}: largest violation {drift:.1e}, energy change {de:.1e} J", set.constraints.len());
    (drift, de, rec.q.last().unwrap().clone())
}

/// A velocity consistent with the constraints (in the null space of their Jacobian, from
/// finite differences of Φ), of norm `speed`.
fn consistent_velocity(m: &Model, set: &mut ConstraintSet, q: &[f64], speed: f64) -> Vec<f64> {
    let n = m.nv;
    let phi0 = set.violations(m, q);
    let h = 1e-7;
    let jac = DMatrix::from_fn(phi0.len(), n, |r, c| {
        let mut qp = q.to_vec();
        qp[c] += h;
        (set.violations(m, &qp)[r] - phi0[r]) / h
    });
    // Project a fixed direction onto the null space: (I − J⁺J) u.
    let u = nalgebra::DVector::from_iterator(n, (0..n).map(|k| 1.0 + 0.3 * k as f64));
    let p = jac.clone().pseudo_inverse(1e-12).unwrap();
    let w = &u - &p * (&jac * &u);
    (0..n).map(|k| w[k] * speed / w.norm()).collect()
}

#[test]
fn tip_on_a_plane_conserves_energy_without_drift() {
    let m = three_link();
    let q0 = vec![0.4, 0.3, 0.2];
    let y0 = tip(&m, &q0).y;
    let lagrange = Enforcement::Lagrange { alpha: 20.0, beta: 20.0 };
    let constraint = Constraint::PointOnPlane { body: 2, point: TIP, normal: Vector3::y(), offset: y0 };
    let mut set = ConstraintSet::new(&m, vec![constraint.clone()], lagrange);
    let v0 = consistent_velocity(&m, &mut set, &q0, 1.0);
    let (drift, de, reference) = passive(&m, &mut set, &q0, &v0, 2.0);
    assert!(drift < 1e-7 && de < 1e-5, "drift {drift} m, energy change {de} J");
    // Penalty springs approach the multipliers as k grows (Multon et al. 1997 eq. 2).
    let mut errors = vec![];
    for k in [1e4, 1e6] {
        let mut pen = ConstraintSet::new(&m, vec![constraint.clone()], Enforcement::Penalty { stiffness: k, damping: 2.0 * k.sqrt() });
        let (pdrift, _, q) = passive(&m, &mut pen, &q0, &v0, 0.5);
        let mut lag = ConstraintSet::new(&m, vec![constraint.clone()], lagrange);
        let (_, _, ql) = passive(&m, &mut lag, &q0, &v0, 0.5);
        errors.push((q.iter().zip(&ql).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max), pdrift));
    }
    assert!(errors[1].0 < 0.1 * errors[0].0 && errors[1].1 < 0.1 * errors[0].1, "penalty error falls with k: {errors:?}");
    let _ = reference;
}

#[test]
fn four_bar_loop_closed_by_a_point_to_point_constraint() {
    let m = three_link();
    let q0 = vec![0.5, -0.6, 0.9];
    let pin = tip(&m, &q0);
    let mut set = ConstraintSet::new(&m, vec![Constraint::PointToPoint { a: (2, TIP), b: (None, pin) }], Enforcement::Lagrange { alpha: 20.0, beta: 20.0 });
    let v0 = consistent_velocity(&m, &mut set, &q0, 2.0);
    let (drift, de, q) = passive(&m, &mut set, &q0, &v0, 2.0);
    assert!(drift < 1e-7 && de < 1e-5, "loop closure drift {drift} m, energy change {de} J");
    assert!((tip(&m, &q) - pin).norm() < 1e-7 && q.iter().zip(&q0).any(|(a, b)| (a - b).abs() > 0.05), "the linkage moves with its tip pinned");
}

#[test]
fn hand_glides_on_an_ellipsoid_and_coupled_joints_follow() {
    let m = arm2();
    let q0 = vec![0.6, 0.8];
    let hand = m.markers.iter().find(|k| k.name == "hand").unwrap();
    let (body, point) = (hand.body.unwrap(), hand.offset);
    let mut d = Data::new(&m);
    motus_core::forward_kinematics_position(&m, &mut d, &q0);
    let x0 = d.world_from_body[body].transform_point(&point);
    let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.4).into_inner();
    let radii = Vector3::new(0.15, 0.35, 0.3);
    // Centre placed so that the hand starts on the surface, 0.15 m along the first axis.
    let center = x0 - rot.column(0) * radii.x;
    let mut set = ConstraintSet::new(&m, vec![Constraint::PointOnEllipsoid { body, point, center, axes: rot, radii }], Enforcement::Lagrange { alpha: 20.0, beta: 20.0 });
    assert!(set.violations(&m, &q0)[0].abs() < 1e-12);
    let v0 = consistent_velocity(&m, &mut set, &q0, 1.0);
    let (drift, de, _) = passive(&m, &mut set, &q0, &v0, 2.0);
    assert!(drift < 1e-7 && de < 1e-5, "ellipsoid drift {drift}, energy change {de} J");
    let mut coupled = ConstraintSet::new(&m, vec![Constraint::Coupler { dependent: 1, independent: 0, ratio: 0.5, offset: 0.5 }], Enforcement::Lagrange { alpha: 20.0, beta: 20.0 });
    let q = vec![0.6, 0.8];
    let (drift, de, _) = passive(&m, &mut coupled, &q, &[1.0, 0.5], 2.0);
    assert!(drift < 1e-8 && de < 1e-5, "coupler drift {drift}, energy change {de} J");
}

