//! Flat tapes compiled from the field DAG, and evaluators that run them.
//!
//! In: a [`Context`] and the nodes to compute (`outputs`: F alone, or F
//! and its four partial derivatives for a gradient, or anything else).
//! Out: a [`Tape`], the reachable nodes renumbered into a flat list of
//! [`Instruction`]s in topological order, each writing the next slot; and
//! an [`Evaluator`] per number type that runs a tape for given variables
//! and param values, returning every output at once: [`PointEvaluator`]
//! (f64, the semantics of [`Context::eval_point`]) and
//! [`IntervalEvaluator`] (enclosures, for the 16-tree); [`Scratch`] runs
//! any tape with the same buffers, and [`Tape::prune`] (`prune.rs`)
//! simplifies a tape by the `min`s and `max`s an interval evaluation over a
//! box decided, for the 16-tree's sub-boxes of that box (and
//! [`Tape::prune_exact`] for the screen-space tiles, which evaluate points
//! with it); [`Lanes`] (`lanes.rs`) evaluates a tape at [`LANES`] points
//! at once.
//!
//! Invariants:
//! - Every operand of instruction `i` is a slot `< i`, so evaluation is one
//!   forward pass with no recursion, however deep the expression; a pruned
//!   tape keeps this order.
//! - Params are inputs of each evaluation, never baked into the tape.
//! - An evaluator allocates only when it is built: its slot buffer has
//!   the tape's length and is reused by every evaluation; a [`Scratch`]
//!   only grows to the longest tape it has run.
//!
//! One generic evaluator serves every number type through [`Value`], so
//! the inner loop (a single `match` per instruction) exists once.

mod lanes;
mod prune;
#[cfg(test)]
mod tests;

pub use lanes::{variables, Lanes, LANES};
pub use prune::PruneScratch;

use crate::interval::{self, Coarse, Interval};
use crate::ir::{Axis, BinaryOp, Context, Field, Node, NodeId, UnaryOp};

/// One step of a tape; it writes the slot with its own index. Operands
/// are slot indices (`u32`, as node ids are).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Instruction {
    Const(f64),
    Var(Axis),
    /// The param with this index in the evaluation's `params`.
    Param(u32),
    Unary(UnaryOp, u32),
    Binary(BinaryOp, u32, u32),
    PowI(u32, i32),
}

/// The nodes that some outputs depend on, flattened.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tape {
    instructions: Vec<Instruction>,
    outputs: Vec<u32>,
    /// One more than the largest param index used (0 when none is).
    param_count: usize,
}

impl Tape {
    /// Compiles the nodes that `outputs` depend on, in arena order (which
    /// is topological). The outputs may repeat and come in any order.
    pub fn new(context: &Context, outputs: &[NodeId]) -> Tape {
        let nodes = context.nodes();
        let end = outputs.iter().map(|id| id.index() + 1).max().unwrap_or(0);
        let mut live = vec![false; end];
        for id in outputs {
            live[id.index()] = true;
        }
        for i in (0..end).rev() {
            if live[i] {
                for operand in nodes[i].operands() {
                    live[operand.index()] = true;
                }
            }
        }
        // slot[i] is node i's slot, for the live nodes.
        let mut slot = vec![u32::MAX; end];
        let mut instructions = Vec::new();
        let mut param_count = 0;
        for (i, node) in nodes[..end].iter().enumerate() {
            if !live[i] {
                continue;
            }
            let s = |id: NodeId| slot[id.index()];
            let instruction = match *node {
                Node::Const(bits) => Instruction::Const(f64::from_bits(bits)),
                Node::Var(axis) => Instruction::Var(axis),
                Node::Param(p) => {
                    param_count = param_count.max(p.index() + 1);
                    Instruction::Param(p.0)
                }
                Node::Unary(op, a) => Instruction::Unary(op, s(a)),
                Node::Binary(op, a, b) => Instruction::Binary(op, s(a), s(b)),
                Node::PowI(a, n) => Instruction::PowI(s(a), n),
            };
            slot[i] = u32::try_from(instructions.len()).expect("fewer than 2^32 nodes");
            instructions.push(instruction);
        }
        Tape {
            instructions,
            outputs: outputs.iter().map(|id| slot[id.index()]).collect(),
            param_count,
        }
    }

    pub fn instructions(&self) -> &[Instruction] {
        &self.instructions
    }

    /// The slot of each output, in the order given to [`Tape::new`].
    pub fn outputs(&self) -> &[u32] {
        &self.outputs
    }

    pub fn len(&self) -> usize {
        self.instructions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.instructions.is_empty()
    }

    /// How many param values an evaluation needs at least.
    pub fn param_count(&self) -> usize {
        self.param_count
    }
}

/// A number type a tape can be evaluated in.
pub trait Value: Copy {
    /// A constant or param value.
    fn constant(x: f64) -> Self;
    fn unary(op: UnaryOp, a: Self) -> Self;
    fn binary(op: BinaryOp, a: Self, b: Self) -> Self;
    fn powi(a: Self, n: i32) -> Self;
}

impl Value for f64 {
    fn constant(x: f64) -> f64 {
        x
    }
    fn unary(op: UnaryOp, a: f64) -> f64 {
        op.apply(a)
    }
    fn binary(op: BinaryOp, a: f64, b: f64) -> f64 {
        op.apply(a, b)
    }
    fn powi(a: f64, n: i32) -> f64 {
        if n == 2 {
            a * a
        } else {
            powi(a, n)
        }
    }
}

