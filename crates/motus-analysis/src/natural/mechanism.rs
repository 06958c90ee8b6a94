//! A multibody mechanism in natural coordinates (García de Jalón & Bayo 1994, ch. 3; seed
//! 003): the coordinates `q` are the global coordinates of the points and the components of
//! the unit vectors; rigid elements, joints and driven degrees of freedom are constraints
//! `φ(q, c(t)) = 0`, where `c(t)` are the driving channels (joint angles, the position and
//! Bryant angles of the base element).
//!
//! - **Rigid elements.** An element owns points and unit vectors. Its first point is the
//!   origin; the first three independent directions (from the origin to another point, or a
//!   unit vector) form its basis `X = [d₁ d₂ d₃]`. When only two are independent, an auxiliary
//!   unit vector `d₁ × d₂ / |d₁ × d₂|` is added. The basis keeps its dot products
//!   (`dᵢ·dⱼ = const`, six equations) and every other entity is a fixed combination of it
//!   (`r − r₀ = X c`, `u = X c`, three linear equations each).
//! - **Joints** share entities: a revolute joint shares a point and a unit vector, a Cardan
//!   joint shares a point and keeps the angle between its two axes (`u·v = const`). The base
//!   element is floating.
//! - **Driven degrees of freedom.** A joint angle about a unit axis `w` between a direction
//!   `f` of one element and `t` of the other is driven by
//!   `φ = s [cos θ (f × t)·w − sin θ (f·t − (f·w)(t·w))]`, `s = 1/(|f⊥||t⊥|)`, which equals
//!   `sin(ψ − θ)` for the actual angle `ψ`: it is regular at every angle and its multiplier is
//!   the joint torque. The base origin follows `r₀ = p(t)` and its basis
//!   `dₖ = R₀ R(α, β, γ) dₖᴸ` (Bryant angles `R = Rx(α) Ry(β) Rz(γ)` relative to its first
//!   measured orientation `R₀`, away from their singularity at β = ±90°).
//!
//! Element geometry (the local coordinates of the consistent model) is the average over the
//! frames of the measured entities in each element's own frame, the generalization of the COMPAMM paper
//! figure 6's `MeanLength` conditioning.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use num_dual::DualNum;

/// A direction of an element: from point `a` to point `b`, or a unit vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Dir {
    /// `r_b − r_a` (point indices).
    Diff(usize, usize),
    /// A unit vector (vector index).
    Unit(usize),
}

/// One scalar constraint equation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Constraint {
    /// `a·b − value = 0`.
    Dot { a: Dir, b: Dir, value: f64 },
    /// Component `comp` of `target − origin − Σ cₖ dₖ = 0` (`origin` none for a vector target).
    Linear { target: usize, origin: Option<usize>, terms: [(Dir, f64); 3], comp: usize },
    /// A driven joint angle (channel `channel`).
    Angle { axis: Dir, from: Dir, to: Dir, channel: usize, scale: f64 },
    /// Component `comp` of the base origin minus channels `channel..channel + 3`.
    BasePosition { point: usize, comp: usize, channel: usize },
    /// Component `comp` of `d − R₀ R(α, β, γ) local`, Bryant angles in channels
    /// `channel..+3` relative to the base's first measured orientation `R₀`.
    BaseOrientation { dir: Dir, local: Vector3<f64>, reference: Matrix3<f64>, comp: usize, channel: usize },
}

/// A joint between two elements.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// A shared point and a shared unit axis: one angle.
    Revolute {
        /// The shared point.
        point: usize,
        /// The shared axis (vector index).
        axis: usize,
    },
    /// A shared point; axis `a` of the parent and axis `b` of the child keep their angle: two
    /// angles.
    Cardan {
        /// The shared point.
        point: usize,
        /// The parent's axis.
        a: usize,
        /// The child's axis.
        b: usize,
    },
}

/// A joint of the mechanism (the child is farther from the base).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Kind and entities.
    pub kind: JointKind,
    /// Parent element index.
    pub parent: usize,
    /// Child element index.
    pub child: usize,
}

impl Joint {
    /// The joint point.
    pub fn point(&self) -> usize {
        match self.kind {
            JointKind::Revolute { point, .. } | JointKind::Cardan { point, .. } => point,
        }
    }
}

/// Mass properties of an element in the coordinates of its basis (constant in natural
/// coordinates): a body point `r = Σₐ wₐ Eₐ` over the element's four basis entities
/// (origin and the three direction entities), `wₐ` affine in the point's basis coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementInertia {
    /// Mass (kg).
    pub mass: f64,
    /// `∫ w dm` (kg).
    pub first: Vector4<f64>,
    /// `∫ w wᵀ dm` (kg): the element mass matrix is `M̄ ⊗ I₃`.
    pub second: Matrix4<f64>,
}

