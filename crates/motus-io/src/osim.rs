//! OpenSim model files (`.osim`: 4.x, and 3.x files read as OpenSim 4 upgrades them) and
//! marker-set files (4.x, and 3.x marker sets that name their `<body>`).
//!
//! Read as OpenSim reads them: scoped element names (`<HuntCrossleyForce::ContactParameters>`,
//! see [`crate::xml`]), point masses and other degenerate or triangle-breaking inertias and
//! massless end bodies load with one warning per body ([`OsimModel::warnings`]); forward
//! dynamics then fails naming the singular joint.
//!
//! | OpenSim | Motus |
//! |---|---|
//! | `Ground`, `Body` (mass, `mass_center`, `inertia` Ixx Iyy Izz Ixy Ixz Iyz about the COM) | [`motus_core::BodySpec`] (mass 0 → massless) |
//! | `PhysicalOffsetFrame` (translation, x-y-z body-fixed `orientation`, nested) | joint `placement` / `child_placement`, marker and path-point offsets |
//! | `PinJoint` (z), `SliderJoint` (x), `WeldJoint`, `UniversalJoint` (x then y) | revolute, prismatic, weld, universal |
//! | `BallJoint`, `GimbalJoint` (x-y-z body-fixed angles), `FreeJoint` (angles then parent-frame translations), `PlanarJoint` (rz, tx, ty) | custom joints with those axes; speeds are the coordinate rates (for `BallJoint` and `FreeJoint` OpenSim's speeds are instead the angular velocity in the parent frame, so a states file's `/speed` columns are never read: coordinates come from its `/value` columns and are differentiated, and Motus's own `_speed` columns are angle rates) |
//! | `CustomJoint` `SpatialTransform` (rotation1-3 body-fixed in sequence, translation1-3 in the parent frame) | [`motus_core::CustomJoint`]; axes whose function is the constant 0 are dropped |
//! | `Constant`, `LinearFunction`, `SimmSpline`, `NaturalCubicSpline`, `PolynomialFunction`, `MultiplierFunction` | [`motus_core::Function`] (`SimmSpline` → `FmmSpline`; OpenSim reads `NaturalCubicSpline` as an old name of `SimmSpline`, and so does Motus) |
//! | `Coordinate` (default, range, clamped, locked) | [`motus_core::Coordinate`] |
//! | `CoordinateCouplerConstraint` (one independent coordinate) | [`CoordinateCoupler`] |
//! | `Marker`, `MarkerSet` | markers |
//! | `Thelen2003Muscle`, `Millard2012EquilibriumMuscle`, `DeGrooteFregly2016Muscle` (other muscles mapped to the closest, with a warning) | [`Muscle`] |
//! | `GeometryPath`: `PathPoint`, `ConditionalPathPoint`, `MovingPathPoint`, `PathWrap` | [`motus_muscle::GeometryPath`] |
//! | `WrapCylinder`, `WrapSphere`, `WrapEllipsoid`, `WrapTorus` (quadrant, active) | [`WrapObject`] |
//! | `CoordinateActuator` | [`CoordinateActuator`] |
//!
//! Everything else that affects mechanics (other forces, constraints, contact geometry,
//! probes, controllers) is listed in [`OsimModel::unsupported`] by its XML path, e.g.
//! `/OpenSimDocument/Model/ForceSet/objects/PointActuator[name=arm_r_pt]`.

use crate::error::IoError;
use motus_core::spatial::rotation_xyz_body;
use motus_core::{
    BodySpec, Coordinate, CoordinateKind, CustomJoint, FmmSpline, Function, JointKind, JointSpec, ModelBuilder,
    Pose, TransformAxis,
};
use motus_muscle::millard::{ActiveForceLength, FiberForceLength, ForceVelocity, MillardCurves, TendonForceLength};
use motus_muscle::{
    CoordinateActuator, CoordinateCoupler, GeometryPath, Muscle, MuscleCurves, MuscleKind, Musculoskeletal, PathPoint, PathWrap,
    PointKind, Quadrant, WrapMethod, WrapObject, WrapShape,
};
use nalgebra::{Matrix3, Vector3};
use roxmltree::{Document, Node};
use std::collections::HashMap;
use std::path::Path;

/// A model read from an `.osim` file, with what could not be represented.
#[derive(Debug, Clone)]
pub struct OsimModel {
    /// The model with its muscles.
    pub system: Musculoskeletal,
    /// Elements that were ignored, by XML path.
    pub unsupported: Vec<String>,
    /// Elements read approximately (e.g. a muscle type mapped to the closest supported one).
    pub warnings: Vec<String>,
    /// The display meshes attached to the bodies and ground.
    pub meshes: Vec<crate::geometry::MeshRef>,
}

/// Reads an `.osim` file.
pub fn read_file(path: &Path) -> Result<OsimModel, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    parse(&text, path)
}

/// Parses `.osim` text; `path` names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<OsimModel, IoError> {
    parse_with_markers(text, path, None)
}

fn parse_with_markers(text: &str, path: &Path, markers: Option<Vec<(String, String, Vector3<f64>)>>) -> Result<OsimModel, IoError> {
    let text = crate::xml::scoped_names(text);
    let doc = crate::xml::parse(path, &text)?;
    let cx = Cx { path, doc: &doc };
    let root = doc.root_element();
    let model_node = if root.has_tag_name("OpenSimDocument") { cx.child(root, "Model") } else { None };
    let Some(model_node) = model_node else {
        return Err(cx.err(root, "expected <OpenSimDocument> containing a <Model>"));
    };
    let version = root.attribute("Version").and_then(|v| v.trim().parse::<u32>().ok()).unwrap_or(40000);
    if version < 30000 {
        return Err(cx.err(
            root,
            &format!("OpenSim document version {version}: model files from OpenSim 3 (Version 30000) on are read; open and save this one in OpenSim to convert it"),
        ));
    }
    let mut reader = Reader::new(cx, model_node);
    reader.v3 = version < 40000;
    let mut model = reader.read(markers)?;
    model.meshes = crate::geometry::meshes_in(&doc, path)?;
    Ok(model)
}

/// Reads a marker-set file (OpenSim 4 `socket_parent_frame` or 3.x `body`) and returns
/// `(name, body, location in the body frame)`; frames are resolved against `system`.
pub fn read_marker_set(path: &Path) -> Result<Vec<(String, String, Vector3<f64>)>, IoError> {
    let text = std::fs::read_to_string(path).map_err(|source| IoError::Read { path: path.to_path_buf(), source })?;
    let text = crate::xml::scoped_names(&text);
    let doc = crate::xml::parse(path, &text)?;
    let cx = Cx { path, doc: &doc };
    let mut out = vec![];
    let Some(set) = doc.descendants().find(|n| n.has_tag_name("MarkerSet")) else {
        return Err(cx.err(doc.root_element(), "expected a <MarkerSet>"));
    };
    for m in set.descendants().filter(|n| n.has_tag_name("Marker")) {
        let name = cx.name(m)?;
        let body = match (cx.text(m, "socket_parent_frame"), cx.text(m, "body")) {
            (Some(f), _) => last_segment(f).to_string(),
            (None, Some(b)) => b.trim().to_string(),
            (None, None) => return Err(cx.err(m, "marker needs <socket_parent_frame> or <body>")),
        };
        out.push((name, body, cx.vec3(m, "location")?));
    }
    Ok(out)
}

