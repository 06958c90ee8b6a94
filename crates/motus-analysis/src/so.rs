//! Static optimization: at each instant, actuator controls `x` minimizing
//! `Σᵢ wᵢ xᵢ²` subject to `Σᵢ xᵢ cᵢ = τ` (the generalized forces each actuator produces per
//! unit control must add up to the inverse-dynamics forces) and `lᵢ ≤ xᵢ ≤ uᵢ`
//! (Crowninshield & Brand 1981; OpenSim's `StaticOptimization` with exponent 2; Rusta et al. 2023
//! eqs. 42-45), solved as a quadratic program by Clarabel (an interior-point solver).
//!
//! For muscles the control is the activation and `cᵢ` the tension moment arms times the
//! active force at unit activation, `F₀ f_L f_V cos α` (rigid tendon, fiber velocity from the
//! path's lengthening speed); passive fiber forces move to the right-hand side.
//! [`StaticOptimization`] runs it over a motion with ideal actuators (reserves, residuals) as
//! OpenSim's AnalyzeTool does, optionally without passive forces as OpenSim does.

use crate::id::{ExternalLoad, InverseDynamics};
use clarabel::algebra::CscMatrix;
use motus_core::{BodyId, Model};
use nalgebra::Vector3;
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

/// Solves `min Σ wᵢ xᵢ² s.t. Σ xᵢ cᵢ = rhs, lᵢ ≤ xᵢ ≤ uᵢ` once; see [`Allocator`] to solve
/// a sequence of problems of the same shape.
pub fn allocate(actuators: &[Actuator], rhs: &[f64]) -> Result<Vec<f64>, AllocationError> {
    Allocator::default().solve(actuators, rhs).map(<[f64]>::to_vec)
}

/// Whether `x` meets `Σ xᵢ cᵢ = rhs` to 1e-7 relative and the bounds to 1e-9.
fn feasible(actuators: &[Actuator], rhs: &[f64], x: &[f64]) -> bool {
    let bounds = actuators.iter().zip(x).all(|(a, &xi)| xi.is_finite() && xi >= a.bounds[0] - 1e-9 * (1.0 + a.bounds[0].abs()) && xi <= a.bounds[1] + 1e-9 * (1.0 + a.bounds[1].abs()));
    bounds
        && rhs.iter().enumerate().all(|(r, &b)| {
            let (sum, scale) = actuators.iter().zip(x).fold((0.0, b.abs()), |(s, m), (a, xi)| (s + a.column[r] * xi, m + (a.column[r] * xi).abs()));
            (sum - b).abs() <= 1e-7 * (1.0 + scale)
        })
}

