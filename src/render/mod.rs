//! Rendering: the rules every backend follows; the CPU backend ([`cpu`],
//! the reference) and the GPU backend ([`gpu`], the same rules in WGSL);
//! and the [`Engine`] ([`engine`]) that every front end renders with: it
//! owns both backends for one scene, picks between them (`--backend cpu |
//! gpu | auto`, and falling back from the GPU to the CPU), renders any
//! camera and size without rebuilding anything, and rebuilds the trees of
//! new params in the background, drawing with plain trees meanwhile.
//!
//! In: a checked [`Scene`], param values and [`Overrides`] from the command
//! line. Out: a [`Picture`] (linear colours and depths, row 0 at the top,
//! in f32: [`Picture::BYTES_PER_PIXEL`]) and [`RenderStats`].
//!
//! The rules, fixed here so that the CPU and GPU backends agree pixel for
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

pub mod camera;
pub mod cpu;
pub mod engine;
mod field;
pub mod gpu;
pub mod image;
pub mod nrrd;
pub mod parts;
pub mod roots;
pub mod volume;

use std::sync::Arc;

use glam::{DVec3, DVec4, Vec3};

use crate::ir::{
    Camera, Color, Domain, Light, Look, Material, ParamId, RenderSettings, Roots, Scene, ViewMode,
};
use crate::tree16::{LevelProgress, Slice, Tree16, TreeError};

pub use camera::{Frame, Ray, Region, View};
pub use engine::{Backend, Engine, EngineError};
pub use roots::{refine, sign_change};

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
    fn value(&mut self, p: DVec4) -> f64;
    fn gradient(&mut self, p: DVec4) -> DVec4;
    /// Whether F's interval enclosure over the box [lo, hi] may contain 0:
    /// a NaN enclosure may, an empty one (F undefined there) may not.
    fn may_vanish(&mut self, lo: DVec4, hi: DVec4) -> bool;
}

/// A surface ready to draw: its tree built for the current params.
#[derive(Clone, Debug)]
pub struct PreparedSurface {
    pub domain: Domain,
    pub tree: Tree16,
}

/// Everything a backend needs besides the evaluators.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub view: View,
    pub surfaces: Vec<PreparedSurface>,
    /// The lights, and each surface's material and rotation, for the
    /// current params: uniforms, which rebuild nothing.
    pub look: Look,
    pub settings: RenderSettings,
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
}

/// How far a tree build is: surface number `surface`, at `level`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct BuildProgress {
    pub surface: usize,
    pub level: LevelProgress,
}

/// Command-line replacements for the scene's render settings, and for the
/// volume view's orbit (yaw, pitch, in radians) and opacity at every frame.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub tree_depth: Option<u32>,
    pub samples: Option<u32>,
    pub roots: Option<Roots>,
    pub trees: TreeScope,
    pub view: Option<ViewMode>,
    pub retina: Option<u32>,
    pub depth_cue: Option<bool>,
    pub orbit: Option<(f64, f64)>,
    pub opacity: Option<f64>,
}

impl Overrides {
    /// The scene's settings with these replacements.
    pub fn settings(&self, scene: &RenderSettings) -> RenderSettings {
        RenderSettings {
            width: self.width.unwrap_or(scene.width),
            height: self.height.unwrap_or(scene.height),
            tree_depth: self.tree_depth.unwrap_or(scene.tree_depth),
            samples: self.samples.unwrap_or(scene.samples),
            roots: self.roots.unwrap_or(scene.roots),
            view: self.view.unwrap_or(scene.view),
            retina: self.retina.unwrap_or(scene.retina),
            depth_cue: self.depth_cue.unwrap_or(scene.depth_cue),
            ..*scene
        }
    }

    /// `look` with the orbit and opacity replaced.
    pub fn look(&self, mut look: Look) -> Look {
        if let Some((yaw, pitch)) = self.orbit {
            (look.volume.yaw, look.volume.pitch) = (yaw, pitch);
        }
        if let Some(opacity) = self.opacity {
            look.volume.opacity = opacity;
        }
        look
    }
}

