//! Solving a transcribed problem and reading the optimum back: trajectories per phase,
//! controls, forces of held points and contacts with their friction ratio, impulses, and
//! a re-simulation of the optimal controls and forces by the variational integrator alone.

use crate::integrator::VariationalIntegrator;
use crate::ipopt::{self, Iteration, Nlp, Options, Status};
use crate::problem::HessianSpec;
use crate::setup::Setup;
use crate::transcription::{friction_ratio, Transcription};
use motus_core::{Cancel, CoordinateKind, Progress};
use motus_io::results::ResultFile;
use motus_io::table::Table;
use std::fmt::Write as _;
use std::time::Instant;

/// Why a solve could not run.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// IPOPT is missing or refused the problem.
    #[error("{0}")]
    Ipopt(String),
    /// A level of mesh refinement could not be set up.
    #[error(transparent)]
    Setup(#[from] crate::setup::SetupError),
}

/// Solves a problem file's problem with its mesh refinement (`[solver] refine`): the coarse
/// levels first, each from the previous one, then the problem as written.
///
/// # Errors
/// As [`Setup::new`] and [`solve`].
pub fn solve_refined(file: &crate::setup::ProblemFile, progress: &mut dyn Progress, cancel: &Cancel, log: &mut dyn FnMut(&Iteration)) -> Result<Solution, SolveError> {
    let mut previous: Option<Solution> = None;
    let (mut seconds, mut iterations, mut levels) = (0.0, 0, Vec::new());
    for level in (0..=file.spec.solver.refine).rev() {
        let mut spec = file.spec.clone();
        for p in &mut spec.phases {
            p.intervals = (p.intervals >> level).max(1);
        }
        let mut setup = Setup::new(&spec, file.system.clone(), &file.base)?;
        if let Some(prev) = &previous {
            setup.guess_from(prev)?;
        }
        let mut solution = solve(setup, progress, cancel, log)?;
        seconds += solution.seconds;
        iterations += solution.iterations;
        levels.push(spec.phases.iter().map(|p| p.intervals).sum::<usize>());
        solution.seconds = seconds;
        solution.iterations = iterations;
        solution.levels = levels.clone();
        if level > 0 && !solution.status.is_optimal() {
            return Ok(solution);
        }
        previous = Some(solution);
    }
    Ok(previous.expect("at least the final level is solved"))
}

/// One held point's or contact's force history.
#[derive(Debug, Clone)]
pub struct ElementResult {
    /// Name.
    pub name: String,
    /// Force at every node (N), in the frame of the body it is held on (the ground's for
    /// the ground).
    pub force: Vec<[f64; 3]>,
    /// Moment at every node (N·m), same frame (welds; zeros otherwise).
    pub moment: Vec<[f64; 3]>,
    /// The world position it was held at (m).
    pub location: [f64; 3],
    /// Normal force and friction ratio `|F_t|/F_n` per node (contacts only).
    pub friction: Option<Vec<(f64, f64)>>,
    /// The friction coefficient (contacts only).
    pub mu: Option<f64>,
    /// A weld (force and moment).
    pub weld: bool,
    /// Its impulse during the impact that starts the phase (N·s, then N·m·s for a weld), in
    /// the frame of the body it is held on.
    pub impulse: Option<Vec<f64>>,
}

/// A coordinate held over a phase.
#[derive(Debug, Clone)]
pub struct HoldResult {
    /// The coordinate.
    pub name: String,
    /// The value it was held at (rad or m).
    pub value: f64,
    /// The holding torque or force at every node (N·m or N).
    pub torque: Vec<f64>,
    /// Its impulse during the impact that starts the phase (N·m·s or N·s).
    pub impulse: Option<f64>,
}

