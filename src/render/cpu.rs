//! The CPU backend: casts one ray per pixel, in parallel over rows (rayon),
//! following the rules of [`crate::render`].
//!
//! In: a [`Prepared`] scene and a factory of per-worker evaluators (one per
//! surface, in the surfaces' order). Out: the [`Picture`] and the counts.
//! Each row is written straight into the picture, so a render holds the
//! picture's [`Picture::BYTES_PER_PIXEL`] bytes a pixel and nothing more
//! that grows with the image.
//!
//! A ray walks each surface's 16-tree as the module [`crate::render`]
//! says, with a fixed array of one cursor per level (at most the tree's
//! [`tree16::MAX_DEPTH`]), so its cost grows with the cells it crosses, not
//! with the tree. Two shortcuts leave the walk unchanged: the slab planes
//! of a cell's children are its own lower, middle and upper planes, made
//! once per entered cell; and children in a half that the cell's range
//! does not meet along some axis, which the slab test would reject, are
//! dropped from the cursor's pending mask before any test.
//!
//! Cells are bounded by boxes, not by the thesis's bounding hyperspheres:
//! measured (docs/performance.md), spheres were slower on every example,
//! needed more evaluations, and changed the image, since overlapping
//! sphere ranges are not met front to back.

use std::ops::ControlFlow;

use glam::{BVec4, DVec4};
use rayon::prelude::*;

use super::camera::Ray;
use super::prepared::{Prepared, PreparedSurface};
use super::roots::{certified_root, refine, sign_change, RayField};
use super::rules::{
    distance_to_boundary, highlight, shade, slab_range, FieldEvaluator, Picture, RenderStats,
    Slabs, INTERVAL_GUARD,
};
use crate::ir::{Color, Roots};
use crate::tree16::{self, kept_before, Cell};

/// Renders the picture. `progress` is called once per finished row; a
/// row that starts once `stopped` holds is left as the background.
pub fn render<E, M>(
    prepared: &Prepared,
    make_evaluators: M,
    progress: &(dyn Fn() + Sync),
    stopped: &(dyn Fn() -> bool + Sync),
) -> (Picture, RenderStats)
where
    E: FieldEvaluator,
    M: Fn() -> Vec<E> + Sync + Send,
{
    // The picture is the view's region; its pixels keep their places in
    // the image, so their rays are the whole picture's.
    let region = prepared.view.region();
    let (width, height) = (region.width, region.height);
    let mut picture = Picture::new(width, height, prepared.look.background);
    let row_length = (width as usize).max(1);
    let stats = picture
        .color
        .par_chunks_mut(row_length)
        .zip(picture.depth.par_chunks_mut(row_length))
        .enumerate()
        .map_init(
            || Worker {
                prepared,
                evaluators: make_evaluators(),
                counts: RenderStats::default(),
            },
            |worker, (j, (colors, depths))| {
                if stopped() {
                    return RenderStats::default();
                }
                let before = worker.counts.clone();
                let mut hits = 0;
                for (i, (color, depth)) in colors.iter_mut().zip(depths.iter_mut()).enumerate() {
                    let (c, t) = worker.pixel(region.x + i as u32, region.y + j as u32);
                    hits += u64::from(t.is_finite());
                    *color = c.as_vec3();
                    *depth = t as f32;
                }
                progress();
                RenderStats {
                    rays: u64::from(width),
                    evaluations: worker.counts.evaluations - before.evaluations,
                    enclosures: worker.counts.enclosures - before.enclosures,
                    hits,
                }
            },
        )
        .reduce(RenderStats::default, |a, b| RenderStats {
            rays: a.rays + b.rays,
            evaluations: a.evaluations + b.evaluations,
            enclosures: a.enclosures + b.enclosures,
            hits: a.hits + b.hits,
        });
    (picture, stats)
}

/// A hit: the surface, the ray parameter and the point in its own coordinates.
struct Hit {
    surface: usize,
    t: f64,
    local: DVec4,
}

/// One rayon worker's state: its evaluators and counts.
struct Worker<'a, E> {
    prepared: &'a Prepared,
    evaluators: Vec<E>,
    /// The evaluations and enclosures so far.
    counts: RenderStats,
}