/// Solves `min Σ wᵢ |xᵢ|ᵖ s.t. Σ xᵢ cᵢ = rhs, lᵢ ≤ xᵢ ≤ uᵢ` for an exponent `p ≥ 1`
/// (Crowninshield & Brand 1981 used `p = 3`). With epigraph variables `tᵢ ≥ |xᵢ|ᵖ`, i.e.
/// `(tᵢ, 1, xᵢ)` in the power cone `{(a, b, c): a^{1/p} b^{1−1/p} ≥ |c|}` (`|xᵢ| ≤ tᵢ` for
/// `p = 1`), the problem is a conic program with the linear objective `Σ wᵢ tᵢ`, solved by
/// Clarabel. `p = 2` is better solved by [`allocate`].
pub fn allocate_power(actuators: &[Actuator], rhs: &[f64], p: f64) -> Result<Vec<f64>, AllocationError> {
    let n = actuators.len();
    let m = rhs.len();
    if !p.is_finite() || p < 1.0 {
        return Err(AllocationError::BadInput(format!("the exponent must be a finite number ≥ 1, got {p}")));
    }
    if actuators.iter().any(|a| a.column.len() != m) {
        return Err(AllocationError::BadInput(format!("every actuator column needs {m} entries")));
    }
    if rhs.iter().any(|x| !x.is_finite()) || actuators.iter().any(|a| a.column.iter().any(|x| !x.is_finite()) || a.weight.is_nan() || a.weight <= 0.0 || a.bounds[0] > a.bounds[1]) {
        return Err(AllocationError::BadInput("columns and right-hand side must be finite, weights positive, bounds ordered".into()));
    }
    // Variables z = (x, t); rows: equalities, bounds, then per actuator its cone rows.
    let mut rows: Vec<Vec<(usize, f64)>> = vec![];
    let mut b = vec![];
    for (r, &value) in rhs.iter().enumerate() {
        rows.push(actuators.iter().enumerate().filter(|(_, a)| a.column[r] != 0.0).map(|(i, a)| (i, a.column[r])).collect());
        b.push(value);
    }
    let mut bounds = 0;
    for (i, a) in actuators.iter().enumerate() {
        if a.bounds[1].is_finite() {
            rows.push(vec![(i, 1.0)]);
            b.push(a.bounds[1]);
            bounds += 1;
        }
        if a.bounds[0].is_finite() {
            rows.push(vec![(i, -1.0)]);
            b.push(-a.bounds[0]);
            bounds += 1;
        }
    }
    let mut cones = vec![SupportedConeT::ZeroConeT(m), SupportedConeT::NonnegativeConeT(bounds)];
    for i in 0..n {
        if p == 1.0 {
            rows.push(vec![(i, 1.0), (n + i, -1.0)]);
            rows.push(vec![(i, -1.0), (n + i, -1.0)]);
            b.extend([0.0, 0.0]);
            cones.push(SupportedConeT::NonnegativeConeT(2));
        } else {
            rows.push(vec![(n + i, -1.0)]);
            rows.push(vec![]);
            rows.push(vec![(i, -1.0)]);
            b.extend([0.0, 1.0, 0.0]);
            cones.push(SupportedConeT::PowerConeT(1.0 / p));
        }
    }
    let mut columns: Vec<Vec<(usize, f64)>> = vec![vec![]; 2 * n];
    for (r, row) in rows.iter().enumerate() {
        for &(c, v) in row {
            columns[c].push((r, v));
        }
    }
    let (mut colptr, mut rowval, mut nzval) = (vec![0], vec![], vec![]);
    for col in &columns {
        for &(r, v) in col {
            rowval.push(r);
            nzval.push(v);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(rows.len(), 2 * n, colptr, rowval, nzval);
    let q: Vec<f64> = (0..2 * n).map(|k| if k < n { 0.0 } else { actuators[k - n].weight }).collect();
    let zero = CscMatrix::new(2 * n, 2 * n, vec![0; 2 * n + 1], vec![], vec![]);
    let settings = DefaultSettings { verbose: false, tol_gap_abs: 1e-10, tol_gap_rel: 1e-12, tol_feas: 1e-10, max_iter: 400, ..DefaultSettings::default() };
    let mut solver = DefaultSolver::new(&zero, &q, &a, &b, &cones, settings).map_err(|e| AllocationError::BadInput(format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x[..n].to_vec()),
        other => Err(AllocationError::Infeasible(format!("{other:?}"))),
    }
}

/// The shape of an allocation problem: actuator count, equality rows and which bounds are
/// finite. Problems of equal shape share one solver.
#[derive(Debug, Clone, PartialEq)]
struct Shape {
    n: usize,
    m: usize,
    weights: Vec<f64>,
    /// (actuator, sign) per inequality row `sign · xᵢ ≤ sign · bound`.
    bound_rows: Vec<(usize, f64)>,
    /// Equality rows stored per column: the nonzeros seen so far (zeros in it are kept).
    pattern: Vec<Vec<usize>>,
}

/// A reusable allocation solver: the first problem sets up Clarabel (KKT structure,
/// equilibration, symbolic factorization); problems of the same shape that follow only
/// update the matrix and right-hand side (Clarabel's data updates), which saves the setup at
/// every frame of a motion.
#[derive(Default)]
pub struct Allocator {
    solver: Option<(Shape, DefaultSolver<f64>)>,
    values: Vec<f64>,
    b: Vec<f64>,
}

impl std::fmt::Debug for Allocator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Allocator").field("ready", &self.solver.is_some()).finish()
    }
}

