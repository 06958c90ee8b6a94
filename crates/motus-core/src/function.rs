//! Scalar functions of one coordinate that drive the axes of a custom joint, as OpenSim's
//! `SpatialTransform` does: constant, linear, natural cubic spline, polynomial, multiplier.
//!
//! Each function gives its value and first and second derivatives, which the custom joint's
//! motion subspace and bias acceleration need.

use crate::scalar::Real;

/// Why a function definition is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FunctionError {
    /// A spline needs at least two knots.
    #[error("a spline needs at least 2 points, got {0}")]
    TooFewPoints(usize),
    /// `x` and `y` have different lengths.
    #[error("spline x has {x} values but y has {y}")]
    LengthMismatch {
        /// Number of abscissae.
        x: usize,
        /// Number of ordinates.
        y: usize,
    },
    /// Knots must be strictly increasing.
    #[error("spline x values must be strictly increasing (x[{index}] = {value} is not above the previous one)")]
    Unsorted {
        /// Index of the offending knot.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A coefficient or knot is NaN or infinite.
    #[error("function values must be finite")]
    NotFinite,
    /// A polynomial needs at least one coefficient.
    #[error("a polynomial needs at least one coefficient")]
    EmptyPolynomial,
}

/// A piecewise cubic `s = yₖ + t(bₖ + t(cₖ + t dₖ))`, `t = x − xₖ` on `[xₖ, xₖ₊₁]`, continued
/// linearly beyond the knots with the end slopes `b₀` and `bₙ₋₁`.
#[derive(Debug, Clone, PartialEq)]
struct PiecewiseCubic {
    x: Vec<f64>,
    y: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

impl PiecewiseCubic {
    fn eval<T: Real>(&self, t: T) -> (T, T, T) {
        let n = self.x.len();
        let tv = t.value();
        if tv.is_nan() {
            return (t, t, t);
        }
        if tv < self.x[0] {
            return (T::c(self.y[0]) + (t - T::c(self.x[0])) * self.b[0], T::c(self.b[0]), T::zero());
        }
        if tv > self.x[n - 1] {
            return (T::c(self.y[n - 1]) + (t - T::c(self.x[n - 1])) * self.b[n - 1], T::c(self.b[n - 1]), T::zero());
        }
        let k = match self.x.binary_search_by(|v| v.total_cmp(&tv)) {
            Ok(k) => k.min(n - 2),
            Err(k) => k - 1,
        };
        let dx = t - T::c(self.x[k]);
        let (b, c, d) = (self.b[k], self.c[k], self.d[k]);
        let value = dx * (dx * (dx * d + c) + b) + self.y[k];
        let d1 = dx * (dx * (3.0 * d) + 2.0 * c) + b;
        let d2 = dx * (6.0 * d) + 2.0 * c;
        (value, d1, d2)
    }
}

/// A natural cubic spline through `(x_i, y_i)`: second derivative zero at both ends,
/// extrapolated linearly beyond the knots.
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalCubicSpline(PiecewiseCubic);

impl NaturalCubicSpline {
    /// Fits the spline: the knot second derivatives `mᵢ` solve the tridiagonal system
    /// `hᵢ₋₁mᵢ₋₁ + 2(hᵢ₋₁ + hᵢ)mᵢ + hᵢmᵢ₊₁ = 6(δᵢ − δᵢ₋₁)` with `m₀ = mₙ₋₁ = 0` (Thomas
    /// algorithm); then `bₖ = δₖ − hₖ(2mₖ + mₖ₊₁)/6`, `cₖ = mₖ/2`, `dₖ = (mₖ₊₁ − mₖ)/(6hₖ)`.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        check_knots(&x, &y)?;
        let n = x.len();
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let mut m = vec![0.0; n];
        if n > 2 {
            let k = n - 2;
            let mut diag: Vec<f64> = (1..n - 1).map(|i| 2.0 * (h[i - 1] + h[i])).collect();
            let mut rhs: Vec<f64> = (1..n - 1).map(|i| 6.0 * (delta[i] - delta[i - 1])).collect();
            for j in 1..k {
                let w = h[j] / diag[j - 1];
                diag[j] -= w * h[j];
                rhs[j] -= w * rhs[j - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for j in (0..k - 1).rev() {
                m[j + 1] = (rhs[j] - h[j + 1] * m[j + 2]) / diag[j];
            }
        }
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        for i in 0..n - 1 {
            b[i] = delta[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0;
            c[i] = m[i] / 2.0;
            d[i] = (m[i + 1] - m[i]) / (6.0 * h[i]);
        }
        b[n - 1] = delta[n - 2] + h[n - 2] * (m[n - 2] + 2.0 * m[n - 1]) / 6.0;
        Ok(Self(PiecewiseCubic { x, y, b, c, d }))
    }
}

/// Knot accessors and evaluation shared by the spline types wrapping a [`PiecewiseCubic`].
macro_rules! impl_spline_access {
    ($t:ident) => {
        impl $t {
            /// Knot abscissae.
            pub fn x(&self) -> &[f64] {
                &self.0.x
            }
            /// Knot ordinates.
            pub fn y(&self) -> &[f64] {
                &self.0.y
            }
            /// Value and first two derivatives at `t`.
            pub fn eval<T: Real>(&self, t: T) -> (T, T, T) {
                self.0.eval(t)
            }
        }
    };
}
impl_spline_access!(NaturalCubicSpline);
impl_spline_access!(FmmSpline);

/// The cubic spline of Forsythe, Malcolm & Moler (*Computer Methods for Mathematical
/// Computations*, 1977, routine SPLINE), which OpenSim calls `SimmSpline`: the end conditions
/// match the third derivative of the cubic through the first (last) four knots, estimated by
/// divided differences; two knots give a line, three a parabola-like spline with zero-RHS end
/// rows. Beyond the knots it continues linearly with the end slopes.
///
/// With `hᵢ = xᵢ₊₁ − xᵢ`, `δᵢ = (yᵢ₊₁ − yᵢ)/hᵢ`, the unknowns `σᵢ` solve
/// `hᵢ₋₁σᵢ₋₁ + 2(hᵢ₋₁ + hᵢ)σᵢ + hᵢσᵢ₊₁ = δᵢ − δᵢ₋₁` inside, `−h₀σ₀ + h₀σ₁ = h₀²Δ³₀` and
/// `hₙ₋₂σₙ₋₂ − hₙ₋₂σₙ₋₁ = −hₙ₋₂²Δ³ₙ₋₄` at the ends; then on `[xₖ, xₖ₊₁]`
/// `s = yₖ + t(bₖ + t(cₖ + t dₖ))`, `t = x − xₖ`, with `bₖ = δₖ − hₖ(σₖ₊₁ + 2σₖ)`, `cₖ = 3σₖ`,
/// `dₖ = (σₖ₊₁ − σₖ)/hₖ`.
#[derive(Debug, Clone, PartialEq)]
pub struct FmmSpline(PiecewiseCubic);

impl FmmSpline {
    /// Fits the spline.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        check_knots(&x, &y)?;
        let n = x.len();
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        if n == 2 {
            return Ok(Self(PiecewiseCubic { b: vec![delta[0]; 2], c: vec![0.0; 2], d: vec![0.0; 2], x, y }));
        }
        let mut diag = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        diag[0] = -h[0];
        diag[n - 1] = -h[n - 2];
        for i in 1..n - 1 {
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            rhs[i] = delta[i] - delta[i - 1];
        }
        if n > 3 {
            let second = |i: usize| (delta[i + 1] - delta[i]) / (x[i + 2] - x[i]);
            rhs[0] = h[0] * h[0] * (second(1) - second(0)) / (x[3] - x[0]);
            rhs[n - 1] = -h[n - 2] * h[n - 2] * (second(n - 3) - second(n - 4)) / (x[n - 1] - x[n - 4]);
        }
        // Symmetric tridiagonal system, off-diagonal h[i] between rows i and i + 1.
        for i in 1..n {
            let t = h[i - 1] / diag[i - 1];
            diag[i] -= t * h[i - 1];
            rhs[i] -= t * rhs[i - 1];
        }
        let mut sigma = vec![0.0; n];
        sigma[n - 1] = rhs[n - 1] / diag[n - 1];
        for i in (0..n - 1).rev() {
            sigma[i] = (rhs[i] - h[i] * sigma[i + 1]) / diag[i];
        }
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        for i in 0..n - 1 {
            b[i] = delta[i] - h[i] * (sigma[i + 1] + 2.0 * sigma[i]);
            d[i] = (sigma[i + 1] - sigma[i]) / h[i];
            c[i] = 3.0 * sigma[i];
        }
        b[n - 1] = delta[n - 2] + h[n - 2] * (sigma[n - 2] + 2.0 * sigma[n - 1]);
        c[n - 1] = 3.0 * sigma[n - 1];
        d[n - 1] = d[n - 2];
        Ok(Self(PiecewiseCubic { x, y, b, c, d }))
    }
}

fn check_knots(x: &[f64], y: &[f64]) -> Result<(), FunctionError> {
    if x.len() != y.len() {
        return Err(FunctionError::LengthMismatch { x: x.len(), y: y.len() });
    }
    if x.len() < 2 {
        return Err(FunctionError::TooFewPoints(x.len()));
    }
    if x.iter().chain(y.iter()).any(|v| !v.is_finite()) {
        return Err(FunctionError::NotFinite);
    }
    for i in 1..x.len() {
        if x[i] <= x[i - 1] {
            return Err(FunctionError::Unsorted { index: i, value: x[i] });
        }
    }
    Ok(())
}

/// A function of one coordinate.
#[derive(Debug, Clone, PartialEq)]
pub enum Function {
    /// `f(x) = value`.
    Constant(f64),
    /// `f(x) = slope · x + intercept`.
    Linear {
        /// Slope.
        slope: f64,
        /// Value at zero.
        intercept: f64,
    },
    /// A natural cubic spline.
    NaturalCubicSpline(NaturalCubicSpline),
    /// The Forsythe-Malcolm-Moler spline (OpenSim's `SimmSpline`).
    FmmSpline(FmmSpline),
    /// `f(x) = Σ c_k x^(n-1-k)`, coefficients from the highest power down (OpenSim's order).
    Polynomial(Vec<f64>),
    /// `f(x) = scale · g(x)`.
    Multiplier {
        /// The factor.
        scale: f64,
        /// The scaled function.
        function: Box<Function>,
    },
}

impl Function {
    /// The identity `f(x) = x`.
    pub fn identity() -> Self {
        Function::Linear { slope: 1.0, intercept: 0.0 }
    }
    /// Checks coefficients.
    pub fn validate(&self) -> Result<(), FunctionError> {
        match self {
            Function::Constant(v) if !v.is_finite() => Err(FunctionError::NotFinite),
            Function::Linear { slope, intercept } if !(slope.is_finite() && intercept.is_finite()) => {
                Err(FunctionError::NotFinite)
            }
            Function::Polynomial(c) if c.is_empty() => Err(FunctionError::EmptyPolynomial),
            Function::Polynomial(c) if c.iter().any(|v| !v.is_finite()) => Err(FunctionError::NotFinite),
            Function::Multiplier { scale, function } => {
                if !scale.is_finite() {
                    return Err(FunctionError::NotFinite);
                }
                function.validate()
            }
            _ => Ok(()),
        }
    }
    /// True when the function ignores its argument.
    pub fn is_constant(&self) -> bool {
        match self {
            Function::Constant(_) => true,
            Function::Polynomial(c) => c.len() <= 1,
            Function::Multiplier { scale, function } => *scale == 0.0 || function.is_constant(),
            _ => false,
        }
    }
    /// Value, first and second derivative at `x`.
    pub fn eval<T: Real>(&self, x: T) -> (T, T, T) {
        match self {
            Function::Constant(v) => (T::c(*v), T::zero(), T::zero()),
            Function::Linear { slope, intercept } => (x * *slope + *intercept, T::c(*slope), T::zero()),
            Function::NaturalCubicSpline(s) => s.eval(x),
            Function::FmmSpline(s) => s.eval(x),
            Function::Polynomial(c) => {
                let (mut p, mut d1, mut d2) = (T::zero(), T::zero(), T::zero());
                for &ck in c {
                    d2 = d2 * x + d1 * 2.0;
                    d1 = d1 * x + p;
                    p = p * x + ck;
                }
                (p, d1, d2)
            }
            Function::Multiplier { scale, function } => {
                let (v, d1, d2) = function.eval(x);
                (v * *scale, d1 * *scale, d2 * *scale)
            }
        }
    }
}