/// One surface's F along one ray, counting what it evaluates.
struct Probe<'a, E> {
    evaluator: &'a mut E,
    ray: &'a Ray,
    counts: &'a mut RenderStats,
}

impl<E: FieldEvaluator> RayField for Probe<'_, E> {
    fn value(&mut self, t: f64) -> f64 {
        self.counts.evaluations += 1;
        self.evaluator.value(self.ray.at(t))
    }

    fn may_vanish(&mut self, t0: f64, t1: f64) -> bool {
        self.counts.enclosures += 1;
        // Rounding is monotone, so the points computed between t0 and t1
        // lie in the box of the two computed ends.
        let (p, q) = (self.ray.at(t0), self.ray.at(t1));
        self.evaluator.may_vanish(p.min(q), p.max(q))
    }
}

impl<E: FieldEvaluator> Worker<'_, E> {
    fn pixel(&mut self, i: u32, j: u32) -> (Color, f64) {
        let prepared = self.prepared;
        let ray = prepared.view.ray(i, j);
        let Some(hit) = self.trace(&ray) else {
            return (prepared.look.background, f64::INFINITY);
        };
        let surface = &prepared.surfaces[hit.surface];
        let local_normal = self.evaluators[hit.surface].gradient(hit.local);
        let rotate = prepared.look.rotations[hit.surface];
        let mut n = (rotate * local_normal).normalize_or_zero();
        if n == DVec4::ZERO {
            // No normal (a ridge, or 0 not a regular value): face the viewer.
            n = -ray.dir;
        }
        if n.dot(ray.dir) > 0.0 {
            n = -n;
        }
        let p = ray.at(hit.t);
        let shaded = shade(
            &prepared.look.materials[hit.surface],
            prepared.look.ambient,
            &prepared.look.lights,
            p,
            n,
            ray.dir,
        );
        let band = super::BOUNDARY_PIXELS * prepared.view.pixel_footprint(hit.t);
        let color = highlight(
            &prepared.settings,
            shaded,
            n.dot(ray.dir),
            distance_to_boundary(&surface.domain, hit.local),
            band,
        );
        (color, hit.t)
    }

    /// The nearest root over all surfaces.
    fn trace(&mut self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for index in 0..self.prepared.surfaces.len() {
            let surface = &self.prepared.surfaces[index];
            let local = ray.to_local(&self.prepared.look.rotations[index]);
            let limit = best.as_ref().map_or(f64::INFINITY, |hit| hit.t);
            if let Some(t) = self.first_root(index, surface, &local, limit) {
                best = Some(Hit {
                    surface: index,
                    t,
                    local: local.at(t),
                });
            }
        }
        best
    }

    /// The first root of F along `ray` (surface coordinates) before `limit`.
    fn first_root(
        &mut self,
        index: usize,
        surface: &PreparedSurface,
        ray: &Ray,
        limit: f64,
    ) -> Option<f64> {
        // The root cell is the domain: its planes also give the span.
        let slabs = Slabs::new(ray.origin, ray.dir);
        let (t_lo, t_hi) = (
            slabs.planes(surface.domain.lo),
            slabs.planes(surface.domain.hi),
        );
        let (enter, exit) = slab_range(t_lo, t_hi)?;
        if enter >= limit {
            return None;
        }
        let mut sampler = Sampler::new(self.prepared, enter, exit);
        let mut f = Probe {
            evaluator: &mut self.evaluators[index],
            ray,
            counts: &mut self.counts,
        };
        let tree = &surface.tree;
        let depth = tree.depth as usize;
        if depth == 0 {
            return sampler.leaf(&mut f, enter, exit, limit).break_value()?;
        }
        // Child c of a cell is tried as the i-th, c = i ^ dir_mask: along
        // every axis where two crossed children differ, the ray meets the
        // half with bit (c ^ dir_mask) = 0 first, so the crossed children
        // come front to back without sorting.
        let dir_mask = (0..4)
            .filter(|&axis| ray.dir[axis] < 0.0)
            .fold(0, |mask, axis| mask | 1 << axis);
        let mut cursors = [Cursor::default(); tree16::MAX_DEPTH as usize];
        cursors[0] = Cursor::new(
            &tree.cells[0],
            dir_mask,
            &slabs,
            (t_lo, t_hi),
            (enter, exit),
        );
        let mut level = 0;
        loop {
            let cursor = &mut cursors[level];
            if cursor.pending == 0 {
                if level == 0 {
                    return None;
                }
                level -= 1;
                continue;
            }
            let c = cursor.pending.trailing_zeros() as usize ^ dir_mask;
            cursor.pending &= cursor.pending - 1;
            // The slab test of child c's box, from the planes it shares with
            // its parent and siblings.
            let upper = BVec4::new(c & 1 != 0, c & 2 != 0, c & 4 != 0, c & 8 != 0);
            let t_lo = DVec4::select(upper, cursor.t_mid, cursor.t_lo);
            let t_hi = DVec4::select(upper, cursor.t_hi, cursor.t_mid);
            let Some((t0, t1)) = slab_range(t_lo, t_hi) else {
                continue;
            };
            // Cells are entered front to back: nothing later can come first.
            if t0 >= limit {
                return None;
            }
            if level + 1 == depth {
                if let ControlFlow::Break(root) = sampler.leaf(&mut f, t0, t1, limit) {
                    return root;
                }
            } else {
                let child =
                    &tree.cells[(cursor.first_child + kept_before(cursor.mask, c)) as usize];
                level += 1;
                cursors[level] = Cursor::new(child, dir_mask, &slabs, (t_lo, t_hi), (t0, t1));
            }
        }
    }
}

