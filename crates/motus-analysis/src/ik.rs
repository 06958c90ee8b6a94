//! Inverse kinematics: at each frame, the coordinates minimizing the weighted squared marker
//! distances plus weighted squared deviations of coordinate tasks,
//! `Σᵢ wᵢ ‖pᵢ(q) − xᵢ‖² + Σⱼ wⱼ (qⱼ − q̂ⱼ)²` (the objective of OpenSim's
//! `InverseKinematicsTool`), over the unlocked coordinates; coupled coordinates follow their
//! couplers exactly.
//!
//! Solved by Levenberg-Marquardt (Nocedal & Wright, *Numerical Optimization*, §10.3) with
//! analytic marker Jacobians `∂p/∂q = J_v − [p]× J_ω` from the world-frame body Jacobians,
//! warm-started from the previous frame. Markers missing in a frame (NaN) are left out.

use motus_core::{body_jacobian, forward_kinematics_position, Data, ReferenceFrame};
use motus_muscle::Musculoskeletal;
use nalgebra::{DMatrix, DVector, Vector3};

/// A marker to track: index into `model.markers` and its weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarkerTask {
    /// Index into the model's markers.
    pub marker: usize,
    /// Weight.
    pub weight: f64,
}

/// A coordinate to keep near a value: velocity index, weight, target (rad or m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoordinateTask {
    /// Velocity index of the coordinate.
    pub coordinate: usize,
    /// Weight.
    pub weight: f64,
    /// Target value (rad or m).
    pub target: f64,
}

/// The solution at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameResult {
    /// The weighted objective at the solution.
    pub cost: f64,
    /// Sum of squared marker distances (m²), unweighted, over the markers present.
    pub total_squared_error: f64,
    /// RMS marker distance (m).
    pub rms: f64,
    /// Largest marker distance (m).
    pub max: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// Marker tasks whose marker was observed in this frame.
    pub markers_observed: usize,
}

/// The model and observed positions of a task's marker, when observed.
fn marker_pair(system: &Musculoskeletal, data: &Data<f64>, task: &MarkerTask, observed: &[Vector3<f64>]) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let m = &system.model.markers[task.marker];
    let x = observed[task.marker];
    if !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    let p = match m.body {
        Some(b) => data.world_from_body[b].transform_point(&m.offset),
        None => m.offset,
    };
    Some((p, x))
}

/// A reusable inverse-kinematics solver for one model and task set.
#[derive(Debug, Clone)]
pub struct InverseKinematics {
    /// Marker tasks.
    pub markers: Vec<MarkerTask>,
    /// Coordinate tasks.
    pub coordinates: Vec<CoordinateTask>,
    /// Velocity indices solved for (unlocked, not driven by a coupler).
    pub free: Vec<usize>,
    /// Convergence: stop when an accepted step moves no configuration entry by more than this
    /// (rad or m).
    pub tolerance: f64,
    /// Iteration limit per frame.
    pub max_iterations: usize,
    /// Clamped coordinates: configuration index and range, enforced by projecting every step.
    pub bounds: Vec<(usize, [f64; 2])>,
    /// The configuration index of each solved velocity (`None` for multi-entry joints).
    free_q: Vec<Option<usize>>,
    data: Data<f64>,
}

impl InverseKinematics {
    /// A solver for `system` with these tasks; locked coordinates and coupler-driven ones are
    /// not solved for, and clamped coordinates stay within their ranges (each Levenberg-
    /// Marquardt step is projected onto them, as Rusta et al. 2023's bounded LM does).
    pub fn new(system: &Musculoskeletal, markers: Vec<MarkerTask>, coordinates: Vec<CoordinateTask>) -> Self {
        let model = &system.model;
        let dependent: Vec<usize> =
            system.couplers.iter().filter(|c| c.enforced).filter_map(|c| model.v_index(&model.q_names[c.dependent])).collect();
        let locked: Vec<usize> = model
            .joints
            .iter()
            .flat_map(|j| j.coordinates.iter().filter(|c| c.locked).filter_map(|c| model.v_index(&c.name)))
            .collect();
        let free: Vec<usize> = (0..model.nv).filter(|k| !dependent.contains(k) && !locked.contains(k)).collect();
        let bounds = model
            .coordinates()
            .filter(|c| c.clamped && c.range[0] <= c.range[1])
            .filter_map(|c| Some((model.q_index(&c.name)?, c.range)))
            .filter(|(q, _)| model.v_index(&model.q_names[*q]).is_some_and(|v| free.contains(&v)))
            .collect();
        let free_q = free.iter().map(|&v| model.q_index(&model.v_names[v])).collect();
        Self { markers, coordinates, free, tolerance: 1e-7, max_iterations: 100, bounds, free_q, data: Data::new(model) }
    }

