//! The immutable [`Model`]: bodies in a kinematic tree, one joint per body, named
//! coordinates, markers and gravity. Built and validated by [`ModelBuilder::compile`].

use crate::function::FunctionError;
use crate::joint::{AxisChain, AxisMotion, ChainAxis, CustomJoint, JointModel, TransformAxis};
use crate::spatial::{Inertia, Pose};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use std::collections::HashMap;

/// Index of a body in [`Model::bodies`]; ground has none.
pub type BodyId = usize;

/// What a coordinate measures, for units in files and reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoordinateKind {
    /// An angle (rad).
    Rotational,
    /// A displacement (m).
    Translational,
    /// A quaternion entry or another unitless quantity.
    Other,
    /// OpenSim's "coupled" motion type: a coordinate whose first transform axis is not a
    /// linear function of slope ±1 of it (e.g. Rajagopal's `knee_angle_r_beta`, the argument of the
    /// patella's splines). OpenSim keeps it unconverted (no degrees) in files and names its
    /// generalized force `_force`.
    Coupled,
}

/// A named generalized coordinate with its default, range and locked flag.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// Name, unique in the model.
    pub name: String,
    /// Default value (rad or m).
    pub default: f64,
    /// Allowed range `[min, max]` (rad or m).
    pub range: [f64; 2],
    /// Whether the coordinate is held at its value.
    pub locked: bool,
    /// Whether solvers must keep the value within `range`.
    pub clamped: bool,
    /// Rotational or translational.
    pub kind: CoordinateKind,
}

impl Coordinate {
    /// A free coordinate with default 0 and an unbounded range.
    pub fn new(name: impl Into<String>, kind: CoordinateKind) -> Self {
        Self { name: name.into(), default: 0.0, range: [f64::NEG_INFINITY, f64::INFINITY], locked: false, clamped: false, kind }
    }
}

/// The user-facing description of a joint, kept so the model can be written back losslessly.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// Rotation about `axis`.
    Revolute {
        /// Axis in the joint frame (normalized at compile time).
        axis: Vector3<f64>,
    },
    /// Translation along `axis`.
    Prismatic {
        /// Axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// Cardan joint: rotation about `axis1`, then about the rotated `axis2`.
    Universal {
        /// First axis, in the parent joint frame.
        axis1: Vector3<f64>,
        /// Second axis, in the child frame.
        axis2: Vector3<f64>,
    },
    /// Ball joint (quaternion).
    Spherical,
    /// Translation in the x-y plane of the parent joint frame, then rotation about z.
    Planar,
    /// Six-DOF floating joint (quaternion and translation).
    Free,
    /// Rigid attachment.
    Weld,
    /// Three rotations then three translations driven by functions.
    Custom(CustomJoint),
}

impl JointKind {
    /// The type name used in model files.
    pub fn type_name(&self) -> &'static str {
        match self {
            JointKind::Revolute { .. } => "revolute",
            JointKind::Prismatic { .. } => "prismatic",
            JointKind::Universal { .. } => "universal",
            JointKind::Spherical => "spherical",
            JointKind::Planar => "planar",
            JointKind::Free => "free",
            JointKind::Weld => "weld",
            JointKind::Custom(_) => "custom",
        }
    }
}

/// A joint connecting a body to its parent.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name, unique among joints.
    pub name: String,
    /// The description as written in the model file.
    pub kind: JointKind,
    /// The compiled joint model.
    pub model: JointModel,
    /// Pose of the joint frame in the parent body frame (`parent_from_joint`).
    pub placement: Pose<f64>,
    /// Whether `placement.rotation` is exactly the identity (a cheaper compose).
    pub placement_rotation_is_identity: bool,
    /// `body_from_joint_child` (see [`JointSpec::child_placement`]).
    pub child_placement: Pose<f64>,
    /// Whether `child_placement` is exactly the identity (the common case, no extra work).
    pub child_is_identity: bool,
    /// Coordinates of this joint (one per velocity entry when `nq == nv`; none for
    /// quaternion joints, whose entries are named by [`Model::q_names`]).
    pub coordinates: Vec<Coordinate>,
    /// First index of this joint in `q`.
    pub idx_q: usize,
    /// First index of this joint in `v`.
    pub idx_v: usize,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size.
    pub nv: usize,
}

