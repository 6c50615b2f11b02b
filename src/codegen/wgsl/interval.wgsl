// Interval arithmetic in f32: the operations that the generated
// `NAME_interval` functions call (src/codegen/wgsl/interval.rs writes
// them), one per IR operation, on intervals held as vec2<f32>: x is the
// lower bound, y the upper one.
//
// In: intervals whose bounds are zeros, normal floats or infinities
// (`iv_box` and `iv_point` make the box's and the params' so, since a GPU
// may flush a subnormal to zero, which is on the wrong side of a negative
// lower bound). Out: an enclosure of the exact image of the operands,
// whose bounds are of the same kinds, relying on nothing but the accuracy
// WGSL guarantees (WGSL section 15.7.4), since a GPU has no directed
// rounding:
// - `+`, `-` and `*` are correctly rounded, so the result is a neighbour
//   of the exact value, and one float outward (`iv_down`, `iv_up`, which
//   step the bits) holds it;
// - a builtin within k ULP is widened by 4k + 1 floats: twice the bound
//   WGSL gives, as a margin, and twice again since the floats below a
//   power of two are half as far apart as the ULP of a value above it;
//   a builtin within an absolute error e is widened by 2e, then a float;
// - sin and cos are reduced to [-pi, pi] here, the only range where WGSL
//   bounds them, and the reduction's error is added to theirs;
// - tan, the inverse and hyperbolic functions, cbrt and real powers are
//   computed from the above, as WGSL's own "inherited" accuracies are, so
//   their enclosures hold by construction;
// - a computed bound within 2^-100 of zero becomes -2^-99 or 2^-99, which
//   holds whatever a flushed subnormal was.
// Special values, as on the CPU (src/interval/mod.rs): a NaN bound (not an
// interval) may hold anything and counts as holding 0; a lower bound above
// the upper one is the empty set, where no point of the box is in the
// domain of F. An operation given either may return any of them or any
// interval: F is then undefined all over the box, so every answer holds.
// Infinities come from `frame.infinity`, since WGSL cannot write them.

// f32::MAX, exactly: its shortest decimal, 3.4028235e38, lies above it,
// which Tint rejects as not representable.
const IV_MAX: f32 = 340282346638528859811704183484516925440.0f;
// The least normal float; below it a GPU may flush to zero.
const IV_MIN_NORMAL: f32 = 0x1p-126f;
// A computed bound below IV_TINY in magnitude becomes -+IV_NEAR_ZERO.
const IV_TINY: f32 = 0x1p-100f;
const IV_NEAR_ZERO: f32 = 0x1p-99f;
// WGSL bounds x / y only for |y| in [2^-126, 2^126].
const IV_DIVISOR_MAX: f32 = 0x1p126f;

// Floats to widen by (4k + 1 for k ULP) and absolute errors (twice WGSL's).
// x / y: 2.5 ULP.
const IV_DIV_STEPS: u32 = 11u;
// sqrt: inherited from 1.0 / inverseSqrt(x): 2 ULP, so 2^-22 relative, is
// at most 4 ULP of the root, and the division adds 2.5: 7 ULP.
const IV_SQRT_STEPS: u32 = 29u;
// log: 3 ULP outside [0.5, 2], an absolute 2^-21 inside.
const IV_LOG_STEPS: u32 = 13u;
const IV_LOG_ERROR: f32 = 0x1p-20f;
// atan, atan2: 4096 ULP.
const IV_ATAN_STEPS: u32 = 16385u;
// sin, cos: an absolute 2^-11 on [-pi, pi].
const IV_SIN_ERROR: f32 = 0x1p-10f;

// Floats next to pi, pi / 2, 2 pi, 1 / (2 pi) and 1 / 3: below, above, or
// nearest (`tests/gpu_interval.rs` checks each against f64).
const IV_PI_DOWN: f32 = 3.1415925f;
const IV_PI_UP: f32 = 3.1415927f;
const IV_HALF_PI_DOWN: f32 = 1.5707963f;
const IV_HALF_PI_UP: f32 = 1.5707964f;
// 2 pi to within 2^-22, and its reciprocal.
const IV_TWO_PI: f32 = 6.2831855f;
const IV_INV_TWO_PI: f32 = 0.15915494f;
const IV_THIRD_DOWN: f32 = 0.3333333f;
const IV_THIRD_UP: f32 = 0.33333334f;
// sin and cos are evaluated at points within this of 0 (the reduction's
// error grows with it), and are [-1, 1] beyond.
const IV_SIN_REACH: f32 = 65536.0f;

