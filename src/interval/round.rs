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

/// Results at least this large are normal floats, and so is every value
/// within an ulp of them: below it, a rounding may be subnormal.
const NORMAL: f64 = 2.0 * f64::MIN_POSITIVE;

/// 2^600 and its root, 2^300: they scale the square root of any positive
/// float outside Dekker's range into it.
const TWO_600: f64 = f64::from_bits((1023 + 600) << 52);
const TWO_300: f64 = f64::from_bits((1023 + 300) << 52);

/// `x` with its exponent set to 0 (magnitude in [1, 2), same sign and
/// significand), for a normal `x`: a scaling by a power of two.
#[inline]
fn unit(x: f64) -> f64 {
    const EXPONENT: u64 = 0x7ff << 52;
    f64::from_bits((x.to_bits() & !EXPONENT) | (1023 << 52))
}

/// Whether `x` is normal, so that [`unit`] scales it exactly.
#[inline]
fn scalable(x: f64) -> bool {
    x.abs() >= f64::MIN_POSITIVE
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
    if splittable(a, b, p) {
        return down_if(p, two_product_error(a, b, p) < 0.0);
    }
    down_scaled(a, b, p, |a, b| two_product_error(a, b, a * b) < 0.0)
}

/// The lower bound on a product or quotient `r` of `a` and `b` outside
/// Dekker's range: a normal `r` rounds as the same operation on the
/// operands' [`unit`]s does, so `above` (whether that rounded result lies
/// above the exact one) decides the step. Rare, so `#[cold]` keeps it out
/// of the way of the inlined common path.
#[cold]
fn down_scaled(a: f64, b: f64, r: f64, above: fn(f64, f64) -> bool) -> f64 {
    if !(r.abs() >= NORMAL && scalable(a) && scalable(b)) {
        return r.next_down();
    }
    down_if(r, above(unit(a), unit(b)))
}

#[inline]
pub(super) fn mul_up(a: f64, b: f64) -> f64 {
    -mul_down(-a, b)
}

/// Whether `q`, the quotient `a / b` rounded to nearest, lies above the
/// exact one, for `q` and `q * b` splittable. For such a q, `a - q b` is a
/// float, and `a - q * b` and the subtraction of the product's error are
/// exact; `a / b - q = (a - q b) / b`.
#[inline]
fn quotient_above(a: f64, b: f64, q: f64) -> bool {
    let p = q * b;
    let r = (a - p) - two_product_error(q, b, p);
    r != 0.0 && (r < 0.0) != (b < 0.0)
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
    if q.abs() >= TINY && a.abs() >= TINY && splittable(q, b, q * b) {
        return down_if(q, quotient_above(a, b, q));
    }
    down_scaled(a, b, q, |a, b| quotient_above(a, b, a / b))
}

#[inline]
pub(super) fn div_up(a: f64, b: f64) -> f64 {
    -div_down(-a, b)
}

/// A float with the sign of `sqrt(x) - s`, for `s = sqrt(x)` correctly
/// rounded and `x` positive and finite: `x - s^2`, exact, after scaling
/// `x` by an even power of two (and `s` by its root) into Dekker's range.
/// The scaled `s` is the rounded root of the scaled `x`, as both roots
/// are normal (the root of the least subnormal is about 1e-162).
#[inline]
fn sqrt_residual(x: f64, s: f64) -> f64 {
    let (x, s) = if x > HUGE {
        (x / TWO_600, s / TWO_300)
    } else if x < TINY {
        (x * TWO_600, s * TWO_300)
    } else {
        (x, s)
    };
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
    down_if(s, sqrt_residual(x, s) < 0.0)
}

#[inline]
pub(super) fn sqrt_up(x: f64) -> f64 {
    let s = x.sqrt();
    if x == 0.0 || x.is_infinite() {
        return s;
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
