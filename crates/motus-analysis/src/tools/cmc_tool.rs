//! OpenSim's CMCTool: computed muscle control from a `CMCTool` setup, unchanged, with the
//! result files OpenSim writes (`NAME_controls.sto`, `NAME_states.sto`, `NAME_pErr.sto`,
//! `NAME_Actuation_force.sto`, `NAME_Kinematics_q.sto`), and `summary.txt`.

use super::inputs::{coordinate_columns, external_loads, force_set_actuators};
use super::outcome::ToolOutcome;
use crate::cmc::{run, CmcProblem, CmcRecord, ControlRange, TrackingTask, MUSCLE_CONTROL_RANGE, UNBOUNDED_CONTROL};
use crate::{CoordinateTrajectories, IdealActuator, Lowpass};
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, CoordinateKind, Progress};
use motus_io::cmc_setup::{read_cmc_setup, CmcSetup, ControlBounds};
use motus_io::results::ResultFile;
use motus_io::table::{read_table, Table};
use motus_muscle::Musculoskeletal;
use std::path::{Path, PathBuf};

/// Overrides of a CMCTool setup's files (what `motus cmc` takes).
#[derive(Debug, Clone, Default)]
pub struct CmcOverrides {
    /// Use this model instead of the setup's `model_file`.
    pub model: Option<PathBuf>,
    /// Track these kinematics instead of the setup's `desired_kinematics_file`.
    pub kinematics: Option<PathBuf>,
    /// Write into this folder instead of the setup's `results_directory`.
    pub results: Option<PathBuf>,
    /// Weigh Millard muscles as OpenSim 4.6 does (pennation at the normalized fiber length).
    pub opensim_pennation: bool,
}

/// The bounds of a control: the constraints file's, else the actuator's own range (muscle
/// excitations within [0.02, 1], unbounded ideal controls within ±10000, as OpenSim's CMC).
fn control_range(name: &str, own: [f64; 2], constraints: &[ControlBounds]) -> ControlRange {
    match constraints.iter().find(|c| c.actuator == name) {
        Some(c) => {
            let c = c.clone();
            Box::new(move |t| c.at(t))
        }
        None => Box::new(move |_| own),
    }
}

fn check_model(system: &Musculoskeletal, path: &Path) -> Result<()> {
    let m = &system.model;
    if m.nq != m.nv {
        bail!("{}: CMC needs scalar coordinates (model '{}' has ball or free joints with quaternions)", path.display(), m.name);
    }
    if let Some(c) = system.couplers.iter().find(|c| c.enforced) {
        bail!("{}: coordinate coupler '{}' is a constraint; CMC does not enforce constraints yet", path.display(), c.name);
    }
    if let Some(c) = m.coordinates().find(|c| c.locked) {
        bail!("{}: coordinate '{}' is locked; CMC does not hold locked coordinates yet (unlock it in the model)", path.display(), c.name);
    }
    Ok(())
}

