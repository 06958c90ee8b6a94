//! OpenSim's ScaleTool run from its setup file: the generic model with its marker set, scale
//! factors from marker-pair distances in a static trial and from the setup's manual scales,
//! the model scaled as OpenSim's `Model::scale` does, and its markers placed on the static
//! pose found by inverse kinematics.
//!
//! Scaling (OpenSim 4's conventions, which the goldens check):
//! - a measurement's factor is the mean over its marker pairs of the pair's distance in the
//!   trial (averaged over the frames of `time_range`) over its distance on the model at the
//!   default pose; it is set on the named bodies' axes, and manual scales replace all three;
//! - centres of mass, joint frames, markers, path points and wrap-surface origins are scaled
//!   componentwise by their body's factors; a CustomJoint's translation functions by the
//!   parent's factors projected on their axis (identity functions, which are degrees of
//!   freedom, stay); moving path points' functions and translational couplers likewise;
//! - wrap surfaces: a cylinder's radius by the mean of the factors across its axis and its
//!   length by the factor along it, an ellipsoid's semi-axes by the factors along them, a
//!   sphere's radius by the mean factor, a torus's radii by the mean across its axis;
//! - inertias: by `s²` (and the mass ratio) for uniform factors, otherwise through the
//!   equivalent cylinder along the smallest principal moment (radius and length scaled by
//!   the factors across and along it), products by `sᵢsⱼ`; masses by `s_x s_y s_z` unless the
//!   mass distribution is preserved; then all masses and inertias so that the total is the
//!   subject's mass;
//! - each muscle's optimal fiber length and tendon slack length by the ratio of its path
//!   length after and before scaling, at the default pose.

use super::ik_tool::resolve_tasks;
use super::outcome::{check_parents, ToolOutcome};
use crate::InverseKinematics;
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, CoordinateKind, Function, JointKind, Progress};
use motus_io::results::ResultFile;
use motus_io::scale_setup::{read_scale_setup, MarkerPlacerSpec, Measurement, ModelScalerSpec, ScalingStep};
use motus_io::table::{read_table, Table};
use motus_muscle::{MomentArms, Musculoskeletal, PointKind, WrapShape};
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// Where `motus scale` takes its inputs and puts its outputs, when not where the setup says.
#[derive(Debug, Clone, Default)]
pub struct ScaleOverrides {
    /// Use this generic model instead of the setup's `model_file`.
    pub model: Option<PathBuf>,
    /// Write every output file in this folder (under its own name) instead of the setup's
    /// folder.
    pub results: Option<PathBuf>,
}

/// Scale factors as OpenSim's ModelScaler computes them.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleFactors {
    /// One per body (x, y, z).
    pub bodies: Vec<Vector3<f64>>,
    /// Each applied measurement's factor.
    pub measured: Vec<(String, f64)>,
    /// Measurements left out: a marker missing from the model or the trial.
    pub skipped: Vec<String>,
    /// Bodies named by the setup that the model lacks (OpenSim ignores them too).
    pub unknown_bodies: Vec<String>,
}

/// The scale factors of every body: ones, then each step of `scaling_order`.
pub fn scale_factors(system: &Musculoskeletal, spec: &ModelScalerSpec, trial: Option<&Table>) -> Result<ScaleFactors> {
    let model = &system.model;
    let mut out = ScaleFactors { bodies: vec![Vector3::repeat(1.0); model.nbodies()], measured: vec![], skipped: vec![], unknown_bodies: vec![] };
    let mut body = |name: &str| {
        let id = model.body_id(name);
        if id.is_none() && name != "ground" && !out.unknown_bodies.iter().any(|b| b == name) {
            out.unknown_bodies.push(name.to_string());
        }
        id
    };
    let mut data = motus_core::Data::<f64>::new(model);
    motus_core::forward_kinematics_position(model, &mut data, &model.default_q());
    let at_default: Vec<Vector3<f64>> = model.markers.iter().map(|k| k.body.map_or(k.offset, |b| data.world_from_body[b].transform_point(&k.offset))).collect();
    for step in &spec.order {
        match step {
            ScalingStep::Measurements => {
                for m in spec.measurements.iter().filter(|m| m.apply) {
                    let trial = trial.ok_or_else(|| anyhow!("measurement '{}' needs the ModelScaler's <marker_file>", m.name))?;
                    let Some(factor) = measurement_factor(system, &at_default, m, trial, spec.time_range) else {
                        out.skipped.push(m.name.clone());
                        continue;
                    };
                    out.measured.push((m.name.clone(), factor));
                    for (name, axes) in &m.bodies {
                        if let Some(b) = body(name) {
                            for k in (0..3).filter(|&k| axes[k]) {
                                out.bodies[b][k] = factor;
                            }
                        }
                    }
                }
            }
            ScalingStep::ManualScale => {
                for s in spec.manual.iter().filter(|s| s.apply) {
                    if let Some(b) = body(&s.body) {
                        out.bodies[b] = Vector3::from(s.factors);
                    }
                }
            }
        }
    }
    Ok(out)
}

