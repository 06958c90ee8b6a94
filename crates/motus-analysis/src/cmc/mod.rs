//! Computed muscle control (Thelen, Anderson & Delp 2003, J Biomech 36:321-328; Thelen &
//! Anderson 2006, J Biomech 39:1107-1115), as OpenSim's CMCTool runs it with its fast target:
//!
//! 1. At the start `t` of each window `[t, t + T]`, PD tracking sets the desired
//!    accelerations of the tracked coordinates,
//!    `q̈* = ka q̈ₑ(t + T) + kv (q̇ₑ(t) − q̇(t)) + kp (qₑ(t) − q(t))`.
//! 2. The muscle states are integrated alone over the window along the desired kinematics
//!    (shifted by the current errors), at the lowest and the highest excitation: the forces
//!    each muscle can reach at `t + T`.
//! 3. Static optimization at `t + T`: actuator forces `f` minimizing
//!    `Σ (fᵢ / F̂ᵢ)²` (`F̂` the rigid-tendon active force at full activation for a muscle, the
//!    optimal force for an ideal actuator) subject to `q̈_tracked(f) = q̈*` and the reachable
//!    force bounds, a quadratic program.
//! 4. For each muscle, the constant excitation over the window whose force at `t + T` is the
//!    optimal one (a bracketed root); ideal actuators get `f / F_opt`.
//! 5. The muscle-driven model is integrated forward over the window with those controls:
//!    muscle excitations held, ideal-actuator controls interpolated linearly from the previous
//!    window's, external loads applied.
//!
//! Initial muscle states follow OpenSim's `CMC::computeInitialStates`: two 0.2 s
//! equilibrations at excitation 0.01 with the coordinates held, controls over a first 30 ms
//! window (twice, with an equilibration at the first controls), and the states at the end of
//! that window, where tracking starts.

pub mod muscle_states;

use crate::id::{ExternalLoad, ExternalLoadTrajectory, InverseDynamics};
use crate::so::{Actuator, Allocator, IdealActuator};
use crate::CoordinateTrajectories;
use motus_core::{crba, Cancel, Data, OdeSolver, Progress};
use motus_muscle::{MomentArms, Musculoskeletal};
use muscle_states::{force_and_rates, initial_states, rigid_tendon_active_force, tendon_force, MuscleLayout};
use nalgebra::DMatrix;

/// The bounds OpenSim's CMC gives a muscle excitation.
pub const MUSCLE_CONTROL_RANGE: [f64; 2] = [0.02, 1.0];
/// The bound OpenSim's CMC puts on an unbounded ideal-actuator control.
pub const UNBOUNDED_CONTROL: f64 = 10000.0;
/// The excitation of the initial equilibrations.
const EQUILIBRATION_EXCITATION: f64 = 0.01;
/// Duration of each initial equilibration (s).
const EQUILIBRATION_TIME: f64 = 0.2;
/// The window of the initial controls (s).
const INITIAL_WINDOW: f64 = 0.03;
/// Activation the muscle states start from before equilibration.
const DEFAULT_ACTIVATION: f64 = 0.05;
/// Samples of the desired kinematics per window (the muscle paths in between are Hermite
/// cubics through lengths and speeds).
const PATH_NODES: usize = 5;

/// Why CMC stops.
#[derive(Debug, thiserror::Error)]
pub enum CmcError {
    /// The actuators cannot reach the desired accelerations.
    #[error("at t = {time} s the actuators cannot produce the desired accelerations of the tracked coordinates within their force bounds ({detail}); possible causes: a coordinate without an actuator, a tracking task on a locked coordinate, or reserve actuators bounded too tightly")]
    Infeasible {
        /// Window start (s).
        time: f64,
        /// Solver detail.
        detail: String,
    },
    /// A muscle, path or integration failed.
    #[error("at t = {time} s: {detail}")]
    Failed {
        /// Time (s).
        time: f64,
        /// What failed.
        detail: String,
    },
    /// The run was cancelled.
    #[error("cancelled at t = {0} s")]
    Cancelled(f64),
}

