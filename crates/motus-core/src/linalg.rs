//! Small dense factorizations generic over the scalar, working in place without allocation.

use crate::scalar::Real;
use nalgebra::DMatrix;

/// Inverts in place the symmetric positive-definite `n × n` matrix stored row-major in the
/// top-left corner of a 6 × 6 block. Returns `false` when a pivot is not positive. Up to 3 × 3
/// the inverse is the adjugate over the determinant, positive definiteness checked on the
/// leading principal minors (Sylvester's criterion); above, by Cholesky factors.
pub fn invert_spd_small<T: Real>(d: &mut [T; 36], n: usize) -> bool {
    let positive = |x: T| x.value() > 0.0 && x.value().is_finite();
    match n {
        0 => return true,
        1 => {
            if !positive(d[0]) {
                return false;
            }
            d[0] = T::one() / d[0];
            return true;
        }
        2 => {
            let (a, b, c) = (d[0], d[1], d[7]);
            let det = a * c - b * b;
            if !positive(a) || !positive(det) {
                return false;
            }
            let r = T::one() / det;
            d[0] = c * r;
            d[1] = -b * r;
            d[6] = -b * r;
            d[7] = a * r;
            return true;
        }
        3 => {
            let (a, b, c, e, f, i) = (d[0], d[1], d[2], d[7], d[8], d[14]);
            let (ca, cb, cc) = (e * i - f * f, c * f - b * i, b * f - c * e);
            let minor = a * e - b * b;
            let det = a * ca + b * cb + c * cc;
            if !positive(a) || !positive(minor) || !positive(det) {
                return false;
            }
            let r = T::one() / det;
            let (ce, cf) = (a * i - c * c, b * c - a * f);
            for (k, x) in [(0, ca), (1, cb), (2, cc), (7, ce), (8, cf), (14, minor)] {
                d[k] = x * r;
            }
            d[6] = d[1];
            d[12] = d[2];
            d[13] = d[8];
            return true;
        }
        _ => {}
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

/// Sparse `M = Lᵀ D L` factorization of a joint-space inertia matrix (Featherstone 2008,
/// table 6.3): `L` is unit lower triangular with the branch-induced sparsity of `M`, so no
/// fill-in occurs. `parent[k]` is the previous dof of `k` on its path to ground
/// ([`Model::dof_parent`](crate::Model::dof_parent)). On return the lower triangle holds `L`
/// below the diagonal and `D` on it. Returns the failing dof when a pivot is not positive.
pub fn ltdl_in_place<T: Real>(h: &mut DMatrix<T>, parent: &[Option<usize>]) -> Result<(), usize> {
    let n = h.nrows();
    for k in (0..n).rev() {
        let hkk = h[(k, k)];
        if hkk.value() <= 0.0 || !hkk.value().is_finite() {
            return Err(k);
        }
        let mut i = parent[k];
        while let Some(ii) = i {
            let a = h[(k, ii)] / hkk;
            let mut j = Some(ii);
            while let Some(jj) = j {
                let v = h[(k, jj)];
                h[(ii, jj)] -= a * v;
                j = parent[jj];
            }
            h[(k, ii)] = a;
            i = parent[ii];
        }
    }
    Ok(())
}

/// Solves `M x = b` in place with the factor from [`ltdl_in_place`], in O(n·depth).
pub fn ltdl_solve_in_place<T: Real>(h: &DMatrix<T>, parent: &[Option<usize>], b: &mut [T]) {
    let n = h.nrows();
    for k in (0..n).rev() {
        let yk = b[k];
        let mut i = parent[k];
        while let Some(ii) = i {
            b[ii] -= h[(k, ii)] * yk;
            i = parent[ii];
        }
    }
    for k in 0..n {
        b[k] /= h[(k, k)];
    }
    for k in 0..n {
        let mut x = b[k];
        let mut i = parent[k];
        while let Some(ii) = i {
            x -= h[(k, ii)] * b[ii];
            i = parent[ii];
        }
        b[k] = x;
    }
}

/// Solves `M X = B` in place for a block of right-hand sides with the factor from
/// [`ltdl_in_place`]. `b` is row-major, `nrows = nv` rows of `ncols` entries, so each
/// elimination step is one contiguous, vectorizable row update. On x86-64 processors with
/// AVX2 and FMA (detected at run time) the same loops are compiled for those instructions.
pub fn ltdl_solve_rows_in_place(h: &DMatrix<f64>, parent: &[Option<usize>], b: &mut [f64], ncols: usize) {
    debug_assert_eq!(b.len(), h.nrows() * ncols);
    solve_rows_dispatch(h, parent, b, ncols, &|_| 0..ncols);
}

/// `M⁻¹` (row-major, `nv × nv`, written to `out`) from the factor of [`ltdl_in_place`].
/// The first, backward half of the solve of `M X = I` keeps row `k` nonzero only in the
/// columns of `k`'s subtree (`k .. subtree_end[k]`, contiguous for depth-first dof order), so
/// it runs on those columns only.
pub fn ltdl_inverse_rows(h: &DMatrix<f64>, parent: &[Option<usize>], subtree_end: &[usize], out: &mut [f64]) {
    let n = h.nrows();
    debug_assert_eq!(out.len(), n * n);
    out.fill(0.0);
    for k in 0..n {
        out[k * n + k] = 1.0;
    }
    solve_rows_dispatch(h, parent, out, n, &|k| k..subtree_end[k]);
}

/// Columns of row `k` that can be nonzero during the backward half of a solve.
type BackwardColumns<'a> = dyn Fn(usize) -> std::ops::Range<usize> + 'a;

fn solve_rows_dispatch(h: &DMatrix<f64>, parent: &[Option<usize>], b: &mut [f64], ncols: usize, backward: &BackwardColumns) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
            #[allow(unsafe_code)]
            // SAFETY: the CPU supports AVX2 and FMA, checked just above.
            unsafe {
                solve_rows_avx2(h, parent, b, ncols, backward)
            };
            return;
        }
    }
    solve_rows(h, parent, b, ncols, backward);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn solve_rows_avx2(h: &DMatrix<f64>, parent: &[Option<usize>], b: &mut [f64], ncols: usize, backward: &BackwardColumns) {
    solve_rows(h, parent, b, ncols, backward);
}

