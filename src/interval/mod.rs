//! Interval arithmetic over f64: the natural interval extension of every
//! field operation (docs/method.md section 2), used to discard 16-tree cells.
//!
//! In: intervals `[lo, hi]` of binary64 end points, read as closed sets of
//! real numbers (an infinite end is a bound, never a member), plus the two
//! special values [`Interval::EMPTY`] and [`Interval::NAI`] ("not an
//! interval", NaN end points). Out: for every operation an *enclosure* of
//! the exact image of its inputs: a superset, with end points rounded
//! outward, so that `0 not in F[](box)` proves that F has no zero there.
//!
//! Invariants of every result:
//! - It contains the exact image of the real arguments, and also the f64
//!   result that [`UnaryOp::apply`], [`BinaryOp::apply`] and `f64::powi`
//!   give at any point of the arguments, except at poles (`1/0`, `ln 0`,
//!   `0^-1`, `atanh 1`, where the point result is infinite and no real
//!   value exists) and atan2 at a zero of negative sign (intervals keep
//!   no sign of zero; atan2 reads every zero as `+0.0`).
//! - `lo <= hi`, `lo < +inf`, `hi > -inf`, or the value is EMPTY or NAI.
//! - EMPTY in gives EMPTY out; NAI in (or a NaN constant) gives NAI out,
//!   and NAI wins over EMPTY. [`Interval::may_contain_zero`] is true for
//!   NAI, so a NaN keeps its cell rather than discarding it.
//! - Exact operations (neg, abs, min, max, and +, -, *, /, sqrt whenever
//!   the exact result is a float) are not widened: `[1,2] + [3,4]` is
//!   exactly `[4, 6]`. The libm functions, whose results are not
//!   correctly rounded, are widened by a few ulps, then clamped to the
//!   function's range and to cheap facts (`exp >= 0`, `|sin x| <= |x|`,
//!   `exp x >= 1` for `x >= 0`, ...) so that widening never leaves it.
//!
//! Domains: an operation defined on part of the reals (sqrt, ln, asin,
//! acos, acosh, atanh, the divisor of `/`) is applied to the part of the
//! input inside its domain, and is EMPTY when no part remains. `x / y`
//! with `0` inside `y` gives the hull of `x / (y \ {0})`
//! (`[1,2] / [0,1] = [1, inf]`, `1 / [-1, 1]` = ENTIRE) and `x / [0, 0]`
//! is EMPTY. `pow(x, y)` follows `powf`: for `x >= 0` the real power
//! (`0^0 = 1`, `0^y` with `y < 0` is a pole); negative `x` contributes
//! only through the integers in `y`, where `powf(x, n) = +-|x|^n`.
//!
//! Why hand-written: the well-kept Rust crate, `inari`, needs a nightly
//! toolchain, Haswell target features (FMA/AVX) set at build time, and
//! GMP/MPFR (C libraries) for its elementary functions. This module needs
//! only std: directed rounding comes from error-free transformations
//! (`round.rs`), elementary functions from std's libm plus a margin.

mod arith;
mod coarse;
mod elementary;
mod round;
mod trig;

#[cfg(test)]
mod tests;

pub use coarse::Coarse;

use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::ir::{BinaryOp, UnaryOp};

/// A closed interval of reals, or one of the special values EMPTY and NAI.
#[derive(Copy, Clone, PartialEq)]
pub struct Interval {
    /// The lower bound: `lo <= hi` and `lo < +inf` (`-inf` for no bound),
    /// except in EMPTY (`+inf`) and NAI (NaN).
    pub lo: f64,
    /// The upper bound: `hi >= lo` and `hi > -inf` (`+inf` for no bound),
    /// except in EMPTY (`-inf`) and NAI (NaN).
    pub hi: f64,
}

impl Interval {
    /// The empty set: the image of a function outside its domain.
    pub const EMPTY: Interval = Interval {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };
    /// All the reals.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    /// Not an interval: what a NaN turns into. Propagates through every
    /// operation and never lets a cell be discarded.
    pub const NAI: Interval = Interval {
        lo: f64::NAN,
        hi: f64::NAN,
    };

