//! The CPU side of one scene: a [`Renderer`] holds the compiled fields,
//! the param values, the 16-trees built for them and what the next render
//! casts ([`Prepared`]: the view, the look and the settings), changed only
//! through its methods.
//!
//! In: a checked [`Scene`], param values and [`Overrides`]. Out: the
//! [`Prepared`] that either backend renders, and CPU renders. What holds:
//! new params rebuild only the trees whose fields read a param that
//! changed ([`Renderer::set_params`]); a camera, a size, a look or a
//! setting other than the tree depth rebuilds nothing, but under
//! [`TreeScope::View`] a camera or rotation that moves a surface's
//! hyperplane rebuilds its tree ([`Renderer::set_rays`]). A renderer for
//! the CPU alone ([`TreeUse::Cpu`]) builds no tree of the whole domain.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::ir::{Camera, Domain, Look, RenderSettings, Scene, ViewMode};
use crate::tree16::{Slice, Tree16, TreeError};

use super::builds::{BuildProgress, Fields};
use super::camera::View;
use super::cpu;
use super::error::EngineError;
use super::field::CompiledField;
use super::overrides::{Overrides, TreeScope};
use super::prepared::{Prepared, PreparedSurface};
use super::rules::{Picture, RenderStats};
use super::tiles;

/// The slices' thickness, relative to the distances involved: f32 rays on
/// the GPU stray from their hyperplane by about 2^-23 of those.
const SLICE_MARGIN: f64 = 1.0 / 16384.0;

/// Which trees a renderer builds to the settings' depth. The GPU backend
/// and the CPU's walk ([`cpu::Culling::Walk`]) read the trees' cells; the
/// CPU's screen-space tiles read only whether the depth is 0 (plain
/// sampling).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum TreeUse {
    /// Every tree: for the GPU backend, or any backend.
    Cells,
    /// For the CPU backend alone: the trees of a still's view (about 1%
    /// of its render, and what `imp4c -v` reports), but of the trees of
    /// the whole domain, which a retina needs, only the roots (the
    /// tiger's take half a second of CPU time).
    Cpu,
}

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
    tree_use: TreeUse,
    /// The scene's own settings, which the overrides replace parts of.
    scene_settings: RenderSettings,
    /// The look as the params make it, before the overrides.
    own_look: Look,
    overrides: Overrides,
    /// Set from another thread to stop a CPU render before its next row.
    stop: Option<Arc<AtomicBool>>,
}

impl Renderer {
    /// The look at `params` and every surface's tree for them.
    pub fn new(
        scene: &Scene,
        params: Vec<f64>,
        overrides: Overrides,
    ) -> Result<Renderer, EngineError> {
        Renderer::new_reporting(scene, params, overrides, TreeUse::Cells, &|_| {})
    }

