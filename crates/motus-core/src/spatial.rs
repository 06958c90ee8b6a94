//! Spatial algebra in Featherstone's conventions (Rigid Body Dynamics Algorithms, 2008, ch. 2).
//!
//! Six-dimensional vectors are stored `[angular; linear]`: a [`Motion`] is `[ω; v]` with `v`
//! the velocity of the point at the frame origin, a [`Force`] is `[n; f]` with `n` the moment
//! about the frame origin. A [`Pose`] `a_from_b` maps coordinates of frame `b` into frame `a`.

use crate::scalar::Real;
use nalgebra::{Matrix3, Vector3};

/// Skew-symmetric matrix `[x]×` such that `[x]× y = x × y`.
#[inline(always)]
pub fn skew<T: Real>(x: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -x.z, x.y, x.z, z, -x.x, -x.y, x.x, z)
}

/// Converts an `f64` vector into another scalar type.
#[inline(always)]
pub fn cast3<T: Real>(x: &Vector3<f64>) -> Vector3<T> {
    Vector3::new(T::c(x.x), T::c(x.y), T::c(x.z))
}

/// Converts an `f64` matrix into another scalar type.
#[inline(always)]
pub fn cast33<T: Real>(m: &Matrix3<f64>) -> Matrix3<T> {
    m.map(T::c)
}

/// A spatial motion vector (twist or spatial acceleration), `[ω; v]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T: Real> {
    /// Angular part ω (rad/s or rad/s²).
    pub angular: Vector3<T>,
    /// Linear part: velocity (or acceleration) of the point at the frame origin.
    pub linear: Vector3<T>,
}

/// A spatial force vector (wrench), `[n; f]`, moment taken about the frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T: Real> {
    /// Moment about the frame origin (N·m).
    pub angular: Vector3<T>,
    /// Force (N).
    pub linear: Vector3<T>,
}

impl<T: Real> Motion<T> {
    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self { angular: Vector3::zeros(), linear: Vector3::zeros() }
    }
    /// Builds a motion from its parts.
    #[inline(always)]
    pub fn new(angular: Vector3<T>, linear: Vector3<T>) -> Self {
        Self { angular, linear }
    }
    /// Motion cross product `self × m` (Featherstone's `crm(self) m`).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }
    /// Force cross product `self ×* f` (Featherstone's `crf(self) f`).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force {
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            linear: self.angular.cross(&f.linear),
        }
    }
    /// Scalar product with a force: power `f · m`.
    #[inline(always)]
    pub fn dot(&self, f: &Force<T>) -> T {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
    /// `self * s`.
    #[inline(always)]
    pub fn scale(&self, s: T) -> Motion<T> {
        Motion { angular: self.angular * s, linear: self.linear * s }
    }
    /// Adds `m * s` to `self`.
    #[inline(always)]
    pub fn add_scaled(&mut self, m: &Motion<T>, s: T) {
        self.angular += m.angular * s;
        self.linear += m.linear * s;
    }
}

impl<T: Real> Force<T> {
    /// The zero force.
    #[inline(always)]
    pub fn zero() -> Self {
        Self { angular: Vector3::zeros(), linear: Vector3::zeros() }
    }
    /// Builds a force from its parts.
    #[inline(always)]
    pub fn new(angular: Vector3<T>, linear: Vector3<T>) -> Self {
        Self { angular, linear }
    }
    /// `self * s`.
    #[inline(always)]
    pub fn scale(&self, s: T) -> Force<T> {
        Force { angular: self.angular * s, linear: self.linear * s }
    }
}

