//! OpenSim tool setup files, read unchanged: paths are resolved against the setup file's
//! folder (and its `results_directory` / `input_directory` where given), as OpenSim does.

use crate::IoError;
use roxmltree::{Document, Node};
use std::path::{Path, PathBuf};

/// A marker task of an IK task set.
#[derive(Debug, Clone, PartialEq)]
pub struct IkMarkerTask {
    /// Marker name.
    pub name: String,
    /// Whether it is used.
    pub apply: bool,
    /// Weight.
    pub weight: f64,
}

/// Where a coordinate task's target comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum CoordinateValue {
    /// The coordinate's default value.
    Default,
    /// A fixed value in the coordinate's internal unit (rad or m): OpenSim's IK and marker
    /// placer use `<value>` as it is, without converting degrees.
    Manual(f64),
    /// The coordinate file's column.
    FromFile,
}

/// A coordinate task of an IK task set.
#[derive(Debug, Clone, PartialEq)]
pub struct IkCoordinateTask {
    /// Coordinate name.
    pub name: String,
    /// Whether it is used.
    pub apply: bool,
    /// Weight.
    pub weight: f64,
    /// Target.
    pub value: CoordinateValue,
}

/// An `InverseKinematicsTool` setup.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSetup {
    /// The tool's name, the prefix of its report files (`NAME_ik_marker_errors.sto`).
    pub name: String,
    /// Where the reports go (`results_directory`, from the setup's folder).
    pub results_directory: PathBuf,
    /// Whether to write the marker errors (`report_errors`, on by default).
    pub report_errors: bool,
    /// Whether to write the model's marker positions (`report_marker_locations`).
    pub report_marker_locations: bool,
    /// Model file.
    pub model_file: Option<PathBuf>,
    /// Marker file (`.trc`).
    pub marker_file: PathBuf,
    /// Coordinate file, when given.
    pub coordinate_file: Option<PathBuf>,
    /// Time range (s).
    pub time_range: [f64; 2],
    /// Output motion file, resolved from the setup's folder (as OpenSim does, so that
    /// `./results/walk.mot` next to `results_directory` `./results` is one folder).
    pub output_motion_file: PathBuf,
    /// Solver accuracy.
    pub accuracy: f64,
    /// Marker tasks.
    pub marker_tasks: Vec<IkMarkerTask>,
    /// Coordinate tasks.
    pub coordinate_tasks: Vec<IkCoordinateTask>,
}

pub(crate) fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(tag))
}

pub(crate) fn objects<'a, 'i>(set: Node<'a, 'i>) -> Vec<Node<'a, 'i>> {
    set.children().filter(|c| c.has_tag_name("objects")).flat_map(|o| o.children().filter(|c| c.is_element())).collect()
}

pub(crate) fn text<'a>(n: Node<'a, '_>, tag: &str) -> Option<&'a str> {
    n.children().find(|c| c.has_tag_name(tag)).and_then(|c| c.text()).map(str::trim).filter(|t| !t.is_empty() && *t != "Unassigned")
}

pub(crate) fn read_source(path: &Path) -> Result<String, IoError> {
    std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })
}

/// Parses `source` (the text of `path`), finds its first `<tag>` element and hands it to `f`
/// with an error builder that names the file and line.
pub(crate) fn parse_tool<T>(path: &Path, source: &str, tag: &str, f: impl FnOnce(Node, &dyn Fn(Node, String) -> IoError) -> Result<T, IoError>) -> Result<T, IoError> {
    let source = crate::xml::scoped_names(source);
    let doc = crate::xml::parse(path, &source)?;
    let err = |n: Node, message: String| node_error(path, &doc, n, message);
    let Some(tool) = doc.descendants().find(|n| n.has_tag_name(tag)) else {
        return Err(err(doc.root_element(), format!("expected <{tag}>")));
    };
    f(tool, &err)
}

fn node_error(path: &Path, doc: &Document, n: Node, message: String) -> IoError {
    IoError::Parse { path: path.to_path_buf(), line: Some(doc.text_pos_at(n.range().start).row as usize), message }
}