/// The frames OpenSim's `MarkerData::findFrameRange` picks: from the last frame at or before
/// `t0` to the first at or after `t1`.
fn frame_range(time: &[f64], [t0, t1]: [f64; 2]) -> std::ops::RangeInclusive<usize> {
    let n = time.len();
    let start = (0..n).rev().find(|&i| time[i] <= t0).unwrap_or(0);
    let end = (start..n).find(|&i| time[i] >= t1 - 1e-14).unwrap_or(n.saturating_sub(1));
    start..=end
}

/// The columns of a marker's x, y and z in a trial.
fn marker_columns(trial: &Table, name: &str) -> Option<[usize; 3]> {
    let c = ["x", "y", "z"].map(|a| trial.column(&format!("{name}.{a}")));
    Some([c[0]?, c[1]?, c[2]?])
}

fn marker_at(trial: &Table, [x, y, z]: [usize; 3], r: usize) -> Vector3<f64> {
    let row = trial.row(r);
    Vector3::new(row[x], row[y], row[z])
}

/// One measurement's factor, or `None` when a marker is missing from the model or the trial;
/// `markers` holds the model's markers in ground at its default pose.
fn measurement_factor(system: &Musculoskeletal, markers: &[Vector3<f64>], m: &Measurement, trial: &Table, range: [f64; 2]) -> Option<f64> {
    if m.pairs.is_empty() {
        return None;
    }
    let place = |name: &str| system.model.markers.iter().position(|k| k.name == name).map(|k| markers[k]);
    let frames = frame_range(&trial.time, range);
    let mut sum = 0.0;
    for [a, b] in &m.pairs {
        let (pa, pb, ca, cb) = (place(a)?, place(b)?, marker_columns(trial, a)?, marker_columns(trial, b)?);
        let measured: f64 = frames.clone().map(|r| (marker_at(trial, cb, r) - marker_at(trial, ca, r)).norm()).sum::<f64>() / frames.clone().count() as f64;
        sum += measured / (pa - pb).norm();
    }
    Some(sum / m.pairs.len() as f64)
}

/// OpenSim's `Body::scaleInertialProperties`: the mass (when `scale_mass`) and the inertia
/// about the centre of mass for factors `s`.
fn scale_inertia(mass: &mut f64, inertia: &mut Matrix3<f64>, s: &Vector3<f64>, scale_mass: bool) {
    let unscaled = *mass;
    let volume = (s.x * s.y * s.z).abs();
    if scale_mass {
        *mass *= volume;
    }
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * a.abs().max(b.abs()).max(1.0);
    if *mass <= f64::EPSILON {
        *inertia = Matrix3::zeros();
    } else if close(s.x, s.y) && close(s.y, s.z) {
        *inertia *= s.x * s.x * if scale_mass { volume } else { 1.0 };
    } else {
        let i = *inertia;
        let axis = if i[(0, 0)] <= i[(1, 1)] {
            if i[(0, 0)] <= i[(2, 2)] {
                0
            } else {
                2
            }
        } else if i[(1, 1)] <= i[(2, 2)] {
            1
        } else {
            2
        };
        let radius = (2.0 * i[(axis, axis)] / unscaled).max(0.0).sqrt();
        let other = if axis == 0 { 1 } else { 0 };
        let length = (12.0 * (i[(other, other)] - 0.25 * unscaled * radius * radius) / unscaled).max(0.0).sqrt() * s[axis];
        let across: Vec<usize> = (0..3).filter(|&k| k != axis).collect();
        let r2 = radius * s[across[0]] * radius * s[across[1]];
        for k in 0..3 {
            inertia[(k, k)] = if k == axis { 0.5 * *mass * r2 } else { *mass * (length * length / 12.0 + 0.25 * r2) };
        }
        for (a, b) in [(0, 1), (0, 2), (1, 2)] {
            let f = s[a] * s[b] * if scale_mass { volume } else { 1.0 };
            inertia[(a, b)] *= f;
            inertia[(b, a)] *= f;
        }
    }
}

