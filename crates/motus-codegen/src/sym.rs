//! [`Sym`] as the scalar of the generic algorithms (`motus_core::Real`): arithmetic writes
//! tape nodes; reading a value (comparisons, `re()`) returns the sample value and is
//! recorded; operations without a node (remainders, special functions) are recorded as
//! unsupported.

use crate::tape::{Op, Sym};
use num_dual::{DualNum, DualStruct, Mappable};
use std::cmp::Ordering;
use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign};

macro_rules! binary {
    ($trait:ident, $method:ident, $assign_trait:ident, $assign:ident, $op:expr) => {
        impl $trait for Sym {
            type Output = Sym;
            fn $method(self, rhs: Sym) -> Sym {
                Sym::binary($op, self, rhs)
            }
        }
        impl<'r> $trait<&'r Sym> for Sym {
            type Output = Sym;
            fn $method(self, rhs: &'r Sym) -> Sym {
                Sym::binary($op, self, *rhs)
            }
        }
        impl $trait<f64> for Sym {
            type Output = Sym;
            fn $method(self, rhs: f64) -> Sym {
                Sym::binary($op, self, Sym::constant(rhs))
            }
        }
        impl $assign_trait for Sym {
            fn $assign(&mut self, rhs: Sym) {
                *self = Sym::binary($op, *self, rhs);
            }
        }
        impl $assign_trait<f64> for Sym {
            fn $assign(&mut self, rhs: f64) {
                *self = Sym::binary($op, *self, Sym::constant(rhs));
            }
        }
    };
}

binary!(Add, add, AddAssign, add_assign, Op::Add);
binary!(Sub, sub, SubAssign, sub_assign, Op::Sub);
binary!(Mul, mul, MulAssign, mul_assign, Op::Mul);
binary!(Div, div, DivAssign, div_assign, Op::Div);

impl Rem for Sym {
    type Output = Sym;
    fn rem(self, _: Sym) -> Sym {
        Sym::unsupported("remainder")
    }
}
impl<'r> Rem<&'r Sym> for Sym {
    type Output = Sym;
    fn rem(self, _: &'r Sym) -> Sym {
        Sym::unsupported("remainder")
    }
}
impl Rem<f64> for Sym {
    type Output = Sym;
    fn rem(self, _: f64) -> Sym {
        Sym::unsupported("remainder")
    }
}
impl RemAssign for Sym {
    fn rem_assign(&mut self, _: Sym) {
        *self = Sym::unsupported("remainder");
    }
}
impl RemAssign<f64> for Sym {
    fn rem_assign(&mut self, _: f64) {
        *self = Sym::unsupported("remainder");
    }
}

impl Neg for Sym {
    type Output = Sym;
    fn neg(self) -> Sym {
        Sym::unary(Op::Neg, self)
    }
}

impl PartialOrd for Sym {
    fn partial_cmp(&self, other: &Sym) -> Option<Ordering> {
        self.read().partial_cmp(&other.read())
    }
}
impl PartialEq<f64> for Sym {
    fn eq(&self, other: &f64) -> bool {
        self.read() == *other
    }
}
impl PartialOrd<f64> for Sym {
    fn partial_cmp(&self, other: &f64) -> Option<Ordering> {
        self.read().partial_cmp(other)
    }
}

impl fmt::Debug for Sym {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t{}", self.0)
    }
}
impl fmt::Display for Sym {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t{}", self.0)
    }
}

impl From<f64> for Sym {
    fn from(x: f64) -> Sym {
        Sym::constant(x)
    }
}

impl num_traits::Zero for Sym {
    fn zero() -> Sym {
        Sym::constant(0.0)
    }
    /// Structurally zero: a constant 0.
    fn is_zero(&self) -> bool {
        self.as_constant() == Some(0.0)
    }
}
impl num_traits::One for Sym {
    fn one() -> Sym {
        Sym::constant(1.0)
    }
}
impl num_traits::Num for Sym {
    type FromStrRadixErr = num_traits::ParseFloatError;
    fn from_str_radix(s: &str, radix: u32) -> Result<Sym, Self::FromStrRadixErr> {
        f64::from_str_radix(s, radix).map(Sym::constant)
    }
}
impl num_traits::Signed for Sym {
    fn abs(&self) -> Sym {
        Sym::unary(Op::Abs, *self)
    }
    fn abs_sub(&self, _: &Sym) -> Sym {
        Sym::unsupported("abs_sub")
    }
    fn signum(&self) -> Sym {
        Sym::constant(self.read().signum())
    }
    fn is_positive(&self) -> bool {
        self.read() > 0.0
    }
    fn is_negative(&self) -> bool {
        self.read() < 0.0
    }
}
impl num_traits::Inv for Sym {
    type Output = Sym;
    fn inv(self) -> Sym {
        Sym::constant(1.0) / self
    }
}
impl num_traits::FromPrimitive for Sym {
    fn from_i64(n: i64) -> Option<Sym> {
        Some(Sym::constant(n as f64))
    }
    fn from_u64(n: u64) -> Option<Sym> {
        Some(Sym::constant(n as f64))
    }
    fn from_f64(n: f64) -> Option<Sym> {
        Some(Sym::constant(n))
    }
}

