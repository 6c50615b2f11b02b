use std::collections::HashMap;

use proptest::prelude::*;

use super::*;
use crate::ir::{ParamId, MAX_EXPONENT, MAX_INTEGER_POWER};

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// `x^2 + y * z - sin(w) / p0` and `exp(p1 * x)`, and a node neither uses.
fn sample_context() -> (Context, Vec<NodeId>) {
    let mut c = Context::new();
    let [x, y, z, w] = Axis::ALL.map(|a| c.var(a));
    let unused = c.unary(UnaryOp::Cosh, z);
    let p0 = c.param(ParamId(0));
    let p1 = c.param(ParamId(1));
    let x2 = c.powi(x, 2);
    let yz = c.mul(y, z);
    let sum = c.add(x2, yz);
    let sw = c.unary(UnaryOp::Sin, w);
    let q = c.div(sw, p0);
    let f = c.sub(sum, q);
    let p1x = c.mul(p1, x);
    let g = c.unary(UnaryOp::Exp, p1x);
    assert!(unused < f);
    (c, vec![f, g, f])
}

#[test]
fn tape_keeps_only_reachable_nodes_in_order() {
    let (c, outputs) = sample_context();
    let tape = Tape::new(&c, &outputs);
    assert_eq!(tape.len(), c.len() - 1, "the cosh node is dropped");
    assert_eq!(tape.param_count(), 2);
    assert_eq!(tape.outputs()[0], tape.outputs()[2]);
    for (i, instruction) in tape.instructions().iter().enumerate() {
        let operands = match *instruction {
            Instruction::Unary(_, a) | Instruction::PowI(a, _) => vec![a],
            Instruction::Binary(_, a, b) => vec![a, b],
            _ => vec![],
        };
        assert!(
            operands.iter().all(|&a| (a as usize) < i),
            "{instruction:?} at {i}"
        );
    }
}

#[test]
fn point_eval_matches_the_context() {
    let (c, outputs) = sample_context();
    let mut eval = PointEvaluator::new(Tape::new(&c, &outputs));
    for (point, params) in [
        ([1.0, 2.0, 3.0, 0.5], [2.0, -1.0]),
        ([-0.3, 0.0, 7.0, -2.0], [0.25, 3.0]),
        ([0.0, 0.0, 0.0, 0.0], [0.0, 0.0]),
    ] {
        let got = eval.eval(point, &params).to_vec();
        for (&id, &value) in outputs.iter().zip(&got) {
            assert!(
                same(value, c.eval_point(id, point, &params)),
                "{id:?} at {point:?}"
            );
        }
    }
}

#[test]
fn interval_eval_of_a_point_box_holds_the_point_value() {
    let (c, outputs) = sample_context();
    let tape = Tape::new(&c, &outputs);
    let mut point = PointEvaluator::new(tape.clone());
    let mut boxed = IntervalEvaluator::new(tape);
    let p = [0.7, -1.5, 2.25, 3.0];
    let params = [1.5, 0.5];
    let values = point.eval(p, &params).to_vec();
    let enclosures = boxed.eval(p.map(Interval::point), &params);
    for (v, e) in values.iter().zip(enclosures) {
        assert!(
            e.contains(*v) && e.width() < 1e-12,
            "{v} not tightly in {e:?}"
        );
    }
}

#[test]
#[should_panic]
fn too_few_params_panic() {
    let (c, outputs) = sample_context();
    PointEvaluator::new(Tape::new(&c, &outputs)).eval([0.0; 4], &[1.0]);
}

/// The tape's powers are f64::powi's, the IR's meaning of `x^n`, bit for
/// bit, also for NaN, infinities, signed zeros, overflows, underflows and
/// results that round.
#[test]
fn powers_are_powi_bit_for_bit() {
    let edges = [
        0.0,
        -0.0,
        1e-200,
        -1e200,
        f64::INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE,
        -1.0,
    ];
    let values = (0..2000).map(|k| (k as f64 * 0.7318).sin() * 10f64.powi(k % 40 - 20));
    for a in edges.into_iter().chain(values) {
        for n in (-70..=70).chain([i32::MIN, i32::MAX, 65535, -65536]) {
            assert!(same(<f64 as Value>::powi(a, n), a.powi(n)), "{a:e}^{n}");
        }
    }
}