impl Allocator {
    /// Solves `min Σ wᵢ xᵢ² s.t. Σ xᵢ cᵢ = rhs, lᵢ ≤ xᵢ ≤ uᵢ`; the solution lives until the
    /// next call.
    pub fn solve(&mut self, actuators: &[Actuator], rhs: &[f64]) -> Result<&[f64], AllocationError> {
        let n = actuators.len();
        let m = rhs.len();
        if actuators.iter().any(|a| a.column.len() != m) {
            return Err(AllocationError::BadInput(format!("every actuator column needs {m} entries")));
        }
        if rhs.iter().any(|x| !x.is_finite())
            || actuators.iter().any(|a| a.column.iter().any(|x| !x.is_finite()) || a.weight.is_nan() || a.weight <= 0.0 || a.bounds[0] > a.bounds[1])
        {
            return Err(AllocationError::BadInput("columns and right-hand side must be finite, weights positive, bounds ordered".into()));
        }
        let mut bound_rows = vec![];
        for (i, a) in actuators.iter().enumerate() {
            if a.bounds[1].is_finite() {
                bound_rows.push((i, 1.0));
            }
            if a.bounds[0].is_finite() {
                bound_rows.push((i, -1.0));
            }
        }
        let mut pattern: Vec<Vec<usize>> = match &self.solver {
            Some((old, _)) if old.n == n && old.m == m => old.pattern.clone(),
            _ => vec![vec![]; n],
        };
        for (rows, a) in pattern.iter_mut().zip(actuators) {
            for (r, v) in a.column.iter().enumerate() {
                if *v != 0.0 && !rows.contains(&r) {
                    rows.push(r);
                }
            }
            rows.sort_unstable();
        }
        let shape = Shape { n, m, weights: actuators.iter().map(|a| a.weight).collect(), bound_rows, pattern };
        // Column-major values of A = [C; bound rows] on the pattern, then the bound rows.
        self.values.clear();
        for (i, a) in actuators.iter().enumerate() {
            self.values.extend(shape.pattern[i].iter().map(|&r| a.column[r]));
            self.values.extend(shape.bound_rows.iter().filter(|(j, _)| *j == i).map(|(_, s)| *s));
        }
        self.b.clear();
        self.b.extend_from_slice(rhs);
        self.b.extend(shape.bound_rows.iter().map(|&(i, s)| s * if s > 0.0 { actuators[i].bounds[1] } else { actuators[i].bounds[0] }));
        let reuse = matches!(&self.solver, Some((old, _)) if *old == shape);
        if reuse {
            if let Some((_, solver)) = self.solver.as_mut() {
                solver.update_A(&self.values).map_err(|e| AllocationError::BadInput(format!("{e:?}")))?;
                solver.update_b(&self.b).map_err(|e| AllocationError::BadInput(format!("{e:?}")))?;
            }
        } else {
            let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), shape.weights.iter().map(|w| 2.0 * w).collect());
            let (mut colptr, mut rowval) = (vec![0], vec![]);
            for i in 0..n {
                rowval.extend_from_slice(&shape.pattern[i]);
                rowval.extend(shape.bound_rows.iter().enumerate().filter(|(_, (j, _))| *j == i).map(|(k, _)| m + k));
                colptr.push(rowval.len());
            }
            let a = CscMatrix::new(m + shape.bound_rows.len(), n, colptr, rowval, self.values.clone());
            let cones = [SupportedConeT::ZeroConeT(m), SupportedConeT::NonnegativeConeT(shape.bound_rows.len())];
            let settings = DefaultSettings { verbose: false, presolve_enable: false, iterative_refinement_enable: false, tol_gap_abs: 1e-10, tol_gap_rel: 1e-13, tol_feas: 1e-9, ..DefaultSettings::default() };
            let solver = DefaultSolver::new(&p, &vec![0.0; n], &a, &self.b, &cones, settings).map_err(|e| AllocationError::BadInput(format!("{e:?}")))?;
            self.solver = Some((shape, solver));
        }
        let Some((_, solver)) = self.solver.as_mut() else { unreachable!("set above") };
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(&solver.solution.x),
            // Stalled at the requested gap; its point is kept when it meets the equalities and
            // bounds (the objective is then within the stalled gap of the optimum).
            SolverStatus::InsufficientProgress if feasible(actuators, rhs, &solver.solution.x) => Ok(&solver.solution.x),
            other => Err(AllocationError::Infeasible(format!("{other:?}"))),
        }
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

