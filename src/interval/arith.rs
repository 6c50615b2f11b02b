//! The exact-or-correctly-rounded operations: + - * /, integer powers,
//! sqrt, abs, min and max. None is widened beyond the neighbouring float.

use super::round::{add_down, add_up, div_down, div_up, mul_down, mul_up, sqrt_down, sqrt_up};
use super::Interval;

/// Where an interval lies relative to zero; `Pos` and `Neg` may touch it.
#[derive(Copy, Clone)]
enum Side {
    Pos,
    Neg,
    Mixed,
}

impl Interval {
    #[inline]
    fn side(self) -> Side {
        if self.lo >= 0.0 {
            Side::Pos
        } else if self.hi <= 0.0 {
            Side::Neg
        } else {
            Side::Mixed
        }
    }

    #[inline]
    pub(super) fn add_interval(self, b: Interval) -> Interval {
        if let Some(s) = Interval::special2(self, b) {
            return s;
        }
        Interval {
            lo: add_down(self.lo, b.lo),
            hi: add_up(self.hi, b.hi),
        }
    }

    #[inline]
    pub(super) fn sub_interval(self, b: Interval) -> Interval {
        self.add_interval(-b)
    }

    #[inline]
    pub(super) fn mul_interval(self, b: Interval) -> Interval {
        if let Some(s) = Interval::special2(self, b) {
            return s;
        }
        let a = self;
        // The end points that bound the product, by the signs of the factors.
        let (lo, hi) = match (a.side(), b.side()) {
            (Side::Pos, Side::Pos) => (mul_down(a.lo, b.lo), mul_up(a.hi, b.hi)),
            (Side::Pos, Side::Mixed) => (mul_down(a.hi, b.lo), mul_up(a.hi, b.hi)),
            (Side::Pos, Side::Neg) => (mul_down(a.hi, b.lo), mul_up(a.lo, b.hi)),
            (Side::Mixed, Side::Pos) => (mul_down(a.lo, b.hi), mul_up(a.hi, b.hi)),
            (Side::Mixed, Side::Mixed) => (
                mul_down(a.lo, b.hi).min(mul_down(a.hi, b.lo)),
                mul_up(a.lo, b.lo).max(mul_up(a.hi, b.hi)),
            ),
            (Side::Mixed, Side::Neg) => (mul_down(a.hi, b.lo), mul_up(a.lo, b.lo)),
            (Side::Neg, Side::Pos) => (mul_down(a.lo, b.hi), mul_up(a.hi, b.lo)),
            (Side::Neg, Side::Mixed) => (mul_down(a.lo, b.hi), mul_up(a.lo, b.lo)),
            (Side::Neg, Side::Neg) => (mul_down(a.hi, b.hi), mul_up(a.lo, b.lo)),
        };
        Interval { lo, hi }
    }

    /// `a / b` over the nonzero part of `b`: EMPTY when `b = [0, 0]`; the
    /// tight hull when `0` is an end of `b` (`[1,2] / [0,1] = [1, inf]`);
    /// ENTIRE when `0` is inside `b` (the two half-lines' hull), or when
    /// `0` is in `b` and inside `a` too.
    ///
    /// The common case, a proper divisor on one side of zero (a constant,
    /// most often), is inlined so that a constant's sign folds away; the
    /// rest, the same case included, is [`Interval::div_general`].
    #[inline]
    pub(super) fn div_interval(self, b: Interval) -> Interval {
        let a = self;
        let proper = Interval::special2(a, b).is_none() && !(a.lo == 0.0 && a.hi == 0.0);
        if proper && b.lo > 0.0 {
            Interval {
                lo: div_down(a.lo, if a.lo >= 0.0 { b.hi } else { b.lo }),
                hi: div_up(a.hi, if a.hi >= 0.0 { b.lo } else { b.hi }),
            }
        } else if proper && b.hi < 0.0 {
            Interval {
                lo: div_down(a.hi, if a.hi >= 0.0 { b.hi } else { b.lo }),
                hi: div_up(a.lo, if a.lo >= 0.0 { b.lo } else { b.hi }),
            }
        } else {
            a.div_general(b)
        }
    }

    fn div_general(self, b: Interval) -> Interval {
        if let Some(s) = Interval::special2(self, b) {
            return s;
        }
        let a = self;
        if b.lo == 0.0 && b.hi == 0.0 {
            return Interval::EMPTY;
        }
        if a.lo == 0.0 && a.hi == 0.0 {
            return Interval { lo: 0.0, hi: 0.0 };
        }
        let inf = f64::INFINITY;
        let (lo, hi) = if b.lo > 0.0 {
            match a.side() {
                Side::Pos => (div_down(a.lo, b.hi), div_up(a.hi, b.lo)),
                Side::Mixed => (div_down(a.lo, b.lo), div_up(a.hi, b.lo)),
                Side::Neg => (div_down(a.lo, b.lo), div_up(a.hi, b.hi)),
            }
        } else if b.hi < 0.0 {
            match a.side() {
                Side::Pos => (div_down(a.hi, b.hi), div_up(a.lo, b.lo)),
                Side::Mixed => (div_down(a.hi, b.hi), div_up(a.lo, b.hi)),
                Side::Neg => (div_down(a.hi, b.lo), div_up(a.lo, b.hi)),
            }
        } else if b.lo == 0.0 {
            // b = [0, c], c > 0: divide by (0, c].
            match a.side() {
                Side::Pos => (div_down(a.lo, b.hi), inf),
                Side::Neg => (-inf, div_up(a.hi, b.hi)),
                Side::Mixed => (-inf, inf),
            }
        } else if b.hi == 0.0 {
            // b = [c, 0], c < 0: divide by [c, 0).
            match a.side() {
                Side::Pos => (-inf, div_up(a.lo, b.lo)),
                Side::Neg => (div_down(a.hi, b.lo), inf),
                Side::Mixed => (-inf, inf),
            }
        } else {
            (-inf, inf)
        };
        Interval { lo, hi }
    }