/// What a surface's 16-tree covers. Either way the pictures are the same,
/// byte for byte: a tree only saves a ray the cells it cannot meet.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum TreeScope {
    /// All of the domain, so that any camera and rotation can use it: what
    /// the viewer and animations need, since their camera and rotations
    /// are uniforms that rebuild nothing.
    #[default]
    #[cfg_attr(
        feature = "cli",
        value(help = "all of the domain: one tree serves every camera")
    )]
    Domain,
    /// Only the cells that the view's hyperplane meets ([`Slice`]), since
    /// a camera's rays never leave it: a still picture builds a fraction
    /// of the tree. A new camera or rotation that moves a surface's
    /// hyperplane rebuilds its tree ([`Renderer::set_view`]).
    #[cfg_attr(
        feature = "cli",
        value(help = "the cells the camera's hyperplane meets")
    )]
    View,
}

/// The slices' thickness, relative to the distances involved: f32 rays on
/// the GPU stray from their hyperplane by about 2^-23 of those.
const SLICE_MARGIN: f64 = 1.0 / 16384.0;

/// A scene compiled for rendering: evaluators and 16-trees for one set of
/// param values. New params rebuild the trees of the surfaces whose
/// fields read a param that changed ([`Renderer::set_params`]); a new
/// camera or size ([`Renderer::set_view`]) or look ([`Renderer::set_look`])
/// needs nothing rebuilt.
pub struct Renderer {
    fields: Fields,
    params: Vec<f64>,
    prepared: Prepared,
    /// Counts tree installs, so that a GPU backend knows when to upload them.
    tree_generation: u64,
    scope: TreeScope,
    /// Applied to every look set ([`Overrides::look`]).
    overrides: Overrides,
}

impl Renderer {
    /// The look at `params` and every surface's tree for them.
    pub fn new(
        scene: &Scene,
        params: Vec<f64>,
        overrides: Overrides,
    ) -> Result<Renderer, EngineError> {
        Renderer::new_reporting(scene, params, overrides, &|_| {})
    }

    /// [`Renderer::new`], saying how far the tree builds are.
    pub fn new_reporting(
        scene: &Scene,
        params: Vec<f64>,
        overrides: Overrides,
        progress: &(dyn Fn(BuildProgress) + Sync),
    ) -> Result<Renderer, EngineError> {
        let look = overrides.look(scene.look(&params)?);
        let settings = overrides.settings(&scene.render);
        let fields = Fields {
            compiled: scene
                .surfaces
                .iter()
                .map(|s| field::CompiledField::new(&s.field))
                .collect(),
            domains: scene.surfaces.iter().map(|s| s.domain).collect(),
            reads: scene.surfaces.iter().map(|s| s.field.params()).collect(),
        };
        let view = match settings.view {
            ViewMode::Slice => View::new(&look.camera, settings.width, settings.height),
            ViewMode::Volume => View::retina(&look.camera, settings.retina),
        };
        let slices = slices(overrides.trees, &view, &look, &fields.domains);
        let trees = fields.build_trees(
            &params,
            settings.tree_depth,
            None,
            &slices,
            &|| false,
            progress,
        )?;
        Ok(Renderer {
            prepared: Prepared {
                view,
                surfaces: scene
                    .surfaces
                    .iter()
                    .zip(trees)
                    .map(|(s, tree)| PreparedSurface {
                        domain: s.domain,
                        tree: tree.expect("every tree is built"),
                    })
                    .collect(),
                look,
                settings,
            },
            fields,
            params,
            tree_generation: 0,
            scope: overrides.trees,
            overrides,
        })
    }