/// One phase of the optimum.
#[derive(Debug, Clone)]
pub struct PhaseResult {
    /// Name.
    pub name: String,
    /// Node times (s).
    pub time: Vec<f64>,
    /// Configurations at the nodes (rad, m, quaternion entries).
    pub q: Vec<Vec<f64>>,
    /// Velocities (quasi-velocities) at the nodes: the boundary unknowns at the ends,
    /// central differences inside.
    pub v: Vec<Vec<f64>>,
    /// Controls per interval (N·m, N; activations).
    pub u: Vec<Vec<f64>>,
    /// Muscle tensions per interval (N), in the order of [`Solution::muscles`].
    pub tensions: Vec<Vec<f64>>,
    /// Held points and contacts.
    pub elements: Vec<ElementResult>,
    /// At every node, each element's point and force in the world frame
    /// `[x, y, z, Fx, Fy, Fz]` (m, N): the arrows a viewer draws.
    pub world_forces: Vec<Vec<[f64; 6]>>,
    /// Held coordinates.
    pub holds: Vec<HoldResult>,
    /// Duration (s).
    pub duration: f64,
    /// Impulses of the transition at the start: (coordinate, N·s or N·m·s).
    pub impulses: Vec<(String, f64)>,
    /// Largest deviation of the re-simulated configurations from the optimum (rad or m), or
    /// why the re-simulation stopped.
    pub resimulation: Result<f64, String>,
    /// Re-simulated steps whose Newton iteration had to start from the optimum's next node.
    pub resimulation_rescued: usize,
    /// The phase's energy balance.
    pub energy: EnergyAccount,
}

/// A phase's energy balance: kinetic and potential energy at its ends, the work the drives
/// (torques, forces, muscles) do over it, `Σ h τ̄ₖ · v̄ₖ` with the interval's midpoint forcing
/// and velocity, and the kinetic energy its starting impact takes (held points, contacts and
/// welds do no work: their points do not move on their surfaces). The balance error is
/// `ΔE − W`, which the discrete mechanics leaves at second order in the step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyAccount {
    /// Kinetic energy at the start and the end (J).
    pub kinetic: [f64; 2],
    /// Potential energy at the start and the end (J).
    pub potential: [f64; 2],
    /// Work of the drives (J).
    pub work: f64,
    /// The energy the drives exchange, `Σ |Wₖ|` over the intervals (J).
    pub exchanged: f64,
    /// Kinetic energy taken by the impact that starts the phase (J).
    pub impact: f64,
}

impl EnergyAccount {
    /// `ΔE − W` (J).
    pub fn error(&self) -> f64 {
        self.kinetic[1] + self.potential[1] - self.kinetic[0] - self.potential[0] - self.work
    }

    /// The error relative to the energy exchanged, `max(|ΔK|, |ΔV|, Σ |Wₖ|)`.
    pub fn relative_error(&self) -> f64 {
        let scale = (self.kinetic[1] - self.kinetic[0]).abs().max((self.potential[1] - self.potential[0]).abs()).max(self.exchanged);
        if scale > 0.0 {
            self.error().abs() / scale
        } else {
            0.0
        }
    }
}

/// The outcome of a solve.
#[derive(Debug, Clone)]
pub struct Solution {
    /// How IPOPT ended.
    pub status: Status,
    /// Iterations.
    pub iterations: usize,
    /// Wall time of the solve (s).
    pub seconds: f64,
    /// Objective.
    pub objective: f64,
    /// Largest constraint violation.
    pub violation: f64,
    /// What the most violated constraint is, in words.
    pub worst_constraint: String,
    /// Number of unknowns and constraints.
    pub size: (usize, usize),
    /// Phases.
    pub phases: Vec<PhaseResult>,
    /// Names of the velocity entries (coordinates; a quaternion joint's `_wx` … `_vz`).
    pub coordinates: Vec<String>,
    /// What each velocity entry measures (for units).
    pub kinds: Vec<CoordinateKind>,
    /// Names of the configuration entries.
    pub q_names: Vec<String>,
    /// What each configuration entry measures.
    pub q_kinds: Vec<CoordinateKind>,
    /// Column label of each control (`COORD_torque_Nm`, `MUSCLE_activation`).
    pub control_labels: Vec<String>,
    /// Names of the driven muscles.
    pub muscles: Vec<String>,
    /// The final point (all unknowns).
    pub x: Vec<f64>,
    /// Intervals of each mesh-refinement level solved, coarse to fine (one entry without
    /// refinement); `iterations` and `seconds` are totals over them.
    pub levels: Vec<usize>,
    /// The picture series of the motion (`frames.svg`).
    pub pictures: String,
}