pub(crate) fn time_range(tool: Node, err: &dyn Fn(Node, String) -> IoError) -> Result<[f64; 2], IoError> {
    let range = text(tool, "time_range").unwrap_or("-inf inf");
    let bounds: Vec<f64> = range
        .split_whitespace()
        .map(|v| match v.to_ascii_lowercase().as_str() {
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            _ => v.parse::<f64>(),
        })
        .collect::<Result<_, _>>()
        .map_err(|_| err(tool, format!("<time_range> '{range}' must be two numbers")))?;
    match bounds.as_slice() {
        [t0, t1] if t0 <= t1 => Ok([*t0, *t1]),
        _ => Err(err(tool, format!("<time_range> '{range}' must be two increasing numbers"))),
    }
}

/// The marker and coordinate tasks of the `IKTaskSet` inside `tool` (IK and MarkerPlacer);
/// weights must be finite and ≥ 0, as OpenSim requires.
pub(crate) fn ik_task_set(tool: Node, err: &dyn Fn(Node, String) -> IoError) -> Result<(Vec<IkMarkerTask>, Vec<IkCoordinateTask>), IoError> {
    let flag = |n: Node, tag: &str| text(n, tag).is_none_or(|t| t == "true" || t == "1");
    let weight = |n: Node| -> Result<f64, IoError> {
        let w = number_or(n, "weight", 1.0, err)?;
        if w.is_finite() && w >= 0.0 {
            Ok(w)
        } else {
            Err(err(n, format!("<weight> {w} must be a finite number ≥ 0 (OpenSim's IK refuses it too)")))
        }
    };
    let mut marker_tasks = vec![];
    let mut coordinate_tasks = vec![];
    if let Some(set) = tool.descendants().find(|n| n.has_tag_name("IKTaskSet")) {
        let objects = set.descendants().filter(|n| n.has_tag_name("objects")).flat_map(|o| o.children().filter(|c| c.is_element()));
        if let Some(t) = objects.clone().find(|t| !matches!(t.tag_name().name(), "IKMarkerTask" | "IKCoordinateTask")) {
            return Err(err(t, format!("<{}> is not a task type: expected <IKMarkerTask> or <IKCoordinateTask>", crate::xml::display_name(t.tag_name().name()))));
        }
        for t in set.descendants().filter(|n| n.has_tag_name("IKMarkerTask")) {
            let name = t.attribute("name").ok_or_else(|| err(t, "IKMarkerTask without a name".into()))?.to_string();
            marker_tasks.push(IkMarkerTask { name, apply: flag(t, "apply"), weight: weight(t)? });
        }
        for t in set.descendants().filter(|n| n.has_tag_name("IKCoordinateTask")) {
            let name = t.attribute("name").ok_or_else(|| err(t, "IKCoordinateTask without a name".into()))?.to_string();
            let value = match text(t, "value_type").unwrap_or("default_value") {
                "default_value" => CoordinateValue::Default,
                "manual_value" => CoordinateValue::Manual(number_or(t, "value", 0.0, err)?),
                "from_file" => CoordinateValue::FromFile,
                other => return Err(err(t, format!("value_type '{other}' must be default_value, manual_value or from_file"))),
            };
            coordinate_tasks.push(IkCoordinateTask { name, apply: flag(t, "apply"), weight: weight(t)?, value });
        }
    }
    Ok((marker_tasks, coordinate_tasks))
}

/// Reads an `InverseKinematicsTool` setup file.
pub fn read_ik_setup(path: &Path) -> Result<IkSetup, IoError> {
    parse_ik_setup(&read_source(path)?, path)
}