    /// Takes new param values, rebuilding (to the settings' `tree_depth`)
    /// the trees of the surfaces whose fields read a param that changed,
    /// and any tree not of that depth. The look is the caller's to set.
    pub fn set_params(&mut self, params: Vec<f64>) -> Result<(), TreeError> {
        let mut wanted = self.fields.changed(&self.params, &params);
        for (want, surface) in wanted.iter_mut().zip(&self.prepared.surfaces) {
            *want |= surface.tree.depth != self.prepared.settings.tree_depth;
        }
        let depth = self.prepared.settings.tree_depth;
        let slices = self.slices();
        let trees =
            self.fields
                .build_trees(&params, depth, Some(&wanted), &slices, &|| false, &|_| {})?;
        self.params = params;
        self.install_trees(trees);
        Ok(())
    }

    /// Each surface's [`Slice`] under the renderer's [`TreeScope`].
    fn slices(&self) -> Vec<Option<Slice>> {
        let prepared = &self.prepared;
        slices(
            self.scope,
            &prepared.view,
            &prepared.look,
            &self.fields.domains,
        )
    }

    /// Under [`TreeScope::View`], rebuilds the trees whose hyperplane the
    /// view or the rotations moved, at the settings' depth, or, past the
    /// leaf budget, at depth 0 (the same picture, by the rules above).
    fn follow_view(&mut self) {
        let slices = self.slices();
        let moved: Vec<bool> = (self.prepared.surfaces.iter().zip(&slices))
            .map(|(surface, slice)| surface.tree.slice != *slice)
            .collect();
        if !moved.contains(&true) {
            return;
        }
        let depth = self.prepared.settings.tree_depth;
        let build = |depth| {
            self.fields.build_trees(
                &self.params,
                depth,
                Some(&moved),
                &slices,
                &|| false,
                &|_| {},
            )
        };
        let trees = build(depth)
            .or_else(|_| build(0))
            .expect("a tree of depth 0 is its root alone");
        self.install_trees(trees);
    }

    /// Installs the trees built (`Some`, by surface), of any depth: by the
    /// rules above every depth draws the same picture. A tree of a slice
    /// that the view has left since its build started is not installed.
    fn install_trees(&mut self, trees: Vec<Option<Tree16>>) {
        let mut installed = false;
        let slices = self.slices();
        for ((surface, tree), slice) in self.prepared.surfaces.iter_mut().zip(trees).zip(slices) {
            if let Some(tree) = tree.filter(|tree| tree.slice == slice) {
                surface.tree = tree;
                installed = true;
            }
        }
        self.tree_generation += u64::from(installed);
    }

    /// Replaces the lights, materials, rotations and colours; nothing is
    /// rebuilt. The camera is [`Renderer::set_view`]'s.
    pub fn set_look(&mut self, look: Look) {
        self.prepared.look = self.overrides.look(look);
        self.follow_view();
    }

    /// The param values the trees were built for.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// Changes whenever the trees are rebuilt.
    pub fn tree_generation(&self) -> u64 {
        self.tree_generation
    }

    /// Replaces the camera and the image size.
    pub fn set_view(&mut self, camera: &Camera, width: u32, height: u32) {
        self.set_rays(View::new(camera, width, height));
    }

    /// Replaces the rays to cast: a slice view's or a retina's.
    pub fn set_rays(&mut self, view: View) {
        self.prepared.view = view;
        self.follow_view();
    }

    /// The size of the image last cast: a slice view's picture (its
    /// region's, for part of one), or a retina of side N as N x N^2.
    pub fn size(&self) -> (u32, u32) {
        let region = self.prepared.view.region();
        (region.width, region.height)
    }

    /// The size of the pictures the settings ask for, in either view.
    pub fn picture_size(&self) -> (u32, u32) {
        let settings = &self.prepared.settings;
        (settings.width, settings.height)
    }

    /// Replaces the orbit (yaw, pitch, in radians) of this and every
    /// later look, as `--orbit` does.
    pub fn set_orbit(&mut self, yaw: f64, pitch: f64) {
        self.overrides.orbit = Some((yaw, pitch));
        self.reapply_overrides();
    }