struct Driven<'a> {
    t: &'a mut Transcription,
    progress: &'a mut dyn Progress,
    cancel: &'a Cancel,
    log: &'a mut dyn FnMut(&Iteration),
}

impl Nlp for Driven<'_> {
    fn objective(&mut self, x: &[f64]) -> Option<f64> {
        self.t.objective(x)
    }
    fn gradient(&mut self, x: &[f64], out: &mut [f64]) -> bool {
        self.t.gradient(x, out)
    }
    fn constraints(&mut self, x: &[f64], out: &mut [f64]) -> bool {
        self.t.constraints(x, out)
    }
    fn jacobian(&mut self, x: &[f64], values: &mut [f64]) -> bool {
        self.t.jacobian(x, values)
    }
    fn hessian(&mut self, x: &[f64], sigma: f64, lambda: &[f64], values: &mut [f64]) -> bool {
        self.t.hessian(x, sigma, lambda, values)
    }
    fn iteration(&mut self, info: &Iteration) -> bool {
        self.progress.advance(info.count as u64);
        (self.log)(info);
        !self.cancel.is_cancelled()
    }
}

/// Transcribes and solves `setup`, reporting every iteration to `progress` and `log`;
/// `cancel` stops at the next iteration (status [`Status::UserStop`], last point kept).
///
/// # Errors
/// IPOPT cannot be loaded or refuses the problem.
pub fn solve(setup: Setup, progress: &mut dyn Progress, cancel: &Cancel, log: &mut dyn FnMut(&Iteration)) -> Result<Solution, SolveError> {
    ipopt::available().map_err(SolveError::Ipopt)?;
    let options = Options {
        tolerance: setup.solver.tolerance,
        constraint_tolerance: setup.solver.constraint_tolerance,
        max_iterations: setup.solver.max_iterations,
        exact_hessian: match setup.solver.hessian {
            HessianSpec::Exact => true,
            HessianSpec::LimitedMemory => false,
            HessianSpec::Auto => setup.muscles.is_none(),
        },
        print_level: 0,
    };
    let mut t = Transcription::new(setup);
    let x0 = t.setup.x0.clone();
    let mut structure = t.structure.clone();
    structure.x_scaling = t.setup.scaling();
    structure.g_scaling = constraint_scaling(&mut t, &x0, &structure.x_scaling);
    progress.stage("IPOPT", options.max_iterations as u64, "iterations");
    let started = Instant::now();
    let result = {
        let mut driven = Driven { t: &mut t, progress, cancel, log };
        ipopt::solve(&mut driven, &structure, &x0, &options).map_err(SolveError::Ipopt)?
    };
    let seconds = started.elapsed().as_secs_f64();
    progress.finish();
    let (violation, worst_constraint) = t.worst_constraint(&result.x);
    let mut phases = read_phases(&mut t, &result.x);
    resimulate(&mut t, &result.x, &mut phases);
    let model = &t.setup.mech.model;
    let kinds: Vec<CoordinateKind> = (0..model.nv)
        .map(|d| {
            let j = &model.joints[model.dof_body[d]];
            match j.model {
                motus_core::JointModel::Spherical => CoordinateKind::Rotational,
                motus_core::JointModel::Free => if d - j.idx_v < 3 { CoordinateKind::Rotational } else { CoordinateKind::Translational },
                _ => j.coordinates[d - j.idx_v].kind,
            }
        })
        .collect();
    let muscles = t.setup.muscles.as_ref().map_or(vec![], |d| d.names());
    let mut frames = Vec::new();
    for ph in &phases {
        let nn = ph.q.len() - 1;
        let count = if phases.len() > 1 { 6 } else { 12 }.min(nn + 1);
        for j in 0..count {
            let k = if count > 1 { j * nn / (count - 1) } else { 0 };
            frames.push((ph.time[k], ph.q[k].clone()));
        }
    }
    let pictures = motus_io::plot::picture_series(&format!("{}: frames of the optimal motion", model.name), model, &frames);
    let control_labels = t.setup.control_dof.iter().map(|&d| control_label(&model.v_names[d], kinds[d])).chain(muscles.iter().map(|m| format!("{m}_activation"))).collect();
    Ok(Solution {
        status: result.status,
        iterations: result.iterations,
        seconds,
        objective: result.objective,
        violation,
        worst_constraint,
        size: (t.nx(), t.m()),
        phases,
        coordinates: model.v_names.clone(),
        kinds,
        q_names: model.q_names.clone(),
        q_kinds: crate::setup::configuration_kinds(model),
        control_labels,
        muscles,
        x: result.x,
        levels: vec![],
        pictures,
    })
}

