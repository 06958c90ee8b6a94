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
    /// A fixed value (rad or m; OpenSim files store degrees for rotations).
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
    /// Model file.
    pub model_file: Option<PathBuf>,
    /// Marker file (`.trc`).
    pub marker_file: PathBuf,
    /// Coordinate file, when given.
    pub coordinate_file: Option<PathBuf>,
    /// Time range (s).
    pub time_range: [f64; 2],
    /// Output motion file.
    pub output_motion_file: PathBuf,
    /// Solver accuracy.
    pub accuracy: f64,
    /// Marker tasks.
    pub marker_tasks: Vec<IkMarkerTask>,
    /// Coordinate tasks.
    pub coordinate_tasks: Vec<IkCoordinateTask>,
}

fn text<'a>(n: Node<'a, '_>, tag: &str) -> Option<&'a str> {
    n.children().find(|c| c.has_tag_name(tag)).and_then(|c| c.text()).map(str::trim).filter(|t| !t.is_empty() && *t != "Unassigned")
}

fn parse<'a>(path: &Path, source: &'a str) -> Result<Document<'a>, IoError> {
    Document::parse(source).map_err(|e| IoError::Parse { path: path.to_path_buf(), line: Some(e.pos().row as usize), message: format!("malformed XML: {e}") })
}

fn node_error(path: &Path, doc: &Document, n: Node, message: String) -> IoError {
    IoError::Parse { path: path.to_path_buf(), line: Some(doc.text_pos_at(n.range().start).row as usize), message }
}

fn time_range(tool: Node, err: &dyn Fn(Node, String) -> IoError) -> Result<[f64; 2], IoError> {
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

/// Reads an `InverseKinematicsTool` setup file.
pub fn read_ik_setup(path: &Path) -> Result<IkSetup, IoError> {
    let source = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let doc = parse(path, &source)?;
    let err = |n: Node, message: String| node_error(path, &doc, n, message);
    let Some(tool) = doc.descendants().find(|n| n.has_tag_name("InverseKinematicsTool")) else {
        return Err(err(doc.root_element(), "expected an <InverseKinematicsTool>".into()));
    };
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
    let flag = |n: Node, tag: &str| text(n, tag).is_none_or(|t| t == "true" || t == "1");
    let marker_file = text(tool, "marker_file").ok_or_else(|| err(tool, "missing <marker_file>".into()))?;
    let [t0, t1] = time_range(tool, &err)?;
    let mut marker_tasks = vec![];
    let mut coordinate_tasks = vec![];
    if let Some(set) = tool.descendants().find(|n| n.has_tag_name("IKTaskSet")) {
        for t in set.descendants().filter(|n| n.has_tag_name("IKMarkerTask")) {
            let name = t.attribute("name").ok_or_else(|| err(t, "IKMarkerTask without a name".into()))?.to_string();
            marker_tasks.push(IkMarkerTask { name, apply: flag(t, "apply"), weight: number(t, "weight", 1.0)? });
        }
        for t in set.descendants().filter(|n| n.has_tag_name("IKCoordinateTask")) {
            let name = t.attribute("name").ok_or_else(|| err(t, "IKCoordinateTask without a name".into()))?.to_string();
            let value = match text(t, "value_type").unwrap_or("default_value") {
                "default_value" => CoordinateValue::Default,
                "manual_value" => CoordinateValue::Manual(number(t, "value", 0.0)?),
                "from_file" => CoordinateValue::FromFile,
                other => return Err(err(t, format!("value_type '{other}' must be default_value, manual_value or from_file"))),
            };
            coordinate_tasks.push(IkCoordinateTask { name, apply: flag(t, "apply"), weight: number(t, "weight", 1.0)?, value });
        }
    }
    Ok(IkSetup {
        model_file: text(tool, "model_file").map(|m| dir.join(m)),
        marker_file: input.join(marker_file),
        coordinate_file: text(tool, "coordinate_file").map(|c| input.join(c)),
        time_range: [t0, t1],
        output_motion_file: results.join(text(tool, "output_motion_file").unwrap_or("ik.mot")),
        accuracy: number(tool, "accuracy", 1e-5)?,
        marker_tasks,
        coordinate_tasks,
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
    let source = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let doc = parse(path, &source)?;
    let err = |n: Node, message: String| node_error(path, &doc, n, message);
    let Some(loads) = doc.descendants().find(|n| n.has_tag_name("ExternalLoads")) else {
        return Err(err(doc.root_element(), "expected <ExternalLoads>".into()));
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let datafile = text(loads, "datafile").ok_or_else(|| err(loads, "missing <datafile>".into()))?;
    let mut forces = vec![];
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
    let source = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let doc = parse(path, &source)?;
    let err = |n: Node, message: String| node_error(path, &doc, n, message);
    let Some(tool) = doc.descendants().find(|n| n.has_tag_name("InverseDynamicsTool")) else {
        return Err(err(doc.root_element(), "expected an <InverseDynamicsTool>".into()));
    };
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
        time_range: time_range(tool, &err)?,
        lowpass_cutoff_hz: (cutoff > 0.0).then_some(cutoff),
        forces_to_exclude: text(tool, "forces_to_exclude").map(|t| t.split_whitespace().map(str::to_string).collect()).unwrap_or_default(),
        output_gen_force_file: results.join(text(tool, "output_gen_force_file").unwrap_or("inverse_dynamics.sto")),
    })
}