/// A tracked coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingTask {
    /// Task name.
    pub name: String,
    /// Velocity index of the coordinate.
    pub coordinate: usize,
    /// Configuration index of the coordinate.
    pub position: usize,
    /// Position gain (1/s²).
    pub kp: f64,
    /// Velocity gain (1/s).
    pub kv: f64,
    /// Acceleration gain.
    pub ka: f64,
}

/// Bounds of one control over time.
pub type ControlRange = Box<dyn Fn(f64) -> [f64; 2] + Sync>;

/// A CMC problem: the model, its ideal actuators and external loads, the desired kinematics
/// and tasks, and the controls' bounds (muscles first, then ideal actuators).
pub struct CmcProblem<'a> {
    /// The muscle-driven model.
    pub system: &'a Musculoskeletal,
    /// Reserve and residual actuators.
    pub actuators: &'a [IdealActuator],
    /// External loads.
    pub loads: &'a [ExternalLoadTrajectory],
    /// Desired kinematics (coordinates, speeds and accelerations).
    pub desired: &'a CoordinateTrajectories,
    /// Tracking tasks.
    pub tasks: Vec<TrackingTask>,
    /// Bounds of every control, muscles then actuators.
    pub bounds: Vec<ControlRange>,
    /// `[initial, final]` time of the setup (s); tracking runs from `initial + 0.03` to
    /// `final − T`.
    pub time_range: [f64; 2],
    /// The window `T` (s).
    pub window: f64,
    /// Relative and absolute tolerance of the forward integration.
    pub accuracy: f64,
    /// Largest step of the forward integration (s).
    pub max_step: f64,
    /// Weigh Millard muscles in the objective with OpenSim 4.6's pennation at the normalized
    /// fiber length (see [`muscle_states::rigid_tendon_active_force`]).
    pub opensim_pennation: bool,
}

/// The record of a CMC run at the window boundaries.
#[derive(Debug, Clone, Default)]
pub struct CmcRecord {
    /// Times of the records (s): the start of tracking and the end of every window.
    pub times: Vec<f64>,
    /// Coordinates (model configuration order) at each time.
    pub q: Vec<Vec<f64>>,
    /// Speeds at each time.
    pub v: Vec<Vec<f64>>,
    /// Muscle activations at each time.
    pub activations: Vec<Vec<f64>>,
    /// Fiber lengths at each time (m; NaN for rigid tendons).
    pub fiber_lengths: Vec<Vec<f64>>,
    /// Controls of the window ending at each time (the first record has the initial controls).
    pub controls: Vec<Vec<f64>>,
    /// Actuator forces at each time: tendon forces (N) then ideal actuator forces.
    pub forces: Vec<Vec<f64>>,
    /// Window starts (s) with the position errors `qₑ − q` of the tasks there.
    pub position_errors: Vec<(f64, Vec<f64>)>,
    /// Forward integration steps, accepted.
    pub steps: usize,
}

/// The workspace of a run.
struct Plant<'p, 'a> {
    p: &'p CmcProblem<'a>,
    layout: MuscleLayout,
    geometry: MomentArms,
    id: InverseDynamics,
    data: Data<f64>,
    lengths: Vec<f64>,
    speeds: Vec<f64>,
    arms: DMatrix<f64>,
    unit_forces: DMatrix<f64>,
    column: Vec<f64>,
    mass: DMatrix<f64>,
    rhs: nalgebra::DVector<f64>,
    applied: Vec<ExternalLoad>,
    zero: Vec<f64>,
    q_des: Vec<f64>,
    v_des: Vec<f64>,
    a_des: Vec<f64>,
}

/// Path lengths and speeds of every muscle at `PATH_NODES` times of a window.
struct PathSamples {
    times: [f64; PATH_NODES],
    lengths: Vec<[f64; PATH_NODES]>,
    speeds: Vec<[f64; PATH_NODES]>,
}