fn read_phases(t: &mut Transcription, x: &[f64]) -> Vec<PhaseResult> {
    let mut phases = phase_values(t, x);
    let mut tau = vec![0.0; t.setup.nv];
    for (p, ph) in phases.iter_mut().enumerate() {
        for (k, tension) in ph.tensions.iter_mut().enumerate() {
            t.interval_muscle_forces(x, p, k, &mut tau, tension);
        }
    }
    phases
}

fn phase_values(t: &Transcription, x: &[f64]) -> Vec<PhaseResult> {
    let s = &t.setup;
    let (nq, nv) = (s.nq, s.nv);
    let starts = s.phase_starts(x);
    let names = &s.mech.model.v_names;
    s.phases
        .iter()
        .zip(starts)
        .map(|(ph, t0)| {
            let nn = ph.intervals;
            let duration = s.duration(ph, x);
            let h = duration / nn as f64;
            let q: Vec<Vec<f64>> = (0..=nn).map(|k| x[ph.q(k)..ph.q(k) + nq].to_vec()).collect();
            let v = (0..=nn)
                .map(|k| match k {
                    0 => x[ph.v0..ph.v0 + nv].to_vec(),
                    k if k == nn => x[ph.v_end..ph.v_end + nv].to_vec(),
                    k => {
                        let qd: Vec<f64> = (0..nq).map(|i| (q[k + 1][i] - q[k - 1][i]) / (2.0 * h)).collect();
                        let mut v = vec![0.0; nv];
                        s.mech.quasi_velocity(&q[k], &qd, &mut v);
                        v
                    }
                })
                .collect();
            let u = (0..nn).map(|k| x[ph.u(k)..ph.u(k) + s.nu].to_vec()).collect();
            let tensions = vec![vec![0.0; s.muscles.as_ref().map_or(0, |d| d.len())]; nn];
            let element_impulses = ph.impulse.as_ref().and_then(|imp| imp.elements);
            let elements = ph
                .elements
                .iter()
                .map(|el| {
                    let at = |k: usize, a: usize| x[ph.f(k) + el.f_off + a];
                    let force: Vec<[f64; 3]> = (0..=nn)
                        .map(|k| match el.plane {
                            Some((n, _)) => [n[0] * at(k, 0), n[1] * at(k, 0), n[2] * at(k, 0)],
                            None => [at(k, 0), at(k, 1), at(k, 2)],
                        })
                        .collect();
                    let moment: Vec<[f64; 3]> = (0..=nn).map(|k| if el.weld.is_some() { [at(k, 3), at(k, 4), at(k, 5)] } else { [0.0; 3] }).collect();
                    let location = el.location.at(x);
                    let friction = el.friction.as_ref().map(|fr| force.iter().map(|f| friction_ratio(fr, f)).collect());
                    let impulse = element_impulses.map(|at| x[at + el.f_off..at + el.f_off + el.nf()].to_vec());
                    ElementResult { name: el.name.clone(), force, moment, weld: el.weld.is_some(), location, friction, mu: el.friction.as_ref().map(|f| f.mu), impulse }
                })
                .collect();
            let mut data = motus_core::Data::new(&s.mech.model);
            let mut qn = vec![0.0; nq];
            let world_forces = (0..=nn)
                .map(|k| {
                    s.mech.normalized(&q[k], &mut qn);
                    motus_core::forward_kinematics_position(&s.mech.model, &mut data, &qn);
                    ph.elements
                        .iter()
                        .zip(&elements)
                        .map(|(el, r): (&crate::setup::Element, &ElementResult)| {
                            let p = data.world_from_body[el.body].transform_point(&el.point);
                            let f = el.on.map_or(nalgebra::Matrix3::identity(), |b| data.world_from_body[b].rotation) * nalgebra::Vector3::from(r.force[k]);
                            [p.x, p.y, p.z, f.x, f.y, f.z]
                        })
                        .collect()
                })
                .collect();
            let holds = ph
                .holds
                .iter()
                .map(|h| HoldResult {
                    name: h.name.clone(),
                    value: x[h.value],
                    torque: (0..=nn).map(|k| x[ph.f(k) + h.f_off]).collect(),
                    impulse: element_impulses.map(|at| x[at + h.f_off]),
                })
                .collect();
            let impulses = ph.impulse.as_ref().map_or(vec![], |imp| imp.dofs.iter().enumerate().map(|(j, &d)| (names[d].clone(), x[imp.var + j])).collect());
            PhaseResult {
                name: ph.name.clone(),
                time: (0..=nn).map(|k| t0 + k as f64 * h).collect(),
                q,
                v,
                u,
                tensions,
                elements,
                world_forces,
                holds,
                duration,
                impulses,
                resimulation: Err("not run".into()),
                resimulation_rescued: 0,
                energy: EnergyAccount::default(),
            }
        })
        .collect()
}

