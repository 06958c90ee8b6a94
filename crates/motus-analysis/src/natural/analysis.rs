//! The COMPAMM paper's analysis of a measured motion: the driving values (joint angles, base position
//! and Bryant angles) are measured on the trajectories, fitted by natural cubic splines, and
//! drive the kinematic simulation (positions, velocities, accelerations) and the inverse
//! dynamics at every frame.

use super::dynamics::{add_external_loads, dynamic_residual, element_states, joint_loads, ElementState, ExternalLoad, JointLoad};
use super::mechanism::{BodySpec, Channel, ElementSpec, JointSpec, Mechanism, MechanismSpec};
use super::gaps::{self, GapFrame};
use super::solve::{KinematicsError, Workspace};
use motus_core::function::NaturalCubicSpline;
use nalgebra::Vector3;

/// Why the analysis stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// A driving channel is measured at too few frames.
    #[error("driving value '{0}' is measured at {1} frames; at least 4 are needed")]
    TooFewFrames(String, usize),
    /// The trajectories do not match the times.
    #[error("{0}")]
    Frames(String),
    /// A frame failed.
    #[error("frame {frame} (t = {time} s): {source}")]
    Frame {
        /// Frame number (1-based).
        frame: usize,
        /// Its time (s).
        time: f64,
        /// What failed.
        source: KinematicsError,
    },
    /// The caller cancelled the analysis.
    #[error("cancelled at t = {0} s")]
    Cancelled(f64),
}

/// Results per frame.
#[derive(Debug, Clone, Default)]
pub struct Analysis {
    /// Times (s).
    pub times: Vec<f64>,
    /// Driving values from the splines (rad, m), per frame.
    pub channels: Vec<Vec<f64>>,
    /// Positions, velocities and accelerations of the coordinates, per frame.
    pub q: Vec<Vec<f64>>,
    /// Velocities.
    pub qd: Vec<Vec<f64>>,
    /// Accelerations.
    pub qdd: Vec<Vec<f64>>,
    /// Joint torques at the angle channels (N·m), per frame.
    pub efforts: Vec<Vec<f64>>,
    /// External (ground) reaction on the base from its drivers: force (N) and moment about the
    /// origin (N·m), per frame.
    pub ground: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Element states per frame.
    pub elements: Vec<Vec<ElementState>>,
    /// Joint loads per frame.
    pub joints: Vec<Vec<JointLoad>>,
    /// Newton-Raphson iterations over all frames.
    pub iterations: usize,
    /// The measured frames with missing entities, and how each was solved.
    pub gaps: Vec<GapFrame>,
}

fn unwrap(values: &mut [f64]) {
    let mut last: Option<f64> = None;
    for v in values.iter_mut().filter(|v| v.is_finite()) {
        if let Some(l) = last {
            let two_pi: f64 = std::f64::consts::TAU;
            *v -= two_pi * ((*v - l) / two_pi).round();
        }
        last = Some(*v);
    }
}

/// Options of [`analyse`].
pub struct AnalysisOptions<'a> {
    /// Simulation step (s); the measured times when `None`.
    pub step: Option<f64>,
    /// Gravity (m/s²).
    pub gravity: Vector3<f64>,
    /// External loads at a time (s), e.g. force plates on the feet.
    pub loads: Option<&'a dyn Fn(f64) -> Vec<ExternalLoad>>,
}

