//! The rules every backend follows, fixed here so that the CPU backend
//! ([`super::cpu`]) and the GPU backend ([`super::gpu`], the same rules in
//! WGSL, whose constants come from here through
//! [`crate::codegen::wgsl::Options`]) agree pixel for pixel
//! (docs/language.md sections 2, 10, 13).
//!
//! In: nothing but the IR's types. Out: the constants, the slab test,
//! Phong shading and the highlights, and what a render returns
//! ([`Picture`], [`RenderStats`]). What holds:
//! pixel (docs/language.md sections 2, 10, 13):
//! - A ray is cast in each surface's own coordinates ([`Ray::to_local`]);
//!   its *span* is the part with t >= 0 inside the domain box.
//! - Slab test ([`Slabs`], [`slab_range`]): with inv = 1 / dir, the ray
//!   meets the planes x_a = p_a at (p - origin) * inv, where a NaN
//!   (0 * inf: the ray lies in the plane) is replaced by inv_a. A box
//!   [lo, hi] with plane parameters a (lo) and b (hi) is crossed over
//!   near = max(0, max_a min(a_a, b_a)) .. far = min_a max(a_a, b_a),
//!   if near <= far. The span is the domain's range.
//! - The 16-tree walk, depth first from the root (the domain): a cell's
//!   children are tried in the order c = i XOR dir_mask, i = 0..16, with
//!   bit a of dir_mask set iff `dir[a] < 0`, skipping those not in the
//!   cell's `child_mask`; child c's box is its parent's halved
//!   (mid = 0.5 (lo + hi); bit a of c picks [mid_a, hi_a] over
//!   [lo_a, mid_a]). A child whose slab range is empty is skipped; one
//!   whose near is at or beyond the nearest hit so far (over the surfaces
//!   already traced, in scene order) ends this surface's walk, since the
//!   order meets crossed children front to back; a leaf is sampled (next
//!   rule) over [near, far]; any other child is walked.
//! - The span is cut into `samples` equal intervals,
//!   t_k = t_enter + k step, step = (t_exit - t_enter) / samples,
//!   k = 0..=samples. The 16-tree only decides which intervals are
//!   evaluated: those that overlap a kept leaf's t-range [t0, t1] widened
//!   by [`INTERVAL_GUARD`] of an interval on each side against rounding,
//!   that is k from `floor((t0 - t_enter) / step - INTERVAL_GUARD)` to
//!   `floor((t1 - t_enter) / step + INTERVAL_GUARD)`, clamped to
//!   0 <= k < samples, in increasing k and never twice (an interval whose
//!   start is at or beyond the nearest hit so far ends the surface). Plain
//!   sampling (`tree_depth = 0`) is the root as the one leaf over the
//!   span. So every tree depth finds the same first sign change as plain
//!   sampling, and the same root: which is why the engine may draw with
//!   plain trees while the full ones are built.
//! - The CPU backend draws a surface whose tree is deeper than 0 with
//!   screen-space tiles instead of the walk ([`super::tiles`],
//!   docs/method.md): a live leaf tile chooses the intervals that start
//!   in its t-range (widened by the same guard), not those that overlap
//!   it. An interval that no live leaf tile chooses lies in the box of a
//!   tile whose enclosure excludes 0, so the tiles too find plain
//!   sampling's first sign change, and its root.
//! - Sampled roots (`roots = sampled`): F is evaluated at both ends of
//!   each chosen interval, and a sign change between t_a and t_b brackets
//!   a root.
//! - Certified roots (`roots = certified`): each chosen interval is first
//!   tested with F's interval enclosure over the ray's points in it (the
//!   box they span); one that excludes 0, or is empty, is skipped with no
//!   point evaluation. Otherwise F is evaluated at its ends and it is
//!   searched ([`roots::certified_root`]): a part whose ends differ in sign
//!   brackets a root; a part no longer than the tolerance below, or halved
//!   [`roots::MAX_SPLITS`] times, is a hit at its midpoint (F may vanish
//!   there and no sample can tell: a tangency, or a part thinner than the
//!   tolerance, so never a miss and perhaps a false hit); any other part is
//!   halved and each half whose enclosure may contain 0 is searched, the
//!   nearer first. Sampling can miss a part thinner than an interval; this
//!   cannot, and finds the same roots wherever sampling finds a sign
//!   change alone in its interval.
//! - A bracket is refined by at most `bisection` evaluations of F
//!   ([`roots::refine`]: false position with the Anderson-Björck rule,
//!   halving where that is slower than halving), and the final bracket's midpoint
//!   is the hit. Before each step, the bracket stops being refined once
//!   its length `hi - lo` is at most the tolerance
//!   `min(ROOT_TOLERANCE * view.pixel_footprint(t_a),
//!   ROOT_TOLERANCE_RELATIVE * max(t_a, 1))` ([`View::root_tolerance`],
//!   t_a the chosen interval's start), and a
//!   step that lands on F = 0 exactly returns that point. The rules read
//!   only the interval, the view and the settings, so the tree depth
//!   cannot change them (a tree may only spare a certified search a false
//!   hit, in a cell it proved F nonzero on).
//!   The first root ends the surface: it is the surface's hit if it is
//!   nearer than the nearest hit so far, else the surface has none. The
//!   nearest hit over all surfaces wins.
//! - Shading is Phong in R^4 ([`shade`]); the silhouette and boundary
//!   highlights are blended on top ([`highlight`]).

