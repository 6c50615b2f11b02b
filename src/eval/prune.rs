//! Tapes pruned to a box (docs/method.md section 3), as fidget and MPR
//! (Keeter 2020) prune them for the 16-tree.
//!
//! In: a tape and the interval value of each of its instructions over a
//! box X (the slots [`Scratch::eval`](super::Scratch::eval) leaves).
//! Out: [`Tape::prune`]'s tape, in which every `min` or `max` that X
//! *decides* (both operands proper intervals, one wholly on the chosen
//! side of the other: `a.hi <= b.lo` picks a for `min`) reads the chosen
//! operand instead, and every instruction no output needs any more is
//! dropped; the rest keeps its order, so operands still precede their uses.
//!
//! What holds, for every box Y inside X (the cell's descendants) and every
//! point p of X:
//! - At p the pruned tape computes the full tape's number bit for bit
//!   (up to the sign of a zero that `min(0, -0)` picks), wherever the full
//!   tape's value is a number and the operands' values lie in their
//!   intervals over X (src/interval's invariant: everywhere but at poles).
//!   For an operand that p cannot make smaller than the chosen one, `min`
//!   returns the chosen one; where the dropped operand is NaN the full
//!   value is NaN and the pruned one may be a number.
//! - So the pruned tape's enclosure over Y holds every number the full
//!   tape takes on Y: a cell it discards has no zero of F, and pruning is
//!   exactly as sound as the full tape.
//! - Its enclosure over Y is the full tape's, not a narrower one: over Y
//!   the decided `min` of the full tape returns the chosen operand's
//!   interval too (inclusion isotonicity keeps Y's intervals on their
//!   sides). The exceptions are a dropped operand that is EMPTY over Y
//!   (F undefined there: the full tape discards the cell, the pruned one
//!   may keep it) or NaI (the full tape keeps it, the pruned one may
//!   not). Pruning saves time: the descendants evaluate fewer instructions.
//!
//! [`Tape::prune_exact`] is the stricter pruning that the screen-space
//! tiles (`src/render/tiles.rs`) evaluate points with: it decides a `min`
//! or `max` only where both operands are *sure* over X (every instruction
//! under them has a finite, proper interval and an argument inside its
//! op's domain, so each is a number at every point of X, inside its
//! interval) and one lies strictly on the chosen side. Then, at every
//! point of X and over every box Y inside X, the pruned tape computes the
//! full tape's value and enclosure bit for bit, NaN and the sign of zero
//! included: a picture drawn with it is the picture of the full tape.

use super::{Instruction, Tape};
use crate::interval::Interval;
use crate::ir::{BinaryOp, UnaryOp};

/// The buffers of [`Tape::prune`], one set per worker.
#[derive(Clone, Debug, Default)]
pub struct PruneScratch {
    /// Where each instruction's value is read after pruning: itself, or
    /// for a decided `min` or `max` the chosen operand's reading.
    alias: Vec<u32>,
    /// Whether an output still needs the instruction.
    live: Vec<bool>,
    /// The instruction's index in the pruned tape (for the live ones).
    renumber: Vec<u32>,
    /// Whether each instruction is sure over the box ([`Tape::prune_exact`]).
    sure: Vec<bool>,
}

impl Tape {
    /// Writes into `out` this tape pruned by the interval values `slots` of
    /// its instructions over a box (see the module doc), and says whether
    /// any `min` or `max` was decided; when none was, `out` is untouched,
    /// since the pruned tape would be this one.
    ///
    /// # Panics
    /// If `slots` is shorter than the tape.
    pub fn prune(&self, slots: &[Interval], scratch: &mut PruneScratch, out: &mut Tape) -> bool {
        let slots = &slots[..self.len()];
        self.prune_by(|op, a, b| chosen(op, slots[a], slots[b]), scratch, out)
    }

    /// [`Tape::prune`] deciding only the `min`s and `max`s whose operands
    /// are both sure over the box and strictly apart (see the module doc),
    /// so that the pruned tape's values are the full tape's bit for bit.
    /// The slots may be enclosures coarser than [`Interval`]'s (such as
    /// [`crate::interval::Coarse`]): whatever they decide, tight ones
    /// decide too.
    ///
    /// # Panics
    /// If `slots` is shorter than the tape.
    pub fn prune_exact<S: Copy + Into<Interval>>(
        &self,
        slots: &[S],
        scratch: &mut PruneScratch,
        out: &mut Tape,
    ) -> bool {
        let choices =
            |i: &Instruction| matches!(i, Instruction::Binary(BinaryOp::Min | BinaryOp::Max, ..));
        if !self.instructions.iter().any(choices) {
            return false;
        }
        let slots = &slots[..self.len()];
        let slot = |i: usize| -> Interval { slots[i].into() };
        let mut sure = std::mem::take(&mut scratch.sure);
        sure.clear();
        for (i, instruction) in self.instructions.iter().enumerate() {
            let operands_sure = instruction.operands().all(|a| sure[a as usize]);
            sure.push(operands_sure && is_sure(instruction, slot(i), &slot));
        }
        let decided = self.prune_by(
            |op, a, b| {
                let (x, y) = (slot(a), slot(b));
                let apart = x.hi < y.lo || y.hi < x.lo;
                (sure[a] && sure[b] && apart)
                    .then(|| chosen(op, x, y))
                    .flatten()
            },
            scratch,
            out,
        );
        scratch.sure = sure;
        decided
    }

