//! Times forward simulation of the 11-DOF shoulder-arm (`builtin:shoulder11`) with its
//! scapulothoracic contact (Lagrange multipliers, Baumgarte stabilization) during a 60°
//! abduction, as a real-time factor (simulated seconds per wall second):
//! - computed torque at 1 kHz, RK4 at 0.25 ms;
//! - PID per coordinate at 20 kHz, RK4 at 50 µs (a 1 kHz diagonal PID diverges on the
//!   scapula's light modes).
//!
//! Run: cargo run --release -p motus-control --example time_shoulder11

use motus_control::{simulate_constrained, ComputedTorque, ConstraintSet, Controller, Enforcement, Pid, Reference, SimulationOptions};
use motus_core::models::{shoulder11, shoulder11_constraints};
use motus_core::Integrator;
use std::time::Instant;

/// A name, a controller factory, the control rate (Hz) and the RK4 step (s).
type Case<'a> = (&'a str, Box<dyn Fn() -> Box<dyn Controller> + 'a>, f64, f64);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let m = shoulder11();
    let q0 = m.default_q();
    let abduction = m.q_index("shoulder_abduction").ok_or("no shoulder_abduction")?;
    let mut goal = q0.clone();
    goal[abduction] = 60f64.to_radians();
    let reference = Reference::MinimumJerk { from: q0.clone(), to: goal, start: 0.0, duration: 1.0 };
    let cases: [Case; 2] = [
        ("computed torque, 1 kHz, RK4 0.25 ms", Box::new(|| Box::new(ComputedTorque::critically_damped(&m, 20.0, reference.clone()))), 1000.0, 2.5e-4),
        ("PID, 20 kHz, RK4 50 µs", Box::new(|| Box::new(Pid::scaled_by_inertia(&m, &q0, 20.0, reference.clone()))), 20000.0, 5e-5),
    ];
    for (name, make, rate, step) in &cases {
        let duration = 2.0;
        let mut factors = vec![];
        for _ in 0..3 {
            let mut ctrl = make();
            let mut set = ConstraintSet::new(&m, shoulder11_constraints(&m), Enforcement::Lagrange { alpha: 20.0, beta: 20.0 });
            let opts = SimulationOptions { duration, control_rate: *rate, integrator: Integrator::Rk4 { step: *step } };
            let start = Instant::now();
            simulate_constrained(&m, ctrl.as_mut(), Some(&mut set), &q0, &vec![0.0; m.nv], &opts)?;
            factors.push(duration / start.elapsed().as_secs_f64());
        }
        factors.sort_by(f64::total_cmp);
        println!("{name}: {:.2}x real time (median of 3; target 1000x)", factors[1]);
    }
    Ok(())
}