/// One level of a ray's walk down a 16-tree: a cell, its kept children not
/// yet tried, and the ray parameter at its lower, middle and upper planes
/// along each axis (a child's box is bounded by two of the three).
#[derive(Copy, Clone, Default)]
struct Cursor {
    first_child: u32,
    mask: u16,
    /// Bit i set: kept child i ^ dir_mask is still to be tried.
    pending: u16,
    t_lo: DVec4,
    t_mid: DVec4,
    t_hi: DVec4,
}

impl Cursor {
    /// Enters `cell`, whose planes the ray meets at `t_lo` and `t_hi` and
    /// whose box it is in for `range`.
    #[inline(always)]
    fn new(
        cell: &Cell,
        dir_mask: usize,
        slabs: &Slabs,
        (t_lo, t_hi): (DVec4, DVec4),
        range: (f64, f64),
    ) -> Cursor {
        let t_mid = slabs.planes(cell.centre());
        let candidates = halves_met(t_lo, t_mid, range) | halves_met(t_hi, t_mid, range) << 4;
        Cursor {
            first_child: cell.first_child,
            mask: cell.child_mask,
            pending: crossing_order(cell.child_mask & CHILDREN_IN[candidates as usize], dir_mask),
            t_lo,
            t_mid,
            t_hi,
        }
    }
}

/// Bit a set unless the slab between the planes met at `a[axis]` and
/// `b[axis]` lies wholly before or after `range`. A child outside such a
/// slab gets no range from `slab_range` (its range is within its
/// parent's and within that slab), so it need not be tried.
fn halves_met(a: DVec4, b: DVec4, (t0, t1): (f64, f64)) -> u32 {
    let outside = a.max(b).cmplt(DVec4::splat(t0)) | a.min(b).cmpgt(DVec4::splat(t1));
    !outside.bitmask() & 0xf
}

/// For bits 0..4 (lower half met along axis a) and 4..8 (upper half met
/// along axis a - 4), the children in every met half.
const CHILDREN_IN: [u16; 256] = {
    let mut table = [0u16; 256];
    let mut halves = 0;
    while halves < 256 {
        let mut children = 0u16;
        let mut c = 0;
        while c < 16 {
            let mut met = true;
            let mut axis = 0;
            while axis < 4 {
                let half = if c & (1 << axis) != 0 { axis + 4 } else { axis };
                met &= halves & (1 << half) != 0;
                axis += 1;
            }
            if met {
                children |= 1 << c;
            }
            c += 1;
        }
        table[halves] = children;
        halves += 1;
    }
    table
};

/// `mask` with bit c moved to bit c ^ dir_mask: flipping bit a of every
/// index swaps the blocks of 2^a bits that differ only in bit a.
fn crossing_order(mask: u16, dir_mask: usize) -> u16 {
    const LOWER: [u16; 4] = [0x5555, 0x3333, 0x0f0f, 0x00ff];
    (0..4)
        .filter(|&axis| dir_mask & 1 << axis != 0)
        .fold(mask, |m, axis| {
            let shift = 1 << axis;
            ((m & LOWER[axis]) << shift) | ((m >> shift) & LOWER[axis])
        })
}

