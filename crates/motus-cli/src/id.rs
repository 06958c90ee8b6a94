//! `motus id SETUP.xml`: OpenSim's inverse dynamics from its own setup file.

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use motus_analysis::{CoordinateTrajectories, ExternalLoadTrajectory, InverseDynamics, SampledVector};
use motus_core::{CoordinateKind, Model};
use motus_io::setup::{read_external_loads, read_id_setup};
use motus_io::table::{read_table, write_table, Table};
use motus_muscle::Musculoskeletal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `motus id`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus id subject01_Setup_InverseDynamics.xml            # as OpenSim would run it\n  motus id setup.xml --coordinates ik.mot --output id.sto\n\n\
METHOD (as OpenSim's InverseDynamicsTool):\n  coordinates padded by half their length, resampled at the smallest step if uneven, low-pass\n  filtered (3rd-order Butterworth, forward and backward) when lowpass_cutoff_frequency_for_coordinates\n  is positive, fitted with natural quintic splines whose derivatives give speeds and accelerations;\n  external forces interpolated by natural cubic splines; residual forces by recursive Newton-Euler.\n\n\
OUTPUT:\n  generalized forces (.sto): COORDINATE_moment (N·m) or COORDINATE_force (N), in OpenSim 4's\n  multibody-tree order")]
pub struct IdArgs {
    /// An OpenSim InverseDynamicsTool setup file; its relative paths are resolved from its folder.
    setup: PathBuf,
    /// Use this model instead of the setup's model_file.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Use this coordinates file (.mot/.sto) instead of the setup's coordinates_file.
    #[arg(long)]
    coordinates: Option<PathBuf>,
    /// Write the generalized forces here instead of results_directory/output_gen_force_file.
    #[arg(long, short)]
    output: Option<PathBuf>,
}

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

/// Generalized forces over `frames` of the trajectories: a table in the model's tree order
/// ([`tree_order`]), labelled as OpenSim labels them.
pub fn generalized_forces(system: &Musculoskeletal, traj: &CoordinateTrajectories, loads: &[ExternalLoadTrajectory], frames: &[f64], bar: &ProgressBar) -> Table {
    let m = &system.model;
    let order = tree_order(system);
    let labels = order
        .iter()
        .map(|&v| {
            let rotational = m.coordinates().find(|c| c.name == m.v_names[v]).is_none_or(|c| c.kind == CoordinateKind::Rotational);
            format!("{}_{}", m.v_names[v], if rotational { "moment" } else { "force" })
        })
        .collect();
    let mut out = Table::new("Inverse Dynamics Generalized Forces", labels);
    out.in_degrees = Some(false);
    let mut id = InverseDynamics::new(m);
    let (mut q, mut v, mut a) = (m.default_q(), vec![0.0; m.nv], vec![0.0; m.nv]);
    let mut applied = Vec::with_capacity(loads.len());
    let mut row = vec![0.0; order.len()];
    for &t in frames {
        traj.state(t, &mut q, &mut v, &mut a);
        applied.clear();
        applied.extend(loads.iter().map(|l| l.at(t)));
        let tau = id.solve(m, &q, &v, &a, &applied);
        for (k, &vi) in order.iter().enumerate() {
            row[k] = tau[vi];
        }
        out.push_row(t, &row);
        bar.inc(1);
    }
    out
}

/// Runs `motus id`.
pub fn run(args: IdArgs) -> Result<()> {
    let start = Instant::now();
    let setup = read_id_setup(&args.setup)?;
    let model_path = args.model.clone().or(setup.model_file.clone()).ok_or_else(|| anyhow!("{}: no model_file; give --model", args.setup.display()))?;
    let system = motus_io::load_system(&model_path.to_string_lossy()).with_context(|| format!("loading the model {}", model_path.display()))?.system;
    let m = &system.model;
    let coordinates_path = args.coordinates.clone().unwrap_or(setup.coordinates_file.clone());
    let motion = read_table(&coordinates_path)?;
    let columns = coordinate_columns(m, &motion, &coordinates_path)?;
    let traj = CoordinateTrajectories::new(m, &motion.time, &columns, setup.lowpass_cutoff_hz).map_err(|e| anyhow!("{}: {e}", coordinates_path.display()))?;
    let loads = match &setup.external_loads_file {
        Some(p) => external_loads(m, p)?,
        None => vec![],
    };
    let frames: Vec<f64> = traj.times()[frames_in_range(traj.times(), setup.time_range)].to_vec();
    let bar = ProgressBar::new(frames.len() as u64);
    bar.set_style(ProgressStyle::with_template("ID {bar:40} {pos}/{len} frames {elapsed}").unwrap_or_else(|_| ProgressStyle::default_bar()));
    let forces = generalized_forces(&system, &traj, &loads, &frames, &bar);
    bar.finish_and_clear();
    let out = args.output.clone().unwrap_or(setup.output_gen_force_file.clone());
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    write_table(&forces, &out)?;
    let filter = setup.lowpass_cutoff_hz.map_or_else(|| "unfiltered".to_string(), |f| format!("low-pass {f} Hz"));
    println!(
        "ID of {} on {} ({filter}, {} external loads): {} frames, {:.3}-{:.3} s, in {:.3} s",
        m.name,
        coordinates_path.display(),
        loads.len(),
        frames.len(),
        frames.first().copied().unwrap_or(0.0),
        frames.last().copied().unwrap_or(0.0),
        start.elapsed().as_secs_f64()
    );
    if !traj.missing().is_empty() {
        println!("coordinates not in the motion, held at their defaults: {}", traj.missing().join(", "));
    }
    println!("wrote {}", out.display());
    Ok(())
}
