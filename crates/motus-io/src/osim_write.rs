//! Writing OpenSim 4 model files (`.osim`, document version 40000) from any model Motus reads:
//! bodies, joints with their offset frames and coordinates, markers, wrap surfaces, muscles
//! on their geometry paths, coordinate couplers and coordinate actuators.
//!
//! Joints are written in OpenSim's own forms: welds as `WeldJoint`, quaternion joints as
//! `FreeJoint` / `BallJoint` (whose coordinates are x-y-z body-fixed angles and whose speeds are
//! angular velocities in the parent frame), and every other joint as a `CustomJoint` whose
//! `SpatialTransform` carries the same axes and functions. A chain of revolute joints linked by
//! massless bodies at one point (how Motus's built-in models build two- and three-axis joints)
//! becomes one `CustomJoint` with up to three rotations, so the written human has its 16
//! segments as OpenSim models have them. What OpenSim cannot express is listed in
//! [`OsimExport::warnings`].

use crate::atomic::write_atomic;
use crate::geometry::MeshRef;
use crate::IoError;
use motus_core::spatial::xyz_body_from_rotation;
use motus_core::{BodyId, Coordinate, CoordinateKind, CustomJoint, FmmSpline, Function, JointKind, JointModel, Model, NaturalCubicSpline, Pose, TransformAxis};
use motus_muscle::millard::MillardCurves;
use motus_muscle::{Musculoskeletal, Muscle, MuscleCurves, MuscleKind, PointKind, Quadrant, WrapMethod, WrapShape};
use nalgebra::{Matrix3, Vector3};
use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

/// An OpenSim model as text, with what could not be written as it is in Motus.
#[derive(Debug, Clone)]
pub struct OsimExport {
    /// The `.osim` document.
    pub text: String,
    /// Each approximation or omission, in words.
    pub warnings: Vec<String>,
}

/// A frame's `<attached_geometry>` with `meshes` (nothing when there are none).
fn attached_geometry<'a>(x: &mut Xml, meshes: impl Iterator<Item = &'a MeshRef>) {
    let meshes: Vec<&MeshRef> = meshes.collect();
    if meshes.is_empty() {
        return;
    }
    x.open("attached_geometry");
    for m in meshes {
        x.open_named("Mesh", &m.name);
        x.leaf("socket_frame", "..");
        x.leaf("scale_factors", &list(&m.scale));
        x.leaf("mesh_file", &m.file);
        x.close("Mesh");
    }
    x.close("attached_geometry");
}

/// The FNV-1a (64-bit) fingerprint of a written file, in hex: the oracle scripts record it
/// with OpenSim's reading of the file, so a test knows a golden was made from exactly the text
/// Motus writes today.
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// Writes `system` to `path` atomically as an OpenSim 4 model with the display `meshes` on
/// its bodies; `source` names where it came from (recorded in the model's credits). Returns
/// the warnings of [`to_string_with`].
pub fn write_file(system: &Musculoskeletal, source: &str, meshes: &[MeshRef], path: &Path) -> Result<Vec<String>, IoError> {
    let export = to_string_with(system, source, meshes);
    write_atomic(path, export.text.as_bytes())?;
    Ok(export.warnings)
}

/// The OpenSim 4 document of `system`, without display geometry.
pub fn to_string(system: &Musculoskeletal, source: &str) -> OsimExport {
    to_string_with(system, source, &[])
}