/// `row[dst][cols] −= alpha · row[src][cols]` on a row-major block.
#[inline(always)]
fn row_axpy(b: &mut [f64], ncols: usize, dst: usize, src: usize, cols: std::ops::Range<usize>, alpha: f64) {
    let (d, s) = if dst < src {
        let (lo, hi) = b.split_at_mut(src * ncols);
        (&mut lo[dst * ncols..(dst + 1) * ncols], &hi[..ncols])
    } else {
        let (lo, hi) = b.split_at_mut(dst * ncols);
        (&mut hi[..ncols], &lo[src * ncols..(src + 1) * ncols])
    };
    for (x, y) in d[cols.clone()].iter_mut().zip(&s[cols]) {
        *x -= alpha * y;
    }
}

#[inline(always)]
fn solve_rows(h: &DMatrix<f64>, parent: &[Option<usize>], b: &mut [f64], ncols: usize, backward: &BackwardColumns) {
    let n = h.nrows();
    for k in (0..n).rev() {
        let cols = backward(k);
        let mut i = parent[k];
        while let Some(ii) = i {
            row_axpy(b, ncols, ii, k, cols.clone(), h[(k, ii)]);
            i = parent[ii];
        }
    }
    for k in 0..n {
        let d = 1.0 / h[(k, k)];
        for x in &mut b[k * ncols..(k + 1) * ncols] {
            *x *= d;
        }
    }
    for k in 0..n {
        let mut i = parent[k];
        while let Some(ii) = i {
            row_axpy(b, ncols, k, ii, 0..ncols, h[(k, ii)]);
            i = parent[ii];
        }
    }
}
