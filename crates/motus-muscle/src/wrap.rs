//! Wrap surfaces a muscle path may pass over (OpenSim's `WrapObject`s) and their use by a path
//! (`PathWrap`).

use motus_core::{BodyId, Pose};

/// The geometry of a wrap surface, in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WrapShape {
    /// Cylinder along the frame's z axis, centred on the origin.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m); tangent points beyond ±length/2 on both ends mean no wrap.
        length: f64,
    },
    /// Sphere centred on the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Ellipsoid centred on the origin with semi-axes along x, y, z.
    Ellipsoid {
        /// Semi-axes (m).
        radii: [f64; 3],
    },
    /// Torus about the frame's z axis.
    Torus {
        /// Radius of the tube (m).
        inner_radius: f64,
        /// Distance from the axis to the tube centre (m).
        outer_radius: f64,
    },
}

impl WrapShape {
    /// The OpenSim element name of the shape.
    pub fn type_name(&self) -> &'static str {
        match self {
            WrapShape::Cylinder { .. } => "WrapCylinder",
            WrapShape::Sphere { .. } => "WrapSphere",
            WrapShape::Ellipsoid { .. } => "WrapEllipsoid",
            WrapShape::Torus { .. } => "WrapTorus",
        }
    }
}

/// The side of a wrap surface a path may touch: all of it, or the half where one axis
/// coordinate has a given sign (OpenSim's `quadrant`, e.g. `-y`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quadrant {
    /// Either side.
    All,
    /// Only where coordinate `axis` (0 = x, 1 = y, 2 = z) has the sign `sign` (±1).
    Half {
        /// 0, 1 or 2.
        axis: usize,
        /// +1 or −1.
        sign: i8,
    },
}

/// A wrap surface fixed on a body.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObject {
    /// Name, unique in the model.
    pub name: String,
    /// The body carrying it (ground when `None`).
    pub body: Option<BodyId>,
    /// `body_from_wrap`: the surface frame in the body frame.
    pub pose: Pose<f64>,
    /// Geometry.
    pub shape: WrapShape,
    /// Allowed side.
    pub quadrant: Quadrant,
    /// Inactive surfaces are skipped.
    pub active: bool,
}

/// How an ellipsoid wrap is solved (OpenSim's `method`; other shapes ignore it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapMethod {
    /// Tangent plane containing the surface normal at the midpoint, refined (default).
    Hybrid,
    /// Plane through the ellipsoid's principal axis closest to the path.
    Axial,
    /// Plane through the path midpoint.
    Midpoint,
}

/// One use of a wrap surface by a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrap {
    /// Index into the model's wrap objects.
    pub wrap: usize,
    /// Solution method.
    pub method: WrapMethod,
    /// First and last path points (0-based, inclusive) whose segments may wrap; `None` for
    /// the ends of the path.
    pub range: [Option<usize>; 2],
}

/// The outcome of wrapping one path segment over one surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapCode {
    /// The segment misses the surface (or only its forbidden side).
    NoWrap,
    /// An end point lies inside the surface; the segment is left straight.
    InsideRadius,
    /// The segment wraps; other segments may wrap with a smaller length change.
    Wrapped,
    /// The straight segment would cut through the surface: this segment must wrap.
    Mandatory,
}

/// Tangent points `r1`, `r2` (in the surface frame) and the length of the path on the
/// surface between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapSolution<T: motus_core::Real> {
    /// Where the path leaves the straight segment from the first point.
    pub r1: nalgebra::Vector3<T>,
    /// Where the path rejoins the straight segment to the second point.
    pub r2: nalgebra::Vector3<T>,
    /// Length on the surface (m).
    pub length: T,
}