/// A rigid body; its frame is the child frame of its joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name, unique in the model (`ground` is reserved).
    pub name: String,
    /// Parent body, `None` for ground.
    pub parent: Option<BodyId>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass, body axes (kg·m²).
    pub inertia_com: Matrix3<f64>,
    /// Declared massless (a virtual link between joints).
    pub massless: bool,
    /// Spatial inertia about the body origin (derived).
    pub inertia: Inertia<f64>,
}

/// A point fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Name, unique among markers.
    pub name: String,
    /// The body it is fixed to, `None` for ground.
    pub body: Option<BodyId>,
    /// Position in the body frame (m).
    pub offset: Vector3<f64>,
}

/// An immutable multibody model. Bodies are stored so that a parent comes before its children.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Model name.
    pub name: String,
    /// Gravity in the ground frame (m/s²).
    pub gravity: Vector3<f64>,
    /// Bodies, parents first.
    pub bodies: Vec<Body>,
    /// `joints[i]` connects `bodies[i]` to its parent.
    pub joints: Vec<Joint>,
    /// Markers.
    pub markers: Vec<Marker>,
    /// Configuration size.
    pub nq: usize,
    /// Velocity (degrees-of-freedom) size.
    pub nv: usize,
    /// Name of each configuration entry, len nq.
    pub q_names: Vec<String>,
    /// Name of each velocity entry, len nv (the order of matrices and torques).
    pub v_names: Vec<String>,
    /// Body owning each velocity entry, len nv.
    pub dof_body: Vec<BodyId>,
    /// Children of each body, len nbodies.
    pub children: Vec<Vec<BodyId>>,
    /// Index of the first degree of freedom of each body's subtree that is not in it:
    /// the subtree of body `i` owns velocity entries `joints[i].idx_v .. subtree_v_end[i]`.
    pub subtree_v_end: Vec<usize>,
    /// For each degree of freedom, the previous one on the path to ground (the preceding dof
    /// of the same joint, else the last dof of the nearest moving ancestor), len nv.
    pub dof_parent: Vec<Option<usize>>,
    /// What was read as given although physically degenerate (zero or triangle-breaking
    /// inertias, massless end bodies), one line per defect, naming the bodies.
    pub warnings: Vec<String>,
}

impl Model {
    /// The builder that compiles into this model (bodies, joints, coordinates, markers).
    pub fn to_builder(&self) -> ModelBuilder {
        let parent_name = |b: Option<BodyId>| b.map_or_else(|| "ground".to_string(), |p| self.bodies[p].name.clone());
        ModelBuilder {
            name: self.name.clone(),
            gravity: self.gravity,
            bodies: self
                .bodies
                .iter()
                .zip(&self.joints)
                .map(|(b, j)| BodySpec {
                    name: b.name.clone(),
                    parent: parent_name(b.parent),
                    mass: b.mass,
                    com: b.com,
                    inertia_com: b.inertia_com,
                    massless: b.massless,
                    joint: JointSpec { name: j.name.clone(), kind: j.kind.clone(), placement: j.placement, child_placement: j.child_placement, coordinates: j.coordinates.clone() },
                })
                .collect(),
            markers: self.markers.iter().map(|m| (m.name.clone(), parent_name(m.body), m.offset)).collect(),
        }
    }

    /// This model with every free joint to ground welded where its default configuration
    /// puts it (the base held, as for orders to the limbs of a floating human); `None` when
    /// no joint is free.
    pub fn with_fixed_base(&self) -> Option<Model> {
        let mut b = self.to_builder();
        let mut changed = false;
        for body in &mut b.bodies {
            if body.parent == "ground" && body.joint.kind == JointKind::Free {
                body.joint.kind = JointKind::Weld;
                body.joint.coordinates.clear();
                changed = true;
            }
        }
        changed.then(|| b.compile().ok()).flatten()
    }

