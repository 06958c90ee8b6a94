//! The Motus model format (TOML). Reading and writing are lossless: `write(read(file))` reads
//! back to an identical [`Model`].
//!
//! ```toml
//! name = "arm2"
//! gravity = [0.0, -9.81, 0.0]        # m/s², ground frame (default [0, 0, -9.81])
//!
//! [[bodies]]
//! name = "upper_arm"
//! parent = "ground"                  # a body listed anywhere in the file, or "ground"
//! mass = 1.96                        # kg (> 0, or `massless = true` for a virtual link)
//! com = [0.0, -0.138, 0.0]           # m, body frame
//! inertia = [0.0196, 0.00196, 0.0196, 0.0, 0.0, 0.0]  # kg·m² about the COM: Ixx Iyy Izz Ixy Ixz Iyz
//!
//! [bodies.joint]
//! name = "shoulder"
//! type = "revolute"   # revolute prismatic universal spherical planar free weld custom
//! axis = [0.0, 0.0, 1.0]             # revolute, prismatic; universal uses axis1, axis2
//! translation = [0.0, 0.0, 0.0]      # m, joint frame origin in the parent body frame
//! rotation = [0.0, 0.0, 0.0]         # rad, body-fixed X-Y-Z angles of the joint frame
//! child_translation = [0.0, 0.0, 0.0] # m, joint child frame in the body frame (optional)
//! child_rotation = [0.0, 0.0, 0.0]   # rad, its orientation on the body (optional)
//!
//! [[bodies.joint.coordinates]]       # one per degree of freedom (none for spherical, free, weld)
//! name = "shoulder_flexion"
//! default = 0.0                      # rad or m
//! range = [-1.5708, 3.1416]          # rad or m
//! locked = false
//! kind = "rotational"                # rotational | translational
//!
//! [[markers]]
//! name = "hand"
//! body = "forearm"
//! offset = [0.0, -0.33, 0.0]         # m, body frame
//! ```
//!
//! A `custom` joint lists `[[bodies.joint.rotations]]` (at most 3, body-fixed in order) and
//! `[[bodies.joint.translations]]` (at most 3, parent-frame axes), each with `axis`,
//! `coordinate` (a name from the joint's coordinates, omitted for a constant) and
//! `function`: `{ type = "constant", value }`, `{ type = "linear", slope, intercept }`,
//! `{ type = "natural_cubic_spline", x, y }`, `{ type = "fmm_spline", x, y }` (OpenSim's
//! `SimmSpline`), `{ type = "polynomial", coefficients }`
//! (highest power first) or `{ type = "multiplier", scale, function }`.
//!
//! Muscles, wrap surfaces, coordinate couplers and actuators have their own sections,
//! documented in [`crate::muscle_toml`].
//!
//! The joint frames' rotations may instead be given as `rotation_matrix` /
//! `child_rotation_matrix` (rows); the writer uses them only when Euler angles would not
//! reproduce the matrix bit for bit.

