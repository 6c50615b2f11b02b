//! Exponentials, logarithms, hyperbolic functions, cbrt and real powers,
//! from std's libm results widened by a margin of ulps.
//!
//! glibc documents errors of at most 1-2 ulps for exp, ln, pow and the
//! trigonometric functions and up to 2-4 ulps for the hyperbolic ones and
//! cbrt; the margins below are one step beyond that. After widening, each
//! result is clamped to facts about the function (its range, its sign,
//! `|sinh x| >= |x|`, ...) that are cheap to apply and make results at
//! exact points (`exp 0 = 1`, `sinh 0 = 0`) tight again.

use std::f64::consts::LN_2;

use super::round::{add_down, add_up, widen_down, widen_up};
use super::Interval;

/// Margin for libm functions documented within 1 ulp.
pub(super) const LIBM_ULPS: u32 = 2;
/// Margin for libm functions documented within 2-4 ulps.
pub(super) const LIBM_ULPS_LOOSE: u32 = 4;

// std implements asinh, acosh and atanh itself rather than calling libm,
// and those are the point semantics (`UnaryOp::apply`). Its formulas
// overflow to infinity beyond `STD_OVERFLOW`, `acosh` loses up to
// `3 * 2^-53` absolutely to cancellation near 1, and `atanh` loses
// accuracy near -1 (see `std_atanh_error`). The enclosures below bound
// the exact values with accurate formulas, then add those errors.

/// Beyond this, `x + sqrt(x^2 +- 1)` overflows in std's formulas.
const STD_OVERFLOW: f64 = f64::MAX / 4.0;
/// `4 * 2^-53`: above the absolute error of std's `acosh`
/// (`ln(x + sqrt(x^2 - 1))`), and the unit of `std_atanh_error`.
const STD_ERROR_UNIT: f64 = 1.0 / (1u64 << 51) as f64;
/// Above this, `asinh x = ln(2x)` and `acosh x = ln(2x)` to within an ulp.
const LARGE: f64 = 1.0e150;

fn asinh_accurate(x: f64) -> f64 {
    if x.abs() > LARGE {
        (x.abs().ln() + LN_2).copysign(x)
    } else {
        x.asinh()
    }
}

fn acosh_accurate(x: f64) -> f64 {
    if x < 2.0 {
        // x - 1 is exact here, and ln_1p avoids std's cancellation near 1.
        let t = x - 1.0;
        (t + (2.0 * t + t * t).sqrt()).ln_1p()
    } else if x > LARGE {
        x.ln() + LN_2
    } else {
        x.acosh()
    }
}

/// std's `atanh` is `ln_1p(2x / (1 - x)) / 2`, accurate for `x >= 0`.
fn atanh_accurate(x: f64) -> f64 {
    x.abs().atanh().copysign(x)
}

/// Twice a bound on how far std's `atanh(x)` is from an accurate one for
/// `x < 0`: the rounding of `t = 2x / (1 - x)`, amplified by
/// `|t| / (1 + t) = 2|x| / (1 + x)` in `ln_1p`.
fn std_atanh_error(x: f64) -> f64 {
    if x < 0.0 {
        STD_ERROR_UNIT * -x / (1.0 + x)
    } else {
        0.0
    }
}

impl Interval {
    /// The images of the ends under a nondecreasing libm function, widened.
    pub(super) fn increasing(self, f: fn(f64) -> f64, ulps: u32) -> Interval {
        Interval {
            lo: widen_down(f(self.lo), ulps),
            hi: widen_up(f(self.hi), ulps),
        }
    }

    /// Intersects with `[lo, hi]`, a range known to hold the exact image.
    pub(super) fn clamp_to(self, lo: f64, hi: f64) -> Interval {
        Interval {
            lo: self.lo.max(lo),
            hi: self.hi.min(hi),
        }
    }

    /// Clamps an odd increasing function's image to the sign of its argument `x`.
    fn sign_of(self, x: Interval) -> Interval {
        let lo = if x.lo >= 0.0 {
            self.lo.max(0.0)
        } else {
            self.lo
        };
        let hi = if x.hi <= 0.0 {
            self.hi.min(0.0)
        } else {
            self.hi
        };
        Interval { lo, hi }
    }

    /// For an odd increasing f with `|f(x)| >= |x|` (sinh, asin,
    /// tan near 0): f is at least `x` for `x >= 0`, at most `x` for `x <= 0`.
    /// A faithful libm never rounds past x here (x lies on the far side of
    /// the true value), so the identity is exact.
    pub(super) fn beyond_identity(self, x: Interval) -> Interval {
        let lo = if x.lo >= 0.0 {
            self.lo.max(x.lo)
        } else {
            self.lo
        };
        let hi = if x.hi <= 0.0 {
            self.hi.min(x.hi)
        } else {
            self.hi
        };
        Interval { lo, hi }
    }