fn iv_is_nan(a: f32) -> bool {
    return (bitcast<u32>(a) & 0x7fffffffu) > 0x7f800000u;
}

fn iv_is_infinite(a: f32) -> bool {
    return (bitcast<u32>(a) & 0x7fffffffu) == 0x7f800000u;
}

fn iv_is_negative(a: f32) -> bool {
    return (bitcast<u32>(a) & 0x80000000u) != 0u;
}

// The float `n` steps below `a`, by its bits (so that no rounding or
// fast-math rewrite intervenes), for a computed lower bound: NaN and -inf
// stay, +inf (an overflow) steps from IV_MAX, and a value within IV_TINY
// of zero becomes -IV_NEAR_ZERO.
fn iv_down(a: f32, n: u32) -> f32 {
    let bits = bitcast<u32>(a);
    let magnitude = bits & 0x7fffffffu;
    if magnitude > 0x7f800000u {
        return a;
    }
    if magnitude < bitcast<u32>(IV_TINY) {
        return -IV_NEAR_ZERO;
    }
    if iv_is_negative(a) {
        return bitcast<f32>(0x80000000u | min(magnitude + n, 0x7f800000u));
    }
    return bitcast<f32>(min(magnitude, bitcast<u32>(IV_MAX)) - n);
}

// The float `n` steps above `a`, for a computed upper bound.
fn iv_up(a: f32, n: u32) -> f32 {
    return -iv_down(-a, n);
}

// A bound of the box or a param, moved off the subnormals outward: a GPU
// may read a subnormal as zero.
fn iv_normal_down(a: f32) -> f32 {
    let magnitude = bitcast<u32>(a) & 0x7fffffffu;
    if magnitude == 0u || magnitude >= bitcast<u32>(IV_MIN_NORMAL) {
        return a;
    }
    return select(0.0, -IV_MIN_NORMAL, iv_is_negative(a));
}

fn iv_box(lo: f32, hi: f32) -> vec2<f32> {
    return vec2<f32>(iv_normal_down(lo), -iv_normal_down(-hi));
}

fn iv_point(a: f32) -> vec2<f32> {
    return iv_box(a, a);
}

fn iv_empty() -> vec2<f32> {
    return vec2<f32>(frame.infinity, -frame.infinity);
}

fn iv_entire() -> vec2<f32> {
    return vec2<f32>(-frame.infinity, frame.infinity);
}

fn iv_hull(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(min(a.x, b.x), max(a.y, b.y));
}

fn iv_neg(a: vec2<f32>) -> vec2<f32> {
    return -a.yx;
}

fn iv_add(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(iv_down(a.x + b.x, 1u), iv_up(a.y + b.y, 1u));
}

fn iv_sub(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(iv_down(a.x - b.y, 1u), iv_up(a.y - b.x, 1u));
}

// Bounds on a * b. Zero times anything, an infinity included, is zero:
// the bounds of a set of reals, not IEEE's 0 * inf = NaN.
fn iv_mul_down(a: f32, b: f32) -> f32 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    return iv_down(a * b, 1u);
}

fn iv_mul_up(a: f32, b: f32) -> f32 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    return iv_up(a * b, 1u);
}

fn iv_mul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let lo = min(min(iv_mul_down(a.x, b.x), iv_mul_down(a.x, b.y)),
                 min(iv_mul_down(a.y, b.x), iv_mul_down(a.y, b.y)));
    let hi = max(max(iv_mul_up(a.x, b.x), iv_mul_up(a.x, b.y)),
                 max(iv_mul_up(a.y, b.x), iv_mul_up(a.y, b.y)));
    return vec2<f32>(lo, hi);
}