    /// Number of bodies (ground excluded).
    pub fn nbodies(&self) -> usize {
        self.bodies.len()
    }
    /// Body index by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name)
    }
    /// Index into `v` by velocity name.
    pub fn v_index(&self, name: &str) -> Option<usize> {
        self.v_names.iter().position(|n| n == name)
    }
    /// Index into `q` by configuration name.
    pub fn q_index(&self, name: &str) -> Option<usize> {
        self.q_names.iter().position(|n| n == name)
    }
    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
    /// The default configuration: coordinate defaults and identity quaternions.
    pub fn default_q(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nq];
        for j in &self.joints {
            if j.model.has_quaternion() {
                q[j.idx_q] = 1.0;
            } else {
                for (k, c) in j.coordinates.iter().enumerate() {
                    q[j.idx_q + k] = c.default;
                }
            }
        }
        q
    }
    /// All coordinates in `v` order (quaternion joints contribute none).
    pub fn coordinates(&self) -> impl Iterator<Item = &Coordinate> {
        self.joints.iter().flat_map(|j| j.coordinates.iter())
    }
    /// `q_out = q ⊕ v·dt` on the configuration manifold.
    pub fn integrate<T: crate::Real>(&self, q: &[T], v: &[T], dt: T, q_out: &mut [T]) {
        for j in &self.joints {
            j.model.integrate(
                &q[j.idx_q..j.idx_q + j.nq],
                &v[j.idx_v..j.idx_v + j.nv],
                dt,
                &mut q_out[j.idx_q..j.idx_q + j.nq],
            );
        }
    }
    /// Configuration rate `q̇(q, v)`.
    pub fn qdot<T: crate::Real>(&self, q: &[T], v: &[T], qd_out: &mut [T]) {
        for j in &self.joints {
            j.model.qdot(&q[j.idx_q..j.idx_q + j.nq], &v[j.idx_v..j.idx_v + j.nv], &mut qd_out[j.idx_q..j.idx_q + j.nq]);
        }
    }
    /// Rescales every quaternion in `q` to unit norm.
    pub fn normalize<T: crate::Real>(&self, q: &mut [T]) {
        for j in &self.joints {
            j.model.normalize(&mut q[j.idx_q..j.idx_q + j.nq]);
        }
    }
}

/// Why a model description cannot be compiled. `element` names the offending item, e.g.
/// `body[forearm]`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// Two items share a name.
    #[error("{element}: the name '{name}' is used twice")]
    DuplicateName {
        /// Where.
        element: String,
        /// The repeated name.
        name: String,
    },
    /// A parent body does not exist.
    #[error("{element}: parent body '{parent}' does not exist (known bodies: ground{known})")]
    MissingParent {
        /// Where.
        element: String,
        /// The missing name.
        parent: String,
        /// Known names, comma-prefixed.
        known: String,
    },
    /// The parent links form a cycle.
    #[error("bodies {bodies:?} form a cycle: every body must lead to ground through its parents")]
    Cycle {
        /// Bodies in the cycle.
        bodies: Vec<String>,
    },
    /// A mass is zero, negative or not finite.
    #[error("{element}: mass must be positive and finite, got {mass} kg (declare `massless = true` for a virtual link)")]
    BadMass {
        /// Where.
        element: String,
        /// The value.
        mass: f64,
    },
    /// An inertia is not physically valid.
    #[error("{element}: inertia {reason}")]
    BadInertia {
        /// Where.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// A joint axis is zero or not finite.
    #[error("{element}: axis must be a non-zero finite vector, got {axis:?}")]
    BadAxis {
        /// Where.
        element: String,
        /// The value.
        axis: [f64; 3],
    },
    /// The number of coordinates does not match the joint type.
    #[error("{element}: a {joint_type} joint needs {expected} coordinate(s), got {got}")]
    CoordinateCount {
        /// Where.
        element: String,
        /// Joint type.
        joint_type: String,
        /// Needed.
        expected: usize,
        /// Given.
        got: usize,
    },
    /// A coordinate default or range is inconsistent.
    #[error("{element}: {reason}")]
    BadCoordinate {
        /// Where.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// A custom joint is malformed.
    #[error("{element}: {reason}")]
    BadCustomJoint {
        /// Where.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// A function is malformed.
    #[error("{element}: {source}")]
    BadFunction {
        /// Where.
        element: String,
        /// What is wrong.
        source: FunctionError,
    },
    /// A non-finite number.
    #[error("{element}: {field} must be finite")]
    NotFinite {
        /// Where.
        element: String,
        /// Field name.
        field: String,
    },
    /// A marker's body does not exist.
    #[error("{element}: body '{body}' does not exist")]
    MissingBody {
        /// Where.
        element: String,
        /// The missing name.
        body: String,
    },
}

/// A body as given to the builder.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySpec {
    /// Body name.
    pub name: String,
    /// Parent body name (`ground` for the root).
    pub parent: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vector3<f64>,
    /// Inertia about the centre of mass (kg·m²).
    pub inertia_com: Matrix3<f64>,
    /// Virtual link with no mass.
    pub massless: bool,
    /// The joint to the parent.
    pub joint: JointSpec,
}

/// A joint as given to the builder.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// Joint name.
    pub name: String,
    /// Type and axes.
    pub kind: JointKind,
    /// `parent_from_joint` placement.
    pub placement: Pose<f64>,
    /// `body_from_joint_child`: where the joint's child frame sits on the body (OpenSim's
    /// child offset frame); identity when the body frame is the joint frame.
    pub child_placement: Pose<f64>,
    /// Coordinates in the joint's order.
    pub coordinates: Vec<Coordinate>,
}