/// `+`, `-`, `+=` and `-=` for a six-dimensional vector type with `angular` and `linear` parts.
macro_rules! impl_vector_ops {
    ($t:ident) => {
        impl<T: Real> std::ops::Add for $t<T> {
            type Output = $t<T>;
            #[inline(always)]
            fn add(self, o: $t<T>) -> $t<T> {
                $t { angular: self.angular + o.angular, linear: self.linear + o.linear }
            }
        }
        impl<T: Real> std::ops::Sub for $t<T> {
            type Output = $t<T>;
            #[inline(always)]
            fn sub(self, o: $t<T>) -> $t<T> {
                $t { angular: self.angular - o.angular, linear: self.linear - o.linear }
            }
        }
        impl<T: Real> std::ops::AddAssign for $t<T> {
            #[inline(always)]
            fn add_assign(&mut self, o: $t<T>) {
                self.angular += o.angular;
                self.linear += o.linear;
            }
        }
        impl<T: Real> std::ops::SubAssign for $t<T> {
            #[inline(always)]
            fn sub_assign(&mut self, o: $t<T>) {
                self.angular -= o.angular;
                self.linear -= o.linear;
            }
        }
    };
}
impl_vector_ops!(Motion);
impl_vector_ops!(Force);

/// A rigid transform `a_from_b`: `x_a = rotation · x_b + translation`.
///
/// `rotation` has the axes of `b` as columns in `a`; `translation` is the origin of `b` in `a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<T: Real> {
    /// Rotation matrix (columns: axes of `b` expressed in `a`).
    pub rotation: Matrix3<T>,
    /// Origin of `b` expressed in `a` (m).
    pub translation: Vector3<T>,
}

impl<T: Real> Pose<T> {
    /// The identity transform.
    #[inline(always)]
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }
    /// Builds a pose from its parts.
    #[inline(always)]
    pub fn new(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Self { rotation, translation }
    }
    /// Converts an `f64` pose into this scalar type.
    #[inline(always)]
    pub fn cast_from(p: &Pose<f64>) -> Self {
        Self { rotation: cast33(&p.rotation), translation: cast3(&p.translation) }
    }
    /// `a_from_b * b_from_c = a_from_c`.
    #[inline(always)]
    pub fn compose(&self, b_from_c: &Pose<T>) -> Pose<T> {
        Pose {
            rotation: self.rotation * b_from_c.rotation,
            translation: self.rotation * b_from_c.translation + self.translation,
        }
    }
    /// The inverse transform `b_from_a`.
    #[inline(always)]
    pub fn inverse(&self) -> Pose<T> {
        let rt = self.rotation.transpose();
        Pose { rotation: rt, translation: -(rt * self.translation) }
    }
    /// Maps a point of `b` into `a`.
    #[inline(always)]
    pub fn transform_point(&self, x_b: &Vector3<T>) -> Vector3<T> {
        self.rotation * x_b + self.translation
    }
    /// Maps a motion from `b` coordinates to `a` coordinates.
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let w = self.rotation * m.angular;
        Motion { angular: w, linear: self.rotation * m.linear + self.translation.cross(&w) }
    }
    /// Maps a motion from `a` coordinates to `b` coordinates.
    #[inline(always)]
    pub fn inv_act_motion(&self, m: &Motion<T>) -> Motion<T> {
        let rt = self.rotation.transpose();
        Motion {
            angular: rt * m.angular,
            linear: rt * (m.linear - self.translation.cross(&m.angular)),
        }
    }
    /// Maps a force from `b` coordinates to `a` coordinates.
    #[inline(always)]
    pub fn act_force(&self, f: &Force<T>) -> Force<T> {
        let lin = self.rotation * f.linear;
        Force { angular: self.rotation * f.angular + self.translation.cross(&lin), linear: lin }
    }
    /// Maps a force from `a` coordinates to `b` coordinates.
    #[inline(always)]
    pub fn inv_act_force(&self, f: &Force<T>) -> Force<T> {
        let rt = self.rotation.transpose();
        Force {
            angular: rt * (f.angular - self.translation.cross(&f.linear)),
            linear: rt * f.linear,
        }
    }
}