/// A function scaled by `factor` as OpenSim scales one: a multiplier's scale is multiplied,
/// anything else is wrapped in a multiplier.
fn scaled(f: &Function, factor: f64) -> Function {
    match f {
        Function::Multiplier { scale, function } => Function::Multiplier { scale: scale * factor, function: function.clone() },
        other => Function::Multiplier { scale: factor, function: Box::new(other.clone()) },
    }
}

/// `system` scaled by `factors` (one per body), as OpenSim's `Model::scale` does; the total
/// mass becomes `final_mass` when positive.
pub fn scale_system(system: &Musculoskeletal, factors: &[Vector3<f64>], preserve_mass_distribution: bool, final_mass: f64) -> Result<Musculoskeletal> {
    let model = &system.model;
    let q0 = model.default_q();
    let mut lengths = MomentArms::new(system);
    let mut before = vec![0.0; system.muscles.len()];
    lengths.lengths(system, &q0, &mut before).context("muscle lengths before scaling")?;
    let of = |b: Option<usize>| b.map_or(Vector3::repeat(1.0), |b| factors[b]);
    let mut builder = model.to_builder();
    for (k, spec) in builder.bodies.iter_mut().enumerate() {
        let s = factors[k];
        let parent = of(model.bodies[k].parent);
        spec.com.component_mul_assign(&s);
        spec.joint.placement.translation.component_mul_assign(&parent);
        spec.joint.child_placement.translation.component_mul_assign(&s);
        if let JointKind::Custom(c) = &mut spec.joint.kind {
            for t in &mut c.translations {
                if t.function != Function::identity() {
                    t.function = scaled(&t.function, t.axis.abs().dot(&parent));
                }
            }
        }
        scale_inertia(&mut spec.mass, &mut spec.inertia_com, &s, !preserve_mass_distribution);
    }
    if final_mass > 0.0 {
        let total: f64 = builder.bodies.iter().map(|b| b.mass).sum();
        if total > 0.0 {
            for b in &mut builder.bodies {
                b.mass *= final_mass / total;
                b.inertia_com *= final_mass / total;
            }
        }
    }
    for (name, body, offset) in &mut builder.markers {
        let b = model.body_id(body);
        if b.is_none() && body != "ground" {
            bail!("marker '{name}' is on '{body}', which is not a body of the model");
        }
        offset.component_mul_assign(&of(b));
    }
    let mut out = system.clone();
    out.model = builder.compile().context("the scaled model")?;
    for m in &mut out.muscles {
        for p in &mut m.path.points {
            let s = of(p.body);
            match &mut p.kind {
                PointKind::Fixed | PointKind::Conditional { .. } => p.location.component_mul_assign(&s),
                PointKind::Moving { components } => {
                    for (k, c) in components.iter_mut().enumerate() {
                        if let Some((_, f)) = c {
                            *f = scaled(f, s[k]);
                        }
                    }
                }
            }
        }
    }
    for w in &mut out.wrap_objects {
        let s = of(w.body);
        w.pose.translation.component_mul_assign(&s);
        let along = |k: usize| w.pose.rotation.column(k).component_mul(&s).norm();
        w.shape = match w.shape {
            WrapShape::Cylinder { radius, length } => WrapShape::Cylinder { radius: radius * 0.5 * (along(0) + along(1)), length: length * along(2) },
            WrapShape::Ellipsoid { radii } => WrapShape::Ellipsoid { radii: [radii[0] * along(0), radii[1] * along(1), radii[2] * along(2)] },
            WrapShape::Sphere { radius } => WrapShape::Sphere { radius: radius * s.sum() / 3.0 },
            WrapShape::Torus { inner_radius, outer_radius } => {
                let across = 0.5 * (along(0) + along(1));
                WrapShape::Torus { inner_radius: inner_radius * across, outer_radius: outer_radius * across }
            }
        };
    }
    for c in &mut out.couplers {
        let dependent = &model.q_names[c.dependent];
        if model.coordinates().find(|x| &x.name == dependent).is_some_and(|x| x.kind == CoordinateKind::Translational) {
            let s = of(model.bodies[model.dof_body[model.v_index(dependent).unwrap_or(0)]].parent);
            if s.x != s.y || s.y != s.z {
                bail!("coupler '{}': its translational coordinate's parent body is scaled non-uniformly, which OpenSim does not define either", c.name);
            }
            c.scale *= s.x;
        }
    }
    let mut after_lengths = MomentArms::new(&out);
    let mut after = vec![0.0; out.muscles.len()];
    after_lengths.lengths(&out, &q0, &mut after).context("muscle lengths after scaling")?;
    for (k, m) in out.muscles.iter_mut().enumerate() {
        if before[k] > 0.0 {
            m.optimal_fiber_length *= after[k] / before[k];
            m.tendon_slack_length *= after[k] / before[k];
        }
    }
    Ok(out)
}