use glam::{DVec3, DVec4, Vec3};

use crate::eval::Tape;
use crate::ir::{Color, Domain, Light, Material, RenderSettings};

use crate::codegen::wgsl;

use super::roots::{MAX_PARTS, MAX_SPLITS};

/// Width of the silhouette band, as a bound on |n . dir|: a fixed angular
/// band (grazing within about 14 degrees), so its width in pixels scales
/// with the image like the rest of the picture.
pub const SILHOUETTE_COS: f64 = 0.25;

/// Width of the boundary band, in pixels at the hit's distance: hits closer
/// than this to the domain's boundary take the boundary colour, fading out
/// linearly across the band.
pub const BOUNDARY_PIXELS: f64 = 1.5;

/// How far, in sample intervals, a leaf's t-range is widened before
/// choosing the intervals it overlaps: far more than the rounding of the
/// ray-box and index arithmetic, in f64 or in f32 (an index error of about
/// 1e-7 times t / step), and far less than the whole interval a cruder
/// guard would evaluate at each end of every run of leaves.
pub const INTERVAL_GUARD: f64 = 1.0 / 16.0;

/// The bracket length, in pixels at the bracket's distance, below which
/// refinement stops and an undecided certified part counts as a hit: the
/// hit is then within 1/2048 of a pixel of the root along the ray, far
/// below what a colour or a depth map can show, and a perspective depth is
/// within `a / (1024 H)` relative (`a = tan(fov/2)`, H the image height):
/// 1e-5 for 40 degrees at 36 rows. A tolerance ten times finer costs about
/// three halvings of a certified part, and a step or two of refinement.
pub const ROOT_TOLERANCE: f64 = 1.0 / 1024.0;

/// The most the bracket length may be, relative to its distance (or 1,
/// nearer than that): a small picture's pixels, and a small retina's
/// voxels, are wide, and their depths are data (a retina's NRRD volume).
/// With it a hit is within 1e-4 of the root at distances up to 13, at any
/// resolution; it tightens only pictures under 128 tan(fov/2) rows (47 at
/// 40 degrees), where [`ROOT_TOLERANCE`] alone is coarser.
pub const ROOT_TOLERANCE_RELATIVE: f64 = 1.0 / 65536.0;

/// Evaluates one surface's F and its gradient in the surface's own
/// coordinates. Each rayon worker owns one per surface (its scratch).
pub trait FieldEvaluator {
    /// The tape of F alone and the param values it reads: what the
    /// screen-space tiles prune and evaluate (`src/render/tiles.rs`).
    fn tape(&self) -> &Tape;
    fn params(&self) -> &[f64];
    fn value(&mut self, p: DVec4) -> f64;
    fn gradient(&mut self, p: DVec4) -> DVec4;
    /// Whether F's interval enclosure over the box [lo, hi] may contain 0:
    /// a NaN enclosure may, an empty one (F undefined there) may not.
    fn may_vanish(&mut self, lo: DVec4, hi: DVec4) -> bool;
}

/// Linear colours and ray depths, row-major, row 0 at the top, in f32:
/// [`Picture::BYTES_PER_PIXEL`] bytes a pixel, the most a render keeps per
/// pixel on either backend. f32 loses nothing the outputs keep: the PNG
/// has 8 bits a channel, the PFM f32 depths, and the GPU computes in f32.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    pub width: u32,
    pub height: u32,
    pub color: Vec<Vec3>,
    /// Distance along the unit ray direction; `f32::INFINITY` for a miss.
    pub depth: Vec<f32>,
}

