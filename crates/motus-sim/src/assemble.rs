//! From an experiment spec to the objects that run it: initial state, references,
//! controllers, constraints and external forces, each checked against the model with an
//! error that names the entry at fault.

use crate::spec::{ConstraintSpec, ControllerSpec, ForceSpec, Gains, ReferenceSpec};
use anyhow::{anyhow, bail, Result};
use motus_control::{ComputedTorque, Constraint, ConstraintSet, ContactPoint, Controller, Criterion, ExternalForce, KinematicTask, Lqr, Nmpc, Pid, Reference, TorqueProgram};
use motus_core::{CoordinateKind, Model};
use motus_io::table::read_table;
use nalgebra::{DMatrix, DVector, Vector3};
use std::collections::BTreeMap;
use std::path::Path;

/// No actuation: the model moves under gravity, constraints and external forces only.
struct Passive;

impl Controller for Passive {
    fn torques(&mut self, _: &Model, _: f64, _: &[f64], _: &[f64], tau: &mut [f64]) {
        tau.fill(0.0);
    }
}

fn no_gain() -> Gains {
    Gains::All(0.0)
}

/// A per-coordinate vector from coordinate names (degrees for rotations), starting from `base`.
pub(crate) fn by_name(m: &Model, values: &BTreeMap<String, f64>, base: &[f64], what: &str) -> Result<Vec<f64>> {
    if m.nq != m.nv {
        bail!("model '{}' has quaternion joints; experiments need one configuration entry per coordinate", m.name);
    }
    let mut out = base.to_vec();
    for (name, x) in values {
        let c = m.coordinates().find(|c| &c.name == name).ok_or_else(|| anyhow!("{what}: '{name}' is not a coordinate of '{}'", m.name))?;
        let k = m.q_index(name).unwrap_or(0);
        out[k] = if c.kind == CoordinateKind::Rotational { x.to_radians() } else { *x };
    }
    Ok(out)
}

fn gains(m: &Model, g: &Gains, what: &str) -> Result<Vec<f64>> {
    match g {
        Gains::All(x) => Ok(vec![*x; m.nv]),
        Gains::Each(map) => {
            let mut out = vec![0.0; m.nv];
            for (name, x) in map {
                out[m.v_index(name).ok_or_else(|| anyhow!("{what}: '{name}' is not a coordinate"))?] = *x;
            }
            Ok(out)
        }
    }
}

pub(crate) fn reference(m: &Model, spec: &ReferenceSpec, q0: &[f64], dir: &Path) -> Result<Reference> {
    match spec {
        ReferenceSpec::Target { to, start, duration } => {
            let to = by_name(m, to, q0, "reference.to")?;
            Ok(match (start, duration) {
                (Some(start), Some(duration)) if *duration > 0.0 => Reference::MinimumJerk { from: q0.to_vec(), to, start: *start, duration: *duration },
                (None, None) => Reference::Constant(to),
                _ => bail!("reference: give both start and a positive duration, or neither"),
            })
        }
        ReferenceSpec::File { file, time_scale, amplitude } => {
            let path = dir.join(file);
            let t = read_table(&path)?;
            let degrees = t.in_degrees.unwrap_or(true);
            let mut values = vec![q0.to_vec(); t.nrows()];
            for (v, name) in m.v_names.iter().enumerate() {
                let Some(c) = t.column(name) else { continue };
                let rotational = m.coordinates().find(|k| &k.name == name).is_none_or(|k| k.kind == CoordinateKind::Rotational);
                for (r, row) in values.iter_mut().enumerate() {
                    let x = t.row(r)[c];
                    row[m.q_index(&m.v_names[v]).unwrap_or(v)] = if rotational && degrees { x.to_radians() } else { x };
                }
            }
            if t.nrows() < 2 || *time_scale <= 0.0 {
                bail!("{}: an angle program needs two rows or more and a positive time_scale", path.display());
            }
            Ok(Reference::Sampled { times: t.time.clone(), values, time_scale: *time_scale, amplitude: *amplitude })
        }
    }
}