/// Collects bodies and markers, then [`compile`](ModelBuilder::compile)s a validated [`Model`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModelBuilder {
    /// Model name.
    pub name: String,
    /// Gravity (m/s²).
    pub gravity: Vector3<f64>,
    /// Bodies in any order.
    pub bodies: Vec<BodySpec>,
    /// Markers: (name, body name, offset).
    pub markers: Vec<(String, String, Vector3<f64>)>,
}

fn check_finite3(element: &str, field: &str, v: &Vector3<f64>) -> Result<(), ModelError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NotFinite { element: element.into(), field: field.into() })
    }
}

fn unit_axis(element: &str, a: &Vector3<f64>) -> Result<Vector3<f64>, ModelError> {
    let n = a.norm();
    if !n.is_finite() || n < 1e-12 {
        return Err(ModelError::BadAxis { element: element.into(), axis: [a.x, a.y, a.z] });
    }
    Ok(a / n)
}

/// Checks a centroidal inertia: finite, symmetric, no negative principal moment. Returns
/// what is physically degenerate but still usable, as OpenSim reads it: a zero principal
/// moment (a point mass, a thin rod) or moments that break the triangle inequality
/// `I₁ + I₂ ≥ I₃` (Featherstone 2008, §2.13).
pub fn check_inertia(element: &str, i: &Matrix3<f64>) -> Result<Option<String>, ModelError> {
    let bad = |reason: String| ModelError::BadInertia { element: element.into(), reason };
    if i.iter().any(|x| !x.is_finite()) {
        return Err(bad("has a non-finite entry".into()));
    }
    let scale = i.abs().max().max(1e-300);
    if (i - i.transpose()).abs().max() > 1e-9 * scale {
        return Err(bad("is not symmetric".into()));
    }
    let eig = SymmetricEigen::new(*i).eigenvalues;
    let mut e = [eig[0], eig[1], eig[2]];
    e.sort_by(f64::total_cmp);
    let moments = format!("principal moments {:.6e}, {:.6e}, {:.6e} kg·m²", e[0], e[1], e[2]);
    if e[0] < -1e-12 * scale {
        return Err(bad(format!("has a negative principal moment ({moments})")));
    }
    if e[0] <= 1e-12 * scale {
        return Ok(Some(format!("inertia is degenerate ({moments}), read as given; forward dynamics fails if it leaves the mass matrix singular")));
    }
    if e[0] + e[1] < e[2] * (1.0 - 1e-9) {
        return Ok(Some(format!("inertia breaks the triangle inequality ({:.6e} + {:.6e} < {:.6e} kg·m²), read as given", e[0], e[1], e[2])));
    }
    Ok(None)
}

