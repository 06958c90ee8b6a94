//! OpenSim's InverseDynamicsTool: generalized forces over a motion's frames under external
//! loads, in OpenSim 4's layout.

use super::outcome::{check_parent, tick, ToolOutcome};
use super::inputs::{coordinate_columns, external_loads, frames_in_range, tree_order};
use crate::{CoordinateTrajectories, ExternalLoadTrajectory, InverseDynamics};
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, CoordinateKind, Progress};
use motus_io::results::ResultFile;
use motus_io::setup::read_id_setup;
use motus_io::table::{read_table, Table};
use motus_muscle::Musculoskeletal;
use std::path::{Path, PathBuf};

/// Generalized forces over `frames` of the trajectories: a table in the model's tree order
/// ([`tree_order`]), labelled as OpenSim labels them.
pub fn generalized_forces(system: &Musculoskeletal, traj: &CoordinateTrajectories, loads: &[ExternalLoadTrajectory], frames: &[f64], progress: &mut dyn Progress, cancel: &Cancel) -> Result<Table> {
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
    progress.stage("ID", frames.len() as u64, "frames");
    for (done, &t) in frames.iter().enumerate() {
        traj.state(t, &mut q, &mut v, &mut a);
        applied.clear();
        applied.extend(loads.iter().map(|l| l.at(t)));
        let tau = id.solve(m, &q, &v, &a, &applied);
        for (k, &vi) in order.iter().enumerate() {
            row[k] = tau[vi];
        }
        out.push_row(t, &row);
        tick(progress, cancel, done as u64 + 1, t)?;
    }
    progress.finish();
    Ok(out)
}


/// Overrides of an ID setup's files (what `motus id --model/--coordinates/--output` give).
#[derive(Debug, Clone, Default)]
pub struct IdOverrides {
    /// Use this model instead of the setup's `model_file`.
    pub model: Option<PathBuf>,
    /// Use this coordinates file instead of the setup's `coordinates_file`.
    pub coordinates: Option<PathBuf>,
    /// Write the generalized forces here instead of `results_directory/output_gen_force_file`.
    pub output: Option<PathBuf>,
    /// Use this ExternalLoads file instead of the setup's `external_loads_file`.
    pub external_loads: Option<PathBuf>,
}

/// Runs an InverseDynamicsTool setup: the generalized forces (`.sto`, OpenSim's layout).
pub fn inverse_dynamics_tool(setup_path: &Path, overrides: &IdOverrides, progress: &mut dyn Progress, cancel: &Cancel) -> Result<ToolOutcome> {
    let start = std::time::Instant::now();
    let setup = read_id_setup(setup_path)?;
    let model_path = overrides.model.clone().or(setup.model_file.clone()).ok_or_else(|| anyhow!("{}: no model_file; give a model", setup_path.display()))?;
    let system = motus_io::load_system(&model_path.to_string_lossy()).with_context(|| format!("loading the model {}", model_path.display()))?.system;
    let m = &system.model;
    let coordinates_path = overrides.coordinates.clone().unwrap_or(setup.coordinates_file.clone());
    let motion = read_table(&coordinates_path)?;
    let columns = coordinate_columns(m, &motion, &coordinates_path)?;
    let traj = CoordinateTrajectories::new(m, &motion.time, &columns, setup.lowpass_cutoff_hz).map_err(|e| anyhow!("{}: {e}", coordinates_path.display()))?;
    let loads = match overrides.external_loads.as_ref().or(setup.external_loads_file.as_ref()) {
        Some(p) => external_loads(m, p)?,
        None => vec![],
    };
    let frames: Vec<f64> = traj.times()[frames_in_range(traj.times(), setup.time_range)].to_vec();
    if frames.is_empty() {
        bail!("{}: no frames in the time range", setup_path.display());
    }
    let out = overrides.output.clone().unwrap_or(setup.output_gen_force_file.clone());
    check_parent(&out)?;
    let forces = generalized_forces(&system, &traj, &loads, &frames, progress, cancel)?;
    let filter = setup.lowpass_cutoff_hz.map_or_else(|| "unfiltered".to_string(), |f| format!("low-pass {f} Hz"));
    let mut lines = vec![format!(
        "ID of {} on {} ({filter}, {} external loads): {} frames, {:.3} to {:.3} s, in {:.3} s",
        m.name,
        coordinates_path.display(),
        loads.len(),
        frames.len(),
        frames[0],
        frames[frames.len() - 1],
        start.elapsed().as_secs_f64()
    )];
    lines.extend(m.warnings.iter().map(|w| format!("warning: {w}")));
    if !traj.missing().is_empty() {
        lines.push(format!("coordinates not in the motion, held at their defaults: {}", traj.missing().join(", ")));
    }
    Ok(ToolOutcome { files: vec![(out, ResultFile::Table(forces))], lines })
}
