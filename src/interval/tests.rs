use std::f64::consts::PI;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

use super::*;

fn iv(lo: f64, hi: f64) -> Interval {
    Interval::new(lo, hi)
}

/// std's tanh and atan may round one ulp past the identity bounds
/// |f(x)| <= |x| that the enclosures use; found by the enclosure proptest.
#[test]
fn identity_bounds_leave_room_for_libm_rounding() {
    for x in [-7.639145677755438e-13, 7.639145677755438e-13, -1e-300, 3e-9] {
        let point = Interval::point(x);
        assert!(point.tanh().contains(x.tanh()), "tanh {x:e}");
        assert!(point.atan().contains(x.atan()), "atan {x:e}");
        assert!(point.sinh().contains(x.sinh()), "sinh {x:e}");
        assert!(point.asin().contains(x.asin()), "asin {x:e}");
    }
}

#[test]
fn tight_regressions() {
    assert_eq!(iv(-1.0, 2.0).powi(2), iv(0.0, 4.0));
    // Exact beyond Dekker's range too, by scaling.
    assert_eq!(iv(1e300, 1e300) * iv(0.5, 0.5), iv(5e299, 5e299));
    assert_eq!(iv(1e300, 1e300) / iv(2.0, 2.0), iv(5e299, 5e299));
    let (tiny, root) = (2f64.powi(-1000), 2f64.powi(-500));
    assert_eq!(iv(tiny, tiny).sqrt(), iv(root, root));
    assert_eq!(iv(1.0, 2.0) + iv(3.0, 4.0), iv(4.0, 6.0));
    assert_eq!(iv(1.0, 2.0) * iv(3.0, 4.0), iv(3.0, 8.0));
    assert_eq!(iv(-3.0, 2.0).abs(), iv(0.0, 3.0));
    assert_eq!(iv(-4.0, 9.0).sqrt(), iv(0.0, 3.0));
    assert_eq!(iv(-1.0, 1.0).ln().lo, f64::NEG_INFINITY);
    assert_eq!(iv(-0.1, 0.1).cos().hi, 1.0);
    let s = iv(0.0, PI).sin();
    assert!(s.contains(1.0) && s.hi == 1.0 && s.lo == 0.0, "{s:?}");
    assert_eq!(iv(0.0, 0.0).exp(), iv(1.0, 1.0));
    assert_eq!(iv(0.0, 0.0).sin(), iv(0.0, 0.0));
}

#[test]
fn division_domains() {
    assert_eq!(1.0 / iv(-1.0, 1.0), Interval::ENTIRE);
    assert_eq!(iv(1.0, 2.0) / iv(0.0, 1.0), iv(1.0, f64::INFINITY));
    assert_eq!(iv(1.0, 2.0) / iv(-1.0, 0.0), iv(f64::NEG_INFINITY, -1.0));
    assert!((iv(1.0, 2.0) / iv(0.0, 0.0)).is_empty());
    assert_eq!(iv(0.0, 0.0) / iv(-1.0, 1.0), iv(0.0, 0.0));
    assert_eq!(
        iv(1.0, 1.0) / iv(3.0, 3.0),
        iv(1.0 / 3.0, (1.0f64 / 3.0).next_up())
    );
}

#[test]
fn restricted_domains() {
    assert!(iv(-2.0, -1.0).sqrt().is_empty());
    assert!(iv(-2.0, 0.0).ln().is_empty());
    assert!(iv(2.0, 3.0).asin().is_empty());
    assert!(iv(1.0, 1.0).atanh().is_empty());
    assert_eq!(iv(0.5, 1.0).atanh().hi, f64::INFINITY);
    assert!(iv(0.0, 0.0).pow(iv(-2.0, -1.0)).is_empty());
    assert_eq!(iv(0.0, 0.0).pow(iv(0.0, 1.0)), iv(0.0, 1.0));
    assert_eq!(iv(0.0, 1.0).pow(iv(-1.0, -1.0)).hi, f64::INFINITY);
    // powf(-2, 3) = -8: the integers in y reach the negative part of x.
    assert!(iv(-2.0, -2.0).pow(iv(3.0, 3.0)).contains(-8.0));
    assert!(iv(-2.0, -1.0).pow(iv(0.5, 0.5)).is_empty());
    assert_eq!(iv(1.0, 2.0).tan().lo, f64::NEG_INFINITY);
    // atan2(±0, -0) is ±pi at a point, and an interval keeps no sign of zero.
    let origin = iv(0.0, 0.0).atan2(iv(0.0, 0.0));
    assert!(origin.contains(std::f64::consts::PI) && origin.contains(-std::f64::consts::PI));
}

