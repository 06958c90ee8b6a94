//! Muscle-tendon lengths, lengthening speeds and moment arms.
//!
//! The path at `q` is its active points in order, with the tangent points of each wrap
//! surface inserted into the segment that wraps. Wrap surfaces are applied as OpenSim 4 does
//! (`GeometryPath::applyWrapObjects`): each surface is tried on every segment within its
//! point range and kept on the first segment it must wrap (the straight line would cut the
//! surface) or else on the segment whose length grows least; with several surfaces this is
//! repeated, each time starting from the others' current tangent points, until the length
//! changes by less than 0.5 mm (at most 8 passes).
//!
//! The length is the sum of straight segments and surface paths. The lengthening speed is
//! `l̇ = ∂l/∂q · q̇` and the moment arm about coordinate `k` is `rₖ = −∂l/∂qₖ`; both come
//! from the same code evaluated with dual numbers (forward-mode automatic differentiation),
//! so they are exact derivatives of the computed length. Coordinates that move every body of
//! a path rigidly (all its bodies on the same side of the joint) have a zero moment arm and
//! are skipped.

use crate::cylinder::wrap_cylinder;
use crate::ellipsoid::wrap_ellipsoid;
use crate::sphere::wrap_sphere;
use crate::torus::wrap_torus;
use crate::geom::norm;
use crate::musculoskeletal::Musculoskeletal;
use crate::path::{GeometryPath, PointKind};
use crate::wrap::{WrapCode, WrapShape, WrapSolution};
use motus_core::{forward_kinematics_position, BodyId, Data, Force, Model, Motion, Pose, Real};
use nalgebra::{DMatrix, Vector3};
use num_dual::Dual64;

/// A path that cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// The path uses a wrap surface whose solver is not available.
    #[error("muscle '{muscle}': wrapping over {shape} '{object}' is not supported yet")]
    UnsupportedWrap {
        /// Muscle name.
        muscle: String,
        /// Surface type.
        shape: &'static str,
        /// Surface name.
        object: String,
    },
    /// No point of the path is active at this pose.
    #[error("muscle '{muscle}': fewer than two path points are active at this pose")]
    TooFewPoints {
        /// Muscle name.
        muscle: String,
    },
}

/// One point of the current path, in ground.
#[derive(Debug, Clone, Copy)]
pub struct Entry<T: Real> {
    world: Vector3<T>,
    /// Index in `path.points`, for via points.
    point: Option<usize>,
    /// Index in `path.wraps` and which tangent point (0 or 1), for wrap points.
    wrap: Option<(usize, u8)>,
    /// Surface length up to this point, on the second tangent point.
    surface: T,
}

impl<T: Real> Entry<T> {
    /// The point's position in ground (m).
    pub fn world(&self) -> Vector3<T> {
        self.world
    }
}

fn pose_of<'a, T: Real>(poses: &'a [Pose<T>], body: Option<BodyId>, ground: &'a Pose<T>) -> &'a Pose<T> {
    match body {
        Some(b) => &poses[b],
        None => ground,
    }
}

fn total_length<T: Real>(entries: &[Entry<T>]) -> T {
    let mut l = T::zero();
    for w in entries.windows(2) {
        l += match (w[0].wrap, w[1].wrap) {
            (Some((a, 0)), Some((b, 1))) if a == b => w[1].surface,
            _ => norm(&(w[1].world - w[0].world)),
        };
    }
    l
}

/// OpenSim caches a point's ground position the first time it is asked for in a
/// realization, and moving a wrap tangent point does not refresh it. Its wrap iteration uses
/// those positions to pick the segment to wrap and to decide when to stop, so Motus follows
/// the same positions for those two decisions (and only for them) to reproduce OpenSim's
/// paths; lengths are always measured from the current points.
const CACHED_WRAPS: usize = 8;

struct GroundCache<T: Real>([[Option<Vector3<T>>; 2]; CACHED_WRAPS]);

