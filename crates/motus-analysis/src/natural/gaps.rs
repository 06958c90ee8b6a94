//! Frames with missing points. A marker that is not seen makes the points and vectors the
//! model script derives from it missing too, and with them the driving values (joint angles,
//! base pose) measured on them. Each such frame is solved with the entities it has: the
//! missing driving values minimise the distance between the mechanism's points and vectors
//! (after the position problem at those values) and the ones measured at the frame, with a
//! weak prior pulling each towards the splines through the other frames (a maximum a
//! posteriori estimate: measured points scattered by [`POINT_SD_M`] about the rigid model,
//! interpolated angles uncertain by [`ANGLE_PRIOR_SD_RAD`]). Levenberg-Marquardt on the
//! driving values uses the exact sensitivities `∂q/∂c` of the position problem (the velocity
//! problem at a unit rate). A driving value for which the prior outweighs the points present
//! (the diagonal of the resolution matrix `(JᵀJ + Λ)⁻¹JᵀJ` below ½, e.g. a foot's rotation
//! about the line to its only seen marker) is left to the splines.
//!
//! A fit on fewer entities is biased against the fit on all of them (skin motion, the
//! model's inconsistency), and a step at the ends of a gap would be differentiated twice by
//! the inverse dynamics. The same fit, with the same entities, is therefore also made at the
//! complete frames on either side of the gap; the differences there (measured minus fitted)
//! are blended linearly across the gap, so the filled values join the measured ones.

use super::mechanism::{Channel, Mechanism, MechanismSpec};
use super::solve::Workspace;
use motus_core::function::NaturalCubicSpline;
use nalgebra::{DMatrix, DVector};

/// A direction error of 1 rad weighs as much as a point error of this length (m).
const VECTOR_LENGTH_M: f64 = 0.1;
/// Scatter of the measured points about the rigid model (m) when no complete frame borders a
/// gap to measure it on (skin motion and the model's own inconsistency, typically 1-3 cm).
pub const POINT_SD_M: f64 = 0.02;
/// The least scatter assumed (m): a marker's precision.
pub const MIN_POINT_SD_M: f64 = 0.001;
/// Uncertainty of an angle interpolated across a gap (rad).
pub const ANGLE_PRIOR_SD_RAD: f64 = 0.1;
/// Uncertainty of a base position interpolated across a gap (m).
pub const POSITION_PRIOR_SD_M: f64 = 0.05;

/// How a frame with missing entities was solved.
#[derive(Debug, Clone, PartialEq)]
pub struct GapFrame {
    /// Frame index (0-based).
    pub frame: usize,
    /// Driving channels solved by least squares over the entities present.
    pub solved: Vec<usize>,
    /// Driving channels the entities present leave undetermined (interpolated).
    pub interpolated: Vec<usize>,
    /// RMS distance between the measured and the solved points present (m).
    pub rms: f64,
}

type Observation = (usize, [f64; 3], f64);

/// The entities of frame `k` that are also measured at frame `like` (coordinate offset,
/// target, weight): the points, then the vectors.
fn observations(mech: &Mechanism, spec: &MechanismSpec, k: usize, like: usize) -> (Vec<Observation>, Vec<Observation>) {
    let finite = |x: &nalgebra::Vector3<f64>| x.iter().all(|v| v.is_finite());
    let seen = |b: usize, t: &[nalgebra::Vector3<f64>], w: f64| (finite(&t[k]) && finite(&t[like])).then(|| (b, [t[k].x, t[k].y, t[k].z], w));
    let points = spec.points.iter().enumerate().filter_map(|(i, (_, t))| seen(mech.point_block(i), t, 1.0)).collect();
    let vectors = spec
        .vectors
        .iter()
        .enumerate()
        .filter_map(|(i, (_, t))| seen(mech.vector_block(i), t, VECTOR_LENGTH_M))
        .map(|(b, x, w)| {
            let n = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
            (b, x.map(|v| v / n), w)
        })
        .collect();
    (points, vectors)
}

fn residual(observed: &[Observation], q: &[f64]) -> DVector<f64> {
    DVector::from_iterator(3 * observed.len(), observed.iter().flat_map(|(b, x, w)| (0..3).map(move |a| w * (q[b + a] - x[a]))))
}