/// The OpenSim 4 document of `system` with the display `meshes` attached to its bodies and
/// ground (as [`crate::geometry::attached_meshes`] reads them; mesh files keep the names the
/// source gives them, which OpenSim looks for beside the model and in its geometry folders).
pub fn to_string_with(system: &Musculoskeletal, source: &str, meshes: &[MeshRef]) -> OsimExport {
    let model = &system.model;
    let joints = plan_joints(system);
    let mut warnings = vec![];
    let mut coordinate_joint: HashMap<&str, &str> = HashMap::new();
    for j in &joints {
        for c in &j.coordinates {
            coordinate_joint.insert(&c.name, &j.name);
        }
    }
    let frame = |b: Option<BodyId>| b.map_or_else(|| "/ground".to_string(), |b| format!("/bodyset/{}", model.bodies[b].name));
    let q_socket = |q: usize| -> Option<String> {
        let name = &model.q_names[q];
        coordinate_joint.get(name.as_str()).map(|j| format!("/jointset/{j}/{name}"))
    };

    let written: HashSet<&str> = joints.iter().map(|j| model.bodies[j.child].name.as_str()).collect();
    for m in meshes.iter().filter(|m| m.body.as_deref().is_some_and(|b| !written.contains(b))) {
        warnings.push(format!("mesh '{}' ({}) is on body '{}', which the written model does not have; not written", m.name, m.file, m.body.as_deref().unwrap_or("")));
    }
    let mut x = Xml::default();
    x.line("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>");
    x.open("OpenSimDocument Version=\"40000\"");
    x.open_named("Model", &model.name);
    x.leaf("credits", &format!("Written by Motus from {source}"));
    x.leaf("length_units", "meters");
    x.leaf("force_units", "N");
    x.leaf("gravity", &vec3(&model.gravity));
    x.open_named("Ground", "ground");
    attached_geometry(&mut x, meshes.iter().filter(|m| m.body.is_none()));
    wrap_set(&mut x, system, None);
    x.close("Ground");

    x.open_named("BodySet", "bodyset");
    x.open("objects");
    for j in &joints {
        let b = &model.bodies[j.child];
        let i = &b.inertia_com;
        x.open_named("Body", &b.name);
        x.leaf("mass", &num(b.mass));
        x.leaf("mass_center", &vec3(&b.com));
        x.leaf("inertia", &list(&[i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]]));
        attached_geometry(&mut x, meshes.iter().filter(|m| m.body.as_deref() == Some(b.name.as_str())));
        wrap_set(&mut x, system, Some(j.child));
        x.close("Body");
    }
    x.close("objects");
    x.close("BodySet");

    x.open_named("JointSet", "jointset");
    x.open("objects");
    for j in &joints {
        joint(&mut x, model, j);
    }
    x.close("objects");
    x.close("JointSet");

    x.open_named("ConstraintSet", "constraintset");
    x.open("objects");
    for c in &system.couplers {
        x.open_named("CoordinateCouplerConstraint", &c.name);
        x.leaf("isEnforced", bool_text(c.enforced));
        x.open("coupled_coordinates_function");
        function(&mut x, &c.function);
        x.close("coupled_coordinates_function");
        x.leaf("independent_coordinate_names", &model.q_names[c.independent]);
        x.leaf("dependent_coordinate_name", &model.q_names[c.dependent]);
        x.leaf("scale_factor", &num(c.scale));
        x.close("CoordinateCouplerConstraint");
    }
    x.close("objects");
    x.close("ConstraintSet");

    x.open_named("ForceSet", "forceset");
    x.open("objects");
    for a in &system.actuators {
        let v = &model.v_names[a.coordinate];
        if !coordinate_joint.contains_key(v.as_str()) {
            warnings.push(format!("coordinate actuator '{}' drives the quaternion joint speed '{v}', which OpenSim has no coordinate for; not written", a.name));
            continue;
        }
        x.open_named("CoordinateActuator", &a.name);
        x.leaf("min_control", &num(a.control_range[0]));
        x.leaf("max_control", &num(a.control_range[1]));
        x.leaf("coordinate", v);
        x.leaf("optimal_force", &num(a.optimal_force));
        x.close("CoordinateActuator");
    }
    for m in &system.muscles {
        muscle(&mut x, system, m, &frame, &q_socket);
    }
    let path_hill = system.muscles.iter().filter(|m| m.kind == MuscleKind::PathHill).count();
    if path_hill > 0 {
        warnings.push(format!("{path_hill} muscles follow Roller et al.'s path Hill law, which OpenSim lacks: written as rigid-tendon Millard2012EquilibriumMuscles with the same paths, F0, l0 and slack lengths"));
    }
    x.close("objects");
    x.close("ForceSet");

    marker_set(&mut x, model);
    x.close("Model");
    x.close("OpenSimDocument");

    let merged = model.nbodies() - joints.len();
    if merged > 0 {
        warnings.push(format!(
            "{merged} massless link bodies of multi-axis joints are folded into {} CustomJoints (the coordinates keep their names)",
            joints.iter().filter(|j| j.merged).count()
        ));
    }
    if let Some(d) = x.spline_deviation {
        warnings.push(format!("natural cubic splines, which OpenSim lacks, are written as SimmSplines through {RESAMPLE} points per knot interval, the same curve (largest difference {d:.1e})"));
    }
    if joints.iter().any(|j| matches!(j.form, Form::Free | Form::Ball)) {
        warnings.push("quaternion joints are written as OpenSim's FreeJoint/BallJoint: x-y-z body-fixed angle coordinates, speeds are angular velocities in the parent frame".into());
    }
    OsimExport { text: x.out, warnings }
}

/// An OpenSim marker set file (`MarkerSet`) of the model's markers, in their body frames.
pub fn marker_set_to_string(model: &Model) -> String {
    let mut x = Xml::default();
    x.line("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>");
    x.open("OpenSimDocument Version=\"40000\"");
    marker_set(&mut x, model);
    x.close("OpenSimDocument");
    x.out
}

