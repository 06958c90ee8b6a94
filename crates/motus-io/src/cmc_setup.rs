//! OpenSim `CMCTool` setup files (computed muscle control, Thelen et al. 2003; Thelen &
//! Anderson 2006), read unchanged: the model and its added force sets, the desired
//! kinematics, the `CMC_TaskSet` of joint tracking tasks, the control constraints
//! (`ControlSet`), the external loads and the look-ahead window. Paths are taken from the
//! setup's folder, as OpenSim does.

use crate::setup::{child, objects, number_or, parse_tool, read_source, text};
use crate::IoError;
use roxmltree::Node;
use std::path::{Path, PathBuf};

/// A `CMC_Joint` task: track one coordinate with `q̈* = ka q̈ₑ + kv (q̇ₑ − q̇) + kp (qₑ − q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTask {
    /// Task name.
    pub name: String,
    /// Coordinate tracked.
    pub coordinate: String,
    /// Weight of the task (tracked exactly by the fast target; kept for the record).
    pub weight: f64,
    /// Position gain `kp` (1/s²).
    pub kp: f64,
    /// Velocity gain `kv` (1/s).
    pub kv: f64,
    /// Acceleration gain `ka`.
    pub ka: f64,
}

/// Bounds of one control from a constraints `ControlSet`: constant defaults, or nodes
/// interpolated linearly in time.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlBounds {
    /// Actuator name (the control's name without `.excitation`).
    pub actuator: String,
    /// `default_min` and `default_max`.
    pub default: [f64; 2],
    /// `min_nodes` as (time s, value).
    pub min_nodes: Vec<(f64, f64)>,
    /// `max_nodes` as (time s, value).
    pub max_nodes: Vec<(f64, f64)>,
}

impl ControlBounds {
    /// The `[min, max]` bounds at time `t` (s).
    pub fn at(&self, t: f64) -> [f64; 2] {
        let interpolate = |nodes: &[(f64, f64)], default: f64| match nodes {
            [] => default,
            [(_, v)] => *v,
            _ => {
                let k = nodes.partition_point(|&(tn, _)| tn <= t).clamp(1, nodes.len() - 1);
                let ((t0, v0), (t1, v1)) = (nodes[k - 1], nodes[k]);
                if t1 > t0 {
                    v0 + (v1 - v0) * (t.clamp(t0, t1) - t0) / (t1 - t0)
                } else {
                    v1
                }
            }
        };
        [interpolate(&self.min_nodes, self.default[0]), interpolate(&self.max_nodes, self.default[1])]
    }
}

/// A `CMCTool` setup.
#[derive(Debug, Clone, PartialEq)]
pub struct CmcSetup {
    /// The tool's name (prefix of the result files).
    pub name: String,
    /// The model.
    pub model_file: Option<PathBuf>,
    /// Force set files added to (or replacing) the model's forces: reserves and residuals.
    pub force_set_files: Vec<PathBuf>,
    /// Whether the force sets replace the model's forces.
    pub replace_force_set: bool,
    /// Folder of the results.
    pub results_directory: PathBuf,
    /// Start and end of the tracked interval (s).
    pub time_range: [f64; 2],
    /// External loads applied to the model.
    pub external_loads_file: Option<PathBuf>,
    /// Desired kinematics (`.mot` / `.sto`).
    pub desired_kinematics_file: PathBuf,
    /// The tracking tasks that are on.
    pub tasks: Vec<JointTask>,
    /// The constraints file's control bounds.
    pub control_bounds: Vec<ControlBounds>,
    /// Low-pass cut-off of the desired kinematics (Hz), if filtered.
    pub lowpass_cutoff_hz: Option<f64>,
    /// The look-ahead window `T` (s) over which the desired forces are reached.
    pub time_window: f64,
    /// Significant digits written in result files.
    pub output_precision: usize,
    /// Error tolerance of the forward integration (`integrator_error_tolerance`).
    pub integrator_tolerance: f64,
    /// Largest step of the forward integration (s; `maximum_integrator_step_size`).
    pub max_step: f64,
}

fn flag(n: Node, tag: &str, default: bool, err: &dyn Fn(Node, String) -> IoError) -> Result<bool, IoError> {
    match text(n, tag) {
        None => Ok(default),
        Some(t) if t.eq_ignore_ascii_case("true") || t == "1" => Ok(true),
        Some(t) if t.eq_ignore_ascii_case("false") || t == "0" => Ok(false),
        Some(other) => Err(err(n, format!("<{tag}> must be true or false, got '{other}'"))),
    }
}

/// The first number of a list property (`<kp> 100 </kp>` or `<weight> 1 1 1 </weight>`).
fn first_number(n: Node, tag: &str, default: f64, err: &dyn Fn(Node, String) -> IoError) -> Result<f64, IoError> {
    let Some(t) = text(n, tag) else { return Ok(default) };
    let first = t.split_whitespace().next().unwrap_or("");
    match first.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(err(n, format!("<{tag}> '{t}' must start with a finite number"))),
    }
}

