//! Comparison statistics: Pearson's correlation with its two-sided p-value (Student's t with
//! n − 2 degrees of freedom), RMS and maximum absolute errors.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Pearson's r between two equally long series and the two-sided p-value of r ≠ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Correlation {
    /// Correlation coefficient.
    pub r: f64,
    /// Two-sided p-value.
    pub p: f64,
    /// Number of pairs.
    pub n: usize,
}

/// Pearson's r and its p-value; `None` for fewer than 3 pairs, unequal lengths or a
/// constant series.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<Correlation> {
    let n = x.len();
    if n != y.len() || n < 3 {
        return None;
    }
    let (mx, my) = (x.iter().sum::<f64>() / n as f64, y.iter().sum::<f64>() / n as f64);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        return None;
    }
    let r = (sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0);
    let dof = (n - 2) as f64;
    let p = if r.abs() == 1.0 {
        0.0
    } else {
        let t = r * (dof / (1.0 - r * r)).sqrt();
        let dist = StudentsT::new(0.0, 1.0, dof).ok()?;
        2.0 * dist.sf(t.abs())
    };
    Some(Correlation { r, p, n })
}

/// Root-mean-square difference.
pub fn rms_error(x: &[f64], y: &[f64]) -> f64 {
    (x.iter().zip(y).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Largest absolute difference.
pub fn max_abs_error(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
}