// a / b for b != 0, with both scaled by 1/4 (exactly, or into values too
// small to matter) when |b| is beyond the range where WGSL bounds it.
fn iv_quotient(a: f32, b: f32) -> f32 {
    let scale = select(1.0, 0.25, abs(b) > IV_DIVISOR_MAX);
    return (a * scale) / (b * scale);
}

fn iv_div_down(a: f32, b: f32) -> f32 {
    if a == 0.0 {
        return 0.0;
    }
    return iv_down(iv_quotient(a, b), IV_DIV_STEPS);
}

fn iv_div_up(a: f32, b: f32) -> f32 {
    if a == 0.0 {
        return 0.0;
    }
    return iv_up(iv_quotient(a, b), IV_DIV_STEPS);
}

// a / b over the nonzero part of b, as on the CPU: empty for b = [0, 0],
// a half-line when 0 is an end of b, the whole line when it is inside.
// The bounds come from the ends that make them by the signs, so that no
// quotient is inf / inf.
fn iv_div(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    if b.x == 0.0 && b.y == 0.0 {
        return iv_empty();
    }
    if a.x == 0.0 && a.y == 0.0 {
        return vec2<f32>(0.0);
    }
    let positive = a.x >= 0.0;
    let negative = a.y <= 0.0;
    if b.x > 0.0 {
        if positive {
            return vec2<f32>(iv_div_down(a.x, b.y), iv_div_up(a.y, b.x));
        }
        if negative {
            return vec2<f32>(iv_div_down(a.x, b.x), iv_div_up(a.y, b.y));
        }
        return vec2<f32>(iv_div_down(a.x, b.x), iv_div_up(a.y, b.x));
    }
    if b.y < 0.0 {
        if positive {
            return vec2<f32>(iv_div_down(a.y, b.y), iv_div_up(a.x, b.x));
        }
        if negative {
            return vec2<f32>(iv_div_down(a.y, b.x), iv_div_up(a.x, b.y));
        }
        return vec2<f32>(iv_div_down(a.y, b.y), iv_div_up(a.x, b.y));
    }
    if b.x == 0.0 && positive {
        return vec2<f32>(iv_div_down(a.x, b.y), frame.infinity);
    }
    if b.x == 0.0 && negative {
        return vec2<f32>(-frame.infinity, iv_div_up(a.y, b.y));
    }
    if b.y == 0.0 && positive {
        return vec2<f32>(-frame.infinity, iv_div_up(a.x, b.x));
    }
    if b.y == 0.0 && negative {
        return vec2<f32>(iv_div_down(a.y, b.x), frame.infinity);
    }
    return iv_entire();
}

// The least and greatest |x| over `a`: exact.
fn iv_abs(a: vec2<f32>) -> vec2<f32> {
    if a.x >= 0.0 {
        return a;
    }
    if a.y <= 0.0 {
        return -a.yx;
    }
    return vec2<f32>(0.0, max(-a.x, a.y));
}

fn iv_sign(a: vec2<f32>) -> vec2<f32> {
    return sign(a);
}

fn iv_min(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return min(a, b);
}

fn iv_max(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return max(a, b);
}

// a^2, tight across zero: [-1, 2]^2 = [0, 4].
fn iv_sqr(a: vec2<f32>) -> vec2<f32> {
    let m = iv_abs(a);
    return vec2<f32>(max(iv_mul_down(m.x, m.x), 0.0), iv_mul_up(m.y, m.y));
}

// A bound on x^n for x >= 0 and n >= 1 by binary powering, each product
// rounded down (`up` false) or up; a lower bound never goes below 0, so
// that the next product keeps its side.
fn iv_power(x: f32, n: u32, up: bool) -> f32 {
    var base = x;
    var result = 1.0;
    var first = true;
    for (var k = n; k != 0u; k >>= 1u) {
        if (k & 1u) == 1u {
            let product = select(max(iv_mul_down(result, base), 0.0), iv_mul_up(result, base), up);
            result = select(product, base, first);
            first = false;
        }
        if k > 1u {
            base = select(max(iv_mul_down(base, base), 0.0), iv_mul_up(base, base), up);
        }
    }
    return result;
}