    /// For an odd increasing f with `|f(x)| <= |x|` (atan, tanh). Here a
    /// libm result one ulp too large in magnitude lands past x, and std's
    /// `tanh` of -7.639145677755438e-13 does: the identity is widened by the
    /// libm error.
    pub(super) fn within_identity(self, x: Interval) -> Interval {
        let lo = if x.hi <= 0.0 {
            self.lo.max(widen_down(x.lo, LIBM_ULPS_LOOSE))
        } else {
            self.lo
        };
        let hi = if x.lo >= 0.0 {
            self.hi.min(widen_up(x.hi, LIBM_ULPS_LOOSE))
        } else {
            self.hi
        };
        Interval { lo, hi }.sign_of(x)
    }

    /// `e^x`, in `[0, inf]`; at least 1 for `x >= 0`, at most 1 for `x <= 0`.
    pub fn exp(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        let r = self
            .increasing(f64::exp, LIBM_ULPS)
            .clamp_to(0.0, f64::INFINITY);
        r.clamp_to(
            if self.lo >= 0.0 { 1.0 } else { 0.0 },
            if self.hi <= 0.0 { 1.0 } else { f64::INFINITY },
        )
    }

    /// The natural logarithm of the part of the interval in `[0, inf]`:
    /// EMPTY when that part is empty or just `{0}`, `lo = -inf` when it
    /// reaches 0.
    pub fn ln(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        if self.hi <= 0.0 {
            return Interval::EMPTY;
        }
        let x = Interval {
            lo: self.lo.max(0.0),
            hi: self.hi,
        };
        let r = x.increasing(f64::ln, LIBM_ULPS);
        r.clamp_to(
            if x.lo >= 1.0 { 0.0 } else { f64::NEG_INFINITY },
            if x.hi <= 1.0 { 0.0 } else { f64::INFINITY },
        )
    }

    /// The real cube root, defined everywhere.
    pub fn cbrt(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        self.increasing(f64::cbrt, LIBM_ULPS_LOOSE).sign_of(self)
    }

    pub fn sinh(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        self.increasing(f64::sinh, LIBM_ULPS_LOOSE)
            .sign_of(self)
            .beyond_identity(self)
    }

    /// `cosh x >= 1`, with its minimum 1 at 0.
    pub fn cosh(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        let (small, big) = self.magnitudes();
        Interval {
            lo: widen_down(small.cosh(), LIBM_ULPS_LOOSE),
            hi: widen_up(big.cosh(), LIBM_ULPS_LOOSE),
        }
        .clamp_to(1.0, f64::INFINITY)
    }

    /// In `[-1, 1]`.
    pub fn tanh(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        self.increasing(f64::tanh, LIBM_ULPS_LOOSE)
            .clamp_to(-1.0, 1.0)
            .within_identity(self)
    }

    /// The ends come from accurate formulas; beyond `f64::MAX / 2` the
    /// bound is infinite, because std's `asinh` (the point semantics)
    /// overflows there.
    pub fn asinh(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        // Not clamped to |asinh x| <= |x|: std's formula may round above x.
        let mut r = self
            .increasing(asinh_accurate, LIBM_ULPS_LOOSE)
            .sign_of(self);
        if self.lo < -STD_OVERFLOW {
            r.lo = f64::NEG_INFINITY;
        }
        if self.hi > STD_OVERFLOW {
            r.hi = f64::INFINITY;
        }
        r
    }

    /// `acosh` of the part of the interval in `[1, inf]`; EMPTY if none
    /// is. Widened by `STD_ERROR_UNIT` beyond the accurate ends, and
    /// infinite beyond `f64::MAX / 2`, to hold std's `acosh` too.
    pub fn acosh(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        if self.hi < 1.0 {
            return Interval::EMPTY;
        }
        let x = Interval {
            lo: self.lo.max(1.0),
            hi: self.hi,
        };
        let r = x.increasing(acosh_accurate, LIBM_ULPS_LOOSE);
        Interval {
            lo: add_down(r.lo, -STD_ERROR_UNIT).max(0.0),
            hi: if x.hi > STD_OVERFLOW {
                f64::INFINITY
            } else {
                add_up(r.hi, STD_ERROR_UNIT)
            },
        }
    }