/// An OpenSim scale set file (`ScaleSet`): one `Scale` per body of `model` with its factors
/// (x, y, z), ground first with ones, at full precision (OpenSim prints six digits).
pub fn scale_set_to_string(model: &Model, factors: &[Vector3<f64>]) -> String {
    let mut x = Xml::default();
    x.line("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>");
    x.open("OpenSimDocument Version=\"40000\"");
    x.open_named("ScaleSet", "scaleset");
    x.open("objects");
    let one = Vector3::repeat(1.0);
    for (name, f) in std::iter::once(("ground", &one)).chain(model.bodies.iter().map(|b| b.name.as_str()).zip(factors)) {
        x.open("Scale");
        x.leaf("scales", &vec3(f));
        x.leaf("segment", name);
        x.leaf("apply", "true");
        x.close("Scale");
    }
    x.close("objects");
    x.close("ScaleSet");
    x.close("OpenSimDocument");
    x.out
}

fn marker_set(x: &mut Xml, model: &Model) {
    x.open_named("MarkerSet", "markerset");
    x.open("objects");
    for m in &model.markers {
        x.open_named("Marker", &m.name);
        x.leaf("socket_parent_frame", &m.body.map_or_else(|| "/ground".to_string(), |b| format!("/bodyset/{}", model.bodies[b].name)));
        x.leaf("location", &vec3(&m.offset));
        x.leaf("fixed", "false");
        x.close("Marker");
    }
    x.close("objects");
    x.close("MarkerSet");
}

/// How a planned OpenSim joint moves.
enum Form {
    Weld,
    Free,
    Ball,
    Custom(CustomJoint),
}

/// One OpenSim joint: one Motus joint, or a chain of revolute joints through massless links.
struct Planned {
    name: String,
    parent: Option<BodyId>,
    child: BodyId,
    placement: Pose<f64>,
    child_placement: Pose<f64>,
    coordinates: Vec<Coordinate>,
    form: Form,
    merged: bool,
}

/// Whether body `b` is a massless link that only joins two revolute joints at one point: no
/// markers, path points or wrap surfaces, one child whose joint starts where `b`'s ends.
fn is_link(system: &Musculoskeletal, b: BodyId) -> Option<BodyId> {
    let model = &system.model;
    let body = &model.bodies[b];
    let [child] = model.children[b].as_slice() else { return None };
    let (j, next) = (&model.joints[b], &model.joints[*child]);
    let carries = model.markers.iter().any(|m| m.body == Some(b))
        || system.wrap_objects.iter().any(|w| w.body == Some(b))
        || system.muscles.iter().any(|m| m.path.points.iter().any(|p| p.body == Some(b)));
    let revolute = |m: &JointModel| matches!(m, JointModel::Revolute { .. });
    (body.mass == 0.0
        && !carries
        && revolute(&j.model)
        && revolute(&next.model)
        && j.child_placement == Pose::identity()
        && next.placement == Pose::identity())
    .then_some(*child)
}

fn revolute_axis(m: &JointModel) -> Vector3<f64> {
    match m {
        JointModel::Revolute { axis } => *axis,
        _ => Vector3::zeros(),
    }
}

/// Whether the rotation axes stay independent (OpenSim's SpatialTransform needs three
/// independent rotation axes).
fn independent(axes: &[Vector3<f64>]) -> bool {
    match axes {
        [a, b] => a.cross(b).norm() > 1e-6,
        [a, b, c] => Matrix3::from_columns(&[*a, *b, *c]).determinant().abs() > 1e-6,
        _ => true,
    }
}

/// A merged joint's name from its parts' names: their common leading and trailing
/// `_`-separated words (`hip_flexion_r_joint`, `hip_adduction_r_joint` → `hip_r_joint`).
fn merged_name(names: &[&str], child: &str, taken: &HashSet<String>) -> String {
    let words: Vec<Vec<&str>> = names.iter().map(|n| n.split('_').collect()).collect();
    let shortest = words.iter().map(Vec::len).min().unwrap_or(0);
    let lead = (0..shortest).take_while(|&k| words.iter().all(|w| w[k] == words[0][k])).count();
    let trail = (0..shortest - lead).take_while(|&k| words.iter().all(|w| w[w.len() - 1 - k] == words[0][words[0].len() - 1 - k])).count();
    let first = &words[0];
    let name = [&first[..lead], &first[first.len() - trail..]].concat().join("_");
    if lead > 0 && !taken.contains(&name) {
        name
    } else {
        format!("{child}_joint")
    }
}