impl ModelBuilder {
    /// An empty model with gravity `(0, 0, -9.81)`.
    pub fn new(name: impl Into<String>) -> Self {
        Self { name: name.into(), gravity: Vector3::new(0.0, 0.0, -9.81), bodies: vec![], markers: vec![] }
    }

    /// Folds each massless link that only joins two revolute joints at one point (no markers,
    /// one child whose joint starts at the link's origin with no rotation) into its child's
    /// joint, which becomes one joint of up to three rotations in sequence (an
    /// [`AxisChain`] once compiled), named as the first. Coordinates keep their names and order.
    /// Returns how many links were folded.
    pub fn fold_massless_links(&mut self) -> usize {
        let mut folded = 0;
        loop {
            let Some((at, child, mut rotations, after)) = (0..self.bodies.len()).find_map(|k| self.foldable(k)) else { return folded };
            let link = self.bodies.remove(at);
            let c = &mut self.bodies[if child > at { child - 1 } else { child }];
            let shift = rotations.len();
            rotations.extend(after.into_iter().map(|a| TransformAxis { coordinate: a.coordinate.map(|i| i + shift), ..a }));
            let mut coordinates = link.joint.coordinates;
            coordinates.append(&mut c.joint.coordinates);
            c.parent = link.parent;
            c.joint = JointSpec {
                name: link.joint.name,
                kind: JointKind::Custom(CustomJoint { rotations, translations: vec![] }),
                placement: link.joint.placement,
                child_placement: c.joint.child_placement,
                coordinates,
            };
            folded += 1;
        }
    }

    /// When body `k` is a massless link [`fold_massless_links`](Self::fold_massless_links)
    /// folds: its index, its child's, and the rotations of the two joints.
    fn foldable(&self, k: usize) -> Option<(usize, usize, Vec<TransformAxis>, Vec<TransformAxis>)> {
        let b = &self.bodies[k];
        if !b.massless || b.joint.child_placement != Pose::identity() || self.markers.iter().any(|(_, body, _)| *body == b.name) {
            return None;
        }
        let mut children = self.bodies.iter().enumerate().filter(|(_, c)| c.parent == b.name);
        let (child, c) = children.next()?;
        if children.next().is_some() || c.joint.placement != Pose::identity() {
            return None;
        }
        let (link, after) = (rotations_of(&b.joint.kind)?, rotations_of(&c.joint.kind)?);
        (link.len() + after.len() <= 3).then_some((k, child, link, after))
    }

