//! OpenSim's InverseKinematicsTool: its setup's marker and coordinate tasks resolved on a
//! model and a marker trial, and the trial solved frame by frame, warm-started.

use super::outcome::{check_parent, tick, ToolOutcome};
use crate::{CoordinateTask, InverseKinematics, MarkerTask};
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, CoordinateKind, Progress};
use motus_io::results::ResultFile;
use motus_io::setup::{read_ik_setup, CoordinateValue, IkCoordinateTask, IkMarkerTask, IkSetup};
use motus_io::table::{read_table, Table};
use motus_muscle::Musculoskeletal;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// What to do with frames that cannot be solved (fewer than three observed markers, or a
/// solution that is not finite).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BadFrames {
    /// Leave them out of the motion.
    #[default]
    Skip,
    /// Interpolate their coordinates linearly between the solved neighbours.
    Interpolate,
    /// Stop with an error naming the first one.
    Fail,
}

/// The tasks of an IK setup resolved on a model and a marker trial; also the marker tasks
/// that have no model marker or no data.
pub fn tasks(system: &Musculoskeletal, setup: &IkSetup, trial: &Table, setup_path: &Path) -> Result<(Vec<MarkerTask>, Vec<CoordinateTask>, Vec<String>)> {
    resolve_tasks(system, &setup.marker_tasks, &setup.coordinate_tasks, trial, setup_path)
}

/// Marker and coordinate tasks of an `IKTaskSet` (IK or MarkerPlacer) resolved on a model and
/// a marker trial; also the marker tasks that have no model marker or no data. A manual
/// coordinate value is taken as it is written (rad or m), as OpenSim takes it.
pub fn resolve_tasks(
    system: &Musculoskeletal,
    marker_tasks: &[IkMarkerTask],
    coordinate_tasks: &[IkCoordinateTask],
    trial: &Table,
    setup_path: &Path,
) -> Result<(Vec<MarkerTask>, Vec<CoordinateTask>, Vec<String>)> {
    let m = &system.model;
    let mut markers = vec![];
    let mut unused = vec![];
    for t in marker_tasks.iter().filter(|t| t.apply && t.weight > 0.0) {
        match m.markers.iter().position(|mk| mk.name == t.name) {
            Some(marker) if trial.column(&format!("{}.x", t.name)).is_some() => markers.push(MarkerTask { marker, weight: t.weight }),
            _ => unused.push(t.name.clone()),
        }
    }
    let mut coordinates = vec![];
    for t in coordinate_tasks.iter().filter(|t| t.apply && t.weight > 0.0) {
        let (Some(v), Some(c)) = (m.v_index(&t.name), m.coordinates().find(|c| c.name == t.name)) else {
            bail!("{}: coordinate task '{}' names no coordinate of the model", setup_path.display(), t.name);
        };
        let target = match t.value {
            CoordinateValue::Default => c.default,
            CoordinateValue::Manual(x) => x,
            CoordinateValue::FromFile => bail!("coordinate task '{}': value_type from_file is not supported yet", t.name),
        };
        coordinates.push(CoordinateTask { coordinate: v, weight: t.weight, target });
    }
    Ok((markers, coordinates, unused))
}

/// An IK solution over a trial.
pub struct IkSolution {
    /// Coordinates over time (OpenSim's layout, rotations in degrees).
    pub motion: Table,
    /// Marker errors per frame (total squared m², RMS m, max m).
    pub errors: Table,
    /// The model's task markers in ground per frame (`MARKER_tx`, `_ty`, `_tz`, m), in the
    /// trial's marker order, as OpenSim's `report_marker_locations` writes them.
    pub marker_locations: Table,
    /// Mean over frames of the marker RMS (m).
    pub mean_rms: f64,
    /// Largest marker error (m).
    pub max_error: f64,
    /// Times of the frames that could not be solved (s).
    pub bad_frames: Vec<f64>,
}