/// The experiment's controller; an NMPC also predicts with the experiment's external forces.
pub(crate) fn controller(m: &Model, spec: &ControllerSpec, q0: &[f64], dir: &Path, control_rate: f64, loads: &[ExternalForce], constraints: &ConstraintSet) -> Result<Box<dyn Controller>> {
    Ok(match spec {
        ControllerSpec::ComputedTorque { omega, reference: r } => Box::new(ComputedTorque::critically_damped(m, *omega, reference(m, r, q0, dir)?)),
        ControllerSpec::Pid { kp, kd, ki, omega, reference: r, stable } => {
            let r = reference(m, r, q0, dir)?;
            let pid = match (kp, kd, omega) {
                (None, None, Some(w)) if *w > 0.0 && ki.is_none() => Pid::scaled_by_inertia(m, q0, *w, r),
                (Some(kp), Some(kd), None) => Pid::new(gains(m, kp, "kp")?, gains(m, kd, "kd")?, gains(m, ki.as_ref().unwrap_or(&no_gain()), "ki")?, r),
                _ => bail!("controller: a PID takes either kp and kd (and optionally ki), or omega > 0 alone (gains scaled by each joint's inertia)"),
            };
            match stable {
                true => Box::new(pid.stable(m, constraints.constraints.clone(), constraints.enforcement, 1.0 / control_rate)),
                false => Box::new(pid),
            }
        }
        ControllerSpec::Lqr { postures, q_weight, v_weight, r_weight } => {
            let postures: Vec<Vec<f64>> = postures.iter().map(|p| by_name(m, p, &m.default_q(), "postures")).collect::<Result<_>>()?;
            let q = DMatrix::from_diagonal(&DVector::from_iterator(2 * m.nv, (0..2 * m.nv).map(|k| if k < m.nv { *q_weight } else { *v_weight })));
            let r = DMatrix::identity(m.nv, m.nv) * *r_weight;
            Box::new(Lqr::scheduled(m, &postures, &q, &r, 1.0 / control_rate)?)
        }
        ControllerSpec::TorqueProgram { file, time_scale, amplitude } => {
            let path = dir.join(file);
            let t = read_table(&path)?;
            let cols: Vec<usize> = m
                .v_names
                .iter()
                .map(|n| t.column(n).or_else(|| t.column(&format!("{n}_moment"))).ok_or_else(|| anyhow!("{}: no torque column for '{n}'", path.display())))
                .collect::<Result<_>>()?;
            let torques = (0..t.nrows()).map(|r| cols.iter().map(|&c| t.row(r)[c]).collect()).collect();
            if t.nrows() == 0 || *time_scale <= 0.0 {
                bail!("{}: a torque program needs rows and a positive time_scale", path.display());
            }
            Box::new(TorqueProgram { times: t.time.clone(), torques, time_scale: *time_scale, amplitude: *amplitude })
        }
        ControllerSpec::KinematicTask { marker, goal, start, duration, criterion, omega } => {
            let k = m.markers.iter().position(|x| &x.name == marker).ok_or_else(|| anyhow!("kinematic_task: no marker '{marker}' on '{}'", m.name))?;
            let criterion = match criterion.as_deref() {
                None | Some("none") => Criterion::None,
                Some("joint_limit_comfort") => Criterion::JointLimitComfort,
                Some("minimum_torque_change") => Criterion::MinimumTorqueChange,
                Some(other) => bail!("kinematic_task: criterion '{other}' must be none, joint_limit_comfort or minimum_torque_change"),
            };
            let mut task = KinematicTask::new(m, k, Vector3::from(*goal), [*start, *duration], criterion);
            if let Some(w) = omega {
                task.omega = *w;
            }
            Box::new(task)
        }
        ControllerSpec::Contact { body, point, goal, omega } => {
            let b = m.body_id(body).ok_or_else(|| anyhow!("contact: no body '{body}' in '{}'", m.name))?;
            Box::new(ContactPoint::new(m, b, Vector3::from(*point), Vector3::from(*goal), *omega))
        }
        ControllerSpec::Nmpc { reference: r, horizon, step, torque_bounds } => {
            if *step <= 0.0 || *horizon == 0 || *horizon > 200 {
                bail!("nmpc: step must be positive and horizon between 1 and 200");
            }
            let bounds = gains(m, torque_bounds, "torque_bounds")?.iter().map(|b| [-b.abs(), b.abs()]).collect();
            let mut nmpc = Nmpc::new(m, reference(m, r, q0, dir)?, *horizon, *step, bounds);
            nmpc.known_forces = loads.to_vec();
            Box::new(nmpc)
        }
        ControllerSpec::None => Box::new(Passive),
    })
}