impl PathSamples {
    /// Length and speed of muscle `k` at `t`, cubic Hermite between nodes.
    fn at(&self, k: usize, t: f64) -> (f64, f64) {
        let n = PATH_NODES - 1;
        let span = self.times[n] - self.times[0];
        if span <= 0.0 {
            return (self.lengths[k][0], self.speeds[k][0]);
        }
        let x = ((t - self.times[0]) / span * n as f64).clamp(0.0, n as f64);
        let i = (x.floor() as usize).min(n - 1);
        let h = self.times[i + 1] - self.times[i];
        let s = x - i as f64;
        let (l0, l1, d0, d1) = (self.lengths[k][i], self.lengths[k][i + 1], self.speeds[k][i] * h, self.speeds[k][i + 1] * h);
        let (s2, s3) = (s * s, s * s * s);
        let length = (2.0 * s3 - 3.0 * s2 + 1.0) * l0 + (s3 - 2.0 * s2 + s) * d0 + (-2.0 * s3 + 3.0 * s2) * l1 + (s3 - s2) * d1;
        let slope = (6.0 * s2 - 6.0 * s) * l0 + (3.0 * s2 - 4.0 * s + 1.0) * d0 + (-6.0 * s2 + 6.0 * s) * l1 + (3.0 * s2 - 2.0 * s) * d1;
        (length, slope / h)
    }
}

impl<'p, 'a> Plant<'p, 'a> {
    fn new(p: &'p CmcProblem<'a>) -> Self {
        let m = &p.system.model;
        let nm = p.system.muscles.len();
        Self {
            p,
            layout: MuscleLayout::new(&p.system.muscles),
            geometry: MomentArms::new(p.system),
            id: InverseDynamics::new(m),
            data: Data::new(m),
            lengths: vec![0.0; nm],
            speeds: vec![0.0; nm],
            arms: DMatrix::zeros(nm, m.nv),
            unit_forces: DMatrix::zeros(m.nv, p.actuators.len()),
            column: vec![0.0; m.nv],
            mass: DMatrix::zeros(m.nv, m.nv),
            rhs: nalgebra::DVector::zeros(m.nv),
            applied: Vec::with_capacity(p.loads.len()),
            zero: vec![0.0; m.nv],
            q_des: m.default_q(),
            v_des: vec![0.0; m.nv],
            a_des: vec![0.0; m.nv],
        }
    }

    fn failed(time: f64, detail: impl std::fmt::Display) -> CmcError {
        CmcError::Failed { time, detail: detail.to_string() }
    }

    /// The desired coordinates, speeds and accelerations at `t` into `q_des`, `v_des`, `a_des`.
    fn desired(&mut self, t: f64) {
        self.p.desired.state(t, &mut self.q_des, &mut self.v_des, &mut self.a_des);
    }

    /// Path geometry at `(q, v)`: lengths, speeds and tension moment arms.
    fn geometry_at(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), CmcError> {
        let sys = self.p.system;
        self.geometry.lengths_and_tension_moment_arms(sys, q, Some(&mut self.lengths), &mut self.arms).map_err(|e| Self::failed(t, e))?;
        self.geometry.speeds(sys, q, v, &mut self.speeds).map_err(|e| Self::failed(t, e))
    }

    /// `M` at `q` into `mass`, the generalized forces of the ideal actuators per unit control
    /// into `unit_forces`, and `τ_ext − b` (external loads at `t`, zero acceleration) into `rhs`.
    fn dynamics_at(&mut self, t: f64, q: &[f64], v: &[f64]) {
        let m = &self.p.system.model;
        self.applied.clear();
        self.applied.extend(self.p.loads.iter().map(|l| l.at(t)));
        let bias = self.id.solve(m, q, v, &self.zero, &self.applied);
        for (r, b) in self.rhs.iter_mut().zip(bias.iter()) {
            *r = -b;
        }
        for (j, act) in self.p.actuators.iter().enumerate() {
            act.unit_generalized_force(m, &mut self.id, q, &mut self.column);
            self.unit_forces.column_mut(j).copy_from_slice(&self.column);
        }
        self.mass.copy_from(crba(m, &mut self.data, q));
    }