/// Replaces or adds markers, as OpenSim's `Model::updateMarkerSet` does.
fn apply_marker_set(builder: &mut ModelBuilder, markers: Vec<(String, String, Vector3<f64>)>) {
    for (name, body, location) in markers {
        let body = if body == "ground" { body } else { body.rsplit('/').next().unwrap_or(&body).to_string() };
        match builder.markers.iter_mut().find(|m| m.0 == name) {
            Some(m) => *m = (name, body, location),
            None => builder.markers.push((name, body, location)),
        }
    }
}

fn last_segment(p: &str) -> &str {
    p.trim().trim_end_matches('/').rsplit('/').next().unwrap_or("")
}

#[derive(Clone, Copy)]
struct Cx<'a, 'input> {
    path: &'a Path,
    doc: &'a Document<'input>,
}

impl<'a, 'input> Cx<'a, 'input> {
    fn line(&self, n: Node) -> usize {
        self.doc.text_pos_at(n.range().start).row as usize
    }

    fn err(&self, n: Node, msg: &str) -> IoError {
        IoError::Parse { path: self.path.to_path_buf(), line: Some(self.line(n)), message: format!("{}: {msg}", xml_path(n)) }
    }

    fn child<'b>(&self, n: Node<'b, 'input>, tag: &str) -> Option<Node<'b, 'input>> {
        n.children().find(|c| c.has_tag_name(tag))
    }

    fn text<'b>(&self, n: Node<'b, 'input>, tag: &str) -> Option<&'b str> {
        self.child(n, tag).map(|c| c.text().unwrap_or(""))
    }

    fn name(&self, n: Node) -> Result<String, IoError> {
        match n.attribute("name") {
            Some(s) if !s.trim().is_empty() => Ok(s.trim().to_string()),
            _ => Err(self.err(n, "missing the name attribute")),
        }
    }

    fn numbers(&self, n: Node, tag: &str) -> Result<Option<Vec<f64>>, IoError> {
        self.numbers_in(n, tag, false)
    }

    fn numbers_in(&self, n: Node, tag: &str, allow_infinite: bool) -> Result<Option<Vec<f64>>, IoError> {
        let Some(c) = self.child(n, tag) else { return Ok(None) };
        let text = c.text().unwrap_or("");
        let mut out = vec![];
        for tok in text.split_whitespace() {
            let v: f64 = tok.parse().map_err(|_| self.err(c, &format!("'{tok}' is not a number")))?;
            if v.is_nan() || (!allow_infinite && !v.is_finite()) {
                return Err(self.err(c, &format!("'{tok}' is not finite")));
            }
            out.push(v);
        }
        Ok(Some(out))
    }

    /// `count` numbers from `<tag>`; an empty element counts as absent.
    fn numbers_n(&self, n: Node, tag: &str, count: usize) -> Result<Option<Vec<f64>>, IoError> {
        if self.is_blank(n, tag) {
            return Ok(None);
        }
        match self.numbers(n, tag)? {
            Some(v) if v.len() != count => {
                let c = self.child(n, tag).unwrap_or(n);
                Err(self.err(c, &format!("expected {count} numbers, got {}", v.len())))
            }
            other => Ok(other),
        }
    }

    fn vec3(&self, n: Node, tag: &str) -> Result<Vector3<f64>, IoError> {
        match self.numbers_n(n, tag, 3)? {
            Some(v) => Ok(Vector3::new(v[0], v[1], v[2])),
            None => Err(self.err(n, &format!("missing <{tag}>"))),
        }
    }

    fn vec3_or(&self, n: Node, tag: &str, default: Vector3<f64>) -> Result<Vector3<f64>, IoError> {
        Ok(self.numbers_n(n, tag, 3)?.map(|v| Vector3::new(v[0], v[1], v[2])).unwrap_or(default))
    }

    /// Whether the optional element `<tag>` is present but empty, which OpenSim reads as its
    /// default value.
    fn is_blank(&self, n: Node, tag: &str) -> bool {
        self.child(n, tag).is_some_and(|c| c.text().unwrap_or("").trim().is_empty())
    }

    fn scalar(&self, n: Node, tag: &str) -> Result<Option<f64>, IoError> {
        Ok(self.numbers_n(n, tag, 1)?.map(|v| v[0]))
    }

    fn bound_or(&self, n: Node, tag: &str, default: f64) -> Result<f64, IoError> {
        match self.numbers_in(n, tag, true)?.as_deref() {
            None => Ok(default),
            Some([v]) => Ok(*v),
            Some(v) => Err(self.err(n, &format!("<{tag}> needs one number, got {}", v.len()))),
        }
    }

    fn scalar_or(&self, n: Node, tag: &str, default: f64) -> Result<f64, IoError> {
        Ok(self.scalar(n, tag)?.unwrap_or(default))
    }

    fn flag(&self, n: Node, tag: &str, default: bool) -> Result<bool, IoError> {
        match self.text(n, tag).map(str::trim) {
            None => Ok(default),
            Some("true") | Some("1") => Ok(true),
            Some("false") | Some("0") => Ok(false),
            Some(other) => Err(self.err(n, &format!("<{tag}> must be true or false, got '{other}'"))),
        }
    }

    fn objects<'b>(&self, set: Node<'b, 'input>) -> impl Iterator<Item = Node<'b, 'input>> {
        set.children().filter(|c| c.has_tag_name("objects")).flat_map(|o| o.children().filter(|c| c.is_element()))
    }

    fn function(&self, n: Node) -> Result<Function, IoError> {
        let tag = n.tag_name().name();
        let f = match tag {
            "Constant" => Function::Constant(self.scalar(n, "value")?.ok_or_else(|| self.err(n, "missing <value>"))?),
            "LinearFunction" => {
                let c = self.numbers_n(n, "coefficients", 2)?.ok_or_else(|| self.err(n, "missing <coefficients>"))?;
                Function::Linear { slope: c[0], intercept: c[1] }
            }
            "SimmSpline" | "NaturalCubicSpline" => {
                let x = self.numbers(n, "x")?.ok_or_else(|| self.err(n, "missing <x>"))?;
                let y = self.numbers(n, "y")?.ok_or_else(|| self.err(n, "missing <y>"))?;
                FmmSpline::new(x, y).map(Function::FmmSpline).map_err(|e| self.err(n, &e.to_string()))?
            }
            "PolynomialFunction" => {
                let c = self.numbers(n, "coefficients")?.ok_or_else(|| self.err(n, "missing <coefficients>"))?;
                Function::Polynomial(c)
            }
            "MultiplierFunction" => {
                let inner = self
                    .child(n, "function")
                    .and_then(|f| f.children().find(|c| c.is_element()))
                    .ok_or_else(|| self.err(n, "missing the wrapped <function>"))?;
                Function::Multiplier { scale: self.scalar_or(n, "scale", 1.0)?, function: Box::new(self.function(inner)?) }
            }
            other => {
                return Err(self.err(
                    n,
                    &format!("function type {other} is not supported (Constant, LinearFunction, SimmSpline, NaturalCubicSpline, PolynomialFunction, MultiplierFunction)"),
                ))
            }
        };
        f.validate().map_err(|e| self.err(n, &e.to_string()))?;
        Ok(f)
    }

    /// The function element inside `n` (an element that is not `coordinates` or `axis`).
    /// In 3.x files the function sits inside a `<function>` element.
    fn function_in(&self, n: Node) -> Result<Function, IoError> {
        let mut f = n
            .children()
            .find(|c| c.is_element() && !matches!(c.tag_name().name(), "coordinates" | "axis"))
            .ok_or_else(|| self.err(n, "missing a function"))?;
        if f.has_tag_name("function") {
            f = f.children().find(|c| c.is_element()).ok_or_else(|| self.err(f, "missing a function"))?;
        }
        self.function(f)
    }
}