/// Runs a CMCTool setup.
pub fn cmc_tool(setup_path: &Path, overrides: &CmcOverrides, progress: &mut dyn Progress, cancel: &Cancel) -> Result<ToolOutcome> {
    let start = std::time::Instant::now();
    let setup = read_cmc_setup(setup_path)?;
    let model_path = overrides.model.clone().or(setup.model_file.clone()).ok_or_else(|| anyhow!("{}: no <model_file>; give --model", setup_path.display()))?;
    let mut system = motus_io::load_system(&model_path.to_string_lossy()).with_context(|| format!("loading the model {}", model_path.display()))?.system;
    check_model(&system, &model_path)?;
    let (actuators, unsupported) = force_set_actuators(&mut system, setup.replace_force_set, &setup.force_set_files)?;
    if let Some(a) = actuators.iter().find(|a| !(a.optimal_force.is_finite() && a.optimal_force != 0.0)) {
        bail!("actuator '{}': optimal_force must be a nonzero number, got {}", a.name, a.optimal_force);
    }
    let kinematics_path = overrides.kinematics.clone().unwrap_or(setup.desired_kinematics_file.clone());
    let motion = read_table(&kinematics_path)?;
    let columns = coordinate_columns(&system.model, &motion, &kinematics_path)?;
    let lowpass = setup.lowpass_cutoff_hz.map_or(Lowpass::None, Lowpass::WindowedSinc);
    let mut desired = CoordinateTrajectories::filtered(&system.model, &motion.time, &columns, lowpass).map_err(|e| anyhow!("{}: {e}", kinematics_path.display()))?;
    desired.respline_speeds().map_err(|e| anyhow!("{}: {e}", kinematics_path.display()))?;
    desired.respline_accelerations().map_err(|e| anyhow!("{}: {e}", kinematics_path.display()))?;
    let [t0, t1] = setup.time_range;
    let (first, last) = (motion.time[0], motion.time[motion.time.len() - 1]);
    if t0 < first - 1e-9 || t1 > last + 1e-9 {
        bail!("{}: <initial_time> {t0} s to <final_time> {t1} s is outside the desired kinematics ({first} s to {last} s in {})", setup_path.display(), kinematics_path.display());
    }
    if t1 - t0 <= 0.03 + setup.time_window {
        bail!("{}: the interval {t0}–{t1} s is too short: CMC starts 0.03 s after <initial_time> and ends one window ({} s) before <final_time>", setup_path.display(), setup.time_window);
    }
    let m = &system.model;
    let tasks = setup
        .tasks
        .iter()
        .map(|task| {
            let v = m.v_index(&task.coordinate).ok_or_else(|| anyhow!("task '{}': '{}' is not a coordinate of model '{}'", task.name, task.coordinate, m.name))?;
            if !columns.iter().any(|(n, _)| *n == task.coordinate) {
                bail!("task '{}': coordinate '{}' is not in the desired kinematics {}", task.name, task.coordinate, kinematics_path.display());
            }
            let position = m.q_index(&task.coordinate).ok_or_else(|| anyhow!("task '{}': '{}' is not a scalar coordinate", task.name, task.coordinate))?;
            Ok(TrackingTask { name: task.name.clone(), coordinate: v, position, kp: task.kp, kv: task.kv, ka: task.ka })
        })
        .collect::<Result<Vec<_>>>()?;
    for b in &setup.control_bounds {
        if system.muscle_index(&b.actuator).is_none() && !actuators.iter().any(|a| a.name == b.actuator) {
            bail!("constraints: control '{}.excitation' names no muscle or actuator of the model", b.actuator);
        }
    }
    let mut bounds: Vec<ControlRange> = system.muscles.iter().map(|mu| control_range(&mu.name, MUSCLE_CONTROL_RANGE, &setup.control_bounds)).collect();
    bounds.extend(actuators.iter().map(|a| control_range(&a.name, a.control_range.map(|x| x.clamp(-UNBOUNDED_CONTROL, UNBOUNDED_CONTROL)), &setup.control_bounds)));
    let loads = match &setup.external_loads_file {
        Some(p) => external_loads(m, p)?,
        None => vec![],
    };
    let dir = overrides.results.clone().unwrap_or(setup.results_directory.clone());
    motus_io::results::check_folder(&dir)?;
    let problem = CmcProblem { system: &system, actuators: &actuators, loads: &loads, desired: &desired, tasks, bounds, time_range: setup.time_range, window: setup.time_window, accuracy: setup.integrator_tolerance, max_step: setup.max_step, opensim_pennation: overrides.opensim_pennation };
    let record = run(&problem, progress, cancel).map_err(|e| anyhow!("CMC of {}: {e}", setup_path.display()))?;
    let mut lines = vec![format!(
        "CMC of {} on {}: {} muscles, {} actuators, {} windows of {} s from {:.4} to {:.4} s in {:.3} s; largest position error {}",
        m.name,
        kinematics_path.display(),
        system.muscles.len(),
        actuators.len(),
        record.position_errors.len(),
        setup.time_window,
        record.times[0],
        record.times[record.times.len() - 1],
        start.elapsed().as_secs_f64(),
        largest_error(&problem, &record),
    )];
    lines.extend(m.warnings.iter().map(|w| format!("warning: {w}")));
    if !unsupported.is_empty() {
        lines.push(format!("force set entries not used: {}", unsupported.join(", ")));
    }
    let mut files: Vec<(PathBuf, ResultFile)> = result_tables(&setup, &system, &actuators, &problem.tasks, &record)
        .into_iter()
        .map(|(suffix, table)| (dir.join(format!("{}_{suffix}.sto", setup.name)), ResultFile::Table(table)))
        .collect();
    files.push((dir.join("summary.txt"), ResultFile::Text(lines.join("\n") + "\n")));
    Ok(ToolOutcome { files, lines })
}

