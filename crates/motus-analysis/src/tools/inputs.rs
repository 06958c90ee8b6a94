//! The inputs OpenSim's tools read, resolved on a model: coordinates from a motion file,
//! external loads from an ExternalLoads file, force-set actuators, the frames a tool
//! visits, and everything an AnalyzeTool setup names.

use crate::{ActuatorKind, CoordinateTrajectories, ExternalLoadTrajectory, IdealActuator, SampledVector};
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{CoordinateKind, Model};
use motus_io::setup::{read_analyze_setup, read_external_loads, read_force_set, ActuatorSpec, AnalyzeSetup};
use motus_io::table::{read_table, Table};
use motus_muscle::Musculoskeletal;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// The model coordinates found in a motion table, in rad or m: OpenSim 3 column names
/// (`knee_angle_r`) or OpenSim 4 paths (`/jointset/knee_r/knee_angle_r/value`).
pub fn coordinate_columns(model: &Model, motion: &Table, path: &Path) -> Result<Vec<(String, Vec<f64>)>> {
    let degrees = motion.in_degrees.unwrap_or(false);
    let mut out = vec![];
    for (c, label) in motion.labels.iter().enumerate() {
        let name = label.strip_suffix("/value").and_then(|l| l.rsplit('/').next()).unwrap_or(label);
        let Some(coord) = model.coordinates().find(|k| k.name == name) else { continue };
        let mut v = motion.column_values(c);
        if degrees && coord.kind == CoordinateKind::Rotational {
            v.iter_mut().for_each(|x| *x = x.to_radians());
        }
        if let Some(r) = v.iter().position(|x| !x.is_finite()) {
            bail!("{}: row {} (t = {} s), column '{label}': not a number", path.display(), r + 1, motion.time[r]);
        }
        let largest = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if !degrees && coord.kind == CoordinateKind::Rotational && largest > 4.0 * std::f64::consts::PI {
            bail!(
                "{}: column '{label}' reaches {largest:.1} rad, but the header says the angles are in radians (inDegrees=no or missing); if they are degrees, write inDegrees=yes",
                path.display()
            );
        }
        out.push((name.to_string(), v));
    }
    if out.is_empty() {
        bail!("{}: no column names a coordinate of model '{}'", path.display(), model.name);
    }
    Ok(out)
}

/// The forces of an OpenSim `ExternalLoads` file as trajectories on `model`'s bodies.
pub fn external_loads(model: &Model, path: &Path) -> Result<Vec<ExternalLoadTrajectory>> {
    let spec = read_external_loads(path)?;
    let data = read_table(&spec.datafile).with_context(|| format!("reading the data file of {}", path.display()))?;
    let body = |name: &str, what: &str, force: &str| -> Result<Option<usize>> {
        if name == "ground" {
            return Ok(None);
        }
        model.body_id(name).map(Some).ok_or_else(|| anyhow!("{}: ExternalForce '{force}': {what} '{name}' is not a body of model '{}'", path.display(), model.name))
    };
    let columns = |prefix: &str, force: &str| -> Result<SampledVector> {
        let find = |axis: &str| data.column(&format!("{prefix}{axis}"));
        let idx = match (find("x"), find("y"), find("z")) {
            (Some(x), Some(y), Some(z)) => [x, y, z],
            _ => {
                let starts: Vec<usize> = (0..data.ncols()).filter(|&c| data.labels[c].starts_with(prefix)).collect();
                let [x, y, z] = starts.as_slice() else {
                    bail!("{}: ExternalForce '{force}': expected 3 columns '{prefix}x/y/z', found {}", spec.datafile.display(), starts.len());
                };
                [*x, *y, *z]
            }
        };
        let xyz = idx.map(|c| data.column_values(c));
        for (axis, v) in xyz.iter().enumerate() {
            if let Some(r) = v.iter().position(|x| !x.is_finite()) {
                bail!("{}: row {}, column '{}': not a number", spec.datafile.display(), r + 1, data.labels[idx[axis]]);
            }
        }
        SampledVector::new(&data.time, xyz).map_err(|e| anyhow!("{}: ExternalForce '{force}': {e}", spec.datafile.display()))
    };
    spec.forces
        .iter()
        .map(|f| {
            let applied = body(&f.applied_to_body, "applied_to_body", &f.name)?
                .ok_or_else(|| anyhow!("{}: ExternalForce '{}' is applied to ground", path.display(), f.name))?;
            Ok(ExternalLoadTrajectory {
                name: f.name.clone(),
                body: applied,
                force_frame: body(&f.force_expressed_in_body, "force_expressed_in_body", &f.name)?,
                point_frame: body(&f.point_expressed_in_body, "point_expressed_in_body", &f.name)?,
                force: columns(&f.force_identifier, &f.name)?,
                point: f.point_identifier.as_deref().map(|p| columns(p, &f.name)).transpose()?,
                torque: f.torque_identifier.as_deref().map(|p| columns(p, &f.name)).transpose()?,
            })
        })
        .collect()
}

