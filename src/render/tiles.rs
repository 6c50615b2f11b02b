//! Screen-space tiles (docs/method.md, "Screen-space tiles"): Keeter's MPR
//! (2020) carried to 4D. Every ray of a slice view lies in the camera's
//! hyperplane, so its screen space is 3D: pixel column, pixel row and ray
//! parameter t (a retina's rays too, layer by layer). A tile is a block of
//! pixels times a t-range; its enclosure of F over the box its rays reach
//! decides, for all of them at once, whether that part of their spans is
//! searched, and with which tape.
//!
//! In: one surface, its full tape of F and the params, one root tile's
//! rays (in the surface's coordinates, row by row) and the nearest hit so
//! far along each. Out: each ray's first root before that hit: the one
//! plain sampling finds. Counts and [`TileStats`] go to the caller's
//! [`RenderStats`].
//!
//! What holds:
//! - The levels ([`LEVELS`]) split a tile's pixels into squares and its
//!   t-range into equal parts; the root tile's t-range runs from the first
//!   to the last sample of its rays, so the leaves' t-ranges partition
//!   every span.
//! - A leaf chooses, of each live ray, the sample intervals that *start*
//!   in its t-range widened by [`INTERVAL_GUARD`] of an interval
//!   ([`Choice::Starting`]); the leaves' t-ranges partition the span, so
//!   every interval has a leaf.
//! - A tile's box holds every point its live rays evaluate for it: each
//!   live ray's points over its t-range widened by `reach` (a quarter of
//!   the tile's rays' longest sample interval before it, and 1.25 after:
//!   the chosen intervals start at most a guard before the t-range and
//!   end at most one interval and a guard after it) and within its span.
//!   Rounding is monotone, so the points computed between two ray
//!   parameters lie in the box of the two computed ends: the box needs no
//!   margin. A ray is live in a tile until its root is found, and while
//!   the tile's t-range starts before its limit.
//! - A tile's enclosure is [`Coarse`]: each bound of + - * squares and
//!   sqrt rounded one float outward blindly, a superset of the tight
//!   [`Interval`]'s without its exact error terms. A tile whose
//!   enclosure excludes 0 (or is empty) is dropped for every ray in it.
//!   An interval of a ray that no live leaf chooses starts in a dropped
//!   tile's t-range widened by the guard, so it lies in that tile's box:
//!   F has no sign change on it and its (tight) enclosure excludes 0, as
//!   plain sampling would find. Searching the chosen intervals in order,
//!   each once, therefore finds plain sampling's first root.
//! - A live tile hands its children its tape pruned by
//!   [`Tape::prune_exact`] over its box, which holds theirs: the pruned
//!   tape gives the full tape's values and enclosures bit for bit there,
//!   so every picture is the full tape's.
//! - At the leaves, in sampled mode, F at the interval ends the searches
//!   will read is evaluated first, [`LANES`] points at a time, then each
//!   ray's search reads them, and the leaf's sign changes are refined side
//!   by side ([`Refinement`]), each round's probes [`LANES`] at a time: a
//!   lane computes a point evaluation's bits, so each ray takes the steps
//!   it takes alone (certified searches evaluate as they go, since most
//!   of their intervals are decided by an enclosure alone).
//!   A certified search's enclosure of an interval is the tight one, as
//!   the walk's, so that both decide alike; its coarse one is taken
//!   first, and where that excludes 0 so does the tight one.

use std::ops::ControlFlow;

use glam::DVec4;

use super::camera::Ray;
use super::prepared::{Prepared, PreparedSurface};
use super::roots::{RayField, Refinement, Step};
use super::rules::{slab_range, RenderStats, Slabs, INTERVAL_GUARD};
use super::sampler::{Choice, Found, Sampler};
use crate::eval::{variables, Lanes, PruneScratch, Scratch, Tape, LANES};
use crate::interval::{Coarse, Interval};
use crate::ir::Roots;

/// The root tiles' side in pixels: the CPU backend's unit of work.
pub const TILE: u32 = 64;

/// One level of tiles: squares of `side` pixels, and the parts that a
/// tile of the level above cuts its t-range into for this one.
struct Level {
    side: usize,
    parts: u32,
}

/// The levels, the root tiles first (whose t-range is their rays' whole
/// spans); the last level's tiles are the leaves. Measured against other
/// sizes in docs/method.md.
const LEVELS: [Level; 4] = [
    Level {
        side: TILE as usize,
        parts: 1,
    },
    Level { side: 16, parts: 4 },
    Level { side: 4, parts: 4 },
    Level { side: 4, parts: 4 },
];

