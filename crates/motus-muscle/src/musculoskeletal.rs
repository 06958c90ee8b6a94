//! A multibody model with its muscles, wrap surfaces, coordinate couplers and coordinate
//! actuators: what an OpenSim `.osim` file describes.

use crate::muscle::Muscle;
use crate::wrap::WrapObject;
use motus_core::{Function, Model};

/// `q[dependent] = scale · f(q[independent])` (OpenSim's `CoordinateCouplerConstraint`).
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateCoupler {
    /// Name of the constraint.
    pub name: String,
    /// Index in `q` of the driven coordinate.
    pub dependent: usize,
    /// Index in `q` of the driving coordinate.
    pub independent: usize,
    /// The coupling function.
    pub function: Function,
    /// Scale applied to the function value.
    pub scale: f64,
    /// Whether the constraint is enforced.
    pub enforced: bool,
}

impl CoordinateCoupler {
    /// The dependent coordinate's value implied by `q`.
    pub fn dependent_value(&self, q: &[f64]) -> f64 {
        self.scale * self.function.eval(q[self.independent]).0
    }
}

/// An ideal generalized force on one coordinate: `τ = optimal_force · control`.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateActuator {
    /// Name.
    pub name: String,
    /// Index in `v` of the coordinate it drives.
    pub coordinate: usize,
    /// Force (N) or torque (N·m) per unit control.
    pub optimal_force: f64,
    /// Control bounds.
    pub control_range: [f64; 2],
}

/// A multibody model with muscles.
#[derive(Debug, Clone, PartialEq)]
pub struct Musculoskeletal {
    /// Bodies, joints, coordinates, markers.
    pub model: Model,
    /// Muscles in file order.
    pub muscles: Vec<Muscle>,
    /// Wrap surfaces referenced by [`crate::PathWrap::wrap`].
    pub wrap_objects: Vec<WrapObject>,
    /// Coordinate couplers.
    pub couplers: Vec<CoordinateCoupler>,
    /// Coordinate actuators.
    pub actuators: Vec<CoordinateActuator>,
    /// Velocity indices in the source file's coordinate order (the model orders them depth
    /// first through the tree, which can differ).
    pub coordinate_order: Vec<usize>,
}

impl Musculoskeletal {
    /// A model without muscles.
    pub fn from_model(model: Model) -> Self {
        let coordinate_order = (0..model.nv).collect();
        Self { model, muscles: vec![], wrap_objects: vec![], couplers: vec![], actuators: vec![], coordinate_order }
    }

    /// Index of the muscle called `name`.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// Turns partial moment arms (`arms`, muscles × nv, e.g. from
    /// [`crate::MomentArms::moment_arms`]) into moment arms with the enforced couplers
    /// applied, as OpenSim's MomentArmSolver reports them: the independent coordinate's
    /// column gains `r_dep · scale · f′(q_ind)`, and the dependent coordinate's column takes
    /// the same total.
    pub fn couple_moment_arms(&self, q: &[f64], arms: &mut nalgebra::DMatrix<f64>) {
        for c in self.couplers.iter().filter(|c| c.enforced) {
            let (Some(ind), Some(dep)) =
                (self.model.v_index(&self.model.q_names[c.independent]), self.model.v_index(&self.model.q_names[c.dependent]))
            else {
                continue;
            };
            let slope = c.scale * c.function.eval(q[c.independent]).1;
            for m in 0..arms.nrows() {
                let total = arms[(m, ind)] + arms[(m, dep)] * slope;
                arms[(m, ind)] = total;
                arms[(m, dep)] = total;
            }
        }
    }

    /// Sets every enforced coupler's dependent coordinate, speed and acceleration from its
    /// independent one: `q_d = s f(q_i)`, `q̇_d = s f′ q̇_i`, `q̈_d = s (f″ q̇_i² + f′ q̈_i)`
    /// (velocity-indexed `v`, `a`; models whose coupled coordinates are scalar joints).
    pub fn apply_coupler_motion(&self, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        let m = &self.model;
        for c in self.couplers.iter().filter(|c| c.enforced) {
            let (Some(i), Some(d)) = (m.v_index(&m.q_names[c.independent]), m.v_index(&m.q_names[c.dependent])) else { continue };
            let (f, df, ddf) = c.function.eval(q[c.independent]);
            q[c.dependent] = c.scale * f;
            v[d] = c.scale * df * v[i];
            a[d] = c.scale * (ddf * v[i] * v[i] + df * a[i]);
        }
    }

    /// Sets every enforced coupler's dependent coordinate from its independent one.
    pub fn apply_couplers(&self, q: &mut [f64]) {
        for c in self.couplers.iter().filter(|c| c.enforced) {
            q[c.dependent] = c.dependent_value(q);
        }
    }
}