    /// The Cholesky factor of the mass matrix in `mass`; give it back with [`Self::release_mass`].
    fn factor_mass(&mut self, t: f64) -> Result<nalgebra::Cholesky<f64, nalgebra::Dyn>, CmcError> {
        nalgebra::Cholesky::new(std::mem::take(&mut self.mass)).ok_or_else(|| Self::failed(t, "the mass matrix is not positive definite"))
    }

    /// Returns the factor's storage to `mass` (overwritten by the next [`Self::dynamics_at`]).
    fn release_mass(&mut self, chol: nalgebra::Cholesky<f64, nalgebra::Dyn>) {
        self.mass = chol.unpack();
    }

    /// `ẏ` of the full state `y = (q, v, z)` at `t` with muscle excitations `u` and ideal
    /// actuator controls `c₀ + w (c₁ − c₀)`.
    fn derivative(&mut self, t: f64, y: &[f64], u: &[f64], (c0, c1, w): (&[f64], &[f64], f64), dy: &mut [f64]) -> Result<(), CmcError> {
        let m = &self.p.system.model;
        let (nq, nv) = (m.nq, m.nv);
        let (q, rest) = y.split_at(nq);
        let (v, z) = rest.split_at(nv);
        self.geometry_at(t, q, v)?;
        self.dynamics_at(t, q, v);
        let (dq, rest) = dy.split_at_mut(nq);
        let (dv, dz) = rest.split_at_mut(nv);
        for (k, muscle) in self.p.system.muscles.iter().enumerate() {
            let states = self.layout.of(z, k);
            let rates = self.layout.of_mut(dz, k);
            let force = force_and_rates(muscle, self.layout.minimum_fiber_length(k), states, self.lengths[k], self.speeds[k], u[k], rates).map_err(|e| Self::failed(t, e))?;
            for i in 0..nv {
                self.rhs[i] += self.arms[(k, i)] * force;
            }
        }
        for (j, (&a, &b)) in c0.iter().zip(c1).enumerate() {
            let cj = a + w * (b - a);
            for i in 0..nv {
                self.rhs[i] += self.unit_forces[(i, j)] * cj;
            }
        }
        let chol = self.factor_mass(t)?;
        chol.solve_mut(&mut self.rhs);
        self.release_mass(chol);
        dv.copy_from_slice(self.rhs.as_slice());
        m.qdot(q, v, dq);
        Ok(())
    }

    /// Samples the muscle paths over `[t0, t1]` along the desired kinematics shifted by the
    /// corrections `(qc, vc)` (or held at `t0`), leaving the kinematics at `t1` in
    /// `(q_end, v_end)`.
    #[allow(clippy::too_many_arguments)]
    fn sample_paths(&mut self, t0: f64, t1: f64, hold: bool, qc: &[f64], vc: &[f64], samples: &mut PathSamples, q_end: &mut [f64], v_end: &mut [f64]) -> Result<(), CmcError> {
        for j in 0..PATH_NODES {
            let t = if hold { t0 } else { t0 + (t1 - t0) * j as f64 / (PATH_NODES - 1) as f64 };
            self.desired(t);
            for (qi, (d, c)) in q_end.iter_mut().zip(self.q_des.iter().zip(qc)) {
                *qi = d + c;
            }
            for (vi, (d, c)) in v_end.iter_mut().zip(self.v_des.iter().zip(vc)) {
                *vi = d + c;
            }
            self.geometry_at(t, q_end, v_end)?;
            samples.times[j] = t0 + (t1 - t0) * j as f64 / (PATH_NODES - 1) as f64;
            for k in 0..self.lengths.len() {
                samples.lengths[k][j] = self.lengths[k];
                samples.speeds[k][j] = self.speeds[k];
            }
        }
        Ok(())
    }
}

