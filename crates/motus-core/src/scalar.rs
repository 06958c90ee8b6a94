//! The scalar every algorithm is generic over.
//!
//! `f64` for plain evaluation and [`num_dual::Dual64`] (or any first-order dual number over
//! `f64`) for forward-mode automatic differentiation: the same kernel code gives values and
//! exact directional derivatives.

use num_dual::DualNum;

/// A real scalar: `f64` or a dual number over `f64`.
pub trait Real:
    DualNum<Primitive = f64> + Copy + nalgebra::Scalar + std::ops::AddAssign + std::ops::SubAssign
{
    /// The constant `x` in this scalar type (derivative part zero).
    #[inline(always)]
    fn c(x: f64) -> Self {
        Self::from(x)
    }
    /// The value part, dropping any derivative.
    #[inline(always)]
    fn value(self) -> f64 {
        self.re()
    }
}

impl<T> Real for T where
    T: DualNum<Primitive = f64> + Copy + nalgebra::Scalar + std::ops::AddAssign + std::ops::SubAssign
{
}