    /// Validates the description and builds the model.
    pub fn compile(&self) -> Result<Model, ModelError> {
        check_finite3("model", "gravity", &self.gravity)?;
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (k, b) in self.bodies.iter().enumerate() {
            if b.name == "ground" || index.insert(b.name.as_str(), k).is_some() {
                return Err(ModelError::DuplicateName { element: format!("body[{}]", b.name), name: b.name.clone() });
            }
        }
        let mut joint_names = HashMap::new();
        for b in &self.bodies {
            if joint_names.insert(b.joint.name.as_str(), ()).is_some() {
                return Err(ModelError::DuplicateName {
                    element: format!("body[{}].joint", b.name),
                    name: b.joint.name.clone(),
                });
            }
        }
        for b in &self.bodies {
            if b.parent != "ground" && !index.contains_key(b.parent.as_str()) {
                let known: String = self.bodies.iter().map(|x| format!(", {}", x.name)).collect();
                return Err(ModelError::MissingParent { element: format!("body[{}]", b.name), parent: b.parent.clone(), known });
            }
        }
        let order = self.topological_order(&index)?;
        let mut new_index = vec![0usize; self.bodies.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }

        let mut bodies = Vec::with_capacity(order.len());
        let mut joints = Vec::with_capacity(order.len());
        let (mut nq, mut nv) = (0, 0);
        let mut q_names = vec![];
        let mut v_names = vec![];
        let mut dof_body = vec![];
        let mut coord_names: HashMap<String, ()> = HashMap::new();
        let mut warnings = vec![];
        for (id, &old) in order.iter().enumerate() {
            let spec = &self.bodies[old];
            let el = format!("body[{}]", spec.name);
            let parent = if spec.parent == "ground" { None } else { Some(new_index[index[spec.parent.as_str()]]) };
            check_finite3(&el, "com", &spec.com)?;
            if spec.massless {
                if spec.mass != 0.0 || spec.inertia_com.abs().max() != 0.0 {
                    return Err(ModelError::BadMass { element: format!("{el} (declared massless)"), mass: spec.mass });
                }
            } else {
                if !(spec.mass.is_finite() && spec.mass > 0.0) {
                    return Err(ModelError::BadMass { element: el, mass: spec.mass });
                }
                if let Some(defect) = check_inertia(&el, &spec.inertia_com)? {
                    warnings.push(format!("{el}: {defect}"));
                }
            }
            let jel = format!("{el}.joint[{}]", spec.joint.name);
            let (model, coords) = compile_joint(&jel, &spec.joint)?;
            check_finite3(&jel, "placement translation", &spec.joint.placement.translation)?;
            check_finite3(&jel, "child placement translation", &spec.joint.child_placement.translation)?;
            if spec.joint.child_placement.rotation.iter().any(|x| !x.is_finite()) {
                return Err(ModelError::NotFinite { element: jel, field: "child placement rotation".into() });
            }
            if spec.joint.placement.rotation.iter().any(|x| !x.is_finite()) {
                return Err(ModelError::NotFinite { element: jel, field: "placement rotation".into() });
            }
            let (jnq, jnv) = (model.nq(), model.nv());
            match &model {
                JointModel::Spherical => {
                    for s in ["qw", "qx", "qy", "qz"] {
                        q_names.push(format!("{}_{s}", spec.joint.name));
                    }
                    for s in ["wx", "wy", "wz"] {
                        v_names.push(format!("{}_{s}", spec.joint.name));
                    }
                }
                JointModel::Free => {
                    for s in ["qw", "qx", "qy", "qz", "tx", "ty", "tz"] {
                        q_names.push(format!("{}_{s}", spec.joint.name));
                    }
                    for s in ["wx", "wy", "wz", "vx", "vy", "vz"] {
                        v_names.push(format!("{}_{s}", spec.joint.name));
                    }
                }
                _ => {
                    for c in &coords {
                        q_names.push(c.name.clone());
                        v_names.push(c.name.clone());
                    }
                }
            }
            for names in [&q_names[nq..], &v_names[nv..]] {
                let mut local = std::collections::HashSet::new();
                for n in names {
                    if !local.insert(n) || coord_names.contains_key(n) {
                        return Err(ModelError::DuplicateName { element: format!("{jel}.coordinate"), name: n.clone() });
                    }
                }
            }
            for n in q_names[nq..].iter().chain(v_names[nv..].iter()) {
                coord_names.insert(n.clone(), ());
            }
            dof_body.extend(std::iter::repeat_n(id, jnv));
            joints.push(Joint {
                name: spec.joint.name.clone(),
                kind: spec.joint.kind.clone(),
                model,
                placement: spec.joint.placement,
                placement_rotation_is_identity: spec.joint.placement.rotation == Matrix3::identity(),
                child_placement: spec.joint.child_placement,
                child_is_identity: spec.joint.child_placement == Pose::identity(),
                coordinates: coords,
                idx_q: nq,
                idx_v: nv,
                nq: jnq,
                nv: jnv,
            });
            nq += jnq;
            nv += jnv;
            bodies.push(Body {
                name: spec.name.clone(),
                parent,
                mass: spec.mass,
                com: spec.com,
                inertia_com: spec.inertia_com,
                massless: spec.massless,
                inertia: Inertia::from_com(spec.mass, spec.com, spec.inertia_com),
            });
        }
        let n = bodies.len();
        let mut children = vec![vec![]; n];
        for (i, b) in bodies.iter().enumerate() {
            if let Some(p) = b.parent {
                children[p].push(i);
            }
        }
        let mut subtree_mass = vec![0.0; n];
        let mut subtree_v_end = vec![0; n];
        for i in (0..n).rev() {
            subtree_mass[i] += bodies[i].mass;
            subtree_v_end[i] = subtree_v_end[i].max(joints[i].idx_v + joints[i].nv);
            if let Some(p) = bodies[i].parent {
                subtree_mass[p] += subtree_mass[i];
                subtree_v_end[p] = subtree_v_end[p].max(subtree_v_end[i]);
            }
        }
        let massless_leaves: Vec<&str> =
            (0..n).filter(|&i| bodies[i].massless && joints[i].nv > 0 && subtree_mass[i] <= 0.0).map(|i| bodies[i].name.as_str()).collect();
        if !massless_leaves.is_empty() {
            warnings.push(format!(
                "massless and carrying nothing with mass: {}; kinematics, muscle geometry and inverse kinematics work, forward dynamics fails (singular mass matrix)",
                massless_leaves.join(", ")
            ));
        }
        let mut dof_parent = vec![None; nv];
        for i in 0..n {
            let j = &joints[i];
            let mut above = None;
            let mut b = bodies[i].parent;
            while let Some(p) = b {
                if joints[p].nv > 0 {
                    above = Some(joints[p].idx_v + joints[p].nv - 1);
                    break;
                }
                b = bodies[p].parent;
            }
            for k in 0..j.nv {
                dof_parent[j.idx_v + k] = if k == 0 { above } else { Some(j.idx_v + k - 1) };
            }
        }
        let mut markers = vec![];
        let mut marker_names = HashMap::new();
        for (name, body, offset) in &self.markers {
            let el = format!("marker[{name}]");
            if marker_names.insert(name.clone(), ()).is_some() {
                return Err(ModelError::DuplicateName { element: el, name: name.clone() });
            }
            check_finite3(&el, "offset", offset)?;
            let body_id = if body == "ground" {
                None
            } else {
                Some(new_index[*index.get(body.as_str()).ok_or_else(|| ModelError::MissingBody { element: el.clone(), body: body.clone() })?])
            };
            markers.push(Marker { name: name.clone(), body: body_id, offset: *offset });
        }
        Ok(Model {
            name: self.name.clone(),
            gravity: self.gravity,
            bodies,
            joints,
            markers,
            nq,
            nv,
            q_names,
            v_names,
            dof_body,
            children,
            subtree_v_end,
            dof_parent,
            warnings,
        })
    }

