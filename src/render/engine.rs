//! The persistent renderer every front end uses (imp4c, the viewer, and
//! what comes after): one [`Engine`] per scene owns the CPU side (a
//! [`Renderer`]: tapes and 16-trees) and, on `gpu` or `auto`, the GPU
//! pipeline ([`GpuRenderer`]), and holds the backend rules.
//!
//! In: a checked scene, param values, [`Overrides`] and a [`Backend`]
//! choice; then any number of renders (any camera, any size) and changes
//! of params, samples and tree depth. Out: [`Picture`]s, the notes the
//! backend rules produce ([`Engine::take_notes`]) and what a panel shows
//! ([`Engine::active`], the render and tree times).
//!
//! What holds:
//! - A render rebuilds nothing: a camera or size is the view on the CPU
//!   and the frame upload on the GPU; the samples are a setting. Only
//!   params and the tree depth rebuild trees, and the GPU uploads cells
//!   only when the trees changed ([`Renderer::tree_generation`]).
//! - The volume view ([`ViewMode::Volume`]) renders in two steps: the
//!   retina, cast by either backend like a picture N wide and N^2 tall
//!   ([`Engine::retina`]), then its composite at the picture's size
//!   ([`volume::composite`], on the CPU). The engine keeps the last
//!   retina with what it was cast for, so an orbit, an opacity or a size
//!   only composites it again.
//! - The backend rules ([`fall_back`]): a shader naga rejects stops on
//!   every backend (a bug in imp4); with `gpu` any other GPU error stops;
//!   with `auto` the engine says why in a note and renders on the CPU
//!   from then on, whether the GPU failed to start or in a render.
//! - Params in the background ([`Engine::set_params`]): the plain trees
//!   (depth 0, the root as the one leaf) are installed at once, so the
//!   next picture is already right, only slower; the full-depth trees are
//!   built on the engine's one build thread and installed by
//!   [`Engine::poll_trees`]. Every request takes a new generation number;
//!   a build checks it in its box oracle and, once it is stale, discards
//!   every box (it ends at once) and its trees are thrown away, so stale
//!   trees are never installed. The blocking forms
//!   ([`Engine::set_params_blocking`], [`Engine::finish_trees`]) are for
//!   imp4c and animations.
//! - Memory stays flat: a render allocates only its picture, the build
//!   thread is started once and lives as long as the engine, and the GPU
//!   reuses its buffers.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use web_time::Instant;

use super::builds::{BuildProgress, Builds, Built, Job};
use super::camera::View;
pub use super::error::EngineError;
use super::error::GpuError;
use super::gpu::GpuRenderer;
use super::overrides::Overrides;
use super::renderer::{Renderer, TreeUse};
use super::rules::{expose, Picture, RenderStats};
use super::volume::{self, Retina, Showing};
use crate::ir::settings::SettingError;
use crate::ir::{Camera, Look, LookError, Looks, RenderSettings, Scene, ViewMode, VolumeLook};
use crate::tree16::TreeError;

/// Which renderer to use (imp4c's `--backend`).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Backend {
    /// The CPU: the reference ray caster, on every core.
    Cpu,
    /// The GPU: the scene's generated shader on wgpu; without an adapter, an error.
    Gpu,
    /// The GPU when there is an adapter, else the CPU (saying so on stderr).
    Auto,
}

impl Backend {
    /// The trees a renderer for this backend needs: `cpu` renders never
    /// read a tree's cells.
    pub fn tree_use(self) -> TreeUse {
        match self {
            Backend::Cpu => TreeUse::Cpu,
            Backend::Gpu | Backend::Auto => TreeUse::Cells,
        }
    }
}