/// Levenberg-Marquardt on the driving values `active` from `c`, `q` (solved on entry):
/// minimises `|r(q(c))|² + Σ w_u² (c_u − g_u)²`. Returns the data part `JᵀJ` of the normal
/// matrix at the solution, or `None` if the position problem fails.
fn fit(mech: &Mechanism, ws: &mut Workspace, observed: &[Observation], q: &mut [f64], c: &mut [f64], active: &[usize], prior: &[(f64, f64)]) -> Option<DMatrix<f64>> {
    let (mut rate, mut dq) = (vec![0.0; c.len()], vec![0.0; q.len()]);
    let cost = |r: &DVector<f64>, c: &[f64]| r.norm_squared() + active.iter().zip(prior).map(|(&u, (g, w))| (w * (c[u] - g)).powi(2)).sum::<f64>();
    let mut r = residual(observed, q);
    let mut damping = 1e-3;
    for _ in 0..100 {
        let mut jac = DMatrix::zeros(r.len(), active.len());
        for (col, &u) in active.iter().enumerate() {
            rate[u] = 1.0;
            ws.velocities(&rate, &mut dq);
            rate[u] = 0.0;
            for (row, (b, _, w)) in observed.iter().enumerate() {
                for a in 0..3 {
                    jac[(3 * row + a, col)] = w * dq[b + a];
                }
            }
        }
        let data = jac.transpose() * &jac;
        let mut normal = data.clone();
        let mut gradient = jac.transpose() * &r;
        for (i, (&u, (g, w))) in active.iter().zip(prior).enumerate() {
            normal[(i, i)] += w * w;
            gradient[i] += w * w * (c[u] - g);
        }
        let before = cost(&r, c);
        let mut improved = None;
        while damping < 1e10 {
            let mut damped = normal.clone();
            for i in 0..active.len() {
                damped[(i, i)] *= 1.0 + damping;
            }
            let Some(step) = damped.cholesky().map(|f| f.solve(&-&gradient)) else { break };
            let mut c_try = c.to_vec();
            for (&u, d) in active.iter().zip(step.iter()) {
                c_try[u] += d;
            }
            let mut q_try = q.to_vec();
            if ws.positions(mech, &mut q_try, &c_try).is_ok() {
                let r_try = residual(observed, &q_try);
                if cost(&r_try, &c_try) <= before {
                    c.copy_from_slice(&c_try);
                    q.copy_from_slice(&q_try);
                    r = r_try;
                    damping *= 0.3;
                    improved = Some(step.amax());
                    break;
                }
            }
            damping *= 4.0;
        }
        // The workspace is left factored at the current solution.
        ws.positions(mech, q, c).ok()?;
        if improved.is_none_or(|s| s < 1e-10) {
            return Some(data);
        }
    }
    None
}

/// The measured trial whose gaps are filled.
pub struct Trial<'a> {
    /// The mechanism.
    pub mech: &'a Mechanism,
    /// Its entities' trajectories.
    pub spec: &'a MechanismSpec,
    /// Frame times (s).
    pub times: &'a [f64],
    /// Measured coordinates per frame (NaN where missing).
    pub measured: &'a [Vec<f64>],
}

/// One frame's fit: the driving values, the diagonal of the resolution matrix of the active
/// channels, and the points' RMS distance (m).
struct Fit {
    c: Vec<f64>,
    resolution: Vec<f64>,
    rms: f64,
}

