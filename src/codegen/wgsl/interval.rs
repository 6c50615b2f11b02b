//! The WGSL interval extension of a field: the body of `NAME_interval(lo,
//! hi)`, an enclosure of F over the box from `lo` to `hi`, which lets the
//! ray caster discard a stretch of ray only where F's enclosure over it
//! excludes 0.
//!
//! In: a field's DAG, walked by the shared emitter (`codegen::emit`).
//! Out: expressions over intervals held as `vec2<f32>` (x the lower bound,
//! y the upper one): each IR operation is a call of its helper in
//! interval.wgsl, `iv_` and the IR's name, with the IR's operands in the
//! IR's order, so the body computes the natural interval extension node by
//! node, and each helper's enclosure makes the whole one (docs/method.md
//! section 2.1).
//!
//! Invariants:
//! - A constant becomes the f32 interval around the f64 one (the greatest
//!   f32 at most c, the least at least c), so that the enclosure holds the
//!   f64 field's values, not those of its constants rounded to f32. Bounds
//!   are moved off the subnormals outward, as interval.wgsl expects; an
//!   infinite constant is an overflow, `[f32::MAX, inf]`, as on the CPU
//!   (src/codegen/rust.rs); NaN is a NaN interval.
//! - Bounds are written with WGSL's `f` suffix, which naga parses straight
//!   to f32: an unsuffixed literal is parsed to f64 first, and its two
//!   roundings could cross the bound.
//! - An integer power is `iv_sqr` for a square and `iv_powi` otherwise,
//!   which keep even powers tight across zero (`[-1, 2]^2 = [0, 4]`).

use super::{call, finite_f32};
use crate::codegen::emit::{Expr, Language, Operand, Place, Scope, Split};
use crate::ir::{BinaryOp, NodeId, UnaryOp};

/// WGSL's interval expressions, through interval.wgsl.
pub(super) struct WgslInterval;

impl Language for WgslInterval {
    const MAX_EXPR_LEN: usize = super::MAX_EXPR_LEN;
    /// As the point functions split theirs (`Wgsl`): drivers read these.
    const SPLIT: Split = Split::AllAtOnce;

    fn constant(&self, c: f64, _: Place) -> String {
        interval_literal(c)
    }

    fn unary(&mut self, op: UnaryOp, a: Operand<'_>) -> Expr {
        call(self, &format!("iv_{}", op.name()), &[a])
    }

    fn binary(&mut self, op: BinaryOp, a: Operand<'_>, b: Operand<'_>) -> Expr {
        call(self, &format!("iv_{}", op.name()), &[a, b])
    }

    fn power(&mut self, base: NodeId, n: i32, scope: &mut Scope) -> Expr {
        let base = self.place(scope.operand(base), Place::Argument);
        Expr::postfix(if n == 2 {
            format!("iv_sqr({base})")
        } else {
            format!("iv_powi({base}, {n})")
        })
    }
}

/// The interval around constant `c`, as a WGSL `vec2<f32>`.
fn interval_literal(c: f64) -> String {
    if c.is_nan() {
        return "vec2<f32>(frame.not_a_number)".to_string();
    }
    let (lo, hi) = f32_bounds(c);
    if lo == hi {
        format!("vec2<f32>({})", bound(lo))
    } else {
        format!("vec2<f32>({}, {})", bound(lo), bound(hi))
    }
}

/// The greatest f32 at most `c` and the least f32 at least `c`, moved off
/// the subnormals outward; an infinite `c` is an overflow, beyond
/// `f32::MAX`, as a value beyond f32's range is.
fn f32_bounds(c: f64) -> (f32, f32) {
    let near = c as f32;
    let lo = if f64::from(near) > c {
        near.next_down()
    } else {
        near
    };
    let hi = if f64::from(near) < c {
        near.next_up()
    } else {
        near
    };
    let lo = if lo == f32::INFINITY { f32::MAX } else { lo };
    let hi = if hi == f32::NEG_INFINITY {
        f32::MIN
    } else {
        hi
    };
    (normal_down(lo), -normal_down(-hi))
}

/// `x`, or the next zero or normal float below it if it is subnormal.
fn normal_down(x: f32) -> f32 {
    if x == 0.0 || x.abs() >= f32::MIN_POSITIVE {
        x
    } else if x < 0.0 {
        -f32::MIN_POSITIVE
    } else {
        0.0
    }
}

/// One bound as WGSL: an f32 literal, or the frame's infinity.
fn bound(x: f32) -> String {
    if x == f32::INFINITY {
        "frame.infinity".to_string()
    } else if x == f32::NEG_INFINITY {
        "-frame.infinity".to_string()
    } else {
        format!("{}f", finite_f32(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_become_the_f32_intervals_around_them() {
        assert_eq!(interval_literal(2.0), "vec2<f32>(2.0f)");
        assert_eq!(interval_literal(0.1), "vec2<f32>(0.099999994f, 0.1f)");
        assert_eq!(interval_literal(-0.1), "vec2<f32>(-0.1f, -0.099999994f)");
        for c in [0.1, -0.1, 1.0 / 3.0, std::f64::consts::PI, 1e30, -7e-20] {
            let (lo, hi) = f32_bounds(c);
            assert!(f64::from(lo) <= c && c <= f64::from(hi), "{c}");
            assert_eq!(lo.next_up(), hi, "{c}: neighbours");
        }
    }

    #[test]
    fn constants_beyond_f32_are_overflows_and_subnormals_move_out() {
        assert_eq!(
            interval_literal(1e300),
            "vec2<f32>(340282346638528859811704183484516925440.0f, frame.infinity)"
        );
        assert_eq!(
            interval_literal(f64::NEG_INFINITY),
            "vec2<f32>(-frame.infinity, -340282346638528859811704183484516925440.0f)"
        );
        assert_eq!(interval_literal(f64::NAN), "vec2<f32>(frame.not_a_number)");
        assert_eq!(f32_bounds(1e-40), (0.0, f32::MIN_POSITIVE));
        assert_eq!(f32_bounds(-1e-300), (-f32::MIN_POSITIVE, 0.0));
    }
}
