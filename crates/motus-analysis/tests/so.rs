//! Static optimization's quadratic program: the closed-form minimum-norm solution when no
//! bound is active, the KKT conditions when bounds are active (a certificate of optimality
//! independent of the solver), infeasible problems reported, and a muscle-driven frame of
//! the Gait10dof18musc walk that reproduces OpenSim's inverse-dynamics torques.

use motus_analysis::{allocate, so::muscle_actuators, Actuator, AllocationError};
use nalgebra::{DMatrix, DVector};

fn rng(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn unbounded_allocation_is_the_weighted_minimum_norm_solution() {
    let mut s = 5u64;
    let (m, n) = (3, 8);
    let cols: Vec<Vec<f64>> = (0..n).map(|_| (0..m).map(|_| rng(&mut s)).collect()).collect();
    let w: Vec<f64> = (0..n).map(|_| 1.0 + rng(&mut s).abs()).collect();
    let rhs: Vec<f64> = (0..m).map(|_| rng(&mut s)).collect();
    let acts: Vec<Actuator> = cols.iter().zip(&w).map(|(c, w)| Actuator { column: c.clone(), weight: *w, bounds: [f64::NEG_INFINITY, f64::INFINITY] }).collect();
    let x = allocate(&acts, &rhs).unwrap();
    // x = W⁻¹ Aᵀ (A W⁻¹ Aᵀ)⁻¹ b
    let a = DMatrix::from_fn(m, n, |r, c| cols[c][r]);
    let winv = DMatrix::from_diagonal(&DVector::from_iterator(n, w.iter().map(|w| 1.0 / w)));
    let lam = (&a * &winv * a.transpose()).try_inverse().unwrap() * DVector::from_column_slice(&rhs);
    let exact = &winv * a.transpose() * lam;
    let err = (0..n).map(|i| (x[i] - exact[i]).abs()).fold(0.0, f64::max);
    assert!(err < 1e-7, "{err}");
}

#[test]
fn bounded_allocation_satisfies_the_kkt_conditions() {
    let mut s = 9u64;
    let (mut certified, mut with_bounds) = (0, 0);
    for trial in 0..40 {
        let (m, n) = (4, 12);
        let cols: Vec<Vec<f64>> = (0..n).map(|_| (0..m).map(|_| rng(&mut s)).collect()).collect();
        let rhs: Vec<f64> = (0..m).map(|_| 2.0 * rng(&mut s)).collect();
        let acts: Vec<Actuator> = cols.iter().map(|c| Actuator { column: c.clone(), weight: 1.0, bounds: [0.0, 1.0] }).collect();
        let x = match allocate(&acts, &rhs) {
            Ok(x) => x,
            Err(AllocationError::Infeasible(_)) => continue,
            Err(e) => panic!("{e}"),
        };
        for r in 0..m {
            let got: f64 = (0..n).map(|i| cols[i][r] * x[i]).sum();
            assert!((got - rhs[r]).abs() < 1e-7, "trial {trial}: equality {r}");
        }
        // Stationarity on the free set: 2 xᵢ = −cᵢ·λ for 0 < xᵢ < 1; fit λ there, then the
        // bound multipliers must have the right signs.
        let free: Vec<usize> = (0..n).filter(|&i| x[i] > 1e-6 && x[i] < 1.0 - 1e-6).collect();
        if free.len() < m {
            continue;
        }
        let a = DMatrix::from_fn(free.len(), m, |k, r| cols[free[k]][r]);
        let y = DVector::from_iterator(free.len(), free.iter().map(|&i| -2.0 * x[i]));
        let lam = (a.transpose() * &a).try_inverse().unwrap() * a.transpose() * &y;
        let fit = (&a * &lam - &y).amax();
        assert!(fit < 1e-5, "trial {trial}: free controls satisfy 2x = −Aᵀλ ({fit})");
        certified += 1;
        with_bounds += (free.len() < n) as usize;
        for i in 0..n {
            let g = 2.0 * x[i] + (0..m).map(|r| cols[i][r] * lam[r]).sum::<f64>();
            if x[i] <= 1e-6 {
                assert!(g >= -1e-5, "trial {trial}: a control at its lower bound must not want to decrease ({g})");
            } else if x[i] >= 1.0 - 1e-6 {
                assert!(g <= 1e-5, "trial {trial}: a control at its upper bound must not want to increase ({g})");
            }
        }
    }
    assert!(certified >= 10 && with_bounds >= 5, "{certified} problems certified, {with_bounds} with active bounds");
}

#[test]
fn impossible_demands_are_reported() {
    let acts = vec![Actuator { column: vec![1.0], weight: 1.0, bounds: [0.0, 1.0] }];
    assert!(matches!(allocate(&acts, &[5.0]), Err(AllocationError::Infeasible(_))));
    assert!(matches!(allocate(&acts, &[f64::NAN]), Err(AllocationError::BadInput(_))));
}

#[test]
fn gait10dof_frame_is_driven_by_muscles_and_reserves() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let system = motus_io::osim::read_file(&root.join("tests/models/opensim/gait10dof18musc_subject01.osim")).unwrap().system;
    let m = &system.model;
    let ik = motus_io::table::read_table(&root.join("tests/golden/opensim_ik_gait10dof.mot")).unwrap();
    let r = 60;
    let mut q = m.default_q();
    for (c, label) in ik.labels.iter().enumerate() {
        let k = m.q_index(label).unwrap();
        let rot = m.coordinates().find(|x| &x.name == label).unwrap().kind == motus_core::CoordinateKind::Rotational;
        q[k] = if rot { ik.row(r)[c].to_radians() } else { ik.row(r)[c] };
    }
    let v = vec![0.0; m.nv];
    let mut geometry = motus_muscle::MomentArms::new(&system);
    // the leg coordinates (the pelvis is driven by residual actuators in OpenSim)
    let coords: Vec<usize> = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l"]
        .iter()
        .map(|n| m.v_index(n).unwrap())
        .collect();
    let (mut acts, passive) = muscle_actuators(&system, &mut geometry, &q, &v, &coords).unwrap();
    let nm = acts.len();
    for (row, _) in coords.iter().enumerate() {
        let mut column = vec![0.0; coords.len()];
        column[row] = 1.0;
        acts.push(Actuator { column, weight: 1.0, bounds: [f64::NEG_INFINITY, f64::INFINITY] });
    }
    let tau = [40.0, -30.0, -60.0, -20.0, 10.0, 5.0];
    let rhs: Vec<f64> = tau.iter().zip(&passive).map(|(t, p)| t - p).collect();
    let x = allocate(&acts, &rhs).unwrap();
    for (row, t) in tau.iter().enumerate() {
        let produced: f64 = acts.iter().zip(&x).map(|(a, x)| a.column[row] * x).sum::<f64>() + passive[row];
        assert!((produced - t).abs() < 1e-6, "coordinate {row}: {produced} vs {t}");
    }
    assert!(x[..nm].iter().all(|a| *a >= -1e-9 && *a <= 1.0 + 1e-9), "activations within bounds");
    let reserve: f64 = x[nm..].iter().map(|u| u * u).sum();
    let muscle: f64 = x[..nm].iter().map(|a| a * a).sum();
    assert!(muscle > reserve, "muscles carry the load: Σa² = {muscle}, Σu² = {reserve}");
}

