//! The natural quintic interpolating spline: C⁴ piecewise quintic through every sample with
//! `f‴ = f⁗ = 0` at both ends, the minimizer of `∫ (f‴)²` among interpolants (Schoenberg
//! 1964). It is what Woltring's GCVSPL returns at zero error variance (OpenSim's
//! `GCVSpline` of degree 5, used to resample and differentiate coordinates) and SciPy's
//! `make_interp_spline(k=5, bc_type="natural")`.
//!
//! Each interval is a quintic Hermite polynomial in the knot values, slopes `dₖ` and second
//! derivatives `cₖ`; continuity of `f‴` and `f⁗` at interior knots and the natural end
//! conditions give `2n` linear equations for them.


/// Why a spline cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplineError {
    /// Fewer than three samples, or lengths differ.
    #[error("a quintic spline needs at least 3 samples with as many times as values (got {times} times, {values} values)")]
    Size {
        /// Times given.
        times: usize,
        /// Values given.
        values: usize,
    },
    /// Times not strictly increasing or not finite.
    #[error("sample times must be finite and strictly increasing (at index {0})")]
    Unsorted(usize),
    /// The interpolation equations are singular (sample times too close for the precision).
    #[error("the spline equations are singular; sample times are too close together")]
    Singular,
}

/// A natural quintic interpolating spline.
#[derive(Debug, Clone, PartialEq)]
pub struct QuinticSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    d: Vec<f64>,
    c: Vec<f64>,
}

impl QuinticSpline {
    /// The natural quintic spline through `(x, y)`.
    pub fn natural(x: &[f64], y: &[f64]) -> Result<Self, SplineError> {
        let n = x.len();
        if n < 3 || y.len() != n {
            return Err(SplineError::Size { times: n, values: y.len() });
        }
        if let Some(k) = (1..n).find(|&k| x[k] <= x[k - 1] || !x[k].is_finite() || !x[k - 1].is_finite()) {
            return Err(SplineError::Unsorted(k));
        }
        let mut a = Banded::zeros(2 * n);
        let mut b = vec![0.0; 2 * n];
        // Rows of f‴ and f⁗ at the left (`at_end = false`) or right end of interval i, with
        // unknowns ordered (d₀, c₀, d₁, c₁, …).
        let third = |i: usize, right: bool| -> ([f64; 4], f64) {
            let h = x[i + 1] - x[i];
            let (h2, h3) = (h * h, h * h * h);
            let dy = 60.0 * (y[i + 1] - y[i]) / h3;
            if right {
                ([-24.0 / h2, -3.0 / h, -36.0 / h2, 9.0 / h], dy)
            } else {
                ([-36.0 / h2, -9.0 / h, -24.0 / h2, 3.0 / h], dy)
            }
        };
        let fourth = |i: usize, right: bool| -> ([f64; 4], f64) {
            let h = x[i + 1] - x[i];
            let (h3, h4) = (h * h * h, h * h * h * h);
            let dy = 360.0 * (y[i + 1] - y[i]) / h4;
            if right {
                ([-168.0 / h3, -24.0 / (h * h), -192.0 / h3, 36.0 / (h * h)], dy)
            } else {
                ([192.0 / h3, 36.0 / (h * h), 168.0 / h3, -24.0 / (h * h)], -dy)
            }
        };
        // f = coef · (dᵢ, cᵢ, dᵢ₊₁, cᵢ₊₁) + constant; each equation is lhs − rhs = 0.
        let mut row = 0;
        let put = |row: usize, i: usize, coef: [f64; 4], sign: f64, a: &mut Banded| {
            for (k, v) in coef.iter().enumerate() {
                *a.at(row, 2 * i + k) += sign * v;
            }
        };
        for (f, eq) in [(third(0, false), 0), (fourth(0, false), 1)] {
            put(row + eq, 0, f.0, 1.0, &mut a);
            b[row + eq] = -f.1;
        }
        row += 2;
        for k in 1..n - 1 {
            let (l3, r3) = (third(k - 1, true), third(k, false));
            put(row, k - 1, l3.0, 1.0, &mut a);
            put(row, k, r3.0, -1.0, &mut a);
            b[row] = r3.1 - l3.1;
            let (l4, r4) = (fourth(k - 1, true), fourth(k, false));
            put(row + 1, k - 1, l4.0, 1.0, &mut a);
            put(row + 1, k, r4.0, -1.0, &mut a);
            b[row + 1] = r4.1 - l4.1;
            row += 2;
        }
        for (f, eq) in [(third(n - 2, true), 0), (fourth(n - 2, true), 1)] {
            put(row + eq, n - 2, f.0, 1.0, &mut a);
            b[row + eq] = -f.1;
        }
        let z = a.solve(b).ok_or(SplineError::Singular)?;
        Ok(Self { x: x.to_vec(), y: y.to_vec(), d: (0..n).map(|k| z[2 * k]).collect(), c: (0..n).map(|k| z[2 * k + 1]).collect() })
    }