/// Integrates muscle `k`'s states `s` over the sampled window with the constant excitation
/// `x`; returns its tendon force at the end.
fn predict(p: &CmcProblem, layout: &MuscleLayout, samples: &PathSamples, k: usize, s: &mut [f64], x: f64, solvers: &mut [OdeSolver; 2]) -> Result<f64, CmcError> {
    let muscle = &p.system.muscles[k];
    let lmin = layout.minimum_fiber_length(k);
    let [t0, t1] = [samples.times[0], samples.times[PATH_NODES - 1]];
    let solver = &mut solvers[s.len() - 1];
    solver
        .integrate(t0, t1, s, |t, y, dy| {
            let (l, ldot) = samples.at(k, t);
            force_and_rates(muscle, lmin, y, l, ldot, x, dy).map(|_| ())
        })
        .map_err(|e| CmcError::Failed { time: t1, detail: e.map_or_else(|| format!("muscle '{}': the state integration's step size underflowed", muscle.name), |e| e.to_string()) })?;
    let (l, ldot) = samples.at(k, t1);
    tendon_force(muscle, lmin, s, l, ldot).map_err(|e| CmcError::Failed { time: t1, detail: e.to_string() })
}

/// The controller: everything one window needs besides the plant.
struct Controller {
    samples: PathSamples,
    solvers: [OdeSolver; 2],
    allocator: Allocator,
    qp: Vec<Actuator>,
    qp_rhs: Vec<f64>,
    scale: Vec<f64>,
    forces: Vec<f64>,
    bounds: Vec<[f64; 2]>,
    force_bounds: Vec<[f64; 2]>,
    qc: Vec<f64>,
    vc: Vec<f64>,
    q_end: Vec<f64>,
    v_end: Vec<f64>,
    z_trial: Vec<f64>,
    accel: nalgebra::DVector<f64>,
    column: nalgebra::DVector<f64>,
}

/// Tolerance of the muscle-state integrations.
const MUSCLE_TOLERANCE: f64 = 1e-7;

impl Controller {
    fn new(p: &CmcProblem) -> Self {
        let m = &p.system.model;
        let nm = p.system.muscles.len();
        let n = nm + p.actuators.len();
        let solver = |size| OdeSolver::new(size, MUSCLE_TOLERANCE, MUSCLE_TOLERANCE, p.window.max(INITIAL_WINDOW));
        Self {
            samples: PathSamples { times: [0.0; PATH_NODES], lengths: vec![[0.0; PATH_NODES]; nm], speeds: vec![[0.0; PATH_NODES]; nm] },
            solvers: [solver(1), solver(2)],
            allocator: Allocator::default(),
            qp: (0..n).map(|_| Actuator { column: vec![0.0; p.tasks.len()], weight: 1.0, bounds: [0.0, 0.0] }).collect(),
            qp_rhs: vec![0.0; p.tasks.len()],
            scale: vec![1.0; n],
            forces: vec![0.0; n],
            bounds: vec![[0.0, 0.0]; n],
            force_bounds: vec![[0.0, 0.0]; n],
            qc: vec![0.0; m.nq],
            vc: vec![0.0; m.nv],
            q_end: vec![0.0; m.nq],
            v_end: vec![0.0; m.nv],
            z_trial: vec![0.0; 2],
            accel: nalgebra::DVector::zeros(m.nv),
            column: nalgebra::DVector::zeros(m.nv),
        }
    }

    /// Integrates every muscle's states `z` over `[t0, t1]` at the excitations `x`, the
    /// coordinates held at `t0` (OpenSim's `obtainActuatorEquilibrium`) or following the
    /// desired kinematics with the corrections in `qc`, `vc`.
    fn advance_muscles(&mut self, plant: &mut Plant, t0: f64, t1: f64, hold: bool, x: &[f64], z: &mut [f64]) -> Result<(), CmcError> {
        plant.sample_paths(t0, t1, hold, &self.qc, &self.vc, &mut self.samples, &mut self.q_end, &mut self.v_end)?;
        for k in 0..plant.p.system.muscles.len() {
            predict(plant.p, &plant.layout, &self.samples, k, plant.layout.of_mut(z, k), x[k], &mut self.solvers)?;
        }
        Ok(())
    }

