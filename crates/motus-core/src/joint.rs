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
    /// Functions of coordinates about and along axes (also used for universal and planar
    /// joints).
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
            JointModel::Custom(c) => c.motion(q, qd, s),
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
