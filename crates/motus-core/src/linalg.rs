//! Small dense factorizations generic over the scalar, working in place without allocation.

use crate::scalar::Real;
use nalgebra::{DMatrix, DVector};

/// Inverts in place the symmetric positive-definite `n × n` matrix stored row-major in the
/// top-left corner of a 6 × 6 block. Returns `false` when a pivot is not positive.
pub fn invert_spd_small<T: Real>(d: &mut [T; 36], n: usize) -> bool {
    if n == 0 {
        return true;
    }
    if n == 1 {
        if d[0].value() <= 0.0 || !d[0].value().is_finite() {
            return false;
        }
        d[0] = T::one() / d[0];
        return true;
    }
    let mut l = [T::zero(); 36];
    for j in 0..n {
        let mut s = d[j * 6 + j];
        for k in 0..j {
            s -= l[j * 6 + k] * l[j * 6 + k];
        }
        if s.value() <= 0.0 || !s.value().is_finite() {
            return false;
        }
        let ljj = s.sqrt();
        l[j * 6 + j] = ljj;
        for i in j + 1..n {
            let mut s = d[i * 6 + j];
            for k in 0..j {
                s -= l[i * 6 + k] * l[j * 6 + k];
            }
            l[i * 6 + j] = s / ljj;
        }
    }
    let mut linv = [T::zero(); 36];
    for j in 0..n {
        linv[j * 6 + j] = T::one() / l[j * 6 + j];
        for i in j + 1..n {
            let mut s = T::zero();
            for k in j..i {
                s -= l[i * 6 + k] * linv[k * 6 + j];
            }
            linv[i * 6 + j] = s / l[i * 6 + i];
        }
    }
    for i in 0..n {
        for j in 0..=i {
            let mut s = T::zero();
            for k in i..n {
                s += linv[k * 6 + i] * linv[k * 6 + j];
            }
            d[i * 6 + j] = s;
            d[j * 6 + i] = s;
        }
    }
    true
}

/// In-place Cholesky factorization `A = L Lᵀ` of a symmetric positive-definite matrix (lower
/// triangle used and overwritten). Returns the index of the first non-positive pivot on failure.
pub fn cholesky_in_place<T: Real>(a: &mut DMatrix<T>) -> Result<(), usize> {
    let n = a.nrows();
    for j in 0..n {
        let mut s = a[(j, j)];
        for k in 0..j {
            s -= a[(j, k)] * a[(j, k)];
        }
        if s.value() <= 0.0 || !s.value().is_finite() {
            return Err(j);
        }
        let ljj = s.sqrt();
        a[(j, j)] = ljj;
        for i in j + 1..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / ljj;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place given the factor from [`cholesky_in_place`].
pub fn cholesky_solve_in_place<T: Real>(l: &DMatrix<T>, b: &mut DVector<T>) {
    let n = l.nrows();
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[(i, k)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[(k, i)] * b[k];
        }
        b[i] = s / l[(i, i)];
    }
}
