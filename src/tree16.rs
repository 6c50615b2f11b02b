//! The 16-tree (docs/method.md section 3): a surface's domain subdivided, by
//! halving all four sides, to a fixed depth, keeping only the cells whose
//! interval enclosure of F may contain 0.
//!
//! In: the domain box, a depth, the root's state and an [`Oracle`]
//! factory: each rayon worker builds its own oracle (its own evaluator
//! scratch), which answers "may F vanish on this box?" given the state its
//! parent handed down (`true` keeps the cell; a NaN enclosure keeps it, an
//! empty one — F undefined on the whole box — discards it), and gives a
//! kept cell's state for its children. [`Tree16::of_tape`] is the build of
//! a tape, whose state is the tape pruned to the cell ([`TapeOracle`],
//! `src/eval/prune.rs`): the same cells as the full tape in every cell,
//! for fewer instructions; given a [`Slice`], it also discards the cells
//! that the slice's hyperplane misses, which no ray of one view enters.
//! Out: a [`Tree16`] stored as flat arrays, ready for a GPU buffer:
//! `cells` level after level (the root first), each cell with the index
//! of its first kept child and a 16-bit mask of which children are kept;
//! the kept children are contiguous in the next level, in increasing child
//! number, so child c is at `first_child + popcount(mask & ((1 << c) - 1))`.
//!
//! Invariants:
//! - Every leaf (a cell at depth `depth`) is kept, and every cell that
//!   meets F = 0 has its kept ancestors (inclusion isotonicity; a pruned
//!   tape holds every value of F on the cell, so this survives pruning).
//! - Depth 0 is the root alone, kept without asking the oracle: plain
//!   sampling of the whole domain.
//! - A level is built after the one above it, split among the threads by
//!   runs of parents; only the states of two levels are alive at once,
//!   and a build's pruned tapes hold at most [`PRUNED_INSTRUCTIONS`].
//! - No level may exceed [`MAX_LEAVES`] cells: the build stops with
//!   [`TreeError::TooManyLeaves`] before allocating it.
//! - The depth is at most [`MAX_DEPTH`] (the language's `tree_depth` limit
//!   is this), so a ray's traversal fits a fixed array of one cursor per
//!   level.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use glam::DVec4;
use rayon::prelude::*;
use web_time::Instant;

use crate::eval::{PruneScratch, Scratch, Tape};
use crate::interval::Interval;
use crate::ir::Domain;

/// The deepest tree: 16^10 is 2^40 leaves, far past [`MAX_LEAVES`], so no
/// deeper tree could be kept anyway.
pub const MAX_DEPTH: u32 = crate::ir::settings::TREE_DEPTH.max();

/// The most cells one level (so the leaves) may hold: 8,388,608, at most
/// about 700 MB of cells (72 bytes each) in all, so that a too-deep tree
/// stops with an error instead of swapping. The CSG example's depth 6
/// keeps 4.7 million.
pub const MAX_LEAVES: usize = 1 << 23;

/// A hyperplane n . p = offset, thickened by `margin` on each side: the
/// points that the rays of one view can reach (every ray of a camera lies
/// in its hyperplane through `from` normal to `over`, docs/method.md
/// section 3), in a surface's own coordinates.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Slice {
    pub normal: DVec4,
    pub offset: f64,
    /// Covers the rays' rounding off the hyperplane, f64 on the CPU and
    /// f32 on the GPU, with room to spare.
    pub margin: f64,
}

impl Slice {
    /// Whether the thickened hyperplane meets the box [lo, hi]: n . p
    /// takes every value between its least and greatest over the box,
    /// which are at the corners chosen by the signs of n.
    pub fn meets(&self, lo: DVec4, hi: DVec4) -> bool {
        let positive = self.normal.cmpge(DVec4::ZERO);
        let least = self.normal.dot(DVec4::select(positive, lo, hi));
        let greatest = self.normal.dot(DVec4::select(positive, hi, lo));
        least - self.margin <= self.offset && self.offset <= greatest + self.margin
    }
}

/// How far a build is: `done` of the `total` boxes of level `level` (of
/// `depth`) tested.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct LevelProgress {
    pub level: u32,
    pub depth: u32,
    pub done: u64,
    pub total: u64,
}

