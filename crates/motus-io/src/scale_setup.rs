//! OpenSim `ScaleTool` setup files, read unchanged: the generic model (`GenericModelMaker`),
//! the measurement and manual scales (`ModelScaler`) and the static-pose marker placement
//! (`MarkerPlacer`). Paths are taken from the setup's folder, as OpenSim does.

use crate::setup::{child, objects, ik_task_set, number_or, parse_tool, read_source, text, time_range, IkCoordinateTask, IkMarkerTask};
use crate::IoError;
use roxmltree::Node;
use std::path::{Path, PathBuf};

/// One step of `scaling_order`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalingStep {
    /// Scale factors from marker-pair distances.
    Measurements,
    /// The setup's own scale set.
    ManualScale,
}

/// A `Measurement`: marker pairs whose mean distance ratio scales bodies along axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Name.
    pub name: String,
    /// Whether it is used.
    pub apply: bool,
    /// Marker pairs.
    pub pairs: Vec<[String; 2]>,
    /// Bodies with the axes (x, y, z) the factor is set on.
    pub bodies: Vec<(String, [bool; 3])>,
}

/// A manual `Scale` of the setup's `ScaleSet`.
#[derive(Debug, Clone, PartialEq)]
pub struct ManualScale {
    /// Body (`segment`).
    pub body: String,
    /// Factors along x, y, z.
    pub factors: [f64; 3],
    /// Whether it is used.
    pub apply: bool,
}

/// The `ModelScaler` of a ScaleTool setup.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelScalerSpec {
    /// `scaling_order`.
    pub order: Vec<ScalingStep>,
    /// `MeasurementSet`.
    pub measurements: Vec<Measurement>,
    /// `ScaleSet`.
    pub manual: Vec<ManualScale>,
    /// The static trial for measurements.
    pub marker_file: Option<PathBuf>,
    /// Frames measured (s).
    pub time_range: [f64; 2],
    /// Keep each body's share of the mass (`preserve_mass_distribution`); otherwise masses
    /// scale with the product of the factors before the total is set.
    pub preserve_mass_distribution: bool,
    /// The scaled model before marker placement, when asked for.
    pub output_model_file: Option<PathBuf>,
    /// The scale set applied, when asked for.
    pub output_scale_file: Option<PathBuf>,
}

/// The `MarkerPlacer` of a ScaleTool setup.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPlacerSpec {
    /// Marker tasks of the static-pose IK.
    pub marker_tasks: Vec<IkMarkerTask>,
    /// Coordinate tasks of the static-pose IK.
    pub coordinate_tasks: Vec<IkCoordinateTask>,
    /// The static trial.
    pub marker_file: PathBuf,
    /// Coordinates for `from_file` tasks, when given.
    pub coordinate_file: Option<PathBuf>,
    /// Frames averaged (s).
    pub time_range: [f64; 2],
    /// Largest movement of a marker over the averaged frames before a warning (m; negative:
    /// no check).
    pub max_marker_movement: f64,
    /// The static pose, when asked for.
    pub output_motion_file: Option<PathBuf>,
    /// The final model, when asked for.
    pub output_model_file: Option<PathBuf>,
    /// The placed markers as a marker set, when asked for.
    pub output_marker_file: Option<PathBuf>,
}

/// A `ScaleTool` setup.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleSetup {
    /// The tool's name.
    pub name: String,
    /// Subject mass (kg); the scaled model gets it when positive.
    pub mass: f64,
    /// The generic model.
    pub model_file: Option<PathBuf>,
    /// A marker set replacing or adding to the model's markers.
    pub marker_set_file: Option<PathBuf>,
    /// Scaling, when present and applied.
    pub scaler: Option<ModelScalerSpec>,
    /// Marker placement, when present and applied.
    pub placer: Option<MarkerPlacerSpec>,
}

/// Reads a `ScaleTool` setup file.
pub fn read_scale_setup(path: &Path) -> Result<ScaleSetup, IoError> {
    parse_scale_setup(&read_source(path)?, path)
}

