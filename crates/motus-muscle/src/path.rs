//! Muscle paths: ordered points fixed on bodies, points that count only within a coordinate
//! range (OpenSim's `ConditionalPathPoint`), points that move with coordinates
//! (`MovingPathPoint`), and the wrap surfaces the path may pass over.

use crate::wrap::PathWrap;
use motus_core::{BodyId, Function, Real};
use nalgebra::Vector3;

/// How a path point's location and presence depend on the coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum PointKind {
    /// Always present, fixed on its body.
    Fixed,
    /// Present while `q[coordinate]` lies within `range` (inclusive).
    Conditional {
        /// Index in `q` of the coordinate.
        coordinate: usize,
        /// `[min, max]` (rad or m).
        range: [f64; 2],
    },
    /// Location components `x`, `y`, `z` given by functions of coordinates (`None` keeps the
    /// fixed component of [`PathPoint::location`]).
    Moving {
        /// `(q index, function)` per component.
        components: Box<[Option<(usize, Function)>; 3]>,
    },
}

/// One point of a path, in the frame of `body` (ground when `None`).
#[derive(Debug, Clone, PartialEq)]
pub struct PathPoint {
    /// Name, for reports.
    pub name: String,
    /// The body carrying the point.
    pub body: Option<BodyId>,
    /// Location in the body frame (m); for moving points, the components without a function.
    pub location: Vector3<f64>,
    /// Fixed, conditional or moving.
    pub kind: PointKind,
}

impl PathPoint {
    /// Whether the point is part of the path at `q`.
    pub fn is_active<T: Real>(&self, q: &[T]) -> bool {
        match &self.kind {
            PointKind::Conditional { coordinate, range } => {
                let x = q[*coordinate].value();
                x >= range[0] && x <= range[1]
            }
            _ => true,
        }
    }

    /// Location in the body frame at `q` (m).
    pub fn local_location<T: Real>(&self, q: &[T]) -> Vector3<T> {
        let mut p = Vector3::new(T::c(self.location.x), T::c(self.location.y), T::c(self.location.z));
        if let PointKind::Moving { components } = &self.kind {
            for (k, c) in components.iter().enumerate() {
                if let Some((coordinate, f)) = c {
                    p[k] = f.eval(q[*coordinate]).0;
                }
            }
        }
        p
    }

    /// The coordinates (q indices) that move the point relative to its body or switch it.
    pub fn coordinates(&self) -> Vec<usize> {
        match &self.kind {
            PointKind::Fixed => vec![],
            PointKind::Conditional { coordinate, .. } => vec![*coordinate],
            PointKind::Moving { components } => components.iter().flatten().map(|(c, _)| *c).collect(),
        }
    }
}

/// A muscle or ligament path: points from origin to insertion and the wrap surfaces it uses,
/// in the order they are applied.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GeometryPath {
    /// Points from origin to insertion.
    pub points: Vec<PathPoint>,
    /// Wrap surfaces, applied in order.
    pub wraps: Vec<PathWrap>,
}