impl Sum for Sym {
    fn sum<I: Iterator<Item = Sym>>(iter: I) -> Sym {
        iter.fold(Sym::constant(0.0), |a, b| a + b)
    }
}
impl<'a> Sum<&'a Sym> for Sym {
    fn sum<I: Iterator<Item = &'a Sym>>(iter: I) -> Sym {
        iter.fold(Sym::constant(0.0), |a, b| a + *b)
    }
}
impl Product for Sym {
    fn product<I: Iterator<Item = Sym>>(iter: I) -> Sym {
        iter.fold(Sym::constant(1.0), |a, b| a * b)
    }
}
impl<'a> Product<&'a Sym> for Sym {
    fn product<I: Iterator<Item = &'a Sym>>(iter: I) -> Sym {
        iter.fold(Sym::constant(1.0), |a, b| a * *b)
    }
}

impl DualStruct for Sym {
    type Real = f64;
    type Inner = Sym;
    fn re(&self) -> f64 {
        self.read()
    }
    fn from_inner(inner: &Sym) -> Sym {
        *inner
    }
}

impl Mappable<Sym> for Sym {
    type Output<O> = O;
    fn map_dual<M: FnOnce(Sym) -> O, O>(self, f: M) -> O {
        f(self)
    }
}

impl DualNum for Sym {
    type Primitive = f64;
    const NDERIV: usize = 0;
    type InnerDual = Sym;

    fn from_re(re: Sym) -> Sym {
        re
    }
    fn scale(self, factor: &Sym) -> Sym {
        self * *factor
    }
    fn recip(&self) -> Sym {
        Sym::constant(1.0) / *self
    }
    fn powi(&self, n: i32) -> Sym {
        match n {
            0 => Sym::constant(1.0),
            1 => *self,
            2 => *self * *self,
            3 => *self * *self * *self,
            -1 => self.recip(),
            _ => self.powf(n as f64),
        }
    }
    fn powf(&self, n: f64) -> Sym {
        match n {
            0.5 => self.sqrt(),
            _ => Sym::op(Op::Powf(self.0, n.to_bits())),
        }
    }
    fn sqrt(&self) -> Sym {
        Sym::unary(Op::Sqrt, *self)
    }
    fn cbrt(&self) -> Sym {
        self.powf(1.0 / 3.0)
    }
    fn exp(&self) -> Sym {
        Sym::unary(Op::Exp, *self)
    }
    fn exp2(&self) -> Sym {
        (*self * std::f64::consts::LN_2).exp()
    }
    fn exp_m1(&self) -> Sym {
        self.exp() - 1.0
    }
    fn ln(&self) -> Sym {
        Sym::unary(Op::Ln, *self)
    }
    fn log(&self, base: f64) -> Sym {
        self.ln() / base.ln()
    }
    fn log2(&self) -> Sym {
        self.ln() / std::f64::consts::LN_2
    }
    fn log10(&self) -> Sym {
        self.ln() / std::f64::consts::LN_10
    }
    fn ln_1p(&self) -> Sym {
        (*self + 1.0).ln()
    }
    fn sin(&self) -> Sym {
        Sym::unary(Op::Sin, *self)
    }
    fn cos(&self) -> Sym {
        Sym::unary(Op::Cos, *self)
    }
    fn tan(&self) -> Sym {
        Sym::unary(Op::Tan, *self)
    }
    fn sin_cos(&self) -> (Sym, Sym) {
        (self.sin(), self.cos())
    }
    fn asin(&self) -> Sym {
        Sym::unary(Op::Asin, *self)
    }
    fn acos(&self) -> Sym {
        Sym::unary(Op::Acos, *self)
    }
    fn atan(&self) -> Sym {
        Sym::unary(Op::Atan, *self)
    }
    fn atan2(&self, other: Sym) -> Sym {
        Sym::binary(Op::Atan2, *self, other)
    }
    fn sinh(&self) -> Sym {
        Sym::unsupported("sinh")
    }
    fn cosh(&self) -> Sym {
        Sym::unsupported("cosh")
    }
    fn tanh(&self) -> Sym {
        Sym::unsupported("tanh")
    }
    fn asinh(&self) -> Sym {
        Sym::unsupported("asinh")
    }
    fn acosh(&self) -> Sym {
        Sym::unsupported("acosh")
    }
    fn atanh(&self) -> Sym {
        Sym::unsupported("atanh")
    }
    fn sph_j0(&self) -> Sym {
        Sym::unsupported("sph_j0")
    }
    fn sph_j1(&self) -> Sym {
        Sym::unsupported("sph_j1")
    }
    fn sph_j2(&self) -> Sym {
        Sym::unsupported("sph_j2")
    }
}