/// Inverse kinematics of every frame of `trial` inside `time_range`, warm-started from the
/// previous frame. A marker at exactly (0, 0, 0), how many capture systems write a lost
/// marker, is taken as missing, as OpenSim does.
pub fn solve_trial(
    system: &Musculoskeletal,
    markers: Vec<MarkerTask>,
    coordinates: Vec<CoordinateTask>,
    trial: &Table,
    time_range: [f64; 2],
    bad_frames: BadFrames,
    path: &Path,
    progress: &mut dyn Progress,
    cancel: &Cancel,
) -> Result<IkSolution> {
    let m = &system.model;
    if markers.is_empty() {
        bail!("{}: no marker task matches both the model's markers and the trial's", path.display());
    }
    let columns: Vec<Option<[usize; 3]>> = m
        .markers
        .iter()
        .map(|mk| {
            let c = ["x", "y", "z"].map(|a| trial.column(&format!("{}.{a}", mk.name)));
            Some([c[0]?, c[1]?, c[2]?])
        })
        .collect();
    let frames: Vec<usize> = (0..trial.nrows()).filter(|&r| trial.time[r] >= time_range[0] - 1e-9 && trial.time[r] <= time_range[1] + 1e-9).collect();
    if frames.is_empty() {
        bail!("{}: no frames in the time range {:?} s", path.display(), time_range);
    }
    let order: Vec<usize> = system.coordinate_order.iter().map(|&v| m.q_index(&m.v_names[v]).unwrap_or(v)).collect();
    let labels: Vec<String> = system.coordinate_order.iter().map(|&v| m.v_names[v].clone()).collect();
    let rotational: Vec<bool> =
        labels.iter().map(|l| m.coordinates().find(|c| &c.name == l).is_some_and(|c| c.kind == CoordinateKind::Rotational)).collect();
    let mut motion = Table::new("Coordinates", labels);
    motion.in_degrees = Some(true);
    let mut errors = Table::new("Model Marker Errors from IK", vec!["total_squared_error".into(), "marker_error_RMS".into(), "marker_error_max".into()]);
    errors.in_degrees = Some(false);
    let tracked: Vec<usize> = trial
        .markers()
        .iter()
        .filter_map(|name| m.markers.iter().position(|mk| mk.name == *name))
        .filter(|k| markers.iter().any(|t| t.marker == *k))
        .collect();
    let mut marker_locations =
        Table::new("Model Marker Locations from IK", tracked.iter().flat_map(|&k| ["tx", "ty", "tz"].map(|a| format!("{}_{a}", m.markers[k].name))).collect());
    marker_locations.in_degrees = Some(false);
    let mut located = vec![0.0; 3 * tracked.len()];
    let unlocated = vec![f64::NAN; 3 * tracked.len()];
    let mut data = motus_core::Data::<f64>::new(m);
    let mut ik = InverseKinematics::new(system, markers, coordinates);
    let mut q = m.default_q();
    progress.stage("IK", frames.len() as u64, "frames");
    let (mut rms_sum, mut rms_max, mut solved) = (0.0, 0.0f64, 0usize);
    let mut row = vec![0.0; order.len()];
    let mut bad = vec![];
    let mut pending: Vec<f64> = vec![];
    let mut last_good: Option<(f64, Vec<f64>)> = None;
    for (done, &r) in frames.iter().enumerate() {
        let t = trial.time[r];
        let observed: Vec<Vector3<f64>> = columns
            .iter()
            .map(|c| c.map_or(Vector3::repeat(f64::NAN), |c| Vector3::new(trial.row(r)[c[0]], trial.row(r)[c[1]], trial.row(r)[c[2]])))
            .map(|p| if p == Vector3::zeros() { Vector3::repeat(f64::NAN) } else { p })
            .collect();
        let before = q.clone();
        let res = ik.solve(system, &mut q, &observed);
        tick(progress, cancel, done as u64 + 1, t)?;
        if res.markers_observed < 3 || q.iter().any(|x| !x.is_finite()) {
            q = before;
            if bad_frames == BadFrames::Fail {
                progress.finish();
                bail!("{}: frame at t = {t} s has {} observed markers of the tasks; cannot solve it (use --bad-frames skip or interpolate)", path.display(), res.markers_observed);
            }
            bad.push(t);
            pending.push(t);
            continue;
        }
        for (k, &qi) in order.iter().enumerate() {
            row[k] = if rotational[k] { q[qi].to_degrees() } else { q[qi] };
        }
        if bad_frames == BadFrames::Interpolate {
            for &tp in &pending {
                let filled: Vec<f64> = match &last_good {
                    Some((t0, r0)) => r0.iter().zip(&row).map(|(a, b)| a + (b - a) * (tp - t0) / (t - t0)).collect(),
                    None => row.clone(),
                };
                motion.push_row(tp, &filled);
                errors.push_row(tp, &[f64::NAN, f64::NAN, f64::NAN]);
                marker_locations.push_row(tp, &unlocated);
            }
        }
        pending.clear();
        motion.push_row(t, &row);
        errors.push_row(t, &[res.total_squared_error, res.rms, res.max]);
        motus_core::forward_kinematics_position(m, &mut data, &q);
        for (slot, &k) in located.chunks_mut(3).zip(&tracked) {
            let mk = &m.markers[k];
            let p = mk.body.map_or(mk.offset, |b| data.world_from_body[b].transform_point(&mk.offset));
            slot.copy_from_slice(p.as_slice());
        }
        marker_locations.push_row(t, &located);
        last_good = Some((t, row.clone()));
        rms_sum += res.rms;
        rms_max = rms_max.max(res.max);
        solved += 1;
    }
    if bad_frames == BadFrames::Interpolate {
        if let Some((_, r0)) = &last_good {
            for &tp in &pending {
                motion.push_row(tp, r0);
                errors.push_row(tp, &[f64::NAN, f64::NAN, f64::NAN]);
                marker_locations.push_row(tp, &unlocated);
            }
        }
    }
    progress.finish();
    if solved == 0 {
        bail!("{}: no frame in {:?} s has three observed markers of the tasks", path.display(), time_range);
    }
    Ok(IkSolution { motion, errors, marker_locations, mean_rms: rms_sum / solved as f64, max_error: rms_max, bad_frames: bad })
}