/// Rows of `grid` that OpenSim's tool visits for `range`: from the last time at or before the
/// start to the last time at or before the end (`Storage::findIndex`).
pub fn frames_in_range(grid: &[f64], range: [f64; 2]) -> std::ops::RangeInclusive<usize> {
    let start = range[0].max(grid[0]);
    let end = range[1].min(grid[grid.len() - 1]);
    let find = |t: f64| grid.partition_point(|&g| g <= t).saturating_sub(1);
    find(start)..=find(end)
}

/// The coordinates in multibody-tree order, as OpenSim 4 writes generalized forces: bodies
/// breadth-first from ground, children in model order, each body's coordinates in file order.
pub fn tree_order(system: &Musculoskeletal) -> Vec<usize> {
    let m = &system.model;
    let mut rank = vec![usize::MAX; m.nbodies()];
    let mut queue: std::collections::VecDeque<usize> = (0..m.nbodies()).filter(|&b| m.bodies[b].parent.is_none()).collect();
    let mut next = 0;
    while let Some(b) = queue.pop_front() {
        rank[b] = next;
        next += 1;
        queue.extend(m.children[b].iter().copied());
    }
    let mut order = system.coordinate_order.clone();
    order.sort_by_key(|&v| rank[m.dof_body[v]]);
    order
}

/// An AnalyzeTool run's inputs, loaded and resolved.
pub struct Prepared {
    /// The setup.
    pub setup: AnalyzeSetup,
    /// Model with its muscles (none if the force set replaced them).
    pub system: Musculoskeletal,
    /// The model's coordinate actuators and the force set files' actuators.
    pub actuators: Vec<IdealActuator>,
    /// Coordinates as splines.
    pub trajectories: CoordinateTrajectories,
    /// External loads.
    pub loads: Vec<ExternalLoadTrajectory>,
    /// The coordinates file used.
    pub coordinates_path: PathBuf,
    /// Force set entries that are not supported actuators.
    pub unsupported: Vec<String>,
}

fn unit(v: [f64; 3], what: &str, path: &Path) -> Result<Vector3<f64>> {
    let v = Vector3::from(v);
    if !v.iter().all(|x| x.is_finite()) || v.norm() == 0.0 {
        bail!("{}: {what} must be a nonzero vector", path.display());
    }
    Ok(v.normalize())
}

/// Resolves force-set actuators on `system`'s model.
pub fn ideal_actuators(system: &Musculoskeletal, specs: &[ActuatorSpec], path: &Path) -> Result<Vec<IdealActuator>> {
    let m = &system.model;
    let body = |name: &str, who: &str| m.body_id(name).ok_or_else(|| anyhow!("{}: actuator '{who}': '{name}' is not a body of model '{}'", path.display(), m.name));
    specs
        .iter()
        .map(|s| {
            Ok(match s {
                ActuatorSpec::Coordinate { name, coordinate, optimal_force, control_range } => IdealActuator {
                    name: name.clone(),
                    kind: ActuatorKind::Coordinate(
                        m.v_index(coordinate).ok_or_else(|| anyhow!("{}: actuator '{name}': '{coordinate}' is not a coordinate of the model", path.display()))?,
                    ),
                    optimal_force: *optimal_force,
                    control_range: *control_range,
                },
                ActuatorSpec::Point { name, body: b, point, point_is_global, direction, force_is_global, optimal_force, control_range } => IdealActuator {
                    name: name.clone(),
                    kind: ActuatorKind::Point {
                        body: body(b, name)?,
                        point: Vector3::from(*point),
                        point_in_ground: *point_is_global,
                        direction: unit(*direction, &format!("actuator '{name}': direction"), path)?,
                        force_in_ground: *force_is_global,
                    },
                    optimal_force: *optimal_force,
                    control_range: *control_range,
                },
                ActuatorSpec::Torque { name, body_a, body_b, axis, torque_is_global, optimal_force, control_range } => IdealActuator {
                    name: name.clone(),
                    kind: ActuatorKind::Torque {
                        body_a: body(body_a, name)?,
                        body_b: if body_b == "ground" { None } else { Some(body(body_b, name)?) },
                        axis: unit(*axis, &format!("actuator '{name}': axis"), path)?,
                        in_ground: *torque_is_global,
                    },
                    optimal_force: *optimal_force,
                    control_range: *control_range,
                },
            })
        })
        .collect()
}

