//! Joint models: configuration size `nq`, velocity size `nv`, the joint transform
//! `X_J(q)`, the motion subspace `S(q)` and the bias acceleration `c_J = Ṡ q̇`
//! (Featherstone 2008, §4.4), all expressed in the joint's child frame.
//!
//! Quaternions are stored `(w, x, y, z)` and velocities of spherical and free joints are
//! angular velocities in the child frame, so `S` is constant for them.

use crate::function::Function;
use crate::scalar::Real;
use crate::spatial::{axis_angle, cast3, quat_to_matrix, Motion, Pose};
use nalgebra::{Matrix3, Vector3};

/// One axis of a custom joint: a rotation about, or translation along, `axis`, by the amount
/// `function(q[coordinate])`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformAxis {
    /// Unit axis; rotation axes are body-fixed in sequence, translation axes are in the parent
    /// joint frame.
    pub axis: Vector3<f64>,
    /// Index of the driving coordinate within the joint's coordinates, or `None` for a
    /// constant function.
    pub coordinate: Option<usize>,
    /// The function of the coordinate giving the angle (rad) or displacement (m).
    pub function: Function,
}

/// A joint like OpenSim's `CustomJoint`: up to three rotations then up to three translations,
/// each driven by a function of one of the joint's coordinates.
///
/// With `R = R₁ R₂ R₃` and `p = Σ tᵢ gᵢ`, the child-frame angular velocity is
/// `ω = Σ bₖ ḟₖ` with `bₖ = (Rₖ₊₁…R₃)ᵀ aₖ`, and the linear velocity is `Rᵀ ṗ`; the bias uses
/// `ḃₖ = bₖ × Σ_{j>k} bⱼ ḟⱼ` and `d(Rᵀ)/dt = −[ω]× Rᵀ`.
#[derive(Debug, Clone, PartialEq)]
pub struct CustomJoint {
    /// Rotations, applied in order as body-fixed rotations (at most three).
    pub rotations: Vec<TransformAxis>,
    /// Translations along parent-frame axes (at most three).
    pub translations: Vec<TransformAxis>,
}

/// What one axis of an [`AxisChain`] does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisMotion {
    /// Rotation about the axis by the coordinate (rad).
    Rotation,
    /// Translation along the axis by the coordinate (m).
    Translation,
}

/// One single-axis motion of an [`AxisChain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChainAxis {
    /// Unit axis, in the frame reached after the chain's earlier axes.
    pub axis: Vector3<f64>,
    /// Rotation or translation.
    pub motion: AxisMotion,
    /// Index of its coordinate within the joint's coordinates (each used once).
    pub coordinate: usize,
    /// `Some((i, ±1))` when the axis is exactly `±eᵢ`, so its rotation touches two columns.
    pub principal: Option<(usize, f64)>,
}

impl ChainAxis {
    /// An axis (unit) of the given motion driven by `coordinate`.
    pub fn new(axis: Vector3<f64>, motion: AxisMotion, coordinate: usize) -> Self {
        let principal = (0..3).find(|&i| axis[i].abs() == 1.0).map(|i| (i, axis[i]));
        Self { axis, motion, coordinate, principal }
    }
}

/// Several single-axis joints in sequence on one body, as MuJoCo's multi-hinge bodies or
/// Pinocchio's composite joints: `X_J(q) = T₁(q_{c₁}) T₂(q_{c₂}) … Tₙ(q_{cₙ})`, each `Tₖ` a
/// rotation about or translation along `aₖ` in the frame its predecessors reach, with no
/// massless bodies between the axes.
///
/// In the child frame the columns are `sₖ = ᶜX_k eₖ` (the axis carried through the later
/// motions), `v_J = Σ sₖ q̇_{cₖ}`, and since `sₖ` is fixed in frame `k`, which moves relative to
/// the child by `−Σ_{j>k} sⱼ q̇ⱼ`, the bias is `c_J = Σₖ (sₖ q̇ₖ) × Σ_{j>k} sⱼ q̇ⱼ` (Featherstone
/// 2008, §4.4, for a chain of constant-subspace joints collapsed onto the last body).
#[derive(Debug, Clone, PartialEq)]
pub struct AxisChain {
    /// The axes in the order they are applied; translations, if any, come first (as in a
    /// custom joint, which [`to_custom`](Self::to_custom) writes).
    pub axes: Vec<ChainAxis>,
}