/// Re-runs each phase with the variational integrator from its start state, under the
/// optimal torques, the muscles' generalized forces along the optimum and the optimal forces
/// of held points and contacts, and records the largest deviation from the optimal
/// configurations.
fn resimulate(t: &mut Transcription, x: &[f64], phases: &mut [PhaseResult]) {
    let (nq, n) = (t.setup.nq, t.setup.nv);
    let mut phases_end: Vec<Vec<f64>> = Vec::with_capacity(phases.len());
    for (p, out) in phases.iter_mut().enumerate() {
        let nn = out.q.len() - 1;
        let h = out.duration / nn as f64;
        let mut tension = vec![0.0; out.tensions.first().map_or(0, Vec::len)];
        let tau: Vec<Vec<f64>> = (0..nn)
            .map(|k| {
                let mut g = vec![0.0; n];
                t.interval_muscle_forces(x, p, k, &mut g, &mut tension);
                for (c, &d) in t.setup.control_dof.iter().enumerate() {
                    g[d] += out.u[k][c];
                }
                g
            })
            .collect();
        let impulses: Vec<Vec<f64>> = (0..nn)
            .map(|k| {
                let mut node = vec![0.0; n];
                t.node_impulse(x, p, k, if k == 0 { 0.5 * h } else { h }, &mut node);
                node
            })
            .collect();
        out.energy = energy_account(&t.setup, out, &tau, h);
        if p > 0 {
            let before = &phases_end[p - 1];
            out.energy.impact = kinetic(&t.setup, &out.q[0], before) - out.energy.kinetic[0];
        }
        phases_end.push(out.v[nn].clone());
        let mut vi = VariationalIntegrator::new(&t.setup.mech, t.setup.quadrature, h);
        let mut sim = vec![out.q[0].clone()];
        let mut q1 = vec![0.0; nq];
        // Newton starts from the extrapolated motion; where that misses (long steps of light
        // segments make the implicit step's equations have several roots), from the optimum's
        // own next node, and the summary counts those steps.
        let mut rescued = 0;
        let run = (|| {
            if vi.first_step(&out.q[0], &out.v[0], &tau[0], &impulses[0], &mut q1).is_err() {
                q1.copy_from_slice(&out.q[1]);
                vi.first_step_from(&out.q[0], &out.v[0], &tau[0], &impulses[0], &mut q1)?;
                rescued += 1;
            }
            sim.push(q1);
            for k in 1..nn {
                let mut next = vec![0.0; nq];
                if vi.step(&sim[k - 1], &sim[k], &tau[k - 1], &tau[k], &impulses[k], &mut next, k).is_err() {
                    next.copy_from_slice(&out.q[k + 1]);
                    vi.step_from(&sim[k - 1], &sim[k], &tau[k - 1], &tau[k], &impulses[k], &mut next, k)?;
                    rescued += 1;
                }
                sim.push(next);
            }
            Ok::<_, crate::integrator::StepError>(())
        })();
        out.resimulation_rescued = rescued;
        out.resimulation = match run {
            Ok(()) => Ok(sim.iter().zip(&out.q).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max)),
            Err(e) => Err(e.to_string()),
        };
    }
}