/// A rigid-body spatial inertia about a frame origin: mass `m`, first moment `h = m c`
/// and rotational inertia `I_O` about the origin (not the centre of mass).
///
/// `I = [[I_O, [h]×], [[h]×ᵀ, m·1]]` (Featherstone eq. 2.63).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia<T: Real> {
    /// Mass (kg).
    pub mass: T,
    /// First mass moment `m c` (kg·m).
    pub first_moment: Vector3<T>,
    /// Rotational inertia about the frame origin (kg·m²).
    pub rotational: Matrix3<T>,
}

impl<T: Real> Inertia<T> {
    /// The zero inertia.
    pub fn zero() -> Self {
        Self { mass: T::zero(), first_moment: Vector3::zeros(), rotational: Matrix3::zeros() }
    }
    /// From mass, centre of mass and the inertia about the centre of mass (parallel-axis
    /// theorem: `I_O = I_c - m [c]×[c]×`).
    pub fn from_com(mass: T, com: Vector3<T>, inertia_com: Matrix3<T>) -> Self {
        let cx = skew(&com);
        Self { mass, first_moment: com * mass, rotational: inertia_com - cx * cx * mass }
    }
    /// The inertia of a body with `mass`, centre of mass `com` and centroidal inertia
    /// `inertia_com` (both in frame `b`), expressed in frame `a` (`a_from_b` = `pose`):
    /// `c' = R c + p`, `I_O = R I_c Rᵀ + m (|c'|² 1 − c' c'ᵀ)`.
    #[inline(always)]
    pub fn from_com_transformed(mass: f64, com: &Vector3<f64>, inertia_com: &Matrix3<f64>, pose: &Pose<T>) -> Self {
        let r = &pose.rotation;
        let c = r * cast3::<T>(com) + pose.translation;
        let ri = r * cast33::<T>(inertia_com);
        let mut rot = ri * r.transpose();
        let cc = c.dot(&c);
        for i in 0..3 {
            for j in 0..3 {
                let d = if i == j { cc } else { T::zero() };
                rot[(i, j)] += (d - c[i] * c[j]) * mass;
            }
        }
        Self { mass: T::c(mass), first_moment: c * T::c(mass), rotational: rot }
    }
    /// Converts an `f64` inertia into this scalar type.
    #[inline(always)]
    pub fn cast_from(i: &Inertia<f64>) -> Self {
        Self {
            mass: T::c(i.mass),
            first_moment: cast3(&i.first_moment),
            rotational: cast33(&i.rotational),
        }
    }
    /// `I · m`: the momentum of a body moving with twist `m`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force {
            angular: self.rotational * m.angular + self.first_moment.cross(&m.linear),
            linear: m.linear * self.mass - self.first_moment.cross(&m.angular),
        }
    }
    /// Expresses in frame `a` an inertia given in frame `b` (`a_from_b` = `pose`).
    #[inline(always)]
    pub fn transformed(&self, pose: &Pose<T>) -> Inertia<T> {
        let r = &pose.rotation;
        let p = &pose.translation;
        let rh = r * self.first_moment;
        let px = skew(p);
        let rhx = skew(&rh);
        let rot = r * self.rotational * r.transpose() - rhx * px - px * rhx - px * px * self.mass;
        Inertia { mass: self.mass, first_moment: rh + p * self.mass, rotational: rot }
    }
}

impl<T: Real> std::ops::AddAssign for Inertia<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Inertia<T>) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// A symmetric 6×6 articulated-body inertia in 3×3 blocks `[[A, B], [Bᵀ, C]]`
/// (angular-angular, angular-linear, linear-linear).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia<T: Real> {
    /// Angular-angular block (symmetric).
    pub a: Matrix3<T>,
    /// Angular-linear block.
    pub b: Matrix3<T>,
    /// Linear-linear block (symmetric).
    pub c: Matrix3<T>,
}