/// Runs the kinematic simulation and the inverse dynamics of the measured frames of `spec`
/// (taken at `times`) at the measured times, or every `step` seconds over them (the driving
/// splines give values, rates and accelerations between frames), under gravity and the
/// external loads; `progress` is called after each simulated instant and returns whether to
/// go on. With external loads
/// the base drivers' reaction is the residual the loads leave unexplained.
pub fn analyse(mech: &Mechanism, spec: &MechanismSpec, times: &[f64], options: &AnalysisOptions, mut progress: impl FnMut(usize) -> bool) -> Result<Analysis, AnalysisError> {
    let (step, gravity) = (options.step, &options.gravity);
    let frames = times.len();
    if frames < 4 || spec.points.iter().chain(&spec.vectors).any(|(_, t)| t.len() != frames) {
        return Err(AnalysisError::Frames(format!("{frames} times; every trajectory needs one value per time, and at least 4")));
    }
    let measured: Vec<Vec<f64>> = (0..frames).map(|k| mech.measured_coordinates(spec, k)).collect();
    let nc = mech.channels.len();
    let mut values: Vec<Vec<f64>> = (0..nc).map(|_| Vec::with_capacity(frames)).collect();
    for q in &measured {
        for (v, x) in values.iter_mut().zip(mech.channel_values(q)) {
            v.push(x);
        }
    }
    for (k, v) in values.iter_mut().enumerate() {
        if matches!(mech.channels[k], Channel::Angle { .. } | Channel::BaseRotation(_)) {
            unwrap(v);
        }
    }
    let mut ws = Workspace::new(mech);
    let mut splines = channel_splines(mech, times, &values)?;
    let Some(start) = measured.iter().find(|q| q.iter().all(|x| x.is_finite())).cloned() else {
        return Err(AnalysisError::Frames("no frame has every point and vector of the model measured; the kinematic simulation starts from one".into()));
    };
    let gaps = gaps::Trial { mech, spec, times, measured: &measured }.fill(&mut ws, &mut values, &splines);
    if gaps.iter().any(|g| !g.solved.is_empty()) {
        splines = channel_splines(mech, times, &values)?;
    }
    let n = mech.ncoords();
    let simulated: Vec<f64> = match step.filter(|s| *s > 0.0 && s.is_finite()) {
        Some(h) => (0..).map(|k| times[0] + k as f64 * h).take_while(|t| *t <= times[frames - 1] + 1e-9 * h).collect(),
        None => times.to_vec(),
    };
    let mut out = Analysis { times: simulated.clone(), gaps, ..Default::default() };
    let mut q = start;
    let (mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n]);
    let mut residual = vec![0.0; n];
    let (mut c, mut cd, mut cdd) = (vec![0.0; nc], vec![0.0; nc], vec![0.0; nc]);
    for (k, &t) in simulated.iter().enumerate() {
        for (j, s) in splines.iter().enumerate() {
            (c[j], cd[j], cdd[j]) = s.eval(t);
        }
        if k > 0 {
            let dt = t - simulated[k - 1];
            for i in 0..n {
                q[i] += dt * qd[i] + 0.5 * dt * dt * qdd[i];
            }
        }
        let failed = |source| AnalysisError::Frame { frame: k + 1, time: t, source };
        out.iterations += ws.positions(mech, &mut q, &c).map_err(failed)?;
        ws.velocities(&cd, &mut qd);
        ws.accelerations(mech, &q, &qd, [&c, &cd, &cdd], &mut qdd);
        dynamic_residual(mech, &qdd, gravity, &mut residual);
        let external = options.loads.map(|f| f(t)).unwrap_or_default();
        add_external_loads(mech, &q, &external, &mut residual);
        ws.inverse_dynamics(&residual);
        out.efforts.push(ws.motor_efforts(mech));
        out.ground.push(ws.constraint_wrench(mech, &q, Workspace::base_drivers(mech)));
        let states = element_states(mech, &q, &qd, &qdd, gravity);
        out.joints.push(joint_loads(mech, &q, &states, gravity, &external));
        out.elements.push(states);
        out.channels.push(c.clone());
        out.q.push(q.clone());
        out.qd.push(qd.clone());
        out.qdd.push(qdd.clone());
        if !progress(k) {
            return Err(AnalysisError::Cancelled(t));
        }
    }
    Ok(out)
}

/// Natural cubic splines through each channel's known values.
fn channel_splines(mech: &Mechanism, times: &[f64], values: &[Vec<f64>]) -> Result<Vec<NaturalCubicSpline>, AnalysisError> {
    values
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let (x, y): (Vec<f64>, Vec<f64>) = times.iter().zip(v).filter(|(_, y)| y.is_finite()).map(|(t, y)| (*t, *y)).unzip();
            if x.len() < 4 {
                return Err(AnalysisError::TooFewFrames(channel_name(mech, k), x.len()));
            }
            NaturalCubicSpline::new(x, y).map_err(|_| AnalysisError::TooFewFrames(channel_name(mech, k), 0))
        })
        .collect()
}

/// The display name of channel `k`.
pub fn channel_name(mech: &Mechanism, k: usize) -> String {
    let base = &mech.elements[mech.base].name;
    match &mech.channels[k] {
        Channel::Angle { name, .. } => name.clone(),
        Channel::BasePosition(i) => format!("{base}.{}", ["x", "y", "z"][*i]),
        Channel::BaseRotation(i) => format!("{base}.rot{}", ["x", "y", "z"][*i]),
    }
}