/// IPOPT's gradient-based constraint scaling, for the scaled unknowns: each row's largest
/// Jacobian entry at `x0`, divided by its unknown's scale, brought down to 100.
fn constraint_scaling(t: &mut Transcription, x0: &[f64], x_scaling: &[f64]) -> Vec<f64> {
    let mut values = vec![0.0; t.structure.jacobian.len()];
    t.jacobian(x0, &mut values);
    let mut largest = vec![0.0f64; t.m()];
    for (&(r, c), v) in t.structure.jacobian.iter().zip(&values) {
        if v.is_finite() {
            largest[r] = largest[r].max((v / x_scaling[c]).abs());
        }
    }
    largest.iter().map(|&g| if g > 100.0 { 100.0 / g } else { 1.0 }).collect()
}

/// Kinetic energy (J) at configuration `q` and velocity `v`.
fn kinetic(s: &Setup, q: &[f64], v: &[f64]) -> f64 {
    let model = &s.mech.model;
    let mut qn = vec![0.0; q.len()];
    s.mech.normalized(q, &mut qn);
    let mut data = motus_core::Data::new(model);
    motus_core::forward_kinematics(model, &mut data, &qn, v, &vec![0.0; v.len()]);
    motus_core::com::kinetic_energy(model, &data)
}

/// Potential energy (J) at configuration `q`.
fn potential(s: &Setup, q: &[f64]) -> f64 {
    let model = &s.mech.model;
    let mut qn = vec![0.0; q.len()];
    s.mech.normalized(q, &mut qn);
    let mut data = motus_core::Data::new(model);
    motus_core::forward_kinematics_position(model, &mut data, &qn);
    motus_core::com::potential_energy(model, &data)
}

/// A phase's [`EnergyAccount`] (without its impact) from its nodes and the generalized
/// forces `tau` of its drives per interval.
fn energy_account(s: &Setup, out: &PhaseResult, tau: &[Vec<f64>], h: f64) -> EnergyAccount {
    let last = out.q.len() - 1;
    let (mut work, mut exchanged) = (0.0, 0.0);
    let (mut mid, mut rate, mut vbar) = (vec![0.0; s.nq], vec![0.0; s.nq], vec![0.0; s.nv]);
    for (k, f) in tau.iter().enumerate() {
        for i in 0..s.nq {
            mid[i] = 0.5 * (out.q[k][i] + out.q[k + 1][i]);
            rate[i] = (out.q[k + 1][i] - out.q[k][i]) / h;
        }
        s.mech.quasi_velocity(&mid, &rate, &mut vbar);
        let w = h * f.iter().zip(&vbar).map(|(a, b)| a * b).sum::<f64>();
        work += w;
        exchanged += w.abs();
    }
    EnergyAccount {
        kinetic: [kinetic(s, &out.q[0], &out.v[0]), kinetic(s, &out.q[last], &out.v[last])],
        potential: [potential(s, &out.q[0]), potential(s, &out.q[last])],
        work,
        exchanged,
        impact: 0.0,
    }
}

/// The column label of a control: `COORDINATE_torque_Nm` or `COORDINATE_force_N`.
pub fn control_label(name: &str, kind: CoordinateKind) -> String {
    match kind {
        CoordinateKind::Rotational => format!("{name}_torque_Nm"),
        CoordinateKind::Translational => format!("{name}_force_N"),
        CoordinateKind::Other | CoordinateKind::Coupled => format!("{name}_control"),
    }
}