    /// `[lo, hi]`; NAI if either is NaN, EMPTY if `lo > hi` or the
    /// interval holds no real (`[inf, inf]`, `[-inf, -inf]`).
    #[inline]
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() {
            Interval::NAI
        } else if lo > hi || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
            Interval::EMPTY
        } else {
            Interval { lo, hi }
        }
    }

    /// `[x, x]`; NAI for NaN, EMPTY for an infinity.
    #[inline]
    pub fn point(x: f64) -> Interval {
        Interval::new(x, x)
    }

    #[inline]
    pub fn is_empty(self) -> bool {
        self.lo == f64::INFINITY && self.hi == f64::NEG_INFINITY
    }

    #[inline]
    pub fn is_nai(self) -> bool {
        self.lo.is_nan() || self.hi.is_nan()
    }

    /// Whether `x` lies in `[lo, hi]`, compared as extended reals, so an
    /// infinite end contains its infinity (a point result that overflowed).
    #[inline]
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether the interval may hold a zero of the field: true when
    /// `lo <= 0 <= hi`, and for NAI, which must keep its cell.
    #[inline]
    pub fn may_contain_zero(self) -> bool {
        self.is_nai() || (self.lo <= 0.0 && 0.0 <= self.hi)
    }

    /// `hi - lo` rounded up; 0 for EMPTY, NaN for NAI.
    pub fn width(self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            round::add_up(self.hi, -self.lo)
        }
    }

    /// A point inside the interval, near its centre: 0 for ENTIRE, the
    /// finite end's side (`+-f64::MAX`) for a half-line, NaN for EMPTY and NAI.
    pub fn midpoint(self) -> f64 {
        if self.special().is_some() {
            return f64::NAN;
        }
        match (self.lo.is_finite(), self.hi.is_finite()) {
            (true, true) => (0.5 * self.lo + 0.5 * self.hi).clamp(self.lo, self.hi),
            (false, false) => 0.0,
            (true, false) => f64::MAX.max(self.lo),
            (false, true) => (-f64::MAX).min(self.hi),
        }
    }

    /// The smallest interval holding both; NAI if either is.
    #[inline]
    pub fn hull(self, other: Interval) -> Interval {
        if self.is_nai() || other.is_nai() {
            return Interval::NAI;
        }
        Interval {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
        }
    }

    /// The value of a unary operation on NAI or EMPTY, or `None` for a
    /// proper interval.
    #[inline]
    fn special(self) -> Option<Interval> {
        if self.lo <= self.hi {
            None
        } else if self.is_nai() {
            Some(Interval::NAI)
        } else {
            Some(Interval::EMPTY)
        }
    }

    /// As [`Interval::special`] for two arguments: NAI wins over EMPTY.
    #[inline]
    fn special2(a: Interval, b: Interval) -> Option<Interval> {
        if a.lo <= a.hi && b.lo <= b.hi {
            None
        } else if a.is_nai() || b.is_nai() {
            Some(Interval::NAI)
        } else {
            Some(Interval::EMPTY)
        }
    }
}

impl fmt::Debug for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            write!(f, "[empty]")
        } else {
            write!(f, "[{:e}, {:e}]", self.lo, self.hi)
        }
    }
}

impl From<Coarse> for Interval {
    #[inline]
    fn from(x: Coarse) -> Interval {
        x.0
    }
}

impl From<f64> for Interval {
    #[inline]
    fn from(x: f64) -> Interval {
        Interval::point(x)
    }
}

/// The interval extension of `op`: one match for every evaluator.
pub fn unary(op: UnaryOp, x: Interval) -> Interval {
    match op {
        UnaryOp::Neg => -x,
        UnaryOp::Abs => x.abs(),
        UnaryOp::Sign => x.sign(),
        UnaryOp::Sqrt => x.sqrt(),
        UnaryOp::Cbrt => x.cbrt(),
        UnaryOp::Exp => x.exp(),
        UnaryOp::Ln => x.ln(),
        UnaryOp::Sin => x.sin(),
        UnaryOp::Cos => x.cos(),
        UnaryOp::Tan => x.tan(),
        UnaryOp::Asin => x.asin(),
        UnaryOp::Acos => x.acos(),
        UnaryOp::Atan => x.atan(),
        UnaryOp::Sinh => x.sinh(),
        UnaryOp::Cosh => x.cosh(),
        UnaryOp::Tanh => x.tanh(),
        UnaryOp::Asinh => x.asinh(),
        UnaryOp::Acosh => x.acosh(),
        UnaryOp::Atanh => x.atanh(),
    }
}

/// The interval extension of `op`; `Atan2` takes `(y, x)` like `f64::atan2`.
pub fn binary(op: BinaryOp, a: Interval, b: Interval) -> Interval {
    match op {
        BinaryOp::Add => a + b,
        BinaryOp::Sub => a - b,
        BinaryOp::Mul => a * b,
        BinaryOp::Div => a / b,
        BinaryOp::Pow => a.pow(b),
        BinaryOp::Min => a.min(b),
        BinaryOp::Max => a.max(b),
        BinaryOp::Atan2 => a.atan2(b),
    }
}

impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

/// `Interval op Interval`, `Interval op f64` and `f64 op Interval`, all
/// through the interval method.
macro_rules! binary_traits {
    ($($trait:ident $method:ident => $imp:ident;)*) => {$(
        impl $trait for Interval {
            type Output = Interval;
            #[inline]
            fn $method(self, rhs: Interval) -> Interval {
                self.$imp(rhs)
            }
        }
        impl $trait<f64> for Interval {
            type Output = Interval;
            #[inline]
            fn $method(self, rhs: f64) -> Interval {
                self.$imp(Interval::point(rhs))
            }
        }
        impl $trait<Interval> for f64 {
            type Output = Interval;
            #[inline]
            fn $method(self, rhs: Interval) -> Interval {
                Interval::point(self).$imp(rhs)
            }
        }
    )*};
}

binary_traits! {
    Add add => add_interval;
    Sub sub => sub_interval;
    Mul mul => mul_interval;
    Div div => div_interval;
}