/// The largest tracking error with its unit and task: `0.41° (knee_angle_r)`.
fn largest_error(p: &CmcProblem, record: &CmcRecord) -> String {
    let mut best: Option<(f64, usize)> = None;
    for (_, errors) in &record.position_errors {
        for (k, e) in errors.iter().enumerate() {
            if best.is_none_or(|(b, _)| e.abs() > b) {
                best = Some((e.abs(), k));
            }
        }
    }
    let Some((value, k)) = best else { return "none".into() };
    let task = &p.tasks[k];
    let m = &p.system.model;
    let rotational = m.coordinates().find(|c| c.name == m.v_names[task.coordinate]).is_some_and(|c| c.kind == CoordinateKind::Rotational);
    if rotational {
        format!("{:.3}° ({})", value.to_degrees(), task.name)
    } else {
        format!("{:.2} mm ({})", value * 1e3, task.name)
    }
}

/// The result tables, named by their file suffix.
fn result_tables(setup: &CmcSetup, system: &Musculoskeletal, actuators: &[IdealActuator], tasks: &[TrackingTask], record: &CmcRecord) -> Vec<(&'static str, Table)> {
    let m = &system.model;
    let names: Vec<String> = system.muscles.iter().map(|mu| mu.name.clone()).chain(actuators.iter().map(|a| a.name.clone())).collect();
    let mut controls = Table::new(format!("{} controls", setup.name), names.clone());
    let mut forces = Table::new(format!("{} Actuation force", setup.name), names);
    let coordinate_path = |v: usize| format!("/jointset/{}/{}", m.joints[m.dof_body[v]].name, m.v_names[v]);
    let order = &system.coordinate_order;
    let mut labels: Vec<String> = order.iter().map(|&v| format!("{}/value", coordinate_path(v))).collect();
    labels.extend(order.iter().map(|&v| format!("{}/speed", coordinate_path(v))));
    for mu in &system.muscles {
        labels.push(format!("/forceset/{}/activation", mu.name));
        if !mu.rigid_tendon {
            labels.push(format!("/forceset/{}/fiber_length", mu.name));
        }
    }
    let mut states = Table::new(format!("{} states", setup.name), labels);
    let mut kinematics = Table::new(format!("{} Kinematics q", setup.name), order.iter().map(|&v| m.v_names[v].clone()).collect());
    let q_of = |v: usize| m.q_index(&m.v_names[v]).unwrap_or(v);
    let rotational: Vec<bool> = order.iter().map(|&v| m.coordinates().find(|c| c.name == m.v_names[v]).is_some_and(|c| c.kind == CoordinateKind::Rotational)).collect();
    for (r, &t) in record.times.iter().enumerate() {
        controls.push_row(t, &record.controls[r]);
        forces.push_row(t, &record.forces[r]);
        let mut row: Vec<f64> = order.iter().map(|&v| record.q[r][q_of(v)]).collect();
        row.extend(order.iter().map(|&v| record.v[r][v]));
        for (k, mu) in system.muscles.iter().enumerate() {
            row.push(record.activations[r][k]);
            if !mu.rigid_tendon {
                row.push(record.fiber_lengths[r][k]);
            }
        }
        states.push_row(t, &row);
        let q: Vec<f64> = order.iter().zip(&rotational).map(|(&v, &rot)| if rot { record.q[r][q_of(v)].to_degrees() } else { record.q[r][q_of(v)] }).collect();
        kinematics.push_row(t, &q);
    }
    let mut errors = Table::new(format!("{} position errors", setup.name), tasks.iter().map(|t| t.name.clone()).collect());
    for (t, e) in &record.position_errors {
        errors.push_row(*t, e);
    }
    for t in [&mut controls, &mut forces, &mut states, &mut errors] {
        t.in_degrees = Some(false);
    }
    kinematics.in_degrees = Some(true);
    vec![("controls", controls), ("states", states), ("pErr", errors), ("Actuation_force", forces), ("Kinematics_q", kinematics)]
}