/// Parses the text of an `InverseKinematicsTool` setup; `path` names it in errors and anchors its relative paths.
pub fn parse_ik_setup(source: &str, path: &Path) -> Result<IkSetup, IoError> {
    parse_tool(path, source, "InverseKinematicsTool", |tool, err| {
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let input = text(tool, "input_directory").map(|d| dir.join(d)).unwrap_or_else(|| dir.clone());
        let results = text(tool, "results_directory").map(|d| dir.join(d)).unwrap_or_else(|| dir.clone());
        let number = |n: Node, tag: &str, default: f64| -> Result<f64, IoError> {
            match text(n, tag) {
                None => Ok(default),
                Some(t) if t.eq_ignore_ascii_case("inf") => Ok(f64::INFINITY),
                Some(t) => t.parse().map_err(|_| err(n, format!("<{tag}> '{t}' is not a number"))),
            }
        };
        let marker_file = text(tool, "marker_file").ok_or_else(|| err(tool, "missing <marker_file>".into()))?;
        let [t0, t1] = time_range(tool, err)?;
        let (marker_tasks, coordinate_tasks) = ik_task_set(tool, err)?;
        let bool_flag = |tag: &str, default: bool| -> Result<bool, IoError> {
            match text(tool, tag) {
                None => Ok(default),
                Some("true") | Some("1") => Ok(true),
                Some("false") | Some("0") => Ok(false),
                Some(other) => Err(err(tool, format!("<{tag}> must be true or false, got '{other}'"))),
            }
        };
        Ok(IkSetup {
            name: tool.attribute("name").map(str::trim).filter(|n| !n.is_empty()).unwrap_or("").to_string(),
            report_errors: bool_flag("report_errors", true)?,
            report_marker_locations: bool_flag("report_marker_locations", false)?,
            model_file: text(tool, "model_file").map(|m| dir.join(m)),
            marker_file: input.join(marker_file),
            coordinate_file: text(tool, "coordinate_file").map(|c| input.join(c)),
            time_range: [t0, t1],
            output_motion_file: dir.join(text(tool, "output_motion_file").unwrap_or("ik.mot")),
            results_directory: results,
            accuracy: number(tool, "accuracy", 1e-5)?,
            marker_tasks,
            coordinate_tasks,
        })
    })
}

/// One `ExternalForce` of an `ExternalLoads` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForceSpec {
    /// Name.
    pub name: String,
    /// Body it is applied to.
    pub applied_to_body: String,
    /// Frame of the force and torque columns (`ground` or a body).
    pub force_expressed_in_body: String,
    /// Frame of the point columns.
    pub point_expressed_in_body: String,
    /// Column prefix of the force (`PREFIXx`, `PREFIXy`, `PREFIXz`).
    pub force_identifier: String,
    /// Column prefix of the point, if any.
    pub point_identifier: Option<String>,
    /// Column prefix of the torque, if any.
    pub torque_identifier: Option<String>,
}

/// An `ExternalLoads` file: its forces and data file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoadsSpec {
    /// The forces, enabled ones only.
    pub forces: Vec<ExternalForceSpec>,
    /// The data file (`.mot`) with their columns.
    pub datafile: PathBuf,
}

/// Reads an OpenSim `ExternalLoads` file; the data file is resolved from its folder.
pub fn read_external_loads(path: &Path) -> Result<ExternalLoadsSpec, IoError> {
    parse_external_loads(&read_source(path)?, path)
}