/// How a non-muscle actuator acts on the model.
#[derive(Debug, Clone, PartialEq)]
pub enum ActuatorKind {
    /// A generalized force on one coordinate (velocity index).
    Coordinate(usize),
    /// A force along `direction` (unit; in ground if `force_in_ground`, else in the body)
    /// at `point` (in ground if `point_in_ground`, else in the body).
    Point {
        /// Body.
        body: BodyId,
        /// Point of application (m).
        point: Vector3<f64>,
        /// Whether `point` is in ground.
        point_in_ground: bool,
        /// Unit direction.
        direction: Vector3<f64>,
        /// Whether `direction` is in ground.
        force_in_ground: bool,
    },
    /// A torque about `axis` (unit; in ground if `in_ground`, else in `body_a`) on `body_a`
    /// and its opposite on `body_b` (none for ground).
    Torque {
        /// Body receiving the torque.
        body_a: BodyId,
        /// Body receiving the opposite torque.
        body_b: Option<BodyId>,
        /// Unit axis.
        axis: Vector3<f64>,
        /// Whether `axis` is in ground.
        in_ground: bool,
    },
}

/// An ideal actuator (OpenSim's CoordinateActuator, PointActuator, TorqueActuator): force
/// `optimal_force · control`, control in `control_range`.
#[derive(Debug, Clone, PartialEq)]
pub struct IdealActuator {
    /// Name.
    pub name: String,
    /// How it acts.
    pub kind: ActuatorKind,
    /// N or N·m per unit control.
    pub optimal_force: f64,
    /// Control bounds.
    pub control_range: [f64; 2],
}

impl IdealActuator {
    /// Generalized forces (all velocity indices) per unit control at `q`: `Jᵀ f` of its force
    /// or torque, from the difference of two inverse dynamics at rest.
    pub fn unit_generalized_force(&self, model: &Model, id: &mut InverseDynamics, q: &[f64], out: &mut [f64]) {
        let none = ExternalLoad { body: 0, force_frame: None, point_frame: None, force: Vector3::zeros(), point: Vector3::zeros(), torque: Vector3::zeros() };
        let mut loads = [none; 2];
        let count = match &self.kind {
            ActuatorKind::Coordinate(v) => {
                out.iter_mut().for_each(|x| *x = 0.0);
                out[*v] = self.optimal_force;
                return;
            }
            ActuatorKind::Point { body, point, point_in_ground, direction, force_in_ground } => {
                loads[0] = ExternalLoad {
                    body: *body,
                    force_frame: (!force_in_ground).then_some(*body),
                    point_frame: (!point_in_ground).then_some(*body),
                    force: direction * self.optimal_force,
                    point: *point,
                    torque: Vector3::zeros(),
                };
                1
            }
            ActuatorKind::Torque { body_a, body_b, axis, in_ground } => {
                let torque = axis * self.optimal_force;
                let frame = (!in_ground).then_some(*body_a);
                loads[0] = ExternalLoad { body: *body_a, force_frame: frame, torque, ..none };
                match body_b {
                    Some(b) => {
                        loads[1] = ExternalLoad { body: *b, force_frame: frame, torque: -torque, ..none };
                        2
                    }
                    None => 1,
                }
            }
        };
        id.generalized_force_of(model, q, &loads[..count], out);
    }
}