/// What the GPU's `error` makes of a render with `backend` (`Gpu` or
/// `Auto`): `Err` stops it; `Ok` goes on on the CPU after the note. A
/// shader naga rejects always stops; with `gpu` every error does; with
/// `auto` the note is a `note:` for the machine's limits (no adapter, a
/// tile past its time limit) and a `warning:` otherwise (the GPU refused
/// the scene).
pub fn fall_back(error: GpuError, backend: Backend) -> Result<String, GpuError> {
    match (backend, &error) {
        (_, GpuError::InvalidShader(_)) | (Backend::Cpu | Backend::Gpu, _) => Err(error),
        (Backend::Auto, GpuError::NoAdapter) => {
            Ok("note: no GPU adapter found; rendering on the CPU".to_string())
        }
        (Backend::Auto, GpuError::Timeout { .. }) => {
            Ok(format!("note: {error}\nnote: rendering on the CPU instead"))
        }
        (Backend::Auto, _) => Ok(format!(
            "warning: {error}\nnote: rendering on the CPU instead"
        )),
    }
}

/// The backend that renders now, as a panel names it (`Display`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Active {
    Cpu { threads: usize },
    Gpu { adapter: String },
}

impl std::fmt::Display for Active {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Active::Cpu { threads: 1 } => write!(f, "CPU: 1 thread"),
            Active::Cpu { threads } => write!(f, "CPU: {threads} threads"),
            Active::Gpu { adapter } => write!(f, "GPU: {adapter}"),
        }
    }
}

/// What a render has done: `done` of `total` rows (on the CPU) or tiles
/// (on the GPU). A render that falls back to the CPU starts over in rows.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Progress {
    pub done: u64,
    pub total: u64,
    pub unit: Unit,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Unit {
    Rows,
    Tiles,
}

/// One scene, ready to render again and again; see the module doc.
pub struct Engine {
    backend: Backend,
    /// The scene's camera, lights, materials and rotations, for new params.
    looks: Looks,
    renderer: Renderer,
    /// The GPU pipeline while the GPU renders; `None` on the CPU.
    gpu: Option<GpuRenderer>,
    builds: Builds,
    notes: Vec<String>,
    render_time: Duration,
    /// The counts of the last render, when it ran on the CPU.
    cpu_stats: Option<RenderStats>,
    /// The last retina cast, and what it was cast for.
    retina: Option<(RetinaKey, Retina)>,
}

/// Everything a retina's voxels depend on: its rays; the installed trees,
/// which stand for the params the fields read (every change of those
/// installs new trees) and for the tree depth (a certified search may
/// find a false hit in a cell that a deeper tree proves empty); the look
/// but the orbit and opacity, which stands for the other params; and the
/// settings but the picture's size, the view shown, the depth cue and the
/// exposure (all the composite's). So a
/// param that only turns the orbit casts nothing.
#[derive(Clone, Debug, PartialEq)]
struct RetinaKey {
    view: View,
    trees: u64,
    look: Look,
    settings: RenderSettings,
}

impl RetinaKey {
    fn new(view: View, renderer: &Renderer) -> RetinaKey {
        let prepared = renderer.prepared();
        RetinaKey {
            view,
            trees: renderer.tree_generation(),
            look: Look {
                volume: VolumeLook::default(),
                ..prepared.look.clone()
            },
            settings: RenderSettings {
                width: 0,
                height: 0,
                tree_depth: 0,
                view: ViewMode::Volume,
                depth_cue: false,
                exposure: 0.0,
                ..prepared.settings
            },
        }
    }
}

impl Engine {
    /// Compiles the tapes and builds the full-depth trees on this thread,
    /// then, on `gpu` or `auto`, starts the GPU pipeline (or falls back,
    /// with a note for [`Engine::take_notes`]).
    pub fn new(
        scene: &Scene,
        params: Vec<f64>,
        overrides: Overrides,
        backend: Backend,
    ) -> Result<Engine, EngineError> {
        Engine::new_reporting(scene, params, overrides, backend, TreeUse::Cells, &|_| {})
    }

    /// [`Engine::new`] with the trees `tree_use` asks for (the GPU needs
    /// [`TreeUse::Cells`]), saying how far their builds are.
    pub fn new_reporting(
        scene: &Scene,
        params: Vec<f64>,
        overrides: Overrides,
        backend: Backend,
        tree_use: TreeUse,
        progress: &(dyn Fn(BuildProgress) + Sync),
    ) -> Result<Engine, EngineError> {
        let renderer = Renderer::new_reporting(scene, params, overrides, tree_use, progress)?;
        let mut notes = Vec::new();
        let gpu = match backend {
            Backend::Cpu => None,
            Backend::Gpu | Backend::Auto => match start_gpu(scene) {
                Ok(gpu) => Some(gpu),
                Err(error) => {
                    notes.push(fall_back(error, backend)?);
                    None
                }
            },
        };
        Ok(Engine {
            backend,
            looks: scene.looks.clone(),
            renderer,
            gpu,
            builds: Builds::default(),
            notes,
            render_time: Duration::ZERO,
            cpu_stats: None,
            retina: None,
        })
    }

