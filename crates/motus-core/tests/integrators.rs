//! Integrators: energy conservation of a passive 10-link pendulum, convergence orders, and
//! unit quaternions on a free-floating body.

mod common;
use motus_core::{
    forward_kinematics, kinetic_energy, models, potential_energy, BodySpec, Coordinate, CoordinateKind, Data,
    Integrator, JointKind, JointSpec, Model, ModelBuilder, Pose, Simulator,
};
use nalgebra::{Matrix3, Vector3};

fn pendulum(links: usize) -> Model {
    let mut b = ModelBuilder::new("pendulum");
    for k in 0..links {
        b.bodies.push(BodySpec {
            name: format!("link{k}"),
            parent: if k == 0 { "ground".into() } else { format!("link{}", k - 1) },
            mass: 1.0,
            com: Vector3::new(0.0, 0.0, -0.15),
            inertia_com: Matrix3::from_diagonal(&Vector3::new(0.008, 0.008, 0.001)),
            massless: false,
            joint: JointSpec {
                name: format!("j{k}"),
                kind: JointKind::Revolute { axis: if k % 3 == 2 { Vector3::x() } else { Vector3::y() } },
                placement: Pose::new(Matrix3::identity(), Vector3::new(0.0, 0.0, if k == 0 { 0.0 } else { -0.3 })),
                child_placement: Pose::identity(),
                coordinates: vec![Coordinate::new(format!("q{k}"), CoordinateKind::Rotational)],
            },
        });
    }
    b.compile().unwrap()
}

fn energy(model: &Model, data: &mut Data<f64>, y: &[f64]) -> f64 {
    let (q, v) = y.split_at(model.nq);
    forward_kinematics(model, data, q, v, &vec![0.0; model.nv]);
    kinetic_energy(model, data) + potential_energy(model, data)
}

#[test]
fn dormand_prince_conserves_energy_of_a_ten_link_pendulum() {
    let model = pendulum(10);
    let mut data = Data::<f64>::new(&model);
    let mut y: Vec<f64> = (0..model.nq).map(|k| 0.3 + 0.1 * k as f64).chain(vec![0.0; model.nv]).collect();
    let e0 = energy(&model, &mut data, &y);
    let mut sim = Simulator::new(&model, Integrator::DormandPrince { rtol: 1e-10, atol: 1e-10, max_step: 0.01 });
    let mut worst = 0.0f64;
    let mut energies = vec![];
    let stats = sim
        .simulate(&model, 0.0, 10.0, &mut y, |_, _, _, _| {}, |_, y| energies.push(y.to_vec()))
        .unwrap();
    for y in &energies {
        worst = worst.max((energy(&model, &mut data, y) - e0).abs());
    }
    let scale = e0.abs().max(1.0);
    assert!(worst / scale < 1e-7, "relative energy drift {:e} over {} steps", worst / scale, stats.steps);
    assert!(stats.steps > 100, "the pendulum must actually move: {stats:?}");
}

/// Error at t = 1 s against a tight reference shrinks as h^p: p ≈ 4 for RK4, ≈ 1 for Euler.
#[test]
fn fixed_step_integrators_converge_at_their_order() {
    let model = models::arm2();
    let y0 = vec![1.0, 0.5, 0.0, 0.0];
    let run = |integrator| {
        let mut y = y0.clone();
        Simulator::new(&model, integrator).simulate(&model, 0.0, 1.0, &mut y, |_, _, _, _| {}, |_, _| {}).unwrap();
        y
    };
    let reference = run(Integrator::DormandPrince { rtol: 1e-13, atol: 1e-13, max_step: 1e-3 });
    let err = |y: Vec<f64>| y.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let (e1, e2) = (err(run(Integrator::Rk4 { step: 0.01 })), err(run(Integrator::Rk4 { step: 0.005 })));
    let order = (e1 / e2).log2();
    assert!((3.5..4.6).contains(&order), "RK4 order {order} ({e1:e}, {e2:e})");
    let (e1, e2) = (err(run(Integrator::SemiImplicitEuler { step: 1e-3 })), err(run(Integrator::SemiImplicitEuler { step: 5e-4 })));
    let order = (e1 / e2).log2();
    assert!((0.8..1.3).contains(&order), "Euler order {order}");
}

#[test]
fn quaternions_stay_unit_and_a_torque_callback_drives_the_motion() {
    let model = models::human40();
    let mut y = model.default_q();
    y.extend(vec![0.0; model.nv]);
    y[model.nq] = 1.0; // spin about x
    y[model.nq + 2] = 0.5;
    let knee = model.v_index("knee_flexion_r").unwrap();
    let mut sim = Simulator::new(&model, Integrator::Rk4 { step: 1e-3 });
    let mut max_norm_err = 0.0f64;
    sim.simulate(
        &model,
        0.0,
        0.5,
        &mut y,
        |_, _, _, tau| tau[knee] = 5.0,
        |_, y| {
            let n = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3]).sqrt();
            max_norm_err = max_norm_err.max((n - 1.0).abs());
        },
    )
    .unwrap();
    assert!(max_norm_err < 1e-14, "quaternion norm error {max_norm_err:e}");
    assert!(y[model.q_index("knee_flexion_r").unwrap()] > 0.01, "the knee torque must flex the knee");
}

#[test]
fn a_diverging_simulation_reports_time_and_coordinate() {
    let model = models::arm2();
    let mut y = vec![0.0, 0.0, 0.0, 0.0];
    let err = Simulator::new(&model, Integrator::Rk4 { step: 0.01 })
        .simulate(&model, 0.0, 1.0, &mut y, |t, _, _, tau| tau[1] = if t > 0.3 { f64::NAN } else { 0.0 }, |_, _| {})
        .unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("not finite") && msg.contains("t = 0.3"), "{msg}");
}
