//! Dual contouring of the kept cells into a watertight, manifold,
//! outward-oriented triangle mesh with sharp features.
//!
//! In: a [`SliceField`], its [`Grid`], the param values and the kept
//! cells ([`super::octree`]). Out: a [`Geometry`]: vertices with unit
//! normals (G's gradient) and triangles, counter-clockwise seen from
//! outside (where G > 0).
//!
//! The scheme, in five steps:
//! 1. G is evaluated once per grid corner (the full tape, so that every
//!    cell sharing a corner reads the same number); a corner is inside
//!    where G <= 0 (NaN is outside). Cells across a face with a sign
//!    change that intervals dropped are added, so the set is closed.
//! 2. Each edge with a sign change gets one vertex, its crossing, found by
//!    false position (Illinois) to [`CROSSING_TOLERANCE`] of the edge and
//!    kept [`CROSSING_MARGIN`] of it from its ends, with G's gradient
//!    there as its normal.
//! 3. On each cell face the crossings are joined in pairs by segments that
//!    keep the outside corners on their left: a face with four crossings
//!    joins its outside corners if G at the face's centre is outside, and
//!    separates them otherwise. Both cells sharing a face read the same
//!    four corners and the same centre, so they pair the crossings alike,
//!    and walk each segment in opposite directions. The segments of a
//!    cell form closed cycles, one per piece of surface in the cell
//!    (the manifold dual contouring of Schaefer, Ju and Warren splits a
//!    cell's vertex the same way). Each cycle gets a vertex: the QEF's
//!    minimiser ([`super::qef`]) of its crossings in the cell, or on an
//!    edge or corner up to a cell beside it, moved onto G = 0 by Newton
//!    steps that stay within that reach of the cell (a tightly curved
//!    patch can read as an edge whose tangent planes meet off the
//!    surface; the steps bring it back) (the mass point instead, in a cell with
//!    several cycles, so that their fans keep apart), and a fan of
//!    triangles from it to the cycle.
//! 4. Where two fans meet along a segment whose two cycle vertices both
//!    sit on a feature (their crossings' normals spread), the segment's
//!    two triangles are flipped to the diagonal between the cycle
//!    vertices, if that edge is new, folds nothing, and fits the normals
//!    at the segment's ends better (Kobbelt et al.'s extended marching
//!    cubes): the feature's edge becomes a mesh edge. Before that, two
//!    such vertices that lie the wrong way round along their feature (one
//!    placed beside its cell passed the other), where the flip would fold
//!    both triangles, are merged at their midpoint and the segment's two
//!    triangles dropped: an edge collapse, made only where the two fans
//!    share no other crossing.
//! 5. A triangle that faces against G's gradient at one of its crossings
//!    is folded over its neighbours: where a feature runs within a few
//!    thousandths of a cell of a grid line, a crossing lies that near the
//!    feature, and a vertex placed on the feature can pass it. Each such
//!    triangle is flipped with the triangle across one of its edges, where
//!    both new triangles face the surface's way at their crossings and
//!    the new edge is new. The two new triangles cover the quad the old
//!    two did, so where that quad lies in one face of the feature (at
//!    every fold the tests have found) the feature stays sharp. A fold
//!    that no flip mends would stay; the tests have found none.
//!
//! What holds: each segment is the edge of exactly two triangles, one on
//! each side of its face, walked in opposite directions, and each fan's
//! spokes are shared by two of its triangles: the mesh is closed and
//! consistently oriented. Each crossing's star is the fans of the four
//! cells around its edge, a disc; each cycle vertex's star is its fan: so
//! it is manifold. A flip (steps 4 and 5) keeps all of that, and so does
//! a merge (the two fans, less the segment's triangles, form one disc:
//! the link condition). Every grid corner on the
//! cube's border is outside (G > 0 beyond the slice's bounds), so no cell
//! beyond the grid is ever needed.

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

use glam::DVec3;
use rayon::prelude::*;

use super::field::SliceField;
use super::octree::{key, unkey, Grid};
use super::qef;
use crate::eval::Scratch;

/// Where a crossing's bracket stops, as a fraction of the edge's length.
pub const CROSSING_TOLERANCE: f64 = 1e-9;