impl Picture {
    /// Bytes a pixel: three f32 channels of colour and an f32 depth.
    pub const BYTES_PER_PIXEL: usize = std::mem::size_of::<Vec3>() + std::mem::size_of::<f32>();

    /// A `width` x `height` picture of `background` with no hits.
    pub fn new(width: u32, height: u32, background: Color) -> Picture {
        let pixels = width as usize * height as usize;
        Picture {
            width,
            height,
            color: vec![background.as_vec3(); pixels],
            depth: vec![f32::INFINITY; pixels],
        }
    }

    /// The index of pixel (i, j) (column, row) in `color` and `depth`.
    pub fn index(&self, i: u32, j: u32) -> usize {
        j as usize * self.width as usize + i as usize
    }

    /// The rows, top first: each row's colours and depths.
    pub fn rows(&self) -> impl DoubleEndedIterator<Item = (&[Vec3], &[f32])> {
        let width = (self.width as usize).max(1);
        self.color.chunks(width).zip(self.depth.chunks(width))
    }
}

const _: () = assert!(Picture::BYTES_PER_PIXEL == 16);

#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderStats {
    pub rays: u64,
    /// Point evaluations of any F (gradients not counted).
    pub evaluations: u64,
    /// Interval evaluations of any F along rays (certified roots).
    pub enclosures: u64,
    pub hits: u64,
    /// The CPU's screen-space tiles (`-v`).
    pub tiles: TileStats,
}

impl RenderStats {
    /// The counts of two parts of a render together.
    pub fn sum(self, other: RenderStats) -> RenderStats {
        RenderStats {
            rays: self.rays + other.rays,
            evaluations: self.evaluations + other.evaluations,
            enclosures: self.enclosures + other.enclosures,
            hits: self.hits + other.hits,
            tiles: self.tiles.sum(other.tiles),
        }
    }
}

/// What the screen-space tiles did (src/render/tiles.rs), for `-v`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileStats {
    /// Tiles whose enclosure was computed, by level, the root tiles' first.
    pub tested: Vec<u64>,
    /// Of those, the tiles whose enclosure may hold 0, by level.
    pub live: Vec<u64>,
    /// The instructions of the live leaves' tapes, in all.
    pub leaf_instructions: u64,
    /// The shortest and the longest tape of a live leaf (0 when none).
    pub leaf_shortest: u64,
    pub leaf_longest: u64,
    /// The longest full tape the tiles started from.
    pub full_instructions: u64,
}

impl TileStats {
    /// The statistics of two parts of a render together.
    pub fn sum(self, other: TileStats) -> TileStats {
        let add = |a: Vec<u64>, b: Vec<u64>| {
            let (mut long, short) = if a.len() >= b.len() { (a, b) } else { (b, a) };
            long.iter_mut().zip(short).for_each(|(x, y)| *x += y);
            long
        };
        let shortest = match (self.leaf_shortest, other.leaf_shortest) {
            (0, b) => b,
            (a, 0) => a,
            (a, b) => a.min(b),
        };
        TileStats {
            tested: add(self.tested, other.tested),
            live: add(self.live, other.live),
            leaf_instructions: self.leaf_instructions + other.leaf_instructions,
            leaf_shortest: shortest,
            leaf_longest: self.leaf_longest.max(other.leaf_longest),
            full_instructions: self.full_instructions.max(other.full_instructions),
        }
    }

    /// The live leaves: the last level's live tiles.
    pub fn live_leaves(&self) -> u64 {
        self.live.last().copied().unwrap_or(0)
    }
}

/// A ray's slab-test constants, shared by every box along it: the
/// t-range where the ray is inside the box [lo, hi], clipped to t >= 0, is
/// `slab_range(slabs.planes(lo), slabs.planes(hi))`.
#[derive(Copy, Clone, Debug)]
pub struct Slabs {
    origin: DVec4,
    inv: DVec4,
}

impl Slabs {
    /// The constants of the ray from `origin` along `dir`.
    pub fn new(origin: DVec4, dir: DVec4) -> Slabs {
        Slabs {
            origin,
            inv: dir.recip(),
        }
    }