/// Options of [`StaticOptimization`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticOptimizationOptions {
    /// Muscle force per unit activation from force-length-velocity (`true`) or `F₀`.
    pub muscle_physiology: bool,
    /// Whether passive fiber forces act (moved to the right-hand side). OpenSim's
    /// StaticOptimization overrides the whole muscle force with `a · F_active`, i.e. leaves
    /// them out; set `false` to reproduce it.
    pub passive_forces: bool,
    /// Reproduce OpenSim 4.6's active force per unit activation of
    /// `Millard2012EquilibriumMuscle`, which evaluates the pennation angle at the
    /// *normalized* fiber length (`calcActiveFiberForceAlongTendon` passes `l/l₀` to the
    /// pennation model), so `cos φ ≈ 1` and pennate muscles are 5-10 % stronger than their
    /// geometry gives. Off by default; on to compare with OpenSim's static optimization.
    pub opensim_millard_pennation: bool,
    /// Exponent `p` of `Σ xᵢᵖ` (2: a quadratic program; others: [`allocate_power`]).
    pub exponent: f64,
}

/// One solved instant: controls (muscle activations, then ideal actuator controls) and the
/// forces they give (muscle tendon forces N, actuator forces N or N·m).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticOptimizationFrame {
    /// Controls in `[lower, upper]`.
    pub controls: Vec<f64>,
    /// Forces.
    pub forces: Vec<f64>,
    /// Force per unit control (muscles: `F₀ f_L f_V cos α` at the frame's fiber state).
    pub unit_forces: Vec<f64>,
}

/// Workspace for OpenSim-style static optimization over a motion. Muscle lengthening speeds
/// are the power-conjugate speeds `−rᵀq̇` of the tension moment arms `r`, which is how
/// OpenSim's paths compute them (sum of the segments' relative point velocities; equal to
/// `dl/dt` wherever the wrap solution is length-stationary). A muscle shorter than its
/// tendon slack length is slack: it produces no force (as in OpenSim). Per frame, minimize
/// `Σ xᵢ²` over muscle activations and ideal-actuator controls such that the actuators
/// produce the inverse-dynamics generalized forces on every independent coordinate (enforced
/// couplers fold dependent coordinates into their independent one, `τ_ind += f′ τ_dep`).
#[derive(Debug)]
pub struct StaticOptimization {
    geometry: motus_muscle::MomentArms,
    id: InverseDynamics,
    lengths: Vec<f64>,
    speeds: Vec<f64>,
    arms: nalgebra::DMatrix<f64>,
    unit: Vec<f64>,
    rows: Vec<usize>,
    allocator: Allocator,
    options: StaticOptimizationOptions,
}

impl StaticOptimization {
    /// A workspace for `system`.
    pub fn new(system: &motus_muscle::Musculoskeletal, options: StaticOptimizationOptions) -> Self {
        let m = &system.model;
        let dependent: Vec<usize> = system.couplers.iter().filter(|c| c.enforced).filter_map(|c| m.v_index(&m.q_names[c.dependent])).collect();
        Self {
            geometry: motus_muscle::MomentArms::new(system),
            id: InverseDynamics::new(m),
            lengths: vec![0.0; system.muscles.len()],
            speeds: vec![0.0; system.muscles.len()],
            arms: nalgebra::DMatrix::zeros(system.muscles.len(), m.nv),
            unit: vec![0.0; m.nv],
            rows: (0..m.nv).filter(|v| !dependent.contains(v)).collect(),
            allocator: Allocator::default(),
            options,
        }
    }

    /// Adds each enforced coupler's dependent entry into its independent one, scaled by `f′`.
    fn fold(system: &motus_muscle::Musculoskeletal, q: &[f64], x: &mut [f64]) {
        let m = &system.model;
        for c in system.couplers.iter().filter(|c| c.enforced) {
            if let (Some(ind), Some(dep)) = (m.v_index(&m.q_names[c.independent]), m.v_index(&m.q_names[c.dependent])) {
                x[ind] += c.scale * c.function.eval(q[c.independent]).1 * x[dep];
            }
        }
    }