    /// Replaces the volume view's opacity of this and every later look, as
    /// `--opacity` does.
    pub fn set_opacity(&mut self, opacity: f64) {
        self.overrides.opacity = Some(opacity);
        self.reapply_overrides();
    }

    fn reapply_overrides(&mut self) {
        let look = self.prepared.look.clone();
        self.prepared.look = self.overrides.look(look);
    }

    pub fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    pub fn surfaces(&self) -> &[PreparedSurface] {
        &self.prepared.surfaces
    }

    /// Renders on the CPU; `progress` is called once per finished row.
    pub fn render_cpu(&self, progress: &(dyn Fn() + Sync)) -> (Picture, RenderStats) {
        cpu::render(
            &self.prepared,
            || {
                self.fields
                    .compiled
                    .iter()
                    .map(|f| f.point_evaluator(&self.params))
                    .collect()
            },
            progress,
        )
    }
}

/// The surfaces' compiled fields and domains: all a tree build reads, in
/// shared storage so that the engine's build thread reads the same tapes.
#[derive(Clone)]
struct Fields {
    compiled: Arc<[field::CompiledField]>,
    domains: Arc<[Domain]>,
    /// The params each field reads ([`crate::ir::Field::params`]).
    reads: Arc<[Vec<ParamId>]>,
}

impl Fields {
    /// By surface: whether its field reads a param that differs between
    /// `old` and `new`.
    fn changed(&self, old: &[f64], new: &[f64]) -> Vec<bool> {
        self.reads
            .iter()
            .map(|reads| {
                reads
                    .iter()
                    .any(|p| old[p.index()].to_bits() != new[p.index()].to_bits())
            })
            .collect()
    }

    /// The 16-trees for `params` of the surfaces `wanted` says (all of
    /// them for `None`), `None` for the others. Once `cancelled` says so,
    /// the oracle discards every box, so that an unwanted build ends at
    /// once (with trees to throw away). `progress` hears how far each is.
    fn build_trees(
        &self,
        params: &[f64],
        depth: u32,
        wanted: Option<&[bool]>,
        slices: &[Option<Slice>],
        cancelled: &(dyn Fn() -> bool + Sync),
        progress: &(dyn Fn(BuildProgress) + Sync),
    ) -> Result<Vec<Option<Tree16>>, TreeError> {
        self.compiled
            .iter()
            .zip(self.domains.iter())
            .enumerate()
            .map(|(index, (field, domain))| {
                if wanted.is_some_and(|wanted| !wanted[index]) {
                    return Ok(None);
                }
                let level = |level| {
                    progress(BuildProgress {
                        surface: index,
                        level,
                    })
                };
                let (tape, slice) = (field.value_tape(), slices[index].as_ref());
                Tree16::of_tape(domain, depth, tape, params, slice, &level, cancelled).map(Some)
            })
            .collect()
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
    pub fn new(ray: &Ray) -> Slabs {
        Slabs {
            origin: ray.origin,
            inv: ray.dir.recip(),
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

/// Each surface's [`Slice`] under `scope`: the view's hyperplane, through
/// `from` normal to `over`, in the surface's own coordinates (a rotation
/// keeps the offset n . from), or none.
fn slices(scope: TreeScope, view: &View, look: &Look, domains: &[Domain]) -> Vec<Option<Slice>> {
    // A retina's rays leave the hyperplane: its trees cover the domain.
    if scope == TreeScope::Domain || view.is_retina() {
        return vec![None; domains.len()];
    }
    (look.rotations.iter().zip(domains))
        .map(|(rotate, domain)| {
            let inverse = rotate.transpose();
            let (normal, from) = (inverse * view.frame.over, inverse * view.from);
            let reach = domain.lo.abs().max(domain.hi.abs()).length();
            Some(Slice {
                normal,
                offset: normal.dot(from),
                margin: SLICE_MARGIN * (from.length() + reach),
            })
        })
        .collect()
}