/// How near a crossing may come to its edge's ends, as a fraction of the
/// edge: a surface that clips a grid corner closer than this would give
/// triangles too small for f32 coordinates to tell from a line.
pub const CROSSING_MARGIN: f64 = 1e-3;

/// The most false-position steps a crossing takes.
const CROSSING_STEPS: usize = 64;

/// Crossings whose normals meet at a cosine below this mark a feature.
const FEATURE_COS: f64 = 0.8;

/// Newton steps that move a cycle's vertex onto G = 0.
const PROJECTION_STEPS: usize = 4;

/// A triangle mesh: positions, unit normals, triangles of vertex indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// G at points, one evaluator per thread.
struct Probe<'a> {
    field: &'a SliceField,
    params: &'a [f64],
    scratch: Scratch<f64>,
}

impl<'a> Probe<'a> {
    fn new(field: &'a SliceField, params: &'a [f64]) -> Probe<'a> {
        Probe {
            field,
            params,
            scratch: Scratch::default(),
        }
    }

    fn value(&mut self, p: DVec3) -> f64 {
        self.scratch
            .eval(&self.field.value, [p.x, p.y, p.z, 0.0], self.params)[0]
    }

    /// G and its gradient.
    fn gradient(&mut self, p: DVec3) -> (f64, DVec3) {
        let out = self
            .scratch
            .eval(&self.field.gradient, [p.x, p.y, p.z, 0.0], self.params);
        (out[0], DVec3::new(out[1], out[2], out[3]))
    }
}

fn inside(g: f64) -> bool {
    g <= 0.0
}

/// Corner `c` (bit a: +1 along axis a) of the cell at `cell`.
fn corner_of(cell: [u32; 3], c: usize) -> [u32; 3] {
    [0, 1, 2].map(|a| cell[a] + (c >> a & 1) as u32)
}

/// The four corners of face (`axis`, `side`) of a cell, counter-clockwise
/// seen from outside the cell.
fn face_corners(axis: usize, side: usize) -> [usize; 4] {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let square = match side {
        1 => [(0, 0), (1, 0), (1, 1), (0, 1)],
        _ => [(0, 0), (0, 1), (1, 1), (1, 0)],
    };
    square.map(|(du, dv)| side << axis | du << u | dv << v)
}

/// The key of the grid edge from `corner` one step along `axis`.
fn edge_key(corner: [u32; 3], axis: usize) -> u64 {
    key(corner) << 2 | axis as u64
}

/// The grid edge between two corners of `cell` that differ along one axis.
fn edge_between(cell: [u32; 3], a: usize, b: usize) -> u64 {
    let axis = (a ^ b).trailing_zeros() as usize;
    edge_key(corner_of(cell, a.min(b)), axis)
}

/// The twelve edges of a cell, as (lower corner, axis).
const EDGES: [(usize, usize); 12] = {
    let mut edges = [(0, 0); 12];
    let mut k = 0;
    let mut axis = 0;
    while axis < 3 {
        let mut c = 0;
        while c < 8 {
            if c & 1 << axis == 0 {
                edges[k] = (c, axis);
                k += 1;
            }
            c += 1;
        }
        axis += 1;
    }
    edges
};

/// Hashes the grid's keys (at most 50 bits, coordinates in 16-bit
/// fields) and pairs of vertex indices with one multiply, folded so that
/// every field reaches the low bits a table indexes by. The keys are the
/// grid's own, not chosen by an adversary, so SipHash's cost buys nothing.
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        let h = self.0.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        h ^ h >> 29
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = self.0.rotate_left(8) ^ u64::from(b);
        }
    }

    fn write_u64(&mut self, n: u64) {
        self.0 = self.0.rotate_left(32) ^ n;
    }

    fn write_u32(&mut self, n: u32) {
        self.write_u64(u64::from(n));
    }
}

/// A map or set keyed by grid keys (or pairs of vertex indices).
type KeyMap<K, V> = HashMap<K, V, BuildHasherDefault<KeyHasher>>;
type KeySet<K> = HashSet<K, BuildHasherDefault<KeyHasher>>;