// A lower bound on x^n for odd n and any sign of x.
fn iv_odd_power_down(x: f32, n: u32) -> f32 {
    if x >= 0.0 {
        return iv_power(x, n, false);
    }
    return -iv_power(-x, n, true);
}

// a^n for an integer n (never 0 or 1: the IR folds those): even powers
// are tight across zero, odd ones monotone, and a negative power is the
// reciprocal of the positive one.
fn iv_powi(a: vec2<f32>, n: i32) -> vec2<f32> {
    let m = u32(abs(n));
    var r: vec2<f32>;
    if (m & 1u) == 0u {
        let magnitudes = iv_abs(a);
        r = vec2<f32>(iv_power(magnitudes.x, m, false), iv_power(magnitudes.y, m, true));
    } else {
        r = vec2<f32>(iv_odd_power_down(a.x, m), -iv_odd_power_down(-a.y, m));
    }
    if n < 0 {
        return iv_div(vec2<f32>(1.0), r);
    }
    return r;
}

// sqrt of the part of `a` in [0, inf]; empty if none is.
fn iv_sqrt(a: vec2<f32>) -> vec2<f32> {
    if a.y < 0.0 {
        return iv_empty();
    }
    let lo = max(iv_down(sqrt(max(a.x, 0.0)), IV_SQRT_STEPS), 0.0);
    let hi = select(iv_up(sqrt(a.y), IV_SQRT_STEPS), a.y, iv_is_infinite(a.y));
    return vec2<f32>(lo, hi);
}

// How far exp(x) may be off: 3 + 2 |x| ULP, for |x| <= 128.
fn iv_exp_steps(x: f32) -> u32 {
    return 4u * (3u + 2u * u32(ceil(abs(x)))) + 1u;
}

// e^x, in [0, inf]; at least 1 for x >= 0, at most 1 for x <= 0. The ends
// are clamped to [-128, 128], where exp is 0 or inf to within its
// widening, so that no argument is infinite.
fn iv_exp(a: vec2<f32>) -> vec2<f32> {
    let x0 = clamp(a.x, -128.0, 128.0);
    let x1 = clamp(a.y, -128.0, 128.0);
    var lo = max(iv_down(exp(x0), iv_exp_steps(x0)), 0.0);
    var hi = iv_up(exp(x1), iv_exp_steps(x1));
    if a.x >= 0.0 {
        lo = max(lo, 1.0);
    }
    if a.y <= 0.0 {
        hi = min(hi, 1.0);
    }
    return vec2<f32>(lo, hi);
}

// Bounds on ln x for a normal or infinite x > 0.
fn iv_log_down(x: f32) -> f32 {
    let r = log(x);
    if x >= 0.5 && x <= 2.0 {
        return iv_down(r - IV_LOG_ERROR, 1u);
    }
    return iv_down(r, IV_LOG_STEPS);
}

fn iv_log_up(x: f32) -> f32 {
    if iv_is_infinite(x) {
        return x;
    }
    let r = log(x);
    if x >= 0.5 && x <= 2.0 {
        return iv_up(r + IV_LOG_ERROR, 1u);
    }
    return iv_up(r, IV_LOG_STEPS);
}

// The natural logarithm of the part of `a` in [0, inf]: empty when that is
// empty or just {0}, unbounded below when it reaches 0.
fn iv_ln(a: vec2<f32>) -> vec2<f32> {
    if a.y <= 0.0 {
        return iv_empty();
    }
    var lo = -frame.infinity;
    if a.x > 0.0 {
        lo = iv_log_down(a.x);
    }
    var hi = iv_log_up(a.y);
    if a.x >= 1.0 {
        lo = max(lo, 0.0);
    }
    if a.y <= 1.0 {
        hi = min(hi, 0.0);
    }
    return vec2<f32>(lo, hi);
}