/// Whether [`AxisChain::pose_motion`] also forms `v_J` and `c_J`, or only the pose and columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Velocity {
    /// Pose, columns, joint velocity and bias.
    With,
    /// Pose and columns (the velocity and bias returned are zero).
    Without,
}

/// The compiled joint model.
#[derive(Debug, Clone, PartialEq)]
pub enum JointModel {
    /// One rotation about a fixed unit axis.
    Revolute {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// One translation along a fixed unit axis.
    Prismatic {
        /// Unit axis in the joint frame.
        axis: Vector3<f64>,
    },
    /// Three rotations, unit quaternion `(w, x, y, z)`, `nq = 4`, `nv = 3`.
    Spherical,
    /// Six-DOF floating base: quaternion then translation, `nq = 7`; `v = [ω; v_O]` in the
    /// child frame, `nv = 6`.
    Free,
    /// No motion.
    Weld,
    /// Single-axis motions in sequence (universal and planar joints, custom joints whose
    /// functions are all the identity, multi-axis joints of the built-in models).
    Axes(AxisChain),
    /// Functions of coordinates about and along axes.
    Custom(CustomJoint),
}

impl JointModel {
    /// Number of configuration entries.
    pub fn nq(&self) -> usize {
        match self {
            JointModel::Revolute { .. } | JointModel::Prismatic { .. } => 1,
            JointModel::Spherical => 4,
            JointModel::Free => 7,
            JointModel::Weld => 0,
            JointModel::Axes(c) => c.axes.len(),
            JointModel::Custom(c) => c.ncoords(),
        }
    }
    /// Number of velocity entries.
    pub fn nv(&self) -> usize {
        match self {
            JointModel::Spherical => 3,
            JointModel::Free => 6,
            other => other.nq(),
        }
    }
    /// True when `q` holds a quaternion.
    pub fn has_quaternion(&self) -> bool {
        matches!(self, JointModel::Spherical | JointModel::Free)
    }

    /// Joint transform `parent_joint_frame_from_child_frame` at configuration `q` (len nq).
    #[inline(always)]
    pub fn pose<T: Real>(&self, q: &[T]) -> Pose<T> {
        match self {
            JointModel::Revolute { axis } => Pose::new(axis_angle(axis, q[0]), Vector3::zeros()),
            JointModel::Prismatic { axis } => Pose::new(Matrix3::identity(), cast3::<T>(axis) * q[0]),
            JointModel::Spherical => Pose::new(quat_to_matrix(q[0], q[1], q[2], q[3]), Vector3::zeros()),
            JointModel::Free => Pose::new(
                quat_to_matrix(q[0], q[1], q[2], q[3]),
                Vector3::new(q[4], q[5], q[6]),
            ),
            JointModel::Weld => Pose::identity(),
            JointModel::Axes(c) => c.pose(q),
            JointModel::Custom(c) => c.pose(q),
        }
    }

