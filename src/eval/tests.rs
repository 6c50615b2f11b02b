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

/// A box of moderate size around a centre, and a point inside it.
fn box_and_point() -> impl Strategy<Value = ([Interval; 4], [f64; 4])> {
    let side = (
        -3.0..3.0f64,
        prop_oneof![Just(0.0), 0.0..1.0f64, 0.0..10.0f64],
        prop_oneof![Just(0.0), 0.0..1.0f64, 0.0..10.0f64],
        0.0..=1.0f64,
    )
        .prop_map(|(centre, below, above, t)| {
            let x = Interval::new(centre - below, centre + above);
            (x, (x.lo + t * (x.hi - x.lo)).clamp(x.lo, x.hi))
        });
    [side.clone(), side.clone(), side.clone(), side]
        .prop_map(|sides| (sides.map(|(x, _)| x), sides.map(|(_, p)| p)))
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