    fn topological_order(&self, index: &HashMap<&str, usize>) -> Result<Vec<usize>, ModelError> {
        let n = self.bodies.len();
        let mut children = vec![vec![]; n];
        let mut roots = vec![];
        for (k, b) in self.bodies.iter().enumerate() {
            if b.parent == "ground" {
                roots.push(k);
            } else {
                children[index[b.parent.as_str()]].push(k);
            }
        }
        let mut order = Vec::with_capacity(n);
        let mut stack: Vec<usize> = roots.into_iter().rev().collect();
        while let Some(k) = stack.pop() {
            order.push(k);
            stack.extend(children[k].iter().rev());
        }
        if order.len() != n {
            let mut seen = vec![false; n];
            for &k in &order {
                seen[k] = true;
            }
            let bodies = (0..n).filter(|&k| !seen[k]).map(|k| self.bodies[k].name.clone()).collect();
            return Err(ModelError::Cycle { bodies });
        }
        Ok(order)
    }
}

/// The rotation axes of a revolute joint, or of a custom joint made only of identity rotations
/// of its coordinates in order.
fn rotations_of(kind: &JointKind) -> Option<Vec<TransformAxis>> {
    let identity = crate::function::Function::identity();
    match kind {
        JointKind::Revolute { axis } => Some(vec![TransformAxis { axis: *axis, coordinate: Some(0), function: identity }]),
        JointKind::Custom(c) if c.translations.is_empty() && c.rotations.iter().enumerate().all(|(k, a)| a.coordinate == Some(k) && a.function == identity) => Some(c.rotations.clone()),
        _ => None,
    }
}