    /// Motion subspace columns (written to `s`, len nv), joint velocity `v_J = S q̇` and bias
    /// `c_J = Ṡ q̇`, all in the child frame.
    #[inline(always)]
    pub fn motion<T: Real>(&self, q: &[T], qd: &[T], s: &mut [Motion<T>]) -> (Motion<T>, Motion<T>) {
        let z = Vector3::zeros();
        match self {
            JointModel::Revolute { axis } => {
                s[0] = Motion::new(cast3(axis), z);
                (s[0].scale(qd[0]), Motion::zero())
            }
            JointModel::Prismatic { axis } => {
                s[0] = Motion::new(z, cast3(axis));
                (s[0].scale(qd[0]), Motion::zero())
            }
            JointModel::Spherical => {
                for (k, col) in s.iter_mut().enumerate().take(3) {
                    *col = Motion::new(unit(k), z);
                }
                (Motion::new(Vector3::new(qd[0], qd[1], qd[2]), z), Motion::zero())
            }
            JointModel::Free => {
                for (k, col) in s.iter_mut().enumerate().take(3) {
                    *col = Motion::new(unit(k), z);
                }
                for (k, col) in s.iter_mut().enumerate().skip(3).take(3) {
                    *col = Motion::new(z, unit(k - 3));
                }
                (
                    Motion::new(Vector3::new(qd[0], qd[1], qd[2]), Vector3::new(qd[3], qd[4], qd[5])),
                    Motion::zero(),
                )
            }
            JointModel::Weld => (Motion::zero(), Motion::zero()),
            JointModel::Axes(c) => {
                let (_, v, bias) = c.pose_motion(q, qd, s, Velocity::With);
                (v, bias)
            }
            JointModel::Custom(c) => c.motion(q, qd, s),
        }
    }

    /// [`pose`](Self::pose) and [`motion`](Self::motion) together (one pass for an
    /// [`AxisChain`], which skips `v_J` and `c_J` `Without` velocity).
    #[inline(always)]
    pub(crate) fn pose_motion<T: Real>(&self, q: &[T], qd: &[T], s: &mut [Motion<T>], velocity: Velocity) -> (Pose<T>, Motion<T>, Motion<T>) {
        match self {
            JointModel::Axes(c) => c.pose_motion(q, qd, s, velocity),
            other => {
                let (v, bias) = other.motion(q, qd, s);
                (other.pose(q), v, bias)
            }
        }
    }

    /// `q_out = q ⊕ v·dt`: angles add, quaternions turn by `exp(ω dt / 2)` in the child frame,
    /// a free joint's origin moves by `R v_O dt`.
    pub fn integrate<T: Real>(&self, q: &[T], v: &[T], dt: T, q_out: &mut [T]) {
        match self {
            JointModel::Spherical => quat_integrate(&q[0..4], &v[0..3], dt, &mut q_out[0..4]),
            JointModel::Free => {
                let r = quat_to_matrix(q[0], q[1], q[2], q[3]);
                let dp = r * Vector3::new(v[3], v[4], v[5]) * dt;
                quat_integrate(&q[0..4], &v[0..3], dt, &mut q_out[0..4]);
                for k in 0..3 {
                    q_out[4 + k] = q[4 + k] + dp[k];
                }
            }
            _ => {
                for k in 0..q.len() {
                    q_out[k] = q[k] + v[k] * dt;
                }
            }
        }
    }

    /// Configuration time derivative `q̇(q, v)` (quaternion rate `½ q ⊗ (0, ω)`).
    pub fn qdot<T: Real>(&self, q: &[T], v: &[T], qd_out: &mut [T]) {
        match self {
            JointModel::Spherical => quat_rate(&q[0..4], &v[0..3], &mut qd_out[0..4]),
            JointModel::Free => {
                quat_rate(&q[0..4], &v[0..3], &mut qd_out[0..4]);
                let r = quat_to_matrix(q[0], q[1], q[2], q[3]);
                let dp = r * Vector3::new(v[3], v[4], v[5]);
                qd_out[4..7].copy_from_slice(dp.as_slice());
            }
            _ => qd_out.copy_from_slice(v),
        }
    }