    /// `atanh` of the part of the interval in the open `(-1, 1)`: EMPTY
    /// if none is; an end at `+-1` maps to `+-inf`. Widened by the error
    /// bound of std's `atanh` at each end, which grows near -1.
    pub fn atanh(self) -> Interval {
        if let Some(s) = self.special() {
            return s;
        }
        let x = Interval {
            lo: self.lo.max(-1.0),
            hi: self.hi.min(1.0),
        };
        if x.lo > x.hi || x.lo == 1.0 || x.hi == -1.0 {
            return Interval::EMPTY;
        }
        // Not clamped to |atanh x| >= |x|: std's formula may round below x.
        let r = x.increasing(atanh_accurate, LIBM_ULPS_LOOSE).sign_of(x);
        Interval {
            lo: add_down(r.lo, -std_atanh_error(x.lo)),
            hi: add_up(r.hi, std_atanh_error(x.hi)),
        }
    }

    /// The real power `x^y` with `powf` semantics: over the part of `x` in
    /// `[0, inf]` the image of `x^y` (with `0^0 = 1`; `0^y` for `y < 0` is
    /// a pole, so `[0, 0]^y` is EMPTY for `y < 0` and `[0, c]^y` reaches
    /// `+inf`); over the negative part of `x`, only the integers `n` in `y`
    /// count, where `x^n = +-|x|^n`. EMPTY when nothing remains.
    pub fn pow(self, y: Interval) -> Interval {
        if let Some(s) = Interval::special2(self, y) {
            return s;
        }
        let nonnegative = if self.hi >= 0.0 {
            Interval {
                lo: self.lo.max(0.0),
                hi: self.hi,
            }
            .pow_nonnegative(y)
        } else {
            Interval::EMPTY
        };
        let has_integer = y.lo.ceil() <= y.hi;
        if self.lo >= 0.0 || !has_integer {
            return nonnegative;
        }
        let magnitude = Interval {
            lo: (-self.hi).max(0.0),
            hi: -self.lo,
        }
        .pow_nonnegative(y);
        if magnitude.is_empty() {
            return nonnegative;
        }
        let negative = if y.lo == y.hi {
            // A single integer: its parity fixes the sign.
            if (0.5 * y.lo).fract() == 0.0 {
                magnitude
            } else {
                -magnitude
            }
        } else {
            Interval {
                lo: -magnitude.hi,
                hi: magnitude.hi,
            }
        };
        nonnegative.hull(negative)
    }

    /// `x^y` for `0 <= x.lo`: `x^y` is monotone in each argument, so its
    /// extremes are at the corners, taken as `powf`'s limits at 0 and inf.
    fn pow_nonnegative(self, y: Interval) -> Interval {
        // A zero end of either sign is the limit from above.
        let x = Interval {
            lo: self.lo + 0.0,
            hi: self.hi,
        };
        if x.hi == 0.0 {
            // 0^y is 0 for y > 0 and 1 for y = 0; y < 0 is the pole.
            let lo = if y.hi > 0.0 { 0.0 } else { 1.0 };
            let hi = if y.contains(0.0) { 1.0 } else { 0.0 };
            return Interval::new(lo, hi);
        }
        let corners = [
            pow_corner(x.lo, y.lo),
            pow_corner(x.lo, y.hi),
            pow_corner(x.hi, y.lo),
            pow_corner(x.hi, y.hi),
        ];
        let r = corners.into_iter().fold(Interval::EMPTY, Interval::hull);
        // Which side of 1 the power is on, from which sides x and y are on.
        let above_one = (x.lo >= 1.0 && y.lo >= 0.0) || (x.hi <= 1.0 && y.hi <= 0.0);
        let below_one = (x.lo >= 1.0 && y.hi <= 0.0) || (x.hi <= 1.0 && y.lo >= 0.0);
        r.clamp_to(
            if above_one { 1.0 } else { 0.0 },
            if below_one { 1.0 } else { f64::INFINITY },
        )
    }
}

/// `x^y` for `x >= 0`, widened unless `powf` is exact there.
fn pow_corner(x: f64, y: f64) -> Interval {
    let v = x.powf(y);
    let exact = x == 0.0 || x == 1.0 || x.is_infinite() || y == 0.0 || y == 1.0 || y.is_infinite();
    if exact {
        Interval { lo: v, hi: v }
    } else {
        Interval {
            lo: widen_down(v, LIBM_ULPS_LOOSE).max(0.0),
            hi: widen_up(v, LIBM_ULPS_LOOSE),
        }
    }
}