/// The level of the leaves in [`LiveTile::level`].
pub const LEAF_LEVEL: usize = LEVELS.len() - 1;

/// The span of `ray` (surface coordinates): the t-range where it is in
/// the surface's domain, clipped to t >= 0.
pub fn span(surface: &PreparedSurface, ray: &Ray) -> Option<(f64, f64)> {
    let slabs = Slabs::new(ray.origin, ray.dir);
    slab_range(
        slabs.planes(surface.domain.lo),
        slabs.planes(surface.domain.hi),
    )
}

/// A block of a root tile's pixels.
#[derive(Copy, Clone)]
struct Rect {
    x: usize,
    y: usize,
    width: usize,
    height: usize,
}

/// One ray's search of one surface.
struct Pixel<'a> {
    ray: Ray,
    /// `None` once the search has ended (or for a ray with no span
    /// before its limit).
    search: Option<Sampler<'a>>,
    /// The first and the last sample's ray parameters: no point outside
    /// is evaluated (`last` is -inf once the search has ended).
    first: f64,
    last: f64,
    limit: f64,
    root: Option<f64>,
}

impl Pixel<'_> {
    /// Ends the search with `root`.
    fn finish(&mut self, root: Option<f64>) {
        self.root = root;
        self.search = None;
        self.last = f64::NEG_INFINITY;
    }

    /// The part of the span that a tile starting at `t0` reaches over
    /// `widened` (its t-range widened by the reach), if the ray is live
    /// there. A ray whose search ended has no span left (`last` is -inf).
    #[inline(always)]
    fn reaches(&self, t0: f64, (from, to): (f64, f64)) -> Option<(f64, f64)> {
        let (a, b) = (from.max(self.first), to.min(self.last));
        (t0 < self.limit && a <= b).then_some((a, b))
    }
}

/// One worker's buffers for the tile pass.
pub(super) struct TilePass<'a> {
    prepared: &'a Prepared,
    /// The root tile's rays' searches, row by row, `width` a row.
    pixels: Vec<Pixel<'a>>,
    width: usize,
    /// How far before and after its t-range a tile's box reaches along
    /// each ray.
    reach: (f64, f64),
    /// The tiles' enclosures, and the certified searches' (tight).
    coarse: Scratch<Coarse>,
    intervals: Scratch<Interval>,
    prune: PruneScratch,
    /// By level, the tape a live tile of that level hands its children.
    tapes: Vec<Tape>,
    lanes: Scratch<Lanes>,
    points: Scratch<f64>,
    /// A leaf's live rays: the pixel and its part of `ends`.
    live: Vec<(usize, usize, usize)>,
    /// The points of a leaf's interval ends, and their ray parameters and F.
    at: Vec<DVec4>,
    ends: Vec<(f64, f64)>,
    /// A leaf's sampled brackets to refine: the pixel and its bracket.
    brackets: Vec<(usize, Refinement)>,
    /// Whether live leaves search their rays (always, in a render).
    search: bool,
    /// Where the live tiles are kept, when they are ([`live_tiles`]).
    record: Option<Vec<LiveTile>>,
    /// The root tile's first pixel in the image, and the surface.
    origin: (u32, u32),
    surface: usize,
}

/// A tile whose enclosure may hold 0: the surface, the level (0 for the
/// root tiles), its pixels in the image and its t-range.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveTile {
    pub surface: usize,
    pub level: usize,
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
    pub t: (f64, f64),
}

/// A root tile's rays in a surface's coordinates, row by row, `width` a
/// row, and its first pixel in the image.
pub(super) struct RootTile<'r> {
    pub rays: &'r [Ray],
    pub width: usize,
    pub origin: (u32, u32),
}