    /// Rescales any quaternion in `q` to unit norm.
    pub fn normalize<T: Real>(&self, q: &mut [T]) {
        if self.has_quaternion() {
            let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
            for x in q.iter_mut().take(4) {
                *x /= n;
            }
        }
    }
}

#[inline(always)]
fn unit<T: Real>(k: usize) -> Vector3<T> {
    let mut e = Vector3::zeros();
    e[k] = T::one();
    e
}

fn quat_rate<T: Real>(q: &[T], w: &[T], out: &mut [T]) {
    let h = T::c(0.5);
    out[0] = -(q[1] * w[0] + q[2] * w[1] + q[3] * w[2]) * h;
    out[1] = (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]) * h;
    out[2] = (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]) * h;
    out[3] = (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]) * h;
}

fn quat_integrate<T: Real>(q: &[T], w: &[T], dt: T, out: &mut [T]) {
    let (wx, wy, wz) = (w[0] * dt, w[1] * dt, w[2] * dt);
    let angle2 = wx * wx + wy * wy + wz * wz;
    let (c, s_over) = if angle2.value() < 1e-16 {
        (T::one() - angle2 / 8.0, T::c(0.5) - angle2 / 48.0)
    } else {
        let angle = angle2.sqrt();
        ((angle * 0.5).cos(), (angle * 0.5).sin() / angle)
    };
    let d = [c, wx * s_over, wy * s_over, wz * s_over];
    let r = [
        q[0] * d[0] - q[1] * d[1] - q[2] * d[2] - q[3] * d[3],
        q[0] * d[1] + q[1] * d[0] + q[2] * d[3] - q[3] * d[2],
        q[0] * d[2] - q[1] * d[3] + q[2] * d[0] + q[3] * d[1],
        q[0] * d[3] + q[1] * d[2] - q[2] * d[1] + q[3] * d[0],
    ];
    let n = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt();
    for k in 0..4 {
        out[k] = r[k] / n;
    }
}

impl AxisChain {
    /// An axis chain; `None` when it has no axes, more than six, or a translation after a
    /// rotation.
    pub fn new(axes: Vec<ChainAxis>) -> Option<Self> {
        let first_rotation = axes.iter().position(|a| a.motion == AxisMotion::Rotation).unwrap_or(axes.len());
        let ordered = axes[first_rotation..].iter().all(|a| a.motion == AxisMotion::Rotation);
        (ordered && (1..=6).contains(&axes.len())).then_some(Self { axes })
    }

    /// `ᶜX_{k−1} = ᶜX_k Tₖ⁻¹`, starting from `ᶜX_n = 1` (`first`). A rotation about `±eᵢ` mixes
    /// two columns only: with `(j, k)` following `i` cyclically, `(M Rᵀ)ⱼ = c Mⱼ − s Mₖ` and
    /// `(M Rᵀ)ₖ = s Mⱼ + c Mₖ`.
    #[inline(always)]
    fn step_back<T: Real>(child_from_k: &mut Pose<T>, first: bool, a: &ChainAxis, qk: T) {
        match (a.motion, a.principal) {
            (AxisMotion::Rotation, Some((i, sign))) => {
                let (s, c) = qk.sin_cos();
                let s = if sign < 0.0 { -s } else { s };
                let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                let m = &mut child_from_k.rotation;
                if first {
                    m[(j, j)] = c;
                    m[(k, j)] = -s;
                    m[(j, k)] = s;
                    m[(k, k)] = c;
                } else {
                    for r in 0..3 {
                        let (mj, mk) = (m[(r, j)], m[(r, k)]);
                        m[(r, j)] = c * mj - s * mk;
                        m[(r, k)] = s * mj + c * mk;
                    }
                }
            }
            (AxisMotion::Rotation, None) if first => child_from_k.rotation = axis_angle(&a.axis, qk).transpose(),
            (AxisMotion::Rotation, None) => child_from_k.rotation *= axis_angle(&a.axis, qk).transpose(),
            (AxisMotion::Translation, _) => {
                let d = child_from_k.rotation * (cast3::<T>(&a.axis) * qk);
                child_from_k.translation -= d;
            }
        }
    }