impl<T: Real> GroundCache<T> {
    fn position(&mut self, e: &Entry<T>) -> Vector3<T> {
        match e.wrap {
            Some((w, i)) if w < CACHED_WRAPS => *self.0[w][i as usize].get_or_insert(e.world),
            _ => e.world,
        }
    }

    fn total_length(&mut self, entries: &[Entry<T>]) -> T {
        let mut l = T::zero();
        for w in entries.windows(2) {
            l += match (w[0].wrap, w[1].wrap) {
                (Some((a, 0)), Some((b, 1))) if a == b => w[1].surface,
                _ => norm(&(self.position(&w[1]) - self.position(&w[0]))),
            };
        }
        l
    }
}

/// Length of `path` at `q`, given the body poses `poses` (`data.world_from_body` after
/// [`forward_kinematics_position`]); `entries` is scratch space that is reused.
pub fn path_length<T: Real>(
    system: &Musculoskeletal,
    muscle: &str,
    path: &GeometryPath,
    poses: &[Pose<T>],
    q: &[T],
    entries: &mut Vec<Entry<T>>,
) -> Result<T, PathError> {
    let ground = Pose::identity();
    entries.clear();
    for (k, p) in path.points.iter().enumerate() {
        if p.is_active(q) {
            let world = pose_of(poses, p.body, &ground).transform_point(&p.local_location(q));
            entries.push(Entry { world, point: Some(k), wrap: None, surface: T::zero() });
        }
    }
    if entries.len() < 2 {
        return Err(PathError::TooFewPoints { muscle: muscle.into() });
    }
    if path.wraps.is_empty() {
        return Ok(total_length(entries));
    }
    let nw = path.wraps.len();
    let single = nw == 1;
    let mut order = [0usize, 1];
    let passes = if single { 1 } else { 8 };
    let mut last = f64::INFINITY;
    let mut codes = [WrapCode::NoWrap; 2];
    let mut cache = GroundCache([[None; 2]; CACHED_WRAPS]);
    for pass in 0..passes {
        for i in 0..nw {
            let w = if i < 2 { order[i] } else { i };
            if let Some(at) = entries.iter().position(|e| e.wrap.is_some_and(|(x, _)| x == w)) {
                entries.drain(at..at + 2);
            }
            let pw = &path.wraps[w];
            let object = &system.wrap_objects[pw.wrap];
            let mut code = WrapCode::NoWrap;
            if object.active {
                let first = pw.range[0].unwrap_or(0);
                let last_point = pw.range[1].unwrap_or(path.points.len() - 1);
                let active = |k: &usize| path.points[*k].is_active(q);
                let (Some(s), Some(e)) = ((first..=last_point).find(active), (first..=last_point).rev().find(active)) else {
                    return Ok(total_length(entries));
                };
                let (Some(start), Some(end)) =
                    (entries.iter().position(|x| x.point == Some(s)), entries.iter().position(|x| x.point == Some(e)))
                else {
                    return Ok(total_length(entries));
                };
                let frame = pose_of(poses, object.body, &ground).compose(&Pose::cast_from(&object.pose));
                let to_surface = frame.inverse();
                let mut best: Option<(usize, WrapSolution<T>)> = None;
                let mut least = f64::INFINITY;
                for pt1 in start..end {
                    let (a, b) = (&entries[pt1], &entries[pt1 + 1]);
                    let same_surface = match (a.wrap, b.wrap) {
                        (Some((x, _)), Some((y, _))) => path.wraps[x].wrap == path.wraps[y].wrap,
                        _ => false,
                    };
                    if same_surface {
                        continue;
                    }
                    let p1 = to_surface.transform_point(&a.world);
                    let p2 = to_surface.transform_point(&b.world);
                    let (c, solution) = match object.shape {
                        WrapShape::Cylinder { radius, length } => wrap_cylinder(radius, length, object.quadrant, &p1, &p2, single),
                        WrapShape::Sphere { radius } => wrap_sphere(radius, object.quadrant, &p1, &p2),
                        WrapShape::Ellipsoid { radii } => wrap_ellipsoid(radii, object.quadrant, pw.method, &p1, &p2),
                        WrapShape::Torus { inner_radius, outer_radius } => {
                            wrap_torus(inner_radius, outer_radius, object.quadrant, &p1, &p2, single)
                        }
                    };
                    code = c;
                    let Some(solution) = solution else { continue };
                    if c == WrapCode::Mandatory {
                        best = Some((pt1, solution));
                        break;
                    }
                    if c == WrapCode::Wrapped {
                        let (g1, g2) = (cache.position(&entries[pt1]), cache.position(&entries[pt1 + 1]));
                        let (w1, w2) = (frame.transform_point(&solution.r1), frame.transform_point(&solution.r2));
                        let change = (norm(&(w1 - g1)) + solution.length + norm(&(g2 - w2)) - norm(&(g2 - g1))).value();
                        if change < least {
                            least = change;
                            best = Some((pt1, solution));
                        }
                    }
                }
                if let Some((pt1, s)) = best {
                    let r1 = frame.transform_point(&s.r1);
                    let r2 = frame.transform_point(&s.r2);
                    entries.insert(pt1 + 1, Entry { world: r1, point: None, wrap: Some((w, 0)), surface: T::zero() });
                    entries.insert(pt1 + 2, Entry { world: r2, point: None, wrap: Some((w, 1)), surface: s.length });
                }
            }
            if i < 2 {
                codes[i] = code;
            }
        }
        let length = cache.total_length(entries).value();
        if (length - last).abs() < 0.0005 {
            break;
        }
        last = length;
        if pass == 0 && nw > 1 && codes[0] == WrapCode::NoWrap && codes[1] == WrapCode::InsideRadius {
            order = [1, 0];
            if let Some(at) = entries.iter().position(|e| e.wrap.is_some_and(|(x, _)| x == 0)) {
                entries.drain(at..at + 2);
            }
        }
    }
    Ok(total_length(entries))
}