/// Parses the text of an `ExternalLoads` file; `path` names it in errors and anchors its relative paths.
pub fn parse_external_loads(source: &str, path: &Path) -> Result<ExternalLoadsSpec, IoError> {
    parse_tool(path, source, "ExternalLoads", |loads, err| {
        let dir = path.parent().unwrap_or(Path::new("."));
        let datafile = text(loads, "datafile").ok_or_else(|| err(loads, "missing <datafile>".into()))?;
        let mut forces = vec![];
        let objects = loads.children().filter(|n| n.has_tag_name("objects")).flat_map(|o| o.children().filter(|c| c.is_element()));
        if let Some(o) = objects.clone().find(|o| !o.has_tag_name("ExternalForce")) {
            return Err(err(o, format!("<{}> is not a load type: expected <ExternalForce>", crate::xml::display_name(o.tag_name().name()))));
        }
        for f in loads.descendants().filter(|n| n.has_tag_name("ExternalForce")) {
            if text(f, "isDisabled") == Some("true") || text(f, "appliesForce") == Some("false") {
                continue;
            }
            let name = f.attribute("name").unwrap_or("").to_string();
            let need = |tag: &str| text(f, tag).map(str::to_string).ok_or_else(|| err(f, format!("ExternalForce '{name}': missing <{tag}>")));
            forces.push(ExternalForceSpec {
                applied_to_body: need("applied_to_body")?,
                force_expressed_in_body: text(f, "force_expressed_in_body").unwrap_or("ground").to_string(),
                point_expressed_in_body: text(f, "point_expressed_in_body").unwrap_or("ground").to_string(),
                force_identifier: need("force_identifier")?,
                point_identifier: text(f, "point_identifier").map(str::to_string),
                torque_identifier: text(f, "torque_identifier").map(str::to_string),
                name,
            });
        }
        Ok(ExternalLoadsSpec { forces, datafile: dir.join(datafile) })
    })
}

/// What an OpenSim `InverseDynamicsTool` setup file asks for; paths resolved from its folder.
#[derive(Debug, Clone, PartialEq)]
pub struct IdSetup {
    /// The model (`model_file`), if named.
    pub model_file: Option<PathBuf>,
    /// Coordinates over time (`coordinates_file`, .mot or .sto).
    pub coordinates_file: PathBuf,
    /// The `ExternalLoads` file, if any.
    pub external_loads_file: Option<PathBuf>,
    /// Time range (s).
    pub time_range: [f64; 2],
    /// Low-pass cut-off for the coordinates (Hz); `None` when negative (no filtering).
    pub lowpass_cutoff_hz: Option<f64>,
    /// Forces and groups excluded from the dynamics (`forces_to_exclude`).
    pub forces_to_exclude: Vec<String>,
    /// Where the generalized forces go (`results_directory`/`output_gen_force_file`).
    pub output_gen_force_file: PathBuf,
}

/// Reads an `InverseDynamicsTool` setup file.
pub fn read_id_setup(path: &Path) -> Result<IdSetup, IoError> {
    parse_id_setup(&read_source(path)?, path)
}

/// Parses the text of an `InverseDynamicsTool` setup; `path` names it in errors and anchors its relative paths.
pub fn parse_id_setup(source: &str, path: &Path) -> Result<IdSetup, IoError> {
    parse_tool(path, source, "InverseDynamicsTool", |tool, err| {
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let input = text(tool, "input_directory").map(|d| dir.join(d)).unwrap_or_else(|| dir.clone());
        let results = text(tool, "results_directory").map(|d| dir.join(d)).unwrap_or_else(|| dir.clone());
        let coordinates = text(tool, "coordinates_file").ok_or_else(|| err(tool, "missing <coordinates_file> (states files are not supported)".into()))?;
        let cutoff = match text(tool, "lowpass_cutoff_frequency_for_coordinates") {
            None => -1.0,
            Some(t) => t.parse::<f64>().map_err(|_| err(tool, format!("<lowpass_cutoff_frequency_for_coordinates> '{t}' is not a number")))?,
        };
        Ok(IdSetup {
            model_file: text(tool, "model_file").map(|m| dir.join(m)),
            coordinates_file: input.join(coordinates),
            external_loads_file: text(tool, "external_loads_file").map(|f| dir.join(f)),
            time_range: time_range(tool, err)?,
            lowpass_cutoff_hz: (cutoff > 0.0).then_some(cutoff),
            forces_to_exclude: text(tool, "forces_to_exclude").map(|t| t.split_whitespace().map(str::to_string).collect()).unwrap_or_default(),
            output_gen_force_file: results.join(text(tool, "output_gen_force_file").unwrap_or("inverse_dynamics.sto")),
        })
    })
}