/// A rigid element.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Name.
    pub name: String,
    /// Points (indices), the first being the origin.
    pub points: Vec<usize>,
    /// Unit vectors (indices), including an auxiliary one when needed.
    pub vectors: Vec<usize>,
    /// Local coordinates of the points (m) in the element frame.
    pub local_points: Vec<Vector3<f64>>,
    /// Local components of the vectors.
    pub local_vectors: Vec<Vector3<f64>>,
    /// The basis directions.
    pub basis: [Dir; 3],
    /// The basis in local components (columns).
    pub basis_local: Matrix3<f64>,
    /// Mass properties (none for a massless element).
    pub inertia: Option<ElementInertia>,
    /// Orientation of the element frame at its first measured frame.
    pub reference_frame: Matrix3<f64>,
}

impl Element {
    /// The entity blocks of the basis (origin point, then the direction entities) as
    /// coordinate offsets.
    pub(crate) fn basis_blocks(&self, mech: &Mechanism) -> [usize; 4] {
        let e = |d: Dir| match d {
            Dir::Diff(_, b) => mech.point_block(b),
            Dir::Unit(v) => mech.vector_block(v),
        };
        [mech.point_block(self.points[0]), e(self.basis[0]), e(self.basis[1]), e(self.basis[2])]
    }
}

/// A driving channel.
#[derive(Debug, Clone, PartialEq)]
pub enum Channel {
    /// A joint angle (rad).
    Angle {
        /// Name, e.g. `RKnee` or `RAnkle.1`.
        name: String,
        /// The joint.
        joint: usize,
    },
    /// A component of the base origin (m).
    BasePosition(usize),
    /// A Bryant angle of the base (rad).
    BaseRotation(usize),
}

/// Mass data of an element as declared: per frame, the centre of mass and two points on the
/// long axis; radii of gyration as fractions of the axis length.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySpec {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass per frame (m).
    pub com: Vec<Vector3<f64>>,
    /// Proximal end of the long axis per frame.
    pub axis_from: Vec<Vector3<f64>>,
    /// Distal end of the long axis per frame.
    pub axis_to: Vec<Vector3<f64>>,
    /// Radius of gyration about the long axis / axis length.
    pub k_long: f64,
    /// Radius of gyration about transverse axes / axis length.
    pub k_transverse: f64,
}

/// An element as declared, by entity names.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementSpec {
    /// Name.
    pub name: String,
    /// Point names (the first is the origin).
    pub points: Vec<String>,
    /// Unit vector names.
    pub vectors: Vec<String>,
    /// Mass data.
    pub body: Option<BodySpec>,
    /// Local coordinates given for every point and vector (name, is a vector, coordinates in
    /// any frame of the element); empty to average them from the trajectories.
    pub locals: Vec<(String, bool, Vector3<f64>)>,
}

/// A joint as declared, by names.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// Name.
    pub name: String,
    /// Elements it connects.
    pub elements: (String, String),
    /// The shared point.
    pub point: String,
    /// Axes: one (revolute, shared) or two (Cardan: first element's, second element's).
    pub axes: Vec<String>,
}

/// A mechanism as declared, with the measured trajectories of its entities.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MechanismSpec {
    /// Point names and their trajectories (m; NaN where unseen).
    pub points: Vec<(String, Vec<Vector3<f64>>)>,
    /// Unit vector names and trajectories.
    pub vectors: Vec<(String, Vec<Vector3<f64>>)>,
    /// Elements.
    pub elements: Vec<ElementSpec>,
    /// Joints.
    pub joints: Vec<JointSpec>,
    /// The floating (base) element.
    pub base: String,
}

/// Why a mechanism cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanismError {
    /// A name is not declared.
    #[error("{0}")]
    Unknown(String),
    /// An element's geometry is degenerate.
    #[error("element '{0}': {1}")]
    Element(String, String),
    /// A joint is inconsistent with its elements.
    #[error("joint '{0}': {1}")]
    Joint(String, String),
    /// The topology is not a tree rooted at the base.
    #[error("{0}")]
    Topology(String),
}

/// An immutable mechanism: entities, elements, joints, constraints and driving channels.
#[derive(Debug, Clone)]
pub struct Mechanism {
    /// Point names.
    pub point_names: Vec<String>,
    /// Unit vector names (auxiliary vectors are named `ELEMENT.aux`).
    pub vector_names: Vec<String>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Joints.
    pub joints: Vec<Joint>,
    /// The base element.
    pub base: usize,
    /// Driving channels.
    pub channels: Vec<Channel>,
    pub(crate) constraints: Vec<Constraint>,
    /// Elements in order from the base (parents before children).
    pub order: Vec<usize>,
    /// Parent joint of each element (none for the base).
    pub parent_joint: Vec<Option<usize>>,
}

fn frame_of(d1: Vector3<f64>, d2: Vector3<f64>) -> Option<Matrix3<f64>> {
    let e1 = d1.try_normalize(1e-12)?;
    let e3 = d1.cross(&d2).try_normalize(1e-12)?;
    Some(Matrix3::from_columns(&[e1, e3.cross(&e1), e3]))
}

