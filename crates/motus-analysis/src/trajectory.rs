//! Coordinate trajectories for inverse dynamics: sampled coordinates, optionally filtered as
//! OpenSim's InverseDynamicsTool does ([`motus_signal::opensim_lowpass`]), then fitted with
//! natural quintic splines whose first and second derivatives give speeds and accelerations
//! (Woltring 1986: degree-5 splines for second derivatives of noisy kinematics).

use motus_core::Model;
use motus_signal::{opensim_cmc_lowpass, opensim_lowpass, QuinticSpline, SplineError};

/// How sampled coordinates are low-pass filtered before they are splined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lowpass {
    /// Not filtered.
    None,
    /// OpenSim's InverseDynamicsTool and AnalyzeTool: third-order Butterworth, forward and
    /// backward, at the cut-off (Hz) ([`motus_signal::opensim_lowpass`]).
    Butterworth(f64),
    /// OpenSim's CMCTool: windowed sinc of order 50 at the cut-off (Hz)
    /// ([`motus_signal::opensim_cmc_lowpass`]).
    WindowedSinc(f64),
}

/// Why trajectories cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// The model has a multi-DOF joint whose configuration is not its coordinates.
    #[error("coordinate '{0}' has no single configuration entry (ball or free joint); coordinate files cannot drive it")]
    NotScalar(String),
    /// A column has the wrong length or bad times.
    #[error("coordinate '{name}': {source}")]
    Spline {
        /// Coordinate.
        name: String,
        /// Cause.
        source: SplineError,
    },
    /// Fewer than 3 frames.
    #[error("a coordinate trajectory needs at least 3 frames, got {0}")]
    TooShort(usize),
}

/// Every coordinate of a model as a function of time: a spline through the (filtered)
/// samples, or the coordinate's default value with zero speed where the data has none.
#[derive(Debug, Clone)]
pub struct CoordinateTrajectories {
    times: Vec<f64>,
    /// Per model velocity index: the configuration index and the spline (or `None`).
    entries: Vec<(usize, Option<QuinticSpline>)>,
    /// Per model velocity index, splines through the speeds at the sample times.
    speed_splines: Option<Vec<Option<QuinticSpline>>>,
    /// Per model velocity index, splines through the speed splines' slopes at the sample times.
    acceleration_splines: Option<Vec<Option<QuinticSpline>>>,
    missing: Vec<String>,
}

impl CoordinateTrajectories {
    /// Builds the trajectories from `columns` (coordinate name, values in rad or m at
    /// `times`). With `cutoff_hz`, the data are padded, resampled if the steps differ and
    /// low-pass filtered first; [`Self::times`] is then the filtered grid, padding included.
    pub fn new(model: &Model, times: &[f64], columns: &[(String, Vec<f64>)], cutoff_hz: Option<f64>) -> Result<Self, TrajectoryError> {
        Self::filtered(model, times, columns, cutoff_hz.map_or(Lowpass::None, Lowpass::Butterworth))
    }

    /// As [`Self::new`], with the filter given.
    pub fn filtered(model: &Model, times: &[f64], columns: &[(String, Vec<f64>)], lowpass: Lowpass) -> Result<Self, TrajectoryError> {
        if times.len() < 3 {
            return Err(TrajectoryError::TooShort(times.len()));
        }
        let mut used: Vec<(usize, usize, usize)> = vec![];
        let mut missing = vec![];
        let mut entries = vec![];
        for (v, name) in model.v_names.iter().enumerate() {
            let q = model.q_index(name).ok_or_else(|| TrajectoryError::NotScalar(name.clone()))?;
            match columns.iter().position(|(n, _)| n == name) {
                Some(c) => used.push((v, q, c)),
                None => missing.push(name.clone()),
            }
            entries.push((q, None));
        }
        let data: Vec<Vec<f64>> = used.iter().map(|&(_, _, c)| columns[c].1.clone()).collect();
        let spline_error = |k: usize| {
            let name = used.get(k).map_or_else(String::new, |u| columns[u.2].0.clone());
            move |source| TrajectoryError::Spline { name, source }
        };
        let (grid, data) = match lowpass {
            Lowpass::Butterworth(fc) => opensim_lowpass(times, &data, fc).map_err(spline_error(0))?,
            Lowpass::WindowedSinc(fc) => opensim_cmc_lowpass(times, &data, fc).map_err(spline_error(0))?,
            Lowpass::None => (times.to_vec(), data),
        };
        for (k, (&(v, q, _), y)) in used.iter().zip(&data).enumerate() {
            entries[v] = (q, Some(QuinticSpline::natural(&grid, y).map_err(spline_error(k))?));
        }
        Ok(Self { times: grid, entries, speed_splines: None, acceleration_splines: None, missing })
    }

    /// Takes accelerations from a second spline fitted to the speeds at the sample times, as
    /// OpenSim's AnalyzeTool does (its states are coordinates and their spline derivatives;
    /// its StaticOptimization differentiates the speed column again). Speeds and
    /// coordinates are unchanged.
    pub fn respline_speeds(&mut self) -> Result<(), TrajectoryError> {
        let splines = self.entries.iter().map(|(_, s)| s.as_ref()).collect::<Vec<_>>();
        self.speed_splines = Some(respline_slopes(&self.times, &splines, "speeds")?);
        Ok(())
    }

    /// Takes accelerations from a third spline fitted to the slopes of the speed splines at
    /// the sample times, as OpenSim's CMCTool does (its `dudt` set); call after
    /// [`Self::respline_speeds`].
    pub fn respline_accelerations(&mut self) -> Result<(), TrajectoryError> {
        let Some(speeds) = &self.speed_splines else { return Ok(()) };
        let splines = speeds.iter().map(Option::as_ref).collect::<Vec<_>>();
        self.acceleration_splines = Some(respline_slopes(&self.times, &splines, "accelerations")?);
        Ok(())
    }

    /// Sample times of the splines (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Model coordinates absent from the data, held at their defaults.
    pub fn missing(&self) -> &[String] {
        &self.missing
    }

    /// Fills `q`, `v`, `a` at time `t`; coordinates without data keep the values already in
    /// `q` (call with the model's default configuration) and get zero speed and acceleration.
    pub fn state(&self, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        for (k, (qi, spline)) in self.entries.iter().enumerate() {
            let (x, dx, ddx) = match spline {
                Some(s) => s.eval(t),
                None => (q[*qi], 0.0, 0.0),
            };
            q[*qi] = x;
            v[k] = dx;
            a[k] = match (self.acceleration_splines.as_ref().and_then(|s| s[k].as_ref()), self.speed_splines.as_ref().and_then(|s| s[k].as_ref())) {
                (Some(s), _) => s.eval(t).0,
                (None, Some(s)) => s.eval(t).1,
                (None, None) => ddx,
            };
        }
    }
}

/// Natural quintic splines through the slopes of `splines` at `times` (`what` names them in errors).
fn respline_slopes(times: &[f64], splines: &[Option<&QuinticSpline>], what: &str) -> Result<Vec<Option<QuinticSpline>>, TrajectoryError> {
    splines
        .iter()
        .map(|s| {
            s.map(|s| {
                let slopes: Vec<f64> = times.iter().map(|&t| s.eval(t).1).collect();
                QuinticSpline::natural(times, &slopes)
            })
            .transpose()
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|source| TrajectoryError::Spline { name: what.into(), source })
}
