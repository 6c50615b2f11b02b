//! Directed rounding on top of round-to-nearest hardware.
//!
//! The CPU rounds every operation to nearest; these helpers return the
//! nearest float on one side of the exact result instead. The basic
//! operations compute the exact rounding error with error-free
//! transformations (two-sum; Dekker's two-product for a product, quotient
//! or square root) so that an exact result is returned unchanged; only
//! where the error could be lost to underflow, or Dekker's splitting could
//! overflow, do they step one float outward blindly.
//!
//! Why Dekker and not `f64::mul_add`: without an FMA target feature at
//! build time (the crate must build for any x86_64), `mul_add` is a call
//! into a software `fma` that selects the hardware instruction at run
//! time; the split below is a dozen inlined multiplications and additions.
//!
//! Every `*_down` result is `<=` the exact value and every `*_up` result
//! is `>=` it, infinities and overflow included: a lower bound that
//! overflows to +inf becomes `f64::MAX`, an upper one that overflows to
//! -inf becomes `-f64::MAX`.
//!
//! All of these are `#[inline]`: they are a few instructions each, and the
//! generated modules (another crate) call them once per operation.

/// Below this magnitude the exact error of a product or quotient may not
/// be representable (it would be subnormal), so exactness is not tested.
const TINY: f64 = 1.0e-289;

/// Above this magnitude Veltkamp's split (`SPLIT * x`) may overflow.
const HUGE: f64 = 1.0e290;

/// `2^27 + 1`: splits a 53-bit significand into two halves of 26 bits.
const SPLIT: f64 = 134_217_729.0;

/// The exact value of `a + b - s`, for `s = a + b` rounded and finite.
#[inline]
fn two_sum_error(a: f64, b: f64, s: f64) -> f64 {
    let bb = s - a;
    (a - (s - bb)) + (b - bb)
}

/// `(high, low)` with `high + low = x` exactly, each half fitting in 26
/// bits, so that the product of two halves is exact. Needs `|x| <= HUGE`.
#[inline]
fn split(x: f64) -> (f64, f64) {
    let c = SPLIT * x;
    let high = c - (c - x);
    (high, x - high)
}

/// The exact value of `a * b - p`, for `p = a * b` rounded, when
/// [`splittable`] holds.
#[inline]
pub(super) fn two_product_error(a: f64, b: f64, p: f64) -> f64 {
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    ((ah * bh - p) + ah * bl + al * bh) + al * bl
}

/// Whether Dekker's product error is exact for `p = a * b`: no split or
/// partial product overflows, and none underflows, so the error is a float.
#[inline]
pub(super) fn splittable(a: f64, b: f64, p: f64) -> bool {
    a.abs() <= HUGE && b.abs() <= HUGE && (TINY..=HUGE).contains(&p.abs())
}

/// `x`, or the float below it when `step`, for a finite nonzero `x`.
///
/// Whether to step is the sign of a rounding error, as good as random, so
/// this is branchless: the float below a nonzero float is the next
/// integer in its bit pattern towards minus infinity (from `-f64::MAX` to
/// -inf too).
#[inline]
fn down_if(x: f64, step: bool) -> f64 {
    let delta = u64::from(step);
    let bits = x.to_bits();
    f64::from_bits(if x > 0.0 {
        bits.wrapping_sub(delta)
    } else {
        bits.wrapping_add(delta)
    })
}

/// `x`, or the float above it when `step`, for a finite nonzero `x`.
#[inline]
fn up_if(x: f64, step: bool) -> f64 {
    -down_if(-x, step)
}

/// A lower bound may not be +inf: that is always an overflow of a finite value.
#[inline]
fn lower(x: f64) -> f64 {
    if x == f64::INFINITY {
        f64::MAX
    } else {
        x
    }
}

#[inline]
pub(super) fn add_down(a: f64, b: f64) -> f64 {
    let s = a + b;
    if s.is_infinite() {
        return lower(s);
    }
    // A sum that rounds to zero is exact, so a step is never from zero.
    down_if(s, two_sum_error(a, b, s) < 0.0)
}

#[inline]
pub(super) fn add_up(a: f64, b: f64) -> f64 {
    -add_down(-a, -b)
}

/// Set semantics: zero times anything, an infinity included, is zero.
#[inline]
pub(super) fn mul_down(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let p = a * b;
    if p.is_infinite() {
        return lower(p);
    }
    if !splittable(a, b, p) {
        return p.next_down();
    }
    down_if(p, two_product_error(a, b, p) < 0.0)
}

#[inline]
pub(super) fn mul_up(a: f64, b: f64) -> f64 {
    -mul_down(-a, b)
}

/// `a / b` for `b != 0`; `a / inf` is the limit 0.
#[inline]
pub(super) fn div_down(a: f64, b: f64) -> f64 {
    let q = a / b;
    if q.is_infinite() {
        return lower(q);
    }
    if a == 0.0 || b.is_infinite() {
        return q;
    }
    let p = q * b;
    if q.abs() < TINY || a.abs() < TINY || !splittable(q, b, p) {
        return q.next_down();
    }
    // For a rounded-to-nearest q, `a - q b` is a float, and `a - p` and
    // the subtraction of the product's error are exact; a / b - q = r / b.
    let r = (a - p) - two_product_error(q, b, p);
    down_if(q, r != 0.0 && (r < 0.0) != (b < 0.0))
}

#[inline]
pub(super) fn div_up(a: f64, b: f64) -> f64 {
    -div_down(-a, b)
}

/// `x - s^2` exactly, for `s = sqrt(x)` correctly rounded and `TINY <= x <= HUGE`
/// (so `s` and `s^2` are splittable):
/// it has the sign of `sqrt(x) - s`.
#[inline]
fn sqrt_residual(x: f64, s: f64) -> f64 {
    let p = s * s;
    (x - p) - two_product_error(s, s, p)
}

/// `sqrt(x)` for `x >= 0`.
#[inline]
pub(super) fn sqrt_down(x: f64) -> f64 {
    let s = x.sqrt();
    if x == 0.0 || x.is_infinite() {
        return s;
    }
    if x < TINY {
        return s.next_down().max(0.0);
    }
    if x > HUGE {
        return s.next_down();
    }
    down_if(s, sqrt_residual(x, s) < 0.0)
}

#[inline]
pub(super) fn sqrt_up(x: f64) -> f64 {
    let s = x.sqrt();
    if x == 0.0 || x.is_infinite() {
        return s;
    }
    if !(TINY..=HUGE).contains(&x) {
        return s.next_up();
    }
    up_if(s, sqrt_residual(x, s) > 0.0)
}

/// `ulps` floats below `x`: a lower bound for a libm result within `ulps` of the truth.
pub(super) fn widen_down(x: f64, ulps: u32) -> f64 {
    (0..ulps).fold(lower(x), |v, _| v.next_down())
}

/// `ulps` floats above `x`.
pub(super) fn widen_up(x: f64, ulps: u32) -> f64 {
    -widen_down(-x, ulps)
}