#[test]
fn a_deep_chain_evaluates_without_recursion() {
    let mut c = Context::new();
    let x = c.var(Axis::X);
    let y = c.var(Axis::Y);
    let mut acc = x;
    for i in 0..200_000 {
        acc = c.add(acc, if i % 2 == 0 { y } else { x });
    }
    let tape = Tape::new(&c, &[acc]);
    assert!(tape.len() > 200_000);
    let point = [0.5, 0.25, 0.0, 0.0];
    let expected = c.eval_point(acc, point, &[]);
    assert_eq!(
        PointEvaluator::new(tape.clone()).eval(point, &[])[0],
        expected
    );
    let enclosure = IntervalEvaluator::new(tape).eval(point.map(Interval::point), &[])[0];
    assert!(enclosure.contains(expected), "{enclosure:?}");
}

/// One step of a random DAG: an operation on two earlier nodes (picked
/// modulo the count so far), or a constant.
#[derive(Clone, Debug)]
struct Step {
    kind: usize,
    a: usize,
    b: usize,
    constant: f64,
    exponent: i32,
}

fn step() -> impl Strategy<Value = Step> {
    (
        0..UnaryOp::ALL.len() + BinaryOp::ALL.len() + 2,
        any::<usize>(),
        any::<usize>(),
        prop_oneof![-3.0..3.0f64, Just(0.5), Just(2.0)],
        prop_oneof![
            -MAX_INTEGER_POWER..=MAX_INTEGER_POWER,
            -MAX_EXPONENT..=MAX_EXPONENT
        ],
    )
        .prop_map(|(kind, a, b, constant, exponent)| Step {
            kind,
            a,
            b,
            constant,
            exponent,
        })
}

/// Builds the DAG through the context's constructors (which fold and
/// simplify); returns every node, leaves included.
fn build(steps: &[Step]) -> (Context, Vec<NodeId>) {
    let mut c = Context::new();
    let mut nodes: Vec<NodeId> = Axis::ALL.iter().map(|&a| c.var(a)).collect();
    nodes.push(c.param(ParamId(0)));
    for s in steps {
        let a = nodes[s.a % nodes.len()];
        let b = nodes[s.b % nodes.len()];
        let unary = UnaryOp::ALL.len();
        let binary = unary + BinaryOp::ALL.len();
        let node = match s.kind {
            k if k < unary => c.unary(UnaryOp::ALL[k], a),
            k if k < binary => c.binary(BinaryOp::ALL[k - unary], a, b),
            k if k == binary => c.powi(a, s.exponent),
            _ => c.constant(s.constant),
        };
        nodes.push(node);
    }
    (c, nodes)
}

/// A box of four sides from `side` (an interval and a point inside it),
/// and the point.
fn boxed(
    side: impl Strategy<Value = (Interval, f64)> + Clone,
) -> impl Strategy<Value = ([Interval; 4], [f64; 4])> {
    [side.clone(), side.clone(), side.clone(), side]
        .prop_map(|sides| (sides.map(|(x, _)| x), sides.map(|(_, p)| p)))
}

/// The point at `t` of the way across `x`.
fn within(x: Interval, t: f64) -> (Interval, f64) {
    (x, (x.lo + t * (x.hi - x.lo)).clamp(x.lo, x.hi))
}

/// A box of moderate size around a centre, and a point inside it.
fn box_and_point() -> impl Strategy<Value = ([Interval; 4], [f64; 4])> {
    let extent = || prop_oneof![Just(0.0), 0.0..1.0f64, 0.0..10.0f64];
    let side =
        (-3.0..3.0f64, extent(), extent(), 0.0..=1.0f64).prop_map(|(centre, below, above, t)| {
            within(Interval::new(centre - below, centre + above), t)
        });
    boxed(side)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Every node's point value at a point of the box is the context's,
    /// and lies in the node's interval value over the box, unless some
    /// value on the way is not finite (an overflow or a pole) or a
    /// negative zero (whose sign the intervals do not keep).
    #[test]
    fn interval_eval_encloses_point_eval(
        steps in prop::collection::vec(step(), 1..40),
        (bounds, point) in box_and_point(),
        param in -2.0..2.0f64,
    ) {
        let (c, nodes) = build(&steps);
        let tape = Tape::new(&c, &nodes);
        let params = [param];
        let values = PointEvaluator::new(tape.clone()).eval(point, &params).to_vec();
        for (&id, &v) in nodes.iter().zip(&values) {
            prop_assert!(same(v, c.eval_point(id, point, &params)), "{id:?}");
        }
        // Only nodes whose every input is clean are compared. The inputs
        // include nodes the context made itself while simplifying (`-a / b`
        // becomes `-(a / b)`), which are not in `nodes`.
        let mut clean: HashMap<NodeId, bool> = HashMap::new();
        for id in c.reachable_from(&nodes) {
            let v = c.eval_point(id, point, &params);
            let ok = v.is_finite()
                && !(v == 0.0 && v.is_sign_negative())
                && c.node(id).operands().all(|a| clean[&a]);
            clean.insert(id, ok);
        }
        let enclosures = IntervalEvaluator::new(tape).eval(bounds, &params).to_vec();
        for ((&id, v), e) in nodes.iter().zip(&values).zip(&enclosures) {
            prop_assert!(!clean[&id] || e.contains(*v), "{id:?} = {v:e} not in {e:?}; {c:?}");
        }
    }
}

