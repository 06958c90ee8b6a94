//! Butterworth filter design and zero-phase (forward-backward) filtering, with the same
//! conventions as SciPy's `signal.butter` and `signal.filtfilt`, so results agree with it.
//!
//! Design (Oppenheim & Schafer, *Discrete-Time Signal Processing*, §7.1): the analog
//! prototype's poles `pₖ = −exp(iπm/2N)`, `m = −N+1, −N+3, …, N−1`, are moved to the
//! prewarped band edges `ω = 2 f_s tan(π f / f_s)` (low-pass, high-pass or band-pass
//! transformation), then mapped by the bilinear transform `z = (2f_s + s)/(2f_s − s)`.
//!
//! Zero-phase filtering runs the filter forward and backward over the signal extended at
//! both ends by `3 · max(len(a), len(b))` samples of odd reflection
//! (`2 x₀ − x[k]`), each pass starting from the steady state for its first sample
//! (SciPy's `lfilter_zi`).

use num_complex::Complex64 as C;

/// Why a filter cannot be designed or applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FilterError {
    /// Order zero or above 12.
    #[error("filter order must be 1 to 12, got {0}")]
    Order(usize),
    /// A cut-off outside `(0, f_s/2)`, or band edges out of order.
    #[error("cut-off frequencies must lie between 0 and the Nyquist frequency {nyquist} Hz (in increasing order), got {got:?} Hz")]
    Cutoff {
        /// Nyquist frequency (Hz).
        nyquist: f64,
        /// The cut-offs given.
        got: Vec<f64>,
    },
    /// The signal is too short for the edge padding.
    #[error("the signal has {len} samples; zero-phase filtering of this order needs more than {needed}")]
    TooShort {
        /// Samples given.
        len: usize,
        /// Padding length.
        needed: usize,
    },
    /// A sample is NaN or infinite.
    #[error("sample {0} is not finite")]
    NotFinite(usize),
}

/// Which band a filter passes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    /// Frequencies below the cut-off (Hz).
    LowPass(f64),
    /// Frequencies above the cut-off (Hz).
    HighPass(f64),
    /// Frequencies between the two cut-offs (Hz).
    BandPass(f64, f64),
}

/// A digital IIR filter `a₀ y[n] = Σ bₖ x[n−k] − Σ_{k≥1} aₖ y[n−k]`, with `a₀ = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    /// Numerator coefficients.
    pub b: Vec<f64>,
    /// Denominator coefficients, `a[0] = 1`.
    pub a: Vec<f64>,
}

fn poly(roots: &[C]) -> Vec<C> {
    let mut c = vec![C::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![C::new(0.0, 0.0); c.len() + 1];
        for (k, ck) in c.iter().enumerate() {
            next[k] += ck;
            next[k + 1] -= ck * r;
        }
        c = next;
    }
    c
}

impl Filter {
    /// A Butterworth filter of `order` for signals sampled at `fs` Hz (band-pass filters
    /// have order `2 · order`, as in SciPy).
    pub fn butterworth(order: usize, band: Band, fs: f64) -> Result<Self, FilterError> {
        if order == 0 || order > 12 {
            return Err(FilterError::Order(order));
        }
        let nyquist = fs / 2.0;
        let edges = match band {
            Band::LowPass(f) | Band::HighPass(f) => vec![f],
            Band::BandPass(lo, hi) => vec![lo, hi],
        };
        if !fs.is_finite() || fs <= 0.0 || edges.iter().any(|f| !(*f > 0.0 && *f < nyquist)) || edges.windows(2).any(|w| w[0] >= w[1]) {
            return Err(FilterError::Cutoff { nyquist, got: edges });
        }
        let n = order as f64;
        let proto: Vec<C> = (0..order).map(|k| -(C::i() * std::f64::consts::PI * (-n + 1.0 + 2.0 * k as f64) / (2.0 * n)).exp()).collect();
        // Work in SciPy's normalized units (f_s = 2): ω = 4 tan(π f / f_s) after prewarping.
        let warp = |f: f64| 4.0 * (std::f64::consts::PI * f / fs).tan();
        let (zeros, poles, gain) = match band {
            Band::LowPass(f) => {
                let w = warp(f);
                (vec![], proto.iter().map(|p| p * w).collect::<Vec<_>>(), w.powi(order as i32))
            }
            Band::HighPass(f) => {
                let w = warp(f);
                let prod = proto.iter().fold(C::new(1.0, 0.0), |acc, p| acc * -p);
                (vec![C::new(0.0, 0.0); order], proto.iter().map(|p| w / p).collect(), (C::new(1.0, 0.0) / prod).re)
            }
            Band::BandPass(lo, hi) => {
                let (wl, wh) = (warp(lo), warp(hi));
                let (bw, w0) = (wh - wl, (wl * wh).sqrt());
                let mut poles = vec![];
                for p in &proto {
                    let pl = p * (bw / 2.0);
                    let d = (pl * pl - w0 * w0).sqrt();
                    poles.push(pl + d);
                }
                for p in &proto {
                    let pl = p * (bw / 2.0);
                    let d = (pl * pl - w0 * w0).sqrt();
                    poles.push(pl - d);
                }
                (vec![C::new(0.0, 0.0); order], poles, bw.powi(order as i32))
            }
        };
        let fs2 = 4.0;
        let zd: Vec<C> = zeros.iter().map(|z| (fs2 + z) / (fs2 - z)).chain(std::iter::repeat_n(C::new(-1.0, 0.0), poles.len() - zeros.len())).collect();
        let pd: Vec<C> = poles.iter().map(|p| (fs2 + p) / (fs2 - p)).collect();
        let num = zeros.iter().fold(C::new(1.0, 0.0), |acc, z| acc * (fs2 - z));
        let den = poles.iter().fold(C::new(1.0, 0.0), |acc, p| acc * (fs2 - p));
        let k = gain * (num / den).re;
        let b = poly(&zd).iter().map(|c| c.re * k).collect();
        let a = poly(&pd).iter().map(|c| c.re).collect();
        Ok(Self { b, a })
    }