pub(crate) fn constraints(m: &Model, specs: &[ConstraintSpec], q0: &[f64]) -> Result<Vec<Constraint>> {
    let mut data = motus_core::Data::new(m);
    motus_core::forward_kinematics_position(m, &mut data, q0);
    let body = |name: &str| m.body_id(name).ok_or_else(|| anyhow!("constraint: no body '{name}' in '{}'", m.name));
    let at_start = |b: usize, p: &[f64; 3]| data.world_from_body[b].transform_point(&Vector3::from(*p));
    specs
        .iter()
        .map(|s| {
            Ok(match s {
                ConstraintSpec::PointOnPlane { body: b, point, normal, offset } => {
                    let b = body(b)?;
                    let n = Vector3::from(*normal);
                    if n.norm() == 0.0 {
                        bail!("point_on_plane: the normal is zero");
                    }
                    let n = n.normalize();
                    Constraint::PointOnPlane { body: b, point: Vector3::from(*point), normal: n, offset: offset.unwrap_or_else(|| n.dot(&at_start(b, point))) }
                }
                ConstraintSpec::PointToPoint { body: b, point, other_body, other_point } => {
                    let b = body(b)?;
                    let other = other_body.as_deref().map(body).transpose()?;
                    let target = match (other, other_point) {
                        (_, Some(p)) => Vector3::from(*p),
                        (None, None) => at_start(b, point),
                        (Some(_), None) => bail!("point_to_point: give other_point on other_body"),
                    };
                    Constraint::PointToPoint { a: (b, Vector3::from(*point)), b: (other, target) }
                }
                ConstraintSpec::PointOnEllipsoid { body: b, point, center, radii, rotation_deg } => {
                    let b = body(b)?;
                    let axes = nalgebra::Rotation3::from_euler_angles(rotation_deg[0].to_radians(), rotation_deg[1].to_radians(), rotation_deg[2].to_radians()).into_inner();
                    let radii = Vector3::from(*radii);
                    if radii.iter().any(|r| *r <= 0.0) {
                        bail!("point_on_ellipsoid: radii must be positive");
                    }
                    let center = match center {
                        Some(c) => Vector3::from(*c),
                        None => at_start(b, point) - axes.column(0) * radii.x,
                    };
                    Constraint::PointOnEllipsoid { body: b, point: Vector3::from(*point), center, axes, radii }
                }
                ConstraintSpec::Coupler { dependent, independent, ratio, offset } => {
                    let idx = |n: &str| m.v_index(n).ok_or_else(|| anyhow!("coupler: '{n}' is not a coordinate"));
                    Constraint::Coupler { dependent: idx(dependent)?, independent: idx(independent)?, ratio: *ratio, offset: offset.to_radians() }
                }
            })
        })
        .collect()
}

pub(crate) fn forces(m: &Model, specs: &[ForceSpec], dir: &Path) -> Result<Vec<ExternalForce>> {
    specs
        .iter()
        .map(|s| {
            let body = m.body_id(&s.body).ok_or_else(|| anyhow!("external force: no body '{}' in '{}'", s.body, m.name))?;
            let (times, forces) = match (&s.force, &s.file) {
                (Some(f), None) => (vec![0.0], vec![Vector3::from(*f)]),
                (None, Some(file)) => {
                    let path = dir.join(file);
                    let t = read_table(&path)?;
                    let cols: Vec<usize> = s.columns.iter().map(|c| t.column(c).ok_or_else(|| anyhow!("{}: no column '{c}'", path.display()))).collect::<Result<_>>()?;
                    if t.nrows() == 0 {
                        bail!("{}: no rows", path.display());
                    }
                    (t.time.clone(), (0..t.nrows()).map(|r| Vector3::new(t.row(r)[cols[0]], t.row(r)[cols[1]], t.row(r)[cols[2]])).collect())
                }
                _ => bail!("external force on '{}': give either force = [fx, fy, fz] or file = \"...\"", s.body),
            };
            Ok(ExternalForce { body, point: Vector3::from(s.point), times, forces, pushrim_axle: s.pushrim_axle.map(Vector3::from) })
        })
        .collect()
}