    /// Solves one instant at `(q, v)` for the inverse-dynamics forces `tau` (all velocity
    /// indices, e.g. from [`InverseDynamics::solve`] with the external loads).
    pub fn solve(
        &mut self,
        system: &motus_muscle::Musculoskeletal,
        actuators: &[IdealActuator],
        q: &[f64],
        v: &[f64],
        tau: &[f64],
    ) -> Result<StaticOptimizationFrame, AllocationError> {
        let m = &system.model;
        let bad = |e: String| AllocationError::BadInput(e);
        self.geometry.lengths_and_tension_moment_arms(system, q, Some(&mut self.lengths), &mut self.arms).map_err(|e| bad(e.to_string()))?;
        for (k, speed) in self.speeds.iter_mut().enumerate() {
            *speed = -(0..m.nv).map(|c| self.arms[(k, c)] * v[c]).sum::<f64>();
        }
        let mut rhs = tau.to_vec();
        let mut columns = Vec::with_capacity(system.muscles.len() + actuators.len());
        let mut per_unit = Vec::with_capacity(columns.capacity());
        for (k, muscle) in system.muscles.iter().enumerate() {
            let (active, passive) = if !self.options.muscle_physiology {
                (muscle.max_isometric_force, 0.0)
            } else if self.lengths[k] <= muscle.tendon_slack_length {
                (0.0, 0.0)
            } else {
                let idle = muscle.rigid_tendon(0.0, self.lengths[k], self.speeds[k]).map_err(|e| bad(e.to_string()))?;
                let full = muscle.rigid_tendon(1.0, self.lengths[k], self.speeds[k]).map_err(|e| bad(e.to_string()))?;
                let mut active = muscle.max_isometric_force * full.active_force_length * full.force_velocity * full.pennation_angle.cos();
                if self.options.opensim_millard_pennation && muscle.kind == motus_muscle::MuscleKind::Millard2012 {
                    let width = muscle.optimal_fiber_length * muscle.pennation_angle_at_optimal.sin();
                    let normalized = full.fiber_length / muscle.optimal_fiber_length;
                    let quirk = (1.0 - (width / normalized).min(1.0).powi(2)).sqrt();
                    active *= quirk / full.pennation_angle.cos();
                }
                (active, idle.tendon_force)
            };
            let mut col: Vec<f64> = (0..m.nv).map(|c| self.arms[(k, c)] * active).collect();
            Self::fold(system, q, &mut col);
            if self.options.passive_forces {
                for (r, x) in rhs.iter_mut().enumerate() {
                    *x -= self.arms[(k, r)] * passive;
                }
            }
            columns.push(Actuator { column: self.rows.iter().map(|&r| col[r]).collect(), weight: 1.0, bounds: [muscle.minimum_activation, 1.0] });
            per_unit.push(active);
        }
        for a in actuators {
            a.unit_generalized_force(m, &mut self.id, q, &mut self.unit);
            Self::fold(system, q, &mut self.unit);
            columns.push(Actuator { column: self.rows.iter().map(|&r| self.unit[r]).collect(), weight: 1.0, bounds: a.control_range });
            per_unit.push(a.optimal_force);
        }
        Self::fold(system, q, &mut rhs);
        let rhs: Vec<f64> = self.rows.iter().map(|&r| rhs[r]).collect();
        let controls = if self.options.exponent == 2.0 {
            self.allocator.solve(&columns, &rhs)?.to_vec()
        } else {
            allocate_power(&columns, &rhs, self.options.exponent)?
        };
        let forces = controls.iter().zip(&per_unit).map(|(x, f)| x * f).collect();
        Ok(StaticOptimizationFrame { controls, forces, unit_forces: per_unit })
    }

    /// The muscles' tension moment arms (muscles × nv) at the last solved instant.
    pub fn moment_arms(&self) -> &nalgebra::DMatrix<f64> {
        &self.arms
    }
}
