//! Batches of points: a tape evaluated at [`LANES`] points at once, one
//! f64 lane a point, so that the interpreter's dispatch is paid once per
//! instruction for all of them and the arithmetic runs in loops over
//! fixed-size arrays that the compiler vectorises.
//!
//! In: the lanes of each variable ([`Lanes`]). Out: each output's lanes,
//! through the generic [`super::Scratch`]. What holds: lane i computes
//! exactly what [`f64`]'s [`Value`] computes at point i, bit for bit: each
//! lane applies the very same operation.

use glam::DVec4;

use super::Value;
use crate::ir::{BinaryOp, UnaryOp};

/// How many points one evaluation takes.
pub const LANES: usize = 8;

/// One value at each of [`LANES`] points.
pub type Lanes = [f64; LANES];

/// The lanes of x, y, z and w at up to [`LANES`] `points`, the last
/// point repeated in the lanes left over.
pub fn variables(points: &[DVec4]) -> [Lanes; 4] {
    std::array::from_fn(|axis| std::array::from_fn(|i| points[i.min(points.len() - 1)][axis]))
}

#[inline(always)]
fn map(a: Lanes, f: impl Fn(f64) -> f64) -> Lanes {
    std::array::from_fn(|i| f(a[i]))
}

#[inline(always)]
fn zip(a: Lanes, b: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
    std::array::from_fn(|i| f(a[i], b[i]))
}

/// The common operations get a loop each with the operation known, which
/// vectorises; the rest apply the op lane by lane.
impl Value for Lanes {
    #[inline(always)]
    fn constant(x: f64) -> Lanes {
        [x; LANES]
    }

    #[inline(always)]
    fn unary(op: UnaryOp, a: Lanes) -> Lanes {
        match op {
            UnaryOp::Neg => map(a, |x| UnaryOp::Neg.apply(x)),
            UnaryOp::Abs => map(a, |x| UnaryOp::Abs.apply(x)),
            UnaryOp::Sqrt => map(a, |x| UnaryOp::Sqrt.apply(x)),
            _ => map(a, |x| op.apply(x)),
        }
    }

    #[inline(always)]
    fn binary(op: BinaryOp, a: Lanes, b: Lanes) -> Lanes {
        match op {
            BinaryOp::Add => zip(a, b, |x, y| BinaryOp::Add.apply(x, y)),
            BinaryOp::Sub => zip(a, b, |x, y| BinaryOp::Sub.apply(x, y)),
            BinaryOp::Mul => zip(a, b, |x, y| BinaryOp::Mul.apply(x, y)),
            BinaryOp::Div => zip(a, b, |x, y| BinaryOp::Div.apply(x, y)),
            BinaryOp::Min => zip(a, b, |x, y| BinaryOp::Min.apply(x, y)),
            BinaryOp::Max => zip(a, b, |x, y| BinaryOp::Max.apply(x, y)),
            _ => zip(a, b, |x, y| op.apply(x, y)),
        }
    }

    #[inline(always)]
    fn powi(a: Lanes, n: i32) -> Lanes {
        match n {
            2 => map(a, |x| <f64 as Value>::powi(x, 2)),
            _ => map(a, |x| <f64 as Value>::powi(x, n)),
        }
    }
}