/// The static pose and the placed markers: the trial averaged over `time_range`, the
/// model's markers that the trial lacks removed (as OpenSim's MarkerPlacer does), inverse
/// kinematics from the default pose, then every marker moved onto its measured position.
/// Returns the model with its markers placed, the pose and the marker RMS and largest error.
pub fn place_markers(system: &Musculoskeletal, spec: &MarkerPlacerSpec, trial: &Table, path: &Path) -> Result<(Musculoskeletal, Vec<f64>, f64, f64)> {
    let model = &system.model;
    let (t_first, t_last) = (trial.time.first().copied().unwrap_or(0.0), trial.time.last().copied().unwrap_or(0.0));
    let range = [spec.time_range[0].max(t_first), spec.time_range[1].min(t_last)];
    let rows: Vec<usize> = (0..trial.nrows()).filter(|&r| trial.time[r] >= range[0] && trial.time[r] <= range[1]).collect();
    if rows.is_empty() {
        bail!("{}: no frame of the static trial in the time range {:?} s", path.display(), spec.time_range);
    }
    let averaged_rows = |name: &str| -> Option<Vector3<f64>> {
        let c = marker_columns(trial, name)?;
        Some(rows.iter().map(|&r| marker_at(trial, c, r)).sum::<Vector3<f64>>() / rows.len() as f64)
    };
    let frames = frame_range(&trial.time, range);
    let averaged_frames = |name: &str| -> Option<Vector3<f64>> {
        let c = marker_columns(trial, name)?;
        let seen: Vec<Vector3<f64>> = frames.clone().map(|r| marker_at(trial, c, r)).filter(|p| p.iter().all(|v| v.is_finite())).collect();
        (!seen.is_empty()).then(|| seen.iter().sum::<Vector3<f64>>() / seen.len() as f64)
    };
    let mut builder = model.to_builder();
    builder.markers.retain(|(name, _, _)| marker_columns(trial, name).is_some());
    let mut placed = system.clone();
    placed.model = builder.compile().context("the model without the markers the trial lacks")?;
    let (markers, coordinates, _) = resolve_tasks(&placed, &spec.marker_tasks, &spec.coordinate_tasks, trial, path)?;
    let observed: Vec<Vector3<f64>> = placed
        .model
        .markers
        .iter()
        .map(|m| averaged_rows(&m.name).filter(|p| *p != Vector3::zeros()).unwrap_or(Vector3::repeat(f64::NAN)))
        .collect();
    let mut ik = InverseKinematics::new(&placed, markers, coordinates);
    ik.tolerance = 1e-12;
    ik.max_iterations = 500;
    let mut q = placed.model.default_q();
    let result = ik.solve(&placed, &mut q, &observed);
    if !q.iter().all(|v| v.is_finite()) {
        bail!("{}: the static pose could not be solved (fewer than three markers observed?)", path.display());
    }
    let mut data = motus_core::Data::<f64>::new(&placed.model);
    motus_core::forward_kinematics_position(&placed.model, &mut data, &q);
    let mut builder = placed.model.to_builder();
    for (k, (name, _, offset)) in builder.markers.iter_mut().enumerate() {
        if let Some(p) = averaged_frames(name) {
            let body = placed.model.markers[k].body;
            *offset = body.map_or(p, |b| data.world_from_body[b].inverse().transform_point(&p));
        }
    }
    placed.model = builder.compile().context("the model with its placed markers")?;
    Ok((placed, q, result.rms, result.max))
}

