//! The coordinate conditioning of OpenSim's tools: odd reflection padding and a third-order
//! Butterworth low-pass applied forward and backward, started from the raw samples (Winter
//! 2009, §3.4.4.3 recursive filters; OpenSim's `Signal::Pad` and `Signal::LowpassIIR`).
//!
//! Unlike [`crate::Filter::filtfilt`], which starts from the filter's steady state on an
//! odd-extended signal (SciPy's `lfilter_zi`), this filter copies the first three samples
//! unfiltered on each pass; reproducing it is what makes inverse dynamics agree with
//! OpenSim's InverseDynamicsTool on the same motion.

use crate::quintic::{QuinticSpline, SplineError};

/// Odd reflection padding by `pad` samples on each side: `x₋ᵢ = 2x₀ − xᵢ` and
/// `x_{n−1+i} = 2x_{n−1} − x_{n−1−i}`, preserving value and slope at both ends. A pad longer
/// than the signal is built by repeated padding, as OpenSim does.
pub fn pad_odd(x: &[f64], pad: usize) -> Vec<f64> {
    let mut s = x.to_vec();
    let target = x.len() + 2 * pad;
    while s.len() < target && s.len() >= 2 {
        let n = s.len();
        let p = ((target - n) / 2).clamp(1, n - 1);
        let mut out = Vec::with_capacity(n + 2 * p);
        out.extend((1..=p).rev().map(|i| 2.0 * s[0] - s[i]));
        out.extend_from_slice(&s);
        out.extend((1..=p).map(|i| 2.0 * s[n - 1] - s[n - 1 - i]));
        s = out;
    }
    s
}

/// Third-order low-pass Butterworth by the bilinear transform with prewarping
/// (`ωₐ = tan(π f_c T)`), run forward and then backward over `x` sampled every `dt` seconds;
/// each pass copies its first three samples. A cut-off at or above half the sampling
/// frequency is lowered to 0.49 of it. Signals shorter than four samples are returned
/// unchanged.
pub fn lowpass_iir3(dt: f64, cutoff_hz: f64, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 4 {
        return x.to_vec();
    }
    let fs = 1.0 / dt;
    let fc = if cutoff_hz >= 0.5 * fs { 0.49 * fs } else { cutoff_hz };
    let wa = (std::f64::consts::PI * fc * dt).tan();
    let (wa2, wa3) = (wa * wa, wa * wa * wa);
    let den = (wa + 1.0) * (wa2 + wa + 1.0);
    let a = [wa3 / den, 3.0 * wa3 / den, 3.0 * wa3 / den, wa3 / den];
    let b = [(3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / den, (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / den, (wa - 1.0) * (wa2 - wa + 1.0) / den];
    let pass = |s: &[f64]| -> Vec<f64> {
        let mut f = s.to_vec();
        for i in 3..n {
            f[i] = a[0] * s[i] + a[1] * s[i - 1] + a[2] * s[i - 2] + a[3] * s[i - 3] - b[0] * f[i - 1] - b[1] * f[i - 2] - b[2] * f[i - 3];
        }
        f.reverse();
        f
    };
    pass(&pass(x))
}

/// The coordinate filter of OpenSim's InverseDynamicsTool (`Storage::pad` by half the rows,
/// then `Storage::lowpassIIR`): pads times and every column by odd reflection, resamples at
/// the smallest time step with natural quintic splines when the steps are not all equal
/// (the grid is `t₀, t₀ + Δt, …` by repeated addition up to the last time), and filters each
/// column with [`lowpass_iir3`]. Returns the new times and columns.
pub fn opensim_lowpass(times: &[f64], columns: &[Vec<f64>], cutoff_hz: f64) -> Result<(Vec<f64>, Vec<Vec<f64>>), SplineError> {
    let (t, cols, dt) = pad_and_resample(times, columns, times.len() / 2)?;
    if t.len() < 4 {
        return Ok((t, cols));
    }
    let cols = cols.iter().map(|c| lowpass_iir3(dt, cutoff_hz, c)).collect();
    Ok((t, cols))
}

/// OpenSim's `Storage::pad` then the resampling of its filters: pads times and every column
/// by `pad` samples of odd reflection, and resamples at the smallest time step with natural
/// quintic splines when the steps are not all equal (the grid is `t₀, t₀ + Δt, …` by
/// repeated addition up to the last time). Returns the times, the columns and the step.
pub fn pad_and_resample(times: &[f64], columns: &[Vec<f64>], pad: usize) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64), SplineError> {
    let t = pad_odd(times, pad);
    let mut cols: Vec<Vec<f64>> = columns.iter().map(|c| pad_odd(c, pad)).collect();
    if t.len() < 4 {
        return Ok((t, cols, f64::NAN));
    }
    let dtmin = t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let average = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if dtmin.is_nan() || dtmin <= f64::EPSILON {
        return Err(SplineError::Unsorted(t.windows(2).position(|w| (w[1] - w[0]).is_nan() || w[1] - w[0] <= f64::EPSILON).unwrap_or(0) + 1));
    }
    let t = if average - dtmin > f64::EPSILON {
        let mut grid = vec![];
        let mut x = t[0];
        while x <= t[t.len() - 1] {
            grid.push(x);
            x += dtmin;
        }
        for c in &mut cols {
            let s = QuinticSpline::natural(&t, c)?;
            *c = grid.iter().map(|&x| s.eval(x).0).collect();
        }
        grid
    } else {
        t
    };
    Ok((t, cols, dtmin))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_preserves_value_and_slope() {
        let x = [1.0, 2.0, 4.0, 7.0];
        assert_eq!(pad_odd(&x, 2), vec![-2.0, 0.0, 1.0, 2.0, 4.0, 7.0, 10.0, 12.0]);
        assert_eq!(pad_odd(&x, 5).len(), 14);
    }

    #[test]
    fn unit_dc_gain_and_linear_signals_pass() {
        let ramp: Vec<f64> = (0..200).map(|i| 0.3 + 0.01 * i as f64).collect();
        let padded = pad_odd(&ramp, 100);
        let f = lowpass_iir3(0.01, 6.0, &padded);
        for (u, v) in f[100..300].iter().zip(&ramp) {
            assert!((u - v).abs() < 1e-9, "{u} {v}");
        }
    }
}