    /// [`Renderer::new`] with the trees `tree_use` asks for, saying how
    /// far their builds are.
    pub fn new_reporting(
        scene: &Scene,
        params: Vec<f64>,
        overrides: Overrides,
        tree_use: TreeUse,
        progress: &(dyn Fn(BuildProgress) + Sync),
    ) -> Result<Renderer, EngineError> {
        overrides.check()?;
        let own_look = scene.look(&params)?;
        let look = overrides.look(own_look.clone());
        let settings = overrides.settings(&scene.render);
        let fields = Fields {
            compiled: scene
                .surfaces
                .iter()
                .map(|s| CompiledField::new(&s.field))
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
            built_depth(tree_use, &settings, &slices),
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
            tree_use,
            scene_settings: scene.render,
            own_look,
            overrides,
            stop: None,
        })
    }

    /// Takes new param values, rebuilding (to [`Renderer::built_depth`])
    /// the trees of the surfaces whose fields read a param that changed,
    /// and any tree not of that depth. The look is the caller's to set.
    pub fn set_params(&mut self, params: Vec<f64>) -> Result<(), TreeError> {
        let mut wanted = self.fields.changed(&self.params, &params);
        let slices = self.slices();
        let depth = built_depth(self.tree_use, &self.prepared.settings, &slices);
        for (want, surface) in wanted.iter_mut().zip(&self.prepared.surfaces) {
            *want |= surface.tree.depth != depth;
        }
        let trees =
            self.fields
                .build_trees(&params, depth, Some(&wanted), &slices, &|| false, &|_| {})?;
        self.params = params;
        self.install_trees(trees);
        Ok(())
    }

    /// The depth the trees are built to: the settings', or 0 for those
    /// that [`TreeUse::Cpu`] leaves roots.
    pub fn built_depth(&self) -> u32 {
        built_depth(self.tree_use, &self.prepared.settings, &self.slices())
    }

    /// Each surface's [`Slice`] under the renderer's [`TreeScope`].
    pub(super) fn slices(&self) -> Vec<Option<Slice>> {
        let prepared = &self.prepared;
        slices(
            self.overrides.trees,
            &prepared.view,
            &prepared.look,
            &self.fields.domains,
        )
    }

    /// Under [`TreeScope::View`], rebuilds the trees whose hyperplane the
    /// view or the rotations moved, at [`Renderer::built_depth`], or, past the
    /// leaf budget, at depth 0 (the same picture, by the rules above).
    fn follow_view(&mut self) {
        let slices = self.slices();
        let moved: Vec<bool> = (self.prepared.surfaces.iter().zip(&slices))
            .map(|(surface, slice)| surface.tree.slice != *slice)
            .collect();
        if !moved.contains(&true) {
            return;
        }
        let depth = built_depth(self.tree_use, &self.prepared.settings, &slices);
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
    pub(super) fn install_trees(&mut self, trees: Vec<Option<Tree16>>) {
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
        self.prepared.look = self.overrides.look(look.clone());
        self.own_look = look;
        self.follow_view();
    }

    /// Replaces the overrides, which [`Overrides::check`] has passed: the
    /// settings and the look follow at once, and under a new
    /// [`TreeScope`] the trees are rebuilt on this thread. Trees of
    /// another depth are the caller's to build (the engine's background
    /// builds); until then the installed ones draw the same picture.
    pub fn set_overrides(&mut self, overrides: Overrides) {
        self.overrides = overrides;
        self.prepared.settings = overrides.settings(&self.scene_settings);
        self.prepared.look = overrides.look(self.own_look.clone());
        self.follow_view();
    }

    /// The overrides in force.
    pub fn overrides(&self) -> &Overrides {
        &self.overrides
    }

    /// Takes new param values without building anything; by surface,
    /// whether its field reads a param that changed (its tree is now
    /// stale: the caller installs another).
    pub(super) fn take_params(&mut self, params: Vec<f64>) -> Vec<bool> {
        let changed = self.fields.changed(&self.params, &params);
        self.params = params;
        changed
    }

    /// Installs plain trees (depth 0, right for any params) for the
    /// surfaces `wanted` says, or for all.
    pub(super) fn install_plain_trees(&mut self, wanted: Option<&[bool]>) {
        let plain = self
            .fields
            .build_trees(&self.params, 0, wanted, &self.slices(), &|| false, &|_| {})
            .expect("a tree of depth 0 is its root alone");
        self.install_trees(plain);
    }

    /// The compiled fields, which background builds share.
    pub(super) fn fields(&self) -> &Fields {
        &self.fields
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

    pub fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    pub fn surfaces(&self) -> &[PreparedSurface] {
        &self.prepared.surfaces
    }

    /// The live screen-space tiles of each surface for the next render
    /// ([`tiles::live_tiles`]: with `search`, as the CPU renders them).
    pub fn live_tiles(&self, search: bool) -> Vec<tiles::LiveTile> {
        let fields: Vec<_> = (self.fields.compiled.iter())
            .map(|field| (field.value_tape(), self.params.as_slice()))
            .collect();
        tiles::live_tiles(&self.prepared, &fields, search)
    }

    /// Renders on the CPU; `progress` is called once per finished row.
    pub fn render_cpu(&self, progress: &(dyn Fn() + Sync)) -> (Picture, RenderStats) {
        self.render_cpu_by(cpu::Culling::default(), progress)
    }

    /// [`Renderer::render_cpu`] with the given culling, which never
    /// changes the picture (benches/tiles.rs measures one against the other).
    pub fn render_cpu_by(
        &self,
        culling: cpu::Culling,
        progress: &(dyn Fn() + Sync),
    ) -> (Picture, RenderStats) {
        let stop = || self.stopped();
        cpu::render(
            &self.prepared,
            || {
                self.fields
                    .compiled
                    .iter()
                    .map(|f| f.point_evaluator(&self.params))
                    .collect()
            },
            culling,
            progress,
            &stop,
        )
    }

    /// Makes `stop`, once set, stop every later CPU render before its
    /// next row ([`Renderer::stopped`]); `None` renders to the end.
    pub fn set_stop(&mut self, stop: Option<Arc<AtomicBool>>) {
        self.stop = stop;
    }

    /// Whether the stop flag is set: a render under way leaves its
    /// remaining rows uncast, and its picture is not the scene's.
    pub fn stopped(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|stop| stop.load(Ordering::Relaxed))
    }
}

/// The depth `tree_use` builds the trees of `slices` to under `settings`.
fn built_depth(tree_use: TreeUse, settings: &RenderSettings, slices: &[Option<Slice>]) -> u32 {
    let of_view = slices.iter().all(Option::is_some);
    match tree_use {
        TreeUse::Cpu if !of_view => 0,
        _ => settings.tree_depth,
    }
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