/// A force the muscle applies to a body at a point, both in ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// The body (ground when `None`).
    pub body: Option<BodyId>,
    /// Point of application in ground (m).
    pub point: Vector3<f64>,
    /// Force in ground (N).
    pub force: Vector3<f64>,
    /// Index in the muscle's `path.points` (`None` for wrap tangent points).
    pub path_point: Option<usize>,
}

/// Whether body `b` is `a` or hangs below it.
fn in_subtree(model: &Model, a: BodyId, b: Option<BodyId>) -> bool {
    let mut x = b;
    while let Some(c) = x {
        if c == a {
            return true;
        }
        x = model.bodies[c].parent;
    }
    false
}

/// For each velocity index, the muscles whose length it can change: those whose path has
/// bodies on both sides of the joint, or a point that the coordinate moves or switches.
pub fn spanned_muscles(system: &Musculoskeletal) -> Vec<Vec<usize>> {
    let model = &system.model;
    let mut spanned = vec![vec![]; model.nv];
    for (m, muscle) in system.muscles.iter().enumerate() {
        let mut bodies: Vec<Option<BodyId>> = muscle.path.points.iter().map(|p| p.body).collect();
        bodies.extend(muscle.path.wraps.iter().map(|w| system.wrap_objects[w.wrap].body));
        let moving: Vec<usize> = muscle.path.points.iter().flat_map(|p| p.coordinates()).collect();
        for k in 0..model.nv {
            let b = model.dof_body[k];
            let inside = bodies.iter().filter(|x| in_subtree(model, b, **x)).count();
            let q_of_k = model.joints[b].idx_q + (k - model.joints[b].idx_v);
            let moved = model.joints[b].nq == model.joints[b].nv && moving.contains(&q_of_k);
            if (inside > 0 && inside < bodies.len()) || moved {
                spanned[k].push(m);
            }
        }
    }
    spanned
}

