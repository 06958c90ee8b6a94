//! Inverse dynamics with external loads: the generalized forces
//! `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ Jᵀ f_ext` (RNEA, Featherstone 2008 §5.3), where each
//! external load is a force through a point plus a torque, each expressed in ground or in a
//! body, applied to one body (OpenSim's `ExternalForce`).

use motus_core::{forward_kinematics_position, rnea, BodyId, Data, Force, FunctionError, Model, NaturalCubicSpline};
use nalgebra::{DVector, Vector3};

/// One external load at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalLoad {
    /// The body it acts on.
    pub body: BodyId,
    /// Frame of `force` and `torque` (ground when `None`).
    pub force_frame: Option<BodyId>,
    /// Frame of `point` (ground when `None`).
    pub point_frame: Option<BodyId>,
    /// Force (N).
    pub force: Vector3<f64>,
    /// Point of application (m).
    pub point: Vector3<f64>,
    /// Torque (N·m).
    pub torque: Vector3<f64>,
}

/// Adds `load` to the body wrenches (body coordinates, about the body origin, RNEA's
/// external-force convention) at the poses in `data`.
pub(crate) fn add_load(data: &Data<f64>, load: &ExternalLoad, wrenches: &mut [Force<f64>]) {
    let rot = |frame: Option<BodyId>| frame.map_or(nalgebra::Matrix3::identity(), |b| data.world_from_body[b].rotation);
    let force_w = rot(load.force_frame) * load.force;
    let torque_w = rot(load.force_frame) * load.torque;
    let point_w = match load.point_frame {
        Some(b) => data.world_from_body[b].transform_point(&load.point),
        None => load.point,
    };
    let x = &data.world_from_body[load.body];
    let rt = x.rotation.transpose();
    let f_b = rt * force_w;
    let p_b = rt * (point_w - x.translation);
    wrenches[load.body].linear += f_b;
    wrenches[load.body].angular += p_b.cross(&f_b) + rt * torque_w;
}

/// Workspace for inverse dynamics with external loads.
#[derive(Debug, Clone)]
pub struct InverseDynamics {
    data: Data<f64>,
    wrenches: Vec<Force<f64>>,
    zero: Vec<f64>,
}

impl InverseDynamics {
    /// A workspace for `model`.
    pub fn new(model: &Model) -> Self {
        Self { data: Data::new(model), wrenches: vec![Force::zero(); model.nbodies()], zero: vec![0.0; model.nv] }
    }

    /// Generalized forces (N·m or N, model velocity order) at `(q, v, a)` under `loads`.
    pub fn solve(&mut self, model: &Model, q: &[f64], v: &[f64], a: &[f64], loads: &[ExternalLoad]) -> &DVector<f64> {
        forward_kinematics_position(model, &mut self.data, q);
        self.wrenches.iter_mut().for_each(|w| *w = Force::zero());
        for load in loads {
            add_load(&self.data, load, &mut self.wrenches);
        }
        rnea(model, &mut self.data, q, v, a, Some(&self.wrenches))
    }

    /// The generalized forces `Jᵀ f` that `loads` apply at `q`, into `out`: inverse dynamics
    /// at rest without and with the loads, whose difference leaves the loads alone.
    pub fn generalized_force_of(&mut self, model: &Model, q: &[f64], loads: &[ExternalLoad], out: &mut [f64]) {
        let zero = std::mem::take(&mut self.zero);
        out.copy_from_slice(self.solve(model, q, &zero, &zero, &[]).as_slice());
        for (o, loaded) in out.iter_mut().zip(self.solve(model, q, &zero, &zero, loads).iter()) {
            *o -= loaded;
        }
        self.zero = zero;
    }
}

/// One sampled component: natural cubic spline from four rows, which is what OpenSim's
/// `ExternalForce` fits to its data (`GCVSpline` of degree 3 at zero error variance); linear
/// interpolation for two or three rows; a constant for one.
#[derive(Debug, Clone)]
enum Sampled {
    Constant(f64),
    Linear(Vec<f64>, Vec<f64>),
    Cubic(NaturalCubicSpline),
}

impl Sampled {
    fn new(times: &[f64], y: Vec<f64>) -> Result<Self, FunctionError> {
        match times.len() {
            0 => Err(FunctionError::TooFewPoints(0)),
            1 => Ok(Self::Constant(y[0])),
            2 | 3 => {
                NaturalCubicSpline::new(times.to_vec(), y.clone())?;
                Ok(Self::Linear(times.to_vec(), y))
            }
            _ => Ok(Self::Cubic(NaturalCubicSpline::new(times.to_vec(), y)?)),
        }
    }

    fn at(&self, t: f64) -> f64 {
        match self {
            Self::Constant(c) => *c,
            Self::Cubic(s) => s.eval(t).0,
            Self::Linear(x, y) => {
                let i = x.partition_point(|&v| v <= t).clamp(1, x.len() - 1);
                y[i - 1] + (y[i] - y[i - 1]) * (t - x[i - 1]) / (x[i] - x[i - 1])
            }
        }
    }
}

/// Three sampled components of a force, point or torque.
#[derive(Debug, Clone)]
pub struct SampledVector([Sampled; 3]);

impl SampledVector {
    /// Interpolants through `(times, x)`, `(times, y)`, `(times, z)`.
    pub fn new(times: &[f64], xyz: [Vec<f64>; 3]) -> Result<Self, FunctionError> {
        let [x, y, z] = xyz;
        Ok(Self([Sampled::new(times, x)?, Sampled::new(times, y)?, Sampled::new(times, z)?]))
    }

    /// The vector at `t`.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        Vector3::new(self.0[0].at(t), self.0[1].at(t), self.0[2].at(t))
    }
}

/// An external load over time (OpenSim's `ExternalForce` with its data columns).
#[derive(Debug, Clone)]
pub struct ExternalLoadTrajectory {
    /// The `ExternalForce`'s name (OpenSim labels its columns `BODY_NAME_Fx` …).
    pub name: String,
    /// Body the load acts on.
    pub body: BodyId,
    /// Frame of force and torque (ground when `None`).
    pub force_frame: Option<BodyId>,
    /// Frame of the point (ground when `None`).
    pub point_frame: Option<BodyId>,
    /// Force (N).
    pub force: SampledVector,
    /// Point of application (m); the body origin when absent.
    pub point: Option<SampledVector>,
    /// Torque (N·m).
    pub torque: Option<SampledVector>,
}

impl ExternalLoadTrajectory {
    /// The load at time `t`.
    pub fn at(&self, t: f64) -> ExternalLoad {
        let (point_frame, point) = match &self.point {
            Some(p) => (self.point_frame, p.at(t)),
            None => (Some(self.body), Vector3::zeros()),
        };
        ExternalLoad {
            body: self.body,
            force_frame: self.force_frame,
            point_frame,
            force: self.force.at(t),
            point,
            torque: self.torque.as_ref().map_or_else(Vector3::zeros, |m| m.at(t)),
        }
    }
}
