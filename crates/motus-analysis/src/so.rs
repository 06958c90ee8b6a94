//! Static optimization: at each instant, actuator controls `x` minimizing
//! `Σᵢ wᵢ xᵢ²` subject to `Σᵢ xᵢ cᵢ = τ` (the generalized forces each actuator produces per
//! unit control must add up to the inverse-dynamics forces) and `lᵢ ≤ xᵢ ≤ uᵢ`
//! (Crowninshield & Brand 1981; OpenSim's `StaticOptimization` with exponent 2; seed 002
//! eqs. 42-45), solved as a quadratic program by Clarabel (an interior-point solver).
//!
//! For muscles the control is the activation and `cᵢ` the tension moment arms times the
//! active force at unit activation, `F₀ f_L f_V cos α` (rigid tendon, fiber velocity from the
//! path's lengthening speed); passive fiber forces move to the right-hand side.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Why an allocation has no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AllocationError {
    /// The actuators cannot produce the required forces within their bounds.
    #[error("the actuators cannot produce the required generalized forces within their bounds (solver status {0})")]
    Infeasible(String),
    /// Inputs of inconsistent sizes or non-finite values.
    #[error("{0}")]
    BadInput(String),
}

/// One actuator of an allocation problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Generalized force per unit control, one entry per constrained coordinate.
    pub column: Vec<f64>,
    /// Weight `wᵢ` of its squared control.
    pub weight: f64,
    /// Control bounds `[lᵢ, uᵢ]` (infinite for none).
    pub bounds: [f64; 2],
}

/// Solves `min Σ wᵢ xᵢ² s.t. Σ xᵢ cᵢ = rhs, lᵢ ≤ xᵢ ≤ uᵢ`.
pub fn allocate(actuators: &[Actuator], rhs: &[f64]) -> Result<Vec<f64>, AllocationError> {
    let n = actuators.len();
    let m = rhs.len();
    if actuators.iter().any(|a| a.column.len() != m) {
        return Err(AllocationError::BadInput(format!("every actuator column needs {m} entries")));
    }
    if rhs.iter().any(|x| !x.is_finite()) || actuators.iter().any(|a| a.column.iter().any(|x| !x.is_finite()) || a.weight.is_nan() || a.weight <= 0.0) {
        return Err(AllocationError::BadInput("columns and right-hand side must be finite, weights positive".into()));
    }
    let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), actuators.iter().map(|a| 2.0 * a.weight).collect());
    let q = vec![0.0; n];
    // Rows: the m equalities, then one row per finite bound.
    let mut bound_rows: Vec<(usize, f64, f64)> = vec![];
    for (i, a) in actuators.iter().enumerate() {
        if a.bounds[1].is_finite() {
            bound_rows.push((i, 1.0, a.bounds[1]));
        }
        if a.bounds[0].is_finite() {
            bound_rows.push((i, -1.0, -a.bounds[0]));
        }
    }
    let rows = m + bound_rows.len();
    let (mut colptr, mut rowval, mut nzval) = (vec![0], vec![], vec![]);
    for (i, a) in actuators.iter().enumerate() {
        for (r, v) in a.column.iter().enumerate() {
            if *v != 0.0 {
                rowval.push(r);
                nzval.push(*v);
            }
        }
        for (k, (j, sign, _)) in bound_rows.iter().enumerate() {
            if *j == i {
                rowval.push(m + k);
                nzval.push(*sign);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(rows, n, colptr, rowval, nzval);
    let mut b = rhs.to_vec();
    b.extend(bound_rows.iter().map(|(_, _, v)| *v));
    let cones = [SupportedConeT::ZeroConeT(m), SupportedConeT::NonnegativeConeT(bound_rows.len())];
    let settings = DefaultSettings { verbose: false, tol_gap_abs: 1e-10, tol_gap_rel: 1e-10, tol_feas: 1e-10, ..DefaultSettings::default() };
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| AllocationError::BadInput(format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        other => Err(AllocationError::Infeasible(format!("{other:?}"))),
    }
}

/// The muscles of `system` as allocation actuators at `(q, v)`, with controls = activations in
/// `[minimum_activation, 1]`: for the velocity indices `coordinates`, each column is the
/// tension moment arm times the active force per unit activation (rigid tendon at the path's
/// lengthening speed); also returns the passive generalized forces `Σ r F_passive`, to
/// subtract from the inverse-dynamics forces.
pub fn muscle_actuators(
    system: &motus_muscle::Musculoskeletal,
    geometry: &mut motus_muscle::MomentArms,
    q: &[f64],
    v: &[f64],
    coordinates: &[usize],
) -> Result<(Vec<Actuator>, Vec<f64>), AllocationError> {
    let n = system.muscles.len();
    let nv = system.model.nv;
    let bad = |e: String| AllocationError::BadInput(e);
    let mut lengths = vec![0.0; n];
    let mut speeds = vec![0.0; n];
    let mut arms = nalgebra::DMatrix::zeros(n, nv);
    geometry.lengths(system, q, &mut lengths).map_err(|e| bad(e.to_string()))?;
    geometry.speeds(system, q, v, &mut speeds).map_err(|e| bad(e.to_string()))?;
    geometry.tension_moment_arms(system, q, &mut arms).map_err(|e| bad(e.to_string()))?;
    system.couple_moment_arms(q, &mut arms);
    let mut passive = vec![0.0; coordinates.len()];
    let mut actuators = Vec::with_capacity(n);
    for (k, muscle) in system.muscles.iter().enumerate() {
        let idle = muscle.rigid_tendon(0.0, lengths[k], speeds[k]).map_err(|e| bad(e.to_string()))?;
        let full = muscle.rigid_tendon(1.0, lengths[k], speeds[k]).map_err(|e| bad(e.to_string()))?;
        let active = full.tendon_force - idle.tendon_force;
        for (r, &c) in coordinates.iter().enumerate() {
            passive[r] += arms[(k, c)] * idle.tendon_force;
        }
        actuators.push(Actuator {
            column: coordinates.iter().map(|&c| arms[(k, c)] * active).collect(),
            weight: 1.0,
            bounds: [muscle.minimum_activation, 1.0],
        });
    }
    Ok((actuators, passive))
}