#[test]
fn special_values_propagate() {
    let nai = Interval::point(f64::NAN);
    assert!(nai.is_nai() && nai.may_contain_zero());
    assert!(!Interval::EMPTY.may_contain_zero());
    assert!(Interval::ENTIRE.may_contain_zero());
    let x = iv(1.0, 2.0);
    for &op in UnaryOp::ALL {
        assert!(unary(op, Interval::NAI).is_nai(), "{op:?}");
        assert!(unary(op, Interval::EMPTY).is_empty(), "{op:?}");
    }
    for &op in BinaryOp::ALL {
        assert!(binary(op, Interval::NAI, x).is_nai(), "{op:?}");
        assert!(binary(op, x, Interval::NAI).is_nai(), "{op:?}");
        assert!(
            binary(op, Interval::NAI, Interval::EMPTY).is_nai(),
            "{op:?}"
        );
        assert!(binary(op, Interval::EMPTY, x).is_empty(), "{op:?}");
        assert!(binary(op, x, Interval::EMPTY).is_empty(), "{op:?}");
    }
    assert!(Interval::NAI.powi(2).is_nai() && Interval::EMPTY.powi(-3).is_empty());
    assert_eq!(x.hull(Interval::EMPTY), x);
    assert!(x.hull(Interval::NAI).is_nai());
}

#[test]
fn measures() {
    assert_eq!(iv(1.0, 3.0).width(), 2.0);
    assert_eq!(iv(1.0, 3.0).midpoint(), 2.0);
    assert_eq!(Interval::ENTIRE.midpoint(), 0.0);
    assert_eq!(iv(1.0, f64::INFINITY).midpoint(), f64::MAX);
    assert_eq!(Interval::EMPTY.width(), 0.0);
    assert!(Interval::point(f64::INFINITY).is_empty());
}

/// Finite numbers of every scale, exact small values included.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        -4.0..4.0f64,
        -1.0e6..1.0e6f64,
        -1.0e-300..1.0e-300f64,
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        Just(0.0),
        Just(1.0),
        Just(-1.0),
    ]
}

/// How far an end lies from the point: zero, tiny, moderate, huge or infinite.
fn reach() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        0.0..1.0e-9f64,
        0.0..1.0f64,
        0.0..100.0f64,
        (0.0..1.0f64).prop_map(|t| t * f64::MAX),
        Just(f64::INFINITY),
    ]
}

/// An interval and a point inside it.
fn interval_and_point() -> impl Strategy<Value = (Interval, f64)> {
    (number(), reach(), reach()).prop_map(|(p, below, above)| (iv(p - below, p + above), p))
}

/// The enclosure property for every operation at one sample: the f64
/// semantics at a point of the arguments lies in the interval result,
/// unless it is NaN or a pole: an infinity where no real value exists,
/// whose sign f64 takes from the sign of a zero (`1 / +0.0 = +inf` even
/// where the divisor interval is `[-1, 0]`).
fn check_all(
    (x, p): (Interval, f64),
    (y, q): (Interval, f64),
    n: i32,
) -> Result<(), TestCaseError> {
    let check = |what: &dyn Fn() -> String, point: f64, out: Interval, at_zero: bool| {
        let pole = point.is_infinite() && (out.is_empty() || at_zero);
        prop_assert!(
            point.is_nan() || pole || out.contains(point),
            "{}: point result {point:e} not in {out:?}",
            what()
        );
        Ok(())
    };
    for &op in UnaryOp::ALL {
        check(
            &|| format!("{op:?} {x:?} at {p:e}"),
            op.apply(p),
            unary(op, x),
            false,
        )?;
    }
    for &op in BinaryOp::ALL {
        // atan2 reads the signs of zeros, which intervals do not keep:
        // its interval takes every zero as +0.0.
        let (p, q) = if op == BinaryOp::Atan2 {
            (p + 0.0, q + 0.0)
        } else {
            (p, q)
        };
        check(
            &|| format!("{op:?} {x:?} {y:?} at {p:e}, {q:e}"),
            op.apply(p, q),
            binary(op, x, y),
            (op == BinaryOp::Div && q == 0.0) || (op == BinaryOp::Pow && p == 0.0 && q < 0.0),
        )?;
    }
    check(
        &|| format!("powi {x:?} {n} at {p:e}"),
        p.powi(n),
        x.powi(n),
        n < 0 && p == 0.0,
    )
}

fn exponent() -> impl Strategy<Value = i32> {
    prop_oneof![-70..70i32, any::<i32>()]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn every_op_encloses_its_point_semantics(
        a in interval_and_point(),
        b in interval_and_point(),
        n in exponent(),
    ) {
        check_all(a, b, n)?;
    }
}