/// One kept cell: its box and its kept children
/// `cells[first_child .. first_child + child_count()]`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Cell {
    pub lo: DVec4,
    pub hi: DVec4,
    pub first_child: u32,
    /// Bit c is set iff child c ([`Cell::child`]) is kept.
    pub child_mask: u16,
}

impl Cell {
    pub fn child_count(&self) -> u32 {
        self.child_mask.count_ones()
    }

    /// The index in `cells` of kept child `c`, or `None` if it was discarded.
    pub fn kept_child(&self, c: usize) -> Option<usize> {
        (self.child_mask & 1 << c != 0)
            .then(|| (self.first_child + kept_before(self.child_mask, c)) as usize)
    }

    pub fn centre(&self) -> DVec4 {
        0.5 * (self.lo + self.hi)
    }

    /// The radius of the bounding hypersphere about the centre: half the diagonal.
    pub fn radius(&self) -> f64 {
        0.5 * (self.hi - self.lo).length()
    }

    /// The `index`-th of the 16 children: bit a of `index` picks the upper
    /// half along axis a.
    pub fn child(&self, index: usize) -> Cell {
        let mid = self.centre();
        let mut lo = self.lo;
        let mut hi = mid;
        for axis in 0..4 {
            if index & (1 << axis) != 0 {
                lo[axis] = mid[axis];
                hi[axis] = self.hi[axis];
            }
        }
        Cell {
            lo,
            hi,
            first_child: 0,
            child_mask: 0,
        }
    }
}

/// How many of the children before `c` a `child_mask` keeps: kept child
/// c's offset from `first_child`.
pub fn kept_before(child_mask: u16, c: usize) -> u32 {
    (child_mask & ((1 << c) - 1)).count_ones()
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tree16 {
    pub depth: u32,
    /// All kept cells, level after level; `cells[0]` is the root.
    pub cells: Vec<Cell>,
    /// `cells[level_start[k] .. level_start[k + 1]]` is level k;
    /// `depth + 2` entries.
    pub level_start: Vec<usize>,
    pub stats: BuildStats,
    /// The hyperplane the build kept only the cells of, if any.
    pub slice: Option<Slice>,
}

/// What `-v` reports about a build.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuildStats {
    /// Cells tested: by the slice, if any, then by their enclosure.
    pub visited: u64,
    /// Kept cells per level, the root's level first.
    pub kept: Vec<usize>,
    pub time: Duration,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TreeError {
    /// Level `level` would keep `leaves` cells, more than [`MAX_LEAVES`].
    TooManyLeaves { level: u32, leaves: usize },
}

impl std::fmt::Display for TreeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TreeError::TooManyLeaves { level, leaves } => write!(
                f,
                "the 16-tree would keep {leaves} cells at depth {level}, more than the budget of \
                 {MAX_LEAVES}: lower `tree_depth` (or pass --tree-depth {})",
                level - 1
            ),
        }
    }
}

impl std::error::Error for TreeError {}

/// Answers, for one rayon worker, "may F vanish on this box?", given what
/// the box's parent handed down.
pub trait Oracle {
    /// What a kept cell hands to its children's tests: for a tape, the
    /// tape pruned to the cell ([`TapeOracle`]); `()` for a plain oracle.
    type State: Clone + Send + Sync;

    /// Whether F may vanish on `[lo, hi]`, a child of the cell whose state
    /// is `parent`: `true` keeps the box.
    fn may_vanish(&mut self, parent: &Self::State, lo: DVec4, hi: DVec4) -> bool;

    /// The state of the box last tested, which was kept and has children
    /// to test; `parent` is the state it was tested with.
    fn refine(&mut self, parent: &Self::State) -> Self::State;
}

/// A function of the box is an oracle that hands nothing down.
impl<F: FnMut(DVec4, DVec4) -> bool> Oracle for F {
    type State = ();

    fn may_vanish(&mut self, _: &(), lo: DVec4, hi: DVec4) -> bool {
        self(lo, hi)
    }

    fn refine(&mut self, _: &()) {}
}

/// The most instructions that the pruned tapes of one build may hold
/// together (16 bytes each: 128 MiB). Past it a kept cell hands its own
/// tape down unpruned, which is as sound, only slower: a tape of half a
/// million instructions pruned a little in every cell would otherwise
/// take gigabytes.
pub const PRUNED_INSTRUCTIONS: usize = 1 << 23;