/// Overrides of an IK setup's files (what `motus ik --model/--markers/--output` give).
#[derive(Debug, Clone, Default)]
pub struct IkOverrides {
    /// Use this model instead of the setup's `model_file`.
    pub model: Option<PathBuf>,
    /// Use this marker file instead of the setup's `marker_file`.
    pub markers: Option<PathBuf>,
    /// Write the motion here instead of the setup's `output_motion_file`.
    pub output: Option<PathBuf>,
    /// Frames with fewer than three observed markers or no finite solution.
    pub bad_frames: BadFrames,
    /// Read a `.trc` whose rows stop early or whose frame count disagrees with its header
    /// (missing samples padded), instead of refusing it as OpenSim does.
    pub lenient_markers: bool,
}

/// Runs an InverseKinematicsTool setup as OpenSim does: the motion (`.mot`, OpenSim's
/// layout) at `output_motion_file` from the setup's folder, and in `results_directory` the
/// marker errors (`TOOL_ik_marker_errors.sto`, unless `report_errors` is off) and, with
/// `report_marker_locations`, the model's markers (`TOOL_ik_model_marker_locations.sto`).
/// With an output override the reports go beside the motion.
pub fn inverse_kinematics_tool(setup_path: &Path, overrides: &IkOverrides, progress: &mut dyn Progress, cancel: &Cancel) -> Result<ToolOutcome> {
    let start = std::time::Instant::now();
    let setup = read_ik_setup(setup_path)?;
    let model_path = overrides.model.clone().or(setup.model_file.clone()).ok_or_else(|| anyhow!("{}: no model_file; give a model", setup_path.display()))?;
    let system = motus_io::load_system(&model_path.to_string_lossy()).with_context(|| format!("loading the model {}", model_path.display()))?.system;
    let marker_path = overrides.markers.clone().unwrap_or(setup.marker_file.clone());
    let is_trc = marker_path.extension().is_some_and(|e| e.eq_ignore_ascii_case("trc"));
    let trial = if is_trc && overrides.lenient_markers { motus_io::table::read_trc(&marker_path, motus_io::table::Leniency::Lenient)? } else { read_table(&marker_path)? };
    let (markers, coordinates, unused) = tasks(&system, &setup, &trial, setup_path)?;
    let out = overrides.output.clone().unwrap_or(setup.output_motion_file.clone());
    check_parent(&out)?;
    let reports = match &overrides.output {
        Some(o) => o.parent().map(Path::to_path_buf).unwrap_or_default(),
        None => setup.results_directory.clone(),
    };
    if setup.report_errors || setup.report_marker_locations {
        check_parent(&reports.join("report"))?;
    }
    let solution = solve_trial(&system, markers, coordinates, &trial, setup.time_range, overrides.bad_frames, &marker_path, progress, cancel)?;
    let mut lines = vec![format!(
        "IK of {} on {}: {} frames in {:.2} s; marker RMS mean {:.2} mm, largest marker error {:.2} mm",
        system.model.name,
        marker_path.display(),
        solution.motion.nrows(),
        start.elapsed().as_secs_f64(),
        1e3 * solution.mean_rms,
        1e3 * solution.max_error
    )];
    lines.extend(system.model.warnings.iter().map(|w| format!("warning: {w}")));
    if !unused.is_empty() {
        lines.push(format!("marker tasks without a model marker or data, not used: {}", unused.join(", ")));
    }
    if !solution.bad_frames.is_empty() {
        let verb = if overrides.bad_frames == BadFrames::Skip { "skipped" } else { "interpolated" };
        lines.push(format!("{} frames with fewer than three observed markers, {verb}: {}", solution.bad_frames.len(), times_text(&solution.bad_frames)));
    }
    let mut files = vec![(out, ResultFile::Table(solution.motion))];
    if setup.report_errors {
        files.push((reports.join(format!("{}_ik_marker_errors.sto", setup.name)), ResultFile::Table(solution.errors)));
    }
    if setup.report_marker_locations {
        files.push((reports.join(format!("{}_ik_model_marker_locations.sto", setup.name)), ResultFile::Table(solution.marker_locations)));
    }
    Ok(ToolOutcome { files, lines })
}

/// Frame times for people: `t = 0.10, 0.12 s`.
pub fn times_text(times: &[f64]) -> String {
    format!("t = {} s", times.iter().map(|t| format!("{t:.3}")).collect::<Vec<_>>().join(", "))
}
