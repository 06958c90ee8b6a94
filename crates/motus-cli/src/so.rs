//! `motus so SETUP.xml`: OpenSim's static optimization from its AnalyzeTool setup file.

use crate::id::{coordinate_columns, external_loads, frames_in_range};
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use motus_analysis::{ActuatorKind, CoordinateTrajectories, ExternalLoadTrajectory, IdealActuator, InverseDynamics, StaticOptimization, StaticOptimizationOptions};
use motus_io::setup::{read_analyze_setup, read_force_set, ActuatorSpec, AnalyzeSetup};
use motus_io::table::{read_table, write_table, Table};
use motus_muscle::Musculoskeletal;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `motus so`.
#[derive(Args, Debug)]
#[command(after_long_help = "EXAMPLE:\n  motus so subject01_Setup_StaticOptimization.xml       # as OpenSim would run it\n\n\
METHOD (as OpenSim's StaticOptimization):\n  coordinates filtered and differentiated as in `motus id` (accelerations from a spline of\n  the speeds, as OpenSim's AnalyzeTool); at every frame minimize the sum of\n  muscle activations and actuator controls to the power activation_exponent such that muscles (activation x active\n  force at full activation, rigid tendon, force-length-velocity) and actuators (reserves,\n  residuals) produce the inverse-dynamics generalized forces; a quadratic program for the usual\n  activation_exponent 2, a power-cone program for others (3 after Crowninshield & Brand), by Clarabel. As in OpenSim, passive fiber forces are left out.\n\n\
OUTPUT (results_directory):\n  NAME_StaticOptimization_activation.sto   muscle activations and actuator controls\n  NAME_StaticOptimization_force.sto        muscle forces (N) and actuator forces (N or N·m)")]
pub struct SoArgs {
    #[command(flatten)]
    inputs: AnalyzeInputs,
    /// Reproduce OpenSim 4.6's Millard2012EquilibriumMuscle active force, whose pennation
    /// angle is evaluated at the normalized fiber length (cos φ ≈ 1, pennate muscles 5-10 %
    /// stronger); by default Motus uses the pennation of the actual fiber length.
    #[arg(long)]
    opensim_pennation: bool,
}