/// The oracle of a tape's first output F with pruning (`src/eval/prune.rs`):
/// a box is tested on its parent's tape, and a kept box hands its
/// children that tape pruned by the box's own `min`s and `max`s that the
/// enclosure decides. Kept siblings whose pruned tapes are equal share one.
pub struct TapeOracle<'a> {
    params: &'a [f64],
    /// Boxes it misses are discarded before any evaluation.
    slice: Option<&'a Slice>,
    /// Instructions the build's pruned tapes may still take.
    budget: &'a AtomicUsize,
    /// Ends the build: once true, every box is discarded.
    cancelled: &'a (dyn Fn() -> bool + Sync),
    scratch: Scratch<Interval>,
    prune: PruneScratch,
    pruned: Tape,
    /// The parent whose children's pruned tapes `siblings` holds.
    parent: Option<Arc<Tape>>,
    siblings: Vec<Arc<Tape>>,
}

impl<'a> TapeOracle<'a> {
    pub fn new(
        params: &'a [f64],
        slice: Option<&'a Slice>,
        budget: &'a AtomicUsize,
        cancelled: &'a (dyn Fn() -> bool + Sync),
    ) -> TapeOracle<'a> {
        TapeOracle {
            params,
            slice,
            budget,
            cancelled,
            scratch: Scratch::default(),
            prune: PruneScratch::default(),
            pruned: Tape::default(),
            parent: None,
            siblings: Vec::new(),
        }
    }

    /// Takes `len` instructions from the budget, if it has them.
    fn take(&self, len: usize) -> bool {
        self.budget
            .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |left| {
                left.checked_sub(len)
            })
            .is_ok()
    }
}

impl Oracle for TapeOracle<'_> {
    type State = Arc<Tape>;

    /// NaI keeps the box, EMPTY (F undefined on the whole box) discards it.
    fn may_vanish(&mut self, parent: &Arc<Tape>, lo: DVec4, hi: DVec4) -> bool {
        if (self.cancelled)() || self.slice.is_some_and(|slice| !slice.meets(lo, hi)) {
            return false;
        }
        let sides = [0, 1, 2, 3].map(|i| Interval::new(lo[i], hi[i]));
        self.scratch.eval(parent, sides, self.params)[0].may_contain_zero()
    }

    fn refine(&mut self, parent: &Arc<Tape>) -> Arc<Tape> {
        if !parent.prune(self.scratch.slots(), &mut self.prune, &mut self.pruned) {
            return parent.clone();
        }
        if !self.parent.as_ref().is_some_and(|p| Arc::ptr_eq(p, parent)) {
            self.parent = Some(parent.clone());
            self.siblings.clear();
        }
        if let Some(same) = self.siblings.iter().find(|t| ***t == self.pruned) {
            return same.clone();
        }
        if !self.take(self.pruned.len()) {
            return parent.clone();
        }
        let tape = Arc::new(self.pruned.clone());
        self.siblings.push(tape.clone());
        tape
    }
}

impl Tree16 {
    /// Builds the tree of `domain` to `depth` levels, in parallel; see the
    /// module doc for the oracle, and [`Oracle`] for `root`, the state the
    /// root's children are tested with. Panics if `depth > MAX_DEPTH` (the
    /// checker and the command line reject such depths).
    pub fn build<M, O>(
        domain: &Domain,
        depth: u32,
        root: O::State,
        make_oracle: M,
    ) -> Result<Tree16, TreeError>
    where
        M: Fn() -> O + Sync + Send,
        O: Oracle,
    {
        Tree16::build_reporting(domain, depth, root, make_oracle, &|_| {})
    }

    /// The tree of the first output of `tape` (F) with `params`, pruning
    /// the tape cell by cell ([`TapeOracle`]), of the cells that `slice`
    /// meets if there is one; `progress` as in
    /// [`Tree16::build_reporting`]; once `cancelled` says so, every box is
    /// discarded, so that an unwanted build ends at once.
    pub fn of_tape(
        domain: &Domain,
        depth: u32,
        tape: &Tape,
        params: &[f64],
        slice: Option<&Slice>,
        progress: &(dyn Fn(LevelProgress) + Sync),
        cancelled: &(dyn Fn() -> bool + Sync),
    ) -> Result<Tree16, TreeError> {
        let budget = AtomicUsize::new(PRUNED_INSTRUCTIONS);
        let make_oracle = || TapeOracle::new(params, slice, &budget, cancelled);
        let tree =
            Tree16::build_reporting(domain, depth, Arc::new(tape.clone()), make_oracle, progress)?;
        Ok(Tree16 {
            slice: slice.copied(),
            ..tree
        })
    }