/// `/OpenSimDocument/Model/BodySet/objects/Body[name=femur_r]`.
fn xml_path(n: Node) -> String {
    let mut parts: Vec<String> = n
        .ancestors()
        .filter(|a| a.is_element())
        .map(|a| match a.attribute("name") {
            Some(name) => format!("{}[name={name}]", crate::xml::display_name(a.tag_name().name())),
            None => crate::xml::display_name(a.tag_name().name()).into_owned(),
        })
        .collect();
    parts.reverse();
    format!("/{}", parts.join("/"))
}

/// Where a frame sits: on a body (or ground, `None`) with a pose in that body.
#[derive(Clone)]
struct Placed {
    body: Option<String>,
    pose: Pose<f64>,
}

type JointEntry<'a, 'input> = (Node<'a, 'input>, String, (String, JointSpec));

struct Reader<'a, 'input> {
    cx: Cx<'a, 'input>,
    model: Node<'a, 'input>,
    bodies: HashMap<String, Node<'a, 'input>>,
    /// Offset frames by their full component path (`/jointset/knee_r/femur_r_offset`).
    frames: HashMap<String, Node<'a, 'input>>,
    unsupported: Vec<String>,
    warnings: Vec<String>,
    /// An OpenSim 3.x file: joints inside their child bodies (`parent_body`,
    /// `location_in_parent`, …), ground in the body set, `<body>` instead of frame sockets.
    /// Read as OpenSim 4 upgrades it: each joint's parent and child offsets become frames.
    v3: bool,
    /// The 3.x ground body (it holds ground's wrap objects).
    ground_v3: Option<Node<'a, 'input>>,
}

impl<'a, 'input> Reader<'a, 'input> {
    fn new(cx: Cx<'a, 'input>, model: Node<'a, 'input>) -> Self {
        let mut frames = HashMap::new();
        for f in model.descendants().filter(|n| n.has_tag_name("PhysicalOffsetFrame")) {
            frames.insert(component_path(model, f), f);
        }
        Self { cx, model, bodies: HashMap::new(), frames, unsupported: vec![], warnings: vec![], v3: false, ground_v3: None }
    }