fn mean_unit(vs: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    vs.iter().fold(Vector3::zeros(), |a, v| a + v).try_normalize(1e-12)
}

fn mean(vs: &[Vector3<f64>]) -> Vector3<f64> {
    vs.iter().fold(Vector3::zeros(), |a, v| a + v) / vs.len().max(1) as f64
}

/// The rotation nearest `m` (polar decomposition `U Vᵀ` of its SVD).
fn nearest_rotation(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let svd = m.svd(true, true);
    Some(svd.u? * svd.v_t?)
}

/// `Rx(α) Ry(β) Rz(γ)` ([`motus_core::spatial::rotation_xyz_body`]) in any dual scalar, for
/// the derivatives of the base drivers.
pub(crate) fn bryant_matrix<D: DualNum<Primitive = f64> + Copy>(a: D, b: D, g: D) -> [[D; 3]; 3] {
    let (sa, ca) = (a.sin(), a.cos());
    let (sb, cb) = (b.sin(), b.cos());
    let (sg, cg) = (g.sin(), g.cos());
    [
        [cb * cg, -(cb * sg), sb],
        [ca * sg + sa * sb * cg, ca * cg - sa * sb * sg, -(sa * cb)],
        [sa * sg - ca * sb * cg, sa * cg + ca * sb * sg, ca * cb],
    ]
}

impl Mechanism {
    /// Number of coordinates.
    pub fn ncoords(&self) -> usize {
        3 * (self.point_names.len() + self.vector_names.len())
    }

    /// Number of scalar constraint equations.
    pub fn nconstraints(&self) -> usize {
        self.constraints.len()
    }

    /// The first coordinate of point `p`.
    pub fn point_block(&self, p: usize) -> usize {
        3 * p
    }

    /// The first coordinate of vector `v`.
    pub fn vector_block(&self, v: usize) -> usize {
        3 * (self.point_names.len() + v)
    }

    pub(crate) fn dir_blocks(&self, d: Dir) -> (usize, Option<usize>) {
        match d {
            Dir::Diff(a, b) => (self.point_block(b), Some(self.point_block(a))),
            Dir::Unit(v) => (self.vector_block(v), None),
        }
    }