impl Trial<'_> {
    /// Fits the channels `active` of frame `k` with the entities also measured at frame
    /// `like`, from the driving values `guess` (known values, and the prior for `active`)
    /// and the configuration `q` (updated: the position problem has several assemblies, and
    /// a run of frames follows one by starting each from the last).
    fn fit_frame(&self, ws: &mut Workspace, k: usize, like: usize, active: &[usize], guess: &[f64], q: &mut [f64], point_sd: f64) -> Option<Fit> {
        let (points, vectors) = observations(self.mech, self.spec, k, like);
        let observed: Vec<Observation> = points.iter().chain(&vectors).copied().collect();
        let mut c = guess.to_vec();
        ws.positions(self.mech, q, &c).ok()?;
        let prior: Vec<(f64, f64)> = active.iter().map(|&u| (guess[u], point_sd / if matches!(self.mech.channels[u], Channel::BasePosition(_)) { POSITION_PRIOR_SD_M } else { ANGLE_PRIOR_SD_RAD })).collect();
        let data = fit(self.mech, ws, &observed, q, &mut c, active, &prior)?;
        let mut normal = data.clone();
        for (i, (_, w)) in prior.iter().enumerate() {
            normal[(i, i)] += w * w;
        }
        let resolution = normal.cholesky()?.solve(&data).diagonal().iter().copied().collect();
        let rms = (residual(&points, q).norm_squared() / points.len().max(1) as f64).sqrt();
        Some(Fit { c, resolution, rms })
    }

    /// The measured points' RMS distance (m) from the mechanism's at the driving values
    /// measured at the complete frames `sides` (each with the frame it borders), at least
    /// [`MIN_POINT_SD_M`].
    fn scatter(&self, ws: &mut Workspace, sides: &[(usize, usize)], values: &[Vec<f64>]) -> Option<f64> {
        let mut sum = (0.0, 0usize);
        for &(b, _) in sides {
            let (points, _) = observations(self.mech, self.spec, b, b);
            let c: Vec<f64> = values.iter().map(|v| v[b]).collect();
            let mut q = self.completed(b);
            if ws.positions(self.mech, &mut q, &c).is_ok() {
                sum.0 += residual(&points, &q).norm_squared();
                sum.1 += points.len();
            }
        }
        (sum.1 > 0).then(|| (sum.0 / sum.1 as f64).sqrt().max(MIN_POINT_SD_M))
    }

    /// The measured coordinates of frame `k`, the missing ones taken from the nearest frame
    /// that has them all (a start for the position problem).
    fn completed(&self, k: usize) -> Vec<f64> {
        let complete = |f: &usize| self.measured[*f].iter().all(|x| x.is_finite());
        let near = (0..self.measured.len()).filter(complete).min_by_key(|f| f.abs_diff(k));
        self.measured[k].iter().enumerate().map(|(i, x)| if x.is_finite() { *x } else { near.map_or(0.0, |f| self.measured[f][i]) }).collect()
    }

    /// Fills the missing driving values of `values` (per channel, per frame; NaN where
    /// missing) where the entities present determine them; `splines` are the splines through
    /// the known values. Returns how each incomplete frame was solved.
    pub fn fill(&self, ws: &mut Workspace, values: &mut [Vec<f64>], splines: &[NaturalCubicSpline]) -> Vec<GapFrame> {
        let frames = self.times.len();
        let unknown = |k: usize| -> Vec<usize> { (0..values.len()).filter(|&j| !values[j][k].is_finite()).collect() };
        // A run: consecutive frames with the same unknown channels and the same entities seen.
        let seen = |k: usize| -> Vec<bool> { self.spec.points.iter().chain(&self.spec.vectors).map(|(_, t)| t[k].iter().all(|x| x.is_finite())).collect() };
        let mut runs: Vec<(Vec<usize>, Vec<usize>, Vec<bool>)> = vec![];
        for k in (0..frames).filter(|&k| values.iter().any(|v| !v[k].is_finite())) {
            let (u, s) = (unknown(k), seen(k));
            match runs.last_mut() {
                Some((members, set, mask)) if *set == u && *mask == s && members.last() == Some(&(k - 1)) => members.push(k),
                _ => runs.push((vec![k], u, s)),
            }
        }
        let mut out = vec![];
        for (run, unknown, _) in runs {
            let guess = |k: usize| -> Vec<f64> { values.iter().zip(splines).map(|(v, s)| if v[k].is_finite() { v[k] } else { s.eval(self.times[k]).0 }).collect() };
            let (first, last) = (run[0], run[run.len() - 1]);
            let start = self.completed(first);
            let sides: Vec<(usize, usize)> = [first.checked_sub(1).map(|b| (b, first)), (last + 1 < frames).then_some((last + 1, last))]
                .into_iter()
                .flatten()
                // A bordering frame counts once its driving values are all known (measured, or
                // filled by an earlier run: gaps of different markers overlap).
                .filter(|&(b, _)| values.iter().all(|v| v[b].is_finite()))
                .collect();
            let point_sd = self.scatter(ws, &sides, values).unwrap_or(POINT_SD_M);
            let mut active = unknown.clone();
            let fits = loop {
                let mut q = start.clone();
                let fits: Option<Vec<Fit>> = run.iter().map(|&k| self.fit_frame(ws, k, k, &active, &guess(k), &mut q, point_sd)).collect();
                let Some(fits) = fits else {
                    active.clear();
                    break vec![];
                };
                let loose: Vec<usize> = (0..active.len()).filter(|&i| fits.iter().any(|f| f.resolution[i] < 0.5)).collect();
                if loose.is_empty() {
                    break fits;
                }
                for &i in loose.iter().rev() {
                    active.remove(i);
                }
                if active.is_empty() {
                    break vec![];
                }
            };
            // Measured minus fitted at the complete frames on either side, blended across.
            let sides: Vec<(f64, Vec<f64>)> = sides
                .into_iter()
                .filter_map(|(b, like)| {
                    let f = self.fit_frame(ws, b, like, &active, &guess(b), &mut self.completed(b), point_sd)?;
                    Some((self.times[b], active.iter().map(|&j| values[j][b] - f.c[j]).collect()))
                })
                .collect();
            let offset = |t: f64, i: usize| match sides.as_slice() {
                [] => 0.0,
                [(_, d)] => d[i],
                [(t0, d0), (t1, d1), ..] => d0[i] + (d1[i] - d0[i]) * (t - t0) / (t1 - t0),
            };
            for (&k, f) in run.iter().zip(&fits) {
                for (i, &j) in active.iter().enumerate() {
                    values[j][k] = f.c[j] + offset(self.times[k], i);
                }
            }
            for (n, &k) in run.iter().enumerate() {
                let interpolated = unknown.iter().copied().filter(|u| !active.contains(u)).collect();
                out.push(GapFrame { frame: k, solved: active.clone(), interpolated, rms: fits.get(n).map_or(f64::NAN, |f| f.rms) });
            }
        }
        out
    }
}