impl Solution {
    /// The result files: per phase `states.sto` (coordinates in degrees or metres, speeds),
    /// `controls.sto` (value of the interval starting at each node), `forces.sto` (held
    /// points and contacts: world force, normal force, friction ratio), prefixed by the
    /// phase name when there are several; and `summary.txt`.
    pub fn files(&self) -> Vec<(String, ResultFile)> {
        let mut files = Vec::new();
        let several = self.phases.len() > 1;
        let deg = |i: usize, x: f64| if self.kinds[i] == CoordinateKind::Rotational { x.to_degrees() } else { x };
        for ph in &self.phases {
            let prefix = if several { format!("{}_", ph.name) } else { String::new() };
            let labels: Vec<String> = self.q_names.iter().cloned().chain(self.coordinates.iter().map(|c| format!("{c}_speed"))).collect();
            let mut states = Table::new(format!("{}states", prefix), labels);
            states.in_degrees = Some(true);
            let qdeg = |i: usize, x: f64| if self.q_kinds[i] == CoordinateKind::Rotational { x.to_degrees() } else { x };
            for (k, &t) in ph.time.iter().enumerate() {
                let row: Vec<f64> = (0..self.q_names.len()).map(|i| qdeg(i, ph.q[k][i])).chain((0..self.coordinates.len()).map(|i| deg(i, ph.v[k][i]))).collect();
                states.push_row(t, &row);
            }
            files.push((format!("{prefix}states.sto"), ResultFile::Table(states)));
            if !self.control_labels.is_empty() {
                let labels = self.control_labels.clone();
                let mut controls = Table::new(format!("{}controls", prefix), labels);
                controls.in_degrees = Some(false);
                for (k, &t) in ph.time.iter().enumerate() {
                    controls.push_row(t, &ph.u[k.min(ph.u.len() - 1)]);
                }
                files.push((format!("{prefix}controls.sto"), ResultFile::Table(controls)));
            }
            if !self.muscles.is_empty() {
                let mut tensions = Table::new(format!("{}muscles", prefix), self.muscles.iter().map(|m| format!("{m}_tension_N")).collect());
                tensions.in_degrees = Some(false);
                for (k, &t) in ph.time.iter().enumerate() {
                    tensions.push_row(t, &ph.tensions[k.min(ph.tensions.len() - 1)]);
                }
                files.push((format!("{prefix}muscles.sto"), ResultFile::Table(tensions)));
            }
            if !ph.elements.is_empty() || !ph.holds.is_empty() {
                let mut labels = Vec::new();
                for el in &ph.elements {
                    for a in ["x", "y", "z"] {
                        labels.push(format!("{}_force_{a}_N", el.name));
                    }
                    if el.weld {
                        for a in ["x", "y", "z"] {
                            labels.push(format!("{}_moment_{a}_Nm", el.name));
                        }
                    }
                    if el.friction.is_some() {
                        labels.push(format!("{}_normal_N", el.name));
                        labels.push(format!("{}_friction_ratio", el.name));
                    }
                }
                for h in &ph.holds {
                    let rotational = self.coordinates.iter().position(|c| *c == h.name).is_some_and(|i| self.kinds[i] == CoordinateKind::Rotational);
                    labels.push(format!("{}_holding_{}", h.name, if rotational { "torque_Nm" } else { "force_N" }));
                }
                let mut forces = Table::new(format!("{}forces", prefix), labels);
                forces.in_degrees = Some(false);
                for (k, &t) in ph.time.iter().enumerate() {
                    let mut row = Vec::new();
                    for el in &ph.elements {
                        row.extend(el.force[k]);
                        if el.weld {
                            row.extend(el.moment[k]);
                        }
                        if let Some(fr) = &el.friction {
                            row.push(fr[k].0);
                            row.push(fr[k].1);
                        }
                    }
                    row.extend(ph.holds.iter().map(|h| h.torque[k]));
                    forces.push_row(t, &row);
                }
                files.push((format!("{prefix}forces.sto"), ResultFile::Table(forces)));
            }
        }
        files.push(("frames.svg".into(), ResultFile::Text(self.pictures.clone())));
        files.push(("summary.txt".into(), ResultFile::Text(self.summary())));
        files
    }