    /// Builds the mechanism from its declaration and measured trajectories.
    pub fn build(spec: &MechanismSpec) -> Result<Self, MechanismError> {
        let point_names: Vec<String> = spec.points.iter().map(|(n, _)| n.clone()).collect();
        let mut vector_names: Vec<String> = spec.vectors.iter().map(|(n, _)| n.clone()).collect();
        let mut vector_traj: Vec<Vec<Vector3<f64>>> = spec.vectors.iter().map(|(_, t)| t.clone()).collect();
        let point_traj: Vec<&Vec<Vector3<f64>>> = spec.points.iter().map(|(_, t)| t).collect();
        let frames = spec.points.first().map(|(_, t)| t.len()).unwrap_or(0);
        let find = |names: &[String], n: &str, what: &str, owner: &str| -> Result<usize, MechanismError> {
            names.iter().position(|x| x == n).ok_or_else(|| MechanismError::Unknown(format!("{owner}: no {what} '{n}'")))
        };
        let mut elements = vec![];
        let mut constraints = vec![];
        let mut dots: Vec<(Dir, Dir)> = vec![];
        let mut push_dot = |constraints: &mut Vec<Constraint>, a: Dir, b: Dir, value: f64| {
            let key = if a <= b { (a, b) } else { (b, a) };
            if !dots.contains(&key) {
                dots.push(key);
                constraints.push(Constraint::Dot { a: key.0, b: key.1, value });
            }
        };
        for es in &spec.elements {
            let owner = format!("element '{}'", es.name);
            let pts: Vec<usize> = es.points.iter().map(|n| find(&point_names, n, "point", &owner)).collect::<Result<_, _>>()?;
            let mut vecs: Vec<usize> = es.vectors.iter().map(|n| find(&vector_names, n, "vector", &owner)).collect::<Result<_, _>>()?;
            if pts.is_empty() {
                return Err(MechanismError::Element(es.name.clone(), "needs at least one point (its origin)".into()));
            }
            let directions = |vecs: &[usize]| -> Vec<Dir> { pts[1..].iter().map(|&p| Dir::Diff(pts[0], p)).chain(vecs.iter().map(|&v| Dir::Unit(v))).collect() };
            let measured = |d: Dir, k: usize, vt: &[Vec<Vector3<f64>>]| -> Vector3<f64> {
                match d {
                    Dir::Diff(a, b) => point_traj[b][k] - point_traj[a][k],
                    Dir::Unit(v) => vt[v][k],
                }
            };
            // The element frame at each frame from its first two independent directions.
            let dirs = directions(&vecs);
            let seen: Vec<usize> = (0..frames)
                .filter(|&k| pts.iter().all(|&p| point_traj[p][k].iter().all(|x| x.is_finite())) && vecs.iter().all(|&v| vector_traj[v][k].iter().all(|x| x.is_finite())))
                .collect();
            if seen.is_empty() {
                return Err(MechanismError::Element(es.name.clone(), "no frame where all its points and vectors are measured".into()));
            }
            let k0 = seen[0];
            let mut pair = None;
            'outer: for i in 0..dirs.len() {
                for j in i + 1..dirs.len() {
                    let (a, b) = (measured(dirs[i], k0, &vector_traj), measured(dirs[j], k0, &vector_traj));
                    if a.cross(&b).norm() > 0.05 * a.norm() * b.norm() {
                        pair = Some((dirs[i], dirs[j]));
                        break 'outer;
                    }
                }
            }
            let Some((d1, d2)) = pair else {
                return Err(MechanismError::Element(es.name.clone(), "its points and vectors give fewer than two independent directions; add a vector or a point off its line".into()));
            };
            let frames_of: Vec<Option<Matrix3<f64>>> = (0..frames).map(|k| if seen.contains(&k) { frame_of(measured(d1, k, &vector_traj), measured(d2, k, &vector_traj)) } else { None }).collect();
            let local_point = |p: usize| -> Vector3<f64> { mean(&seen.iter().filter_map(|&k| frames_of[k].map(|f| f.transpose() * (point_traj[p][k] - point_traj[pts[0]][k]))).collect::<Vec<_>>()) };
            let local_vector = |vt: &[Vec<Vector3<f64>>], v: usize| -> Option<Vector3<f64>> { mean_unit(&seen.iter().filter_map(|&k| frames_of[k].map(|f| f.transpose() * vt[v][k].normalize())).collect::<Vec<_>>()) };
            let given = !es.locals.is_empty();
            let (mut local_points, mut local_vectors) = (vec![], vec![]);
            if given {
                let find_local = |name: &str, vector: bool| es.locals.iter().find(|(n, v, _)| n == name && *v == vector).map(|(_, _, x)| *x);
                for &p in &pts {
                    local_points.push(find_local(&point_names[p], false).ok_or_else(|| MechanismError::Element(es.name.clone(), format!("local coordinates are given, but not for point '{}'", point_names[p])))?);
                }
                let origin = local_points[0];
                local_points.iter_mut().for_each(|x| *x -= origin);
                for &v in &vecs {
                    let x = find_local(&vector_names[v], true).ok_or_else(|| MechanismError::Element(es.name.clone(), format!("local coordinates are given, but not for vector '{}'", vector_names[v])))?;
                    local_vectors.push(x.try_normalize(1e-12).ok_or_else(|| MechanismError::Element(es.name.clone(), format!("local vector '{}' has zero length", vector_names[v])))?);
                }
            } else {
                local_points = pts.iter().map(|&p| local_point(p)).collect();
                local_points[0] = Vector3::zeros();
                for &v in &vecs {
                    local_vectors.push(local_vector(&vector_traj, v).ok_or_else(|| MechanismError::Element(es.name.clone(), format!("vector '{}' has zero length", vector_names[v])))?);
                }
            }
            let local_of = |d: Dir, lp: &[Vector3<f64>], lv: &[Vector3<f64>], vecs: &[usize]| -> Vector3<f64> {
                match d {
                    Dir::Diff(_, b) => lp[pts.iter().position(|&p| p == b).unwrap_or(0)],
                    Dir::Unit(v) => lv[vecs.iter().position(|&x| x == v).unwrap_or(0)],
                }
            };
            let mut basis = None;
            'b: for i in 0..dirs.len() {
                for j in i + 1..dirs.len() {
                    for k in j + 1..dirs.len() {
                        let m = Matrix3::from_columns(&[local_of(dirs[i], &local_points, &local_vectors, &vecs), local_of(dirs[j], &local_points, &local_vectors, &vecs), local_of(dirs[k], &local_points, &local_vectors, &vecs)]);
                        let scale = m.column_iter().map(|c| c.norm()).product::<f64>();
                        if m.determinant().abs() > 0.05 * scale {
                            basis = Some([dirs[i], dirs[j], dirs[k]]);
                            break 'b;
                        }
                    }
                }
            }
            let basis = match basis {
                Some(b) => b,
                None => {
                    let v = vector_names.len();
                    vector_names.push(format!("{}.aux", es.name));
                    vector_traj.push((0..frames).map(|k| frames_of[k].map(|f| f.column(2).into_owned()).unwrap_or(Vector3::repeat(f64::NAN))).collect());
                    let aux = local_of(d1, &local_points, &local_vectors, &vecs).cross(&local_of(d2, &local_points, &local_vectors, &vecs));
                    vecs.push(v);
                    local_vectors.push(aux.try_normalize(1e-12).ok_or_else(|| MechanismError::Element(es.name.clone(), "its local directions are parallel".into()))?);
                    [d1, d2, Dir::Unit(v)]
                }
            };
            let basis_local = Matrix3::from_columns(&basis.map(|d| local_of(d, &local_points, &local_vectors, &vecs)));
            let inverse = basis_local.try_inverse().ok_or_else(|| MechanismError::Element(es.name.clone(), "singular basis".into()))?;
            // The rotation local → lab at frame k that best maps the local basis onto the
            // measured one (polar decomposition of X X_L⁻¹).
            let fitted_frame = |k: usize| -> Option<Matrix3<f64>> {
                let x = Matrix3::from_columns(&basis.map(|d| measured(d, k, &vector_traj)));
                nearest_rotation(&(x * inverse))
            };
            for i in 0..3 {
                for j in i..3 {
                    push_dot(&mut constraints, basis[i], basis[j], basis_local.column(i).dot(&basis_local.column(j)));
                }
            }
            for (k, &v) in vecs.iter().enumerate() {
                if !basis.contains(&Dir::Unit(v)) {
                    let c = inverse * local_vectors[k];
                    for comp in 0..3 {
                        constraints.push(Constraint::Linear { target: v, origin: None, terms: [(basis[0], c[0]), (basis[1], c[1]), (basis[2], c[2])], comp });
                    }
                }
            }
            for (k, &p) in pts.iter().enumerate().skip(1) {
                if !basis.iter().any(|d| matches!(d, Dir::Diff(_, b) if *b == p)) {
                    let c = inverse * local_points[k];
                    for comp in 0..3 {
                        constraints.push(Constraint::Linear { target: p, origin: Some(pts[0]), terms: [(basis[0], c[0]), (basis[1], c[1]), (basis[2], c[2])], comp });
                    }
                }
            }
            let inertia = match &es.body {
                None => None,
                Some(b) => {
                    let to_local = |g: &[Vector3<f64>], direction: bool| -> Vec<Vector3<f64>> {
                        seen.iter()
                            .filter_map(|&k| {
                                let f = if given { fitted_frame(k)? } else { frames_of[k]? };
                                let x = g.get(k)?;
                                x.iter().all(|v| v.is_finite()).then(|| if direction { f.transpose() * x } else { f.transpose() * (x - point_traj[pts[0]][k]) })
                            })
                            .collect()
                    };
                    let com = mean(&to_local(&b.com, false));
                    let axis: Vec<Vector3<f64>> = b.axis_to.iter().zip(&b.axis_from).map(|(t, f)| t - f).collect();
                    let axis_local = to_local(&axis, true);
                    let length = axis_local.iter().map(|a| a.norm()).sum::<f64>() / axis_local.len().max(1) as f64;
                    let a = mean_unit(&axis_local).ok_or_else(|| MechanismError::Element(es.name.clone(), "its long axis has zero length".into()))?;
                    if !(b.mass >= 0.0 && b.mass.is_finite()) {
                        return Err(MechanismError::Element(es.name.clone(), format!("mass must be a non-negative number of kg, not {}", b.mass)));
                    }
                    let aat = a * a.transpose();
                    let i_com = b.mass * length * length * (b.k_transverse.powi(2) * (Matrix3::identity() - aat) + b.k_long.powi(2) * aat);
                    Some(element_inertia(b.mass, &com, &i_com, &basis, &inverse))
                }
            };
            let reference_frame = if given { fitted_frame(k0) } else { frames_of[k0] }.unwrap_or_else(Matrix3::identity);
            elements.push(Element { name: es.name.clone(), points: pts, vectors: vecs, local_points, local_vectors, basis, basis_local, inertia, reference_frame });
        }
        let element_index = |n: &str, owner: &str| elements.iter().position(|e| e.name == n).ok_or_else(|| MechanismError::Unknown(format!("{owner}: no element '{n}'")));
        let base = element_index(&spec.base, "the floating base")?;
        // Joints: entities must belong to both elements; orientation from the base.
        let mut raw = vec![];
        for js in &spec.joints {
            let owner = format!("joint '{}'", js.name);
            let a = element_index(&js.elements.0, &owner)?;
            let b = element_index(&js.elements.1, &owner)?;
            let point = find(&point_names, &js.point, "point", &owner)?;
            for e in [a, b] {
                if !elements[e].points.contains(&point) {
                    return Err(MechanismError::Joint(js.name.clone(), format!("element '{}' does not contain point '{}'", elements[e].name, js.point)));
                }
            }
            let axes: Vec<usize> = js.axes.iter().map(|n| find(&vector_names, n, "vector", &owner)).collect::<Result<_, _>>()?;
            let kind = match axes.as_slice() {
                [u] => {
                    for e in [a, b] {
                        if !elements[e].vectors.contains(u) {
                            return Err(MechanismError::Joint(js.name.clone(), format!("a revolute joint shares its axis: element '{}' does not contain vector '{}'", elements[e].name, vector_names[*u])));
                        }
                    }
                    JointKind::Revolute { point, axis: *u }
                }
                [u, v] => {
                    if !elements[a].vectors.contains(u) || !elements[b].vectors.contains(v) {
                        return Err(MechanismError::Joint(js.name.clone(), format!("a Cardan joint needs vector '{}' in '{}' and '{}' in '{}'", js.axes[0], js.elements.0, js.axes[1], js.elements.1)));
                    }
                    JointKind::Cardan { point, a: *u, b: *v }
                }
                _ => return Err(MechanismError::Joint(js.name.clone(), "give one axis (revolute) or two (Cardan)".into())),
            };
            check_freedom(&js.name, &kind, &elements[a], &elements[b], &point_names, &vector_names)?;
            raw.push((js.name.clone(), kind, a, b));
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; elements.len()];
        let mut order = vec![base];
        let mut joints: Vec<Joint> = vec![];
        let mut used = vec![false; raw.len()];
        let mut head = 0;
        while head < order.len() {
            let e = order[head];
            head += 1;
            for (j, (name, kind, a, b)) in raw.iter().enumerate() {
                if used[j] || (*a != e && *b != e) {
                    continue;
                }
                let (parent, child, kind) = if *a == e {
                    (*a, *b, kind.clone())
                } else {
                    let kind = match *kind {
                        JointKind::Cardan { point, a, b } => JointKind::Cardan { point, a: b, b: a },
                        ref k => k.clone(),
                    };
                    (*b, *a, kind)
                };
                if order.contains(&child) {
                    return Err(MechanismError::Topology(format!("joint '{name}' closes a loop; joints must form a tree from the base '{}'", spec.base)));
                }
                used[j] = true;
                parent_joint[child] = Some(joints.len());
                order.push(child);
                joints.push(Joint { name: name.clone(), kind, parent, child });
            }
        }
        if let Some(e) = (0..elements.len()).find(|e| !order.contains(e)) {
            return Err(MechanismError::Topology(format!("element '{}' is not connected to the base '{}' by joints", elements[e].name, spec.base)));
        }
        let mut mech = Mechanism { point_names, vector_names, elements, joints, base, channels: vec![], constraints, order, parent_joint };
        let vector_traj_ref = &vector_traj;
        let mut channels = vec![];
        let mut driving = vec![];
        for (j, joint) in mech.joints.iter().enumerate() {
            let (pe, ce) = (&mech.elements[joint.parent], &mech.elements[joint.child]);
            match joint.kind {
                JointKind::Revolute { axis, .. } => {
                    let w = Dir::Unit(axis);
                    let f = mech.transverse(pe, joint.point(), w).ok_or_else(|| MechanismError::Joint(joint.name.clone(), format!("element '{}' has no direction off the axis", pe.name)))?;
                    let t = mech.transverse(ce, joint.point(), w).ok_or_else(|| MechanismError::Joint(joint.name.clone(), format!("element '{}' has no direction off the axis", ce.name)))?;
                    let scale = 1.0 / (mech.perp_length(pe, f, w) * mech.perp_length(ce, t, w));
                    driving.push(Constraint::Angle { axis: w, from: f, to: t, channel: channels.len(), scale });
                    channels.push(Channel::Angle { name: joint.name.clone(), joint: j });
                }
                JointKind::Cardan { a, b, .. } => {
                    let (u, v) = (Dir::Unit(a), Dir::Unit(b));
                    let cos = mech.mean_dot(vector_traj_ref, a, b);
                    push_cardan(&mut mech.constraints, u, v, cos);
                    let f = mech.transverse(pe, joint.point(), u).ok_or_else(|| MechanismError::Joint(joint.name.clone(), format!("element '{}' has no direction off its axis", pe.name)))?;
                    let t = mech.transverse(ce, joint.point(), v).ok_or_else(|| MechanismError::Joint(joint.name.clone(), format!("element '{}' has no direction off its axis", ce.name)))?;
                    let sin = (1.0 - cos * cos).max(0.0).sqrt();
                    if sin < 0.2 {
                        return Err(MechanismError::Joint(joint.name.clone(), "its two axes are nearly parallel; a Cardan joint needs crossing axes".into()));
                    }
                    driving.push(Constraint::Angle { axis: u, from: f, to: v, channel: channels.len(), scale: 1.0 / (mech.perp_length(pe, f, u) * sin) });
                    channels.push(Channel::Angle { name: format!("{}.1", joint.name), joint: j });
                    driving.push(Constraint::Angle { axis: v, from: u, to: t, channel: channels.len(), scale: 1.0 / (sin * mech.perp_length(ce, t, v)) });
                    channels.push(Channel::Angle { name: format!("{}.2", joint.name), joint: j });
                }
            }
        }
        let b = &mech.elements[base];
        let first = channels.len();
        for comp in 0..3 {
            driving.push(Constraint::BasePosition { point: b.points[0], comp, channel: first });
            channels.push(Channel::BasePosition(comp));
        }
        for (k, d) in b.basis.iter().enumerate() {
            for comp in 0..3 {
                driving.push(Constraint::BaseOrientation { dir: *d, local: b.basis_local.column(k).into_owned(), reference: b.reference_frame, comp, channel: first + 3 });
            }
        }
        for k in 0..3 {
            channels.push(Channel::BaseRotation(k));
        }
        mech.constraints.extend(driving);
        mech.channels = channels;
        Ok(mech)
    }

    fn local_dir(&self, e: &Element, d: Dir) -> Option<Vector3<f64>> {
        match d {
            Dir::Diff(a, b) => {
                let pa = e.local_points[e.points.iter().position(|&p| p == a)?];
                Some(e.local_points[e.points.iter().position(|&p| p == b)?] - pa)
            }
            Dir::Unit(v) => Some(e.local_vectors[e.vectors.iter().position(|&x| x == v)?]),
        }
    }

    /// The direction of element `e` most transverse to axis `w` (from the joint point to one
    /// of its points, or one of its vectors).
    fn transverse(&self, e: &Element, point: usize, w: Dir) -> Option<Dir> {
        let wl = self.local_dir(e, w)?;
        let cands = e.points.iter().filter(|&&p| p != point).map(|&p| Dir::Diff(point, p)).chain(e.vectors.iter().map(|&v| Dir::Unit(v)).filter(|d| *d != w));
        let scored: Vec<(f64, Dir)> = cands
            .filter_map(|d| {
                let l = self.local_dir(e, d)?;
                let s = l.cross(&wl).norm() / l.norm().max(1e-300);
                (s > 0.2).then_some((s, d))
            })
            .collect();
        let best = scored.iter().map(|x| x.0).fold(0.0, f64::max);
        scored.iter().find(|x| x.0 >= 0.95 * best).map(|x| x.1)
    }

    fn perp_length(&self, e: &Element, d: Dir, w: Dir) -> f64 {
        match (self.local_dir(e, d), self.local_dir(e, w)) {
            (Some(l), Some(wl)) => l.cross(&wl.normalize()).norm(),
            _ => 1.0,
        }
    }

    fn mean_dot(&self, vectors: &[Vec<Vector3<f64>>], a: usize, b: usize) -> f64 {
        let d: Vec<f64> = vectors[a].iter().zip(&vectors[b]).map(|(u, v)| u.normalize().dot(&v.normalize())).filter(|x| x.is_finite()).collect();
        d.iter().sum::<f64>() / d.len().max(1) as f64
    }

    /// The driving channels' values measured on positions `q` (rad and m): joint angles, base
    /// origin and Bryant angles; NaN for each channel that a missing (NaN) entity of `q`
    /// leaves unknown.
    pub fn channel_values(&self, q: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.channels.len()];
        for c in &self.constraints {
            if let Constraint::Angle { axis, from, to, channel, .. } = *c {
                let (w, f, t) = (self.dir_value(q, axis).normalize(), self.dir_value(q, from), self.dir_value(q, to));
                out[channel] = f.cross(&t).dot(&w).atan2(f.dot(&t) - f.dot(&w) * t.dot(&w));
            }
        }
        let b = &self.elements[self.base];
        let o = self.point_block(b.points[0]);
        let first = self.channels.iter().position(|c| matches!(c, Channel::BasePosition(_))).unwrap_or(0);
        out[first..first + 3].copy_from_slice(&q[o..o + 3]);
        let x = Matrix3::from_columns(&b.basis.map(|d| self.dir_value(q, d)));
        if !x.iter().all(|v| v.is_finite()) {
            out[first + 3..first + 6].fill(f64::NAN);
            return out;
        }
        let r = x * b.basis_local.try_inverse().unwrap_or_else(Matrix3::identity);
        let rot = nearest_rotation(&r).unwrap_or(r);
        out[first + 3..first + 6].copy_from_slice(&motus_core::spatial::xyz_body_from_rotation(&(b.reference_frame.transpose() * rot)));
        out
    }

    /// Point `p` in coordinates `q`.
    pub fn point(&self, q: &[f64], p: usize) -> Vector3<f64> {
        let b = self.point_block(p);
        Vector3::new(q[b], q[b + 1], q[b + 2])
    }

    /// Vector `v` in coordinates `q`.
    pub fn vector(&self, q: &[f64], v: usize) -> Vector3<f64> {
        let b = self.vector_block(v);
        Vector3::new(q[b], q[b + 1], q[b + 2])
    }

    pub(crate) fn dir_value(&self, q: &[f64], d: Dir) -> Vector3<f64> {
        let (p, m) = self.dir_blocks(d);
        let v = Vector3::new(q[p], q[p + 1], q[p + 2]);
        match m {
            Some(m) => v - Vector3::new(q[m], q[m + 1], q[m + 2]),
            None => v,
        }
    }

    /// The measured coordinates at frame `k` of `spec` (auxiliary vectors from the element
    /// frames), in this mechanism's layout.
    pub fn measured_coordinates(&self, spec: &MechanismSpec, k: usize) -> Vec<f64> {
        let mut q = vec![f64::NAN; self.ncoords()];
        for (i, (_, t)) in spec.points.iter().enumerate() {
            q[3 * i..3 * i + 3].copy_from_slice(t[k].as_slice());
        }
        for (i, (_, t)) in spec.vectors.iter().enumerate() {
            let b = self.vector_block(i);
            q[b..b + 3].copy_from_slice(t[k].normalize().as_slice());
        }
        for e in &self.elements {
            for &v in &e.vectors {
                if v >= spec.vectors.len() {
                    let w = self.dir_value(&q, e.basis[0]).cross(&self.dir_value(&q, e.basis[1])).normalize();
                    let b = self.vector_block(v);
                    q[b..b + 3].copy_from_slice(w.as_slice());
                }
            }
        }
        q
    }
}