/// The live tiles of each surface over the view's region, each surface
/// alone (no other surface's hit limits its rays). With `search` a ray
/// leaves the tiles at its root, as in a render; without, no ray does, so
/// every tile whose enclosure may hold 0 is live. `fields` holds each
/// surface's tape of F and params. For docs/method.md's figure and the
/// property test of tests/tiles.rs.
pub fn live_tiles(prepared: &Prepared, fields: &[(&Tape, &[f64])], search: bool) -> Vec<LiveTile> {
    let mut pass = TilePass::new(prepared);
    pass.search = search;
    pass.record = Some(Vec::new());
    let region = prepared.view.region();
    let (mut rays, mut limits, mut roots) = (Vec::new(), Vec::new(), Vec::new());
    let mut counts = RenderStats::default();
    for (index, (surface, field)) in prepared.surfaces.iter().zip(fields).enumerate() {
        pass.surface = index;
        let rotate = &prepared.look.rotations[index];
        for y in (0..region.height).step_by(TILE as usize) {
            for x in (0..region.width).step_by(TILE as usize) {
                let (width, height) = (TILE.min(region.width - x), TILE.min(region.height - y));
                rays.clear();
                for j in region.y + y..region.y + y + height {
                    for i in region.x + x..region.x + x + width {
                        rays.push(prepared.view.ray(i, j).to_local(rotate));
                    }
                }
                limits.clear();
                limits.resize(rays.len(), f64::INFINITY);
                let tile = RootTile {
                    rays: &rays,
                    width: width as usize,
                    origin: (region.x + x, region.y + y),
                };
                roots.clear();
                pass.first_roots(surface, *field, tile, &limits, &mut roots, &mut counts);
            }
        }
    }
    pass.record.unwrap_or_default()
}

