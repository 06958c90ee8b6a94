//! A whole gait-lab pipeline in one process (`motus analyze PIPELINE.toml`): markers → IK →
//! ID → static optimization → joint reactions, and processed EMG against the estimated
//! activations (Rusta et al. 2023 §2.8: band-pass, rectification, low-pass envelope, Pearson
//! r with p-values).

use crate::tools::id_tool::generalized_forces;
use crate::tools::ik_tool::{solve_trial, tasks, times_text, BadFrames};
use crate::tools::inputs::{coordinate_columns, external_loads, frames_in_range, ideal_actuators, Prepared};
use crate::tools::jr_tool::joint_reactions;
use crate::tools::so_tool::{largest_actuator_force, static_optimization};
use crate::{ActuatorKind, CoordinateTrajectories, IdealActuator, MarkerTask};
use anyhow::{anyhow, bail, Context, Result};
use motus_core::{Cancel, Progress};
use motus_io::plot::{svg, Panel};
use motus_io::results::{write_results, ResultFile};
use motus_io::setup::{read_force_set, read_ik_setup, AnalyzeSetup, JointReactionSpec, StaticOptimizationSpec};
use motus_io::table::{read_table, Table};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The pipeline file (TOML; paths relative to it).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineSpec {
    /// The model file.
    pub model: PathBuf,
    /// The results folder (default `results`).
    #[serde(default = "default_results")]
    pub results: PathBuf,
    /// Time range (s); the whole trial by default.
    pub time_range: Option<[f64; 2]>,
    /// Start from coordinates instead of markers.
    pub motion: Option<PathBuf>,
    /// Inverse kinematics.
    pub ik: Option<IkStage>,
    /// Inverse dynamics.
    pub id: Option<IdStage>,
    /// Static optimization.
    pub so: Option<SoStage>,
    /// Joint reactions (after static optimization).
    pub jr: Option<JrStage>,
    /// EMG against the activations (after static optimization).
    pub emg: Option<EmgStage>,
}

fn default_results() -> PathBuf {
    PathBuf::from("results")
}

/// Inverse kinematics from a marker trial.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IkStage {
    /// The marker file (.trc).
    pub markers: PathBuf,
    /// An OpenSim IK setup for tasks and weights (default: every marker, weight 1).
    pub setup: Option<PathBuf>,
    /// Trial marker → model marker.
    #[serde(default)]
    pub rename: BTreeMap<String, String>,
    /// Frames with fewer than three markers.
    #[serde(default)]
    pub bad_frames: BadFrames,
}

/// Inverse dynamics.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct IdStage {
    /// An OpenSim ExternalLoads file.
    pub external_loads: Option<PathBuf>,
    /// Coordinate low-pass cut-off (Hz; negative for none; default 6).
    pub lowpass_hz: Option<f64>,
}

/// Static optimization.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoStage {
    /// OpenSim actuator files added to the model's.
    #[serde(default)]
    pub force_set: Vec<PathBuf>,
    /// OpenSim 4.6's Millard pennation (see `motus so --help`).
    #[serde(default)]
    pub opensim_pennation: bool,
}

/// Joint reactions.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JrStage {
    /// Joint names, or `["ALL"]`.
    pub joints: Vec<String>,
    /// `child` or `parent`.
    #[serde(default = "child")]
    pub on: String,
    /// `ground`, `child`, `parent` or a body.
    #[serde(default = "child")]
    pub expressed_in: String,
}

fn child() -> String {
    "child".into()
}

/// EMG processing and comparison.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmgStage {
    /// The EMG file (.anc, .sto, .csv).
    pub file: PathBuf,
    /// Band-pass before rectification (Hz).
    #[serde(default = "default_band")]
    pub band_hz: [f64; 2],
    /// Low-pass of the rectified signal (Hz).
    #[serde(default = "default_envelope")]
    pub envelope_hz: f64,
    /// EMG channel → muscle.
    pub channels: BTreeMap<String, String>,
}

fn default_band() -> [f64; 2] {
    [20.0, 400.0]
}

fn default_envelope() -> f64 {
    6.0
}