    /// The column of axis `a` in the child frame, given `ᶜX_k` (`first`: `ᶜX_n = 1`).
    #[inline(always)]
    fn column<T: Real>(child_from_k: &Pose<T>, first: bool, a: &ChainAxis) -> Motion<T> {
        let axis = match (first, a.principal) {
            (true, _) => cast3::<T>(&a.axis),
            (false, Some((i, sign))) => {
                let col = child_from_k.rotation.column(i).into_owned();
                if sign < 0.0 {
                    -col
                } else {
                    col
                }
            }
            (false, None) => child_from_k.rotation * cast3::<T>(&a.axis),
        };
        // Rotations come last in the chain, so they are passed first going back and the
        // child's origin stays on their axes.
        match a.motion {
            AxisMotion::Rotation => Motion::new(axis, Vector3::zeros()),
            AxisMotion::Translation => Motion::new(Vector3::zeros(), axis),
        }
    }

    /// The joint transform `parent_from_child`.
    fn pose<T: Real>(&self, q: &[T]) -> Pose<T> {
        let mut child_from_k = Pose::identity();
        for (k, a) in self.axes.iter().enumerate().rev() {
            Self::step_back(&mut child_from_k, k + 1 == self.axes.len(), a, q[a.coordinate]);
        }
        self.parent_from_child(&child_from_k)
    }

    /// `parent_from_child` from `ᶜX₀`; a chain of rotations only leaves the origin in place.
    #[inline(always)]
    fn parent_from_child<T: Real>(&self, child_from_0: &Pose<T>) -> Pose<T> {
        if self.axes[0].motion == AxisMotion::Rotation {
            Pose::new(child_from_0.rotation.transpose(), Vector3::zeros())
        } else {
            child_from_0.inverse()
        }
    }

    /// The joint transform with the columns (written to `s` by coordinate) and, `With`
    /// velocity, `v_J` and `c_J`, in one backward pass over the axes.
    #[inline(always)]
    pub(crate) fn pose_motion<T: Real>(&self, q: &[T], qd: &[T], s: &mut [Motion<T>], velocity: Velocity) -> (Pose<T>, Motion<T>, Motion<T>) {
        let mut child_from_k = Pose::identity();
        let mut after = Motion::zero();
        let mut bias = Motion::zero();
        let n = self.axes.len();
        for (k, a) in self.axes.iter().enumerate().rev() {
            let first = k + 1 == n;
            let col = Self::column(&child_from_k, first, a);
            s[a.coordinate] = col;
            if velocity == Velocity::With {
                let vk = col.scale(qd[a.coordinate]);
                if !first {
                    bias += vk.cross_motion(&after);
                }
                after += vk;
            }
            Self::step_back(&mut child_from_k, first, a, q[a.coordinate]);
        }
        (self.parent_from_child(&child_from_k), after, bias)
    }

    /// The chain of a custom joint whose axes are all driven by the identity of distinct
    /// coordinates (axes held at a constant zero are dropped): translations first, in the parent
    /// frame, then the body-fixed rotations. `None` when any function is not the identity.
    pub fn of_custom(c: &CustomJoint, ncoords: usize) -> Option<AxisChain> {
        let mut used = vec![false; ncoords];
        let mut axes = vec![];
        for (a, motion) in c.translations.iter().map(|a| (a, AxisMotion::Translation)).chain(c.rotations.iter().map(|a| (a, AxisMotion::Rotation))) {
            match (a.coordinate, &a.function) {
                (None, crate::function::Function::Constant(v)) if *v == 0.0 => {}
                (Some(k), f) if *f == crate::function::Function::identity() && !used[k] => {
                    used[k] = true;
                    axes.push(ChainAxis::new(a.axis, motion, k));
                }
                _ => return None,
            }
        }
        if used.iter().all(|&u| u) {
            AxisChain::new(axes)
        } else {
            None
        }
    }