    fn read(mut self, marker_set: Option<Vec<(String, String, Vector3<f64>)>>) -> Result<OsimModel, IoError> {
        let cx = self.cx;
        let name = self.model.attribute("name").unwrap_or("model").to_string();
        let mut builder = ModelBuilder::new(name);
        builder.gravity = cx.vec3_or(self.model, "gravity", Vector3::new(0.0, -9.80665, 0.0))?;
        if let Some(set) = cx.child(self.model, "BodySet") {
            for b in cx.objects(set) {
                if !b.has_tag_name("Body") {
                    return Err(cx.err(b, "expected a <Body>"));
                }
                let name = cx.name(b)?;
                if name == "ground" && self.v3 {
                    self.ground_v3 = Some(b);
                    continue;
                }
                if name == "ground" {
                    return Err(cx.err(b, "a body cannot be called 'ground'"));
                }
                if self.bodies.insert(name.clone(), b).is_some() {
                    return Err(cx.err(b, &format!("the body name '{name}' is used twice")));
                }
            }
        }
        let joints = self.joints()?;
        let mut specs = vec![];
        let mut jointed: HashMap<String, ()> = HashMap::new();
        for (node, child_body, spec) in joints {
            if jointed.insert(child_body.clone(), ()).is_some() {
                return Err(cx.err(node, &format!("body '{child_body}' is the child of two joints (closed loops need a constraint)")));
            }
            specs.push((child_body, spec));
        }
        for (body_name, spec_parent_joint) in specs {
            let (parent, joint) = spec_parent_joint;
            let b = self.bodies[&body_name];
            let mass = cx.scalar_or(b, "mass", 0.0)?;
            let com = cx.vec3_or(b, "mass_center", Vector3::zeros())?;
            let i = match cx.numbers_n(b, "inertia", 6)? {
                Some(i) => i,
                None => ["inertia_xx", "inertia_yy", "inertia_zz", "inertia_xy", "inertia_xz", "inertia_yz"]
                    .iter()
                    .map(|t| cx.scalar_or(b, t, 0.0))
                    .collect::<Result<_, _>>()?,
            };
            let inertia_com = Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]);
            builder.bodies.push(BodySpec { name: body_name, parent, mass, com, inertia_com, massless: mass == 0.0, joint });
        }
        for name in self.bodies.keys() {
            if !jointed.contains_key(name) {
                return Err(cx.err(self.bodies[name], &format!("body '{name}' is not the child of any joint")));
            }
        }
        if let Some(set) = cx.child(self.model, "MarkerSet") {
            for m in cx.objects(set) {
                let name = cx.name(m)?;
                let frame = self.parent_frame(m)?;
                let placed = self.resolve(m, frame, None)?;
                let location = placed.pose.transform_point(&cx.vec3(m, "location")?);
                builder.markers.push((name, placed.body.unwrap_or_else(|| "ground".into()), location));
            }
        }
        if let Some(set) = marker_set {
            apply_marker_set(&mut builder, set);
        }
        let model = builder.compile().map_err(|source| IoError::Model {
            path: cx.path.to_path_buf(),
            line: model_error_line(&cx, self.model, &source),
            source,
        })?;
        self.warnings.extend(model.warnings.iter().map(|w| format!("{}: {w}", cx.path.display())));
        let file_order: Vec<usize> = builder
            .bodies
            .iter()
            .flat_map(|b| b.joint.coordinates.iter())
            .filter_map(|c| model.v_index(&c.name))
            .collect();
        let mut system = Musculoskeletal::from_model(model);
        if file_order.len() == system.model.nv {
            system.coordinate_order = file_order;
        }
        self.wrap_objects(&mut system)?;
        self.constraints(&mut system)?;
        self.forces(&mut system)?;
        for set in ["ContactGeometrySet", "ProbeSet", "ControllerSet", "ComponentSet"] {
            if let Some(s) = cx.child(self.model, set) {
                for o in cx.objects(s) {
                    self.unsupported.push(xml_path(o));
                }
            }
        }
        Ok(OsimModel { system, unsupported: self.unsupported, warnings: self.warnings, meshes: vec![] })
    }

    /// Resolves a socket path to a body and a pose in it; `joint` gives the owning joint for
    /// relative names of the joint's own frames.
    fn resolve(&self, at: Node, socket: &str, joint: Option<Node>) -> Result<Placed, IoError> {
        self.resolve_depth(at, socket, joint, 0)
    }

    fn resolve_depth(&self, at: Node, socket: &str, joint: Option<Node>, depth: usize) -> Result<Placed, IoError> {
        let cx = self.cx;
        if depth > 32 {
            return Err(cx.err(at, &format!("frame '{socket}': offset frames refer to each other in a cycle")));
        }
        let s = socket.trim();
        let last = last_segment(s);
        if s.is_empty() {
            return Err(cx.err(at, "empty frame reference"));
        }
        if last == "ground" && (s == "ground" || s.ends_with("/ground")) {
            return Ok(Placed { body: None, pose: Pose::identity() });
        }
        let frame = if let Some(j) = joint.filter(|_| !s.starts_with('/')) {
            cx.child(j, "frames").and_then(|fs| fs.children().find(|f| f.has_tag_name("PhysicalOffsetFrame") && f.attribute("name") == Some(last)))
        } else {
            None
        };
        let frame = frame.or_else(|| self.frames.get(&normalize_path(s)).copied());
        if let Some(f) = frame {
            let parent = cx.text(f, "socket_parent").ok_or_else(|| cx.err(f, "missing <socket_parent>"))?;
            let owner = f.ancestors().find(|a| a.tag_name().name().ends_with("Joint"));
            let base = self.resolve_depth(f, parent, owner, depth + 1)?;
            let r = cx.vec3_or(f, "orientation", Vector3::zeros())?;
            let offset = Pose { rotation: rotation_xyz_body(&[r.x, r.y, r.z]), translation: cx.vec3_or(f, "translation", Vector3::zeros())? };
            return Ok(Placed { body: base.body, pose: base.pose.compose(&offset) });
        }
        if self.bodies.contains_key(last) && (!s.contains('/') || s.contains("bodyset/")) {
            return Ok(Placed { body: Some(last.to_string()), pose: Pose::identity() });
        }
        Err(cx.err(at, &format!("frame '{s}' does not exist (expected /ground, /bodyset/BODY or a PhysicalOffsetFrame)")))
    }

    /// The frame a marker or path point is fixed to: `socket_parent_frame` (4.x) or `body` (3.x).
    fn parent_frame<'b>(&self, n: Node<'b, 'input>) -> Result<&'b str, IoError> {
        self.cx.text(n, "socket_parent_frame").or_else(|| self.cx.text(n, "body")).ok_or_else(|| self.cx.err(n, "missing <socket_parent_frame>"))
    }

    /// A coordinate socket (4.x `socket_NAME`) or its 3.x property (`NAME`).
    fn coordinate_socket<'b>(&self, n: Node<'b, 'input>, name: &str) -> Option<&'b str> {
        self.cx.text(n, &format!("socket_{name}")).or_else(|| self.cx.text(n, name))
    }

    /// 3.x joints: each body's `<Joint>` holds its joint to `parent_body`, placed at
    /// `location_in_parent` / `orientation_in_parent` in the parent and `location` /
    /// `orientation` in the body (x-y-z body-fixed angles).
    fn joints_v3(&mut self) -> Result<Vec<JointEntry<'a, 'input>>, IoError> {
        let cx = self.cx;
        let mut bodies: Vec<(&String, &Node<'a, 'input>)> = self.bodies.iter().collect();
        bodies.sort_by_key(|(_, n)| n.range().start);
        let mut out = vec![];
        for (body, b) in bodies {
            let j = cx
                .child(*b, "Joint")
                .and_then(|w| w.children().find(|c| c.is_element()))
                .ok_or_else(|| cx.err(*b, &format!("body '{body}' has no <Joint>")))?;
            let name = cx.name(j).unwrap_or_else(|_| format!("{body}_joint"));
            if cx.flag(j, "reverse", false)? {
                return Err(cx.err(j, "reversed joints are not supported"));
            }
            let parent = cx.text(j, "parent_body").map(str::trim).ok_or_else(|| cx.err(j, "missing <parent_body>"))?;
            if parent != "ground" && !self.bodies.contains_key(parent) {
                return Err(cx.err(j, &format!("parent body '{parent}' does not exist")));
            }
            let pose = |loc: &str, ori: &str| -> Result<Pose<f64>, IoError> {
                let r = cx.vec3_or(j, ori, Vector3::zeros())?;
                Ok(Pose { rotation: rotation_xyz_body(&[r.x, r.y, r.z]), translation: cx.vec3_or(j, loc, Vector3::zeros())? })
            };
            let coords = self.coordinates(j)?;
            let (kind, coordinates) = self.joint_kind(j, coords)?;
            let spec = JointSpec {
                name,
                kind,
                placement: pose("location_in_parent", "orientation_in_parent")?,
                child_placement: pose("location", "orientation")?,
                coordinates,
            };
            out.push((j, body.clone(), (parent.to_string(), spec)));
        }
        Ok(out)
    }

    /// Each joint with its child body name, parent body name and spec.
    fn joints(&mut self) -> Result<Vec<JointEntry<'a, 'input>>, IoError> {
        if self.v3 {
            return self.joints_v3();
        }
        let cx = self.cx;
        let mut out = vec![];
        let Some(set) = cx.child(self.model, "JointSet") else { return Ok(out) };
        for j in cx.objects(set) {
            let name = cx.name(j)?;
            let parent_socket = cx.text(j, "socket_parent_frame").ok_or_else(|| cx.err(j, "missing <socket_parent_frame>"))?;
            let child_socket = cx.text(j, "socket_child_frame").ok_or_else(|| cx.err(j, "missing <socket_child_frame>"))?;
            let parent = self.resolve(j, parent_socket, Some(j))?;
            let child = self.resolve(j, child_socket, Some(j))?;
            let Some(child_body) = child.body else {
                return Err(cx.err(j, "the child frame is on ground; reversed joints are not supported"));
            };
            let coords = self.coordinates(j)?;
            let (kind, coordinates) = self.joint_kind(j, coords)?;
            let spec = JointSpec { name, kind, placement: parent.pose, child_placement: child.pose, coordinates };
            out.push((j, child_body, (parent.body.unwrap_or_else(|| "ground".into()), spec)));
        }
        Ok(out)
    }

    fn coordinates(&self, j: Node) -> Result<Vec<Coordinate>, IoError> {
        let cx = self.cx;
        let mut out = vec![];
        let list = match j.children().find(|c| c.has_tag_name("coordinates")) {
            Some(list) => list,
            None => match cx.child(j, "CoordinateSet").and_then(|s| cx.child(s, "objects")) {
                Some(list) => list,
                None => return Ok(out),
            },
        };
        for c in list.children().filter(|c| c.has_tag_name("Coordinate")) {
            let mut coord = Coordinate::new(cx.name(c)?, CoordinateKind::Rotational);
            coord.default = cx.scalar_or(c, "default_value", 0.0)?;
            if let Some(r) = cx.numbers_n(c, "range", 2)? {
                if r[0] > r[1] {
                    return Err(cx.err(c, &format!("range [{}, {}] has its minimum above its maximum", r[0], r[1])));
                }
                coord.range = [r[0], r[1]];
            }
            coord.locked = cx.flag(c, "locked", false)?;
            coord.clamped = cx.flag(c, "clamped", false)?;
            out.push(coord);
        }
        Ok(out)
    }

    fn joint_kind(&self, j: Node, mut coordinates: Vec<Coordinate>) -> Result<(JointKind, Vec<Coordinate>), IoError> {
        let cx = self.cx;
        let tag = j.tag_name().name();
        let need = |n: usize| -> Result<(), IoError> {
            if coordinates.len() == n {
                Ok(())
            } else {
                Err(cx.err(j, &format!("a {tag} needs {n} coordinate(s), got {}", coordinates.len())))
            }
        };
        let identity = || Function::Linear { slope: 1.0, intercept: 0.0 };
        let axis = |a: Vector3<f64>, c: usize| TransformAxis { axis: a, coordinate: Some(c), function: identity() };
        let kind = match tag {
            "PinJoint" => {
                need(1)?;
                JointKind::Revolute { axis: Vector3::z() }
            }
            "SliderJoint" => {
                need(1)?;
                coordinates[0].kind = CoordinateKind::Translational;
                JointKind::Prismatic { axis: Vector3::x() }
            }
            "WeldJoint" => {
                need(0)?;
                JointKind::Weld
            }
            "UniversalJoint" => {
                need(2)?;
                JointKind::Universal { axis1: Vector3::x(), axis2: Vector3::y() }
            }
            "BallJoint" | "GimbalJoint" => {
                need(3)?;
                JointKind::Custom(CustomJoint {
                    rotations: vec![axis(Vector3::x(), 0), axis(Vector3::y(), 1), axis(Vector3::z(), 2)],
                    translations: vec![],
                })
            }
            "FreeJoint" => {
                need(6)?;
                for c in &mut coordinates[3..] {
                    c.kind = CoordinateKind::Translational;
                }
                JointKind::Custom(CustomJoint {
                    rotations: vec![axis(Vector3::x(), 0), axis(Vector3::y(), 1), axis(Vector3::z(), 2)],
                    translations: vec![axis(Vector3::x(), 3), axis(Vector3::y(), 4), axis(Vector3::z(), 5)],
                })
            }
            "PlanarJoint" => {
                need(3)?;
                for c in &mut coordinates[1..] {
                    c.kind = CoordinateKind::Translational;
                }
                JointKind::Custom(CustomJoint {
                    rotations: vec![axis(Vector3::z(), 0)],
                    translations: vec![axis(Vector3::x(), 1), axis(Vector3::y(), 2)],
                })
            }
            "CustomJoint" => {
                let st = cx.child(j, "SpatialTransform").ok_or_else(|| cx.err(j, "missing <SpatialTransform>"))?;
                let mut custom = CustomJoint { rotations: vec![], translations: vec![] };
                let mut used_in_rotation = vec![false; coordinates.len()];
                let mut used = vec![false; coordinates.len()];
                let mut first_is_unit_linear: Vec<Option<bool>> = vec![None; coordinates.len()];
                for ta in st.children().filter(|c| c.has_tag_name("TransformAxis")) {
                    let which = ta.attribute("name").unwrap_or("");
                    let rotation = which.starts_with("rotation");
                    if !rotation && !which.starts_with("translation") {
                        return Err(cx.err(ta, "TransformAxis name must be rotation1-3 or translation1-3"));
                    }
                    let names: Vec<&str> = cx.text(ta, "coordinates").unwrap_or("").split_whitespace().collect();
                    let coordinate = match names.as_slice() {
                        [] => None,
                        [one] => Some(coordinates.iter().position(|c| c.name == *one).ok_or_else(|| {
                            cx.err(ta, &format!("coordinate '{one}' is not one of this joint's coordinates"))
                        })?),
                        _ => return Err(cx.err(ta, "functions of more than one coordinate are not supported")),
                    };
                    let function = cx.function_in(ta)?;
                    if coordinate.is_none() && !function.is_constant() {
                        return Err(cx.err(ta, "an axis without a coordinate must have a constant function"));
                    }
                    if coordinate.is_none() && function == Function::Constant(0.0) {
                        continue;
                    }
                    if let Some(c) = coordinate {
                        used[c] = true;
                        used_in_rotation[c] |= rotation;
                        first_is_unit_linear[c].get_or_insert(matches!(function, Function::Linear { slope, .. } if slope.abs() == 1.0));
                    }
                    let axis = cx.vec3(ta, "axis")?;
                    let t = TransformAxis { axis, coordinate, function };
                    if rotation {
                        custom.rotations.push(t);
                    } else {
                        custom.translations.push(t);
                    }
                }
                for (k, c) in coordinates.iter_mut().enumerate() {
                    if used[k] && !used_in_rotation[k] {
                        c.kind = CoordinateKind::Translational;
                    }
                    if first_is_unit_linear[k] == Some(false) {
                        c.kind = CoordinateKind::Coupled;
                    }
                }
                JointKind::Custom(custom)
            }
            other => {
                return Err(cx.err(
                    j,
                    &format!("joint type {other} is not supported (PinJoint, SliderJoint, WeldJoint, UniversalJoint, BallJoint, GimbalJoint, FreeJoint, PlanarJoint, CustomJoint)"),
                ))
            }
        };
        Ok((kind, coordinates))
    }

    fn q_index(&self, system: &Musculoskeletal, at: Node, socket: &str) -> Result<usize, IoError> {
        let name = last_segment(socket);
        system.model.q_index(name).ok_or_else(|| self.cx.err(at, &format!("coordinate '{name}' does not exist")))
    }

    fn body_id(&self, system: &Musculoskeletal, body: &Option<String>) -> Option<usize> {
        body.as_ref().and_then(|b| system.model.body_id(b))
    }

    fn wrap_objects(&mut self, system: &mut Musculoskeletal) -> Result<(), IoError> {
        let cx = self.cx;
        let holders: Vec<(Option<String>, Node)> = std::iter::once((None, cx.child(self.model, "Ground").or(self.ground_v3)))
            .chain(self.bodies.iter().map(|(n, b)| (Some(n.clone()), Some(*b))))
            .filter_map(|(n, b)| b.map(|b| (n, b)))
            .collect();
        let mut holders = holders;
        holders.sort_by_key(|(_, n)| n.range().start);
        for (body, node) in holders {
            let Some(set) = cx.child(node, "WrapObjectSet") else { continue };
            for w in cx.objects(set) {
                let name = cx.name(w)?;
                let shape = match w.tag_name().name() {
                    "WrapCylinder" => WrapShape::Cylinder { radius: self.positive(w, "radius")?, length: self.positive(w, "length")? },
                    "WrapSphere" => WrapShape::Sphere { radius: self.positive(w, "radius")? },
                    "WrapEllipsoid" => {
                        let d = cx.vec3(w, "dimensions")?;
                        if d.iter().any(|x| *x <= 0.0) {
                            return Err(cx.err(w, "<dimensions> must be positive"));
                        }
                        WrapShape::Ellipsoid { radii: [d.x, d.y, d.z] }
                    }
                    "WrapTorus" => WrapShape::Torus {
                        inner_radius: self.positive(w, "inner_radius")?,
                        outer_radius: self.positive(w, "outer_radius")?,
                    },
                    _ => {
                        self.unsupported.push(xml_path(w));
                        continue;
                    }
                };
                let quadrant = match cx.text(w, "quadrant").map(str::trim).unwrap_or("all") {
                    "all" | "All" | "ALL" | "Unassigned" | "" => Quadrant::All,
                    q => {
                        let (sign, axis) = match q.strip_prefix('-') {
                            Some(a) => (-1, a),
                            None => (1, q.strip_prefix('+').unwrap_or(q)),
                        };
                        let axis = match axis {
                            "x" | "X" => 0,
                            "y" | "Y" => 1,
                            "z" | "Z" => 2,
                            _ => return Err(cx.err(w, &format!("quadrant '{q}' must be all, x, -x, y, -y, z or -z"))),
                        };
                        Quadrant::Half { axis, sign }
                    }
                };
                let r = cx.vec3_or(w, "xyz_body_rotation", Vector3::zeros())?;
                let pose = Pose { rotation: rotation_xyz_body(&[r.x, r.y, r.z]), translation: cx.vec3_or(w, "translation", Vector3::zeros())? };
                if system.wrap_objects.iter().any(|o| o.name == name) {
                    return Err(cx.err(w, &format!("the wrap object name '{name}' is used twice")));
                }
                let body_id = self.body_id(system, &body);
                system.wrap_objects.push(WrapObject { name, body: body_id, pose, shape, quadrant, active: cx.flag(w, "active", true)? });
            }
        }
        Ok(())
    }

    fn positive(&self, n: Node, tag: &str) -> Result<f64, IoError> {
        let v = self.cx.scalar(n, tag)?.ok_or_else(|| self.cx.err(n, &format!("missing <{tag}>")))?;
        if v <= 0.0 {
            return Err(self.cx.err(n, &format!("<{tag}> must be positive, got {v}")));
        }
        Ok(v)
    }

    fn constraints(&mut self, system: &mut Musculoskeletal) -> Result<(), IoError> {
        let cx = self.cx;
        let Some(set) = cx.child(self.model, "ConstraintSet") else { return Ok(()) };
        for c in cx.objects(set) {
            if !c.has_tag_name("CoordinateCouplerConstraint") {
                self.unsupported.push(xml_path(c));
                continue;
            }
            let name = cx.name(c)?;
            let ind: Vec<&str> = cx.text(c, "independent_coordinate_names").unwrap_or("").split_whitespace().collect();
            let [ind] = ind.as_slice() else {
                return Err(cx.err(c, "exactly one independent coordinate is supported"));
            };
            let enforced = match cx.child(c, "isDisabled") {
                Some(_) => !cx.flag(c, "isDisabled", false)?,
                None => cx.flag(c, "isEnforced", true)?,
            };
            let dep = cx.text(c, "dependent_coordinate_name").ok_or_else(|| cx.err(c, "missing <dependent_coordinate_name>"))?;
            let f = cx
                .child(c, "coupled_coordinates_function")
                .and_then(|f| f.children().find(|x| x.is_element()))
                .ok_or_else(|| cx.err(c, "missing <coupled_coordinates_function>"))?;
            system.couplers.push(CoordinateCoupler {
                name,
                dependent: self.q_index(system, c, dep)?,
                independent: self.q_index(system, c, ind)?,
                function: cx.function(f)?,
                scale: cx.scalar_or(c, "scale_factor", 1.0)?,
                enforced,
            });
        }
        Ok(())
    }

    fn forces(&mut self, system: &mut Musculoskeletal) -> Result<(), IoError> {
        let cx = self.cx;
        let Some(set) = cx.child(self.model, "ForceSet") else { return Ok(()) };
        for f in cx.objects(set) {
            let tag = f.tag_name().name();
            let kind = match tag {
                "Thelen2003Muscle" => Some(MuscleKind::Thelen2003),
                "Millard2012EquilibriumMuscle" => Some(MuscleKind::Millard2012),
                "DeGrooteFregly2016Muscle" => Some(MuscleKind::DeGroote2016),
                "Millard2012AccelerationMuscle" | "RigidTendonMuscle" | "McKibbenActuator" => {
                    self.warnings.push(format!("{}: read as Millard2012EquilibriumMuscle", xml_path(f)));
                    Some(MuscleKind::Millard2012)
                }
                "Thelen2003Muscle_Deprecated" | "Schutte1993Muscle_Deprecated" | "Delp1990Muscle_Deprecated" => {
                    self.warnings.push(format!("{}: read as Thelen2003Muscle", xml_path(f)));
                    Some(MuscleKind::Thelen2003)
                }
                _ => None,
            };
            if let Some(kind) = kind {
                let muscle = self.muscle(system, f, kind)?;
                if system.muscles.iter().any(|m| m.name == muscle.name) {
                    return Err(cx.err(f, &format!("the muscle name '{}' is used twice", muscle.name)));
                }
                system.muscles.push(muscle);
            } else if tag == "CoordinateActuator" {
                let coordinate = cx.text(f, "coordinate").ok_or_else(|| cx.err(f, "missing <coordinate>"))?;
                let name = last_segment(coordinate);
                let idx = system.model.v_index(name).ok_or_else(|| cx.err(f, &format!("coordinate '{name}' does not exist")))?;
                system.actuators.push(CoordinateActuator {
                    name: cx.name(f)?,
                    coordinate: idx,
                    optimal_force: cx.scalar_or(f, "optimal_force", 1.0)?,
                    control_range: [cx.bound_or(f, "min_control", f64::NEG_INFINITY)?, cx.bound_or(f, "max_control", f64::INFINITY)?],
                });
            } else {
                self.unsupported.push(xml_path(f));
            }
        }
        Ok(())
    }

    fn muscle(&mut self, system: &Musculoskeletal, f: Node, kind: MuscleKind) -> Result<Muscle, IoError> {
        let cx = self.cx;
        let name = cx.name(f)?;
        let gp = cx.child(f, "GeometryPath").ok_or_else(|| cx.err(f, "missing <GeometryPath>"))?;
        let mut path = GeometryPath::default();
        if let Some(pps) = cx.child(gp, "PathPointSet") {
            for p in cx.objects(pps) {
                path.points.push(self.path_point(system, p)?);
            }
        }
        if path.points.len() < 2 {
            return Err(cx.err(gp, &format!("a path needs at least 2 points, got {}", path.points.len())));
        }
        if let Some(pws) = cx.child(gp, "PathWrapSet") {
            for w in cx.objects(pws) {
                let wname = cx.text(w, "wrap_object").map(str::trim).unwrap_or("");
                let wrap = system
                    .wrap_objects
                    .iter()
                    .position(|o| o.name == wname)
                    .ok_or_else(|| cx.err(w, &format!("wrap object '{wname}' does not exist")))?;
                let method = match cx.text(w, "method").map(str::trim).unwrap_or("hybrid") {
                    "hybrid" | "Hybrid" => WrapMethod::Hybrid,
                    "axial" | "Axial" => WrapMethod::Axial,
                    "midpoint" | "Midpoint" => WrapMethod::Midpoint,
                    other => return Err(cx.err(w, &format!("method '{other}' must be hybrid, axial or midpoint"))),
                };
                let r = cx.numbers_n(w, "range", 2)?.unwrap_or(vec![-1.0, -1.0]);
                let n = path.points.len();
                let index = |v: f64| -> Result<Option<usize>, IoError> {
                    if v < 1.0 {
                        Ok(None)
                    } else if v.fract() != 0.0 || v as usize > n {
                        Err(cx.err(w, &format!("range entry {v} must be a point number from 1 to {n}, or -1")))
                    } else {
                        Ok(Some(v as usize - 1))
                    }
                };
                path.wraps.push(PathWrap { wrap, method, range: [index(r[0])?, index(r[1])?] });
            }
        }
        let positive = |tag: &str, default: Option<f64>| -> Result<f64, IoError> {
            let v = match (cx.scalar(f, tag)?, default) {
                (Some(v), _) => v,
                (None, Some(d)) => d,
                (None, None) => return Err(cx.err(f, &format!("missing <{tag}>"))),
            };
            if v <= 0.0 {
                return Err(cx.err(f, &format!("<{tag}> must be positive, got {v}")));
            }
            Ok(v)
        };
        let pennation = cx.scalar_or(f, "pennation_angle_at_optimal", 0.0)?;
        let curves = match kind {
            MuscleKind::Thelen2003 => MuscleCurves::Thelen2003 {
                kshape_active: positive("KshapeActive", Some(0.45))?,
                kshape_passive: positive("KshapePassive", Some(5.0))?,
                fmax_muscle_strain: positive("FmaxMuscleStrain", Some(0.6))?,
                fmax_tendon_strain: positive("FmaxTendonStrain", Some(0.04))?,
                af: positive("Af", Some(0.25))?,
                flen: positive("Flen", Some(1.4))?,
            },
            MuscleKind::DeGroote2016 => MuscleCurves::DeGroote2016 {
                active_force_width_scale: positive("active_force_width_scale", Some(1.0))?,
                passive_strain: positive("passive_fiber_strain_at_one_norm_force", Some(0.6))?,
                tendon_strain: positive("tendon_strain_at_one_norm_force", Some(0.049))?,
                fiber_damping: cx.scalar_or(f, "fiber_damping", 0.0)?,
            },
            MuscleKind::Millard2012 => MuscleCurves::Millard2012(self.millard_curves(f)?),
            MuscleKind::PathHill => MuscleCurves::PATH_HILL_DEFAULT,
        };
        let minimum_activation = cx.scalar_or(f, "minimum_activation", if kind == MuscleKind::DeGroote2016 { 0.0 } else { 0.01 })?;
        if !(0.0..1.0).contains(&minimum_activation) {
            return Err(cx.err(f, &format!("<minimum_activation> must be in [0, 1), got {minimum_activation}")));
        }
        if !(0.0..std::f64::consts::FRAC_PI_2).contains(&pennation) {
            return Err(cx.err(f, &format!("<pennation_angle_at_optimal> must be in [0, π/2), got {pennation}")));
        }
        Ok(Muscle {
            name,
            kind,
            source_type: f.tag_name().name().to_string(),
            path,
            max_isometric_force: positive("max_isometric_force", None)?,
            optimal_fiber_length: positive("optimal_fiber_length", None)?,
            tendon_slack_length: positive("tendon_slack_length", None)?,
            pennation_angle_at_optimal: pennation,
            max_contraction_velocity: positive("max_contraction_velocity", Some(10.0))?,
            activation_time_constant: positive("activation_time_constant", Some(0.01))?,
            deactivation_time_constant: positive("deactivation_time_constant", Some(0.04))?,
            minimum_activation,
            rigid_tendon: cx.flag(f, "ignore_tendon_compliance", false)?,
            curves,
        })
    }

    /// The four curves of a Millard 2012 muscle with OpenSim's defaults; the optional
    /// stiffness and curviness properties of the fiber and tendon curves are given all
    /// together or not at all (then OpenSim's fitted values apply).
    fn millard_curves(&self, f: Node) -> Result<MillardCurves, IoError> {
        let cx = self.cx;
        let mut curves = MillardCurves { fiber_damping: cx.scalar_or(f, "fiber_damping", 0.1)?, ..MillardCurves::default() };
        if let Some(c) = cx.child(f, "ActiveForceLengthCurve") {
            let d = ActiveForceLength::default();
            curves.active = ActiveForceLength {
                min_norm_active_fiber_length: cx.scalar_or(c, "min_norm_active_fiber_length", d.min_norm_active_fiber_length)?,
                transition_norm_fiber_length: cx.scalar_or(c, "transition_norm_fiber_length", d.transition_norm_fiber_length)?,
                max_norm_active_fiber_length: cx.scalar_or(c, "max_norm_active_fiber_length", d.max_norm_active_fiber_length)?,
                shallow_ascending_slope: cx.scalar_or(c, "shallow_ascending_slope", d.shallow_ascending_slope)?,
                minimum_value: cx.scalar_or(c, "minimum_value", d.minimum_value)?,
            };
            let a = &curves.active;
            if !(a.min_norm_active_fiber_length >= 0.0
                && a.transition_norm_fiber_length > a.min_norm_active_fiber_length
                && 1.0 > a.transition_norm_fiber_length
                && a.max_norm_active_fiber_length > 1.0
                && a.minimum_value >= 0.0)
            {
                return Err(cx.err(c, "needs 0 ≤ min_norm_active_fiber_length < transition_norm_fiber_length < 1 < max_norm_active_fiber_length and minimum_value ≥ 0"));
            }
        }
        if let Some(c) = cx.child(f, "ForceVelocityCurve") {
            let d = ForceVelocity::default();
            curves.velocity = ForceVelocity {
                concentric_slope_at_vmax: cx.scalar_or(c, "concentric_slope_at_vmax", d.concentric_slope_at_vmax)?,
                concentric_slope_near_vmax: cx.scalar_or(c, "concentric_slope_near_vmax", d.concentric_slope_near_vmax)?,
                isometric_slope: cx.scalar_or(c, "isometric_slope", d.isometric_slope)?,
                eccentric_slope_at_vmax: cx.scalar_or(c, "eccentric_slope_at_vmax", d.eccentric_slope_at_vmax)?,
                eccentric_slope_near_vmax: cx.scalar_or(c, "eccentric_slope_near_vmax", d.eccentric_slope_near_vmax)?,
                max_eccentric_velocity_force_multiplier: cx.scalar_or(c, "max_eccentric_velocity_force_multiplier", d.max_eccentric_velocity_force_multiplier)?,
                concentric_curviness: cx.scalar_or(c, "concentric_curviness", d.concentric_curviness)?,
                eccentric_curviness: cx.scalar_or(c, "eccentric_curviness", d.eccentric_curviness)?,
            };
            if curves.velocity.max_eccentric_velocity_force_multiplier <= 1.0 {
                return Err(cx.err(c, "max_eccentric_velocity_force_multiplier must exceed 1"));
            }
        }
        let optional = |c: Node, names: [&str; 3]| -> Result<Option<[f64; 3]>, IoError> {
            let v: Vec<Option<f64>> = names.iter().map(|n| cx.scalar(c, n)).collect::<Result<_, _>>()?;
            match v.as_slice() {
                [Some(a), Some(b), Some(d)] => Ok(Some([*a, *b, *d])),
                [None, None, None] => Ok(None),
                _ => Err(cx.err(c, &format!("give all of {} or none", names.join(", ")))),
            }
        };
        if let Some(c) = cx.child(f, "FiberForceLengthCurve") {
            let e0 = cx.scalar_or(c, "strain_at_zero_force", 0.0)?;
            let e1 = cx.scalar_or(c, "strain_at_one_norm_force", 0.7)?;
            if e1 <= e0 {
                return Err(cx.err(c, "strain_at_one_norm_force must exceed strain_at_zero_force"));
            }
            curves.passive = match optional(c, ["stiffness_at_low_force", "stiffness_at_one_norm_force", "curviness"])? {
                Some([k_low, k_iso, curviness]) => FiberForceLength {
                    strain_at_zero_force: e0,
                    strain_at_one_norm_force: e1,
                    stiffness_at_low_force: k_low,
                    stiffness_at_one_norm_force: k_iso,
                    curviness,
                },
                None => FiberForceLength::fitted(e0, e1),
            };
        }
        if let Some(c) = cx.child(f, "TendonForceLengthCurve") {
            let e0 = cx.scalar_or(c, "strain_at_one_norm_force", 0.049)?;
            if e0 <= 0.0 {
                return Err(cx.err(c, "strain_at_one_norm_force must be positive"));
            }
            curves.tendon = match optional(c, ["stiffness_at_one_norm_force", "norm_force_at_toe_end", "curviness"])? {
                Some([k_iso, f_toe, curviness]) => TendonForceLength {
                    strain_at_one_norm_force: e0,
                    stiffness_at_one_norm_force: k_iso,
                    norm_force_at_toe_end: f_toe,
                    curviness,
                },
                None => TendonForceLength::fitted(e0),
            };
        }
        Ok(curves)
    }

    fn path_point(&self, system: &Musculoskeletal, p: Node) -> Result<PathPoint, IoError> {
        let cx = self.cx;
        let name = cx.name(p)?;
        let frame = self.parent_frame(p)?;
        let placed = self.resolve(p, frame, None)?;
        let body = self.body_id(system, &placed.body);
        match p.tag_name().name() {
            "PathPoint" => {
                Ok(PathPoint { name, body, location: placed.pose.transform_point(&cx.vec3(p, "location")?), kind: PointKind::Fixed })
            }
            "ConditionalPathPoint" => {
                let coordinate = self.coordinate_socket(p, "coordinate").ok_or_else(|| cx.err(p, "missing <socket_coordinate>"))?;
                let r = cx.numbers_n(p, "range", 2)?.ok_or_else(|| cx.err(p, "missing <range>"))?;
                Ok(PathPoint {
                    name,
                    body,
                    location: placed.pose.transform_point(&cx.vec3(p, "location")?),
                    kind: PointKind::Conditional { coordinate: self.q_index(system, p, coordinate)?, range: [r[0], r[1]] },
                })
            }
            "MovingPathPoint" => {
                if placed.pose != Pose::identity() {
                    return Err(cx.err(p, "a MovingPathPoint on an offset frame is not supported; attach it to the body"));
                }
                let mut components: [Option<(usize, Function)>; 3] = [None, None, None];
                let mut location = Vector3::zeros();
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let fnode = cx.child(p, &format!("{axis}_location")).and_then(|n| n.children().find(|c| c.is_element()));
                    let socket = self.coordinate_socket(p, &format!("{axis}_coordinate")).map(str::trim).filter(|s| !s.is_empty());
                    match (fnode, socket) {
                        (Some(fnode), Some(socket)) => components[k] = Some((self.q_index(system, p, socket)?, cx.function(fnode)?)),
                        (Some(fnode), None) => {
                            let f = cx.function(fnode)?;
                            if !f.is_constant() {
                                return Err(cx.err(p, &format!("{axis}_location needs socket_{axis}_coordinate")));
                            }
                            location[k] = f.eval(0.0).0;
                        }
                        (None, _) => return Err(cx.err(p, &format!("missing <{axis}_location>"))),
                    }
                }
                Ok(PathPoint { name, body, location, kind: PointKind::Moving { components: Box::new(components) } })
            }
            other => Err(cx.err(p, &format!("path point type {other} is not supported (PathPoint, ConditionalPathPoint, MovingPathPoint)"))),
        }
    }
}