/// Reads a `CMCTool` setup file and the task set and constraints files it names.
pub fn read_cmc_setup(path: &Path) -> Result<CmcSetup, IoError> {
    parse_cmc_setup(&read_source(path)?, path)
}

/// Parses the text of a `CMCTool` setup; `path` names it in errors and anchors its paths.
pub fn parse_cmc_setup(source: &str, path: &Path) -> Result<CmcSetup, IoError> {
    let (mut setup, tasks_file, constraints_file) = parse_tool(path, source, "CMCTool", |tool, err| {
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let file = |tag: &str| text(tool, tag).map(|f| dir.join(f));
        for unsupported in ["desired_points_file", "rra_controls_file"] {
            if let Some(f) = text(tool, unsupported) {
                return Err(err(tool, format!("<{unsupported}> '{f}' is not supported yet: CMC here tracks coordinates (desired_kinematics_file) only")));
            }
        }
        if !flag(tool, "use_fast_optimization_target", true, err)? {
            return Err(err(tool, "<use_fast_optimization_target> false (the slow target) is not supported: the fast target meets the desired accelerations exactly".into()));
        }
        let window = number_or(tool, "cmc_time_window", 0.01, err)?;
        if !(window > 0.0 && window.is_finite()) {
            return Err(err(tool, format!("<cmc_time_window> must be a positive number of seconds, got {window}")));
        }
        let time_range = [number_or(tool, "initial_time", f64::NAN, err)?, number_or(tool, "final_time", f64::NAN, err)?];
        if !(time_range[0].is_finite() && time_range[1].is_finite() && time_range[1] > time_range[0]) {
            return Err(err(tool, format!("<initial_time> and <final_time> must be two increasing times, got {} and {}", time_range[0], time_range[1])));
        }
        let cutoff = number_or(tool, "lowpass_cutoff_frequency", -1.0, err)?;
        let precision = number_or(tool, "output_precision", 8.0, err)?;
        let tolerance = number_or(tool, "integrator_error_tolerance", 1e-5, err)?;
        let max_step = number_or(tool, "maximum_integrator_step_size", 1.0, err)?;
        if !(tolerance > 0.0 && tolerance < 1.0 && max_step > 0.0) {
            return Err(err(tool, format!("<integrator_error_tolerance> must be in (0, 1) and <maximum_integrator_step_size> positive, got {tolerance} and {max_step}")));
        }
        let setup = CmcSetup {
            name: tool.attribute("name").unwrap_or("cmc").to_string(),
            model_file: file("model_file"),
            force_set_files: text(tool, "force_set_files").map(|t| t.split_whitespace().map(|f| dir.join(f)).collect()).unwrap_or_default(),
            replace_force_set: flag(tool, "replace_force_set", false, err)?,
            results_directory: file("results_directory").unwrap_or_else(|| dir.clone()),
            time_range,
            external_loads_file: file("external_loads_file"),
            desired_kinematics_file: file("desired_kinematics_file").ok_or_else(|| err(tool, "missing <desired_kinematics_file>".into()))?,
            tasks: vec![],
            control_bounds: vec![],
            lowpass_cutoff_hz: (cutoff > 0.0).then_some(cutoff),
            time_window: window,
            output_precision: precision.clamp(1.0, 20.0) as usize,
            integrator_tolerance: tolerance,
            max_step,
        };
        let tasks = file("task_set_file").ok_or_else(|| err(tool, "missing <task_set_file> (the CMC_TaskSet of tracked coordinates)".into()))?;
        Ok((setup, tasks, file("constraints_file")))
    })?;
    setup.tasks = read_task_set(&tasks_file)?;
    if let Some(c) = constraints_file {
        setup.control_bounds = read_control_bounds(&c)?;
    }
    Ok(setup)
}

/// Reads the `CMC_Joint` tasks that are on from a `CMC_TaskSet` file.
pub fn read_task_set(path: &Path) -> Result<Vec<JointTask>, IoError> {
    parse_task_set(&read_source(path)?, path)
}

/// Parses the text of a `CMC_TaskSet` file; `path` names it in errors.
pub fn parse_task_set(source: &str, path: &Path) -> Result<Vec<JointTask>, IoError> {
    parse_tool(path, source, "CMC_TaskSet", |set, err| {
        let mut tasks = vec![];
        for t in objects(set) {
            let name = t.attribute("name").unwrap_or("").to_string();
            match t.tag_name().name() {
                "CMC_Joint" => {}
                other => return Err(err(t, format!("task '{name}': <{other}> is not supported; CMC here tracks coordinates with <CMC_Joint> tasks"))),
            }
            if !flag(t, "on", true, err)? {
                continue;
            }
            let active = text(t, "active").and_then(|a| a.split_whitespace().next()).is_none_or(|a| a.eq_ignore_ascii_case("true") || a == "1");
            if !active {
                continue;
            }
            let coordinate = text(t, "coordinate").map(|c| c.rsplit('/').next().unwrap_or(c).to_string()).ok_or_else(|| err(t, format!("task '{name}': missing <coordinate>")))?;
            tasks.push(JointTask {
                weight: first_number(t, "weight", 1.0, err)?,
                kp: first_number(t, "kp", 1.0, err)?,
                kv: first_number(t, "kv", 1.0, err)?,
                ka: first_number(t, "ka", 1.0, err)?,
                name,
                coordinate,
            });
        }
        if tasks.is_empty() {
            return Err(err(set, "no tracking task is on".into()));
        }
        Ok(tasks)
    })
}

