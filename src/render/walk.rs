//! The walk down a surface's world-space 16-tree (docs/method.md section
//! 4.4), one ray at a time: the CPU's culling before the screen-space
//! tiles ([`super::tiles`]), kept beside them so that the two can be
//! measured in one run (benches/tiles.rs) and chosen between
//! ([`super::cpu::Culling`]).
//!
//! In: a surface, its tree, one ray in the surface's coordinates, the
//! nearest hit so far along it, and F along the ray ([`RayField`]). Out:
//! the first root before that hit, the one plain sampling finds.
//!
//! What holds: a ray walks the tree with a fixed array of one cursor per
//! level (at most [`tree16::MAX_DEPTH`]), so its cost grows with the cells
//! it crosses, not with the tree. Two shortcuts leave the walk unchanged:
//! the slab planes of a cell's children are its own lower, middle and
//! upper planes, made once per entered cell; and children in a half that
//! the cell's range does not meet along some axis, which the slab test
//! would reject, are dropped from the cursor's pending mask before any
//! test. Cells are bounded by boxes, not by the thesis's bounding
//! hyperspheres: measured (docs/performance.md), spheres were slower on
//! every example, needed more evaluations, and changed the image, since
//! overlapping sphere ranges are not met front to back.

use std::ops::ControlFlow;

use glam::{BVec4, DVec4};

use super::camera::Ray;
use super::prepared::{Prepared, PreparedSurface};
use super::roots::RayField;
use super::rules::{slab_range, Slabs};
use super::sampler::{Choice, Sampler};
use crate::tree16::{self, kept_before, Cell};

/// The first root of F (`f`) along `ray` (surface coordinates) before
/// `limit`, searching the sample intervals that overlap the leaves of
/// `surface`'s tree that the ray crosses, front to back (a tree of depth
/// 0: the whole span, plain sampling).
pub(super) fn first_root(
    prepared: &Prepared,
    surface: &PreparedSurface,
    ray: &Ray,
    limit: f64,
    f: &mut impl RayField,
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
    let mut sampler = Sampler::new(prepared, Choice::Overlapping, enter, exit);
    let tree = &surface.tree;
    let depth = tree.depth as usize;
    if depth == 0 {
        return sampler.leaf(f, enter, exit, limit).break_value()?;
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
            if let ControlFlow::Break(root) = sampler.leaf(f, t0, t1, limit) {
                return root;
            }
        } else {
            let child = &tree.cells[(cursor.first_child + kept_before(cursor.mask, c)) as usize];
            level += 1;
            cursors[level] = Cursor::new(child, dir_mask, &slabs, (t_lo, t_hi), (t0, t1));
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