/// Whether every instruction of `tape` at `point` is a finite number and
/// no negative zero: where src/interval's invariant puts each value in its
/// interval, so a decided `min` or `max` picks the same operand at the point.
fn clean_at(tape: &Tape, point: [f64; 4], params: &[f64]) -> bool {
    let mut scratch = Scratch::<f64>::default();
    scratch.eval(tape, point, params);
    scratch
        .slots()
        .iter()
        .all(|v| v.is_finite() && !(*v == 0.0 && v.is_sign_negative()))
}

/// `tape` pruned over `outer` (by [`Tape::prune_exact`] if `exact`, else
/// [`Tape::prune`]), if anything was pruned; a pruned tape is shorter.
fn pruned_over(tape: &Tape, outer: [Interval; 4], params: &[f64], exact: bool) -> Option<Tape> {
    let mut boxed = Scratch::<Interval>::default();
    boxed.eval(tape, outer, params);
    let (slots, scratch) = (boxed.slots(), &mut PruneScratch::default());
    let mut pruned = Tape::default();
    let decided = match exact {
        true => tape.prune_exact(slots, scratch, &mut pruned),
        false => tape.prune(slots, scratch, &mut pruned),
    };
    assert!(!decided || pruned.len() < tape.len());
    decided.then_some(pruned)
}

/// Checks a tape pruned over `outer` against the full tape, over the box
/// `inner` inside `outer` and at `point` inside `inner`: the pruned tape is
/// well formed and no longer; at a clean point ([`clean_at`]) it gives the
/// full tape's numbers; and over `inner` its enclosures hold those
/// numbers and lie inside the full tape's, except where the full tape's
/// is NaI (anything is inside) or EMPTY (the dropped operand was undefined
/// on `inner`, src/eval/prune.rs). Returns whether anything was pruned.
fn check_pruned(
    tape: &Tape,
    outer: [Interval; 4],
    inner: [Interval; 4],
    point: [f64; 4],
    params: &[f64],
) -> Result<bool, TestCaseError> {
    let Some(pruned) = pruned_over(tape, outer, params, false) else {
        return Ok(false);
    };
    prop_assert_eq!(pruned.outputs().len(), tape.outputs().len());
    for (i, instruction) in pruned.instructions().iter().enumerate() {
        let reads = match *instruction {
            Instruction::Unary(_, a) | Instruction::PowI(a, _) => vec![a],
            Instruction::Binary(_, a, b) => vec![a, b],
            _ => vec![],
        };
        prop_assert!(reads.iter().all(|&a| (a as usize) < i));
    }

    let mut points = Scratch::<f64>::default();
    let full_values = points.eval(tape, point, params).to_vec();
    let pruned_values = points.eval(&pruned, point, params).to_vec();
    let clean = clean_at(tape, point, params);
    let mut boxed = Scratch::<Interval>::default();
    let full_boxes = boxed.eval(tape, inner, params).to_vec();
    let pruned_boxes = boxed.eval(&pruned, inner, params).to_vec();
    for k in 0..full_values.len() {
        let (value, full, enclosure) = (full_values[k], full_boxes[k], pruned_boxes[k]);
        if clean {
            prop_assert!(
                value == pruned_values[k],
                "output {k}: {value:e} pruned to {:e}",
                pruned_values[k]
            );
            prop_assert!(
                enclosure.contains(value),
                "output {k}: {value:e} not in {enclosure:?}"
            );
        }
        if !full.is_nai() && !full.is_empty() {
            prop_assert!(
                !enclosure.is_nai() && full.lo <= enclosure.lo && enclosure.hi <= full.hi,
                "output {k}: pruned {enclosure:?} not inside {full:?}"
            );
        }
    }
    Ok(true)
}