    /// The controls of the window `[t, t + window]` from the state `(q, v, z)`; the task
    /// position errors into `errors`.
    #[allow(clippy::too_many_arguments)]
    fn compute(&mut self, plant: &mut Plant, t: f64, window: f64, q: &[f64], v: &[f64], z: &[f64], controls: &mut [f64], errors: &mut [f64]) -> Result<(), CmcError> {
        let p = plant.p;
        let nm = p.system.muscles.len();
        let tf = t + window;
        plant.desired(t);
        for i in 0..q.len() {
            self.qc[i] = q[i] - plant.q_des[i];
        }
        for i in 0..v.len() {
            self.vc[i] = v[i] - plant.v_des[i];
        }
        let model = &p.system.model;
        for (r, task) in p.tasks.iter().enumerate() {
            errors[r] = -self.qc[task.position];
            self.qp_rhs[r] = task.kv * -self.vc[task.coordinate] + task.kp * errors[r];
        }
        plant.desired(tf);
        for (r, task) in p.tasks.iter().enumerate() {
            self.qp_rhs[r] += task.ka * plant.a_des[task.coordinate];
        }
        for (i, b) in p.bounds.iter().enumerate() {
            self.bounds[i] = b(t);
        }
        // The forces reachable at tf.
        plant.sample_paths(t, tf, false, &self.qc, &self.vc, &mut self.samples, &mut self.q_end, &mut self.v_end)?;
        for k in 0..nm {
            let n = plant.layout.of(z, k).len();
            let mut reach = [0.0; 2];
            for (side, r) in reach.iter_mut().enumerate() {
                self.z_trial[..n].copy_from_slice(plant.layout.of(z, k));
                *r = predict(p, &plant.layout, &self.samples, k, &mut self.z_trial[..n], self.bounds[k][side], &mut self.solvers)?;
            }
            if reach[1] - reach[0] < 1.0 {
                self.bounds[k][1] = self.bounds[k][0];
            }
            self.force_bounds[k] = [reach[0].min(reach[1]), reach[0].max(reach[1])];
        }
        for (j, act) in p.actuators.iter().enumerate() {
            let [a, b] = self.bounds[nm + j].map(|x| x * act.optimal_force);
            self.force_bounds[nm + j] = [a.min(b), a.max(b)];
        }
        // Static optimization at tf.
        let (q_end, v_end) = (std::mem::take(&mut self.q_end), std::mem::take(&mut self.v_end));
        let geometry = plant.geometry_at(tf, &q_end, &v_end);
        plant.dynamics_at(tf, &q_end, &v_end);
        (self.q_end, self.v_end) = (q_end, v_end);
        geometry?;
        let chol = plant.factor_mass(tf)?;
        self.accel.copy_from(&plant.rhs);
        chol.solve_mut(&mut self.accel);
        for (r, task) in p.tasks.iter().enumerate() {
            self.qp_rhs[r] -= self.accel[task.coordinate];
        }
        for i in 0..nm + p.actuators.len() {
            if i < nm {
                let full = rigid_tendon_active_force(&p.system.muscles[i], plant.lengths[i], plant.speeds[i], p.opensim_pennation);
                // OpenSim floors a vanishing F̂ at 1e-308, which leaves the program singular;
                // 0.1 % of F₀ keeps such a muscle at its lowest force just as firmly.
                self.scale[i] = full.max(1e-3 * p.system.muscles[i].max_isometric_force);
                for c in 0..model.nv {
                    self.column[c] = plant.arms[(i, c)];
                }
            } else {
                let act = &p.actuators[i - nm];
                self.scale[i] = act.optimal_force.abs().max(f64::MIN_POSITIVE);
                for c in 0..model.nv {
                    self.column[c] = plant.unit_forces[(c, i - nm)] / act.optimal_force;
                }
            }
            chol.solve_mut(&mut self.column);
            let s = self.scale[i];
            for (r, task) in p.tasks.iter().enumerate() {
                self.qp[i].column[r] = self.column[task.coordinate] * s;
            }
            // OpenSim's stand-in bound for an unbounded control is left out of the program
            // (the control is clamped to it afterwards).
            self.qp[i].bounds = self.force_bounds[i].map(|f| if f.abs() >= UNBOUNDED_CONTROL * s { f.signum() * f64::INFINITY } else { f / s });
        }
        plant.release_mass(chol);
        let solution = self.allocator.solve(&self.qp, &self.qp_rhs).map_err(|e| CmcError::Infeasible { time: t, detail: e.to_string() })?;
        for (f, (x, s)) in self.forces.iter_mut().zip(solution.iter().zip(&self.scale)) {
            *f = x * s;
        }
        // Controls that reach the optimal forces at tf.
        for i in 0..nm + p.actuators.len() {
            let force = self.forces[i];
            controls[i] = if i < nm {
                self.excitation_for(p, &plant.layout, i, z, force)?
            } else {
                (force / p.actuators[i - nm].optimal_force).clamp(self.bounds[i][0], self.bounds[i][1])
            };
        }
        Ok(())
    }