// x^y over x >= 0 (`a.x >= 0`), as exp(y ln x): y and x each appear once,
// so this is the image's hull. 0^y is 0 for y > 0 and 1 for y = 0, and
// y < 0 makes it a pole; the zero-times-anything rule of `iv_mul` gives
// those limits where x reaches 0.
fn iv_pow_nonnegative(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    if a.y == 0.0 {
        let lo = select(1.0, 0.0, b.y > 0.0);
        let hi = select(0.0, 1.0, b.x <= 0.0 && 0.0 <= b.y);
        return vec2<f32>(lo, hi);
    }
    var r = iv_exp(iv_mul(b, iv_ln(a)));
    // Which side of 1 the power is on, from which sides x and y are on.
    if (a.x >= 1.0 && b.x >= 0.0) || (a.y <= 1.0 && b.y <= 0.0) {
        r.x = max(r.x, 1.0);
    }
    if (a.x >= 1.0 && b.y <= 0.0) || (a.y <= 1.0 && b.x >= 0.0) {
        r.y = min(r.y, 1.0);
    }
    return r;
}

// The real power with powf's rules, as on the CPU: over the part of `a` in
// [0, inf] the power proper; over its negative part, only the integers n
// in `b` count, where x^n = +-|x|^n. Empty when nothing remains.
fn iv_pow(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    var result = iv_empty();
    if a.y >= 0.0 {
        result = iv_pow_nonnegative(vec2<f32>(max(a.x, 0.0), a.y), b);
    }
    if a.x >= 0.0 || !(ceil(b.x) <= b.y) {
        return result;
    }
    let magnitude = iv_pow_nonnegative(vec2<f32>(max(-a.y, 0.0), -a.x), b);
    if !(magnitude.x <= magnitude.y) {
        return result;
    }
    if b.x == b.y {
        // One integer: its parity fixes the sign.
        return iv_hull(result, select(magnitude, -magnitude.yx, fract(0.5 * b.x) != 0.0));
    }
    return iv_hull(result, vec2<f32>(-magnitude.y, magnitude.y));
}

// The real cube root at one point, enclosed: |a|^(1/3) with the sign of a.
fn iv_cbrt_at(a: f32) -> vec2<f32> {
    let m = abs(a);
    var r: vec2<f32>;
    if m == 0.0 {
        r = vec2<f32>(0.0);
    } else if iv_is_infinite(m) {
        r = vec2<f32>(IV_MAX, m);
    } else {
        r = iv_pow_nonnegative(vec2<f32>(m), vec2<f32>(IV_THIRD_DOWN, IV_THIRD_UP));
    }
    return select(r, -r.yx, iv_is_negative(a));
}

// cbrt is increasing and has the sign of its argument.
fn iv_cbrt(a: vec2<f32>) -> vec2<f32> {
    var lo = iv_cbrt_at(a.x).x;
    var hi = iv_cbrt_at(a.y).y;
    if a.x >= 0.0 {
        lo = max(lo, 0.0);
    }
    if a.y <= 0.0 {
        hi = min(hi, 0.0);
    }
    return vec2<f32>(lo, hi);
}

// Whether some offset + k * 2 pi (k an integer) may lie in [a, b]; errs
// toward yes, by far more than the rounding of the test.
fn iv_may_meet(a: f32, b: f32, offset: f32) -> bool {
    let l = (a - offset) * IV_INV_TWO_PI;
    let u = (b - offset) * IV_INV_TWO_PI;
    let slack = 0x1p-16f * (1.0 + abs(l) + abs(u));
    return ceil(l - slack) <= floor(u + slack);
}

// sin (`cosine` false) or cos at one point |a| <= IV_SIN_REACH, enclosed:
// reduced by k 2 pi into [-pi, pi], then WGSL's error and the reduction's
// (2 pi's rounding k times, the roundings of k 2 pi and of the reduced
// value, and the clamp into [-pi, pi]; sin and cos are 1-Lipschitz) on
// both sides.
fn iv_sin_cos_at(a: f32, cosine: bool) -> vec2<f32> {
    let k = round(a * IV_INV_TWO_PI);
    let t = a - k * IV_TWO_PI;
    let reduced = clamp(t, -IV_PI_DOWN, IV_PI_DOWN);
    let lost = (abs(k) + abs(a) + 8.0) * 0x1p-22f + abs(t - reduced);
    let error = iv_up(IV_SIN_ERROR + lost, 4u);
    let s = select(sin(reduced), cos(reduced), cosine);
    return vec2<f32>(max(iv_down(s - error, 1u), -1.0), min(iv_up(s + error, 1u), 1.0));
}