/// Checks [`Tape::prune_exact`] over `outer` against the full tape: at
/// `point` (any point of `outer`, clean or not) the same bits, NaN for
/// NaN, and over `inner` the same enclosures. Returns whether anything
/// was pruned.
fn check_pruned_exact(
    tape: &Tape,
    (outer, inner): ([Interval; 4], [Interval; 4]),
    (point, params): ([f64; 4], &[f64]),
) -> Result<bool, TestCaseError> {
    let Some(pruned) = pruned_over(tape, outer, params, true) else {
        return Ok(false);
    };
    let mut boxed = Scratch::<Interval>::default();
    let mut points = Scratch::<f64>::default();
    let full_values = points.eval(tape, point, params).to_vec();
    let pruned_values = points.eval(&pruned, point, params).to_vec();
    for (k, (&full, &value)) in full_values.iter().zip(&pruned_values).enumerate() {
        prop_assert!(
            same(full, value),
            "output {k}: {full:e} pruned to {value:e}"
        );
    }
    let full_boxes = boxed.eval(tape, inner, params).to_vec();
    let pruned_boxes = boxed.eval(&pruned, inner, params).to_vec();
    for (k, (full, enclosure)) in full_boxes.iter().zip(&pruned_boxes).enumerate() {
        let equal = (full.is_nai() && enclosure.is_nai())
            || (same(full.lo, enclosure.lo) && same(full.hi, enclosure.hi));
        prop_assert!(equal, "output {k}: {full:?} pruned to {enclosure:?}");
    }
    Ok(true)
}

/// A box inside `outer` that holds `point`: each side shrunk towards the
/// point by the fractions `shrink` (0 keeps the side, 1 makes it the point).
fn inner_box(outer: [Interval; 4], point: [f64; 4], shrink: [(f64, f64); 4]) -> [Interval; 4] {
    std::array::from_fn(|i| {
        let (below, above) = shrink[i];
        let lo = point[i] - (1.0 - below) * (point[i] - outer[i].lo);
        let hi = point[i] + (1.0 - above) * (outer[i].hi - point[i]);
        Interval::new(
            lo.clamp(outer[i].lo, point[i]),
            hi.clamp(point[i], outer[i].hi),
        )
    })
}

fn shrink() -> impl Strategy<Value = [(f64, f64); 4]> {
    let side = (
        prop_oneof![Just(0.0), 0.0..1.0f64],
        prop_oneof![Just(0.0), 0.0..1.0f64],
    );
    [side.clone(), side.clone(), side.clone(), side]
}

/// The stdlib's shapes, each with arguments that meet its requirements,
/// as expressions of the point `q`.
const SHAPES: &[&str] = &[
    "hypersphere(q, 1)",
    "hypersphere_sdf(q, 0.8)",
    "hyperellipsoid(q, (1.2, 1, 0.8, 0.6))",
    "tesseract(q, 0.9)",
    "superellipsoid(q, 1, 3.5)",
    "hypercube(q, 0.7)",
    "duocylinder(q, 1, 0.8)",
    "spherinder(q, 1, 0.7)",
    "cubinder(q, 0.35, 1.2)",
    "torinder(q, 1, 0.4, 0.6)",
    "spheritorus(q, 1.1, 0.1)",
    "torisphere(q, 1, 0.4)",
    "tiger(q, 1, 1, 0.4)",
    "ditorus(q, 1.2, 0.5, 0.18)",
];

/// The stdlib's CSG helpers, as expressions of two fields `A` and `B`.
const COMBINATIONS: &[&str] = &[
    "union(A, B)",
    "intersection(A, B)",
    "difference(A, B)",
    "smooth_union(A, B, 0.25)",
    "smooth_intersection(A, B, 0.2)",
    "smooth_difference(A, B, 0.3)",
    "blend(A, B, 0.4)",
    "shell(union(A, B), 0.1)",
    "smooth_union(difference(A, hypersphere(p, 0.5)), B, 0.1)",
];

/// The tapes of every stdlib shape, and of each CSG helper on several
/// pairs of them (the second shape moved, so that their surfaces cross).
fn stdlib_tapes() -> &'static [Tape] {
    static TAPES: std::sync::OnceLock<Vec<Tape>> = std::sync::OnceLock::new();
    TAPES.get_or_init(|| {
        let shape = |i: usize, q: &str| SHAPES[i % SHAPES.len()].replace('q', q);
        let mut fields: Vec<String> = (0..SHAPES.len()).map(|i| shape(i, "p")).collect();
        for (c, combination) in COMBINATIONS.iter().enumerate() {
            for i in 0..SHAPES.len() {
                let a = shape(i, "p");
                let b = shape(i + 1 + c, "(p - (0.4, 0.2, 0, -0.3))");
                fields.push(combination.replace('A', &a).replace('B', &b));
            }
        }
        let mut text = String::from("import \"shapes\";\n");
        for (i, field) in fields.iter().enumerate() {
            text += &format!("surface s{i} {{ f(p) = {field}; domain = box(-2, 2); }}\n");
        }
        text += "camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }\n";
        let checked = crate::check::check_source("stdlib_tapes.imp4", &text);
        let scene = checked
            .scene
            .unwrap_or_else(|| panic!("{:?}", checked.problems));
        scene
            .surfaces
            .iter()
            .map(|s| Tape::new(&s.field.context, &[s.field.root]))
            .collect()
    })
}

