//! `motus analyze PIPELINE.toml`: markers → IK → ID → SO → JR, and processed EMG against the
//! estimated activations, in one process.

use crate::id::{coordinate_columns, external_loads, frames_in_range, generalized_forces};
use crate::ik::{solve_trial, tasks, BadFrames};
use crate::jr::joint_reactions;
use crate::plot::{svg, Panel};
use crate::so::{frames_bar, ideal_actuators, static_optimization, Prepared};
use anyhow::{anyhow, bail, Context, Result};
use clap::Args;
use motus_analysis::{ActuatorKind, CoordinateTrajectories, IdealActuator, MarkerTask};
use motus_io::setup::{read_force_set, read_ik_setup, AnalyzeSetup, JointReactionSpec, StaticOptimizationSpec};
use motus_io::table::{read_table, write_table, Table};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `motus analyze`.
#[derive(Args, Debug)]
#[command(after_long_help = "PIPELINE (TOML; paths relative to the pipeline file):\n\
  model = \"subject.osim\"\n  results = \"results\"                 # output folder (default: results)\n  time_range = [0.5, 1.5]              # s (default: the whole trial)\n\n\
  [ik]                                 # or: motion = \"ik.mot\" at the top to start from coordinates\n  markers = \"walk.trc\"\n  setup = \"ik_setup.xml\"              # optional: OpenSim IK tasks and weights (default: every marker, weight 1)\n  rename = { \"R.ASIS\" = \"RASI\" }      # trial marker -> model marker\n  bad_frames = \"skip\"                 # frames with < 3 markers: skip, interpolate or fail\n\n\
  [id]\n  external_loads = \"grf.xml\"          # OpenSim ExternalLoads\n  lowpass_hz = 6                       # coordinate filter (negative: none)\n\n\
  [so]\n  force_set = [\"reserves.xml\"]         # OpenSim actuator files added to the model's\n  opensim_pennation = false\n\n\
  [jr]\n  joints = [\"knee_r\"]                  # or [\"ALL\"]\n  on = \"child\"                         # or parent\n  expressed_in = \"child\"               # ground, child, parent or a body\n\n\
  [emg]\n  file = \"emg.anc\"\n  band_hz = [20, 400]                  # band-pass before rectification\n  envelope_hz = 6                      # low-pass of the rectified signal\n  channels = { SOL = \"soleus_r\" }      # EMG channel -> muscle\n\n\
OUTPUT (results): ik.mot, ik_marker_errors.sto, inverse_dynamics.sto, static_optimization_activation.sto,\n  static_optimization_force.sto, joint_reactions.sto, emg_envelopes.sto, emg_correlation.csv (r, p),\n  emg_vs_activation.svg, summary.txt")]
pub struct AnalyzeArgs {
    /// The pipeline file (TOML).
    pipeline: PathBuf,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Pipeline {
    model: PathBuf,
    #[serde(default = "default_results")]
    results: PathBuf,
    time_range: Option<[f64; 2]>,
    motion: Option<PathBuf>,
    ik: Option<IkStage>,
    id: Option<IdStage>,
    so: Option<SoStage>,
    jr: Option<JrStage>,
    emg: Option<EmgStage>,
}

fn default_results() -> PathBuf {
    PathBuf::from("results")
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct IkStage {
    markers: PathBuf,
    setup: Option<PathBuf>,
    #[serde(default)]
    rename: BTreeMap<String, String>,
    #[serde(default)]
    bad_frames: BadFrames,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct IdStage {
    external_loads: Option<PathBuf>,
    lowpass_hz: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SoStage {
    #[serde(default)]
    force_set: Vec<PathBuf>,
    #[serde(default)]
    opensim_pennation: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct JrStage {
    joints: Vec<String>,
    #[serde(default = "child")]
    on: String,
    #[serde(default = "child")]
    expressed_in: String,
}

fn child() -> String {
    "child".into()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EmgStage {
    file: PathBuf,
    #[serde(default = "default_band")]
    band_hz: [f64; 2],
    #[serde(default = "default_envelope")]
    envelope_hz: f64,
    channels: BTreeMap<String, String>,
}

fn default_band() -> [f64; 2] {
    [20.0, 400.0]
}

fn default_envelope() -> f64 {
    6.0
}

/// Renames marker columns `OLD.x/.y/.z` to `NEW.x/.y/.z`.
fn rename_markers(trial: &mut Table, rename: &BTreeMap<String, String>) {
    for label in &mut trial.labels {
        if let Some((name, axis)) = label.rsplit_once('.') {
            if let Some(new) = rename.get(name) {
                *label = format!("{new}.{axis}");
            }
        }
    }
}

/// Runs `motus analyze`.
pub fn run(args: AnalyzeArgs) -> Result<()> {
    let start = Instant::now();
    let text = std::fs::read_to_string(&args.pipeline).with_context(|| format!("reading {}", args.pipeline.display()))?;
    let pipe: Pipeline = toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", args.pipeline.display()))?;
    let dir = args.pipeline.parent().unwrap_or(Path::new(".")).to_path_buf();
    let at = |p: &Path| dir.join(p);
    let results = at(&pipe.results);
    let system = motus_io::load_system(&at(&pipe.model).to_string_lossy()).with_context(|| format!("loading the model {}", at(&pipe.model).display()))?.system;
    let m = &system.model;
    let range = pipe.time_range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
    let mut summary = vec![format!("pipeline {} on model {} ({} muscles)", args.pipeline.display(), m.name, system.muscles.len())];
    let mut outputs: Vec<(PathBuf, Table)> = vec![];

    let (motion, motion_path) = match (&pipe.ik, &pipe.motion) {
        (Some(ik), None) => {
            let path = at(&ik.markers);
            let mut trial = read_table(&path)?;
            rename_markers(&mut trial, &ik.rename);
            let (markers, coordinates, unused) = match &ik.setup {
                Some(s) => tasks(&system, &read_ik_setup(&at(s))?, &trial, &at(s))?,
                None => {
                    let markers = (0..m.markers.len()).filter(|&k| trial.column(&format!("{}.x", m.markers[k].name)).is_some()).map(|marker| MarkerTask { marker, weight: 1.0 }).collect();
                    (markers, vec![], vec![])
                }
            };
            let t0 = Instant::now();
            let solution = solve_trial(&system, markers, coordinates, &trial, range, ik.bad_frames, &path)?;
            summary.push(format!(
                "IK: {} frames in {:.3} s, marker RMS mean {:.1} mm, largest marker error {:.1} mm{}",
                solution.motion.nrows(),
                t0.elapsed().as_secs_f64(),
                1e3 * solution.mean_rms,
                1e3 * solution.max_error,
                if unused.is_empty() { String::new() } else { format!("; unused tasks: {}", unused.join(", ")) }
            ));
            if !solution.bad_frames.is_empty() {
                summary.push(format!("IK: {} frames with fewer than three observed markers ({:?}): t = {:?} s", solution.bad_frames.len(), ik.bad_frames, solution.bad_frames));
            }
            outputs.push((results.join("ik_marker_errors.sto"), solution.errors));
            outputs.push((results.join("ik.mot"), solution.motion.clone()));
            (solution.motion, path)
        }
        (None, Some(mot)) => (read_table(&at(mot))?, at(mot)),
        _ => bail!("{}: give either [ik] or motion = \"FILE\"", args.pipeline.display()),
    };

    let id_stage = pipe.id.unwrap_or_default();
    let lowpass = match id_stage.lowpass_hz {
        Some(f) if f <= 0.0 => None,
        Some(f) => Some(f),
        None => Some(6.0),
    };
    let columns = coordinate_columns(m, &motion, &motion_path)?;
    let traj = CoordinateTrajectories::new(m, &motion.time, &columns, lowpass).map_err(|e| anyhow!("{}: {e}", motion_path.display()))?;
    let loads = match &id_stage.external_loads {
        Some(p) => external_loads(m, &at(p))?,
        None => vec![],
    };
    let frames: Vec<f64> = traj.times()[frames_in_range(traj.times(), range)].to_vec();
    let t0 = Instant::now();
    let bar = frames_bar(frames.len(), "ID");
    let id_table = generalized_forces(&system, &traj, &loads, &frames, &bar);
    bar.finish_and_clear();
    summary.push(format!(
        "ID: {} frames {:.3}-{:.3} s in {:.3} s, {} external loads, filter {:?} Hz",
        frames.len(),
        frames[0],
        frames[frames.len() - 1],
        t0.elapsed().as_secs_f64(),
        loads.len(),
        lowpass
    ));
    outputs.push((results.join("inverse_dynamics.sto"), id_table));

    let mut activations = None;
    if let Some(so) = &pipe.so {
        let mut actuators: Vec<IdealActuator> = system
            .actuators
            .iter()
            .map(|a| IdealActuator { name: a.name.clone(), kind: ActuatorKind::Coordinate(a.coordinate), optimal_force: a.optimal_force, control_range: a.control_range })
            .collect();
        for f in &so.force_set {
            let (specs, _) = read_force_set(&at(f))?;
            actuators.extend(ideal_actuators(&system, &specs, &at(f))?);
        }
        let mut so_traj = traj.clone();
        so_traj.respline_speeds().map_err(|e| anyhow!("{}: {e}", motion_path.display()))?;
        let setup = AnalyzeSetup {
            name: "pipeline".into(),
            model_file: None,
            force_set_files: vec![],
            replace_force_set: false,
            results_directory: results.clone(),
            time_range: range,
            coordinates_file: motion_path.clone(),
            lowpass_cutoff_hz: lowpass,
            external_loads_file: None,
            static_optimization: Some(StaticOptimizationSpec {
                activation_exponent: 2.0,
                use_muscle_physiology: true,
                use_model_force_set: true,
                time_range: range,
                step_interval: 1,
            }),
            joint_reaction: None,
        };
        let prepared = Prepared { setup, system: system.clone(), actuators, trajectories: so_traj, loads: loads.clone(), coordinates_path: motion_path.clone(), unsupported: vec![] };
        let t0 = Instant::now();
        let bar = frames_bar(frames.len(), "SO");
        let (act, force) = static_optimization(&prepared, &frames, so.opensim_pennation, &bar)?;
        bar.finish_and_clear();
        let so_time = t0.elapsed().as_secs_f64();
        let nm = system.muscles.len();
        let peak = (0..force.nrows()).flat_map(|r| force.row(r)[nm..].iter().map(|x| x.abs())).fold(0.0, f64::max);
        summary.push(format!(
            "SO: {} muscles, {} actuators, {:.3} ms per frame, largest actuator force {:.2}",
            nm,
            prepared.actuators.len(),
            1e3 * so_time / frames.len() as f64,
            peak
        ));
        if let Some(jr) = &pipe.jr {
            let spec = JointReactionSpec { forces_file: None, joint_names: jr.joints.clone(), apply_on_bodies: vec![jr.on.clone()], express_in_frame: vec![jr.expressed_in.clone()], time_range: range };
            let bar = frames_bar(frames.len(), "JR");
            let (table, _) = joint_reactions(&prepared, &spec, &force, &frames, &bar)?;
            bar.finish_and_clear();
            summary.push(format!("JR: {} joints", table.ncols() / 9));
            outputs.push((results.join("joint_reactions.sto"), table));
        }
        outputs.push((results.join("static_optimization_force.sto"), force));
        outputs.push((results.join("static_optimization_activation.sto"), act.clone()));
        activations = Some(act);
    } else if pipe.jr.is_some() {
        bail!("{}: [jr] needs the muscle forces of [so]", args.pipeline.display());
    }

    if let Some(emg) = &pipe.emg {
        let act = activations.as_ref().ok_or_else(|| anyhow!("{}: [emg] compares with the activations of [so]", args.pipeline.display()))?;
        let (table, envelopes, panels, lines) = emg_comparison(emg, &at(&emg.file), act)?;
        summary.extend(lines);
        outputs.push((results.join("emg_envelopes.sto"), envelopes));
        std::fs::create_dir_all(&results).with_context(|| format!("creating {}", results.display()))?;
        motus_io::atomic::write_atomic(&results.join("emg_correlation.csv"), table.as_bytes())?;
        let plot = svg("Processed EMG (normalized envelope) and static-optimization activation", "s", &panels, 3);
        motus_io::atomic::write_atomic(&results.join("emg_vs_activation.svg"), plot.as_bytes())?;
    }

    std::fs::create_dir_all(&results).with_context(|| format!("creating {}", results.display()))?;
    for (path, table) in &outputs {
        write_table(table, path)?;
    }
    summary.push(format!("total {:.3} s; results in {}", start.elapsed().as_secs_f64(), results.display()));
    let text = summary.join("\n") + "\n";
    motus_io::atomic::write_atomic(&results.join("summary.txt"), text.as_bytes())?;
    print!("{text}");
    Ok(())
}

/// Seed 002 §2.8: band-pass, full-wave rectification, low-pass envelope, normalization to the
/// trial maximum, then Pearson r (two-sided p) against each muscle's activation at the
/// analysis frames. Returns the CSV table, the envelopes at the frames, plot panels and
/// summary lines.
fn emg_comparison(emg: &EmgStage, path: &Path, act: &Table) -> Result<(String, Table, Vec<Panel>, Vec<String>)> {
    let raw = read_table(path)?;
    if raw.nrows() < 16 {
        bail!("{}: {} rows are too few for EMG processing", path.display(), raw.nrows());
    }
    let fs = (raw.nrows() - 1) as f64 / (raw.time[raw.nrows() - 1] - raw.time[0]);
    let mut csv = String::from("muscle,channel,r,p,n\n");
    let mut envelopes = Table::new("EMG linear envelopes (normalized to the trial maximum)", emg.channels.keys().cloned().collect());
    envelopes.in_degrees = Some(false);
    let mut columns = vec![];
    let mut panels = vec![];
    let mut lines = vec![];
    for (channel, muscle) in &emg.channels {
        let c = raw.column(channel).ok_or_else(|| anyhow!("{}: no EMG channel '{channel}' (channels: {})", path.display(), raw.labels.join(", ")))?;
        let a = act.column(muscle).ok_or_else(|| anyhow!("[emg] channel {channel}: '{muscle}' is not a muscle of the model"))?;
        let signal = raw.column_values(c);
        if let Some(r) = signal.iter().position(|x| !x.is_finite()) {
            bail!("{}: row {}, channel {channel}: not a number", path.display(), r + 1);
        }
        let envelope = motus_signal::linear_envelope(&signal, fs, (emg.band_hz[0], emg.band_hz[1]), emg.envelope_hz).map_err(|e| anyhow!("{}: channel {channel}: {e}", path.display()))?;
        let peak = envelope.iter().fold(0.0f64, |m, x| m.max(*x));
        let normalized = motus_signal::normalize(&envelope, if peak > 0.0 { peak } else { 1.0 });
        let at_frames = motus_signal::resample_linear(&raw.time, &normalized, &act.time);
        let activation = act.column_values(a);
        let corr = motus_signal::pearson(&at_frames, &activation);
        let (r, p, n) = corr.map_or((f64::NAN, f64::NAN, act.nrows()), |c| (c.r, c.p, c.n));
        csv.push_str(&format!("{muscle},{channel},{r:.4},{p:.3e},{n}\n"));
        lines.push(format!("EMG {channel} vs {muscle}: r = {r:.3}, p = {p:.2e} (n = {n})"));
        let peak_a = activation.iter().fold(0.0f64, |m, x| m.max(*x));
        panels.push(Panel {
            title: format!("{channel} / {muscle}  r = {r:.2}"),
            curves: vec![
                ("EMG envelope".into(), "#1f77b4", act.time.iter().copied().zip(at_frames.iter().copied()).collect()),
                ("activation / max".into(), "#d62728", act.time.iter().copied().zip(activation.iter().map(|x| x / peak_a.max(1e-12))).collect()),
            ],
        });
        columns.push(at_frames);
    }
    for (r, t) in act.time.iter().enumerate() {
        let row: Vec<f64> = columns.iter().map(|c| c[r]).collect();
        envelopes.push_row(*t, &row);
    }
    Ok((csv, envelopes, panels, lines))
}
