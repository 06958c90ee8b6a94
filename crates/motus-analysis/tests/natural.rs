//! Natural coordinates: the restitution property (consistent input comes back unchanged),
//! constant lengths and the optimality conditions on noisy input, and velocities that keep
//! the lengths.

use motus_analysis::natural::{consistent_positions, consistent_velocities, NaturalError, Rod};
use nalgebra::{DMatrix, DVector, Vector3};

fn chain() -> (Vec<Vector3<f64>>, Vec<Rod>) {
    let p = vec![Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.05, 0.02, 0.6), Vector3::new(0.1, -0.03, 0.15), Vector3::new(0.25, -0.05, 0.1), Vector3::new(0.3, 0.3, 0.3)];
    let rods: Vec<Rod> = [(0, 1), (1, 2), (2, 3), (3, 1)].iter().map(|&(a, b)| Rod { a, b, length: (p[a] - p[b]).norm() }).collect();
    (p, rods)
}

#[test]
fn consistent_input_is_restituted() {
    let (p, rods) = chain();
    let (q, iterations) = consistent_positions(&p, &rods).unwrap();
    let worst = q.iter().zip(&p).map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    assert!(worst < 1e-14 && iterations <= 2, "{worst} after {iterations}");
}

#[test]
fn noisy_input_is_projected_onto_the_rods() {
    let (p, rods) = chain();
    let mut seed = 7u64;
    let mut noise = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
    };
    let noisy: Vec<Vector3<f64>> = p.iter().map(|x| x + Vector3::new(noise(), noise(), noise())).collect();
    let (q, _) = consistent_positions(&noisy, &rods).unwrap();
    for r in &rods {
        assert!(((q[r.a] - q[r.b]).norm() - r.length).abs() < 1e-12, "rod lengths restored");
    }
    assert_eq!(q[4], noisy[4], "a point on no rod is left as measured");
    // Optimality: q_m − q lies in the row space of Φ_q.
    let n = q.len();
    let jac = DMatrix::from_fn(rods.len(), 3 * n, |k, c| {
        let r = rods[k];
        let d = q[r.a] - q[r.b];
        if c / 3 == r.a { 2.0 * d[c % 3] } else if c / 3 == r.b { -2.0 * d[c % 3] } else { 0.0 }
    });
    let residual = DVector::from_iterator(3 * n, noisy.iter().zip(&q).flat_map(|(a, b)| { let d = a - b; [d.x, d.y, d.z] }));
    let lambda = (&jac * jac.transpose()).cholesky().unwrap().solve(&(&jac * &residual));
    let off = (&residual - jac.transpose() * lambda).amax();
    assert!(off < 1e-12, "KKT: displacement orthogonal to the constraint manifold ({off})");
    let v: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(0.1 * i as f64, -0.2, 0.05 * (i as f64).sin())).collect();
    let vc = consistent_velocities(&q, &v, &rods).unwrap();
    for r in &rods {
        assert!((q[r.a] - q[r.b]).dot(&(vc[r.a] - vc[r.b])).abs() < 1e-13, "lengths stay constant to first order");
    }
}

#[test]
fn missing_and_degenerate_inputs_are_reported() {
    let (mut p, rods) = chain();
    p[2] = Vector3::repeat(f64::NAN);
    assert_eq!(consistent_positions(&p, &rods).err(), Some(NaturalError::Missing(2)));
    let same = vec![Vector3::zeros(), Vector3::zeros()];
    assert_eq!(consistent_positions(&same, &[Rod { a: 0, b: 1, length: 0.3 }]).err(), Some(NaturalError::Singular));
}