// sin or cos over [a, b]: 1 or -1 where a maximum (at `peak` + k 2 pi) or
// a minimum may lie inside, else the ends' enclosures, since the function
// is monotone between extrema. [-1, 1] far from 0 and for NaN.
fn iv_periodic(a: vec2<f32>, cosine: bool) -> vec2<f32> {
    if !(max(abs(a.x), abs(a.y)) <= IV_SIN_REACH) {
        return vec2<f32>(-1.0, 1.0);
    }
    let peak = select(IV_HALF_PI_UP, 0.0, cosine);
    let trough = select(-IV_HALF_PI_UP, IV_PI_UP, cosine);
    let at_lo = iv_sin_cos_at(a.x, cosine);
    let at_hi = iv_sin_cos_at(a.y, cosine);
    var r = vec2<f32>(min(at_lo.x, at_hi.x), max(at_lo.y, at_hi.y));
    if iv_may_meet(a.x, a.y, trough) {
        r.x = -1.0;
    }
    if iv_may_meet(a.x, a.y, peak) {
        r.y = 1.0;
    }
    return r;
}

// In [-1, 1]; and, as on the CPU, sin x <= x for x >= 0, sin x <= 0 on
// [-pi, 0], and the same mirrored, which keep it tight near 0.
fn iv_sin(a: vec2<f32>) -> vec2<f32> {
    var r = iv_periodic(a, false);
    if a.y >= 0.0 && a.x >= -IV_PI_DOWN {
        r.y = min(r.y, a.y);
    }
    if a.x <= 0.0 && a.y <= IV_PI_DOWN {
        r.x = max(r.x, a.x);
    }
    if a.x >= 0.0 && a.y <= IV_PI_DOWN {
        r.x = max(r.x, 0.0);
    }
    if a.y <= 0.0 && a.x >= -IV_PI_DOWN {
        r.y = min(r.y, 0.0);
    }
    return r;
}

// In [-1, 1]; and cos x >= 1 - x^2 / 2, which keeps it tight near 0.
fn iv_cos(a: vec2<f32>) -> vec2<f32> {
    var r = iv_periodic(a, true);
    let m = iv_abs(a).y;
    r.x = max(r.x, iv_down(1.0 - iv_up(0.5 * iv_mul_up(m, m), 1u), 1u));
    return r;
}

// sin / cos, as WGSL's tan is inherited: whole where cos may vanish.
fn iv_tan(a: vec2<f32>) -> vec2<f32> {
    return iv_div(iv_sin(a), iv_cos(a));
}

// The angle of the point (x, y), enclosed: exact on the axes, WGSL's
// atan2 where it is bounded (both coordinates within 2^126), else the
// quadrant.
fn iv_angle(y: f32, x: f32) -> vec2<f32> {
    if y == 0.0 {
        return select(vec2<f32>(0.0), vec2<f32>(IV_PI_DOWN, IV_PI_UP), x < 0.0);
    }
    if x == 0.0 {
        let up = vec2<f32>(IV_HALF_PI_DOWN, IV_HALF_PI_UP);
        return select(up, -up.yx, y < 0.0);
    }
    if max(abs(x), abs(y)) <= IV_DIVISOR_MAX {
        let r = atan2(y, x);
        return vec2<f32>(iv_down(r, IV_ATAN_STEPS), iv_up(r, IV_ATAN_STEPS));
    }
    var r = select(vec2<f32>(IV_HALF_PI_DOWN, IV_PI_UP), vec2<f32>(0.0, IV_HALF_PI_UP), x > 0.0);
    return select(r, -r.yx, y < 0.0);
}