use crate::atomic::write_atomic;
use crate::toml_common::{function_from, function_to, is_false, rotation_from, rotation_to, FunctionFile, Located};
use crate::muscle_toml::{from_system, to_system, ActuatorFile, CouplerFile, MuscleFile, Sections, WrapObjectFile};
use motus_muscle::Musculoskeletal;
use crate::IoError;
use motus_core::{BodySpec, Coordinate, CoordinateKind, CustomJoint, JointKind, JointSpec, Model, ModelBuilder, Pose, TransformAxis};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    name: String,
    #[serde(default = "default_gravity")]
    gravity: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    coordinate_order: Option<Vec<String>>,
    #[serde(default)]
    bodies: Vec<BodyFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    markers: Vec<MarkerFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    wrap_objects: Vec<WrapObjectFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    couplers: Vec<CouplerFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    actuators: Vec<ActuatorFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    muscles: Vec<MuscleFile>,
    /// Words for `motus say` (read by motus-lang; not part of the model).
    #[serde(default, skip_serializing)]
    vocabulary: Option<toml::Value>,
}

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyFile {
    name: String,
    parent: String,
    #[serde(default)]
    mass: f64,
    #[serde(default)]
    com: [f64; 3],
    #[serde(default)]
    inertia: [f64; 6],
    #[serde(default, skip_serializing_if = "is_false")]
    massless: bool,
    joint: JointFile,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointFile {
    name: String,
    #[serde(rename = "type")]
    kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis1: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    axis2: Option<[f64; 3]>,
    #[serde(default)]
    translation: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rotation: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rotation_matrix: Option<[[f64; 3]; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    child_translation: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    child_rotation: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    child_rotation_matrix: Option<[[f64; 3]; 3]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    coordinates: Vec<CoordinateFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    rotations: Vec<AxisFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    translations: Vec<AxisFile>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CoordinateFile {
    name: String,
    #[serde(default)]
    default: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    range: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "is_false")]
    locked: bool,
    #[serde(default, skip_serializing_if = "is_false")]
    clamped: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    kind: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisFile {
    axis: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    coordinate: Option<String>,
    function: FunctionFile,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MarkerFile {
    name: String,
    body: String,
    offset: [f64; 3],
}

/// Reads a model file (muscle sections are validated and dropped; see [`read_system_file`]).
pub fn read_file(path: &Path) -> Result<Model, IoError> {
    Ok(read_system_file(path)?.model)
}

/// Parses model text; `path` is used in error messages.
pub fn read_str(text: &str, path: &Path) -> Result<Model, IoError> {
    Ok(read_system_str(text, path)?.model)
}

/// Reads a model file with its muscles, wrap surfaces, couplers and actuators.
pub fn read_system_file(path: &Path) -> Result<Musculoskeletal, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    read_system_str(&text, path)
}

/// Parses model text with its musculoskeletal sections.
pub fn read_system_str(text: &str, path: &Path) -> Result<Musculoskeletal, IoError> {
    let file: ModelFile = toml::from_str(text).map_err(|e| IoError::Parse {
        path: path.to_path_buf(),
        line: e.span().map(|s| line_of_offset(text, s.start)),
        message: e.message().trim().to_string(),
    })?;
    let builder = to_builder(&file).map_err(|(element, message)| IoError::Parse {
        path: path.to_path_buf(),
        line: line_of_element(text, &element),
        message: format!("{element}: {message}"),
    })?;
    let model = builder.compile().map_err(|source| IoError::Model {
        path: path.to_path_buf(),
        line: line_of_element(text, &source.to_string()),
        source,
    })?;
    let sections = Sections {
        coordinate_order: file.coordinate_order.clone(),
        wrap_objects: file.wrap_objects.clone(),
        couplers: file.couplers.clone(),
        actuators: file.actuators.clone(),
        muscles: file.muscles.clone(),
    };
    to_system(model, &sections).map_err(|(element, message)| IoError::Parse {
        path: path.to_path_buf(),
        line: line_of_element(text, &element),
        message: format!("{element}: {message}"),
    })
}

/// Writes `model` to `path` atomically.
pub fn write_file(model: &Model, path: &Path) -> Result<(), IoError> {
    write_atomic(path, to_string(model).as_bytes())
}

/// Writes `system` (model, muscles, wrap surfaces, couplers, actuators) to `path` atomically.
pub fn write_system_file(system: &Musculoskeletal, path: &Path) -> Result<(), IoError> {
    if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
        return Err(IoError::UnknownFormat { path: path.to_path_buf(), expected: ".toml (the Motus model format; .osim files are written by osim_write)" });
    }
    write_atomic(path, system_to_string(system).as_bytes())
}

/// The model as Motus TOML text.
pub fn to_string(model: &Model) -> String {
    file_to_string(&from_model(model))
}

/// The model with its muscles as Motus TOML text.
pub fn system_to_string(system: &Musculoskeletal) -> String {
    let mut file = from_model(&system.model);
    let s = from_system(system);
    file.coordinate_order = s.coordinate_order;
    file.wrap_objects = s.wrap_objects;
    file.couplers = s.couplers;
    file.actuators = s.actuators;
    file.muscles = s.muscles;
    file_to_string(&file)
}

fn file_to_string(file: &ModelFile) -> String {
    let body = toml::to_string(file).unwrap_or_else(|e| format!("# serialization failed: {e}\n"));
    format!("# Motus model (format: see `motus model --help`). Units: m, kg, kg·m², rad, s.\n{body}")
}

fn line_of_offset(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// Finds the line of the element named in brackets in `element` (e.g. `body[forearm]`), by
/// looking for `name = "forearm"`.
fn line_of_element(text: &str, element: &str) -> Option<usize> {
    let mut last = None;
    let mut rest = element;
    while let Some(open) = rest.find('[') {
        let close = rest[open..].find(']')? + open;
        last = Some(&rest[open + 1..close]);
        rest = &rest[close + 1..];
    }
    let name = last?;
    text.lines().position(|l| {
        let t = l.trim_start();
        t.starts_with("name") && t.contains(&format!("\"{name}\""))
    })
    .map(|k| k + 1)
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn to_builder(file: &ModelFile) -> Located<ModelBuilder> {
    let mut b = ModelBuilder::new(file.name.clone());
    b.gravity = v3(file.gravity);
    for body in &file.bodies {
        let el = format!("body[{}]", body.name);
        let j = &body.joint;
        let jel = format!("{el}.joint[{}]", j.name);
        let need = |a: Option<[f64; 3]>, key: &str| a.map(v3).ok_or_else(|| (jel.clone(), format!("a {} joint needs `{key}`", j.kind)));
        let coords: Vec<Coordinate> = j
            .coordinates
            .iter()
            .map(|c| {
                let kind = match c.kind.as_deref() {
                    None => if j.kind == "prismatic" { CoordinateKind::Translational } else { CoordinateKind::Rotational },
                    Some("rotational") => CoordinateKind::Rotational,
                    Some("translational") => CoordinateKind::Translational,
                    Some("coupled") => CoordinateKind::Coupled,
                    Some(other) => {
                        return Err((format!("{jel}.coordinate[{}]", c.name), format!("kind '{other}' is not rotational, translational or coupled")))
                    }
                };
                Ok(Coordinate {
                    name: c.name.clone(),
                    default: c.default,
                    range: c.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]),
                    locked: c.locked,
                    clamped: c.clamped,
                    kind,
                })
            })
            .collect::<Result<_, _>>()?;
        let axes = |list: &[AxisFile]| -> Located<Vec<TransformAxis>> {
            list.iter()
                .enumerate()
                .map(|(k, a)| {
                    let ael = format!("{jel}.axis[{k}]");
                    let coordinate = match &a.coordinate {
                        None => None,
                        Some(name) => Some(coords.iter().position(|c| &c.name == name).ok_or_else(|| {
                            (ael.clone(), format!("coordinate '{name}' is not one of this joint's coordinates"))
                        })?),
                    };
                    Ok(TransformAxis { axis: v3(a.axis), coordinate, function: function_from(&a.function, &ael)? })
                })
                .collect()
        };
        let kind = match j.kind.as_str() {
            "revolute" => JointKind::Revolute { axis: need(j.axis, "axis")? },
            "prismatic" => JointKind::Prismatic { axis: need(j.axis, "axis")? },
            "universal" => JointKind::Universal { axis1: need(j.axis1, "axis1")?, axis2: need(j.axis2, "axis2")? },
            "spherical" => JointKind::Spherical,
            "planar" => JointKind::Planar,
            "free" => JointKind::Free,
            "weld" => JointKind::Weld,
            "custom" => JointKind::Custom(CustomJoint { rotations: axes(&j.rotations)?, translations: axes(&j.translations)? }),
            other => {
                return Err((
                    jel,
                    format!("unknown joint type '{other}'; expected revolute, prismatic, universal, spherical, planar, free, weld or custom"),
                ))
            }
        };
        let rotation = rotation_from(j.rotation, j.rotation_matrix, "", &jel)?;
        let child_rotation = rotation_from(j.child_rotation, j.child_rotation_matrix, "child_", &jel)?;
        let child_placement = Pose::new(child_rotation, v3(j.child_translation.unwrap_or_default()));
        let [ixx, iyy, izz, ixy, ixz, iyz] = body.inertia;
        b.bodies.push(BodySpec {
            name: body.name.clone(),
            parent: body.parent.clone(),
            mass: body.mass,
            com: v3(body.com),
            inertia_com: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
            massless: body.massless,
            joint: JointSpec {
                name: j.name.clone(),
                kind,
                placement: Pose::new(rotation, v3(j.translation)),
                child_placement,
                coordinates: coords,
            },
        });
    }
    for m in &file.markers {
        b.markers.push((m.name.clone(), m.body.clone(), v3(m.offset)));
    }
    Ok(b)
}

fn from_model(model: &Model) -> ModelFile {
    let arr = |v: &Vector3<f64>| [v.x, v.y, v.z];
    let bodies = model
        .bodies
        .iter()
        .zip(&model.joints)
        .map(|(b, j)| {
            let (rotation, rotation_matrix) = rotation_to(&j.placement.rotation);
            let (child_rotation, child_rotation_matrix) = rotation_to(&j.child_placement.rotation);
            let ct = j.child_placement.translation;
            let child_translation = (ct != Vector3::zeros()).then(|| arr(&ct));
            let coord_name = |c: Option<usize>| c.map(|k| j.coordinates[k].name.clone());
            let axes = |list: &[TransformAxis]| {
                list.iter().map(|a| AxisFile { axis: arr(&a.axis), coordinate: coord_name(a.coordinate), function: function_to(&a.function) }).collect()
            };
            let (mut axis, mut axis1, mut axis2, mut rotations, mut translations) = (None, None, None, vec![], vec![]);
            match &j.kind {
                JointKind::Revolute { axis: a } | JointKind::Prismatic { axis: a } => axis = Some(arr(a)),
                JointKind::Universal { axis1: a, axis2: b } => {
                    axis1 = Some(arr(a));
                    axis2 = Some(arr(b));
                }
                JointKind::Custom(c) => {
                    rotations = axes(&c.rotations);
                    translations = axes(&c.translations);
                }
                _ => {}
            }
            let i = &b.inertia_com;
            BodyFile {
                name: b.name.clone(),
                parent: b.parent.map_or_else(|| "ground".to_string(), |p| model.bodies[p].name.clone()),
                mass: b.mass,
                com: arr(&b.com),
                inertia: [i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]],
                massless: b.massless,
                joint: JointFile {
                    name: j.name.clone(),
                    kind: j.kind.type_name().into(),
                    axis,
                    axis1,
                    axis2,
                    translation: arr(&j.placement.translation),
                    rotation,
                    rotation_matrix,
                    child_translation,
                    child_rotation,
                    child_rotation_matrix,
                    coordinates: j
                        .coordinates
                        .iter()
                        .map(|c| CoordinateFile {
                            name: c.name.clone(),
                            default: c.default,
                            range: (c.range[0].is_finite() || c.range[1].is_finite()).then_some(c.range),
                            locked: c.locked,
                            clamped: c.clamped,
                            kind: Some(match c.kind {
                                CoordinateKind::Translational => "translational".into(),
                                CoordinateKind::Coupled => "coupled".into(),
                                _ => "rotational".into(),
                            }),
                        })
                        .collect(),
                    rotations,
                    translations,
                },
            }
        })
        .collect();
    let markers = model
        .markers
        .iter()
        .map(|m| MarkerFile {
            name: m.name.clone(),
            body: m.body.map_or_else(|| "ground".to_string(), |b| model.bodies[b].name.clone()),
            offset: arr(&m.offset),
        })
        .collect();
    ModelFile {
        name: model.name.clone(),
        gravity: arr(&model.gravity),
        coordinate_order: None,
        bodies,
        markers,
        wrap_objects: vec![],
        couplers: vec![],
        actuators: vec![],
        muscles: vec![],
        vocabulary: None,
    }
}
