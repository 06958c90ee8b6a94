//! OpenSim's JointReaction (an AnalyzeTool analysis): the loads each requested joint
//! transmits under given muscle and actuator forces, external loads and gravity.

use super::outcome::{tick, ToolOutcome};
use super::so_tool::AnalyzeOverrides;
use super::inputs::{analysis_frames, prepare, Prepared};
use crate::{ExpressedIn, JointReactions, ReactionRequest};
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, Progress};
use motus_io::results::ResultFile;
use motus_io::setup::JointReactionSpec;
use motus_io::table::{read_table, Table};
use std::path::{Path, PathBuf};

/// The requests of a JointReaction spec, with their labels.
fn requests(p: &Prepared, spec: &JointReactionSpec) -> Result<Vec<(ReactionRequest, String)>> {
    let m = &p.system.model;
    let joints: Vec<usize> = if spec.joint_names.is_empty() || spec.joint_names.iter().any(|j| j.eq_ignore_ascii_case("all")) {
        (0..m.nbodies()).collect()
    } else {
        spec.joint_names
            .iter()
            .map(|j| m.joints.iter().position(|k| &k.name == j).ok_or_else(|| anyhow!("JointReaction: joint '{j}' is not in model '{}'", m.name)))
            .collect::<Result<_>>()?
    };
    let pick = |list: &[String], i: usize, default: &str| -> String {
        match list.len() {
            0 => default.to_string(),
            1 => list[0].clone(),
            _ => list.get(i).cloned().unwrap_or_else(|| default.to_string()),
        }
    };
    let body_name = |b: Option<usize>| b.map_or_else(|| "ground".to_string(), |b| m.bodies[b].name.clone());
    joints
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let parent = m.bodies[c].parent;
            let on = pick(&spec.apply_on_bodies, i, "child");
            let on_child = match on.as_str() {
                "child" => true,
                "parent" => false,
                name if name == m.bodies[c].name => true,
                name if name == body_name(parent) => false,
                other => bail!("JointReaction: apply_on_bodies '{other}' is neither child nor parent of joint '{}'", m.joints[c].name),
            };
            let frame = pick(&spec.express_in_frame, i, "ground");
            let expressed_in = match frame.as_str() {
                "ground" => ExpressedIn::Ground,
                "child" => ExpressedIn::Body(c),
                "parent" => parent.map_or(ExpressedIn::Ground, ExpressedIn::Body),
                name => ExpressedIn::Body(m.body_id(name).ok_or_else(|| anyhow!("JointReaction: express_in_frame '{name}' is not a body"))?),
            };
            let loaded = if on_child { body_name(Some(c)) } else { body_name(parent) };
            let frame_name = match expressed_in {
                ExpressedIn::Ground => "ground".to_string(),
                ExpressedIn::Body(b) => m.bodies[b].name.clone(),
            };
            Ok((ReactionRequest { joint: c, on_child, expressed_in }, format!("{}_on_{loaded}_in_{frame_name}", m.joints[c].name)))
        })
        .collect()
}

/// Linear interpolation of every column of `t` at time `x` (held at the ends).
fn row_at(t: &Table, x: f64, out: &mut [f64]) {
    let n = t.nrows();
    let i = t.time.partition_point(|&v| v <= x).clamp(1, n.max(2) - 1);
    if n == 1 {
        out.copy_from_slice(t.row(0));
        return;
    }
    let (t0, t1) = (t.time[i - 1], t.time[i]);
    let w = ((x - t0) / (t1 - t0)).clamp(0.0, 1.0);
    for (c, o) in out.iter_mut().enumerate() {
        *o = t.row(i - 1)[c] * (1.0 - w) + t.row(i)[c] * w;
    }
}