    /// [`Tree16::build`], saying how far it is: at the start of each level,
    /// then after every parent's 16 boxes, from the worker threads.
    pub fn build_reporting<M, O>(
        domain: &Domain,
        depth: u32,
        root: O::State,
        make_oracle: M,
        progress: &(dyn Fn(LevelProgress) + Sync),
    ) -> Result<Tree16, TreeError>
    where
        M: Fn() -> O + Sync + Send,
        O: Oracle,
    {
        assert!(depth <= MAX_DEPTH, "tree depth {depth} > {MAX_DEPTH}");
        let start = Instant::now();
        let root_cell = Cell {
            lo: domain.lo,
            hi: domain.hi,
            first_child: 0,
            child_mask: 0,
        };
        let mut cells = vec![root_cell];
        // The states of the cells of the level being split, in cell order.
        let mut states = vec![root];
        let mut level_start = vec![0, 1];
        let mut stats = BuildStats {
            visited: 0,
            kept: vec![1],
            time: Duration::ZERO,
        };
        for level in 1..=depth {
            let parents = level_start[level as usize - 1]..level_start[level as usize];
            // Leaves have no children to hand a state to.
            let refine = level < depth;
            let total = 16 * parents.len() as u64;
            let done = AtomicU64::new(0);
            let report = |done| {
                progress(LevelProgress {
                    level,
                    depth,
                    done,
                    total,
                })
            };
            report(0);
            // Runs of parents, a few per thread so that stealing evens out
            // cells of unequal cost, each giving one 16-bit mask of kept
            // children per parent and the kept children's states: the
            // parallel step's memory stays small, the cells are made after.
            let run = parents
                .len()
                .div_ceil(16 * rayon::current_num_threads())
                .max(1);
            let runs: Vec<(Vec<u16>, Vec<O::State>)> = cells[parents.clone()]
                .par_chunks(run)
                .zip(states.par_chunks(run))
                .map_init(&make_oracle, |oracle, (boxes, states)| {
                    let mut masks = Vec::with_capacity(boxes.len());
                    let mut kept = Vec::new();
                    for (parent, state) in boxes.iter().zip(states) {
                        let mut mask = 0u16;
                        for index in 0..16 {
                            let child = parent.child(index);
                            if oracle.may_vanish(state, child.lo, child.hi) {
                                mask |= 1 << index;
                                if refine {
                                    kept.push(oracle.refine(state));
                                }
                            }
                        }
                        masks.push(mask);
                        report(done.fetch_add(16, Ordering::Relaxed) + 16);
                    }
                    (masks, kept)
                })
                .collect();
            stats.visited += total;
            let count: usize = runs
                .iter()
                .flat_map(|(masks, _)| masks)
                .map(|m| m.count_ones() as usize)
                .sum();
            if count > MAX_LEAVES {
                return Err(TreeError::TooManyLeaves {
                    level,
                    leaves: count,
                });
            }
            cells.reserve(count);
            let masks = runs.iter().flat_map(|(masks, _)| masks);
            for (parent, &mask) in parents.zip(masks) {
                cells[parent].first_child = cells.len() as u32;
                cells[parent].child_mask = mask;
                let box_ = cells[parent];
                for index in (0..16).filter(|i| mask & (1 << i) != 0) {
                    cells.push(box_.child(index));
                }
            }
            states = runs.into_iter().flat_map(|(_, kept)| kept).collect();
            level_start.push(cells.len());
            stats.kept.push(count);
        }
        stats.time = start.elapsed();
        Ok(Tree16 {
            depth,
            cells,
            level_start,
            stats,
            slice: None,
        })
    }

    /// The kept leaves: the cells of the deepest level.
    pub fn leaves(&self) -> &[Cell] {
        let depth = self.depth as usize;
        &self.cells[self.level_start[depth]..self.level_start[depth + 1]]
    }