/// Refuses a joint whose elements share more than the joint needs: each entity both elements
/// hold, besides the joint point, fixes a direction in both (a shared vector, or the line from
/// the joint point to a shared point). One independent shared direction leaves a single
/// rotation about it and two leave none, so a Cardan joint whose elements also share a vector
/// is a hinge (its second angle is 0 in every frame), and a revolute joint whose elements
/// share a point or vector off its axis is rigid. Directions are compared in the first
/// element's local frame.
fn check_freedom(name: &str, kind: &JointKind, a: &Element, b: &Element, point_names: &[String], vector_names: &[String]) -> Result<(), MechanismError> {
    let (JointKind::Revolute { point: joint_point, .. } | JointKind::Cardan { point: joint_point, .. }) = *kind;
    let local_point = |p: usize| a.points.iter().position(|&q| q == p).map(|k| a.local_points[k]);
    let origin = local_point(joint_point).unwrap_or_default();
    let mut shared: Vec<(String, Vector3<f64>)> = a
        .points
        .iter()
        .filter(|p| **p != joint_point && b.points.contains(p))
        .filter_map(|&p| Some((format!("point '{}'", point_names[p]), local_point(p)? - origin)))
        .collect();
    shared.extend(a.vectors.iter().enumerate().filter(|(_, v)| b.vectors.contains(v)).map(|(k, &v)| (format!("vector '{}'", vector_names[v]), a.local_vectors[k])));
    let mut independent: Vec<Vector3<f64>> = vec![];
    for (_, d) in &shared {
        let Some(u) = d.try_normalize(1e-12) else { continue };
        if independent.iter().all(|w| w.cross(&u).norm() > 0.05) {
            independent.push(u);
        }
    }
    let (declared, what) = match kind {
        JointKind::Revolute { .. } => (1, "a revolute joint (1 rotation)"),
        JointKind::Cardan { .. } => (2, "a Cardan joint (2 rotations)"),
    };
    let left = match independent.len() {
        0 => 3,
        1 => 1,
        _ => 0,
    };
    if left < declared {
        let fix = if declared == 2 { "give one element its own vector for the other joint it shares, or declare a revolute joint" } else { "share only the joint point and the axis" };
        return Err(MechanismError::Joint(
            name.into(),
            format!(
                "declared as {what}, but '{}' and '{}' share {}, which leaves {}; {fix}",
                a.name,
                b.name,
                shared.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" and "),
                if left == 1 { "only the rotation about it (the second angle would be 0 in every frame)" } else { "no rotation at all" }
            ),
        ));
    }
    Ok(())
}