/// What `motus so` and `motus jr` take: an AnalyzeTool setup and overrides of its files.
#[derive(Args, Debug)]
pub struct AnalyzeInputs {
    /// An OpenSim AnalyzeTool setup file; its relative paths are resolved from its folder.
    pub setup: PathBuf,
    /// Use this model instead of the setup's model_file.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Use this coordinates file instead of the setup's coordinates_file.
    #[arg(long)]
    pub coordinates: Option<PathBuf>,
    /// Write into this folder instead of the setup's results_directory.
    #[arg(long)]
    pub results: Option<PathBuf>,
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

/// Loads everything an AnalyzeTool setup names.
pub fn prepare(setup_path: &Path, model: Option<&Path>, coordinates: Option<&Path>) -> Result<Prepared> {
    let setup = read_analyze_setup(setup_path)?;
    let model_path = model.map(Path::to_path_buf).or(setup.model_file.clone()).ok_or_else(|| anyhow!("{}: no model_file; give --model", setup_path.display()))?;
    let mut system = motus_io::load_system(&model_path.to_string_lossy()).with_context(|| format!("loading the model {}", model_path.display()))?.system;
    let mut actuators: Vec<IdealActuator> = system
        .actuators
        .iter()
        .map(|a| IdealActuator { name: a.name.clone(), kind: ActuatorKind::Coordinate(a.coordinate), optimal_force: a.optimal_force, control_range: a.control_range })
        .collect();
    if setup.replace_force_set {
        system.muscles.clear();
        actuators.clear();
    }
    let mut unsupported = vec![];
    for f in &setup.force_set_files {
        let (specs, skipped) = read_force_set(f)?;
        actuators.extend(ideal_actuators(&system, &specs, f)?);
        unsupported.extend(skipped.into_iter().map(|s| format!("{}: {s}", f.display())));
    }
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

/// The frames an analysis visits: the tool's window intersected with the analysis's, every
/// `step`-th frame.
pub fn analysis_frames(p: &Prepared, window: [f64; 2], step: usize) -> Vec<f64> {
    let range = [p.setup.time_range[0].max(window[0]), p.setup.time_range[1].min(window[1])];
    let grid = p.trajectories.times();
    grid[frames_in_range(grid, range)].iter().step_by(step.max(1)).copied().collect()
}

/// Static optimization over `frames`: the activation and force tables, OpenSim's layout.
pub fn static_optimization(p: &Prepared, frames: &[f64], opensim_pennation: bool, bar: &ProgressBar) -> Result<(Table, Table)> {
    let so_spec = p.setup.static_optimization.as_ref().ok_or_else(|| anyhow!("the setup has no StaticOptimization analysis that is on"))?;
    if so_spec.activation_exponent.is_nan() || so_spec.activation_exponent < 1.0 {
        bail!("activation_exponent {} must be at least 1", so_spec.activation_exponent);
    }
    if !so_spec.use_model_force_set {
        bail!("use_model_force_set = false (one ideal actuator per coordinate) is not supported yet");
    }
    let m = &p.system.model;
    let labels: Vec<String> = p.system.muscles.iter().map(|mu| mu.name.clone()).chain(p.actuators.iter().map(|a| a.name.clone())).collect();
    let mut activations = Table::new("Static Optimization", labels.clone());
    activations.in_degrees = Some(false);
    let mut forces = Table::new("Static Optimization Forces", labels);
    forces.in_degrees = Some(false);
    let options = StaticOptimizationOptions {
        muscle_physiology: so_spec.use_muscle_physiology,
        passive_forces: false,
        opensim_millard_pennation: opensim_pennation,
        exponent: so_spec.activation_exponent,
    };
    let mut so = StaticOptimization::new(&p.system, options);
    let mut id = InverseDynamics::new(m);
    let (mut q, mut v, mut a) = (m.default_q(), vec![0.0; m.nv], vec![0.0; m.nv]);
    let mut applied = vec![];
    for &t in frames {
        p.trajectories.state(t, &mut q, &mut v, &mut a);
        p.system.apply_coupler_motion(&mut q, &mut v, &mut a);
        applied.clear();
        applied.extend(p.loads.iter().map(|l| l.at(t)));
        let tau = id.solve(m, &q, &v, &a, &applied).as_slice().to_vec();
        let frame = so.solve(&p.system, &p.actuators, &q, &v, &tau).map_err(|e| anyhow!("static optimization at t = {t} s: {e}"))?;
        activations.push_row(t, &frame.controls);
        forces.push_row(t, &frame.forces);
        bar.inc(1);
    }
    Ok((activations, forces))
}

/// A progress bar for `n` frames of `what`.
pub fn frames_bar(n: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    bar.set_style(ProgressStyle::with_template(&format!("{what} {{bar:40}} {{pos}}/{{len}} frames {{elapsed}}")).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar
}

/// Runs `motus so`.
pub fn run(args: SoArgs) -> Result<()> {
    let start = Instant::now();
    let args_in = &args.inputs;
    let p = prepare(&args_in.setup, args_in.model.as_deref(), args_in.coordinates.as_deref())?;
    let so_spec = p.setup.static_optimization.clone().ok_or_else(|| anyhow!("{}: no StaticOptimization analysis that is on", args_in.setup.display()))?;
    let frames = analysis_frames(&p, so_spec.time_range, so_spec.step_interval);
    let bar = frames_bar(frames.len(), "SO");
    let (activations, forces) = static_optimization(&p, &frames, args.opensim_pennation, &bar)?;
    bar.finish_and_clear();
    let dir = args_in.results.clone().unwrap_or(p.setup.results_directory.clone());
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let act_path = dir.join(format!("{}_StaticOptimization_activation.sto", p.setup.name));
    let force_path = dir.join(format!("{}_StaticOptimization_force.sto", p.setup.name));
    write_table(&activations, &act_path)?;
    write_table(&forces, &force_path)?;
    let nm = p.system.muscles.len();
    let peak_reserve = (0..forces.nrows()).flat_map(|r| forces.row(r)[nm..].iter().map(|x| x.abs())).fold(0.0, f64::max);
    println!(
        "SO of {} on {}: {} muscles, {} actuators, {} frames in {:.3} s; largest actuator force {:.2}",
        p.system.model.name,
        p.coordinates_path.display(),
        nm,
        p.actuators.len(),
        frames.len(),
        start.elapsed().as_secs_f64(),
        peak_reserve
    );
    if !p.unsupported.is_empty() {
        println!("force set entries not used: {}", p.unsupported.join(", "));
    }
    println!("wrote {} and {}", act_path.display(), force_path.display());
    Ok(())
}