/// G at every corner of `cells`, by key.
fn corner_values(
    field: &SliceField,
    params: &[f64],
    grid: &Grid,
    cells: &[u64],
    known: &mut KeyMap<u64, f64>,
) {
    let mut wanted: Vec<u64> = cells
        .iter()
        .flat_map(|&cell| (0..8).map(move |c| key(corner_of(unkey(cell), c))))
        .filter(|k| !known.contains_key(k))
        .collect();
    wanted.sort_unstable();
    wanted.dedup();
    let values: Vec<f64> = wanted
        .par_iter()
        .map_init(
            || Probe::new(field, params),
            |probe, &k| probe.value(grid.corner(unkey(k))),
        )
        .collect();
    known.extend(wanted.into_iter().zip(values));
}

/// The cells beside `cell` across a face with corners of both signs.
fn needed_neighbours(grid: &Grid, cell: [u32; 3], values: &KeyMap<u64, f64>) -> Vec<u64> {
    let mut out = Vec::new();
    for axis in 0..3 {
        for side in 0..2 {
            let signs = face_corners(axis, side).map(|c| inside(values[&key(corner_of(cell, c))]));
            if signs.iter().all(|&s| s == signs[0]) {
                continue;
            }
            let mut next = cell;
            match side {
                0 if cell[axis] > 0 => next[axis] -= 1,
                1 if cell[axis] + 1 < grid.side() => next[axis] += 1,
                // The grid's border is outside everywhere: never reached.
                _ => continue,
            }
            out.push(key(next));
        }
    }
    out
}

/// Dual contours the cells: module doc.
pub fn contour(field: &SliceField, grid: &Grid, params: &[f64], cells: Vec<u64>) -> Geometry {
    let probe = || Probe::new(field, params);
    let mut cells = cells;
    let mut values = KeyMap::default();
    loop {
        corner_values(field, params, grid, &cells, &mut values);
        let present: KeySet<u64> = cells.iter().copied().collect();
        let mut missing: Vec<u64> = cells
            .iter()
            .flat_map(|&cell| needed_neighbours(grid, unkey(cell), &values))
            .filter(|k| !present.contains(k))
            .collect();
        if missing.is_empty() {
            break;
        }
        missing.sort_unstable();
        missing.dedup();
        cells.extend(missing);
        cells.sort_unstable();
    }

    // Step 2: the crossings.
    let mut edges: Vec<u64> = cells
        .iter()
        .flat_map(|&cell| {
            let cell = unkey(cell);
            let values = &values;
            EDGES.iter().filter_map(move |&(c, axis)| {
                let a = inside(values[&key(corner_of(cell, c))]);
                let b = inside(values[&key(corner_of(cell, c | 1 << axis))]);
                (a != b).then(|| edge_key(corner_of(cell, c), axis))
            })
        })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let crossings: Vec<(DVec3, DVec3)> = edges
        .par_iter()
        .map_init(probe, |probe, &edge| crossing(probe, grid, &values, edge))
        .collect();
    let index: KeyMap<u64, u32> = edges
        .iter()
        .enumerate()
        .map(|(i, &e)| (e, i as u32))
        .collect();

    // Step 3: each cell's cycles and their vertices.
    let patches: Vec<Vec<Patch>> = cells
        .par_iter()
        .map_init(probe, |probe, &cell| {
            cell_patches(probe, grid, &values, &index, &crossings, unkey(cell))
        })
        .collect();
    let mut geometry = Geometry {
        positions: crossings.iter().map(|c| c.0).collect(),
        normals: crossings.iter().map(|c| c.1).collect(),
        triangles: Vec::new(),
    };
    let mut feature = vec![false; geometry.positions.len()];
    for patch in patches.into_iter().flatten() {
        let centre = geometry.positions.len() as u32;
        geometry.positions.push(patch.position);
        geometry.normals.push(patch.normal);
        feature.push(patch.feature);
        let cycle = &patch.cycle;
        for (i, &a) in cycle.iter().enumerate() {
            geometry
                .triangles
                .push([centre, a, cycle[(i + 1) % cycle.len()]]);
        }
    }
    collapse_crossed_features(&mut geometry, &feature);
    flip_features(&mut geometry, &feature);
    untangle(&mut geometry, crossings.len());
    drop_unused(&mut geometry);
    geometry
}