/// A custom joint as its model file gave it (constant axes kept), its axes made unit as the
/// compiled joint has them.
fn as_written(c: &CustomJoint) -> CustomJoint {
    let unit = |axes: &[TransformAxis]| axes.iter().map(|a| TransformAxis { axis: a.axis / a.axis.norm(), ..a.clone() }).collect();
    CustomJoint { rotations: unit(&c.rotations), translations: unit(&c.translations) }
}

fn plan_joints(system: &Musculoskeletal) -> Vec<Planned> {
    let model = &system.model;
    let mut taken: HashSet<String> = model.joints.iter().map(|j| j.name.clone()).collect();
    let mut consumed = vec![false; model.nbodies()];
    let mut out = vec![];
    for start in 0..model.nbodies() {
        if consumed[start] {
            continue;
        }
        let mut chain = vec![start];
        if matches!(model.joints[start].model, JointModel::Revolute { .. }) {
            while chain.len() < 3 {
                let Some(next) = is_link(system, *chain.last().unwrap_or(&start)) else { break };
                let axes: Vec<Vector3<f64>> = chain.iter().chain([&next]).map(|&b| revolute_axis(&model.joints[b].model)).collect();
                if !independent(&axes) {
                    break;
                }
                chain.push(next);
            }
        }
        let last = chain[chain.len() - 1];
        for &b in &chain {
            consumed[b] = true;
        }
        let first = &model.joints[start];
        let mut planned = Planned {
            name: first.name.clone(),
            parent: model.bodies[start].parent,
            child: last,
            placement: first.placement,
            child_placement: model.joints[last].child_placement,
            coordinates: vec![],
            form: Form::Weld,
            merged: chain.len() > 1,
        };
        if chain.len() > 1 {
            let names: Vec<&str> = chain.iter().map(|&b| model.joints[b].name.as_str()).collect();
            planned.name = merged_name(&names, &model.bodies[last].name, &taken);
            taken.insert(planned.name.clone());
            let rotations = chain
                .iter()
                .enumerate()
                .map(|(k, &b)| TransformAxis { axis: revolute_axis(&model.joints[b].model), coordinate: Some(k), function: Function::identity() })
                .collect();
            planned.coordinates = chain.iter().map(|&b| model.joints[b].coordinates[0].clone()).collect();
            planned.form = Form::Custom(CustomJoint { rotations, translations: vec![] });
        } else {
            let j = first;
            planned.coordinates = j.coordinates.clone();
            let axis = |axis: Vector3<f64>| TransformAxis { axis, coordinate: Some(0), function: Function::identity() };
            planned.form = match &j.model {
                JointModel::Weld => Form::Weld,
                JointModel::Revolute { axis: a } => Form::Custom(CustomJoint { rotations: vec![axis(*a)], translations: vec![] }),
                JointModel::Prismatic { axis: a } => Form::Custom(CustomJoint { rotations: vec![], translations: vec![axis(*a)] }),
                JointModel::Custom(c) => Form::Custom(c.clone()),
                JointModel::Axes(chain) => Form::Custom(match &j.kind {
                    JointKind::Custom(c) => as_written(c),
                    _ => chain.to_custom(),
                }),
                JointModel::Free | JointModel::Spherical => {
                    let angle = |s: &str| Coordinate { range: [-std::f64::consts::PI, std::f64::consts::PI], ..Coordinate::new(format!("{}_{s}", j.name), CoordinateKind::Rotational) };
                    planned.coordinates = vec![angle("rx"), angle("ry"), angle("rz")];
                    if matches!(j.model, JointModel::Free) {
                        for s in ["tx", "ty", "tz"] {
                            planned.coordinates.push(Coordinate { range: [-10.0, 10.0], ..Coordinate::new(format!("{}_{s}", j.name), CoordinateKind::Translational) });
                        }
                        Form::Free
                    } else {
                        Form::Ball
                    }
                }
            };
        }
        out.push(planned);
    }
    out
}

