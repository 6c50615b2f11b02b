//! The cells the surface may pass through: an octree over the slice's
//! cube, refined by intervals down to its depth.
//!
//! In: a [`SliceField`], the [`Grid`] (the cube cut into 2^depth cells a
//! side) and the param values. Out: [`Leaves`]: the sorted keys of the
//! cells at the depth limit whose interval enclosure of G may contain 0,
//! and with certified roots the number of them whose topology intervals
//! cannot settle.
//!
//! What holds:
//! - A cell is split only if G's enclosure over it may contain 0 (NaN
//!   may, EMPTY may not), so every cell G vanishes in is kept, and kept
//!   cells are refined down to the depth limit, as the 16-tree is.
//! - A cell's children evaluate its tape pruned to it
//!   ([`Tape::prune`]): the same cells, for fewer instructions.
//! - A cell's topology is *settled* when one of G's partial derivatives
//!   keeps its sign over the cell: the surface there is then a graph over
//!   one face, with no hidden component or tunnel. The others are
//!   *ambiguous*, counted for `-v`.
//! - No more than [`MAX_CELLS`] cells are kept: past them the build stops.
//! - The keys come out sorted, so the mesh is the same on any thread count.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::field::SliceField;
use super::MAX_CELLS;
use crate::eval::{PruneScratch, Scratch, Tape};
use crate::interval::Interval;

/// The cube over the slice cut into `side`^3 cells of size `step`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Grid {
    pub origin: DVec3,
    pub step: f64,
    pub depth: u32,
}

impl Grid {
    /// Cells a side.
    pub fn side(&self) -> u32 {
        1 << self.depth
    }

    /// The point at `half` half-steps from the origin: corners have even
    /// coordinates, face centres two odd ones. One formula, so that every
    /// cell computes a shared point bit for bit.
    pub fn point(&self, half: [u32; 3]) -> DVec3 {
        let h = 0.5 * self.step;
        self.origin + DVec3::new(half[0] as f64, half[1] as f64, half[2] as f64) * h
    }

    pub fn corner(&self, index: [u32; 3]) -> DVec3 {
        self.point(index.map(|i| 2 * i))
    }
}

/// A cell's or corner's integer coordinates packed into one key.
pub fn key(index: [u32; 3]) -> u64 {
    u64::from(index[0]) | u64::from(index[1]) << 16 | u64::from(index[2]) << 32
}

pub fn unkey(key: u64) -> [u32; 3] {
    [key & 0xffff, key >> 16 & 0xffff, key >> 32 & 0xffff].map(|k| k as u32)
}

/// The kept cells at the depth limit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Leaves {
    pub cells: Vec<u64>,
    /// With certified roots, the kept cells whose topology is not settled.
    pub ambiguous: Option<usize>,
}

/// The build stopped: more than [`MAX_CELLS`] cells would be kept.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct TooManyCells;

/// The levels built one cell at a time before the rest is split among
/// the threads: 8^2 subtrees.
const SHARED_LEVELS: u32 = 2;

struct Refiner<'a> {
    grid: &'a Grid,
    params: &'a [f64],
    kept: AtomicUsize,
}

/// One thread's buffers.
#[derive(Default)]
struct Work {
    intervals: Scratch<Interval>,
    prune: PruneScratch,
}

impl Refiner<'_> {
    /// G's enclosure over the cell `index` of `level`, leaving the slots
    /// in `work` for pruning.
    fn enclosure(&self, work: &mut Work, tape: &Tape, level: u32, index: [u32; 3]) -> Interval {
        let (lo, hi) = cell_box(self.grid, level, index);
        let vars = [0, 1, 2].map(|a| Interval::new(lo[a], hi[a]));
        work.intervals.eval(
            tape,
            [vars[0], vars[1], vars[2], Interval::point(0.0)],
            self.params,
        )[0]
    }

    /// The kept leaves below cell `index` of `level`, into `out`.
    fn visit(
        &self,
        work: &mut Work,
        tape: &Tape,
        level: u32,
        index: [u32; 3],
        out: &mut Vec<u64>,
    ) -> Result<(), TooManyCells> {
        if !self.enclosure(work, tape, level, index).may_contain_zero() {
            return Ok(());
        }
        if level == self.grid.depth {
            if self.kept.fetch_add(1, Ordering::Relaxed) >= MAX_CELLS {
                return Err(TooManyCells);
            }
            out.push(key(index));
            return Ok(());
        }
        let mut pruned = Tape::default();
        let tape = match tape.prune(work.intervals.slots(), &mut work.prune, &mut pruned) {
            true => &pruned,
            false => tape,
        };
        for child in children(index) {
            self.visit(work, tape, level + 1, child, out)?;
        }
        Ok(())
    }
}

/// The box of cell `index` of `level`, from the grid's corners.
fn cell_box(grid: &Grid, level: u32, index: [u32; 3]) -> (DVec3, DVec3) {
    let shift = grid.depth - level;
    let lo = index.map(|i| i << shift);
    (grid.corner(lo), grid.corner(lo.map(|i| i + (1 << shift))))
}

fn children(index: [u32; 3]) -> impl Iterator<Item = [u32; 3]> {
    (0..8).map(move |c| [0, 1, 2].map(|a| 2 * index[a] + (c >> a & 1)))
}

/// The kept cells of `field` on `grid`; with `certified`, the ambiguous
/// ones counted too.
pub fn refine(
    field: &SliceField,
    grid: &Grid,
    params: &[f64],
    certified: bool,
) -> Result<Leaves, TooManyCells> {
    let refiner = Refiner {
        grid,
        params,
        kept: AtomicUsize::new(0),
    };
    // The top levels, one cell at a time, each with its pruned tape.
    let mut work = Work::default();
    let mut frontier = vec![([0u32; 3], field.value.clone())];
    let shared = SHARED_LEVELS.min(grid.depth);
    for level in 0..shared {
        let mut next = Vec::new();
        for (index, tape) in &frontier {
            if !refiner
                .enclosure(&mut work, tape, level, *index)
                .may_contain_zero()
            {
                continue;
            }
            let mut pruned = Tape::default();
            if !tape.prune(work.intervals.slots(), &mut work.prune, &mut pruned) {
                pruned = tape.clone();
            }
            next.extend(children(*index).map(|child| (child, pruned.clone())));
        }
        frontier = next;
    }
    let parts: Vec<Result<Vec<u64>, TooManyCells>> = frontier
        .par_iter()
        .map_init(Work::default, |work, (index, tape)| {
            let mut out = Vec::new();
            refiner.visit(work, tape, shared, *index, &mut out)?;
            Ok(out)
        })
        .collect();
    let mut cells = Vec::new();
    for part in parts {
        cells.extend(part?);
    }
    cells.sort_unstable();
    let ambiguous = certified.then(|| count_ambiguous(field, grid, params, &cells));
    Ok(Leaves { cells, ambiguous })
}

/// The cells over which no partial derivative of G keeps its sign.
fn count_ambiguous(field: &SliceField, grid: &Grid, params: &[f64], cells: &[u64]) -> usize {
    cells
        .par_iter()
        .map_init(Scratch::<Interval>::default, |scratch, &cell| {
            let (lo, hi) = cell_box(grid, grid.depth, unkey(cell));
            let vars = [0, 1, 2].map(|a| Interval::new(lo[a], hi[a]));
            let out = scratch.eval(
                &field.gradient,
                [vars[0], vars[1], vars[2], Interval::point(0.0)],
                params,
            );
            let settled = out[1..].iter().any(|d| d.lo > 0.0 || d.hi < 0.0);
            usize::from(!settled)
        })
        .sum()
}