/// The crossing on `edge` and G's unit gradient there (the edge's
/// direction from inside to outside where the gradient is 0 or NaN).
fn crossing(
    probe: &mut Probe,
    grid: &Grid,
    values: &KeyMap<u64, f64>,
    edge: u64,
) -> (DVec3, DVec3) {
    let axis = (edge & 3) as usize;
    let start = unkey(edge >> 2);
    let mut end = start;
    end[axis] += 1;
    let (p0, p1) = (grid.corner(start), grid.corner(end));
    let (mut g0, mut g1) = (values[&key(start)], values[&key(end)]);
    let start_inside = inside(g0);
    // Brackets [t0, t1] with the sign of `start` at t0; NaN counts as
    // outside, so it takes the value +1 for the interpolation.
    let finite = |g: f64| if g.is_nan() { 1.0 } else { g };
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let mut side = 0i8;
    for _ in 0..CROSSING_STEPS {
        if t1 - t0 <= CROSSING_TOLERANCE {
            break;
        }
        let (f0, f1) = (finite(g0), finite(g1));
        let mut t = t0 + (t1 - t0) * f0 / (f0 - f1);
        if !(t > t0 && t < t1) {
            t = 0.5 * (t0 + t1);
        }
        let g = probe.value(p0.lerp(p1, t));
        if inside(g) == start_inside {
            (t0, g0) = (t, g);
            // Illinois: halve the end that stayed twice.
            if side == -1 {
                g1 *= 0.5;
            }
            side = -1;
        } else {
            (t1, g1) = (t, g);
            if side == 1 {
                g0 *= 0.5;
            }
            side = 1;
        }
    }
    let t = (0.5 * (t0 + t1)).clamp(CROSSING_MARGIN, 1.0 - CROSSING_MARGIN);
    let p = p0.lerp(p1, t);
    let (_, gradient) = probe.gradient(p);
    let mut outward = DVec3::ZERO;
    outward[axis] = if start_inside { 1.0 } else { -1.0 };
    (p, unit_or(gradient, outward))
}

fn unit_or(v: DVec3, fallback: DVec3) -> DVec3 {
    let n = v.normalize_or_zero();
    if n == DVec3::ZERO || !n.is_finite() {
        fallback
    } else {
        n
    }
}

/// One piece of surface in a cell: its vertex and the crossings of its
/// cycle, in the order that makes the fan face outside.
struct Patch {
    position: DVec3,
    normal: DVec3,
    feature: bool,
    cycle: Vec<u32>,
}

fn cell_patches(
    probe: &mut Probe,
    grid: &Grid,
    values: &KeyMap<u64, f64>,
    index: &KeyMap<u64, u32>,
    crossings: &[(DVec3, DVec3)],
    cell: [u32; 3],
) -> Vec<Patch> {
    let outside: [bool; 8] = std::array::from_fn(|c| !inside(values[&key(corner_of(cell, c))]));
    // next[e]: the crossing after crossing e (by grid edge key) along the
    // cell's cycles.
    let mut next: Vec<(u64, u64)> = Vec::with_capacity(12);
    for axis in 0..3 {
        for side in 0..2 {
            let corners = face_corners(axis, side);
            let edge = |k: usize| edge_between(cell, corners[k % 4], corners[(k + 1) % 4]);
            let crossed: Vec<usize> = (0..4)
                .filter(|&k| outside[corners[k]] != outside[corners[(k + 1) % 4]])
                .collect();
            // A segment leaves each crossing from an outside corner to an
            // inside one, counter-clockwise, for the one entering it.
            let tails = crossed.iter().filter(|&&k| outside[corners[k]]);
            for &k in tails {
                let head = match crossed.len() {
                    2 => *crossed.iter().find(|&&j| j != k).expect("two crossings"),
                    _ => {
                        let centre = face_centre(grid, cell, axis, side);
                        if inside(probe.value(centre)) {
                            (k + 3) % 4
                        } else {
                            (k + 1) % 4
                        }
                    }
                };
                next.push((edge(k), edge(head)));
            }
        }
    }
    next.sort_unstable();
    let follow = |e: u64| next[next.binary_search_by_key(&e, |&(a, _)| a).expect("closed")].1;
    let mut seen = KeySet::default();
    let mut cycles: Vec<Vec<u32>> = Vec::new();
    for &(first, _) in &next {
        if !seen.insert(first) {
            continue;
        }
        let mut cycle = vec![index[&first]];
        let mut e = follow(first);
        while e != first {
            seen.insert(e);
            cycle.push(index[&e]);
            e = follow(e);
        }
        cycles.push(cycle);
    }
    let (lo, hi) = (grid.corner(cell), grid.corner(cell.map(|i| i + 1)));
    let alone = cycles.len() == 1;
    cycles
        .into_iter()
        .map(|cycle| {
            let points: Vec<DVec3> = cycle.iter().map(|&i| crossings[i as usize].0).collect();
            let normals: Vec<DVec3> = cycle.iter().map(|&i| crossings[i as usize].1).collect();
            let mass = points.iter().sum::<DVec3>() / points.len() as f64;
            let start = match alone {
                true => qef::minimiser_in(&points, &normals, lo, hi),
                false => mass,
            };
            // A vertex the QEF put beside the cell (a feature within REACH)
            // may move onto G = 0 within that reach too.
            let reach = qef::REACH * (hi - lo).max_element();
            let position = project(probe, start, lo - reach, hi + reach);
            let mean = normals.iter().sum::<DVec3>();
            let (_, gradient) = probe.gradient(position);
            let feature = normals
                .iter()
                .enumerate()
                .any(|(i, a)| normals[i + 1..].iter().any(|b| a.dot(*b) < FEATURE_COS));
            Patch {
                position,
                normal: unit_or(gradient, unit_or(mean, DVec3::Z)),
                feature,
                cycle,
            }
        })
        .collect()
}

