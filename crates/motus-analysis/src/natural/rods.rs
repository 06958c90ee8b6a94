//! Consistent positions on rods (the COMPAMM paper eq. 2): the coordinates are
//! the points themselves, and rigid elements are constraints `Φₖ(q) = |pᵢ − pⱼ|² − Lₖ² = 0`
//! with the constant lengths `Lₖ` of the consistent model.
//!
//! The positions at each frame solve the constrained least-squares problem of the COMPAMM paper eq. 2,
//! `min ½‖q − q_m‖²  s.t.  Φ(q) = 0`. Newton-Raphson runs on its optimality conditions, with
//! the Gauss-Newton step
//! `[I Φ_qᵀ; Φ_q 0] [Δq; λ] = [q_m − q; −Φ(q)]`, until the step vanishes; there the
//! optimality conditions `q_m − q = Φ_qᵀλ`, `Φ = 0` hold exactly. When the measured points already satisfy the
//! constraints, the solution is the input itself (the restitution property).
//! Velocities solve `min ‖q̇ − q̇_m‖² s.t. Φ_q q̇ = 0` in the same way (one linear step).

use nalgebra::{DMatrix, DVector, Vector3};

/// A rigid element between two points (indices into the point list) with its length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rod {
    /// First point.
    pub a: usize,
    /// Second point.
    pub b: usize,
    /// Length (m).
    pub length: f64,
}

/// Why a frame could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NaturalError {
    /// A point of a rod is missing (NaN) at this frame.
    #[error("point {0} is not measured at this frame")]
    Missing(usize),
    /// Newton-Raphson did not converge.
    #[error("the constraints could not be satisfied (residual {0:.3e} m² after the iteration limit)")]
    NotConverged(f64),
    /// The constraint Jacobian is singular (e.g. a rod of zero length).
    #[error("singular constraint Jacobian (a rod of zero length, or redundant rods)")]
    Singular,
}

fn constraints(points: &[Vector3<f64>], rods: &[Rod], phi: &mut DVector<f64>, jac: &mut DMatrix<f64>) {
    jac.fill(0.0);
    for (k, r) in rods.iter().enumerate() {
        let d = points[r.a] - points[r.b];
        phi[k] = d.norm_squared() - r.length * r.length;
        for c in 0..3 {
            jac[(k, 3 * r.a + c)] = 2.0 * d[c];
            jac[(k, 3 * r.b + c)] = -2.0 * d[c];
        }
    }
}

fn kkt_solve(jac: &DMatrix<f64>, rhs_q: &DVector<f64>, rhs_c: &DVector<f64>) -> Result<(DVector<f64>, DVector<f64>), NaturalError> {
    // With the identity metric: λ = (JJᵀ)⁻¹(J rhs_q − rhs_c), Δq = rhs_q − Jᵀλ.
    let s = jac * jac.transpose();
    let chol = s.cholesky().ok_or(NaturalError::Singular)?;
    let lambda = chol.solve(&(jac * rhs_q - rhs_c));
    Ok((rhs_q - jac.transpose() * &lambda, lambda))
}

/// Positions nearest to `measured` that keep every rod at its length; returns them and the
/// number of Newton-Raphson iterations. Points on no rod are returned as measured.
pub fn consistent_positions(measured: &[Vector3<f64>], rods: &[Rod]) -> Result<(Vec<Vector3<f64>>, usize), NaturalError> {
    for r in rods {
        for p in [r.a, r.b] {
            if !measured[p].iter().all(|x| x.is_finite()) {
                return Err(NaturalError::Missing(p));
            }
        }
    }
    let n = measured.len();
    let m = rods.len();
    let qm = DVector::from_iterator(3 * n, measured.iter().flat_map(|p| [p.x, p.y, p.z]).map(|x| if x.is_finite() { x } else { 0.0 }));
    let mut q = qm.clone();
    let mut phi = DVector::zeros(m);
    let mut jac = DMatrix::zeros(m, 3 * n);
    let points = |q: &DVector<f64>| -> Vec<Vector3<f64>> { (0..n).map(|i| Vector3::new(q[3 * i], q[3 * i + 1], q[3 * i + 2])).collect() };
    for it in 0..500 {
        constraints(&points(&q), rods, &mut phi, &mut jac);
        let (dq, _) = kkt_solve(&jac, &(&qm - &q), &(-&phi))?;
        q += &dq;
        if dq.amax() < 1e-13 {
            constraints(&points(&q), rods, &mut phi, &mut jac);
            let mut out = points(&q);
            for (o, m) in out.iter_mut().zip(measured) {
                if !m.iter().all(|x| x.is_finite()) {
                    *o = *m;
                }
            }
            return Ok((out, it + 1));
        }
    }
    constraints(&points(&q), rods, &mut phi, &mut jac);
    Err(NaturalError::NotConverged(phi.amax()))
}

/// Velocities nearest to `measured` that keep every rod's length constant (`Φ_q q̇ = 0`) at
/// positions `points`.
pub fn consistent_velocities(points: &[Vector3<f64>], measured: &[Vector3<f64>], rods: &[Rod]) -> Result<Vec<Vector3<f64>>, NaturalError> {
    let n = points.len();
    let mut phi = DVector::zeros(rods.len());
    let mut jac = DMatrix::zeros(rods.len(), 3 * n);
    constraints(points, rods, &mut phi, &mut jac);
    let vm = DVector::from_iterator(3 * n, measured.iter().flat_map(|p| [p.x, p.y, p.z]));
    let (v, _) = kkt_solve(&jac, &vm, &DVector::zeros(rods.len()))?;
    Ok((0..n).map(|i| Vector3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2])).collect())
}