/// `f64::powi(a, n)` bit for bit: compiler-rt's `__powidf2`, which
/// `f64::powi` calls for an `n` not known at compile time, written out
/// here so that it inlines. A branch around a call of `f64::powi` saves
/// nothing: LLVM makes the call on both sides and selects.
#[inline]
fn powi(mut a: f64, mut n: i32) -> f64 {
    let reciprocal = n < 0;
    let mut r = 1.0;
    loop {
        if n & 1 != 0 {
            r *= a;
        }
        n /= 2;
        if n == 0 {
            break;
        }
        a *= a;
    }
    if reciprocal {
        1.0 / r
    } else {
        r
    }
}

impl Value for Interval {
    /// A point, except that an infinite constant (an overflow, such as a
    /// folded `1 / 0`) stands for a value beyond `f64::MAX` rather than for
    /// no real at all, so `min(x, 1 / 0)` still encloses x.
    fn constant(x: f64) -> Interval {
        if x == f64::INFINITY {
            Interval::new(f64::MAX, x)
        } else if x == f64::NEG_INFINITY {
            Interval::new(x, -f64::MAX)
        } else {
            Interval::point(x)
        }
    }
    fn unary(op: UnaryOp, a: Interval) -> Interval {
        interval::unary(op, a)
    }
    fn binary(op: BinaryOp, a: Interval, b: Interval) -> Interval {
        interval::binary(op, a, b)
    }
    fn powi(a: Interval, n: i32) -> Interval {
        a.powi(n)
    }
}

/// [`Interval`]'s constants; the operations of [`Coarse`].
impl Value for Coarse {
    fn constant(x: f64) -> Coarse {
        Coarse(<Interval as Value>::constant(x))
    }
    fn unary(op: UnaryOp, a: Coarse) -> Coarse {
        Coarse::unary(op, a)
    }
    fn binary(op: BinaryOp, a: Coarse, b: Coarse) -> Coarse {
        Coarse::binary(op, a, b)
    }
    fn powi(a: Coarse, n: i32) -> Coarse {
        Coarse::powi(a, n)
    }
}

/// The tape of F and its gradient: outputs `[F, dF/dx, dF/dy, dF/dz, dF/dw]`,
/// sharing every subexpression between them.
pub fn gradient_tape(field: &Field) -> Tape {
    let mut context = field.context.clone();
    let [dx, dy, dz, dw] = crate::deriv::gradient(&mut context, field.root);
    Tape::new(&context, &[field.root, dx, dy, dz, dw])
}

/// The buffers of evaluations in the number type `T`, for any tape: every
/// instruction's slot and the outputs. An evaluation allocates only when a
/// tape is longer than every tape before it.
#[derive(Clone, Debug)]
pub struct Scratch<T> {
    slots: Vec<T>,
    results: Vec<T>,
}

impl<T> Default for Scratch<T> {
    fn default() -> Self {
        Scratch {
            slots: Vec::new(),
            results: Vec::new(),
        }
    }
}

impl<T: Value> Scratch<T> {
    /// Room for a tape of `len` instructions and `outputs` outputs.
    pub fn with_capacity(len: usize, outputs: usize) -> Self {
        Scratch {
            slots: Vec::with_capacity(len),
            results: Vec::with_capacity(outputs),
        }
    }

    /// Every output of `tape` at `vars` (x, y, z, w), with `params`
    /// indexed by [`crate::ir::ParamId`].
    ///
    /// # Panics
    /// If `params` is shorter than [`Tape::param_count`].
    pub fn eval(&mut self, tape: &Tape, vars: [T; 4], params: &[f64]) -> &[T] {
        let params = &params[..tape.param_count];
        let slots = &mut self.slots;
        slots.clear();
        for instruction in &tape.instructions {
            // Operands index earlier slots only, so each read is in bounds.
            let value = match *instruction {
                Instruction::Const(c) => T::constant(c),
                Instruction::Var(axis) => vars[axis.index()],
                Instruction::Param(p) => T::constant(params[p as usize]),
                Instruction::Unary(op, a) => T::unary(op, slots[a as usize]),
                Instruction::Binary(op, a, b) => {
                    T::binary(op, slots[a as usize], slots[b as usize])
                }
                Instruction::PowI(a, n) => T::powi(slots[a as usize], n),
            };
            slots.push(value);
        }
        self.results.clear();
        self.results
            .extend(tape.outputs.iter().map(|&s| slots[s as usize]));
        &self.results
    }

    /// The value of every instruction of the last evaluation, by index
    /// (what [`Tape::prune`] reads).
    pub fn slots(&self) -> &[T] {
        &self.slots
    }
}

/// Runs one tape in the number type `T`, reusing its buffers.
#[derive(Clone, Debug)]
pub struct Evaluator<T> {
    tape: Tape,
    scratch: Scratch<T>,
}

/// Evaluates at a point, exactly as [`Context::eval_point`] does.
pub type PointEvaluator = Evaluator<f64>;
/// Encloses the image of a box (4 intervals) for point param values.
pub type IntervalEvaluator = Evaluator<Interval>;

impl<T: Value> Evaluator<T> {
    pub fn new(tape: Tape) -> Self {
        let scratch = Scratch::with_capacity(tape.len(), tape.outputs.len());
        Evaluator { tape, scratch }
    }

    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// Every output of the tape at `vars`; see [`Scratch::eval`].
    pub fn eval(&mut self, vars: [T; 4], params: &[f64]) -> &[T] {
        self.scratch.eval(&self.tape, vars, params)
    }
}