/// The sample intervals of one ray's span (see [`crate::render`]) and how
/// far they have been evaluated.
struct Sampler<'a> {
    prepared: &'a Prepared,
    enter: f64,
    step: f64,
    samples: usize,
    /// The first interval not yet evaluated.
    next: usize,
    /// The last sample evaluated, by index, and F there.
    last: Option<(usize, f64)>,
}

impl<'a> Sampler<'a> {
    fn new(prepared: &'a Prepared, enter: f64, exit: f64) -> Sampler<'a> {
        let samples = prepared.settings.samples as usize;
        Sampler {
            prepared,
            enter,
            step: (exit - enter) / samples as f64,
            samples,
            next: 0,
            last: None,
        }
    }

    fn sample_t(&self, k: usize) -> f64 {
        self.enter + k as f64 * self.step
    }

    /// Searches, in order, the intervals not yet searched that overlap a
    /// leaf's t-range [t0, t1], by the settings' root rule. Breaks with the
    /// first root, or with `None` once the intervals reach `limit`.
    fn leaf(
        &mut self,
        f: &mut impl RayField,
        t0: f64,
        t1: f64,
        limit: f64,
    ) -> ControlFlow<Option<f64>> {
        // The intervals that overlap [t0, t1] widened by INTERVAL_GUARD:
        // searching extra intervals in order never changes which root
        // comes first.
        let index = |t: f64| (t - self.enter) / self.step;
        let first = (index(t0) - INTERVAL_GUARD).floor().max(0.0) as usize;
        let end =
            ((index(t1) + INTERVAL_GUARD).floor() + 1.0).clamp(0.0, self.samples as f64) as usize;
        let settings = &self.prepared.settings;
        for k in first.max(self.next)..end {
            let t_a = self.sample_t(k);
            if t_a >= limit {
                return ControlFlow::Break(None);
            }
            let t_b = self.sample_t(k + 1);
            let tolerance = || self.prepared.view.root_tolerance(t_a);
            let root = match settings.roots {
                Roots::Sampled => {
                    let (a, b) = self.ends(f, k);
                    sign_change(a.1, b.1)
                        .then(|| refine(|t| f.value(t), a, b, settings.bisection, tolerance()))
                }
                Roots::Certified if f.may_vanish(t_a, t_b) => {
                    let (a, b) = self.ends(f, k);
                    certified_root(f, a, b, settings.bisection, tolerance(), limit)
                }
                Roots::Certified => None,
            };
            if let Some(root) = root {
                return ControlFlow::Break((root < limit).then_some(root));
            }
            self.next = k + 1;
        }
        ControlFlow::Continue(())
    }

    /// Interval k's ends and F there, sharing F at its start with the
    /// interval before when that was evaluated.
    fn ends(&mut self, f: &mut impl RayField, k: usize) -> ((f64, f64), (f64, f64)) {
        let (t_a, t_b) = (self.sample_t(k), self.sample_t(k + 1));
        let f_a = match self.last {
            Some((at, value)) if at == k => value,
            _ => f.value(t_a),
        };
        let f_b = f.value(t_b);
        self.last = Some((k + 1, f_b));
        ((t_a, f_a), (t_b, f_b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn children_in_keeps_the_children_in_met_halves() {
        assert_eq!(CHILDREN_IN[0xff], 0xffff);
        assert_eq!(CHILDREN_IN[0x0f], 0x0001);
        assert_eq!(CHILDREN_IN[0xf0], 0x8000);
        // Along x only the upper half, the others both: the odd children.
        assert_eq!(CHILDREN_IN[0xfe], 0xaaaa);
        assert_eq!(CHILDREN_IN[0xee], 0);
    }

    #[test]
    fn crossing_order_moves_bit_c_to_c_xor_dir_mask() {
        for dir_mask in 0..16 {
            for mask in [0x0001u16, 0x8421, 0xbeef, 0x1234, 0xffff, 0x0360] {
                let moved = crossing_order(mask, dir_mask);
                for c in 0..16 {
                    assert_eq!(moved >> (c ^ dir_mask) & 1, mask >> c & 1);
                }
            }
        }
    }
}