/// A pipeline read from its file.
#[derive(Debug, Clone)]
pub struct Pipeline {
    /// What to run.
    pub spec: PipelineSpec,
    /// The folder relative paths start from.
    pub dir: PathBuf,
    /// How messages name the pipeline (its file).
    pub label: String,
    /// The name OpenSim-style result files start with (the file's stem).
    pub name: String,
}

/// What a pipeline produced.
#[derive(Debug, Clone)]
pub struct PipelineOutcome {
    /// Result files, by name in the results folder.
    pub files: Vec<(String, ResultFile)>,
    /// The summary, one line each.
    pub summary: Vec<String>,
    /// Wall time of each stage (s).
    pub stage_times: Vec<(String, f64)>,
    /// The results folder.
    pub results: PathBuf,
}

impl PipelineOutcome {
    /// Writes every file into the results folder; returns the paths.
    pub fn write(&self) -> Result<Vec<PathBuf>> {
        Ok(write_results(&self.results, &self.files)?)
    }

    /// The table named `name`, if the pipeline made it.
    pub fn table(&self, name: &str) -> Option<&Table> {
        self.files.iter().find(|(n, _)| n == name).and_then(|(_, f)| match f {
            ResultFile::Table(t) => Some(t),
            ResultFile::Text(_) => None,
        })
    }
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

/// A time in seconds with three decimals, without a sign on a rounded zero.
fn seconds(t: f64) -> String {
    motus_core::format::fixed(t, 3)
}

impl Pipeline {
    /// Reads a pipeline file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let spec: PipelineSpec = toml::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "pipeline".into());
        Ok(Self { spec, dir: path.parent().unwrap_or(Path::new(".")).to_path_buf(), label: path.display().to_string(), name })
    }

    /// The results folder.
    pub fn results(&self) -> PathBuf {
        self.dir.join(&self.spec.results)
    }