    pub fn is_leaf(&self, index: usize) -> bool {
        index >= self.level_start[self.depth as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact range of |p|^2 - 1 over a box: an ideal oracle for the unit sphere.
    fn sphere_oracle() -> impl FnMut(DVec4, DVec4) -> bool {
        |lo: DVec4, hi: DVec4| {
            let nearest = DVec4::ZERO.clamp(lo, hi);
            let farthest = lo.abs().max(hi.abs());
            nearest.length_squared() <= 1.0 && farthest.length_squared() >= 1.0
        }
    }

    #[test]
    fn children_tile_their_parent() {
        let domain = Domain {
            lo: DVec4::splat(-1.0),
            hi: DVec4::splat(3.0),
        };
        let tree = Tree16::build(&domain, 1, (), || |_: DVec4, _: DVec4| true).unwrap();
        assert_eq!(tree.stats.kept, vec![1, 16]);
        let volume: f64 = tree
            .leaves()
            .iter()
            .map(|c| (c.hi - c.lo).element_product())
            .sum();
        assert!((volume - 256.0).abs() < 1e-9);
        assert_eq!(tree.cells[0].child_count(), 16);
    }

    #[test]
    fn kept_child_finds_each_kept_box() {
        let domain = Domain {
            lo: DVec4::splat(-2.0),
            hi: DVec4::splat(2.0),
        };
        let tree = Tree16::build(&domain, 3, (), sphere_oracle).unwrap();
        for (index, cell) in tree.cells.iter().enumerate() {
            if tree.is_leaf(index) {
                continue;
            }
            let mut found = 0;
            for c in 0..16 {
                if let Some(child) = cell.kept_child(c) {
                    assert_eq!(tree.cells[child].lo, cell.child(c).lo);
                    assert_eq!(tree.cells[child].hi, cell.child(c).hi);
                    found += 1;
                }
            }
            assert_eq!(found, cell.child_count());
        }
    }

    #[test]
    fn sphere_leaves_grow_about_eightfold() {
        let domain = Domain {
            lo: DVec4::splat(-2.0),
            hi: DVec4::splat(2.0),
        };
        let tree = Tree16::build(&domain, 5, (), sphere_oracle).unwrap();
        let kept = &tree.stats.kept;
        let ratio = kept[5] as f64 / kept[4] as f64;
        assert!((6.0..10.0).contains(&ratio), "{kept:?}");
        for leaf in tree.leaves() {
            assert!(sphere_oracle()(leaf.lo, leaf.hi));
        }
    }

    #[test]
    fn budget_names_the_setting() {
        let domain = Domain {
            lo: DVec4::ZERO,
            hi: DVec4::ONE,
        };
        let error = Tree16::build(&domain, 6, (), || |_: DVec4, _: DVec4| true).unwrap_err();
        assert_eq!(
            error,
            TreeError::TooManyLeaves {
                level: 6,
                leaves: 1 << 24
            }
        );
        assert!(error.to_string().contains("tree_depth"));
    }

    /// The scene at `path` (from the crate's root) and its surfaces' tapes of F.
    fn scene_tapes(path: &str) -> (crate::ir::Scene, Vec<Tape>) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
        let scene = crate::check::check_file(&path).unwrap().scene.unwrap();
        let tapes = scene
            .surfaces
            .iter()
            .map(|s| Tape::new(&s.field.context, &[s.field.root]))
            .collect();
        (scene, tapes)
    }

    /// Pruning changes what the cells cost, not which are kept (the
    /// module doc of src/eval/prune.rs says why): the CSG example, whose
    /// tree prunes most, and every stdlib shape and CSG helper.
    #[test]
    fn pruned_trees_keep_the_cells_of_the_full_tape() {
        for (path, depth) in [("examples/csg.imp4", 4), ("tests/scenes/shapes.imp4", 3)] {
            let (scene, tapes) = scene_tapes(path);
            let params = scene.default_params();
            for (surface, tape) in scene.surfaces.iter().zip(&tapes) {
                let full_oracle = || {
                    let mut evaluator = crate::eval::IntervalEvaluator::new(tape.clone());
                    let params = &params;
                    move |lo: DVec4, hi: DVec4| {
                        let sides = [0, 1, 2, 3].map(|i| Interval::new(lo[i], hi[i]));
                        evaluator.eval(sides, params)[0].may_contain_zero()
                    }
                };
                let full = Tree16::build(&surface.domain, depth, (), full_oracle).unwrap();
                let pruned = Tree16::of_tape(
                    &surface.domain,
                    depth,
                    tape,
                    &params,
                    None,
                    &|_| {},
                    &|| false,
                )
                .unwrap();
                assert_eq!(full.cells, pruned.cells, "{path}: {}", surface.name);
                assert_eq!(full.stats.kept, pruned.stats.kept);
            }
        }
    }

    /// A slice keeps a box iff the hyperplane, thickened, meets it.
    #[test]
    fn a_slice_meets_the_boxes_its_hyperplane_crosses() {
        let slice = Slice {
            normal: DVec4::new(0.6, 0.0, -0.8, 0.0),
            offset: 0.5,
            margin: 0.01,
        };
        let unit = |corner: DVec4| (corner, corner + DVec4::ONE);
        // n . p over the unit box at c ranges over [n . c - 0.8, n . c + 0.6].
        for (corner, meets) in [
            (DVec4::ZERO, true),
            (DVec4::new(-0.15, 0.0, 0.0, 0.0), true),
            (DVec4::new(-0.2, 0.0, 0.0, 0.0), false),
            (DVec4::new(0.0, 0.0, -1.6, 0.0), true),
            (DVec4::new(0.0, 0.0, -1.7, 0.0), false),
            (DVec4::new(0.0, 9.0, 0.0, -9.0), true),
        ] {
            let (lo, hi) = unit(corner);
            assert_eq!(slice.meets(lo, hi), meets, "{corner}");
        }
    }

    /// A sliced tree's leaves are the full tree's leaves that the slice
    /// meets: each of those has ancestors that meet it too.
    #[test]
    fn a_sliced_tree_keeps_the_leaves_its_slice_meets() {
        let (scene, tapes) = scene_tapes("examples/tiger.imp4");
        let params = scene.default_params();
        let (domain, tape) = (&scene.surfaces[0].domain, &tapes[0]);
        let slice = Slice {
            normal: DVec4::new(0.5, -0.5, 0.5, 0.5),
            offset: 0.3,
            margin: 1e-4,
        };
        let build = |slice| Tree16::of_tape(domain, 4, tape, &params, slice, &|_| {}, &|| false);
        let (full, sliced) = (build(None).unwrap(), build(Some(&slice)).unwrap());
        let meeting: Vec<Cell> = (full.leaves().iter())
            .filter(|leaf| slice.meets(leaf.lo, leaf.hi))
            .copied()
            .collect();
        assert_eq!(sliced.leaves(), meeting);
        assert!(4 * meeting.len() < full.leaves().len());
        assert_eq!(sliced.slice, Some(slice));
    }

    /// Every level reports its start and its end, and a cancelled build
    /// discards every box, so it ends after one level with the root alone.
    #[test]
    fn pruned_builds_report_progress_and_stop_when_cancelled() {
        let (scene, tapes) = scene_tapes("examples/csg.imp4");
        let params = scene.default_params();
        let domain = &scene.surfaces[0].domain;
        let reports = std::sync::Mutex::new(Vec::new());
        let progress = |p: LevelProgress| reports.lock().unwrap().push(p);
        let tree =
            Tree16::of_tape(domain, 3, &tapes[0], &params, None, &progress, &|| false).unwrap();
        let reports = reports.into_inner().unwrap();
        for level in 1..=3 {
            let total = 16 * tree.stats.kept[level as usize - 1] as u64;
            let of_level: Vec<_> = reports.iter().filter(|p| p.level == level).collect();
            assert_eq!(of_level[0].done, 0);
            assert!(of_level.iter().all(|p| p.total == total && p.depth == 3));
            assert!(of_level.iter().any(|p| p.done == total), "level {level}");
        }

        let cancelled =
            Tree16::of_tape(domain, 3, &tapes[0], &params, None, &|_| {}, &|| true).unwrap();
        assert_eq!(cancelled.stats.kept, vec![1, 0, 0, 0]);
        assert_eq!(cancelled.stats.visited, 16);
    }
}