/// The mechanism a model script declares, with its entities' trajectories over the frames:
/// `primary[k]` are frame `k`'s measured points and `evaluations[k]` the script's outputs.
/// Primary points are named by their script identifiers (`R.ASIS` is `R_ASIS`); points and
/// vectors on no element are left out. `None` when the script declares no floating base.
pub fn spec_from_script(primary: &[Vec<(String, Vector3<f64>)>], evaluations: &[crate::script::Evaluation]) -> Option<Result<MechanismSpec, String>> {
    let first = evaluations.first()?;
    let declared = &first.mechanism;
    let base = declared.base.clone()?;
    Some((|| {
        let mut points: Vec<(String, Vec<Vector3<f64>>)> = primary[0].iter().map(|(n, _)| (crate::script::identifier(n), vec![])).collect();
        points.extend(first.points.iter().map(|(n, _)| (n.clone(), vec![])));
        let mut vectors: Vec<(String, Vec<Vector3<f64>>)> = first.vectors.iter().map(|(n, _)| (n.clone(), vec![])).collect();
        let mut masses: Vec<(usize, Vec<&crate::script::BodyDeclaration>)> = vec![];
        for (k, (p, e)) in primary.iter().zip(evaluations).enumerate() {
            if e.points.len() != first.points.len() || e.vectors.len() != first.vectors.len() || e.mechanism.masses.len() != declared.masses.len() {
                return Err(format!("frame {} declares different points, vectors or bodies than frame 1", k + 1));
            }
            for (slot, x) in points.iter_mut().zip(p.iter().map(|(_, x)| *x).chain(e.points.iter().map(|(_, x)| *x))) {
                slot.1.push(x);
            }
            for (slot, (_, x)) in vectors.iter_mut().zip(&e.vectors) {
                slot.1.push(*x);
            }
            for (i, b) in e.mechanism.masses.iter().enumerate() {
                if k == 0 {
                    masses.push((i, vec![]));
                }
                masses[i].1.push(b);
            }
        }
        let elements = declared
            .bodies
            .iter()
            .map(|(name, pts, vecs)| {
                let body = masses.iter().find(|(i, _)| declared.masses[*i].element == *name).map(|(_, per_frame)| BodySpec {
                    mass: per_frame[0].mass,
                    com: per_frame.iter().map(|b| b.com).collect(),
                    axis_from: per_frame.iter().map(|b| b.axis_from).collect(),
                    axis_to: per_frame.iter().map(|b| b.axis_to).collect(),
                    k_long: per_frame[0].k_long,
                    k_transverse: per_frame[0].k_transverse,
                });
                let ident = |n: &String| points.iter().find(|(p, _)| p == n || *p == crate::script::identifier(n)).map(|(p, _)| p.clone()).unwrap_or_else(|| n.clone());
                let locals = declared.locals.iter().filter(|(e, _, _, _)| e == name).map(|(_, n, vector, x)| (if *vector { n.clone() } else { ident(n) }, *vector, *x)).collect();
                ElementSpec { name: name.clone(), points: pts.iter().map(ident).collect(), vectors: vecs.clone(), body, locals }
            })
            .collect();
        if let Some(b) = declared.masses.iter().find(|b| !declared.bodies.iter().any(|(n, _, _)| *n == b.element)) {
            return Err(format!("body('{}'): no element of that name", b.element));
        }
        let joints = declared
            .joints
            .iter()
            .map(|(name, parent, child, point, axes)| JointSpec { name: name.clone(), elements: (parent.clone(), child.clone()), point: crate::script::identifier(point), axes: axes.clone() })
            .map(|mut j| {
                if let Some((p, _)) = points.iter().find(|(p, _)| *p == j.point) {
                    j.point = p.clone();
                }
                j
            })
            .collect();
        let elements: Vec<ElementSpec> = elements;
        let points = points.into_iter().filter(|(n, _)| elements.iter().any(|e| e.points.contains(n))).collect();
        let vectors = vectors.into_iter().filter(|(n, _)| elements.iter().any(|e| e.vectors.contains(n))).collect();
        Ok(MechanismSpec { points, vectors, elements, joints, base })
    })())
}