    /// Renders on `gpu` from now on, falling back to the CPU as `auto`
    /// does: how the browser, which opens its GPU asynchronously, starts it.
    pub fn use_gpu(&mut self, gpu: GpuRenderer) {
        self.backend = Backend::Auto;
        self.gpu = Some(gpu);
    }

    /// Takes the GPU pipeline away (its device serves the next scene);
    /// the engine renders on the CPU from then on.
    pub fn take_gpu(&mut self) -> Option<GpuRenderer> {
        self.gpu.take()
    }

    /// Renders the installed trees from `camera` at `width` x `height`,
    /// rebuilding nothing. With `auto`, a GPU failure leaves the GPU for
    /// good: a note, then this and every later render on the CPU.
    pub fn render(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Picture, EngineError> {
        pollster::block_on(self.render_async(camera, width, height, progress))
    }

    /// [`Engine::render`], resolving when the picture is done: the form
    /// for the browser, where the GPU's waits are the browser's.
    pub async fn render_async(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Picture, EngineError> {
        let settings = self.renderer.prepared().settings;
        let mut picture = match settings.view {
            ViewMode::Slice => {
                self.cast(View::new(camera, width, height), progress)
                    .await?
            }
            ViewMode::Volume => {
                let start = Instant::now();
                let prepared = self.renderer.prepared();
                let showing = Showing {
                    volume: prepared.look.volume,
                    background: prepared.look.background,
                    depth_cue: prepared.settings.depth_cue,
                };
                let retina = self.retina_async(camera, progress).await?;
                let picture = volume::composite(retina, &showing, width, height);
                self.render_time = start.elapsed();
                picture
            }
        };
        expose(&mut picture, settings.exposure);
        Ok(picture)
    }

    /// Casts `view`'s rays as a slice view, whatever the settings' view:
    /// with [`View::cropped`], the part of [`Engine::render`]'s picture in
    /// its region, byte for byte (the same rays, cast only there).
    pub fn render_view(
        &mut self,
        view: View,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Picture, EngineError> {
        pollster::block_on(self.cast(view, progress))
    }

    /// The retina that `camera` sees at the settings' side, cast unless
    /// the last one cast is still right: an orbit, an opacity or a new
    /// picture size only composites it again.
    pub fn retina(
        &mut self,
        camera: &Camera,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<&Retina, EngineError> {
        pollster::block_on(self.retina_async(camera, progress))
    }

    async fn retina_async(
        &mut self,
        camera: &Camera,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<&Retina, EngineError> {
        let side = self.renderer.prepared().settings.retina;
        // The rays first: under a view scope, they may install other trees.
        self.renderer.set_rays(View::retina(camera, side));
        let key = RetinaKey::new(self.renderer.prepared().view, &self.renderer);
        if self.retina.as_ref().map(|(cast, _)| cast) != Some(&key) {
            // The old retina goes first: two at once could double the memory.
            self.retina = None;
            let voxels = self.cast(key.view, progress).await?;
            self.retina = Some((key, Retina::new(side, voxels)));
        }
        Ok(&self.retina.as_ref().expect("cast above").1)
    }

    /// Casts `view`'s rays, a picture or a retina, with the backend rules.
    async fn cast(
        &mut self,
        view: View,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Picture, EngineError> {
        self.renderer.set_rays(view);
        match self.render_on_gpu(progress).await {
            Some(Ok(picture)) => Ok(picture),
            Some(Err(error)) => {
                self.notes.push(fall_back(error, self.backend)?);
                self.gpu = None;
                self.render_on_cpu(progress)
            }
            None => self.render_on_cpu(progress),
        }
    }

    /// Makes `stop`, once set from another thread, stop a CPU render
    /// before its next row with [`EngineError::Stopped`]; `None` renders
    /// to the end.
    pub fn set_stop(&mut self, stop: Option<Arc<AtomicBool>>) {
        self.renderer.set_stop(stop);
    }

    async fn render_on_gpu(
        &mut self,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Option<Result<Picture, GpuError>> {
        let gpu = self.gpu.as_mut()?;
        let start = Instant::now();
        let total = gpu.tile_count(&self.renderer);
        let done = Cell::new(0);
        let picture = gpu
            .render_async(&self.renderer, &|| {
                done.set(done.get() + 1);
                progress(Progress {
                    done: done.get(),
                    total,
                    unit: Unit::Tiles,
                });
            })
            .await;
        self.render_time = start.elapsed();
        self.cpu_stats = None;
        Some(picture)
    }

    fn render_on_cpu(
        &mut self,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Picture, EngineError> {
        let start = Instant::now();
        let total = u64::from(self.renderer.size().1);
        let done = AtomicU64::new(0);
        let (picture, stats) = self.renderer.render_cpu(&|| {
            progress(Progress {
                done: done.fetch_add(1, Ordering::Relaxed) + 1,
                total,
                unit: Unit::Rows,
            });
        });
        self.render_time = start.elapsed();
        if self.renderer.stopped() {
            return Err(EngineError::Stopped);
        }
        self.cpu_stats = Some(stats);
        Ok(picture)
    }

    /// The notes and warnings since the last call, oldest first: GPU
    /// fallbacks and failed background builds.
    pub fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    /// The backend that renders now.
    pub fn active(&self) -> Active {
        match &self.gpu {
            Some(gpu) => Active::Gpu {
                adapter: gpu.adapter(),
            },
            None => Active::Cpu {
                threads: rayon::current_num_threads(),
            },
        }
    }

    /// The CPU side: the installed trees, their params, the settings and
    /// the last render's view.
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// The GPU pipeline, while the GPU renders.
    pub fn gpu(&self) -> Option<&GpuRenderer> {
        self.gpu.as_ref()
    }

    /// How long the backend that drew the last picture took (without a
    /// failed GPU attempt before it).
    pub fn render_time(&self) -> Duration {
        self.render_time
    }

    /// How long the installed trees took to build, all surfaces together
    /// (about nothing for plain trees).
    pub fn tree_time(&self) -> Duration {
        self.renderer
            .surfaces()
            .iter()
            .map(|s| s.tree.stats.time)
            .sum()
    }

    /// The counts of the last render, when it ran on the CPU.
    pub fn cpu_stats(&self) -> Option<&RenderStats> {
        self.cpu_stats.as_ref()
    }

    /// Replaces the overrides of the scene's settings (the samples, the
    /// tree depth, the view, the retina, the orbit, the opacity, the depth
    /// cue, the size): nothing is cast again that the change leaves right,
    /// and trees of a new depth are built in the background while the
    /// installed ones, right for the params, draw the same picture (depth
    /// 0 installs the plain trees at once). Overrides outside the settings
    /// table's limits change nothing.
    pub fn set_overrides(&mut self, overrides: Overrides) -> Result<(), SettingError> {
        overrides.check()?;
        let depth = |engine: &Engine| engine.renderer.prepared().settings.tree_depth;
        let old_depth = depth(self);
        self.renderer.set_overrides(overrides);
        if depth(self) == old_depth && self.builds.pending.is_none() {
            return Ok(());
        }
        if depth(self) == 0 {
            self.renderer.install_plain_trees(None);
        }
        self.build_in_background();
        Ok(())
    }

    /// [`Engine::set_overrides`], building trees of a new depth on this
    /// thread, not in the background (the browser's worker has no build
    /// thread). On an error the overrides, trees and params stay as they
    /// were.
    pub fn set_overrides_blocking(&mut self, overrides: Overrides) -> Result<(), EngineError> {
        overrides.check()?;
        let old = *self.renderer.overrides();
        if overrides == old {
            return Ok(());
        }
        self.builds.cancel();
        self.renderer.set_overrides(overrides);
        // The same params: only the trees not of the new depth are built.
        let params = self.renderer.params().to_vec();
        self.renderer.set_params(params).map_err(|error| {
            self.renderer.set_overrides(old);
            EngineError::Tree(error)
        })
    }

    /// The overrides in force.
    pub fn overrides(&self) -> &Overrides {
        self.renderer.overrides()
    }

    /// The camera, lights, materials and rotations of the params set last.
    pub fn look(&self) -> &Look {
        &self.renderer.prepared().look
    }

    /// Takes new param values: their look at once, and, for the surfaces
    /// whose fields read a param that changed, plain trees at once, so that
    /// the next render is already right, and full-depth trees built in the
    /// background ([`Engine::poll_trees`]), cancelling any older build.
    /// Params that only the look reads rebuild nothing. Params that break
    /// the look's rules change nothing.
    pub fn set_params(&mut self, params: Vec<f64>) -> Result<(), LookError> {
        let look = self.looks.at(&params)?;
        self.renderer.set_look(look);
        let changed = self.renderer.take_params(params);
        if changed.contains(&true) {
            self.renderer.install_plain_trees(Some(&changed));
            self.build_in_background();
        }
        Ok(())
    }

    /// Takes new param values and builds, on this thread, the trees of the
    /// surfaces whose fields read a param that changed, cancelling any
    /// background build. On an error the installed look, trees and params
    /// stay as they were.
    pub fn set_params_blocking(&mut self, params: Vec<f64>) -> Result<(), EngineError> {
        let look = self.looks.at(&params)?;
        self.builds.cancel();
        self.renderer.set_params(params)?;
        self.renderer.set_look(look);
        Ok(())
    }

    /// Installs the background build's trees if they are done; true when
    /// they were (the picture may change). A build that failed leaves the
    /// plain trees and says why in a note.
    pub fn poll_trees(&mut self) -> bool {
        let Some(built) = self.builds.finished(false) else {
            return false;
        };
        match self.install(built) {
            Ok(()) => true,
            Err(error) => {
                self.notes.push(format!(
                    "warning: {error}\nnote: drawing with plain sampling instead"
                ));
                false
            }
        }
    }

    /// Whether a background build is under way.
    pub fn trees_pending(&self) -> bool {
        self.builds.pending.is_some()
    }

    /// Waits for the background build, if any, and installs its trees;
    /// a build that failed leaves the plain trees and returns its error.
    pub fn finish_trees(&mut self) -> Result<(), TreeError> {
        match self.builds.finished(true) {
            Some(built) => self.install(built),
            None => Ok(()),
        }
    }

    /// Installs a build's trees. A build is for the newest generation,
    /// and every change of a param a field reads starts a new one, so its
    /// trees are right for the installed params.
    fn install(&mut self, built: Built) -> Result<(), TreeError> {
        self.renderer.install_trees(built.trees?);
        Ok(())
    }

    /// Cancels any background build, then starts one for the installed
    /// params of every tree not of the settings' depth, if there is one.
    fn build_in_background(&mut self) {
        let depth = self.renderer.built_depth();
        let wanted: Vec<bool> = self
            .renderer
            .surfaces()
            .iter()
            .map(|s| s.tree.depth != depth)
            .collect();
        if wanted.contains(&true) {
            let job = Job {
                generation: 0,
                params: self.renderer.params().to_vec(),
                depth,
                wanted,
                slices: self.renderer.slices(),
            };
            self.builds.start(self.renderer.fields(), job);
        } else {
            self.builds.cancel();
        }
    }
}

/// The GPU pipeline for `scene` on the adapter wgpu prefers.
#[cfg(not(target_arch = "wasm32"))]
fn start_gpu(scene: &Scene) -> Result<GpuRenderer, GpuError> {
    super::gpu::Gpu::new().and_then(|gpu| GpuRenderer::new(gpu, scene))
}

/// The browser opens its GPU only asynchronously: there the page starts
/// it (`Gpu::open_browser`, then [`Engine::use_gpu`]), and a blocking
/// start finds none.
#[cfg(target_arch = "wasm32")]
fn start_gpu(_scene: &Scene) -> Result<GpuRenderer, GpuError> {
    Err(GpuError::NoAdapter)
}