/// The `StaticOptimization` analysis of an `AnalyzeTool` setup.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticOptimizationSpec {
    /// Exponent `p` of `Σ xᵢᵖ`.
    pub activation_exponent: f64,
    /// Muscle force from force-length-velocity (`true`) or the maximum isometric force.
    pub use_muscle_physiology: bool,
    /// Use the model's actuators (`false`: one ideal actuator per coordinate instead).
    pub use_model_force_set: bool,
    /// Time window of the analysis (s).
    pub time_range: [f64; 2],
    /// The first and last frames and those whose index is a multiple of it are solved.
    pub step_interval: usize,
}

/// The `JointReaction` analysis of an `AnalyzeTool` setup.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReactionSpec {
    /// Actuator forces over time (e.g. a static optimization's `_force.sto`).
    pub forces_file: Option<PathBuf>,
    /// Joints, or `["ALL"]`.
    pub joint_names: Vec<String>,
    /// `child` or `parent`, one for all joints or one per joint.
    pub apply_on_bodies: Vec<String>,
    /// `ground`, `child`, `parent` or a body name, one for all joints or one per joint.
    pub express_in_frame: Vec<String>,
    /// Time window of the analysis (s).
    pub time_range: [f64; 2],
    /// Frames recorded: see the static optimization's.
    pub step_interval: usize,
}

/// What an OpenSim `AnalyzeTool` setup asks for; paths resolved from its folder.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeSetup {
    /// Tool name, the prefix of its output files.
    pub name: String,
    /// The model (`model_file`), if named.
    pub model_file: Option<PathBuf>,
    /// Actuator files added to (or replacing) the model's forces.
    pub force_set_files: Vec<PathBuf>,
    /// Whether `force_set_files` replace the model's forces.
    pub replace_force_set: bool,
    /// Output folder.
    pub results_directory: PathBuf,
    /// `initial_time` and `final_time` (s).
    pub time_range: [f64; 2],
    /// Coordinates over time: the `coordinates_file`, or else the `states_file` (whose
    /// `/jointset/JOINT/COORDINATE/value` columns give them).
    pub coordinates_file: PathBuf,
    /// Low-pass cut-off for the coordinates (Hz), `None` when negative.
    pub lowpass_cutoff_hz: Option<f64>,
    /// The `ExternalLoads` file, if any.
    pub external_loads_file: Option<PathBuf>,
    /// The static optimization, if the analysis set has one that is on.
    pub static_optimization: Option<StaticOptimizationSpec>,
    /// The joint reaction analysis, if the analysis set has one that is on.
    pub joint_reaction: Option<JointReactionSpec>,
}

fn words(n: Node, tag: &str) -> Vec<String> {
    text(n, tag).map(|t| t.split_whitespace().map(str::to_string).collect()).unwrap_or_default()
}

pub(crate) fn number_or(n: Node, tag: &str, default: f64, err: &dyn Fn(Node, String) -> IoError) -> Result<f64, IoError> {
    match text(n, tag) {
        None => Ok(default),
        Some(t) => match t.to_ascii_lowercase().as_str() {
            "inf" | "infinity" => Ok(f64::INFINITY),
            "-inf" | "-infinity" => Ok(f64::NEG_INFINITY),
            _ => t.parse().map_err(|_| err(n, format!("<{tag}> '{t}' is not a number"))),
        },
    }
}

/// Reads an `AnalyzeTool` setup file with its `StaticOptimization` and `JointReaction`
/// analyses (other analyses are ignored).
pub fn read_analyze_setup(path: &Path) -> Result<AnalyzeSetup, IoError> {
    parse_analyze_setup(&read_source(path)?, path)
}