fn joint(x: &mut Xml, model: &Model, j: &Planned) {
    let tag = match j.form {
        Form::Weld => "WeldJoint",
        Form::Free => "FreeJoint",
        Form::Ball => "BallJoint",
        Form::Custom(_) => "CustomJoint",
    };
    let parent_body = j.parent.map_or("ground", |p| model.bodies[p].name.as_str());
    let child_body = model.bodies[j.child].name.as_str();
    let parent_path = if j.parent.is_some() { format!("/bodyset/{parent_body}") } else { "/ground".to_string() };
    let child_path = format!("/bodyset/{child_body}");
    let offset = |pose: &Pose<f64>| pose != &Pose::identity();
    let parent_frame = format!("{parent_body}_offset");
    let child_frame = format!("{child_body}_offset");
    x.open_named(tag, &j.name);
    x.leaf("socket_parent_frame", if offset(&j.placement) { &parent_frame } else { &parent_path });
    x.leaf("socket_child_frame", if offset(&j.child_placement) { &child_frame } else { &child_path });
    if j.coordinates.is_empty() {
        x.empty("coordinates");
    } else {
        x.open("coordinates");
        for c in &j.coordinates {
            x.open_named("Coordinate", &c.name);
            x.leaf("default_value", &num(c.default));
            x.leaf("default_speed_value", "0");
            x.leaf("range", &list(&finite_range(c)));
            x.leaf("clamped", bool_text(c.clamped));
            x.leaf("locked", bool_text(c.locked));
            x.close("Coordinate");
        }
        x.close("coordinates");
    }
    if offset(&j.placement) || offset(&j.child_placement) {
        x.open("frames");
        for (show, name, base, pose) in [(offset(&j.placement), &parent_frame, &parent_path, &j.placement), (offset(&j.child_placement), &child_frame, &child_path, &j.child_placement)] {
            if show {
                x.open_named("PhysicalOffsetFrame", name);
                x.leaf("socket_parent", base);
                x.leaf("translation", &vec3(&pose.translation));
                x.leaf("orientation", &list(&xyz_body_from_rotation(&pose.rotation)));
                x.close("PhysicalOffsetFrame");
            }
        }
        x.close("frames");
    }
    if let Form::Custom(c) = &j.form {
        x.open("SpatialTransform");
        for (kind, axes) in [("rotation", &c.rotations), ("translation", &c.translations)] {
            for (k, (axis, used)) in completed_axes(axes).into_iter().enumerate() {
                x.open_named("TransformAxis", &format!("{kind}{}", k + 1));
                match used {
                    Some(t) => {
                        x.leaf("coordinates", &t.coordinate.map(|i| j.coordinates[i].name.clone()).unwrap_or_default());
                        x.leaf("axis", &vec3(&axis));
                        function(x, &t.function);
                    }
                    None => {
                        x.empty("coordinates");
                        x.leaf("axis", &vec3(&axis));
                        function(x, &Function::Constant(0.0));
                    }
                }
                x.close("TransformAxis");
            }
        }
        x.close("SpatialTransform");
    }
    x.close(tag);
}

/// OpenSim's range is finite: an unbounded side becomes ±π rad or ±10 m, or one unit past
/// the other bound (the coordinate is not clamped then, so the value does not matter).
fn finite_range(c: &Coordinate) -> [f64; 2] {
    let wide = if c.kind == CoordinateKind::Translational { 10.0 } else { std::f64::consts::PI };
    let [lo, hi] = c.range;
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => [lo, hi],
        (true, false) => [lo, wide.max(lo + 1.0)],
        (false, true) => [(-wide).min(hi - 1.0), hi],
        (false, false) => [-wide, wide],
    }
}

/// The three axes of a rotation or translation set: the used ones in order, then unit
/// axes independent of them with constant zero functions.
fn completed_axes(used: &[TransformAxis]) -> Vec<(Vector3<f64>, Option<&TransformAxis>)> {
    let mut out: Vec<(Vector3<f64>, Option<&TransformAxis>)> = used.iter().map(|t| (t.axis, Some(t))).collect();
    let mut basis: Vec<Vector3<f64>> = vec![];
    for t in used {
        let mut v = t.axis;
        for b in &basis {
            v -= b * b.dot(&v);
        }
        if v.norm() > 1e-9 {
            basis.push(v.normalize());
        }
    }
    for e in [Vector3::x(), Vector3::y(), Vector3::z()] {
        if out.len() == 3 {
            break;
        }
        let mut v = e;
        for b in &basis {
            v -= b * b.dot(&v);
        }
        if v.norm() > 1e-6 {
            basis.push(v.normalize());
            out.push((e, None));
        }
    }
    out
}