/// The static pose as OpenSim's states files name coordinates (`/jointset/J/C/value`, rad
/// and m).
fn static_pose_table(system: &Musculoskeletal, q: &[f64], time: f64) -> Table {
    let model = &system.model;
    let mut labels = vec![];
    let mut values = vec![];
    for &v in &system.coordinate_order {
        let name = &model.v_names[v];
        let joint = &model.joints[model.dof_body[v]].name;
        if let Some(qi) = model.q_index(name) {
            labels.push(format!("/jointset/{joint}/{name}/value"));
            values.push(q[qi]);
        }
    }
    let mut t = Table::new("static pose", labels);
    t.in_degrees = Some(false);
    t.push_row(time, &values);
    t
}

/// Multiplies each mesh's scale factors by its body's scale factors (element by element).
fn scale_meshes(meshes: &mut [motus_io::geometry::MeshRef], model: &motus_core::Model, factors: &[Vector3<f64>]) {
    for m in meshes {
        if let Some(b) = m.body.as_deref().and_then(|n| model.bodies.iter().position(|b| b.name == n)) {
            for (s, f) in m.scale.iter_mut().zip(factors[b].iter()) {
                *s *= f;
            }
        }
    }
}

/// Runs the MarkerPlacer on the scaled system with its static trial (`trial_read` when it is
/// the file already read): the files it writes (placed model, marker set, static pose) and
/// its report line.
fn place(
    placer: &MarkerPlacerSpec,
    system: &Musculoskeletal,
    trial_read: Option<(PathBuf, Table)>,
    credits: &str,
    meshes: &[motus_io::geometry::MeshRef],
    out: &dyn Fn(&Path) -> PathBuf,
) -> Result<(Vec<(PathBuf, ResultFile)>, String)> {
    let trial = match trial_read {
        Some((path, trial)) if path == placer.marker_file => trial,
        _ => read_table(&placer.marker_file)?,
    };
    let (placed, q, rms, max) = place_markers(system, placer, &trial, &placer.marker_file)?;
    let line = format!("static pose: marker RMS {:.2} mm, largest {:.2} mm; {} markers placed", 1e3 * rms, 1e3 * max, placed.model.markers.len());
    let mut files = vec![];
    if let Some(p) = &placer.output_model_file {
        files.push((out(p), ResultFile::Text(motus_io::osim_write::to_string_with(&placed, credits, meshes).text)));
    }
    if let Some(p) = &placer.output_marker_file {
        files.push((out(p), ResultFile::Text(motus_io::osim_write::marker_set_to_string(&placed.model))));
    }
    if let Some(p) = &placer.output_motion_file {
        let time = placer.time_range[0].max(trial.time.first().copied().unwrap_or(0.0));
        files.push((out(p), ResultFile::Table(static_pose_table(&placed, &q, time))));
    }
    Ok((files, line))
}

/// The generic model, with the setup's marker set in place of its own when one is given.
fn load_generic_model(model_path: &Path, marker_set: Option<&Path>) -> Result<motus_io::Loaded> {
    Ok(match marker_set {
        Some(set) => {
            let m = motus_io::osim::read_file_with_markers(model_path, set).with_context(|| format!("loading the model {} with {}", model_path.display(), set.display()))?;
            motus_io::Loaded { system: m.system, unsupported: m.unsupported, warnings: m.warnings, meshes: m.meshes }
        }
        None => motus_io::load_system(&model_path.to_string_lossy()).with_context(|| format!("loading the model {}", model_path.display()))?,
    })
}