    /// Prunes by `choose(op, a, b)`, the operand (left or right) that a
    /// `min` or `max` of slots a and b returns everywhere in the box, if
    /// one does.
    fn prune_by(
        &self,
        choose: impl Fn(BinaryOp, usize, usize) -> Option<Operand>,
        scratch: &mut PruneScratch,
        out: &mut Tape,
    ) -> bool {
        let alias = &mut scratch.alias;
        alias.clear();
        let mut decided = false;
        for (i, instruction) in self.instructions.iter().enumerate() {
            let read = match *instruction {
                Instruction::Binary(op @ (BinaryOp::Min | BinaryOp::Max), a, b) => {
                    match choose(op, a as usize, b as usize) {
                        Some(Operand::Left) => Some(a),
                        Some(Operand::Right) => Some(b),
                        None => None,
                    }
                }
                _ => None,
            };
            decided |= read.is_some();
            // Operands precede their uses, so an operand's reading is known.
            alias.push(read.map_or(i as u32, |operand| alias[operand as usize]));
        }
        if !decided {
            return false;
        }

        // A decided instruction is never marked: only what it reads is.
        let live = &mut scratch.live;
        live.clear();
        live.resize(self.len(), false);
        for &output in &self.outputs {
            live[alias[output as usize] as usize] = true;
        }
        for i in (0..self.len()).rev() {
            if live[i] {
                for operand in self.instructions[i].operands() {
                    live[alias[operand as usize] as usize] = true;
                }
            }
        }

        let renumber = &mut scratch.renumber;
        renumber.clear();
        renumber.resize(self.len(), u32::MAX);
        out.instructions.clear();
        for (i, instruction) in self.instructions.iter().enumerate() {
            if live[i] {
                renumber[i] = out.instructions.len() as u32;
                let moved = |operand: u32| renumber[alias[operand as usize] as usize];
                out.instructions.push(instruction.map_operands(moved));
            }
        }
        out.outputs.clear();
        out.outputs.extend(
            self.outputs
                .iter()
                .map(|&output| renumber[alias[output as usize] as usize]),
        );
        // The same params are passed to every pruned tape, so the count
        // need not shrink with the instructions.
        out.param_count = self.param_count;
        true
    }
}

/// Whether `instruction`, whose operands are sure, is sure with the
/// interval `value` over the box, given the intervals `slots` of its
/// operands: `value` is finite and proper (so no point of the box gives
/// an infinity, a NaN from one, or a pole), and every argument is inside
/// the op's domain (so no point gives a NaN either, nor `atan2` a zero of
/// the sign the interval cannot keep).
fn is_sure(instruction: &Instruction, value: Interval, slots: &impl Fn(usize) -> Interval) -> bool {
    let finite = value.lo.is_finite() && value.hi.is_finite() && value.lo <= value.hi;
    let arg = |a: u32| slots(a as usize);
    finite
        && match *instruction {
            Instruction::Unary(op, a) => {
                let x = arg(a);
                match op {
                    UnaryOp::Sqrt => x.lo >= 0.0,
                    UnaryOp::Ln => x.lo > 0.0,
                    UnaryOp::Asin | UnaryOp::Acos => -1.0 <= x.lo && x.hi <= 1.0,
                    UnaryOp::Acosh => x.lo >= 1.0,
                    UnaryOp::Atanh => -1.0 < x.lo && x.hi < 1.0,
                    _ => true,
                }
            }
            Instruction::Binary(op, a, b) => match op {
                BinaryOp::Div => arg(b).lo > 0.0 || arg(b).hi < 0.0,
                BinaryOp::Pow => arg(a).lo > 0.0,
                BinaryOp::Atan2 => arg(a).lo > 0.0 || arg(a).hi < 0.0 || arg(b).lo > 0.0,
                _ => true,
            },
            _ => true,
        }
}

enum Operand {
    Left,
    Right,
}

/// The operand that `op` (`min` or `max`) returns everywhere in a box where
/// its operands take values in `a` and `b`, if one does: its interval is
/// then also the interval of the result. EMPTY and NaI decide nothing, as
/// the result would not be the operand's interval.
fn chosen(op: BinaryOp, a: Interval, b: Interval) -> Option<Operand> {
    // Proper intervals only: `lo <= hi` is false for EMPTY and NaI.
    if !(a.lo <= a.hi && b.lo <= b.hi) {
        return None;
    }
    let (below, above) = match op {
        BinaryOp::Min => (Operand::Left, Operand::Right),
        _ => (Operand::Right, Operand::Left),
    };
    if a.hi <= b.lo {
        Some(below)
    } else if b.hi <= a.lo {
        Some(above)
    } else {
        None
    }
}

impl Instruction {
    /// The slots the instruction reads.
    fn operands(&self) -> impl Iterator<Item = u32> {
        let (a, b) = match *self {
            Instruction::Const(_) | Instruction::Var(_) | Instruction::Param(_) => (None, None),
            Instruction::Unary(_, a) | Instruction::PowI(a, _) => (Some(a), None),
            Instruction::Binary(_, a, b) => (Some(a), Some(b)),
        };
        a.into_iter().chain(b)
    }

    /// The instruction with every operand slot `s` replaced by `f(s)`.
    fn map_operands(self, f: impl Fn(u32) -> u32) -> Instruction {
        match self {
            Instruction::Unary(op, a) => Instruction::Unary(op, f(a)),
            Instruction::Binary(op, a, b) => Instruction::Binary(op, f(a), f(b)),
            Instruction::PowI(a, n) => Instruction::PowI(f(a), n),
            leaf => leaf,
        }
    }
}