// atan2(y, x) with `a` as y, as on the CPU: [-pi, pi] when the box meets
// the branch cut (y = 0, x <= 0), else the hull of the corners' angles
// (the angle is monotone along each edge there), clamped by the signs.
fn iv_atan2(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    if b.x <= 0.0 && a.x <= 0.0 && a.y >= 0.0 {
        return vec2<f32>(-IV_PI_UP, IV_PI_UP);
    }
    var r = iv_hull(iv_hull(iv_angle(a.x, b.x), iv_angle(a.x, b.y)),
                    iv_hull(iv_angle(a.y, b.x), iv_angle(a.y, b.y)));
    r = clamp(r, vec2<f32>(-IV_PI_UP), vec2<f32>(IV_PI_UP));
    if a.x >= 0.0 {
        r.x = max(r.x, 0.0);
    }
    if a.y <= 0.0 {
        r.y = min(r.y, 0.0);
    }
    if b.x >= 0.0 {
        r = clamp(r, vec2<f32>(-IV_HALF_PI_UP), vec2<f32>(IV_HALF_PI_UP));
    }
    return r;
}

// Clamps the image of an odd increasing f over `a` with |f(x)| <= |x|
// (atan, tanh, asinh) to the identity and to the sign of x.
fn iv_within_identity(r: vec2<f32>, a: vec2<f32>) -> vec2<f32> {
    var c = r;
    if a.y >= 0.0 {
        c.y = min(c.y, a.y);
    } else {
        c.y = min(c.y, 0.0);
    }
    if a.x <= 0.0 {
        c.x = max(c.x, a.x);
    } else {
        c.x = max(c.x, 0.0);
    }
    return c;
}

// The same for |f(x)| >= |x| (asin, sinh, atanh).
fn iv_beyond_identity(r: vec2<f32>, a: vec2<f32>) -> vec2<f32> {
    var c = r;
    if a.x >= 0.0 {
        c.x = max(c.x, a.x);
    }
    if a.y <= 0.0 {
        c.y = min(c.y, a.y);
    }
    return c;
}

fn iv_atan(a: vec2<f32>) -> vec2<f32> {
    let r = vec2<f32>(iv_down(atan(a.x), IV_ATAN_STEPS), iv_up(atan(a.y), IV_ATAN_STEPS));
    let c = clamp(r, vec2<f32>(-IV_HALF_PI_UP), vec2<f32>(IV_HALF_PI_UP));
    return iv_within_identity(c, a);
}

// The part of `a` in [-1, 1]: its lower bound above its upper one if
// there is none.
fn iv_part_within_one(a: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(max(a.x, -1.0), min(a.y, 1.0));
}

// asin at one point of [-1, 1], as math.wgsl computes it: the angle of
// (sqrt((1 - x)(1 + x)), x).
fn iv_asin_at(a: f32) -> vec2<f32> {
    let x = vec2<f32>(a);
    let one = vec2<f32>(1.0);
    return iv_atan2(x, iv_sqrt(iv_mul(iv_sub(one, x), iv_add(one, x))));
}

fn iv_acos_at(a: f32) -> vec2<f32> {
    let x = vec2<f32>(a);
    let one = vec2<f32>(1.0);
    return iv_atan2(iv_sqrt(iv_mul(iv_sub(one, x), iv_add(one, x))), x);
}

// asin of the part of `a` in [-1, 1], which it maps increasingly; empty
// if none is.
fn iv_asin(a: vec2<f32>) -> vec2<f32> {
    let x = iv_part_within_one(a);
    if !(x.x <= x.y) {
        return iv_empty();
    }
    let r = vec2<f32>(iv_asin_at(x.x).x, iv_asin_at(x.y).y);
    let c = clamp(r, vec2<f32>(-IV_HALF_PI_UP), vec2<f32>(IV_HALF_PI_UP));
    return iv_beyond_identity(c, x);
}

// acos of the part of `a` in [-1, 1], which it maps decreasingly.
fn iv_acos(a: vec2<f32>) -> vec2<f32> {
    let x = iv_part_within_one(a);
    if !(x.x <= x.y) {
        return iv_empty();
    }
    let r = vec2<f32>(iv_acos_at(x.y).x, iv_acos_at(x.x).y);
    return clamp(r, vec2<f32>(0.0), vec2<f32>(IV_PI_UP));
}