/// The centre of face (`axis`, `side`) of `cell`.
fn face_centre(grid: &Grid, cell: [u32; 3], axis: usize, side: usize) -> DVec3 {
    let mut half = cell.map(|i| 2 * i + 1);
    half[axis] = 2 * cell[axis] + 2 * side as u32;
    grid.point(half)
}

/// `p` moved towards G = 0 by Newton steps along the gradient, each kept
/// only if it lowers |G| and stays in the cell [lo, hi].
fn project(probe: &mut Probe, mut p: DVec3, lo: DVec3, hi: DVec3) -> DVec3 {
    let (mut g, mut gradient) = probe.gradient(p);
    for _ in 0..PROJECTION_STEPS {
        let length2 = gradient.length_squared();
        if g == 0.0 || !g.is_finite() || length2.is_nan() || length2 <= 0.0 {
            break;
        }
        let q = p - g / length2 * gradient;
        if !(q.cmpge(lo).all() && q.cmple(hi).all()) {
            break;
        }
        let (gq, gradient_q) = probe.gradient(q);
        if gq.is_nan() || gq.abs() >= g.abs() {
            break;
        }
        (p, g, gradient) = (q, gq, gradient_q);
    }
    p
}

fn triangle_normal(geometry: &Geometry, t: [u32; 3]) -> DVec3 {
    let [a, b, c] = t.map(|i| geometry.positions[i as usize]);
    (b - a).cross(c - a)
}

/// The pairs (i, j), i < j, of a fan's triangle (c1, a, b) and the
/// triangle across its segment, (c2, b, a), whose centres both sit on a
/// feature. Each triangle has one segment, so it is in one pair at most.
fn feature_pairs(geometry: &Geometry, feature: &[bool]) -> Vec<(usize, usize)> {
    let by_segment: KeyMap<(u32, u32), usize> = geometry
        .triangles
        .iter()
        .enumerate()
        .map(|(i, t)| ((t[1], t[2]), i))
        .collect();
    let centre = |k: usize| geometry.triangles[k][0] as usize;
    (0..geometry.triangles.len())
        .filter_map(|i| {
            let [_, a, b] = geometry.triangles[i];
            let &j = by_segment.get(&(b, a))?;
            (i < j && feature[centre(i)] && feature[centre(j)]).then_some((i, j))
        })
        .collect()
}