#[test]
fn power_allocation_matches_the_quadratic_program_and_closed_forms() {
    use motus_analysis::allocate_power;
    // Interior-point solutions of power cones are accurate to about the square root of the
    // duality gap: 2e-5 here (objective to 1e-10).
    // Two actuators, 2x + y = 3 (unbounded), min |x|^p + |y|^p: stationarity gives
    // p|x|^{p-1} = 2λ, p|y|^{p-1} = λ, so x = 2^{1/(p-1)} y.
    let acts = |lo: f64| vec![Actuator { column: vec![2.0], weight: 1.0, bounds: [lo, f64::INFINITY] }, Actuator { column: vec![1.0], weight: 1.0, bounds: [lo, f64::INFINITY] }];
    for p in [1.5, 2.0, 3.0, 4.0] {
        let x = allocate_power(&acts(f64::NEG_INFINITY), &[3.0], p).unwrap();
        let ratio = 2f64.powf(1.0 / (p - 1.0));
        let y = 3.0 / (2.0 * ratio + 1.0);
        assert!((x[0] - ratio * y).abs() < 2e-5 && (x[1] - y).abs() < 2e-5, "p = {p}: {x:?}");
    }
    // p = 1 puts everything on the actuator with the larger column.
    let x = allocate_power(&acts(0.0), &[3.0], 1.0).unwrap();
    assert!((x[0] - 1.5).abs() < 2e-5 && x[1].abs() < 2e-5, "{x:?}");
    // p = 2 as a conic program equals the quadratic program, bounds active included.
    let bounded = vec![
        Actuator { column: vec![1.0, 0.5], weight: 1.0, bounds: [0.0, 0.4] },
        Actuator { column: vec![0.3, 1.0], weight: 2.0, bounds: [0.0, 1.0] },
        Actuator { column: vec![1.0, -1.0], weight: 0.5, bounds: [f64::NEG_INFINITY, f64::INFINITY] },
    ];
    let qp = allocate(&bounded, &[1.0, 0.7]).unwrap();
    let conic = allocate_power(&bounded, &[1.0, 0.7], 2.0).unwrap();
    for (a, b) in qp.iter().zip(&conic) {
        assert!((a - b).abs() < 2e-5, "{qp:?} {conic:?}");
    }
    assert!(allocate_power(&bounded, &[1.0, 0.7], 0.5).is_err());
}