    /// The same motion as a custom joint with identity functions.
    pub fn to_custom(&self) -> CustomJoint {
        let axes = |motion: AxisMotion| {
            self.axes
                .iter()
                .filter(|a| a.motion == motion)
                .map(|a| TransformAxis { axis: a.axis, coordinate: Some(a.coordinate), function: crate::function::Function::identity() })
                .collect()
        };
        CustomJoint { rotations: axes(AxisMotion::Rotation), translations: axes(AxisMotion::Translation) }
    }
}

impl CustomJoint {
    /// Number of coordinates (one more than the largest coordinate index used).
    pub fn ncoords(&self) -> usize {
        self.rotations
            .iter()
            .chain(self.translations.iter())
            .filter_map(|a| a.coordinate)
            .max()
            .map_or(0, |m| m + 1)
    }

    fn eval_axis<T: Real>(a: &TransformAxis, q: &[T]) -> (T, T, T) {
        match a.coordinate {
            Some(c) => a.function.eval(q[c]),
            None => a.function.eval(T::zero()),
        }
    }

    fn pose<T: Real>(&self, q: &[T]) -> Pose<T> {
        let mut r = Matrix3::identity();
        for a in &self.rotations {
            let (f, _, _) = Self::eval_axis(a, q);
            r *= axis_angle(&a.axis, f);
        }
        let mut p = Vector3::zeros();
        for t in &self.translations {
            let (g, _, _) = Self::eval_axis(t, q);
            p += cast3::<T>(&t.axis) * g;
        }
        Pose::new(r, p)
    }

    fn motion<T: Real>(&self, q: &[T], qd: &[T], s: &mut [Motion<T>]) -> (Motion<T>, Motion<T>) {
        for col in s.iter_mut() {
            *col = Motion::zero();
        }
        let nrot = self.rotations.len();
        let mut b = [Vector3::<T>::zeros(); 3];
        let mut fd = [T::zero(); 3];
        let mut fdd = [T::zero(); 3];
        let mut fp = [T::zero(); 3];
        let mut rk = [Matrix3::<T>::identity(); 3];
        for (k, a) in self.rotations.iter().enumerate() {
            let (f, d1, d2) = Self::eval_axis(a, q);
            rk[k] = axis_angle(&a.axis, f);
            let qdc = a.coordinate.map_or(T::zero(), |c| qd[c]);
            fp[k] = d1;
            fd[k] = d1 * qdc;
            fdd[k] = d2 * qdc * qdc;
        }
        let mut tail = Matrix3::<T>::identity();
        for k in (0..nrot).rev() {
            b[k] = tail.tr_mul(&cast3(&self.rotations[k].axis));
            tail = rk[k] * tail;
        }
        let rotation = tail;
        let mut omega = Vector3::zeros();
        let mut omega_dot = Vector3::zeros();
        let mut after = Vector3::zeros();
        for k in (0..nrot).rev() {
            omega += b[k] * fd[k];
            omega_dot += b[k] * fdd[k] + b[k].cross(&after) * fd[k];
            after += b[k] * fd[k];
            if let Some(c) = self.rotations[k].coordinate {
                s[c].angular += b[k] * fp[k];
            }
        }
        let mut pd = Vector3::zeros();
        let mut pdd = Vector3::zeros();
        for t in &self.translations {
            let (_, d1, d2) = Self::eval_axis(t, q);
            let axis = cast3::<T>(&t.axis);
            if let Some(c) = t.coordinate {
                pd += axis * (d1 * qd[c]);
                pdd += axis * (d2 * qd[c] * qd[c]);
                s[c].linear += rotation.tr_mul(&(axis * d1));
            }
        }
        let lin = rotation.tr_mul(&pd);
        let lin_dot = -omega.cross(&lin) + rotation.tr_mul(&pdd);
        (Motion::new(omega, lin), Motion::new(omega_dot, lin_dot))
    }
}