    fn order(&self) -> usize {
        self.a.len().max(self.b.len()) - 1
    }

    /// The steady-state initial conditions for a unit step (SciPy's `lfilter_zi`).
    pub fn initial_state(&self) -> Vec<f64> {
        let n = self.order();
        let mut a = self.a.clone();
        let mut b = self.b.clone();
        a.resize(n + 1, 0.0);
        b.resize(n + 1, 0.0);
        // zi solves (I − Cᵀ) zi = b[1:] − a[1:] b₀, C the companion matrix of a: Gaussian
        // elimination with partial pivoting, as numpy's LU solve does (the explicit
        // recurrence loses digits for high orders).
        let mut m = vec![vec![0.0; n]; n];
        let mut rhs: Vec<f64> = (1..=n).map(|k| b[k] - a[k] * b[0]).collect();
        for i in 0..n {
            m[i][i] = 1.0;
            m[i][0] += a[i + 1];
            if i + 1 < n {
                m[i][i + 1] -= 1.0;
            }
        }
        for col in 0..n {
            let pivot = (col..n).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs())).unwrap_or(col);
            m.swap(col, pivot);
            rhs.swap(col, pivot);
            for row in col + 1..n {
                let f = m[row][col] / m[col][col];
                for k in col..n {
                    m[row][k] -= f * m[col][k];
                }
                rhs[row] -= f * rhs[col];
            }
        }
        let mut zi = vec![0.0; n];
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|k| m[i][k] * zi[k]).sum();
            zi[i] = (rhs[i] - s) / m[i][i];
        }
        zi
    }

    /// Filters `x` forward from state `zi` (transposed direct form II, like `lfilter`).
    fn run(&self, x: &[f64], mut zi: Vec<f64>, out: &mut Vec<f64>) {
        let n = self.order();
        let mut a = self.a.clone();
        let mut b = self.b.clone();
        a.resize(n + 1, 0.0);
        b.resize(n + 1, 0.0);
        out.clear();
        for &xi in x {
            let y = b[0] * xi + zi.first().copied().unwrap_or(0.0);
            for k in 0..n {
                let next = if k + 1 < n { zi[k + 1] } else { 0.0 };
                zi[k] = next + b[k + 1] * xi - a[k + 1] * y;
            }
            out.push(y);
        }
    }

    /// Zero-phase forward-backward filtering with odd edge padding (SciPy's `filtfilt`
    /// defaults).
    pub fn filtfilt(&self, x: &[f64]) -> Result<Vec<f64>, FilterError> {
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(FilterError::NotFinite(k));
        }
        let pad = 3 * self.a.len().max(self.b.len());
        if x.len() <= pad {
            return Err(FilterError::TooShort { len: x.len(), needed: pad });
        }
        let n = x.len();
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
        let zi = self.initial_state();
        let mut y = Vec::with_capacity(ext.len());
        self.run(&ext, zi.iter().map(|z| z * ext[0]).collect(), &mut y);
        y.reverse();
        let mut z = Vec::with_capacity(ext.len());
        self.run(&y, zi.iter().map(|v| v * y[0]).collect(), &mut z);
        z.reverse();
        Ok(z[pad..pad + n].to_vec())
    }
}