fn wrap_set(x: &mut Xml, system: &Musculoskeletal, body: Option<BodyId>) {
    let wraps: Vec<_> = system.wrap_objects.iter().filter(|w| w.body == body).collect();
    if wraps.is_empty() {
        return;
    }
    x.open_named("WrapObjectSet", "wrapobjectset");
    x.open("objects");
    for w in wraps {
        let tag = w.shape.type_name();
        x.open_named(tag, &w.name);
        x.leaf("active", bool_text(w.active));
        x.leaf("xyz_body_rotation", &list(&xyz_body_from_rotation(&w.pose.rotation)));
        x.leaf("translation", &vec3(&w.pose.translation));
        let quadrant = match w.quadrant {
            Quadrant::All => "all".to_string(),
            Quadrant::Half { axis, sign } => format!("{}{}", if sign < 0 { "-" } else { "" }, ["x", "y", "z"][axis.min(2)]),
        };
        x.leaf("quadrant", &quadrant);
        match w.shape {
            WrapShape::Cylinder { radius, length } => {
                x.leaf("radius", &num(radius));
                x.leaf("length", &num(length));
            }
            WrapShape::Sphere { radius } => x.leaf("radius", &num(radius)),
            WrapShape::Ellipsoid { radii } => x.leaf("dimensions", &list(&radii)),
            WrapShape::Torus { inner_radius, outer_radius } => {
                x.leaf("inner_radius", &num(inner_radius));
                x.leaf("outer_radius", &num(outer_radius));
            }
        }
        x.close(tag);
    }
    x.close("objects");
    x.close("WrapObjectSet");
}

fn muscle(
    x: &mut Xml,
    system: &Musculoskeletal,
    m: &Muscle,
    frame: &dyn Fn(Option<BodyId>) -> String,
    q_socket: &dyn Fn(usize) -> Option<String>,
) {
    let tag = match m.kind {
        MuscleKind::PathHill => "Millard2012EquilibriumMuscle",
        k => k.type_name(),
    };
    x.open_named(tag, &m.name);
    x.open_named("GeometryPath", "path");
    x.open("PathPointSet");
    x.open("objects");
    let mut names: HashSet<String> = HashSet::new();
    for (k, p) in m.path.points.iter().enumerate() {
        let mut name = if p.name.is_empty() { format!("{}-P{}", m.name, k + 1) } else { p.name.clone() };
        while !names.insert(name.clone()) {
            name = format!("{name}_{}", k + 1);
        }
        match &p.kind {
            PointKind::Fixed => {
                x.open_named("PathPoint", &name);
                x.leaf("socket_parent_frame", &frame(p.body));
                x.leaf("location", &vec3(&p.location));
                x.close("PathPoint");
            }
            PointKind::Conditional { coordinate, range } => {
                x.open_named("ConditionalPathPoint", &name);
                x.leaf("socket_parent_frame", &frame(p.body));
                x.leaf("location", &vec3(&p.location));
                x.leaf("range", &list(range));
                x.leaf("socket_coordinate", &q_socket(*coordinate).unwrap_or_default());
                x.close("ConditionalPathPoint");
            }
            PointKind::Moving { components } => {
                let any = components.iter().flatten().map(|(q, _)| *q).next().unwrap_or(0);
                x.open_named("MovingPathPoint", &name);
                x.leaf("socket_parent_frame", &frame(p.body));
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let (q, f) = match &components[k] {
                        Some((q, f)) => (*q, f.clone()),
                        None => (any, Function::Constant(p.location[k])),
                    };
                    x.open(&format!("{axis}_location"));
                    function(x, &f);
                    x.close(&format!("{axis}_location"));
                    x.leaf(&format!("socket_{axis}_coordinate"), &q_socket(q).unwrap_or_default());
                }
                x.close("MovingPathPoint");
            }
        }
    }
    x.close("objects");
    x.close("PathPointSet");
    if !m.path.wraps.is_empty() {
        x.open("PathWrapSet");
        x.open("objects");
        for (k, w) in m.path.wraps.iter().enumerate() {
            x.open_named("PathWrap", &format!("pathwrap{}", k + 1));
            x.leaf("wrap_object", &system.wrap_objects[w.wrap].name);
            let method = match w.method {
                WrapMethod::Hybrid => "hybrid",
                WrapMethod::Axial => "axial",
                WrapMethod::Midpoint => "midpoint",
            };
            x.leaf("method", method);
            let end = |r: Option<usize>| r.map_or(-1.0, |i| (i + 1) as f64);
            x.leaf("range", &list(&[end(w.range[0]), end(w.range[1])]));
            x.close("PathWrap");
        }
        x.close("objects");
        x.close("PathWrapSet");
    }
    x.close("GeometryPath");
    x.leaf("max_isometric_force", &num(m.max_isometric_force));
    x.leaf("optimal_fiber_length", &num(m.optimal_fiber_length));
    x.leaf("tendon_slack_length", &num(m.tendon_slack_length));
    x.leaf("pennation_angle_at_optimal", &num(m.pennation_angle_at_optimal));
    x.leaf("max_contraction_velocity", &num(m.max_contraction_velocity));
    x.leaf("ignore_tendon_compliance", bool_text(m.rigid_tendon || m.kind == MuscleKind::PathHill));
    x.leaf("activation_time_constant", &num(m.activation_time_constant));
    x.leaf("deactivation_time_constant", &num(m.deactivation_time_constant));
    match &m.curves {
        MuscleCurves::Thelen2003 { kshape_active, kshape_passive, fmax_muscle_strain, fmax_tendon_strain, af, flen } => {
            x.leaf("minimum_activation", &num(m.minimum_activation));
            x.leaf("FmaxTendonStrain", &num(*fmax_tendon_strain));
            x.leaf("FmaxMuscleStrain", &num(*fmax_muscle_strain));
            x.leaf("KshapeActive", &num(*kshape_active));
            x.leaf("KshapePassive", &num(*kshape_passive));
            x.leaf("Af", &num(*af));
            x.leaf("Flen", &num(*flen));
        }
        MuscleCurves::PathHill { .. } => {
            x.leaf("minimum_activation", &num(m.minimum_activation));
            x.leaf("fiber_damping", "0");
        }
        MuscleCurves::DeGroote2016 { active_force_width_scale, passive_strain, tendon_strain, fiber_damping } => {
            x.leaf("active_force_width_scale", &num(*active_force_width_scale));
            x.leaf("passive_fiber_strain_at_one_norm_force", &num(*passive_strain));
            x.leaf("tendon_strain_at_one_norm_force", &num(*tendon_strain));
            x.leaf("fiber_damping", &num(*fiber_damping));
        }
        MuscleCurves::Millard2012(c) => {
            x.leaf("minimum_activation", &num(m.minimum_activation));
            millard(x, c);
        }
    }
    x.close(tag);
}