    /// Value, first and second derivatives at `t` (inside the samples; the end polynomials
    /// continue beyond them).
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let n = self.x.len();
        let i = self.x.partition_point(|&v| v <= t).saturating_sub(1).min(n - 2);
        let h = self.x[i + 1] - self.x[i];
        let s = (t - self.x[i]) / h;
        let (y0, y1) = (self.y[i], self.y[i + 1]);
        let (d0, d1) = (self.d[i] * h, self.d[i + 1] * h);
        let (c0, c1) = (self.c[i] * h * h, self.c[i + 1] * h * h);
        // p(s) = Σ aₖ sᵏ from the Hermite conditions
        let a3 = -1.5 * c0 + 0.5 * c1 - 6.0 * d0 - 4.0 * d1 - 10.0 * y0 + 10.0 * y1;
        let a4 = 1.5 * c0 - c1 + 8.0 * d0 + 7.0 * d1 + 15.0 * y0 - 15.0 * y1;
        let a5 = -0.5 * c0 + 0.5 * c1 - 3.0 * d0 - 3.0 * d1 - 6.0 * y0 + 6.0 * y1;
        let (a0, a1, a2) = (y0, d0, 0.5 * c0);
        let p = a0 + s * (a1 + s * (a2 + s * (a3 + s * (a4 + s * a5))));
        let dp = a1 + s * (2.0 * a2 + s * (3.0 * a3 + s * (4.0 * a4 + s * 5.0 * a5)));
        let ddp = 2.0 * a2 + s * (6.0 * a3 + s * (12.0 * a4 + s * 20.0 * a5));
        (p, dp / h, ddp / (h * h))
    }
}

/// The spline equations: row `r` has nonzeros in columns `r − 3 ..= r + 3`; `KL = KU = 3`.
const KL: usize = 3;
const KU: usize = 3;
const WIDTH: usize = 2 * KL + KU + 1;

/// A square band matrix stored by rows, with room for the fill-in of partial pivoting
/// (Golub & Van Loan 2013, §4.3.5, band Gaussian elimination with row interchanges).
struct Banded {
    rows: Vec<[f64; WIDTH]>,
}

impl Banded {
    fn zeros(n: usize) -> Self {
        Self { rows: vec![[0.0; WIDTH]; n] }
    }

    fn at(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.rows[i][j + KL - i]
    }

    fn get(&self, i: usize, j: usize) -> f64 {
        self.rows[i][j + KL - i]
    }

    /// Solves `A x = b` in place of `b`; `None` on a zero pivot.
    fn solve(mut self, mut b: Vec<f64>) -> Option<Vec<f64>> {
        let n = self.rows.len();
        for k in 0..n {
            let last_row = (k + KL).min(n - 1);
            let last_col = (k + KL + KU).min(n - 1);
            let p = (k..=last_row).max_by(|&i, &j| self.get(i, k).abs().total_cmp(&self.get(j, k).abs()))?;
            let pivot = self.get(p, k);
            if pivot == 0.0 || !pivot.is_finite() {
                return None;
            }
            if p != k {
                for j in k..=last_col {
                    let (u, v) = (self.get(k, j), self.get(p, j));
                    *self.at(k, j) = v;
                    *self.at(p, j) = u;
                }
                b.swap(k, p);
            }
            for i in k + 1..=last_row {
                let l = self.get(i, k) / pivot;
                if l != 0.0 {
                    for j in k + 1..=last_col {
                        let u = self.get(k, j);
                        *self.at(i, j) -= l * u;
                    }
                    b[i] -= l * b[k];
                }
            }
        }
        for k in (0..n).rev() {
            let last_col = (k + KL + KU).min(n - 1);
            let s: f64 = (k + 1..=last_col).map(|j| self.get(k, j) * b[j]).sum();
            b[k] = (b[k] - s) / self.get(k, k);
        }
        Some(b)
    }
}