fn compile_joint(el: &str, j: &JointSpec) -> Result<(JointModel, Vec<Coordinate>), ModelError> {
    let count = |expected: usize| {
        if j.coordinates.len() == expected {
            Ok(())
        } else {
            Err(ModelError::CoordinateCount {
                element: el.into(),
                joint_type: j.kind.type_name().into(),
                expected,
                got: j.coordinates.len(),
            })
        }
    };
    let axis = ChainAxis::new;
    let model = match &j.kind {
        JointKind::Revolute { axis } => {
            count(1)?;
            JointModel::Revolute { axis: unit_axis(el, axis)? }
        }
        JointKind::Prismatic { axis } => {
            count(1)?;
            JointModel::Prismatic { axis: unit_axis(el, axis)? }
        }
        JointKind::Universal { axis1, axis2 } => {
            count(2)?;
            JointModel::Axes(AxisChain {
                axes: vec![axis(unit_axis(el, axis1)?, AxisMotion::Rotation, 0), axis(unit_axis(el, axis2)?, AxisMotion::Rotation, 1)],
            })
        }
        JointKind::Planar => {
            count(3)?;
            JointModel::Axes(AxisChain {
                axes: vec![
                    axis(Vector3::x(), AxisMotion::Translation, 0),
                    axis(Vector3::y(), AxisMotion::Translation, 1),
                    axis(Vector3::z(), AxisMotion::Rotation, 2),
                ],
            })
        }
        JointKind::Spherical => {
            count(0)?;
            JointModel::Spherical
        }
        JointKind::Free => {
            count(0)?;
            JointModel::Free
        }
        JointKind::Weld => {
            count(0)?;
            JointModel::Weld
        }
        JointKind::Custom(c) => {
            if c.rotations.len() > 3 || c.translations.len() > 3 {
                return Err(ModelError::BadCustomJoint {
                    element: el.into(),
                    reason: format!("at most 3 rotations and 3 translations, got {} and {}", c.rotations.len(), c.translations.len()),
                });
            }
            let mut axes = CustomJoint { rotations: vec![], translations: vec![] };
            for (k, a) in c.rotations.iter().chain(c.translations.iter()).enumerate() {
                let ael = format!("{el}.axis[{k}]");
                a.function.validate().map_err(|source| ModelError::BadFunction { element: ael.clone(), source })?;
                if let Some(ci) = a.coordinate {
                    if ci >= j.coordinates.len() {
                        return Err(ModelError::BadCustomJoint {
                            element: ael,
                            reason: format!("uses coordinate index {ci} but the joint has {} coordinate(s)", j.coordinates.len()),
                        });
                    }
                }
                let axis = TransformAxis { axis: unit_axis(&ael, &a.axis)?, coordinate: a.coordinate, function: a.function.clone() };
                if k < c.rotations.len() {
                    axes.rotations.push(axis);
                } else {
                    axes.translations.push(axis);
                }
            }
            if axes.ncoords() != j.coordinates.len() {
                return Err(ModelError::BadCustomJoint {
                    element: el.into(),
                    reason: format!("declares {} coordinate(s) but its axes use {}", j.coordinates.len(), axes.ncoords()),
                });
            }
            match AxisChain::of_custom(&axes, j.coordinates.len()) {
                Some(chain) => JointModel::Axes(chain),
                None => JointModel::Custom(axes),
            }
        }
    };
    for c in &j.coordinates {
        let cel = format!("{el}.coordinate[{}]", c.name);
        if c.range[0].is_nan() || c.range[1].is_nan() || c.range[0] > c.range[1] {
            return Err(ModelError::BadCoordinate { element: cel, reason: format!("range [{}, {}] must have min ≤ max", c.range[0], c.range[1]) });
        }
        if !c.default.is_finite() {
            return Err(ModelError::BadCoordinate { element: cel, reason: "default must be finite".into() });
        }
    }
    Ok((model, j.coordinates.clone()))
}
