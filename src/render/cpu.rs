//! The CPU backend: casts one ray per pixel, in parallel over bands of
//! rows (rayon), tile by tile, following the rules of [`crate::render`].
//!
//! In: a [`Prepared`] scene and a factory of per-worker evaluators (one per
//! surface, in the surfaces' order). Out: the [`Picture`] and the counts.
//! Each band of [`TILE`] rows is written straight into the picture, so a
//! render holds the picture's [`Picture::BYTES_PER_PIXEL`] bytes a pixel
//! and, per worker, one tile's rays and hits.
//!
//! A band is cut into tiles of [`TILE`] x [`TILE`] pixels, the one unit of
//! work ([`Worker::tile`]); the stop flag is read before each.
//! A tile's rays are traced surface by surface: at a tree depth of 0 by
//! plain sampling of each ray's span, at any other by the
//! screen-space tiles ([`super::tiles`], in place of the walk down the
//! world-space 16-tree, which the GPU backend keeps, and [`Culling::Walk`]
//! too, for benches/tiles.rs to measure beside the tiles: docs/method.md
//! section 4.6 gives the measurements and the decision).
//! Either way every hit is the one plain sampling finds, and the hits are
//! shaded with F's full gradient.

use glam::DVec4;
use rayon::prelude::*;

use super::camera::{Ray, Region};
use super::prepared::{Prepared, PreparedSurface};
use super::roots::RayField;
use super::rules::{distance_to_boundary, highlight, shade, FieldEvaluator, Picture, RenderStats};
use super::tiles::{RootTile, TilePass, TILE};
use super::walk;
use crate::ir::Color;

/// How the CPU culls the sample intervals at a tree depth above 0 (0 is
/// plain sampling either way; the walk reads the installed trees, which
/// may be shallower: the same picture).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Culling {
    /// Each ray walks the world-space 16-tree ([`super::walk`]).
    Walk,
    /// Screen-space tiles ([`super::tiles`]).
    #[default]
    Tiles,
}

/// Renders the picture. `progress` is called once per finished row (a
/// band's rows when the band is done); once `stopped` holds, no band or
/// tile starts, and the bands under way are not finished.
pub fn render<E, M>(
    prepared: &Prepared,
    make_evaluators: M,
    culling: Culling,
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
    let band_length = row_length * TILE as usize;
    let stats = picture
        .color
        .par_chunks_mut(band_length)
        .zip(picture.depth.par_chunks_mut(band_length))
        .enumerate()
        .map_init(
            || Worker {
                prepared,
                evaluators: make_evaluators(),
                culling,
                counts: RenderStats::default(),
                tiles: TilePass::new(prepared),
                rays: Vec::new(),
                local: Vec::new(),
                limits: Vec::new(),
                roots: Vec::new(),
                best: Vec::new(),
            },
            |worker, (band, (colors, depths))| {
                if stopped() {
                    return RenderStats::default();
                }
                let rows = (colors.len() / row_length) as u32;
                let mut hits = 0;
                for x in (0..width).step_by(TILE as usize) {
                    // A wide band is many tiles: a stop ends it between two.
                    if x > 0 && stopped() {
                        return RenderStats::default();
                    }
                    let tile = Region {
                        x: region.x + x,
                        y: region.y + band as u32 * TILE,
                        width: TILE.min(width - x),
                        height: rows,
                    };
                    hits += worker.tile(tile, x as usize, row_length, colors, depths);
                }
                for _ in 0..rows {
                    progress();
                }
                RenderStats {
                    rays: u64::from(width) * u64::from(rows),
                    hits,
                    ..std::mem::take(&mut worker.counts)
                }
            },
        )
        .reduce(RenderStats::default, RenderStats::sum);
    (picture, stats)
}

/// A hit: the surface, the ray parameter and the point in its own coordinates.
#[derive(Copy, Clone)]
struct Hit {
    surface: usize,
    t: f64,
    local: DVec4,
}