// (e^x - e^-x) / 2 at one point, as WGSL's sinh is inherited.
fn iv_sinh_at(a: f32) -> vec2<f32> {
    let x = vec2<f32>(a);
    return iv_mul(iv_sub(iv_exp(x), iv_exp(-x)), vec2<f32>(0.5));
}

fn iv_cosh_at(a: f32) -> vec2<f32> {
    let x = vec2<f32>(a);
    return iv_mul(iv_add(iv_exp(x), iv_exp(-x)), vec2<f32>(0.5));
}

// 1 - 2 / (e^2x + 1) at one point.
fn iv_tanh_at(a: f32) -> vec2<f32> {
    let one = vec2<f32>(1.0);
    let two = vec2<f32>(2.0);
    return iv_sub(one, iv_div(two, iv_add(iv_exp(iv_mul(two, vec2<f32>(a))), one)));
}

// ln(|x| + sqrt(x^2 + 1)) with the sign of x, at one point.
fn iv_asinh_at(a: f32) -> vec2<f32> {
    let m = vec2<f32>(abs(a));
    let r = iv_ln(iv_add(m, iv_sqrt(iv_add(iv_sqr(m), vec2<f32>(1.0)))));
    return select(r, -r.yx, iv_is_negative(a));
}

// ln(x + sqrt((x - 1)(x + 1))) at one point x >= 1.
fn iv_acosh_at(a: f32) -> vec2<f32> {
    let x = vec2<f32>(a);
    let one = vec2<f32>(1.0);
    return iv_ln(iv_add(x, iv_sqrt(iv_mul(iv_sub(x, one), iv_add(x, one)))));
}

// ln((1 + x) / (1 - x)) / 2 at one point of [-1, 1].
fn iv_atanh_at(a: f32) -> vec2<f32> {
    let x = vec2<f32>(a);
    let one = vec2<f32>(1.0);
    return iv_mul(iv_ln(iv_div(iv_add(one, x), iv_sub(one, x))), vec2<f32>(0.5));
}

// The hyperbolic functions and their inverses are monotone (cosh on each
// side of 0), so their ends' enclosures bound them.
fn iv_sinh(a: vec2<f32>) -> vec2<f32> {
    return iv_beyond_identity(vec2<f32>(iv_sinh_at(a.x).x, iv_sinh_at(a.y).y), a);
}

// At least 1, its minimum at 0.
fn iv_cosh(a: vec2<f32>) -> vec2<f32> {
    let m = iv_abs(a);
    return vec2<f32>(max(iv_cosh_at(m.x).x, 1.0), iv_cosh_at(m.y).y);
}

fn iv_tanh(a: vec2<f32>) -> vec2<f32> {
    let r = vec2<f32>(iv_tanh_at(a.x).x, iv_tanh_at(a.y).y);
    return iv_within_identity(clamp(r, vec2<f32>(-1.0), vec2<f32>(1.0)), a);
}

fn iv_asinh(a: vec2<f32>) -> vec2<f32> {
    return iv_within_identity(vec2<f32>(iv_asinh_at(a.x).x, iv_asinh_at(a.y).y), a);
}

// acosh of the part of `a` in [1, inf]; empty if none is.
fn iv_acosh(a: vec2<f32>) -> vec2<f32> {
    if a.y < 1.0 {
        return iv_empty();
    }
    let lo = max(iv_acosh_at(max(a.x, 1.0)).x, 0.0);
    return vec2<f32>(lo, iv_acosh_at(a.y).y);
}

// atanh of the part of `a` in (-1, 1), an end at -+1 giving -+inf; empty
// if none is.
fn iv_atanh(a: vec2<f32>) -> vec2<f32> {
    let x = iv_part_within_one(a);
    if !(x.x <= x.y) || x.x == 1.0 || x.y == -1.0 {
        return iv_empty();
    }
    let r = vec2<f32>(iv_atanh_at(x.x).x, iv_atanh_at(x.y).y);
    return iv_beyond_identity(r, x);
}