    /// The ray parameters where the ray meets the planes x_a = p_a.
    ///
    /// A zero direction component gives +-inf, which is what the slab test
    /// wants, except for a ray that lies in the plane: 0 * inf is NaN. Such
    /// a ray counts as just below the plane (the parameter becomes
    /// `inv_a`, what a tiny positive p_a - o_a would give), so of two cells
    /// sharing that face it is in the lower one only: every point of it is
    /// in both closed cells, so either finds the same roots, and this way
    /// it neither misses both nor walks both.
    pub fn planes(&self, p: DVec4) -> DVec4 {
        let t = (p - self.origin) * self.inv;
        DVec4::select(t.is_nan_mask(), self.inv, t)
    }
}

/// The slab test's last step: the t-range inside a box, clipped to t >= 0,
/// from the ray parameters `a` and `b` where the ray meets the box's
/// lower and upper planes along each axis ([`Slabs::planes`], never NaN).
pub fn slab_range(a: DVec4, b: DVec4) -> Option<(f64, f64)> {
    let near = a.min(b).max_element().max(0.0);
    let far = a.max(b).min_element();
    (near <= far).then_some((near, far))
}

/// Phong in R^4 (docs/method.md section 6) at world point `p` with unit normal
/// `n` facing the ray and unit ray direction `dir`.
pub fn shade(
    material: &Material,
    ambient: Color,
    lights: &[Light],
    p: DVec4,
    n: DVec4,
    dir: DVec4,
) -> Color {
    let eye = -dir;
    let mut color = material.ka * material.ambient * ambient;
    for light in lights {
        let (l, light_color) = match *light {
            Light::Point { position, color } => ((position - p).normalize(), color),
            Light::Directional { direction, color } => (-direction.normalize(), color),
        };
        let n_dot_l = n.dot(l);
        let diffuse = material.kd * n_dot_l.max(0.0) * material.diffuse;
        let reflected = 2.0 * n_dot_l * n - l;
        let specular = if n_dot_l > 0.0 {
            material.ks * reflected.dot(eye).max(0.0).powf(material.shininess) * material.specular
        } else {
            DVec3::ZERO
        };
        color += (diffuse + specular) * light_color;
    }
    color
}

/// Blends the highlights onto a shaded colour: the silhouette by how close
/// |n . dir| is to 0, then the boundary by how close the hit is to the
/// domain's boundary (`boundary_distance`, in units of [`BOUNDARY_PIXELS`]
/// pixels: `band` world units).
pub fn highlight(
    settings: &RenderSettings,
    shaded: Color,
    n_dot_dir: f64,
    boundary_distance: f64,
    band: f64,
) -> Color {
    let mut color = shaded;
    if let Some(silhouette) = settings.silhouette {
        let weight = (1.0 - n_dot_dir.abs() / SILHOUETTE_COS).clamp(0.0, 1.0);
        color = color.lerp(silhouette, weight * weight * (3.0 - 2.0 * weight));
    }
    if let Some(boundary) = settings.boundary {
        let weight = (1.0 - boundary_distance / band).clamp(0.0, 1.0);
        color = color.lerp(boundary, weight);
    }
    color
}

/// The distance from `p` to the boundary of `domain`, for `p` inside it.
pub fn distance_to_boundary(domain: &Domain, p: DVec4) -> f64 {
    (p - domain.lo).min(domain.hi - p).min_element().max(0.0)
}

/// Scales the picture's linear colours by 2^`stops` (`render { exposure }`),
/// after shading and compositing, on either backend's picture: the PNG
/// then clamps and encodes them. An exposure of 0 changes no bit.
pub fn expose(picture: &mut Picture, stops: f64) {
    if stops == 0.0 {
        return;
    }
    let scale = 2f64.powf(stops) as f32;
    for color in &mut picture.color {
        *color *= scale;
    }
}

/// These rules as the WGSL back end takes them.
pub fn wgsl_options() -> wgsl::Options {
    wgsl::Options {
        max_splits: MAX_SPLITS,
        max_parts: MAX_PARTS,
        silhouette_cos: SILHOUETTE_COS,
        boundary_pixels: BOUNDARY_PIXELS,
        interval_guard: INTERVAL_GUARD,
        root_tolerance: ROOT_TOLERANCE,
        root_tolerance_relative: ROOT_TOLERANCE_RELATIVE,
    }
}