/// Workspace for lengths, speeds and moment arms of every muscle of a [`Musculoskeletal`]
/// model; allocate once, reuse at every pose.
#[derive(Debug, Clone)]
pub struct MomentArms {
    data: Data<f64>,
    dual: Data<Dual64>,
    q_dual: Vec<Dual64>,
    q_const: Vec<Dual64>,
    v_dual: Vec<Dual64>,
    entries: Vec<Entry<f64>>,
    entries_dual: Vec<Entry<Dual64>>,
    /// For each velocity index, the muscles whose length it can change.
    spanned: Vec<Vec<usize>>,
    s_world: Vec<Motion<f64>>,
}

impl MomentArms {
    /// A workspace for `system`.
    pub fn new(system: &Musculoskeletal) -> Self {
        let model = &system.model;
        let spanned = spanned_muscles(system);
        Self {
            data: Data::new(model),
            dual: Data::new(model),
            q_dual: vec![Dual64::from(0.0); model.nq],
            q_const: vec![Dual64::from(0.0); model.nq],
            v_dual: vec![Dual64::from(0.0); model.nv],
            entries: Vec::with_capacity(16),
            entries_dual: Vec::with_capacity(16),
            spanned,
            s_world: vec![Motion::zero(); model.nv],
        }
    }

    /// Muscle-tendon lengths (m) at `q`, in muscle order.
    pub fn lengths(&mut self, system: &Musculoskeletal, q: &[f64], out: &mut [f64]) -> Result<(), PathError> {
        forward_kinematics_position(&system.model, &mut self.data, q);
        for (m, muscle) in system.muscles.iter().enumerate() {
            out[m] = path_length(system, &muscle.name, &muscle.path, &self.data.world_from_body, q, &mut self.entries)?;
        }
        Ok(())
    }

    fn seed(&mut self, model: &Model, q: &[f64]) {
        for (d, x) in self.q_const.iter_mut().zip(q) {
            *d = Dual64::from(*x);
        }
        model.integrate(&self.q_const, &self.v_dual, Dual64::from(1.0), &mut self.q_dual);
        forward_kinematics_position(model, &mut self.dual, &self.q_dual);
    }

