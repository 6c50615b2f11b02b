// The IR's operations that WGSL has no builtin for, or whose builtin
// differs from the IR's point semantics (src/ir/expr.rs). The generated
// field functions call them.

// -1, 0 or 1 by the sign of a: the IR's `sign`.
fn sign_of(a: f32) -> f32 {
    return select(select(select(0.0, -1.0, a < 0.0), 1.0, a > 0.0), a, a != a);
}

// The IR's min and max propagate NaN, unlike WGSL's.
fn min_nan(a: f32, b: f32) -> f32 {
    return select(min(a, b), a + b, a != a || b != b);
}

fn max_nan(a: f32, b: f32) -> f32 {
    return select(max(a, b), a + b, a != a || b != b);
}

// a^b with powf's rules: a negative base needs an integer exponent.
fn pow_real(a: f32, b: f32) -> f32 {
    if a >= 0.0 {
        return select(pow(a, b), 1.0, b == 0.0);
    }
    let magnitude = pow(-a, b);
    if b == floor(b) {
        return select(magnitude, -magnitude, fract(0.5 * b) != 0.0);
    }
    // NaN, like powf; computed, since WGSL cannot write a NaN literal.
    return sqrt(a);
}

fn cbrt(a: f32) -> f32 {
    return sign(a) * pow(abs(a), 1.0 / 3.0);
}

// asin and acos through atan2: WGSL only bounds its own asin and acos by
// atan2's 4096 ulps, and lavapipe's are 3e-4 off at 0.6, where its atan2
// is within 1e-6. NaN outside [-1, 1], like the IR.
fn asin_of(a: f32) -> f32 {
    return atan2(a, sqrt((1.0 - a) * (1.0 + a)));
}

fn acos_of(a: f32) -> f32 {
    return atan2(sqrt((1.0 - a) * (1.0 + a)), a);
}