proptest! {
    // 40,000 cases of 27 operations: over 10^6 samples.
    #![proptest_config(ProptestConfig::with_cases(40_000))]

    #[test]
    #[ignore = "a million samples; run with --ignored"]
    fn every_op_encloses_its_point_semantics_at_length(
        a in interval_and_point(),
        b in interval_and_point(),
        n in exponent(),
    ) {
        check_all(a, b, n)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// Dekker's product error is the exact one, which a fused
    /// multiply-add computes directly, wherever `round.rs` relies on it.
    #[test]
    fn two_product_error_is_exact(a in number(), b in number()) {
        let p = a * b;
        if round::splittable(a, b, p) {
            prop_assert_eq!(round::two_product_error(a, b, p), a.mul_add(b, -p));
        }
    }

    /// Directed products, quotients and square roots are the nearest
    /// floats on their side, inside Dekker's range or scaled into it: the
    /// fused multiply-add's exact residual says which side the
    /// rounded-to-nearest result fell on (exact while the residual cannot
    /// underflow, hence the bounds of 1e-289).
    #[test]
    fn directed_rounding_is_tight(a in number(), b in number()) {
        let normal = |x: f64| x.abs() >= f64::MIN_POSITIVE;
        let p = a * b;
        if p.is_finite() && p.abs() >= 1e-289 && normal(a) && normal(b) {
            let error = a.mul_add(b, -p);
            prop_assert_eq!(round::mul_down(a, b), if error < 0.0 { p.next_down() } else { p });
            prop_assert_eq!(round::mul_up(a, b), if error > 0.0 { p.next_up() } else { p });
        }
        let q = a / b;
        if q.is_finite() && q.abs() >= 1e-289 && a.abs() >= 1e-289 && normal(b) {
            // a / b - q has the sign of (a - q b) times the sign of b.
            let r = (-q).mul_add(b, a);
            let above = r != 0.0 && (r < 0.0) != (b < 0.0);
            let below = r != 0.0 && !above;
            prop_assert_eq!(round::div_down(a, b), if above { q.next_down() } else { q });
            prop_assert_eq!(round::div_up(a, b), if below { q.next_up() } else { q });
        }
        let x = a.abs();
        if x >= 1e-289 {
            let s = x.sqrt();
            let r = (-s).mul_add(s, x);
            prop_assert_eq!(round::sqrt_down(x), if r < 0.0 { s.next_down() } else { s });
            prop_assert_eq!(round::sqrt_up(x), if r > 0.0 { s.next_up() } else { s });
        }
    }
}

/// Whether `coarse` holds `tight` and lies within one float of it at
/// each end (an infinite end of `tight` stays as it is, or comes in from
/// an overflow only as far as `f64::MAX`).
fn coarsens(coarse: Interval, tight: Interval) -> bool {
    if tight.is_empty() || tight.is_nai() {
        return coarse == tight || (coarse.is_nai() && tight.is_nai());
    }
    let near = |a: f64, b: f64| a == b || a.next_up() == b || a.next_down() == b;
    coarse.lo <= tight.lo
        && tight.hi <= coarse.hi
        && near(coarse.lo, tight.lo)
        && near(coarse.hi, tight.hi)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]

    /// [`Coarse`] encloses [`Interval`]'s result of every operation, and
    /// is at most one float wider at each end.
    #[test]
    fn coarse_encloses_the_tight_result_within_a_float(
        (x, _) in interval_and_point(),
        (y, _) in interval_and_point(),
        n in exponent(),
    ) {
        let (cx, cy) = (Coarse(x), Coarse(y));
        for &op in UnaryOp::ALL {
            let (coarse, tight) = (Coarse::unary(op, cx).0, unary(op, x));
            prop_assert!(coarsens(coarse, tight), "{op:?} {x:?}: {coarse:?} against {tight:?}");
        }
        for &op in BinaryOp::ALL {
            let (coarse, tight) = (Coarse::binary(op, cx, cy).0, binary(op, x, y));
            prop_assert!(
                coarsens(coarse, tight),
                "{op:?} {x:?} {y:?}: {coarse:?} against {tight:?}"
            );
        }
        for n in [2, n] {
            let (coarse, tight) = (Coarse::powi(cx, n).0, x.powi(n));
            prop_assert!(coarsens(coarse, tight), "powi {x:?} {n}: {coarse:?} against {tight:?}");
        }
    }
}

#[test]
fn coarse_regressions() {
    let c = |lo, hi| Coarse(iv(lo, hi));
    // Exact results are widened by a float: the price of no error term.
    assert_eq!(
        Coarse::binary(BinaryOp::Add, c(1.0, 2.0), c(3.0, 4.0)).0,
        iv(4f64.next_down(), 6f64.next_up())
    );
    // A product with a zero end stays zero there, as does a square's.
    assert_eq!(
        Coarse::binary(BinaryOp::Mul, c(0.0, 2.0), c(3.0, f64::INFINITY))
            .0
            .lo,
        0.0
    );
    assert_eq!(Coarse::powi(c(-1.0, 2.0), 2).0, iv(0.0, 4f64.next_up()));
    assert_eq!(
        Coarse::unary(UnaryOp::Sqrt, c(-4.0, 9.0)).0,
        iv(0.0, 3f64.next_up())
    );
    // An overflow keeps a finite lower bound.
    assert_eq!(
        Coarse::binary(BinaryOp::Mul, c(1e300, 1e300), c(1e300, 1e300))
            .0
            .lo,
        f64::MAX
    );
}