fn millard(x: &mut Xml, c: &MillardCurves) {
    x.leaf("fiber_damping", &num(c.fiber_damping));
    let a = &c.active;
    x.open_named("ActiveForceLengthCurve", "ActiveForceLengthCurve");
    x.leaf("min_norm_active_fiber_length", &num(a.min_norm_active_fiber_length));
    x.leaf("transition_norm_fiber_length", &num(a.transition_norm_fiber_length));
    x.leaf("max_norm_active_fiber_length", &num(a.max_norm_active_fiber_length));
    x.leaf("shallow_ascending_slope", &num(a.shallow_ascending_slope));
    x.leaf("minimum_value", &num(a.minimum_value));
    x.close("ActiveForceLengthCurve");
    let v = &c.velocity;
    x.open_named("ForceVelocityCurve", "ForceVelocityCurve");
    x.leaf("concentric_slope_at_vmax", &num(v.concentric_slope_at_vmax));
    x.leaf("concentric_slope_near_vmax", &num(v.concentric_slope_near_vmax));
    x.leaf("isometric_slope", &num(v.isometric_slope));
    x.leaf("eccentric_slope_at_vmax", &num(v.eccentric_slope_at_vmax));
    x.leaf("eccentric_slope_near_vmax", &num(v.eccentric_slope_near_vmax));
    x.leaf("max_eccentric_velocity_force_multiplier", &num(v.max_eccentric_velocity_force_multiplier));
    x.leaf("concentric_curviness", &num(v.concentric_curviness));
    x.leaf("eccentric_curviness", &num(v.eccentric_curviness));
    x.close("ForceVelocityCurve");
    let p = &c.passive;
    x.open_named("FiberForceLengthCurve", "FiberForceLengthCurve");
    x.leaf("strain_at_zero_force", &num(p.strain_at_zero_force));
    x.leaf("strain_at_one_norm_force", &num(p.strain_at_one_norm_force));
    x.leaf("stiffness_at_low_force", &num(p.stiffness_at_low_force));
    x.leaf("stiffness_at_one_norm_force", &num(p.stiffness_at_one_norm_force));
    x.leaf("curviness", &num(p.curviness));
    x.close("FiberForceLengthCurve");
    let t = &c.tendon;
    x.open_named("TendonForceLengthCurve", "TendonForceLengthCurve");
    x.leaf("strain_at_one_norm_force", &num(t.strain_at_one_norm_force));
    x.leaf("stiffness_at_one_norm_force", &num(t.stiffness_at_one_norm_force));
    x.leaf("norm_force_at_toe_end", &num(t.norm_force_at_toe_end));
    x.leaf("curviness", &num(t.curviness));
    x.close("TendonForceLengthCurve");
}

