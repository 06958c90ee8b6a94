//! EMG and cycle processing (Rusta et al. 2023 §2.8): full-wave rectification, linear envelope,
//! normalization, cycles where a force exceeds a threshold, and 0-100 % time normalization
//! with the mean and standard deviation over cycles.

use crate::butterworth::{Band, Filter, FilterError};

/// Full-wave rectification `|x − mean(x)|` (the offset is removed first).
pub fn rectify(x: &[f64]) -> Vec<f64> {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    x.iter().map(|v| (v - mean).abs()).collect()
}

/// The linear envelope of a raw EMG: band-pass (`band` Hz, 4th order Butterworth), full-wave
/// rectification, then a zero-phase low-pass at `cutoff` Hz (4th order), as in Rusta et al. 2023.
pub fn linear_envelope(raw: &[f64], fs: f64, band: (f64, f64), cutoff: f64) -> Result<Vec<f64>, FilterError> {
    let bp = Filter::butterworth(2, Band::BandPass(band.0, band.1), fs)?;
    let rect = rectify(&bp.filtfilt(raw)?);
    Filter::butterworth(4, Band::LowPass(cutoff), fs)?.filtfilt(&rect)
}

/// `x / reference`, e.g. the maximum over a trial or a submaximal contraction's value.
pub fn normalize(x: &[f64], reference: f64) -> Vec<f64> {
    x.iter().map(|v| v / reference).collect()
}

/// Values of `y(t)` (samples `t`, increasing) at `at`, by linear interpolation; outside the
/// samples the end values are held.
pub fn resample_linear(t: &[f64], y: &[f64], at: &[f64]) -> Vec<f64> {
    at.iter()
        .map(|&x| {
            if x <= t[0] {
                return y[0];
            }
            if x >= t[t.len() - 1] {
                return y[y.len() - 1];
            }
            let k = t.partition_point(|&v| v <= x) - 1;
            let s = (x - t[k]) / (t[k + 1] - t[k]);
            y[k] + s * (y[k + 1] - y[k])
        })
        .collect()
}

/// A half-open range of sample indices `[start, end)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cycle {
    /// First sample in the cycle.
    pub start: usize,
    /// One past the last sample.
    pub end: usize,
}

/// The maximal runs of samples where `force > threshold` lasting at least `min_samples`
/// (Rusta et al. 2023: the push phase while the pushrim force exceeds 1 N).
pub fn cycles_above(force: &[f64], threshold: f64, min_samples: usize) -> Vec<Cycle> {
    let mut out = vec![];
    let mut start = None;
    for (k, f) in force.iter().enumerate() {
        match (start, *f > threshold) {
            (None, true) => start = Some(k),
            (Some(s), false) => {
                if k - s >= min_samples {
                    out.push(Cycle { start: s, end: k });
                }
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        if force.len() - s >= min_samples {
            out.push(Cycle { start: s, end: force.len() });
        }
    }
    out
}

/// The mean and standard deviation (n − 1) of cycles normalized to `points` samples over
/// 0-100 %.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleMean {
    /// Percent of cycle for each sample.
    pub percent: Vec<f64>,
    /// Mean over cycles.
    pub mean: Vec<f64>,
    /// Standard deviation over cycles (0 for a single cycle).
    pub std: Vec<f64>,
    /// The normalized cycles.
    pub cycles: Vec<Vec<f64>>,
}

/// Resamples each cycle of `y` (sampled at times `t`) to `points` equally spaced instants
/// from its first to its last sample, and averages them.
pub fn time_normalize(t: &[f64], y: &[f64], cycles: &[Cycle], points: usize) -> CycleMean {
    let percent: Vec<f64> = (0..points).map(|k| 100.0 * k as f64 / (points - 1).max(1) as f64).collect();
    let normalized: Vec<Vec<f64>> = cycles
        .iter()
        .map(|c| {
            let (tc, yc) = (&t[c.start..c.end], &y[c.start..c.end]);
            let (t0, t1) = (tc[0], tc[tc.len() - 1]);
            let at: Vec<f64> = percent.iter().map(|p| t0 + p / 100.0 * (t1 - t0)).collect();
            resample_linear(tc, yc, &at)
        })
        .collect();
    let n = normalized.len().max(1) as f64;
    let mean: Vec<f64> = (0..points).map(|k| normalized.iter().map(|c| c[k]).sum::<f64>() / n).collect();
    let std = (0..points)
        .map(|k| {
            if normalized.len() < 2 {
                return 0.0;
            }
            let ss: f64 = normalized.iter().map(|c| (c[k] - mean[k]).powi(2)).sum();
            (ss / (normalized.len() - 1) as f64).sqrt()
        })
        .collect();
    CycleMean { percent, mean, std, cycles: normalized }
}