/// A box of the stdlib scenes' domain [-2, 2]^4, of any size from a
/// 16-tree leaf's to the whole, and a point inside it.
fn cell_and_point() -> impl Strategy<Value = ([Interval; 4], [f64; 4])> {
    let side = (-2.0..2.0f64, 0.01..2.0f64, 0.0..=1.0f64).prop_map(|(centre, half, t)| {
        within(
            Interval::new((centre - half).max(-2.0), (centre + half).min(2.0)),
            t,
        )
    });
    boxed(side)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Pruning random DAGs (`min` and `max` among their operations), with
    /// every node an output and with the last alone (so that pruning
    /// drops instructions no output needs).
    #[test]
    fn pruned_random_tapes_agree_with_the_full_tape(
        steps in prop::collection::vec(step(), 1..40),
        (outer, point) in box_and_point(),
        shrink in shrink(),
        param in -2.0..2.0f64,
    ) {
        let (c, nodes) = build(&steps);
        let inner = inner_box(outer, point, shrink);
        for outputs in [&nodes[..], &nodes[nodes.len() - 1..]] {
            let tape = Tape::new(&c, outputs);
            check_pruned(&tape, outer, inner, point, &[param])?;
            check_pruned_exact(&tape, (outer, inner), (point, &[param]))?;
        }
    }

    /// Pruning the stdlib's shapes and CSG combinations over cells of any
    /// size.
    #[test]
    fn pruned_stdlib_tapes_agree_with_the_full_tape(
        index in any::<prop::sample::Index>(),
        (outer, point) in cell_and_point(),
        shrink in shrink(),
    ) {
        let tape = index.get(stdlib_tapes());
        let inner = inner_box(outer, point, shrink);
        check_pruned(tape, outer, inner, point, &[])?;
        check_pruned_exact(tape, (outer, inner), (point, &[]))?;
    }
}

/// Pruning happens: the CSG combinations are decided over boxes away from
/// where their operands cross, and a decided tape is shorter.
#[test]
fn csg_tapes_prune_over_small_boxes() {
    let tapes = stdlib_tapes();
    let mut pruned = 0;
    let mut total = 0;
    for tape in &tapes[SHAPES.len()..] {
        for corner in [-2.0, -1.0, 0.5, 1.5] {
            let outer = [Interval::new(corner, corner + 0.25); 4];
            total += 1;
            if check_pruned(tape, outer, outer, [corner + 0.1; 4], &[]).unwrap() {
                pruned += 1;
            }
        }
    }
    assert!(pruned * 2 > total, "only {pruned} of {total} pruned");
}

/// The exact pruning decides the CSG combinations too, away from where
/// their operands cross, but not a `min` whose operand may be NaN at a
/// point of the box: `sqrt` of an interval that reaches below 0.
#[test]
fn exact_pruning_decides_sure_operands_only() {
    let tapes = stdlib_tapes();
    let mut pruned = 0;
    for tape in &tapes[SHAPES.len()..] {
        let outer = [Interval::new(1.5, 1.75); 4];
        pruned += usize::from(check_pruned_exact(tape, (outer, outer), ([1.6; 4], &[])).unwrap());
    }
    assert!(pruned > 0, "no CSG tape pruned exactly");
    let mut c = Context::new();
    let x = c.var(Axis::X);
    let root = c.unary(UnaryOp::Sqrt, x);
    let low = c.constant(-1.0);
    let f = c.binary(BinaryOp::Min, root, low);
    let tape = Tape::new(&c, &[f]);
    let outer = [Interval::new(-1.0, 1.0); 4];
    let mut boxed = Scratch::<Interval>::default();
    boxed.eval(&tape, outer, &[]);
    let mut out = Tape::default();
    let mut scratch = PruneScratch::default();
    // The interval pruning takes `-1` (sqrt's interval is [0, 1]) ...
    assert!(tape.prune(boxed.slots(), &mut scratch, &mut out));
    // ... which is -1 at x = -0.5, where the full tape's min is NaN.
    assert!(!tape.prune_exact(boxed.slots(), &mut scratch, &mut out));
}
