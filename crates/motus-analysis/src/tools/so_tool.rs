//! OpenSim's StaticOptimization (an AnalyzeTool analysis): muscle activations and actuator
//! controls at every frame that make the inverse-dynamics generalized forces.

use super::outcome::{tick, ToolOutcome};
use super::inputs::{analysis_frames, prepare, Prepared};
use crate::{ActuatorKind, InverseDynamics, StaticOptimization, StaticOptimizationOptions};
use motus_core::CoordinateKind;
use anyhow::{anyhow, bail, Result};
use motus_core::{Cancel, Progress};
use motus_io::results::ResultFile;
use motus_io::table::Table;
use std::path::{Path, PathBuf};

/// Static optimization over `frames`: the activation and force tables, OpenSim's layout.
pub fn static_optimization(p: &Prepared, frames: &[f64], opensim_pennation: bool, progress: &mut dyn Progress, cancel: &Cancel) -> Result<(Table, Table)> {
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
    let load_labels = p.loads.iter().flat_map(|l| {
        let prefix = format!("{}_{}", m.bodies[l.body].name, l.name);
        ["Fx", "Fy", "Fz", "px", "py", "pz", "Tx", "Ty", "Tz"].map(move |c| format!("{prefix}_{c}"))
    });
    let mut forces = Table::new("Static Optimization Forces", labels.into_iter().chain(load_labels).collect());
    forces.in_degrees = Some(false);
    let mut data = motus_core::Data::<f64>::new(m);
    let mut row = Vec::with_capacity(forces.ncols());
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
    progress.stage("SO", frames.len() as u64, "frames");
    for (done, &t) in frames.iter().enumerate() {
        p.trajectories.state(t, &mut q, &mut v, &mut a);
        p.system.apply_coupler_motion(&mut q, &mut v, &mut a);
        applied.clear();
        applied.extend(p.loads.iter().map(|l| l.at(t)));
        let tau = id.solve(m, &q, &v, &a, &applied).as_slice().to_vec();
        let frame = so.solve(&p.system, &p.actuators, &q, &v, &tau).map_err(|e| anyhow!("static optimization at t = {t} s: {e}"))?;
        activations.push_row(t, &frame.controls);
        row.clear();
        row.extend_from_slice(&frame.forces);
        motus_core::forward_kinematics_position(m, &mut data, &q);
        for l in &applied {
            row.extend(external_force_record(&data, l));
        }
        forces.push_row(t, &row);
        tick(progress, cancel, done as u64 + 1, t)?;
    }
    progress.finish();
    Ok((activations, forces))
}

/// An external load as OpenSim's `ExternalForce` records it in the force table: the force
/// and torque in ground, the point in the frame of the body it is applied to.
fn external_force_record(data: &motus_core::Data<f64>, l: &crate::ExternalLoad) -> [f64; 9] {
    let rotate = |frame: Option<usize>, v: nalgebra::Vector3<f64>| frame.map_or(v, |b| data.world_from_body[b].rotation * v);
    let force = rotate(l.force_frame, l.force);
    let torque = rotate(l.force_frame, l.torque);
    let point_ground = l.point_frame.map_or(l.point, |b| data.world_from_body[b].transform_point(&l.point));
    let point = data.world_from_body[l.body].inverse().transform_point(&point_ground);
    [force.x, force.y, force.z, point.x, point.y, point.z, torque.x, torque.y, torque.z]
}


/// Overrides of an AnalyzeTool setup's files (what `motus so` and `motus jr` take).
#[derive(Debug, Clone, Default)]
pub struct AnalyzeOverrides {
    /// Use this model instead of the setup's `model_file`.
    pub model: Option<PathBuf>,
    /// Use this coordinates file instead of the setup's `coordinates_file`.
    pub coordinates: Option<PathBuf>,
    /// Write into this folder instead of the setup's `results_directory`.
    pub results: Option<PathBuf>,
}

/// The largest actuator (non-muscle) force or torque of a force table whose first columns
/// are the muscles of `p`, with its unit and the actuator's name: `55.64 N·m (hip_flexion_r_reserve)`.
pub fn largest_actuator_force(p: &Prepared, forces: &Table) -> String {
    let nm = p.system.muscles.len();
    let m = &p.system.model;
    let mut best: Option<(f64, usize)> = None;
    for r in 0..forces.nrows() {
        for (k, x) in forces.row(r)[nm..nm + p.actuators.len()].iter().enumerate() {
            if best.is_none_or(|(b, _)| x.abs() > b) {
                best = Some((x.abs(), k));
            }
        }
    }
    let Some((value, k)) = best else { return "none (no actuators)".into() };
    let actuator = &p.actuators[k];
    let unit = match actuator.kind {
        ActuatorKind::Coordinate(v) if m.coordinates().find(|c| c.name == m.v_names[v]).is_some_and(|c| c.kind != CoordinateKind::Rotational) => "N",
        ActuatorKind::Coordinate(_) | ActuatorKind::Torque { .. } => "N·m",
        ActuatorKind::Point { .. } => "N",
    };
    format!("{value:.2} {unit} ({})", actuator.name)
}

/// Runs an AnalyzeTool setup's StaticOptimization: `NAME_StaticOptimization_activation.sto`
/// and `NAME_StaticOptimization_force.sto` (muscles, actuators, then each external force as
/// OpenSim records it: `BODY_NAME_Fx` … `_pz` … `_Tz`) in the results folder.
pub fn static_optimization_tool(setup_path: &Path, overrides: &AnalyzeOverrides, opensim_pennation: bool, progress: &mut dyn Progress, cancel: &Cancel) -> Result<ToolOutcome> {
    let start = std::time::Instant::now();
    let p = prepare(setup_path, overrides.model.as_deref(), overrides.coordinates.as_deref())?;
    let so_spec = p.setup.static_optimization.clone().ok_or_else(|| anyhow!("{}: no StaticOptimization analysis that is on", setup_path.display()))?;
    let frames = analysis_frames(&p, so_spec.time_range, so_spec.step_interval);
    let dir = overrides.results.clone().unwrap_or(p.setup.results_directory.clone());
    motus_io::results::check_folder(&dir)?;
    let (activations, forces) = static_optimization(&p, &frames, opensim_pennation, progress, cancel)?;
    let nm = p.system.muscles.len();
    let mut lines = vec![format!(
        "SO of {} on {}: {} muscles, {} actuators, {} frames in {:.3} s; largest actuator force {}",
        p.system.model.name,
        p.coordinates_path.display(),
        nm,
        p.actuators.len(),
        frames.len(),
        start.elapsed().as_secs_f64(),
        largest_actuator_force(&p, &forces)
    )];
    lines.extend(p.system.model.warnings.iter().map(|w| format!("warning: {w}")));
    if !p.unsupported.is_empty() {
        lines.push(format!("force set entries not used: {}", p.unsupported.join(", ")));
    }
    let files = vec![
        (dir.join(format!("{}_StaticOptimization_activation.sto", p.setup.name)), ResultFile::Table(activations)),
        (dir.join(format!("{}_StaticOptimization_force.sto", p.setup.name)), ResultFile::Table(forces)),
    ];
    Ok(ToolOutcome { files, lines })
}
