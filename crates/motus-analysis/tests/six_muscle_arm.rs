//! Rusta et al. 2023's muscle stage (eqs. 42-45) on an illustrative six-muscle arm (attachment
//! distances and PCSAs of plausible size, not the paper's table 2, which its text does not
//! give): the forces reproduce the torques, `T = −W F`, to 1e-6 N·m and stay within
//! `[0, σ_max PCSA]`; they satisfy the QP's optimality conditions, derived here independently
//! of the solver (`f = clip(Aᵀy)` with one multiplier pair `y` for every instant, `A = −W`);
//! the activations give back the forces through the Hill law; torques beyond the muscles'
//! capacity are reported as infeasible.

use motus_analysis::{AllocationError, SixMuscleArm, SixMuscleWorkspace};
use motus_muscle::paper_models::{SixMuscleGeometry, ViscoHill};

fn arm() -> SixMuscleArm {
    let sigma_max = 0.3e6; // N/m²
    let pcsa = [8.2e-4, 6.0e-4, 1.4e-3, 4.6e-4, 7.0e-4, 8.0e-4]; // m²
    let rest = [0.12, 0.13, 0.16, 0.30, 0.28, 0.20];
    SixMuscleArm {
        geometry: SixMuscleGeometry { attachments: [[0.04, 0.12], [0.05, 0.11], [0.06, 0.10], [0.03, 0.04], [0.03, 0.025], [0.15, 0.03]], upper_arm_length: 0.31 },
        muscles: std::array::from_fn(|i| ViscoHill { max_force: sigma_max * pcsa[i], rest_length: rest[i], viscosity: 20.0 }),
    }
}

#[test]
fn forces_reproduce_the_torques_optimally_within_bounds() {
    let arm = arm();
    let mut work = SixMuscleWorkspace::default();
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..40 {
        let s = k as f64 / 40.0 * std::f64::consts::TAU;
        let theta = [-0.6 + 0.5 * s.sin(), 0.9 + 0.4 * s.cos()];
        let theta_dot = [0.5 * s.cos(), -0.4 * s.sin()];
        // Torques some forces within the bounds make, so the problem is feasible.
        let some: [f64; 6] = std::array::from_fn(|i| arm.muscles[i].max_force * (0.3 + 0.25 * (s * (i + 1) as f64).sin()));
        let torque = arm.geometry.torques(theta, some);
        let frame = arm.solve(&mut work, theta, theta_dot, torque).unwrap();
        let made = arm.geometry.torques(theta, frame.forces);
        let residual = (made[0] - torque[0]).abs().max((made[1] - torque[1]).abs());
        assert!(residual < 1e-6 && (frame.residual - residual).abs() < 1e-12, "T + W F = {residual:e} N·m");
        worst.0 = worst.0.max(residual);
        let w = arm.geometry.w(theta);
        let upper: Vec<f64> = arm.muscles.iter().map(|m| m.max_force).collect();
        for (i, f) in frame.forces.iter().enumerate() {
            assert!((0.0..=upper[i]).contains(f), "muscle {i}: {f} N outside [0, {}]", upper[i]);
        }
        // KKT of min ½Σf² s.t. A f = T, 0 ≤ f ≤ u (A = −W): f = clip(Aᵀy, 0, u).
        let tol = 1e-4 * upper.iter().fold(0.0f64, |a, b| a.max(*b));
        let free: Vec<usize> = (0..6).filter(|&i| frame.forces[i] > tol && frame.forces[i] < upper[i] - tol).collect();
        assert!(free.len() >= 2, "at least two muscles between their bounds at instant {k}: {:?}", frame.forces);
        let a = nalgebra::DMatrix::from_fn(free.len(), 2, |r, c| -w[c][free[r]]);
        let f = nalgebra::DVector::from_iterator(free.len(), free.iter().map(|&i| frame.forces[i]));
        let y = a.clone().svd(true, true).solve(&f, 1e-12).unwrap();
        for i in 0..6 {
            let g = -w[0][i] * y[0] - w[1][i] * y[1];
            let expected = g.clamp(0.0, upper[i]);
            worst.1 = worst.1.max((expected - frame.forces[i]).abs() / upper[i]);
        }
        for i in 0..6 {
            let hill = &arm.muscles[i];
            let a = frame.activations[i];
            if a > 0.0 && a < 1.0 {
                worst.2 = worst.2.max((hill.force(a, frame.speeds[i]) - frame.forces[i]).abs());
            }
            let expected_v = -(w[0][i] * theta_dot[0] + w[1][i] * theta_dot[1]);
            assert!((frame.speeds[i] - expected_v).abs() < 1e-15);
        }
    }
    assert!(worst.1 < 1e-4, "largest departure from the optimality conditions {:e} of F₀", worst.1);
    assert!(worst.2 < 1e-9, "Hill law round trip {:e} N", worst.2);
    eprintln!("Rusta et al. 2023 muscle stage: |T + W F| ≤ {:.1e} N·m; KKT {:.1e} of F₀; Hill round trip {:.1e} N", worst.0, worst.1, worst.2);
}

#[test]
fn torques_beyond_the_muscles_are_infeasible() {
    let arm = arm();
    let err = arm.solve(&mut SixMuscleWorkspace::default(), [0.0, 1.0], [0.0, 0.0], [500.0, 0.0]).unwrap_err();
    assert!(matches!(err, AllocationError::Infeasible(_)), "{err:?}");
}