/// Reads control bounds from a constraints `ControlSet` file (`ControlLinear` controls named
/// `ACTUATOR.excitation`, with `default_min`, `default_max` and optional `min_nodes` and
/// `max_nodes`).
pub fn read_control_bounds(path: &Path) -> Result<Vec<ControlBounds>, IoError> {
    parse_control_bounds(&read_source(path)?, path)
}

/// Parses the text of a constraints `ControlSet` file; `path` names it in errors.
pub fn parse_control_bounds(source: &str, path: &Path) -> Result<Vec<ControlBounds>, IoError> {
    parse_tool(path, source, "ControlSet", |set, err| {
        let nodes = |c: Node, tag: &str| -> Result<Vec<(f64, f64)>, IoError> {
            let Some(list) = child(c, tag) else { return Ok(vec![]) };
            let mut out: Vec<(f64, f64)> = vec![];
            for n in list.children().filter(|n| n.has_tag_name("ControlLinearNode")) {
                let t = number_or(n, "t", f64::NAN, err)?;
                let v = number_or(n, "value", f64::NAN, err)?;
                if !t.is_finite() || !v.is_finite() {
                    return Err(err(n, format!("<{tag}> node needs a finite <t> and <value>")));
                }
                if out.last().is_some_and(|&(prev, _)| t < prev) {
                    return Err(err(n, format!("<{tag}> node times must not decrease ({t} s after {} s)", out.last().map_or(0.0, |p| p.0))));
                }
                out.push((t, v));
            }
            Ok(out)
        };
        let mut bounds = vec![];
        for c in objects(set) {
            let name = c.attribute("name").unwrap_or("");
            if c.tag_name().name() != "ControlLinear" {
                return Err(err(c, format!("control '{name}': <{}> is not supported; constraints are <ControlLinear> controls", c.tag_name().name())));
            }
            let default = [number_or(c, "default_min", f64::NEG_INFINITY, err)?, number_or(c, "default_max", f64::INFINITY, err)?];
            if default[0] > default[1] {
                return Err(err(c, format!("control '{name}': default_min {} exceeds default_max {}", default[0], default[1])));
            }
            bounds.push(ControlBounds {
                actuator: name.strip_suffix(".excitation").unwrap_or(name).to_string(),
                default,
                min_nodes: nodes(c, "min_nodes")?,
                max_nodes: nodes(c, "max_nodes")?,
            });
        }
        Ok(bounds)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: &str = r#"<OpenSimDocument Version="40000"><ControlSet name="limits"><objects>
<ControlLinear name="FX.excitation"><default_min>-2</default_min><default_max>2</default_max>
<min_nodes><ControlLinearNode><t>0</t><value>-1</value></ControlLinearNode><ControlLinearNode><t>1</t><value>-0.5</value></ControlLinearNode></min_nodes></ControlLinear>
</objects></ControlSet></OpenSimDocument>"#;

    #[test]
    fn control_bounds_interpolate_their_nodes() {
        let bounds = parse_control_bounds(LIMITS, Path::new("limits.xml")).unwrap();
        assert_eq!(bounds[0].actuator, "FX");
        assert_eq!(bounds[0].at(0.5), [-0.75, 2.0], "min from its nodes, max from default_max");
        assert_eq!(bounds[0].at(-1.0), [-1.0, 2.0], "held before the first node");
        assert_eq!(bounds[0].at(3.0), [-0.5, 2.0], "held after the last node");
    }

    #[test]
    fn malformed_sets_are_refused_with_their_line() {
        let backwards = LIMITS.replace("<t>1</t>", "<t>-1</t>");
        let e = parse_control_bounds(&backwards, Path::new("limits.xml")).unwrap_err().to_string();
        assert!(e.contains("limits.xml:3") && e.contains("must not decrease"), "{e}");
        let tasks = r#"<OpenSimDocument><CMC_TaskSet><objects><CMC_Joint name="knee"><kp>fast</kp><coordinate>knee</coordinate></CMC_Joint></objects></CMC_TaskSet></OpenSimDocument>"#;
        let e = parse_task_set(tasks, Path::new("tasks.xml")).unwrap_err().to_string();
        assert!(e.contains("<kp> 'fast' must start with a finite number"), "{e}");
        let none = r#"<OpenSimDocument><CMC_TaskSet><objects><CMC_Joint name="knee"><on>false</on><coordinate>knee</coordinate></CMC_Joint></objects></CMC_TaskSet></OpenSimDocument>"#;
        assert!(parse_task_set(none, Path::new("tasks.xml")).unwrap_err().to_string().contains("no tracking task is on"));
    }
}