/// Parses the text of an `AnalyzeTool` setup; `path` names it in errors and anchors its relative paths.
pub fn parse_analyze_setup(source: &str, path: &Path) -> Result<AnalyzeSetup, IoError> {
    parse_tool(path, source, "AnalyzeTool", |tool, err| {
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let flag = |n: Node, tag: &str, default: bool| text(n, tag).map_or(default, |t| t.eq_ignore_ascii_case("true") || t == "1");
        let window = |a: Node| -> Result<[f64; 2], IoError> { Ok([number_or(a, "start_time", f64::NEG_INFINITY, err)?, number_or(a, "end_time", f64::INFINITY, err)?]) };
        let analyses: Vec<Node> = tool.children().filter(|n| n.has_tag_name("AnalysisSet")).flat_map(|s| s.descendants()).collect();
        let on = |a: &&Node| flag(**a, "on", true);
        let static_optimization = match analyses.iter().filter(|n| n.has_tag_name("StaticOptimization")).find(on) {
            None => None,
            Some(&a) => Some(StaticOptimizationSpec {
                activation_exponent: number_or(a, "activation_exponent", 2.0, err)?,
                use_muscle_physiology: flag(a, "use_muscle_physiology", true),
                use_model_force_set: flag(a, "use_model_force_set", true),
                time_range: window(a)?,
                step_interval: number_or(a, "step_interval", 1.0, err)?.max(1.0) as usize,
            }),
        };
        let joint_reaction = match analyses.iter().filter(|n| n.has_tag_name("JointReaction")).find(on) {
            None => None,
            Some(&a) => Some(JointReactionSpec {
                forces_file: text(a, "forces_file").map(|f| dir.join(f)),
                joint_names: words(a, "joint_names"),
                apply_on_bodies: words(a, "apply_on_bodies"),
                express_in_frame: words(a, "express_in_frame"),
                time_range: window(a)?,
                step_interval: number_or(a, "step_interval", 1.0, err)?.max(1.0) as usize,
            }),
        };
        let coordinates = text(tool, "coordinates_file")
            .or_else(|| text(tool, "states_file"))
            .ok_or_else(|| err(tool, "missing <coordinates_file> or <states_file>".into()))?;
        let cutoff = number_or(tool, "lowpass_cutoff_frequency_for_coordinates", -1.0, err)?;
        Ok(AnalyzeSetup {
            name: tool.attribute("name").unwrap_or("analyze").to_string(),
            model_file: text(tool, "model_file").map(|m| dir.join(m)),
            force_set_files: words(tool, "force_set_files").iter().map(|f| dir.join(f)).collect(),
            replace_force_set: flag(tool, "replace_force_set", false),
            results_directory: text(tool, "results_directory").map(|d| dir.join(d)).unwrap_or_else(|| dir.clone()),
            time_range: [number_or(tool, "initial_time", f64::NEG_INFINITY, err)?, number_or(tool, "final_time", f64::INFINITY, err)?],
            coordinates_file: dir.join(coordinates),
            lowpass_cutoff_hz: (cutoff > 0.0).then_some(cutoff),
            external_loads_file: text(tool, "external_loads_file").map(|f| dir.join(f)),
            static_optimization,
            joint_reaction,
        })
    })
}

/// An actuator of an OpenSim force set file, by names.
#[derive(Debug, Clone, PartialEq)]
pub enum ActuatorSpec {
    /// `CoordinateActuator`: generalized force `optimal_force · control` on a coordinate.
    Coordinate {
        /// Name.
        name: String,
        /// Coordinate.
        coordinate: String,
        /// N or N·m per unit control.
        optimal_force: f64,
        /// `[min_control, max_control]`.
        control_range: [f64; 2],
    },
    /// `PointActuator`: force `optimal_force · control · direction` at a point of a body.
    Point {
        /// Name.
        name: String,
        /// Body.
        body: String,
        /// Point (m), in the body unless `point_is_global`.
        point: [f64; 3],
        /// Whether `point` is in ground.
        point_is_global: bool,
        /// Direction, in ground when `force_is_global`, else in the body.
        direction: [f64; 3],
        /// Whether `direction` is in ground.
        force_is_global: bool,
        /// N per unit control.
        optimal_force: f64,
        /// `[min_control, max_control]`.
        control_range: [f64; 2],
    },
    /// `TorqueActuator`: torque `optimal_force · control · axis` on `body_a`, its opposite on `body_b`.
    Torque {
        /// Name.
        name: String,
        /// Body receiving the torque.
        body_a: String,
        /// Body receiving the opposite torque (`ground` for none).
        body_b: String,
        /// Axis, in ground when `torque_is_global`, else in `body_a`.
        axis: [f64; 3],
        /// Whether `axis` is in ground.
        torque_is_global: bool,
        /// N·m per unit control.
        optimal_force: f64,
        /// `[min_control, max_control]`.
        control_range: [f64; 2],
    },
}