/// Runs a ScaleTool setup as OpenSim does and returns the files to write: the scaled model
/// (`ModelScaler/output_model_file`, with the generic model's meshes scaled by their bodies'
/// factors, as OpenSim's `Frame::scaleAttachedGeometry`), the scale set, the final model with placed markers
/// (`MarkerPlacer/output_model_file`), its marker set and the static pose, each where the
/// setup names it (from its folder, or in `overrides.results`).
pub fn scale_tool(setup_path: &Path, overrides: &ScaleOverrides, progress: &mut dyn Progress, cancel: &Cancel) -> Result<ToolOutcome> {
    let start = std::time::Instant::now();
    let setup = read_scale_setup(setup_path)?;
    let model_path = overrides.model.clone().or(setup.model_file.clone()).ok_or_else(|| anyhow!("{}: no GenericModelMaker model_file; give a model", setup_path.display()))?;
    // The scaler's static trial, or the placer's when the scaler has none, read while the model loads.
    let first_trial = setup.scaler.as_ref().and_then(|s| s.marker_file.clone()).or_else(|| setup.placer.as_ref().map(|p| p.marker_file.clone()));
    let (loaded, first_trial) = std::thread::scope(|scope| {
        let trial = scope.spawn(|| first_trial.map(|p| read_table(&p).map(|t| (p, t))).transpose());
        let loaded = load_generic_model(&model_path, setup.marker_set_file.as_deref());
        (loaded, trial.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic)))
    });
    let mut loaded = loaded?;
    let mut first_trial = first_trial?;
    let mut meshes = std::mem::take(&mut loaded.meshes);
    let name_of = |p: &Path| p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned());
    let credits = format!("{}, scaled by the ScaleTool setup {}", name_of(&model_path), name_of(setup_path));
    let out = |p: &Path| match &overrides.results {
        Some(dir) => dir.join(p.file_name().unwrap_or(p.as_os_str())),
        None => p.to_path_buf(),
    };
    let mut files = vec![];
    let mut lines = vec![];
    progress.stage("scale", 2, "steps");
    let mut scaled_model_at = None;
    if let Some(scaler) = &setup.scaler {
        let trial = first_trial.as_ref().filter(|_| scaler.marker_file.is_some()).map(|(_, t)| t);
        let factors = scale_factors(&loaded.system, scaler, trial)?;
        for (name, f) in &factors.measured {
            lines.push(format!("measurement {name}: scale factor {f:.6}"));
        }
        if !factors.skipped.is_empty() {
            lines.push(format!("measurements left out (a marker missing from the model or the trial): {}", factors.skipped.join(", ")));
        }
        if !factors.unknown_bodies.is_empty() {
            lines.push(format!("bodies named by the setup but not in the model, ignored as OpenSim ignores them: {}", factors.unknown_bodies.join(", ")));
        }
        loaded.system = scale_system(&loaded.system, &factors.bodies, scaler.preserve_mass_distribution, setup.mass)?;
        scale_meshes(&mut meshes, &loaded.system.model, &factors.bodies);
        lines.push(format!("scaled {} to {:.3} kg", loaded.system.model.name, loaded.system.model.total_mass()));
        if let Some(p) = &scaler.output_model_file {
            scaled_model_at = Some(files.len());
            files.push((out(p), ResultFile::Text(String::new())));
        }
        if let Some(p) = &scaler.output_scale_file {
            files.push((out(p), ResultFile::Text(motus_io::osim_write::scale_set_to_string(&loaded.system.model, &factors.bodies))));
        }
    }
    progress.advance(1);
    if cancel.is_cancelled() {
        bail!("cancelled; nothing was written");
    }
    let system = &loaded.system;
    let scaled_model = std::thread::scope(|scope| -> Result<Option<String>> {
        let scaled_model = scaled_model_at.map(|_| scope.spawn(|| motus_io::osim_write::to_string_with(system, &credits, &meshes).text));
        if let Some(placer) = &setup.placer {
            let (placed, line) = place(placer, system, first_trial.take(), &credits, &meshes, &out)?;
            files.extend(placed);
            lines.push(line);
        }
        Ok(scaled_model.map(|h| h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))))
    })?;
    if let (Some(at), Some(text)) = (scaled_model_at, scaled_model) {
        files[at].1 = ResultFile::Text(text);
    }
    progress.advance(2);
    progress.finish();
    check_parents(files.iter().map(|(p, _)| p.as_path()))?;
    lines.insert(0, format!("ScaleTool {} on {} in {:.2} s", setup.name, model_path.display(), start.elapsed().as_secs_f64()));
    lines.extend(loaded.warnings.iter().map(|w| format!("warning: {w}")));
    Ok(ToolOutcome { files, lines })
}