fn function(x: &mut Xml, f: &Function) {
    match f {
        Function::Constant(v) => {
            x.open_named("Constant", "function");
            x.leaf("value", &num(*v));
            x.close("Constant");
        }
        Function::Linear { slope, intercept } => {
            x.open_named("LinearFunction", "function");
            x.leaf("coefficients", &list(&[*slope, *intercept]));
            x.close("LinearFunction");
        }
        Function::NaturalCubicSpline(s) => {
            let (xs, ys, deviation) = resampled(s);
            x.spline_deviation = Some(x.spline_deviation.unwrap_or(0.0).max(deviation));
            spline(x, "SimmSpline", &xs, &ys)
        }
        Function::FmmSpline(s) => spline(x, "SimmSpline", s.x(), s.y()),
        Function::Polynomial(c) => {
            x.open_named("PolynomialFunction", "function");
            x.leaf("coefficients", &list(c));
            x.close("PolynomialFunction");
        }
        Function::Multiplier { scale, function: inner } => {
            x.open_named("MultiplierFunction", "function");
            x.open("function");
            function(x, inner);
            x.close("function");
            x.leaf("scale", &num(*scale));
            x.close("MultiplierFunction");
        }
    }
}

/// Points per knot interval when a natural cubic spline is resampled.
const RESAMPLE: usize = 3;

/// OpenSim has no natural cubic spline (it reads `<NaturalCubicSpline>` as an old name of
/// `SimmSpline`), so one is written as a SimmSpline through [`RESAMPLE`] points per knot
/// interval. This is exact: the natural spline is a C² cubic spline on the refined knots and,
/// being one cubic over the first and the last four points, meets the end conditions of
/// Forsythe, Malcolm & Moler (1977), so it is the SimmSpline through those points. Returns the
/// points and the largest difference, measured at eight points per new interval from one
/// knot interval before the first knot to one after the last (both continue linearly there).
fn resampled(s: &NaturalCubicSpline) -> (Vec<f64>, Vec<f64>, f64) {
    let knots = s.x();
    let mut xs = vec![knots[0]];
    for w in knots.windows(2) {
        xs.extend((1..=RESAMPLE).map(|k| w[0] + (w[1] - w[0]) * k as f64 / RESAMPLE as f64));
    }
    let ys: Vec<f64> = xs.iter().map(|&t| s.eval(t).0).collect();
    let Ok(fmm) = FmmSpline::new(xs.clone(), ys.clone()) else { return (knots.to_vec(), s.y().to_vec(), f64::INFINITY) };
    let n = knots.len();
    let (first, last) = (knots[1] - knots[0], knots[n - 1] - knots[n - 2]);
    let (lo, hi) = (knots[0] - first, knots[n - 1] + last);
    let samples = 8 * RESAMPLE * (n + 1);
    let deviation = (0..=samples)
        .map(|k| lo + (hi - lo) * k as f64 / samples as f64)
        .map(|t| (fmm.eval(t).0 - s.eval(t).0).abs())
        .fold(0.0, f64::max);
    (xs, ys, deviation)
}

fn spline(x: &mut Xml, tag: &str, xs: &[f64], ys: &[f64]) {
    x.open_named(tag, "function");
    x.leaf("x", &list(xs));
    x.leaf("y", &list(ys));
    x.close(tag);
}

/// A number as Rust's shortest round-trip form, which OpenSim reads back exactly.
fn num(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 { "Inf" } else { "-Inf" }.to_string()
    } else if v == v.trunc() && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:?}")
    }
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ")
}

fn vec3(v: &Vector3<f64>) -> String {
    list(&[v.x, v.y, v.z])
}

fn bool_text(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// An indented XML writer; text and attribute values are escaped.
#[derive(Default)]
struct Xml {
    out: String,
    depth: usize,
    /// The largest error of a resampled natural cubic spline, if any was written.
    spline_deviation: Option<f64>,
}

impl Xml {
    fn indent(&mut self) {
        self.out.extend(std::iter::repeat_n(' ', 2 * self.depth));
    }
    fn line(&mut self, s: &str) {
        self.indent();
        self.out.push_str(s);
        self.out.push('\n');
    }
    fn open(&mut self, tag: &str) {
        self.indent();
        let _ = writeln!(self.out, "<{tag}>");
        self.depth += 1;
    }
    fn open_named(&mut self, tag: &str, name: &str) {
        self.indent();
        let _ = writeln!(self.out, "<{tag} name=\"{}\">", escape(name));
        self.depth += 1;
    }
    fn close(&mut self, tag: &str) {
        self.depth = self.depth.saturating_sub(1);
        let tag = tag.split(' ').next().unwrap_or(tag);
        self.indent();
        let _ = writeln!(self.out, "</{tag}>");
    }
    fn leaf(&mut self, tag: &str, text: &str) {
        self.indent();
        let _ = writeln!(self.out, "<{tag}>{}</{tag}>", escape(text));
    }
    fn empty(&mut self, tag: &str) {
        self.indent();
        let _ = writeln!(self.out, "<{tag} />");
    }
}

fn escape(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains(['&', '<', '>', '"']) {
        s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").into()
    } else {
        s.into()
    }
}
