//! Desired coordinate trajectories: value, velocity and acceleration at any time.

/// A desired trajectory for every velocity index of a model.
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// Hold these values.
    Constant(Vec<f64>),
    /// From `from` to `to` in `duration` seconds starting at `start`, along the minimum-jerk
    /// profile `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` (Flash & Hogan 1985), held before and after.
    MinimumJerk {
        /// Start values.
        from: Vec<f64>,
        /// End values.
        to: Vec<f64>,
        /// Start time (s).
        start: f64,
        /// Duration (s).
        duration: f64,
    },
    /// Samples `values[k][j]` of coordinate `j` at `times[k]`, played with time scale `s`
    /// (the sample at `t` is the recording's at `t / s`, so every event keeps its relative
    /// timing) and amplitude scale `a` about the first sample; linear interpolation, finite
    /// differences for velocity and acceleration.
    Sampled {
        /// Sample times (s), increasing.
        times: Vec<f64>,
        /// Values per sample, one per coordinate.
        values: Vec<Vec<f64>>,
        /// Time scale `s` (> 0).
        time_scale: f64,
        /// Amplitude scale `a`.
        amplitude: f64,
    },
}

impl Reference {
    /// Desired `(q_d, q̇_d, q̈_d)` of every coordinate at `t`.
    pub fn at(&self, t: f64, q: &mut [f64], v: &mut [f64], a: &mut [f64]) {
        match self {
            Reference::Constant(c) => {
                q.copy_from_slice(c);
                v.fill(0.0);
                a.fill(0.0);
            }
            Reference::MinimumJerk { from, to, start, duration } => {
                let tau = ((t - start) / duration).clamp(0.0, 1.0);
                let inside = t > *start && t < start + duration;
                let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
                let ds = if inside { 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / duration } else { 0.0 };
                let dds = if inside { 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (duration * duration) } else { 0.0 };
                for j in 0..q.len() {
                    let d = to[j] - from[j];
                    q[j] = from[j] + d * s;
                    v[j] = d * ds;
                    a[j] = d * dds;
                }
            }
            Reference::Sampled { times, values, time_scale, amplitude } => {
                let n = times.len();
                let at = |x: f64, j: usize| -> f64 {
                    let x = x.clamp(times[0], times[n - 1]);
                    let i = times.partition_point(|&s| s <= x).clamp(1, n - 1);
                    let w = (x - times[i - 1]) / (times[i] - times[i - 1]);
                    let raw = values[i - 1][j] * (1.0 - w) + values[i][j] * w;
                    values[0][j] + amplitude * (raw - values[0][j])
                };
                let tr = t / time_scale;
                let h = if n > 1 { (times[n - 1] - times[0]) / (n - 1) as f64 } else { 1.0 };
                for j in 0..q.len() {
                    q[j] = at(tr, j);
                    let (p, m) = (at(tr + h, j), at(tr - h, j));
                    v[j] = (p - m) / (2.0 * h * time_scale);
                    a[j] = (p - 2.0 * q[j] + m) / (h * h * time_scale * time_scale);
                }
            }
        }
    }
}