    /// Weighted residuals `√wᵢ (pᵢ − xᵢ)` of the observed markers and `√(w_c W) (q_c − q̄_c)` of
    /// the coordinate tasks, `W` the total weight of the observed markers: OpenSim's assembler
    /// minimises `½ Σ wᵢ|pᵢ − xᵢ|² / W + ½ Σ w_c (q_c − q̄_c)²` (Simbody's Markers goal is
    /// normalised by `W`, its QValue goals are not), which is this objective divided by `2W`.
    fn residuals(&mut self, system: &Musculoskeletal, q: &[f64], observed: &[Vector3<f64>], with_jacobian: bool, r: &mut DVector<f64>, jac: &mut DMatrix<f64>) -> f64 {
        let model = &system.model;
        forward_kinematics_position(model, &mut self.data, q);
        let observed_weight: f64 = self.markers.iter().filter(|t| observed[t.marker].iter().all(|v| v.is_finite())).map(|t| t.weight).sum();
        let scale = if observed_weight > 0.0 { observed_weight } else { 1.0 };
        let nf = self.free.len();
        let mut row = 0;
        let mut cost = 0.0;
        for task in &self.markers {
            let m = &model.markers[task.marker];
            let Some((p, x)) = marker_pair(system, &self.data, task, observed) else { continue };
            let sw = task.weight.sqrt();
            let e = p - x;
            for k in 0..3 {
                r[row + k] = sw * e[k];
            }
            cost += task.weight * e.norm_squared();
            if with_jacobian {
                if let Some(b) = m.body {
                    let j = body_jacobian(model, &mut self.data, b, ReferenceFrame::World);
                    for (c, &v) in self.free.iter().enumerate() {
                        let w = Vector3::new(j[(0, v)], j[(1, v)], j[(2, v)]);
                        let lin = Vector3::new(j[(3, v)], j[(4, v)], j[(5, v)]);
                        let dp = lin + w.cross(&p);
                        for k in 0..3 {
                            jac[(row + k, c)] = sw * dp[k];
                        }
                    }
                } else {
                    for c in 0..nf {
                        for k in 0..3 {
                            jac[(row + k, c)] = 0.0;
                        }
                    }
                }
            }
            row += 3;
        }
        for task in &self.coordinates {
            let sw = (task.weight * scale).sqrt();
            let qi = model.q_index(&model.v_names[task.coordinate]).unwrap_or(task.coordinate);
            let e = q[qi] - task.target;
            r[row] = sw * e;
            cost += task.weight * scale * e * e;
            if with_jacobian {
                for (c, &v) in self.free.iter().enumerate() {
                    jac[(row, c)] = if v == task.coordinate { sw } else { 0.0 };
                }
            }
            row += 1;
        }
        for k in row..r.len() {
            r[k] = 0.0;
            if with_jacobian {
                for c in 0..nf {
                    jac[(k, c)] = 0.0;
                }
            }
        }
        cost
    }

    /// Solves one frame: `q` holds the starting guess and receives the solution; `observed`
    /// has one position per model marker (NaN when missing).
    pub fn solve(&mut self, system: &Musculoskeletal, q: &mut [f64], observed: &[Vector3<f64>]) -> FrameResult {
        let model = &system.model;
        let rows = 3 * self.markers.len() + self.coordinates.len();
        let nf = self.free.len();
        let mut r = DVector::zeros(rows);
        let mut jac = DMatrix::zeros(rows, nf);
        let mut trial_r = DVector::zeros(rows);
        let mut unused = DMatrix::zeros(0, 0);
        system.apply_couplers(q);
        let mut cost = self.residuals(system, q, observed, true, &mut r, &mut jac);
        let mut lambda = 1e-3;
        let mut trial = q.to_vec();
        let mut step_v = vec![0.0; model.nv];
        let mut iterations = 0;
        let mut converged = false;
        while iterations < self.max_iterations {
            iterations += 1;
            let mut jtj = jac.transpose() * &jac;
            let mut g = jac.transpose() * &r;
            // Active set: a coordinate on a bound that descent would push through is held there,
            // so the other coordinates still reach the constrained minimum.
            for (c, qi) in self.free_q.iter().enumerate() {
                let Some(&(qi, [lo, hi])) = qi.and_then(|qi| self.bounds.iter().find(|(k, _)| *k == qi)) else { continue };
                if (q[qi] <= lo && g[c] > 0.0) || (q[qi] >= hi && g[c] < 0.0) {
                    jtj.row_mut(c).fill(0.0);
                    jtj.column_mut(c).fill(0.0);
                    jtj[(c, c)] = 1.0;
                    g[c] = 0.0;
                }
            }
            let mut accepted = false;
            for _ in 0..20 {
                let mut a = jtj.clone();
                for k in 0..nf {
                    a[(k, k)] += lambda * (jtj[(k, k)].max(1e-12));
                }
                let Some(chol) = a.cholesky() else {
                    lambda *= 10.0;
                    continue;
                };
                let delta = chol.solve(&(-&g));
                step_v.iter_mut().for_each(|s| *s = 0.0);
                for (c, &v) in self.free.iter().enumerate() {
                    step_v[v] = delta[c];
                }
                model.integrate(q, &step_v, 1.0, &mut trial);
                for &(k, [lo, hi]) in &self.bounds {
                    trial[k] = trial[k].clamp(lo, hi);
                }
                system.apply_couplers(&mut trial);
                let trial_cost = self.residuals(system, &trial, observed, false, &mut trial_r, &mut unused);
                if trial_cost <= cost {
                    let moved = trial.iter().zip(q.iter()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    q.copy_from_slice(&trial);
                    converged = moved < self.tolerance;
                    cost = self.residuals(system, q, observed, true, &mut r, &mut jac);
                    lambda = (lambda * 0.3).max(1e-12);
                    accepted = true;
                    break;
                }
                lambda *= 10.0;
            }
            if !accepted || converged {
                break;
            }
        }
        let (mut total, mut max, mut n) = (0.0, 0.0f64, 0);
        forward_kinematics_position(model, &mut self.data, q);
        for task in &self.markers {
            let Some((p, x)) = marker_pair(system, &self.data, task, observed) else { continue };
            let d2 = (p - x).norm_squared();
            total += d2;
            max = max.max(d2.sqrt());
            n += 1;
        }
        FrameResult { cost, total_squared_error: total, rms: (total / n.max(1) as f64).sqrt(), max, iterations, markers_observed: n }
    }
}