/// Step 4's first half: two feature vertices across a segment that lie
/// on their feature the wrong way round (a vertex placed outside its
/// cell, on a feature that passes beside the cell, can pass its
/// neighbour's), so that flipping would fold both triangles, are merged
/// into one at their midpoint, and the segment's two triangles, then one
/// reversed over the other, are dropped. The merge is made only where the
/// two fans share no crossing but the segment's two (the link condition
/// of an edge collapse), so the mesh stays manifold.
fn collapse_crossed_features(geometry: &mut Geometry, feature: &[bool]) {
    let mut cycles: KeyMap<u32, KeySet<u32>> = KeyMap::default();
    for t in &geometry.triangles {
        cycles.entry(t[0]).or_default().insert(t[1]);
    }
    let mut merged: KeyMap<u32, u32> = KeyMap::default();
    let mut dropped = vec![false; geometry.triangles.len()];
    for (i, j) in feature_pairs(geometry, feature) {
        let [c1, a, b] = geometry.triangles[i];
        let c2 = geometry.triangles[j][0];
        if merged.contains_key(&c1) || merged.contains_key(&c2) || c1 == c2 {
            continue;
        }
        let n = |t| triangle_normal(geometry, t);
        let (na, nb) = (geometry.normals[a as usize], geometry.normals[b as usize]);
        let reversed = n([c1, a, c2]).dot(na) < 0.0 && n([c2, b, c1]).dot(nb) < 0.0;
        let shared = cycles[&c1].intersection(&cycles[&c2]).count();
        if !reversed || shared != 2 {
            continue;
        }
        // Both on the feature: their midpoint is on it too.
        let place = 0.5 * (geometry.positions[c1 as usize] + geometry.positions[c2 as usize]);
        geometry.positions[c1 as usize] = place;
        merged.insert(c2, c1);
        merged.insert(c1, c1);
        dropped[i] = true;
        dropped[j] = true;
    }
    if merged.is_empty() {
        return;
    }
    let mut kept = Vec::with_capacity(geometry.triangles.len());
    for (t, dropped) in geometry.triangles.iter().zip(dropped) {
        if !dropped {
            kept.push(t.map(|v| merged.get(&v).copied().unwrap_or(v)));
        }
    }
    geometry.triangles = kept;
}

/// Removes the vertices no triangle uses (those merged away), keeping
/// the others in order.
fn drop_unused(geometry: &mut Geometry) {
    let mut used = vec![false; geometry.positions.len()];
    for &v in geometry.triangles.iter().flatten() {
        used[v as usize] = true;
    }
    if used.iter().all(|&u| u) {
        return;
    }
    let mut index = vec![u32::MAX; used.len()];
    let mut next = 0;
    for (v, &u) in used.iter().enumerate() {
        if u {
            index[v] = next;
            geometry.positions[next as usize] = geometry.positions[v];
            geometry.normals[next as usize] = geometry.normals[v];
            next += 1;
        }
    }
    geometry.positions.truncate(next as usize);
    geometry.normals.truncate(next as usize);
    for t in &mut geometry.triangles {
        *t = t.map(|v| index[v as usize]);
    }
}

/// Step 4 of the module doc. A fan's triangle is (centre, a, b), its
/// segment a -> b; the triangle across it is (other centre, b, a).
fn flip_features(geometry: &mut Geometry, feature: &[bool]) {
    let mut diagonals: KeySet<(u32, u32)> = KeySet::default();
    for (i, j) in feature_pairs(geometry, feature) {
        let [c1, a, b] = geometry.triangles[i];
        let c2 = geometry.triangles[j][0];
        if geometry.triangles[j] != [c2, b, a] || diagonals.contains(&(c1.min(c2), c1.max(c2))) {
            continue;
        }
        let (old1, old2) = ([c1, a, b], [c2, b, a]);
        let (new1, new2) = ([c1, a, c2], [c2, b, c1]);
        let n = |t| triangle_normal(geometry, t);
        let (n_old1, n_old2, n_new1, n_new2) = (n(old1), n(old2), n(new1), n(new2));
        // Each new triangle faces the way the surface does at its crossing.
        let (na, nb) = (geometry.normals[a as usize], geometry.normals[b as usize]);
        if !(n_new1.dot(na) > 0.0 && n_new2.dot(nb) > 0.0) {
            continue;
        }
        let fit = |t1: DVec3, t2: DVec3| {
            let (t1, t2) = (t1.normalize_or_zero(), t2.normalize_or_zero());
            let (na, nb) = (geometry.normals[a as usize], geometry.normals[b as usize]);
            t1.dot(na) + t2.dot(nb)
        };
        // After the flip, a's triangle is new1 and b's is new2; before it,
        // each of them touched both old triangles.
        let before = 0.5 * (fit(n_old1, n_old2) + fit(n_old2, n_old1));
        if fit(n_new1, n_new2) <= before {
            continue;
        }
        geometry.triangles[i] = new1;
        geometry.triangles[j] = new2;
        diagonals.insert((c1.min(c2), c1.max(c2)));
    }
}