fn push_cardan(constraints: &mut Vec<Constraint>, u: Dir, v: Dir, cos: f64) {
    let (a, b) = if u <= v { (u, v) } else { (v, u) };
    constraints.push(Constraint::Dot { a, b, value: cos });
}

/// Mass properties in basis coordinates: `c = X_L⁻¹ (ρ − o)`, `w(c) = w₀ + W c`, with
/// `w₀ = e₁` and `W` moving the weight of difference directions off the origin;
/// `∫ w dm = m (w₀ + W c_G)` and `∫ w wᵀ dm = m w₀w₀ᵀ + m(w₀(W c_G)ᵀ + W c_G w₀ᵀ) + W J Wᵀ`,
/// `J = X_L⁻¹ S X_L⁻ᵀ`, `S = m g gᵀ + ½ tr(I_G) 1 − I_G` (García de Jalón & Bayo 1994, §3.2).
fn element_inertia(mass: f64, com: &Vector3<f64>, i_com: &Matrix3<f64>, basis: &[Dir; 3], inverse: &Matrix3<f64>) -> ElementInertia {
    let mut w = nalgebra::Matrix4x3::zeros();
    for (k, d) in basis.iter().enumerate() {
        w[(k + 1, k)] = 1.0;
        if matches!(d, Dir::Diff(..)) {
            w[(0, k)] = -1.0;
        }
    }
    let w0 = Vector4::new(1.0, 0.0, 0.0, 0.0);
    let cg = inverse * com;
    let s = mass * com * com.transpose() + 0.5 * i_com.trace() * Matrix3::identity() - i_com;
    let j = inverse * s * inverse.transpose();
    let wc = w * cg;
    let first = mass * (w0 + wc);
    let second = mass * w0 * w0.transpose() + mass * (w0 * wc.transpose() + wc * w0.transpose()) + w * j * w.transpose();
    ElementInertia { mass, first, second }
}