    /// Lengthening speeds `l̇ = ∂l/∂q · q̇` (m/s) at `(q, v)`, in muscle order.
    pub fn speeds(&mut self, system: &Musculoskeletal, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<(), PathError> {
        for (d, x) in self.v_dual.iter_mut().zip(v) {
            *d = Dual64::new(0.0, *x);
        }
        self.seed(&system.model, q);
        for (m, muscle) in system.muscles.iter().enumerate() {
            let l = path_length(system, &muscle.name, &muscle.path, &self.dual.world_from_body, &self.q_dual, &mut self.entries_dual)?;
            out[m] = l.eps;
        }
        Ok(())
    }

    /// The forces a tension `tension` (N) in muscle `m` applies at `q`, as in Roller et al. §2.1: at
    /// every path point, the tension pulls toward each neighbouring point; where the path
    /// runs over a wrap surface, the surface's body receives the tension along the straight
    /// segments at the two tangent points (the resultant and moment of the contact pressure).
    /// `out` is cleared and refilled. For points that do not move relative to their body,
    /// the generalized force `Σ Jᵢᵀ fᵢ` equals `r · tension`.
    pub fn point_forces(
        &mut self,
        system: &Musculoskeletal,
        m: usize,
        q: &[f64],
        tension: f64,
        out: &mut Vec<PointForce>,
    ) -> Result<(), PathError> {
        forward_kinematics_position(&system.model, &mut self.data, q);
        out.clear();
        self.each_point_force(system, m, q, tension, |pf| out.push(pf))
    }

    /// Calls `f` with every point force of muscle `m`; the poses in `self.data` must be those
    /// at `q`.
    fn each_point_force(
        &mut self,
        system: &Musculoskeletal,
        m: usize,
        q: &[f64],
        tension: f64,
        f: impl FnMut(PointForce),
    ) -> Result<(), PathError> {
        let poses = std::mem::take(&mut self.data.world_from_body);
        let result = self.each_point_force_at(system, m, q, &poses, tension, f);
        self.data.world_from_body = poses;
        result.map(|_| ())
    }

    fn each_point_force_at(
        &mut self,
        system: &Musculoskeletal,
        m: usize,
        q: &[f64],
        poses: &[Pose<f64>],
        tension: f64,
        mut f: impl FnMut(PointForce),
    ) -> Result<f64, PathError> {
        let muscle = &system.muscles[m];
        let length = path_length(system, &muscle.name, &muscle.path, poses, q, &mut self.entries)?;
        let e = &self.entries;
        let on_surface = |a: &Entry<f64>, b: &Entry<f64>| matches!((a.wrap, b.wrap), (Some((x, 0)), Some((y, 1))) if x == y);
        for i in 0..e.len() {
            let mut force = Vector3::zeros();
            if i > 0 && !on_surface(&e[i - 1], &e[i]) {
                force += (e[i - 1].world - e[i].world).normalize() * tension;
            }
            if i + 1 < e.len() && !on_surface(&e[i], &e[i + 1]) {
                force += (e[i + 1].world - e[i].world).normalize() * tension;
            }
            let body = match (e[i].point, e[i].wrap) {
                (Some(k), _) => muscle.path.points[k].body,
                (None, Some((w, _))) => system.wrap_objects[muscle.path.wraps[w].wrap].body,
                (None, None) => None,
            };
            f(PointForce { body, point: e[i].world, force, path_point: e[i].point });
        }
        Ok(length)
    }

    /// Moment arms as the generalized force per newton of tension, `Σᵢ Jᵢᵀ fᵢ` over the
    /// [point forces](Self::point_forces), plus `fᵢ · ∂xᵢ/∂q` for moving points: the force a
    /// muscle actually applies to the skeleton, and what OpenSim's `computeMomentArm`
    /// (MomentArmSolver) reports. It equals
    /// `−∂l/∂q` for paths whose points are fixed on bodies and whose wrap solutions are
    /// length-stationary; OpenSim's cylinder construction is not exactly so (Rajagopal2016
    /// hip muscles differ by up to 2.3 mm). `out` is muscles × nv.
    pub fn tension_moment_arms(&mut self, system: &Musculoskeletal, q: &[f64], out: &mut DMatrix<f64>) -> Result<(), PathError> {
        self.lengths_and_tension_moment_arms(system, q, None, out)
    }

    /// [`Self::tension_moment_arms`], also writing the path lengths (m) into `lengths` from
    /// the same path solution.
    pub fn lengths_and_tension_moment_arms(
        &mut self,
        system: &Musculoskeletal,
        q: &[f64],
        mut lengths: Option<&mut [f64]>,
        out: &mut DMatrix<f64>,
    ) -> Result<(), PathError> {
        let model = &system.model;
        forward_kinematics_position(model, &mut self.data, q);
        for k in 0..model.nv {
            self.s_world[k] = self.data.world_from_body[model.dof_body[k]].act_motion(&self.data.s[k]);
        }
        out.fill(0.0);
        let s_world = std::mem::take(&mut self.s_world);
        let poses = std::mem::take(&mut self.data.world_from_body);
        for m in 0..system.muscles.len() {
            let points = &system.muscles[m].path.points;
            let result = self.each_point_force_at(system, m, q, &poses, 1.0, |pf| {
                if let Some(PointKind::Moving { components }) = pf.path_point.map(|k| &points[k].kind) {
                    let rotation = match pf.body {
                        Some(b) => poses[b].rotation,
                        None => nalgebra::Matrix3::identity(),
                    };
                    for (axis, c) in components.iter().enumerate() {
                        if let Some((qi, function)) = c {
                            if let Some(k) = model.v_index(&model.q_names[*qi]) {
                                out[(m, k)] += rotation.column(axis).dot(&pf.force) * function.eval(q[*qi]).1;
                            }
                        }
                    }
                }
                let w = Force { angular: pf.point.cross(&pf.force), linear: pf.force };
                let mut b = pf.body;
                while let Some(x) = b {
                    let j = &model.joints[x];
                    for k in j.idx_v..j.idx_v + j.nv {
                        out[(m, k)] += s_world[k].dot(&w);
                    }
                    b = model.bodies[x].parent;
                }
            });
            match result {
                Ok(l) => {
                    if let Some(out) = lengths.as_deref_mut() {
                        out[m] = l;
                    }
                }
                Err(e) => {
                    self.s_world = s_world;
                    self.data.world_from_body = poses;
                    return Err(e);
                }
            }
        }
        self.s_world = s_world;
        self.data.world_from_body = poses;
        Ok(())
    }

    /// The anatomy matrix of Multon et al. 1997 (appendix A, after Meek et al. 1990), as muscles × nv:
    /// `A[k, j] = Σᵢ ((xᵢ − z_j) × l̂ᵢ) · u_j` over the points `xᵢ` of muscle `k` distal to
    /// joint axis `j` (unit vector `u_j` through `z_j`), `l̂ᵢ` the unit lines of action toward
    /// the neighbouring points. Defined for rotational degrees of freedom; columns of
    /// translational or screw degrees of freedom are zero. On paths of fixed points and
    /// straight segments it equals `−∂l/∂q`.
    pub fn anatomy_matrix(&mut self, system: &Musculoskeletal, q: &[f64], out: &mut DMatrix<f64>) -> Result<(), PathError> {
        let model = &system.model;
        forward_kinematics_position(model, &mut self.data, q);
        for k in 0..model.nv {
            self.s_world[k] = self.data.world_from_body[model.dof_body[k]].act_motion(&self.data.s[k]);
        }
        out.fill(0.0);
        let axes = std::mem::take(&mut self.s_world);
        let poses = std::mem::take(&mut self.data.world_from_body);
        let mut result = Ok(0.0);
        for m in 0..system.muscles.len() {
            result = self.each_point_force_at(system, m, q, &poses, 1.0, |pf| {
                let mut b = pf.body;
                while let Some(x) = b {
                    let j = &model.joints[x];
                    for k in j.idx_v..j.idx_v + j.nv {
                        let (w, v) = (axes[k].angular, axes[k].linear);
                        let w2 = w.norm_squared();
                        if w2 < 1e-24 || v.dot(&w).abs() > 1e-12 * w2.sqrt() * v.norm().max(1.0) {
                            continue;
                        }
                        let u = w / w2.sqrt();
                        let z = w.cross(&v) / w2;
                        out[(m, k)] += (pf.point - z).cross(&pf.force).dot(&u) * w2.sqrt();
                    }
                    b = model.bodies[x].parent;
                }
            });
            if result.is_err() {
                break;
            }
        }
        self.s_world = axes;
        self.data.world_from_body = poses;
        result.map(|_| ())
    }

    /// Moment arms `r[m, k] = −∂lₘ/∂q_k` (m or dimensionless for translations) at `q`:
    /// `out` is muscles × nv.
    pub fn moment_arms(&mut self, system: &Musculoskeletal, q: &[f64], out: &mut DMatrix<f64>) -> Result<(), PathError> {
        out.fill(0.0);
        for k in 0..system.model.nv {
            if self.spanned[k].is_empty() {
                continue;
            }
            self.v_dual[k] = Dual64::new(0.0, 1.0);
            self.seed(&system.model, q);
            for &m in &self.spanned[k] {
                let muscle = &system.muscles[m];
                let l = path_length(system, &muscle.name, &muscle.path, &self.dual.world_from_body, &self.q_dual, &mut self.entries_dual)?;
                out[(m, k)] = -l.eps;
            }
            self.v_dual[k] = Dual64::from(0.0);
        }
        Ok(())
    }
}