impl<T: Real> ArticulatedInertia<T> {
    /// The zero matrix.
    pub fn zero() -> Self {
        Self { a: Matrix3::zeros(), b: Matrix3::zeros(), c: Matrix3::zeros() }
    }
    /// The 6×6 matrix of a rigid-body inertia.
    #[inline(always)]
    pub fn from_inertia(i: &Inertia<T>) -> Self {
        Self {
            a: i.rotational,
            b: skew(&i.first_moment),
            c: Matrix3::from_diagonal_element(i.mass),
        }
    }
    /// `Iᴬ · m`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<T>) -> Force<T> {
        Force {
            angular: self.a * m.angular + self.b * m.linear,
            linear: self.b.tr_mul(&m.angular) + self.c * m.linear,
        }
    }
    /// Subtracts the outer product `u wᵀ` (both force-like 6-vectors); summed over the
    /// columns of `U` and `U D⁻¹` it removes the symmetric term `U D⁻¹ Uᵀ`.
    #[inline(always)]
    pub fn sub_outer(&mut self, u: &Force<T>, w: &Force<T>) {
        self.a -= u.angular * w.angular.transpose();
        self.b -= u.angular * w.linear.transpose();
        self.c -= u.linear * w.linear.transpose();
    }
    /// Expresses in the parent frame `a` an articulated inertia given in child frame `b`:
    /// `X*ᵀ Iᴬ X` with `X = b_from_a` as a motion transform.
    #[inline(always)]
    pub fn transformed(&self, a_from_b: &Pose<T>) -> ArticulatedInertia<T> {
        let r = &a_from_b.rotation;
        let a = r * self.a * r.transpose();
        let b = r * self.b * r.transpose();
        let c = r * self.c * r.transpose();
        let px = skew(&a_from_b.translation);
        let pc = px * c;
        let bp = b * px;
        ArticulatedInertia {
            a: a + px * b.transpose() - bp - pc * px,
            b: b + pc,
            c,
        }
    }
}

impl<T: Real> std::ops::AddAssign for ArticulatedInertia<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: ArticulatedInertia<T>) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
#[inline(always)]
pub fn axis_angle<T: Real>(axis: &Vector3<f64>, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sin_cos();
    let t = T::one() - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * (x * x) + c,
        t * (x * y) - s * z,
        t * (x * z) + s * y,
        t * (x * y) + s * z,
        t * (y * y) + c,
        t * (y * z) - s * x,
        t * (x * z) - s * y,
        t * (y * z) + s * x,
        t * (z * z) + c,
    )
}

/// Rotation matrix of a unit quaternion `(w, x, y, z)`.
#[inline(always)]
pub fn quat_to_matrix<T: Real>(w: T, x: T, y: T, z: T) -> Matrix3<T> {
    let two = T::c(2.0);
    let one = T::one();
    Matrix3::new(
        one - two * (y * y + z * z),
        two * (x * y - w * z),
        two * (x * z + w * y),
        two * (x * y + w * z),
        one - two * (x * x + z * z),
        two * (y * z - w * x),
        two * (x * z - w * y),
        two * (y * z + w * x),
        one - two * (x * x + y * y),
    )
}

/// Body-fixed X-Y-Z Euler angles (OpenSim's orientation convention): `R = Rx(a) Ry(b) Rz(c)`.
pub fn rotation_xyz_body(angles: &[f64; 3]) -> Matrix3<f64> {
    axis_angle(&Vector3::x(), angles[0])
        * axis_angle(&Vector3::y(), angles[1])
        * axis_angle(&Vector3::z(), angles[2])
}

/// Inverse of [`rotation_xyz_body`]: angles `[a, b, c]` with `b ∈ [-π/2, π/2]`.
pub fn xyz_body_from_rotation(r: &Matrix3<f64>) -> [f64; 3] {
    let b = r[(0, 2)].clamp(-1.0, 1.0).asin();
    if r[(0, 2)].abs() < 1.0 - 1e-12 {
        let a = (-r[(1, 2)]).atan2(r[(2, 2)]);
        let c = (-r[(0, 1)]).atan2(r[(0, 0)]);
        [a, b, c]
    } else {
        let a = r[(2, 1)].atan2(r[(1, 1)]);
        [a, b, 0.0]
    }
}