/// The model's coordinate actuators and those of the force set `files` (its muscles and
/// actuators dropped first when the files `replace` the model's forces), with the force set
/// entries that are not supported actuators.
pub fn force_set_actuators(system: &mut Musculoskeletal, replace: bool, files: &[PathBuf]) -> Result<(Vec<IdealActuator>, Vec<String>)> {
    let mut actuators: Vec<IdealActuator> = system
        .actuators
        .iter()
        .map(|a| IdealActuator { name: a.name.clone(), kind: ActuatorKind::Coordinate(a.coordinate), optimal_force: a.optimal_force, control_range: a.control_range })
        .collect();
    if replace {
        system.muscles.clear();
        actuators.clear();
    }
    let mut unsupported = vec![];
    for f in files {
        let (specs, skipped) = read_force_set(f)?;
        actuators.extend(ideal_actuators(system, &specs, f)?);
        unsupported.extend(skipped.into_iter().map(|s| format!("{}: {s}", f.display())));
    }
    Ok((actuators, unsupported))
}

/// Loads everything an AnalyzeTool setup names.
pub fn prepare(setup_path: &Path, model: Option<&Path>, coordinates: Option<&Path>) -> Result<Prepared> {
    let setup = read_analyze_setup(setup_path)?;
    let model_path = model.map(Path::to_path_buf).or(setup.model_file.clone()).ok_or_else(|| anyhow!("{}: no model_file; give --model", setup_path.display()))?;
    let mut system = motus_io::load_system(&model_path.to_string_lossy()).with_context(|| format!("loading the model {}", model_path.display()))?.system;
    let (actuators, unsupported) = force_set_actuators(&mut system, setup.replace_force_set, &setup.force_set_files)?;
    let coordinates_path = coordinates.map(Path::to_path_buf).unwrap_or(setup.coordinates_file.clone());
    let motion = read_table(&coordinates_path)?;
    let columns = coordinate_columns(&system.model, &motion, &coordinates_path)?;
    let mut trajectories =
        CoordinateTrajectories::new(&system.model, &motion.time, &columns, setup.lowpass_cutoff_hz).map_err(|e| anyhow!("{}: {e}", coordinates_path.display()))?;
    trajectories.respline_speeds().map_err(|e| anyhow!("{}: {e}", coordinates_path.display()))?;
    let loads = match &setup.external_loads_file {
        Some(p) => external_loads(&system.model, p)?,
        None => vec![],
    };
    Ok(Prepared { setup, system, actuators, trajectories, loads, coordinates_path, unsupported })
}

/// The frames an analysis records, as OpenSim's `Analysis::step` does: the tool's window
/// intersected with the analysis's, its first and last frames, and between them the frames
/// whose index on the whole (padded) grid is a multiple of `step_interval`.
pub fn analysis_frames(p: &Prepared, window: [f64; 2], step_interval: usize) -> Vec<f64> {
    let range = [p.setup.time_range[0].max(window[0]), p.setup.time_range[1].min(window[1])];
    let grid = p.trajectories.times();
    let frames = frames_in_range(grid, range);
    let (first, last) = (*frames.start(), *frames.end());
    let step = step_interval.max(1);
    frames.filter(|&i| i == first || i == last || i % step == 0).map(|i| grid[i]).collect()
}