/// Joint reactions over `frames`, OpenSim's layout; also the actuator names missing from the
/// forces file (taken as zero).
pub fn joint_reactions(p: &Prepared, spec: &JointReactionSpec, forces: &Table, frames: &[f64], progress: &mut dyn Progress, cancel: &Cancel) -> Result<(Table, Vec<String>)> {
    let m = &p.system.model;
    let reqs = requests(p, spec)?;
    let labels: Vec<String> =
        reqs.iter().flat_map(|(_, l)| ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"].map(|s| format!("{l}_{s}"))).collect();
    let mut out = Table::new("Joint Reaction Loads", labels);
    out.in_degrees = Some(false);
    let names: Vec<&str> = p.system.muscles.iter().map(|mu| mu.name.as_str()).chain(p.actuators.iter().map(|a| a.name.as_str())).collect();
    let columns: Vec<Option<usize>> = names.iter().map(|n| forces.column(n)).collect();
    let missing: Vec<String> = names.iter().zip(&columns).filter(|(_, c)| c.is_none()).map(|(n, _)| n.to_string()).collect();
    let request_list: Vec<ReactionRequest> = reqs.iter().map(|(r, _)| *r).collect();
    let mut jr = JointReactions::new(&p.system);
    let (mut q, mut v, mut a) = (m.default_q(), vec![0.0; m.nv], vec![0.0; m.nv]);
    let mut row = vec![0.0; forces.ncols()];
    let nm = p.system.muscles.len();
    let mut values = vec![0.0; names.len()];
    let mut line = Vec::with_capacity(9 * reqs.len());
    progress.stage("JR", frames.len() as u64, "frames");
    for (done, &t) in frames.iter().enumerate() {
        p.trajectories.state(t, &mut q, &mut v, &mut a);
        p.system.apply_coupler_motion(&mut q, &mut v, &mut a);
        row_at(forces, t, &mut row);
        for (x, c) in values.iter_mut().zip(&columns) {
            *x = c.map_or(0.0, |c| row[c]);
        }
        let loads: Vec<_> = p.loads.iter().map(|l| l.at(t)).collect();
        let reactions = jr.solve(&p.system, &p.actuators, &q, &v, &values[..nm], &values[nm..], &loads, &request_list).map_err(|e| anyhow!("joint reactions at t = {t} s: {e}"))?;
        line.clear();
        for r in &reactions {
            line.extend(r.force.iter().chain(r.moment.iter()).chain(r.point.iter()));
        }
        out.push_row(t, &line);
        tick(progress, cancel, done as u64 + 1, t)?;
    }
    progress.finish();
    Ok((out, missing))
}


/// Runs an AnalyzeTool setup's JointReaction with the forces of `forces` (or the
/// analysis's `forces_file`): `NAME_JointReaction_ReactionLoads.sto` in the results folder.
pub fn joint_reaction_tool(setup_path: &Path, overrides: &AnalyzeOverrides, forces: Option<&Path>, progress: &mut dyn Progress, cancel: &Cancel) -> Result<ToolOutcome> {
    let start = std::time::Instant::now();
    let p = prepare(setup_path, overrides.model.as_deref(), overrides.coordinates.as_deref())?;
    let spec = p.setup.joint_reaction.clone().ok_or_else(|| anyhow!("{}: no JointReaction analysis that is on", setup_path.display()))?;
    let forces_path = forces.map(Path::to_path_buf).or(spec.forces_file.clone()).ok_or_else(|| anyhow!("{}: the JointReaction has no forces_file; give one", setup_path.display()))?;
    let table = read_table(&forces_path).with_context(|| "reading the actuator forces")?;
    if table.nrows() == 0 {
        bail!("{}: no rows", forces_path.display());
    }
    let frames = analysis_frames(&p, spec.time_range, spec.step_interval);
    let dir = overrides.results.clone().unwrap_or(p.setup.results_directory.clone());
    motus_io::results::check_folder(&dir)?;
    let (reactions, missing) = joint_reactions(&p, &spec, &table, &frames, progress, cancel)?;
    let mut lines = vec![format!(
        "JR of {} on {}: {} reactions, {} frames in {:.3} s",
        p.system.model.name,
        p.coordinates_path.display(),
        reactions.ncols() / 9,
        frames.len(),
        start.elapsed().as_secs_f64()
    )];
    lines.extend(p.system.model.warnings.iter().map(|w| format!("warning: {w}")));
    if !missing.is_empty() {
        lines.push(format!("not in {}, taken as zero: {}", forces_path.display(), missing.join(", ")));
    }
    let path: PathBuf = dir.join(format!("{}_JointReaction_ReactionLoads.sto", p.setup.name));
    Ok(ToolOutcome { files: vec![(path, ResultFile::Table(reactions))], lines })
}