impl<'a> TilePass<'a> {
    pub(super) fn new(prepared: &'a Prepared) -> TilePass<'a> {
        TilePass {
            prepared,
            pixels: Vec::new(),
            width: 0,
            reach: (0.0, 0.0),
            coarse: Scratch::default(),
            intervals: Scratch::default(),
            prune: PruneScratch::default(),
            tapes: vec![Tape::default(); LEVELS.len()],
            lanes: Scratch::default(),
            points: Scratch::default(),
            live: Vec::new(),
            at: Vec::new(),
            ends: Vec::new(),
            brackets: Vec::new(),
            search: true,
            record: None,
            origin: (0, 0),
            surface: 0,
        }
    }

    /// Pushes onto `roots` the first root of `surface`'s F (`tape` with
    /// `params`) along each of a root tile's `rays` (`width` a row) before
    /// its limit, as plain sampling finds it.
    pub(super) fn first_roots(
        &mut self,
        surface: &PreparedSurface,
        (tape, params): (&Tape, &[f64]),
        tile: RootTile,
        limits: &[f64],
        roots: &mut Vec<Option<f64>>,
        counts: &mut RenderStats,
    ) {
        let prepared = self.prepared;
        let RootTile {
            rays,
            width,
            origin,
        } = tile;
        self.pixels.clear();
        self.width = width;
        self.origin = origin;
        let (mut first, mut last, mut step) = (f64::INFINITY, f64::NEG_INFINITY, 0f64);
        for (ray, &limit) in rays.iter().zip(limits) {
            let search = span(surface, ray)
                .filter(|&(enter, _)| enter < limit)
                .map(|(enter, exit)| Sampler::new(prepared, Choice::Starting, enter, exit));
            let ends = search.as_ref().map(|s| (s.sample_t(0), s.last_t()));
            let (enter, exit) = ends.unwrap_or((f64::INFINITY, f64::NEG_INFINITY));
            first = first.min(enter);
            last = last.max(exit);
            step = step.max(search.as_ref().map_or(0.0, Sampler::step));
            self.pixels.push(Pixel {
                ray: *ray,
                search,
                first: enter,
                last: exit,
                limit,
                root: None,
            });
        }
        // A leaf chooses the intervals that start in its t-range widened
        // by the guard (Choice::Starting); four guards leave room for
        // rounding, as the walk's rule does.
        self.reach = (
            4.0 * INTERVAL_GUARD * step,
            (1.0 + 4.0 * INTERVAL_GUARD) * step,
        );
        let tiles = &mut counts.tiles;
        tiles.tested.resize(LEVELS.len(), 0);
        tiles.live.resize(LEVELS.len(), 0);
        tiles.full_instructions = tiles.full_instructions.max(tape.len() as u64);
        if first <= last {
            let root = Rect {
                x: 0,
                y: 0,
                width,
                height: rays.len() / width,
            };
            self.visit(0, root, (first, last), tape, params, counts);
        }
        roots.extend(self.pixels.iter().map(|pixel| pixel.root));
    }

    /// Tests the tile `rect` x [t0, t1] of `level` with `tape`; recurses
    /// into a live one's children, or searches a live leaf's rays.
    fn visit(
        &mut self,
        level: usize,
        rect: Rect,
        (t0, t1): (f64, f64),
        tape: &Tape,
        params: &[f64],
        counts: &mut RenderStats,
    ) {
        let Some((lo, hi)) = self.reached(rect, (t0, t1)) else {
            return;
        };
        counts.tiles.tested[level] += 1;
        let sides = [0, 1, 2, 3].map(|i| Coarse(Interval::new(lo[i], hi[i])));
        if !self.coarse.eval(tape, sides, params)[0]
            .0
            .may_contain_zero()
        {
            return;
        }
        counts.tiles.live[level] += 1;
        if let Some(record) = &mut self.record {
            record.push(LiveTile {
                surface: self.surface,
                level,
                x: self.origin.0 + rect.x as u32,
                y: self.origin.1 + rect.y as u32,
                width: rect.width as u32,
                height: rect.height as u32,
                t: (t0, t1),
            });
        }
        if level + 1 == LEVELS.len() {
            let tiles = &mut counts.tiles;
            let len = tape.len() as u64;
            tiles.leaf_instructions += len;
            tiles.leaf_longest = tiles.leaf_longest.max(len);
            tiles.leaf_shortest = match tiles.leaf_shortest {
                0 => len,
                shortest => shortest.min(len),
            };
            if self.search {
                self.leaf(rect, (t0, t1), tape, params, counts);
            }
            return;
        }
        let mut pruned = std::mem::take(&mut self.tapes[level]);
        let shorter = tape.prune_exact(self.coarse.slots(), &mut self.prune, &mut pruned);
        let children_tape = if shorter { &pruned } else { tape };
        let Level { side, parts } = LEVELS[level + 1];
        let part = (t1 - t0) / f64::from(parts);
        // t-parts outermost, so that each ray meets its leaves front to back.
        for q in 0..parts {
            let a = t0 + f64::from(q) * part;
            let b = if q + 1 == parts {
                t1
            } else {
                t0 + f64::from(q + 1) * part
            };
            for y in (rect.y..rect.y + rect.height).step_by(side) {
                for x in (rect.x..rect.x + rect.width).step_by(side) {
                    let child = Rect {
                        x,
                        y,
                        width: side.min(rect.x + rect.width - x),
                        height: side.min(rect.y + rect.height - y),
                    };
                    self.visit(level + 1, child, (a, b), children_tape, params, counts);
                }
            }
        }
        self.tapes[level] = pruned;
    }

    /// The indices of `rect`'s pixels, row by row.
    fn indices(&self, rect: Rect) -> impl Iterator<Item = usize> {
        let width = self.width;
        (rect.y..rect.y + rect.height)
            .flat_map(move |y| y * width + rect.x..y * width + rect.x + rect.width)
    }

    /// The part of pixel `n`'s span that a tile over [t0, t1] reaches, if
    /// the pixel is live there.
    fn reaches(&self, n: usize, (t0, t1): (f64, f64)) -> Option<(f64, f64)> {
        self.pixels[n].reaches(t0, (t0 - self.reach.0, t1 + self.reach.1))
    }

    /// The box that `rect`'s live rays reach over [t0, t1], if one is live.
    fn reached(&self, rect: Rect, (t0, t1): (f64, f64)) -> Option<(DVec4, DVec4)> {
        let (mut lo, mut hi) = (DVec4::INFINITY, DVec4::NEG_INFINITY);
        let widened = (t0 - self.reach.0, t1 + self.reach.1);
        // Row by row, the loop that every tested tile runs.
        for y in rect.y..rect.y + rect.height {
            let row = y * self.width + rect.x;
            for pixel in &self.pixels[row..row + rect.width] {
                if let Some((a, b)) = pixel.reaches(t0, widened) {
                    let (p, q) = (pixel.ray.at(a), pixel.ray.at(b));
                    lo = lo.min(p.min(q));
                    hi = hi.max(p.max(q));
                }
            }
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }

    /// Searches the live rays of the leaf `rect` x [t0, t1] with `tape`.
    fn leaf(
        &mut self,
        rect: Rect,
        t: (f64, f64),
        tape: &Tape,
        params: &[f64],
        counts: &mut RenderStats,
    ) {
        let sampled = self.prepared.settings.roots == Roots::Sampled;
        self.live.clear();
        self.at.clear();
        self.ends.clear();
        for n in self.indices(rect) {
            if self.reaches(n, t).is_none() {
                continue;
            }
            let start = self.ends.len();
            if sampled {
                let pixel = &self.pixels[n];
                let search = pixel.search.as_ref().expect("a live ray searches");
                for k in search.ends_to_read(t.0, t.1, pixel.limit) {
                    let t = search.sample_t(k);
                    self.ends.push((t, f64::NAN));
                    self.at.push(pixel.ray.at(t));
                }
            }
            self.live.push((n, start, self.ends.len()));
        }
        counts.evaluations += self.at.len() as u64;
        let ends = &mut self.ends;
        eval_points(&mut self.lanes, tape, params, &self.at, |i, value| {
            ends[i].1 = value;
        });
        let TilePass {
            pixels,
            live,
            ends,
            points,
            coarse,
            intervals,
            brackets,
            ..
        } = self;
        brackets.clear();
        for &(n, start, end) in live.iter() {
            let pixel = &mut pixels[n];
            let search = pixel.search.as_mut().expect("a live ray searches");
            let mut f = LeafField {
                tape,
                params,
                ray: &pixel.ray,
                ends: &ends[start..end],
                points: &mut *points,
                coarse: &mut *coarse,
                intervals: &mut *intervals,
                counts: &mut *counts,
            };
            match search.search(&mut f, t.0, t.1, pixel.limit) {
                ControlFlow::Continue(()) => {}
                ControlFlow::Break(Found::Root(root)) => pixel.finish(root),
                ControlFlow::Break(Found::Bracket(bracket)) => brackets.push((n, bracket)),
            }
        }
        self.refine(tape, params, counts);
    }

    /// Refines the leaf's brackets side by side, F at each round's probes
    /// evaluated [`LANES`] at a time: the steps and roots that each ray's
    /// own refinement takes, since a lane computes what a point
    /// evaluation computes, bit for bit.
    fn refine(&mut self, tape: &Tape, params: &[f64], counts: &mut RenderStats) {
        let mut brackets = std::mem::take(&mut self.brackets);
        while !brackets.is_empty() {
            self.at.clear();
            brackets.retain_mut(|(n, bracket)| {
                let pixel = &mut self.pixels[*n];
                match bracket.step() {
                    Step::Probe(t) => {
                        self.at.push(pixel.ray.at(t));
                        true
                    }
                    Step::Root(root) => {
                        pixel.finish((root < pixel.limit).then_some(root));
                        false
                    }
                }
            });
            counts.evaluations += self.at.len() as u64;
            eval_points(&mut self.lanes, tape, params, &self.at, |i, value| {
                brackets[i].1.feed(value);
            });
        }
        self.brackets = brackets;
    }
}

/// F (`tape` with `params`) at each of `points`, [`LANES`] at a time,
/// handed to `out` with the point's index.
fn eval_points(
    lanes: &mut Scratch<Lanes>,
    tape: &Tape,
    params: &[f64],
    points: &[DVec4],
    mut out: impl FnMut(usize, f64),
) {
    for (c, chunk) in points.chunks(LANES).enumerate() {
        let values = lanes.eval(tape, variables(chunk), params)[0];
        for (i, &value) in values[..chunk.len()].iter().enumerate() {
            out(c * LANES + i, value);
        }
    }
}

/// One surface's F along one ray in a leaf: the leaf's tape, and the
/// values at its interval ends evaluated in advance.
struct LeafField<'s> {
    tape: &'s Tape,
    params: &'s [f64],
    ray: &'s Ray,
    /// Ray parameters and F there, in increasing order.
    ends: &'s [(f64, f64)],
    points: &'s mut Scratch<f64>,
    coarse: &'s mut Scratch<Coarse>,
    intervals: &'s mut Scratch<Interval>,
    counts: &'s mut RenderStats,
}

impl RayField for LeafField<'_> {
    fn value(&mut self, t: f64) -> f64 {
        // A search reads its ends in increasing order, refinements between.
        while let Some((&(at, value), rest)) = self.ends.split_first() {
            if at == t {
                return value;
            }
            if at > t {
                break;
            }
            self.ends = rest;
        }
        self.counts.evaluations += 1;
        self.points
            .eval(self.tape, self.ray.at(t).to_array(), self.params)[0]
    }

    fn may_vanish(&mut self, t0: f64, t1: f64) -> bool {
        self.counts.enclosures += 1;
        let (p, q) = (self.ray.at(t0), self.ray.at(t1));
        let (lo, hi) = (p.min(q), p.max(q));
        let sides = [0, 1, 2, 3].map(|i| Interval::new(lo[i], hi[i]));
        // The coarse enclosure holds the tight one, so where it excludes 0
        // the tight one does too: the same answer, most often for less.
        self.coarse.eval(self.tape, sides.map(Coarse), self.params)[0]
            .0
            .may_contain_zero()
            && self.intervals.eval(self.tape, sides, self.params)[0].may_contain_zero()
    }
}