/// The path of a component from the model, e.g. `/jointset/knee_r/femur_offset`, built from
/// the names of the enclosing components (set and `objects`/`frames` levels skipped).
fn component_path(model: Node, n: Node) -> String {
    let mut parts = vec![];
    for a in n.ancestors().take_while(|a| *a != model) {
        if let Some(name) = a.attribute("name") {
            let tag = a.tag_name().name();
            if tag.ends_with("Set") {
                parts.push(tag.to_ascii_lowercase());
            } else {
                parts.push(name.to_string());
            }
        }
    }
    parts.reverse();
    format!("/{}", parts.join("/"))
}

fn normalize_path(s: &str) -> String {
    let mut parts: Vec<&str> = vec![];
    for p in s.split('/') {
        match p {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            p => parts.push(p),
        }
    }
    format!("/{}", parts.join("/"))
}

fn model_error_line(cx: &Cx, model: Node, e: &motus_core::ModelError) -> Option<usize> {
    let msg = e.to_string();
    let start = msg.find('[')? + 1;
    let end = start + msg[start..].find(']')?;
    let name = &msg[start..end];
    model.descendants().find(|n| n.attribute("name") == Some(name)).map(|n| cx.line(n))
}

/// Reads a model and applies a marker-set file, as OpenSim's `Model::updateMarkerSet` does.
pub fn read_file_with_markers(model: &Path, markers: &Path) -> Result<OsimModel, IoError> {
    let text = std::fs::read_to_string(model).map_err(|source| IoError::Read { path: model.to_path_buf(), source })?;
    parse_with_markers(&text, model, Some(read_marker_set(markers)?))
}