    /// The constant excitation of muscle `k` within its bounds whose force at the end of the
    /// sampled window is `target` (N): the Illinois variant of regula falsi on the monotone
    /// force, from the bounds' forces.
    fn excitation_for(&mut self, p: &CmcProblem, layout: &MuscleLayout, k: usize, z: &[f64], target: f64) -> Result<f64, CmcError> {
        let [mut xa, mut xb] = self.bounds[k];
        if xb <= xa {
            return Ok(xa);
        }
        let n = layout.of(z, k).len();
        let force_at = |x: f64, trial: &mut [f64], solvers: &mut [OdeSolver; 2]| -> Result<f64, CmcError> {
            trial[..n].copy_from_slice(layout.of(z, k));
            predict(p, layout, &self.samples, k, &mut trial[..n], x, solvers)
        };
        let mut fa = force_at(xa, &mut self.z_trial, &mut self.solvers)? - target;
        let mut fb = force_at(xb, &mut self.z_trial, &mut self.solvers)? - target;
        if fa >= 0.0 {
            return Ok(xa);
        }
        if fb <= 0.0 {
            return Ok(xb);
        }
        let tolerance = 1e-6 * p.system.muscles[k].max_isometric_force;
        let mut side = 0i8;
        for _ in 0..100 {
            let x = (xa * fb - xb * fa) / (fb - fa);
            let f = force_at(x, &mut self.z_trial, &mut self.solvers)? - target;
            if f.abs() <= tolerance || xb - xa < 1e-12 {
                return Ok(x);
            }
            if f < 0.0 {
                (xa, fa) = (x, f);
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            } else {
                (xb, fb) = (x, f);
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            }
        }
        Ok(0.5 * (xa + xb))
    }
}

