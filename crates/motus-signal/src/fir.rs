//! The windowed-sinc low-pass of OpenSim's CMCTool (`Storage::lowpassFIR`, `Signal::LowpassFIR`):
//! a non-recursive filter of order `M` whose coefficients are the ideal low-pass impulse
//! response `2 f_c T sinc(2π f_c k T)` under a Hamming window `0.54 + 0.46 cos(π k / M)`,
//! `k = −M…M`, normalized to unit gain at zero frequency (Smith 1997, The Scientist and
//! Engineer's Guide to DSP, ch. 16), applied to the signal padded by `M` samples of odd
//! reflection.

use crate::iir::{pad_and_resample, pad_odd};
use crate::quintic::SplineError;

/// The order OpenSim's CMCTool filters desired kinematics with.
pub const CMC_FILTER_ORDER: usize = 50;
/// The padding (samples each side) CMCTool adds before filtering.
pub const CMC_PADDING: usize = 60;

/// Windowed-sinc low-pass of order `order` at `cutoff_hz` over `x` sampled every `dt` s.
/// Signals shorter than twice the order are returned unchanged (OpenSim refuses to filter them).
pub fn lowpass_fir(dt: f64, order: usize, cutoff_hz: f64, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if 2 * order > n || order == 0 {
        return x.to_vec();
    }
    let w = 2.0 * std::f64::consts::PI * cutoff_hz;
    let m = order as isize;
    let coefficients: Vec<f64> = (-m..=m)
        .map(|k| {
            let arg = k as f64 * w * dt;
            let sinc = if arg.abs() < 1e-8 { 1.0 } else { arg.sin() / arg };
            sinc * dt * w / std::f64::consts::PI * (0.54 + 0.46 * (k as f64 * std::f64::consts::PI / order as f64).cos())
        })
        .collect();
    let sum: f64 = coefficients.iter().sum();
    let s = pad_odd(x, order);
    (0..n)
        .map(|i| {
            let acc: f64 = coefficients.iter().enumerate().map(|(j, c)| c * s[order + i + order - j]).sum();
            acc / sum
        })
        .collect()
}

/// CMCTool's conditioning of desired kinematics: `Storage::pad(60)`, resampling at the
/// smallest step when the steps differ, then [`lowpass_fir`] of order 50 on every column.
/// Returns the new times and columns.
pub fn opensim_cmc_lowpass(times: &[f64], columns: &[Vec<f64>], cutoff_hz: f64) -> Result<(Vec<f64>, Vec<Vec<f64>>), SplineError> {
    let (t, cols, dt) = pad_and_resample(times, columns, CMC_PADDING)?;
    let cols = cols.iter().map(|c| lowpass_fir(dt, CMC_FILTER_ORDER, cutoff_hz, c)).collect();
    Ok((t, cols))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_a_constant_and_removes_a_fast_sine() {
        let dt = 0.01;
        let slow: Vec<f64> = (0..400).map(|i| 2.0 + (2.0 * std::f64::consts::PI * 1.0 * i as f64 * dt).sin()).collect();
        let fast: Vec<f64> = (0..400).map(|i| 0.5 * (2.0 * std::f64::consts::PI * 30.0 * i as f64 * dt).sin()).collect();
        let mixed: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + b).collect();
        let out = lowpass_fir(dt, CMC_FILTER_ORDER, 6.0, &mixed);
        let worst = (60..340).map(|i| (out[i] - slow[i]).abs()).fold(0.0, f64::max);
        assert!(worst < 5e-3, "1 Hz kept and 30 Hz removed to {worst}");
        let flat = lowpass_fir(dt, CMC_FILTER_ORDER, 6.0, &[3.0; 200]);
        assert!(flat.iter().all(|x| (x - 3.0).abs() < 1e-12));
    }
}
