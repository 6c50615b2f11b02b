//! How an image is cut into tiles, and how long a tile may take.
//!
//! In: the scene's field sizes and a [`Prepared`] frame (settings, trees,
//! lights). Out: the tile side, from an upper estimate of one ray's work
//! ([`RayWork`]) against [`TILE_WORK_BUDGET`], and the limit on every wait
//! for the device ([`tile_timeout`]). Holds: no tile's estimated work
//! passes the budget unless it is a single pixel, the least a dispatch
//! can do.

use std::time::Duration;

use crate::codegen::wgsl::{SCREEN_TILE, SEGMENTS, WORKGROUP_SIDE};
use crate::deriv::gradient;
use crate::ir::{Roots, Scene};
use crate::render::prepared::Prepared;
use crate::render::roots::MAX_PARTS;

/// The largest tile side, in pixels.
pub const TILE_SIDE: u32 = 256;

/// The work one tile may take, in [`RayWork`] units (one DAG node
/// evaluated once) summed over its pixels: 2^31, a full 256 x 256 tile of
/// rays of 32768 units each (the hypersphere example's depth-5 walk and 64
/// samples of its small field are about 18000). On lavapipe on two busy
/// cores a tile of the whole budget takes under a second (a 32 x 32 tile
/// of tests/hostile/gpu_samples_100000.imp4, 72% of it, about 0.3 s); on a
/// GPU, milliseconds.
pub const TILE_WORK_BUDGET: u64 = 1 << 31;

/// Units a child's slab test costs in [`RayWork`]: a few vector operations.
pub const CELL_TEST_WORK: u64 = 8;

/// Units one light costs in [`RayWork`] when a hit is shaded.
pub const LIGHT_WORK: u64 = 32;
/// An interval evaluation of F, in evaluations of F at a point: each
/// operation works on two bounds, and products and powers on more.
pub const ENCLOSURE_WORK: u64 = 4;

/// How long [`super::GpuRenderer::render`] waits for one tile before giving up.
pub const DEFAULT_TILE_TIMEOUT: Duration = Duration::from_secs(60);

/// The limit on every wait for the device: `IMP4_GPU_TIMEOUT_MS`
/// milliseconds when that is set to a positive integer (for tests), else
/// [`DEFAULT_TILE_TIMEOUT`], far above what a tile of
/// [`TILE_WORK_BUDGET`] takes even on a software rasteriser.
pub fn tile_timeout() -> Duration {
    std::env::var("IMP4_GPU_TIMEOUT_MS")
        .ok()
        .and_then(|ms| ms.trim().parse::<u64>().ok())
        .filter(|&ms| ms > 0)
        .map_or(DEFAULT_TILE_TIMEOUT, Duration::from_millis)
}

/// An upper estimate of one ray's work in the shader, in units of one DAG
/// node evaluated once, from everything that makes a ray cost: per
/// surface, at most `samples + 1` evaluations of F while sampling (the
/// tree only skips intervals, never adds any) and `bisection` more, each
/// costing F's nodes; with certified roots, an enclosure of every interval
/// and one search of [`MAX_PARTS`] parts (two enclosures and a value
/// each: a search that ends without a hit needs enclosures that hold 0
/// where F does not vanish, so the estimate counts one), an enclosure
/// costing `ENCLOSURE_WORK` evaluations; one gradient (its nodes) for the
/// hit; the walk of a tree of depth d, where a ray crosses at most
/// 4 * 2^l + 1 cells of level l and tries at most 16 children in each,
/// [`CELL_TEST_WORK`] a try (the tile pass replaces the walk, and the
/// walk's term stands for the live segments' search too); the ray's
/// share of its screen tile's enclosures in the tile pass, [`SEGMENTS`]
/// a tile of [`SCREEN_TILE`]² rays; and [`LIGHT_WORK`] per light for the
/// shading.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RayWork {
    /// Per surface, in scene order: the DAG nodes of F and of its gradient.
    pub nodes: Vec<(u64, u64)>,
}

impl RayWork {
    /// The node counts of `scene`'s fields and gradients.
    pub fn new(scene: &Scene) -> RayWork {
        let nodes = scene
            .surfaces
            .iter()
            .map(|surface| {
                let field = &surface.field;
                let mut context = field.context.clone();
                let partials = gradient(&mut context, field.root);
                let value = context.reachable_from(&[field.root]).len() as u64;
                (value, context.reachable_from(&partials).len() as u64)
            })
            .collect();
        RayWork { nodes }
    }

    /// The units one ray of `prepared` may cost.
    pub fn per_ray(&self, prepared: &Prepared) -> u64 {
        let settings = &prepared.settings;
        let samples = u64::from(settings.samples);
        let certified = match settings.roots {
            Roots::Sampled => 0,
            Roots::Certified => {
                let parts = u64::from(MAX_PARTS);
                ENCLOSURE_WORK * (samples + 2 * parts) + parts
            }
        };
        let evaluations = samples + 1 + u64::from(settings.bisection) + certified;
        let surfaces: u64 = self
            .nodes
            .iter()
            .zip(&prepared.surfaces)
            .map(|(&(value, gradient), surface)| {
                let depth = surface.tree.depth;
                let crossed = 4 * ((1u64 << depth) - 1) + u64::from(depth);
                let tile_pass = u64::from(SEGMENTS) * ENCLOSURE_WORK * value.max(1)
                    / u64::from(SCREEN_TILE * SCREEN_TILE);
                evaluations * value.max(1)
                    + gradient.max(1)
                    + CELL_TEST_WORK * 16 * crossed
                    + tile_pass
            })
            .sum();
        surfaces + LIGHT_WORK * prepared.look.lights.len() as u64
    }
}

/// The tile side for rays of `ray_work` units each: the largest whose
/// tile stays within [`TILE_WORK_BUDGET`], at most [`TILE_SIDE`], a
/// multiple of the screen tiles' side when it is one or more (a dispatch
/// cuts its last screen tiles short, which then cost the tile pass as
/// much as whole ones), else of the workgroup's side when it is one or
/// more (smaller tiles leave lanes of their one workgroup idle), and at
/// least one pixel: a single ray is the least a dispatch can do.
pub fn tile_side(ray_work: u64) -> u32 {
    let side = (TILE_WORK_BUDGET as f64 / ray_work.max(1) as f64).sqrt() as u32;
    let side = side.clamp(1, TILE_SIDE);
    match [SCREEN_TILE, WORKGROUP_SIDE]
        .into_iter()
        .find(|&unit| side >= unit)
    {
        Some(unit) => side / unit * unit,
        None => side,
    }
}