/// Reads the actuators of an OpenSim `ForceSet` file (e.g. reserve actuators); returns them
/// and the XML paths of elements that are not actuators Motus supports.
pub fn read_force_set(path: &Path) -> Result<(Vec<ActuatorSpec>, Vec<String>), IoError> {
    parse_force_set(&read_source(path)?, path)
}

/// Parses the text of a `ForceSet` file; `path` names it in errors and anchors its relative paths.
pub fn parse_force_set(source: &str, path: &Path) -> Result<(Vec<ActuatorSpec>, Vec<String>), IoError> {
    parse_tool(path, source, "ForceSet", |set, err| {
        let Some(objects) = set.children().find(|n| n.has_tag_name("objects")) else { return Ok((vec![], vec![])) };
        let vec3 = |n: Node, tag: &str, default: [f64; 3]| -> Result<[f64; 3], IoError> {
            let Some(t) = text(n, tag) else { return Ok(default) };
            let v: Vec<f64> = t.split_whitespace().map(str::parse).collect::<Result<_, _>>().map_err(|_| err(n, format!("<{tag}> '{t}' must be three numbers")))?;
            v.try_into().map_err(|_| err(n, format!("<{tag}> '{t}' must be three numbers")))
        };
        let flag = |n: Node, tag: &str, default: bool| text(n, tag).map_or(default, |t| t.eq_ignore_ascii_case("true") || t == "1");
        let mut actuators = vec![];
        let mut unsupported = vec![];
        for f in objects.children().filter(|n| n.is_element()) {
            let name = f.attribute("name").unwrap_or("").to_string();
            if text(f, "isDisabled") == Some("true") || text(f, "appliesForce") == Some("false") {
                continue;
            }
            let need = |tag: &str| text(f, tag).map(|t| t.rsplit('/').next().unwrap_or(t).to_string()).ok_or_else(|| err(f, format!("{name}: missing <{tag}>")));
            let optimal_force = number_or(f, "optimal_force", 1.0, err)?;
            let control_range = [number_or(f, "min_control", f64::NEG_INFINITY, err)?, number_or(f, "max_control", f64::INFINITY, err)?];
            let body_tag = |a: &str, b: &str| if text(f, a).is_some() { a.to_string() } else { b.to_string() };
            match f.tag_name().name() {
                "CoordinateActuator" => actuators.push(ActuatorSpec::Coordinate { coordinate: need("coordinate")?, optimal_force, control_range, name }),
                "PointActuator" => actuators.push(ActuatorSpec::Point {
                    body: need(&body_tag("body", "socket_body"))?,
                    point: vec3(f, "point", [0.0; 3])?,
                    point_is_global: flag(f, "point_is_global", false),
                    direction: vec3(f, "direction", [1.0, 0.0, 0.0])?,
                    force_is_global: flag(f, "force_is_global", false),
                    optimal_force,
                    control_range,
                    name,
                }),
                "TorqueActuator" => actuators.push(ActuatorSpec::Torque {
                    body_a: need(&body_tag("bodyA", "socket_bodyA"))?,
                    body_b: need(&body_tag("bodyB", "socket_bodyB"))?,
                    axis: vec3(f, "axis", [0.0, 0.0, 1.0])?,
                    torque_is_global: flag(f, "torque_is_global", true),
                    optimal_force,
                    control_range,
                    name,
                }),
                other => unsupported.push(format!("/ForceSet/objects/{other}[name={name}]")),
            }
        }
        Ok((actuators, unsupported))
    })
}
