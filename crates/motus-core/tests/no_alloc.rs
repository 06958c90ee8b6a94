//! Hot paths allocate nothing: a counting global allocator watches every algorithm after
//! `Data` is built.
#![allow(unsafe_code)]

mod common;
use common::{random_q, Rng};
use motus_core::{
    aba, body_jacobian, com_jacobian, crba, Constraint, ConstraintSet, Enforcement, forward_kinematics, forward_kinematics_position, generalized_gravity,
    marker_kinematics, models, nonlinear_effects, rnea, Data, DynamicsDerivatives, Force, Integrator, ReferenceFrame,
    Simulator,
};
#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::count;
use nalgebra::Vector3;

#[test]
fn algorithms_do_not_allocate_after_setup() {
    let model = models::human40();
    let mut rng = Rng(3);
    let q = random_q(&model, &mut rng);
    let v = rng.vec(model.nv, -1.0, 1.0);
    let a = rng.vec(model.nv, -1.0, 1.0);
    let fext = vec![Force::<f64>::zero(); model.nbodies()];
    let mut data = Data::<f64>::new(&model);
    let mut deriv = DynamicsDerivatives::new(&model);
    let mut sim = Simulator::new(&model, Integrator::DormandPrince { rtol: 1e-8, atol: 1e-8, max_step: 0.01 });
    let mut rk4 = Simulator::new(&model, Integrator::Rk4 { step: 1e-3 });
    let mut y: Vec<f64> = q.iter().chain(v.iter()).copied().collect();
    let mut y2 = y.clone();
    let mut y3 = y.clone();
    let hand = model.body_id("hand_r").expect("human40 has a right hand");
    let ground = Constraint::PointToPoint { a: (hand, Vector3::zeros()), b: (None, Vector3::new(0.3, 0.2, 1.0)) };
    let mut set = ConstraintSet::new(&model, vec![ground], Enforcement::Lagrange { alpha: 10.0, beta: 10.0 });
    let mut ddq = vec![0.0; model.nv];
    set.acceleration(&model, &q, &v, &a, &mut ddq).ok();
    let checks: Vec<(&str, usize)> = vec![
        ("forward_kinematics_position", count(|| forward_kinematics_position(&model, &mut data, &q))),
        ("forward_kinematics", count(|| forward_kinematics(&model, &mut data, &q, &v, &a))),
        ("marker_kinematics", count(|| marker_kinematics(&model, &mut data))),
        ("rnea", count(|| rnea(&model, &mut data, &q, &v, &a, Some(&fext)).len())),
        ("nonlinear_effects", count(|| nonlinear_effects(&model, &mut data, &q, &v).len())),
        ("generalized_gravity", count(|| generalized_gravity(&model, &mut data, &q).len())),
        ("crba", count(|| crba(&model, &mut data, &q).len())),
        ("aba", count(|| aba(&model, &mut data, &q, &v, &a, None).map(|x| x.len()).ok())),
        ("body_jacobian", count(|| body_jacobian(&model, &mut data, hand, ReferenceFrame::World).len())),
        ("com_jacobian", count(|| com_jacobian(&model, &mut data).len())),
        ("rnea_derivatives", count(|| deriv.rnea_derivatives(&model, &q, &v, &a))),
        ("aba_derivatives", count(|| deriv.aba_derivatives(&model, &q, &v, &a).ok())),
        ("simulate (Dormand-Prince)", count(|| sim.simulate(&model, 0.0, 0.05, &mut y, |_, _, _, _| {}, |_, _| {}).ok())),
        ("simulate (RK4)", count(|| rk4.simulate(&model, 0.0, 0.01, &mut y2, |_, _, _, _| {}, |_, _| {}).ok())),
        ("simulate_constrained (RK4)", count(|| rk4.simulate_constrained(&model, &mut set, 0.0, 0.01, &mut y3, |_, _, _, _| {}, |_, _| {}).ok())),
        ("ConstraintSet::acceleration", count(|| set.acceleration(&model, &q, &v, &a, &mut ddq).ok())),
    ];
    assert_eq!(count(|| vec![1u8; 4]), 1, "the counting allocator must see allocations");
    let offenders: Vec<_> = checks.iter().filter(|(_, n)| *n > 0).collect();
    assert!(offenders.is_empty(), "allocations per call: {offenders:?}");
    eprintln!("Data<f64> for human40: {} heap bytes", data.heap_bytes());
}
