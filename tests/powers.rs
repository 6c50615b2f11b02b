//! Integer powers `x^n` over the whole range the language accepts
//! (|n| <= MAX_EXPONENT): the point value, the gradient `n x^(n-1)` and the
//! interval enclosure agree, including where the power overflows to inf,
//! underflows to 0 or has a pole (0^-n).

use imp4::deriv::gradient;
use imp4::eval::{IntervalEvaluator, PointEvaluator, Tape};
use imp4::interval::Interval;
use imp4::ir::{Axis, Context, Node, MAX_EXPONENT};
use proptest::prelude::*;

fn exponent() -> impl Strategy<Value = i32> {
    prop_oneof![
        -MAX_EXPONENT..=MAX_EXPONENT,
        -70..70i32,
        prop_oneof![
            Just(MAX_EXPONENT),
            Just(-MAX_EXPONENT),
            Just(MAX_EXPONENT - 1),
            Just(1 - MAX_EXPONENT)
        ],
    ]
}

/// Bases where powers are interesting: near 1 (where huge powers stay
/// finite), zeros, tiny and huge magnitudes, both signs.
fn base() -> impl Strategy<Value = f64> {
    let near_one = (-1e-4..1e-4f64).prop_map(|d| 1.0 + d);
    prop_oneof![
        near_one.clone(),
        near_one.prop_map(|x| -x),
        -3.0..3.0f64,
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        Just(-1.0),
        (-300..300i32, any::<bool>()).prop_map(|(e, neg)| {
            let x = 10f64.powi(e);
            if neg {
                -x
            } else {
                x
            }
        }),
    ]
}

/// Equal, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// Within a relative 1e-9 (powi and powf differ by rounding, which grows
/// with n), or both the same infinity, or both zero, or both NaN.
fn close(a: f64, b: f64) -> bool {
    if a.is_finite() && b.is_finite() {
        (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) || (a.abs() < 1e-300 && b.abs() < 1e-300)
    } else {
        same(a, b)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    #[test]
    fn value_gradient_and_interval_of_x_to_the_n_agree(
        n in exponent(),
        x in base(),
        widths in (0.0..1e-3f64, 0.0..1e-3f64),
    ) {
        let mut ctx = Context::new();
        let var = ctx.var(Axis::X);
        let f = ctx.powi(var, n);
        // Within the limit, a power is one node (or folded away for n = 0, 1).
        prop_assert!(matches!(ctx.node(f), Node::PowI(_, m) if m == n) || n == 0 || n == 1);
        let g = gradient(&mut ctx, f);
        let point = [x, 0.0, 0.0, 0.0];

        // The value: the reference, both tapes, and f64::powi.
        let value = ctx.eval_point(f, point, &[]);
        prop_assert!(same(value, x.powi(n)), "{x}^{n} = {value}, powi {}", x.powi(n));
        let tape = Tape::new(&ctx, &[f, g[0]]);
        let out = PointEvaluator::new(tape.clone()).eval(point, &[]).to_vec();
        prop_assert!(same(out[0], value));

        // The gradient: the tape equals the reference bit for bit, and
        // both equal n x^(n-1) (x^(n-1) a real power past the limit).
        let slope = ctx.eval_point(g[0], point, &[]);
        prop_assert!(same(out[1], slope));
        let m = n - 1;
        let expected = if n == 0 {
            0.0
        } else if m.unsigned_abs() <= MAX_EXPONENT.unsigned_abs() {
            f64::from(n) * x.powi(m)
        } else {
            f64::from(n) * x.powf(f64::from(m))
        };
        prop_assert!(
            close(slope, expected),
            "d/dx {x}^{n} = {slope}, expected {expected}"
        );

        // The interval over a box around x, and over [x, x], contains the
        // point value wherever it is a value (0^-n is a pole: no real value).
        let pole = x == 0.0 && n < 0;
        let (below, above) = widths;
        let boxes = [
            Interval::point(x),
            Interval::new(x - below * x.abs(), x + above * x.abs()),
        ];
        for b in boxes {
            let vars = [b, Interval::point(0.0), Interval::point(0.0), Interval::point(0.0)];
            let e = IntervalEvaluator::new(tape.clone()).eval(vars, &[]).to_vec();
            prop_assert!(
                pole || value.is_nan() || e[0].contains(value),
                "{x}^{n} = {value:e} not in {:?} over {b:?}",
                e[0]
            );
            let slope_pole = x == 0.0 && m < 0;
            prop_assert!(
                slope_pole || slope.is_nan() || e[1].contains(slope),
                "d/dx {x}^{n} = {slope:e} not in {:?} over {b:?}",
                e[1]
            );
        }
    }
}

#[test]
fn the_largest_negative_powers_have_the_right_gradient() {
    // These wrapped (n - 1 past i32::MIN) or panicked before the limit.
    let mut ctx = Context::new();
    let var = ctx.var(Axis::X);
    for n in [-MAX_EXPONENT, i32::MIN, i32::MIN + 1, i32::MAX] {
        let f = ctx.powi(var, n);
        let g = gradient(&mut ctx, f);
        let slope = ctx.eval_point(g[0], [0.5, 0.0, 0.0, 0.0], &[]);
        let expected = if n > 0 { 0.0 } else { f64::NEG_INFINITY };
        assert_eq!(slope, expected, "d/dx x^{n} at 0.5");
        let at_one = ctx.eval_point(g[0], [1.0, 0.0, 0.0, 0.0], &[]);
        assert_eq!(at_one, f64::from(n), "d/dx x^{n} at 1");
    }
}

#[test]
fn folding_powers_never_overflows() {
    // (x^32768)^-65536 has the exponent -2^31, whose |n| overflowed i32.
    let mut ctx = Context::new();
    let x = ctx.var(Axis::X);
    let inner = ctx.powi(x, 1 << 15);
    let outer = ctx.powi(inner, -MAX_EXPONENT);
    assert!(matches!(ctx.node(outer), Node::PowI(a, n) if a == inner && n == -MAX_EXPONENT));
    // A real power with a constant exponent of -2^31 (`x^(-2147483648.0)`).
    let exponent = ctx.constant(f64::from(i32::MIN));
    let real = ctx.binary(imp4::ir::BinaryOp::Pow, x, exponent);
    assert_eq!(ctx.eval_point(real, [2.0, 0.0, 0.0, 0.0], &[]), 0.0);
    let checked = imp4::check::check_source(
        "power.imp4",
        "surface s { f(p) = p.x^(-2147483648.0) + p.y^-2147483648.0 - 1; domain = box(-2, 2); }
         camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }
         light point { position = (4, 4, 4, 4); }",
    );
    assert!(checked.scene.is_some(), "{:?}", checked.problems);
}