/// One rayon worker's state: its evaluators, counts and tile buffers.
struct Worker<'a, E> {
    prepared: &'a Prepared,
    evaluators: Vec<E>,
    culling: Culling,
    /// The evaluations, enclosures and tiles of the band in hand.
    counts: RenderStats,
    tiles: TilePass<'a>,
    /// The tile's rays, row by row; in the surface's coordinates; the
    /// nearest hit so far along each; this surface's roots.
    rays: Vec<Ray>,
    local: Vec<Ray>,
    limits: Vec<f64>,
    roots: Vec<Option<f64>>,
    best: Vec<Option<Hit>>,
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
    /// Traces and shades the pixels of `tile`, which starts `x` pixels into
    /// its band's rows of `row_length`; returns its hits.
    fn tile(
        &mut self,
        tile: Region,
        x: usize,
        row_length: usize,
        colors: &mut [glam::Vec3],
        depths: &mut [f32],
    ) -> u64 {
        let prepared = self.prepared;
        self.rays.clear();
        for j in tile.y..tile.y + tile.height {
            for i in tile.x..tile.x + tile.width {
                self.rays.push(prepared.view.ray(i, j));
            }
        }
        self.trace(tile.width as usize, (tile.x, tile.y));
        let mut hits = 0;
        for n in 0..self.rays.len() {
            let (ray, hit) = (self.rays[n], self.best[n]);
            let (color, t) = match hit {
                Some(hit) => (self.shade(&ray, &hit), hit.t),
                None => (prepared.look.background, f64::INFINITY),
            };
            hits += u64::from(t.is_finite());
            let at = (n / tile.width as usize) * row_length + x + n % tile.width as usize;
            colors[at] = color.as_vec3();
            depths[at] = t as f32;
        }
        hits
    }

    /// The nearest root over all surfaces along each of the tile's rays
    /// (`width` a row, from pixel `origin`), into `best`.
    fn trace(&mut self, width: usize, origin: (u32, u32)) {
        self.best.clear();
        self.best.resize(self.rays.len(), None);
        let prepared = self.prepared;
        for (index, surface) in prepared.surfaces.iter().enumerate() {
            let rotate = &prepared.look.rotations[index];
            self.local.clear();
            self.local
                .extend(self.rays.iter().map(|ray| ray.to_local(rotate)));
            self.limits.clear();
            (self.limits).extend(
                self.best
                    .iter()
                    .map(|hit| hit.map_or(f64::INFINITY, |h| h.t)),
            );
            self.roots.clear();
            if prepared.settings.tree_depth == 0 || self.culling == Culling::Walk {
                for n in 0..self.local.len() {
                    let root = self.first_root(index, surface, n);
                    self.roots.push(root);
                }
            } else {
                let evaluator = &self.evaluators[index];
                let tile = RootTile {
                    rays: &self.local,
                    width,
                    origin,
                };
                self.tiles.first_roots(
                    surface,
                    (evaluator.tape(), evaluator.params()),
                    tile,
                    &self.limits,
                    &mut self.roots,
                    &mut self.counts,
                );
            }
            for ((best, root), ray) in self.best.iter_mut().zip(&self.roots).zip(&self.local) {
                if let Some(t) = *root {
                    *best = Some(Hit {
                        surface: index,
                        t,
                        local: ray.at(t),
                    });
                }
            }
        }
    }

    /// The first root of F along the tile's ray `n` (surface coordinates)
    /// before its limit, by the walk down the surface's tree (plain
    /// sampling for a tree of depth 0).
    fn first_root(&mut self, index: usize, surface: &PreparedSurface, n: usize) -> Option<f64> {
        let (ray, limit) = (&self.local[n], self.limits[n]);
        let mut f = Probe {
            evaluator: &mut self.evaluators[index],
            ray,
            counts: &mut self.counts,
        };
        walk::first_root(self.prepared, surface, ray, limit, &mut f)
    }

    /// The colour of a hit along `ray`.
    fn shade(&mut self, ray: &Ray, hit: &Hit) -> Color {
        let prepared = self.prepared;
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
        highlight(
            &prepared.settings,
            shaded,
            n.dot(ray.dir),
            distance_to_boundary(&surface.domain, hit.local),
            band,
        )
    }
}