/// Runs computed muscle control on `p`.
pub fn run(p: &CmcProblem, progress: &mut dyn Progress, cancel: &Cancel) -> Result<CmcRecord, CmcError> {
    let model = &p.system.model;
    let (nq, nv, nm, na) = (model.nq, model.nv, p.system.muscles.len(), p.actuators.len());
    let mut plant = Plant::new(p);
    let mut ctl = Controller::new(p);
    let nz = plant.layout.len();
    let ti = p.time_range[0];
    let mut y = vec![0.0; nq + nv + nz];
    plant.desired(ti);
    y[..nq].copy_from_slice(&plant.q_des);
    y[nq..nq + nv].copy_from_slice(&plant.v_des);
    let (q0, v0) = (y[..nq].to_vec(), y[nq..nq + nv].to_vec());
    plant.geometry_at(ti, &q0, &v0)?;
    for k in 0..nm {
        let length = plant.lengths[k];
        initial_states(&p.system.muscles[k], DEFAULT_ACTIVATION, length, plant.layout.of_mut(&mut y[nq + nv..], k)).map_err(|e| Plant::failed(ti, e))?;
    }
    // Initial states (OpenSim's CMC::computeInitialStates).
    let mut controls = vec![0.0; nm + na];
    let mut errors = vec![0.0; p.tasks.len()];
    let low = vec![EQUILIBRATION_EXCITATION; nm + na];
    ctl.qc.fill(0.0);
    ctl.vc.fill(0.0);
    for _ in 0..2 {
        ctl.advance_muscles(&mut plant, ti, ti + EQUILIBRATION_TIME, true, &low, &mut y[nq + nv..])?;
    }
    for round in 0..2 {
        let (q, rest) = y.split_at(nq);
        let (v, z) = rest.split_at(nv);
        ctl.compute(&mut plant, ti, INITIAL_WINDOW, q, v, z, &mut controls, &mut errors)?;
        if round == 0 {
            ctl.advance_muscles(&mut plant, ti, ti + EQUILIBRATION_TIME, true, &controls, &mut y[nq + nv..])?;
        }
    }
    ctl.qc.fill(0.0);
    ctl.vc.fill(0.0);
    ctl.advance_muscles(&mut plant, ti, ti + INITIAL_WINDOW, false, &controls, &mut y[nq + nv..])?;
    y[..nq].copy_from_slice(&ctl.q_end);
    y[nq..nq + nv].copy_from_slice(&ctl.v_end);
    // Tracking.
    let start = ti + INITIAL_WINDOW;
    let end = p.time_range[1] - p.window;
    let windows = ((end - start) / p.window - 1e-9).ceil().max(0.0) as usize;
    let mut record = CmcRecord::default();
    let mut previous = controls.clone();
    record_state(&mut plant, &mut record, start, &y, &controls)?;
    let mut solver = OdeSolver::new(y.len(), p.accuracy, p.accuracy, p.window.min(p.max_step));
    progress.stage("CMC", windows as u64, "windows");
    for w in 0..windows {
        let t = start + w as f64 * p.window;
        let tf = (start + (w + 1) as f64 * p.window).min(end.max(t));
        {
            let (q, rest) = y.split_at(nq);
            let (v, z) = rest.split_at(nv);
            ctl.compute(&mut plant, t, tf - t, q, v, z, &mut controls, &mut errors)?;
        }
        record.position_errors.push((t, errors.clone()));
        let (u, ideal_new) = controls.split_at(nm);
        let ideal_old = &previous[nm..];
        let stats = solver
            .integrate(t, tf, &mut y, |tau, state, dy| plant.derivative(tau, state, u, (ideal_old, ideal_new, (tau - t) / (tf - t)), dy))
            .map_err(|e| e.unwrap_or_else(|| Plant::failed(t, "the forward integration's step size underflowed")))?;
        record.steps += stats.steps;
        previous.copy_from_slice(&controls);
        record_state(&mut plant, &mut record, tf, &y, &controls)?;
        progress.advance(w as u64 + 1);
        if cancel.is_cancelled() {
            return Err(CmcError::Cancelled(tf));
        }
    }
    progress.finish();
    Ok(record)
}

/// Appends the state `y` at `t`, the controls and the actuator forces to `record`.
fn record_state(plant: &mut Plant, record: &mut CmcRecord, t: f64, y: &[f64], controls: &[f64]) -> Result<(), CmcError> {
    let p = plant.p;
    let model = &p.system.model;
    let (q, rest) = y.split_at(model.nq);
    let (v, z) = rest.split_at(model.nv);
    plant.geometry_at(t, q, v)?;
    let mut forces = vec![];
    let mut activations = vec![];
    let mut fibers = vec![];
    for (k, muscle) in p.system.muscles.iter().enumerate() {
        let s = plant.layout.of(z, k);
        forces.push(tendon_force(muscle, plant.layout.minimum_fiber_length(k), s, plant.lengths[k], plant.speeds[k]).map_err(|e| Plant::failed(t, e))?);
        activations.push(s[0]);
        fibers.push(s.get(1).copied().unwrap_or(f64::NAN));
    }
    let nm = p.system.muscles.len();
    forces.extend(p.actuators.iter().zip(&controls[nm..]).map(|(a, c)| a.optimal_force * c));
    record.times.push(t);
    record.q.push(q.to_vec());
    record.v.push(v.to_vec());
    record.activations.push(activations);
    record.fiber_lengths.push(fibers);
    record.controls.push(controls.to_vec());
    record.forces.push(forces);
    Ok(())
}