/// Parses the text of a `ScaleTool` setup; `path` names it in errors and anchors its paths.
pub fn parse_scale_setup(source: &str, path: &Path) -> Result<ScaleSetup, IoError> {
    parse_tool(path, source, "ScaleTool", |tool, err| {
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let file = |n: Node, tag: &str| text(n, tag).map(|f| dir.join(f));
        let flag = |n: Node, tag: &str, default: bool| -> Result<bool, IoError> {
            match text(n, tag) {
                None => Ok(default),
                Some("true") | Some("1") => Ok(true),
                Some("false") | Some("0") => Ok(false),
                Some(other) => Err(err(n, format!("<{tag}> must be true or false, got '{other}'"))),
            }
        };
        let maker = child(tool, "GenericModelMaker");
        let scaler = match child(tool, "ModelScaler") {
            Some(ms) if flag(ms, "apply", true)? => {
                let mut order = vec![];
                for step in text(ms, "scaling_order").unwrap_or("measurements").split_whitespace() {
                    order.push(match step {
                        "measurements" => ScalingStep::Measurements,
                        "manualScale" => ScalingStep::ManualScale,
                        other => return Err(err(ms, format!("<scaling_order> '{other}' must be measurements or manualScale"))),
                    });
                }
                let mut measurements = vec![];
                for m in child(ms, "MeasurementSet").map(objects).unwrap_or_default() {
                    let name = m.attribute("name").unwrap_or("").to_string();
                    let mut pairs = vec![];
                    for p in m.descendants().filter(|n| n.has_tag_name("MarkerPair")) {
                        let names: Vec<&str> = text(p, "markers").unwrap_or("").split_whitespace().collect();
                        let [a, b] = names.as_slice() else {
                            return Err(err(p, format!("measurement '{name}': <markers> must name two markers, got {}", names.len())));
                        };
                        pairs.push([a.to_string(), b.to_string()]);
                    }
                    let mut bodies = vec![];
                    for b in m.descendants().filter(|n| n.has_tag_name("BodyScale")) {
                        let mut axes = [false; 3];
                        for a in text(b, "axes").unwrap_or("").split_whitespace() {
                            match a {
                                "x" | "X" => axes[0] = true,
                                "y" | "Y" => axes[1] = true,
                                "z" | "Z" => axes[2] = true,
                                other => return Err(err(b, format!("measurement '{name}': axis '{other}' must be X, Y or Z"))),
                            }
                        }
                        bodies.push((b.attribute("name").unwrap_or("").to_string(), axes));
                    }
                    measurements.push(Measurement { apply: flag(m, "apply", true)?, name, pairs, bodies });
                }
                let mut manual = vec![];
                for s in child(ms, "ScaleSet").map(objects).unwrap_or_default() {
                    let t = text(s, "scales").unwrap_or("");
                    let v: Vec<f64> = t.split_whitespace().map(str::parse).collect::<Result<_, _>>().map_err(|_| err(s, format!("<scales> '{t}' must be three numbers")))?;
                    let factors: [f64; 3] = v.try_into().map_err(|_| err(s, format!("<scales> '{t}' must be three numbers")))?;
                    let body = text(s, "segment").ok_or_else(|| err(s, "a <Scale> needs a <segment>".into()))?.to_string();
                    manual.push(ManualScale { body, factors, apply: flag(s, "apply", true)? });
                }
                Some(ModelScalerSpec {
                    order,
                    measurements,
                    manual,
                    marker_file: file(ms, "marker_file"),
                    time_range: time_range(ms, err)?,
                    preserve_mass_distribution: flag(ms, "preserve_mass_distribution", false)?,
                    output_model_file: file(ms, "output_model_file"),
                    output_scale_file: file(ms, "output_scale_file"),
                })
            }
            _ => None,
        };
        let placer = match child(tool, "MarkerPlacer") {
            Some(mp) if flag(mp, "apply", true)? => {
                let (marker_tasks, coordinate_tasks) = ik_task_set(mp, err)?;
                Some(MarkerPlacerSpec {
                    marker_tasks,
                    coordinate_tasks,
                    marker_file: file(mp, "marker_file").ok_or_else(|| err(mp, "missing <marker_file>".into()))?,
                    coordinate_file: file(mp, "coordinate_file"),
                    time_range: time_range(mp, err)?,
                    max_marker_movement: number_or(mp, "max_marker_movement", -1.0, err)?,
                    output_motion_file: file(mp, "output_motion_file"),
                    output_model_file: file(mp, "output_model_file"),
                    output_marker_file: file(mp, "output_marker_file"),
                })
            }
            _ => None,
        };
        Ok(ScaleSetup {
            name: tool.attribute("name").unwrap_or("").to_string(),
            mass: number_or(tool, "mass", -1.0, err)?,
            model_file: maker.and_then(|m| file(m, "model_file")),
            marker_set_file: maker.and_then(|m| file(m, "marker_set_file")),
            scaler,
            placer,
        })
    })
}