/// Whether triangle `t` faces against, or across, G's gradient at one of
/// its crossings (the vertices below `crossings`).
fn folded(geometry: &Geometry, crossings: usize, t: [u32; 3]) -> bool {
    let n = triangle_normal(geometry, t);
    t.iter()
        .any(|&v| (v as usize) < crossings && n.dot(geometry.normals[v as usize]) <= 0.0)
}

/// Step 5 of the module doc: each folded triangle is flipped with the
/// triangle across one of its edges, where both new triangles have a
/// crossing, face the way the surface does at each of them, and the new
/// edge is new. Each flip leaves one folded triangle fewer at least, so
/// the loop ends.
fn untangle(geometry: &mut Geometry, crossings: usize) {
    let mut queue: Vec<usize> = (0..geometry.triangles.len())
        .filter(|&i| folded(geometry, crossings, geometry.triangles[i]))
        .collect();
    if queue.is_empty() {
        return;
    }
    // A flip of a folded triangle t reads the triangles that touch t's
    // vertices (the one across an edge of t, and the edges at t's far
    // vertex), and writes one of them and t: so only those need indexing.
    let near: KeySet<u32> = queue.iter().flat_map(|&i| geometry.triangles[i]).collect();
    let mut by_edge: KeyMap<(u32, u32), usize> = KeyMap::default();
    for (i, t) in geometry.triangles.iter().enumerate() {
        if t.iter().any(|v| near.contains(v)) {
            for k in 0..3 {
                by_edge.insert((t[k], t[(k + 1) % 3]), i);
            }
        }
    }
    let has_crossing = |t: [u32; 3]| t.iter().any(|&v| (v as usize) < crossings);
    while let Some(i) = queue.pop() {
        let t = geometry.triangles[i];
        if !folded(geometry, crossings, t) {
            continue;
        }
        for k in 0..3 {
            // t = (u, v, p) and the triangle across u -> v is (v, u, q):
            // the quad u, q, v, p, split along p -> q instead.
            let (u, v, p) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let Some(&j) = by_edge.get(&(v, u)) else {
                continue;
            };
            let s = geometry.triangles[j];
            let q = s
                .into_iter()
                .find(|&w| w != u && w != v)
                .expect("a triangle");
            if p == q || by_edge.contains_key(&(p, q)) || by_edge.contains_key(&(q, p)) {
                continue;
            }
            let (a, b) = ([u, q, p], [v, p, q]);
            let fits = |t: [u32; 3]| has_crossing(t) && !folded(geometry, crossings, t);
            if !(fits(a) && fits(b)) {
                continue;
            }
            for old in [t, s] {
                for k in 0..3 {
                    by_edge.remove(&(old[k], old[(k + 1) % 3]));
                }
            }
            for (new, index) in [(a, i), (b, j)] {
                for k in 0..3 {
                    by_edge.insert((new[k], new[(k + 1) % 3]), index);
                }
            }
            geometry.triangles[i] = a;
            geometry.triangles[j] = b;
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folded_triangle_is_flipped_with_its_neighbour() {
        // In the plane z = 0, facing +z: (u, v, p) is clockwise, folded
        // over (v, u, q); the diagonal p -> q makes two that face +z.
        let mut geometry = Geometry {
            positions: vec![
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(2.0, 0.0, 0.0),
                DVec3::new(1.0, -0.2, 0.0),
                DVec3::new(1.0, -1.0, 0.0),
            ],
            normals: vec![DVec3::Z; 4],
            triangles: vec![[0, 1, 2], [1, 0, 3]],
        };
        assert!(folded(&geometry, 4, geometry.triangles[0]));
        untangle(&mut geometry, 4);
        assert_eq!(geometry.triangles, [[0, 3, 2], [1, 2, 3]]);
        assert!(geometry.triangles.iter().all(|&t| !folded(&geometry, 4, t)));
        // A fold that no flip mends (the other diagonal folds too) stays.
        geometry.positions[2] = DVec3::new(3.0, -0.2, 0.0);
        geometry.triangles = vec![[0, 1, 2], [1, 0, 3]];
        untangle(&mut geometry, 4);
        assert_eq!(geometry.triangles, [[0, 1, 2], [1, 0, 3]]);
    }
}