    /// Why the solve did not reach an optimum, in words (`None` when it did).
    pub fn failure(&self) -> Option<String> {
        if self.status.is_optimal() {
            return None;
        }
        let mut why = self.status.describe();
        if self.violation > 1e-6 {
            why.push_str(&format!("; at the last iterate the most violated constraint is {} (by {:.3e})", self.worst_constraint, self.violation));
            if self.status != Status::Infeasible {
                why.push_str(", so the problem may be infeasible");
            }
        }
        Some(why)
    }

    /// The summary in words and numbers.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "status: {}", self.status.describe());
        let _ = writeln!(s, "iterations: {}", self.iterations);
        if self.levels.len() > 1 {
            let chain: Vec<String> = self.levels.iter().map(usize::to_string).collect();
            let _ = writeln!(s, "mesh refinement: {} intervals", chain.join(" → "));
        }
        let _ = writeln!(s, "solve time: {:.3} s", self.seconds);
        let _ = writeln!(s, "unknowns: {}, constraints: {}", self.size.0, self.size.1);
        let _ = writeln!(s, "objective: {:.10e}", self.objective);
        let _ = writeln!(s, "largest constraint violation: {:.3e}{}", self.violation, if self.worst_constraint.is_empty() || self.violation == 0.0 { String::new() } else { format!(" ({})", self.worst_constraint) });
        let total: f64 = self.phases.iter().map(|p| p.duration).sum();
        let _ = writeln!(s, "final time: {total:.6} s");
        for ph in &self.phases {
            let _ = writeln!(s, "phase {}: {:.6} s, {} intervals", ph.name, ph.duration, ph.q.len() - 1);
            for (name, j) in &ph.impulses {
                let _ = writeln!(s, "  impulse on {name} at the start: {j:.6}");
            }
            for el in &ph.elements {
                let l = el.location;
                let _ = write!(s, "  {} held at ({:.4}, {:.4}, {:.4}) m", el.name, l[0], l[1], l[2]);
                if let (Some(fr), Some(mu)) = (&el.friction, el.mu) {
                    let worst = fr.iter().map(|r| r.1).filter(|r| r.is_finite()).fold(0.0, f64::max);
                    let min_n = fr.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
                    let _ = write!(s, "; normal force ≥ {min_n:.4} N; friction ratio ≤ {worst:.4} (μ = {mu})");
                }
                if let Some(j) = &el.impulse {
                    let linear = j.iter().take(3).map(|x| x * x).sum::<f64>().sqrt();
                    let _ = write!(s, "; impact impulse {linear:.4} N·s");
                }
                let _ = writeln!(s);
            }
            for h in &ph.holds {
                let peak = h.torque.iter().fold(0.0f64, |a, t| a.max(t.abs()));
                let _ = writeln!(s, "  {} held at {:.6}; largest holding torque or force {peak:.4}", h.name, h.value);
            }
            let e = &ph.energy;
            if ph.impulses.is_empty() {
                let _ = writeln!(s, "  energy: kinetic {:.4} → {:.4} J, potential {:+.4} J, work of the drives {:+.4} J; balance error {:.3e} J ({:.3} % of the energy exchanged)", e.kinetic[0], e.kinetic[1], e.potential[1] - e.potential[0], e.work, e.error(), 100.0 * e.relative_error());
            } else {
                let _ = writeln!(s, "  energy: the impact takes {:.4} J; kinetic {:.4} → {:.4} J, potential {:+.4} J, work of the drives {:+.4} J; balance error {:.3e} J ({:.3} % of the energy exchanged)", e.impact, e.kinetic[0], e.kinetic[1], e.potential[1] - e.potential[0], e.work, e.error(), 100.0 * e.relative_error());
            }
            match &ph.resimulation {
                Ok(d) => {
                    let _ = write!(s, "  re-simulation by the variational integrator: largest deviation {d:.3e}");
                    if ph.resimulation_rescued > 0 {
                        let _ = write!(s, " ({} of {} steps started Newton from the optimum's next node: the extrapolated start missed)", ph.resimulation_rescued, ph.q.len() - 1);
                    }
                    let _ = writeln!(s);
                }
                Err(e) => {
                    let _ = writeln!(s, "  re-simulation by the variational integrator: stopped: {e}");
                }
            }
        }
        s
    }
}
