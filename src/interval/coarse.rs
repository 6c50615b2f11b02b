//! Coarser enclosures for culling: [`Coarse`] rounds the bounds of `+`,
//! `-`, `*`, squares and `sqrt` outward by one float blindly, instead of
//! computing the exact rounding error (`round.rs`) to step only when the
//! rounded result is on the wrong side. Every other operation is
//! [`Interval`]'s own.
//!
//! In and out: intervals, as [`Interval`]. What holds: every result
//! encloses what [`Interval`]'s encloses (a round-to-nearest result is
//! within half an ulp of the exact one, so the float beyond it bounds it,
//! subnormal results included, since their error is at most half the
//! least subnormal), and is at most one float wider at each end, so a
//! test of it proves whatever the tight test proves but where a bound is
//! within an ulp of zero. It is for deciding which boxes to search (the
//! CPU's screen-space tiles, `src/render/tiles.rs`), never for an answer
//! that a picture reads: a certified root's enclosures stay tight, so that
//! every culling draws the same picture.

use super::Interval;
use crate::ir::{BinaryOp, UnaryOp};

/// An interval whose `+`, `-`, `*`, squares and `sqrt` round outward blindly.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Coarse(pub Interval);

/// A float at most `x`, the exact value that `x` rounds to nearest: the
/// float below, or `f64::MAX` for an overflow to +inf.
#[inline]
fn down(x: f64) -> f64 {
    if x == f64::INFINITY {
        f64::MAX
    } else {
        x.next_down()
    }
}

/// A float at least the exact value that `x` rounds to nearest.
#[inline]
fn up(x: f64) -> f64 {
    -down(-x)
}

/// Whether `x` is a proper interval: neither EMPTY nor NaI, which take
/// [`Interval`]'s own rules.
#[inline]
fn proper(x: Interval) -> bool {
    x.lo <= x.hi
}

/// Set semantics, as [`Interval`]: zero times anything is zero.
#[inline]
fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        down(a * b)
    }
}

#[inline]
fn mul_up(a: f64, b: f64) -> f64 {
    -mul_down(-a, b)
}

impl Coarse {
    #[inline]
    fn add(a: Interval, b: Interval) -> Interval {
        if !(proper(a) && proper(b)) {
            return a + b;
        }
        Interval {
            lo: down(a.lo + b.lo),
            hi: up(a.hi + b.hi),
        }
    }

    #[inline]
    fn mul(a: Interval, b: Interval) -> Interval {
        if !(proper(a) && proper(b)) {
            return a * b;
        }
        // The four corner products bound the product whatever the signs.
        let lo = mul_down(a.lo, b.lo)
            .min(mul_down(a.lo, b.hi))
            .min(mul_down(a.hi, b.lo))
            .min(mul_down(a.hi, b.hi));
        let hi = mul_up(a.lo, b.lo)
            .max(mul_up(a.lo, b.hi))
            .max(mul_up(a.hi, b.lo))
            .max(mul_up(a.hi, b.hi));
        Interval { lo, hi }
    }

    #[inline]
    fn square(a: Interval) -> Interval {
        if !proper(a) {
            return a.powi(2);
        }
        let (small, big) = a.magnitudes();
        Interval {
            lo: mul_down(small, small).max(0.0),
            hi: mul_up(big, big),
        }
    }

    #[inline]
    fn sqrt(a: Interval) -> Interval {
        if !proper(a) || a.hi < 0.0 {
            return a.sqrt();
        }
        let (lo, hi) = (a.lo.max(0.0), a.hi);
        Interval {
            lo: if lo == 0.0 {
                0.0
            } else {
                down(lo.sqrt()).max(0.0)
            },
            hi: if hi == f64::INFINITY {
                hi
            } else {
                up(hi.sqrt())
            },
        }
    }

    /// `op` of `a`.
    #[inline]
    pub fn unary(op: UnaryOp, a: Coarse) -> Coarse {
        Coarse(match op {
            UnaryOp::Sqrt => Coarse::sqrt(a.0),
            _ => super::unary(op, a.0),
        })
    }

    /// `op` of `a` and `b`.
    #[inline]
    pub fn binary(op: BinaryOp, a: Coarse, b: Coarse) -> Coarse {
        Coarse(match op {
            BinaryOp::Add => Coarse::add(a.0, b.0),
            BinaryOp::Sub => Coarse::add(a.0, -b.0),
            BinaryOp::Mul => Coarse::mul(a.0, b.0),
            _ => super::binary(op, a.0, b.0),
        })
    }

    /// `a^n`.
    #[inline]
    pub fn powi(a: Coarse, n: i32) -> Coarse {
        Coarse(if n == 2 {
            Coarse::square(a.0)
        } else {
            a.0.powi(n)
        })
    }
}