    /// Runs every stage; nothing is written (see [`PipelineOutcome::write`]).
    pub fn run(&self, progress: &mut dyn Progress, cancel: &Cancel) -> Result<PipelineOutcome> {
        let start = Instant::now();
        let pipe = &self.spec;
        let dir = &self.dir;
        let at = |p: &Path| dir.join(p);
        let results = self.results();
        let system = motus_io::load_system(&at(&pipe.model).to_string_lossy()).with_context(|| format!("loading the model {}", at(&pipe.model).display()))?.system;
        let m = &system.model;
        let range = pipe.time_range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        let mut summary = vec![format!("pipeline {} on model {} ({} muscles)", self.label, m.name, system.muscles.len())];
        let mut outputs: Vec<(String, ResultFile)> = vec![];
        let mut stage_times = vec![];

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
                let solution = solve_trial(&system, markers, coordinates, &trial, range, ik.bad_frames, &path, progress, cancel)?;
                stage_times.push(("IK".to_string(), t0.elapsed().as_secs_f64()));
                summary.push(format!(
                    "IK: {} frames in {:.3} s, marker RMS mean {:.1} mm, largest marker error {:.1} mm{}",
                    solution.motion.nrows(),
                    t0.elapsed().as_secs_f64(),
                    1e3 * solution.mean_rms,
                    1e3 * solution.max_error,
                    if unused.is_empty() { String::new() } else { format!("; unused tasks: {}", unused.join(", ")) }
                ));
                if !solution.bad_frames.is_empty() {
                    let verb = if ik.bad_frames == BadFrames::Skip { "skipped" } else { "interpolated" };
                    summary.push(format!("IK: {} frames with fewer than three observed markers, {verb}: {}", solution.bad_frames.len(), times_text(&solution.bad_frames)));
                }
                outputs.push(("ik.mot".into(), ResultFile::Table(solution.motion.clone())));
                outputs.push(("ik_marker_errors.sto".into(), ResultFile::Table(solution.errors)));
                (solution.motion, path)
            }
            (None, Some(mot)) => (read_table(&at(mot))?, at(mot)),
            _ => bail!("{}: give either [ik] or motion = \"FILE\"", self.label),
        };

        let id_stage = pipe.id.clone().unwrap_or_default();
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
        if frames.is_empty() {
            bail!("{}: no frames in the time range", self.label);
        }
        let t0 = Instant::now();
        let id_table = generalized_forces(&system, &traj, &loads, &frames, progress, cancel)?;
        stage_times.push(("ID".to_string(), t0.elapsed().as_secs_f64()));
        summary.push(format!(
            "ID: {} frames, {} to {} s, in {:.3} s, {} external loads, {}",
            frames.len(),
            seconds(frames[0]),
            seconds(frames[frames.len() - 1]),
            t0.elapsed().as_secs_f64(),
            loads.len(),
            lowpass.map_or_else(|| "coordinates unfiltered".to_string(), |f| format!("coordinates low-pass filtered at {f} Hz"))
        ));
        outputs.push(("inverse_dynamics.sto".into(), ResultFile::Table(id_table)));

        let mut activations = None;
        if let Some(so) = &pipe.so {
            let mut jr_table = None;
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
            let (act, force) = static_optimization(&prepared, &frames, so.opensim_pennation, progress, cancel)?;
            let so_time = t0.elapsed().as_secs_f64();
            stage_times.push(("SO".to_string(), so_time));
            let nm = system.muscles.len();
            summary.push(format!(
                "SO: {} muscles, {} actuators, {:.3} ms per frame, largest actuator force {}",
                nm,
                prepared.actuators.len(),
                1e3 * so_time / frames.len() as f64,
                largest_actuator_force(&prepared, &force)
            ));
            if let Some(jr) = &pipe.jr {
                let spec = JointReactionSpec { forces_file: None, joint_names: jr.joints.clone(), apply_on_bodies: vec![jr.on.clone()], express_in_frame: vec![jr.expressed_in.clone()], time_range: range, step_interval: 1 };
                let t0 = Instant::now();
                let (table, _) = joint_reactions(&prepared, &spec, &force, &frames, progress, cancel)?;
                stage_times.push(("JR".to_string(), t0.elapsed().as_secs_f64()));
                summary.push(format!("JR: {} joints", table.ncols() / 9));
                jr_table = Some(table);
            }
            outputs.push((format!("{}_StaticOptimization_activation.sto", self.name), ResultFile::Table(act.clone())));
            outputs.push((format!("{}_StaticOptimization_force.sto", self.name), ResultFile::Table(force)));
            if let Some(table) = jr_table {
                outputs.push((format!("{}_JointReaction_ReactionLoads.sto", self.name), ResultFile::Table(table)));
            }
            activations = Some(act);
        } else if pipe.jr.is_some() {
            bail!("{}: [jr] needs the muscle forces of [so]", self.label);
        }

        if let Some(emg) = &pipe.emg {
            let act = activations.as_ref().ok_or_else(|| anyhow!("{}: [emg] compares with the activations of [so]", self.label))?;
            let (table, envelopes, panels, lines) = emg_comparison(emg, &at(&emg.file), act)?;
            summary.extend(lines);
            outputs.push(("emg_envelopes.sto".into(), ResultFile::Table(envelopes)));
            outputs.push(("emg_correlation.csv".into(), ResultFile::Text(table)));
            let plot = svg("Processed EMG (normalized envelope) and static-optimization activation", "time (s)", &panels, 3);
            outputs.push(("emg_vs_activation.svg".into(), ResultFile::Text(plot)));
        }
        summary.push(format!("total {:.3} s; results in {}", start.elapsed().as_secs_f64(), results.display()));
        let times: String = stage_times.iter().map(|(n, t)| format!("{n},{t:.6}\n")).collect();
        outputs.push(("stage_times.csv".into(), ResultFile::Text(format!("stage,seconds\n{times}"))));
        outputs.push(("summary.txt".into(), ResultFile::Text(summary.join("\n") + "\n")));
        Ok(PipelineOutcome { files: outputs, summary, stage_times, results })
    }
}

/// Rusta et al. 2023 §2.8: band-pass, full-wave rectification, low-pass envelope, normalization to the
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