    /// `1 / x`, with the domain rules of `/`.
    #[inline]
    pub fn recip(self) -> Interval {
        Interval::point(1.0) / self
    }

    /// `x^n` as `f64::powi` computes it, enclosed: even powers are tight
    /// (`[-1, 2]^2 = [0, 4]`), `x^0 = [1, 1]`, and a negative power is the
    /// reciprocal of the positive one, with the domain rules of `/`.
    ///
    /// Squares, the most common power by far, take a path of their own
    /// that inlines to two products; the rest is a loop, out of line.
    #[inline]
    pub fn powi(self, n: i32) -> Interval {
        if n == 2 {
            self.square()
        } else {
            self.powi_loop(n)
        }
    }

    /// `x^2`, exactly as the powering loop computes it (`power(x, 2)` is
    /// one product), without the loop.
    #[inline]
    fn square(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        let (small, big) = self.magnitudes();
        Interval {
            // A square is never negative, though a product that underflows
            // rounds down to the negative subnormal.
            lo: mul_down(small, small).max(0.0),
            hi: mul_up(big, big),
        }
    }

    fn powi_loop(self, n: i32) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        if n == 0 {
            return Interval { lo: 1.0, hi: 1.0 };
        }
        let m = n.unsigned_abs();
        let positive = if m.is_multiple_of(2) {
            let (small, big) = self.magnitudes();
            Interval {
                lo: power_down(small, m),
                hi: power_up(big, m),
            }
        } else {
            Interval {
                lo: odd_power_down(self.lo, m),
                hi: -odd_power_down(-self.hi, m),
            }
        };
        if n > 0 {
            positive
        } else {
            positive.recip()
        }
    }

    /// The least and greatest `|x|` over the interval.
    #[inline]
    pub(super) fn magnitudes(self) -> (f64, f64) {
        let big = self.lo.abs().max(self.hi.abs());
        let small = match self.side() {
            Side::Pos => self.lo,
            Side::Neg => -self.hi,
            Side::Mixed => 0.0,
        };
        (small, big)
    }

    /// `sqrt` of the part of the interval in `[0, inf]`; EMPTY if none is.
    #[inline]
    pub fn sqrt(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        if self.hi < 0.0 {
            return Interval::EMPTY;
        }
        Interval {
            lo: sqrt_down(self.lo.max(0.0)),
            hi: sqrt_up(self.hi),
        }
    }

    /// `|x|`: exact, and tight across zero (`|[-3, 2]| = [0, 3]`).
    #[inline]
    pub fn abs(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        let (lo, hi) = self.magnitudes();
        Interval { lo, hi }
    }

    /// The set of signs (-1, 0, 1) the interval's members have: exact.
    #[inline]
    pub fn sign(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        let of = |x: f64| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        Interval {
            lo: of(self.lo),
            hi: of(self.hi),
        }
    }

    /// The elementwise minimum: exact.
    #[inline]
    pub fn min(self, b: Interval) -> Interval {
        if let Some(s) = Interval::special2(self, b) {
            return s;
        }
        Interval {
            lo: self.lo.min(b.lo),
            hi: self.hi.min(b.hi),
        }
    }

    /// The elementwise maximum: exact.
    #[inline]
    pub fn max(self, b: Interval) -> Interval {
        if let Some(s) = Interval::special2(self, b) {
            return s;
        }
        Interval {
            lo: self.lo.max(b.lo),
            hi: self.hi.max(b.hi),
        }
    }
}

/// A bound on `x^n` for `x >= 0` and `n >= 1`, by the binary powering
/// that `f64::powi` uses (compiler-rt's `__powidf2`), with every product
/// rounded by `mul` (down or up): by monotonicity it is also on the right
/// side of `f64::powi(y, n)` for every `y` on the same side of `x`.
/// `__powidf2` starts from `1 * x`, which is exact, so this starts from `x`.
#[inline]
fn power(mut x: f64, mut n: u32, mul: impl Fn(f64, f64) -> f64) -> f64 {
    while n & 1 == 0 {
        x = mul(x, x);
        n >>= 1;
    }
    let mut r = x;
    n >>= 1;
    while n != 0 {
        x = mul(x, x);
        if n & 1 == 1 {
            r = mul(r, x);
        }
        n >>= 1;
    }
    r
}

/// A lower bound on `x^n` for `x >= 0`: never below 0, though a product
/// that underflows rounds down to the negative subnormal (which would make
/// the reciprocal of a high power, `[0.5, 1]^-65536`, the whole line).
#[inline]
fn power_down(x: f64, n: u32) -> f64 {
    power(x, n, mul_down).max(0.0)
}

#[inline]
fn power_up(x: f64, n: u32) -> f64 {
    power(x, n, mul_up)
}

/// A lower bound on `x^n` for odd `n` and any sign of `x`.
#[inline]
fn odd_power_down(x: f64, n: u32) -> f64 {
    if x >= 0.0 {
        power_down(x, n)
    } else {
        -power_up(-x, n)
    }
}
