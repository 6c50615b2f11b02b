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
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::gpu::{Gpu, GpuError, GpuRenderer};
use super::volume::{self, Retina, Showing};
use super::{BuildProgress, Fields, Overrides, Picture, RenderStats, Renderer, View};
use crate::check::MAX_RETINA;
use crate::ir::{Camera, Look, LookError, Looks, RenderSettings, Scene, ViewMode, VolumeLook};
use crate::tree16::{self, Slice, Tree16, TreeError};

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

/// Why the engine stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum EngineError {
    /// A 16-tree outgrew its budget.
    Tree(TreeError),
    /// The GPU failed where [`fall_back`] does not go on on the CPU.
    Gpu(GpuError),
    /// The params break a rule of the look (a degenerate camera, a colour
    /// out of range); nothing was changed.
    Look(LookError),
}

impl std::fmt::Display for EngineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EngineError::Tree(error) => error.fmt(f),
            EngineError::Gpu(error) => error.fmt(f),
            EngineError::Look(error) => error.fmt(f),
        }
    }
}

impl From<LookError> for EngineError {
    fn from(error: LookError) -> EngineError {
        EngineError::Look(error)
    }
}

impl std::error::Error for EngineError {}

impl From<TreeError> for EngineError {
    fn from(error: TreeError) -> EngineError {
        EngineError::Tree(error)
    }
}

impl From<GpuError> for EngineError {
    fn from(error: GpuError) -> EngineError {
        EngineError::Gpu(error)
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
/// settings but the picture's size, the view shown and the depth cue. So a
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
        Engine::new_reporting(scene, params, overrides, backend, &|_| {})
    }

    /// [`Engine::new`], saying how far the tree builds are.
    pub fn new_reporting(
        scene: &Scene,
        params: Vec<f64>,
        overrides: Overrides,
        backend: Backend,
        progress: &(dyn Fn(BuildProgress) + Sync),
    ) -> Result<Engine, EngineError> {
        let renderer = Renderer::new_reporting(scene, params, overrides, progress)?;
        let mut notes = Vec::new();
        let gpu = match backend {
            Backend::Cpu => None,
            Backend::Gpu | Backend::Auto => {
                match Gpu::new().and_then(|gpu| GpuRenderer::new(gpu, scene)) {
                    Ok(gpu) => Some(gpu),
                    Err(error) => {
                        notes.push(fall_back(error, backend)?);
                        None
                    }
                }
            }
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
        match self.renderer.prepared.settings.view {
            ViewMode::Slice => self.cast(View::new(camera, width, height), progress),
            ViewMode::Volume => {
                let start = Instant::now();
                let prepared = &self.renderer.prepared;
                let showing = Showing {
                    volume: prepared.look.volume,
                    background: prepared.look.background,
                    depth_cue: prepared.settings.depth_cue,
                };
                let retina = self.retina(camera, progress)?;
                let picture = volume::composite(retina, &showing, width, height);
                self.render_time = start.elapsed();
                Ok(picture)
            }
        }
    }

    /// Casts `view`'s rays as a slice view, whatever the settings' view:
    /// with [`View::cropped`], the part of [`Engine::render`]'s picture in
    /// its region, byte for byte (the same rays, cast only there).
    pub fn render_view(
        &mut self,
        view: View,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Picture, EngineError> {
        self.cast(view, progress)
    }

    /// The retina that `camera` sees at the settings' side, cast unless
    /// the last one cast is still right: an orbit, an opacity or a new
    /// picture size only composites it again.
    pub fn retina(
        &mut self,
        camera: &Camera,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<&Retina, EngineError> {
        let side = self.renderer.prepared.settings.retina;
        // The rays first: under a view scope, they may install other trees.
        self.renderer.set_rays(View::retina(camera, side));
        let key = RetinaKey::new(self.renderer.prepared.view, &self.renderer);
        if self.retina.as_ref().map(|(cast, _)| cast) != Some(&key) {
            // The old retina goes first: two at once could double the memory.
            self.retina = None;
            let voxels = self.cast(key.view, progress)?;
            self.retina = Some((key, Retina::new(side, voxels)));
        }
        Ok(&self.retina.as_ref().expect("cast above").1)
    }

    /// Casts `view`'s rays, a picture or a retina, with the backend rules.
    fn cast(
        &mut self,
        view: View,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Picture, EngineError> {
        self.renderer.set_rays(view);
        match self.render_on_gpu(progress) {
            Some(Ok(picture)) => Ok(picture),
            Some(Err(error)) => {
                self.notes.push(fall_back(error, self.backend)?);
                self.gpu = None;
                Ok(self.render_on_cpu(progress))
            }
            None => Ok(self.render_on_cpu(progress)),
        }
    }

    fn render_on_gpu(
        &mut self,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Option<Result<Picture, GpuError>> {
        let gpu = self.gpu.as_mut()?;
        let start = Instant::now();
        let total = gpu.tile_count(&self.renderer);
        let done = Cell::new(0);
        let picture = gpu.render(&self.renderer, &|| {
            done.set(done.get() + 1);
            progress(Progress {
                done: done.get(),
                total,
                unit: Unit::Tiles,
            });
        });
        self.render_time = start.elapsed();
        self.cpu_stats = None;
        Some(picture)
    }

    fn render_on_cpu(&mut self, progress: &(dyn Fn(Progress) + Sync)) -> Picture {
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
        self.cpu_stats = Some(stats);
        picture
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

    /// Sets the samples per ray; nothing is rebuilt. Panics on 0, which
    /// would cut a ray's span into no intervals (the checker and imp4c's
    /// flags keep samples within the language's limits).
    pub fn set_samples(&mut self, samples: u32) {
        assert!(samples >= 1, "a ray needs at least one sample interval");
        self.renderer.prepared.settings.samples = samples;
    }

    /// Sets the tree depth and builds the trees to it in the background;
    /// the installed trees, right for the params, stay until then (depth 0
    /// installs the plain trees at once). Panics above the tree's
    /// [`tree16::MAX_DEPTH`].
    pub fn set_tree_depth(&mut self, depth: u32) {
        assert!(
            depth <= tree16::MAX_DEPTH,
            "tree depth {depth} > {}",
            tree16::MAX_DEPTH
        );
        let settings = &mut self.renderer.prepared.settings;
        if settings.tree_depth == depth && self.builds.pending.is_none() {
            return;
        }
        settings.tree_depth = depth;
        if depth == 0 {
            self.install_plain_trees(None);
        }
        self.build_in_background();
    }

    /// Shows the slice view or the volume view from the next render on.
    pub fn set_view_mode(&mut self, view: ViewMode) {
        self.renderer.prepared.settings.view = view;
    }

    /// Sets the volume view's retina side. Panics outside 1 ..=
    /// [`MAX_RETINA`], which the checker and the flags keep to.
    pub fn set_retina(&mut self, side: u32) {
        assert!(
            (1..=MAX_RETINA).contains(&side),
            "retina side {side} outside 1..={MAX_RETINA}"
        );
        self.renderer.prepared.settings.retina = side;
    }

    /// Replaces the volume view's orbit (yaw, pitch, in radians), for this
    /// and every later look; nothing is cast again.
    pub fn set_orbit(&mut self, yaw: f64, pitch: f64) {
        self.renderer.set_orbit(yaw, pitch);
    }

    /// Replaces each hit voxel's opacity in the volume view, for this and
    /// every later look; nothing is cast again.
    pub fn set_opacity(&mut self, opacity: f64) {
        self.renderer.set_opacity(opacity);
    }

    /// Turns the volume view's depth cue on or off; nothing is cast again.
    pub fn set_depth_cue(&mut self, depth_cue: bool) {
        self.renderer.prepared.settings.depth_cue = depth_cue;
    }

    /// The camera, lights, materials and rotations of the params set last.
    pub fn look(&self) -> &Look {
        &self.renderer.prepared.look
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
        let changed = self.renderer.fields.changed(&self.renderer.params, &params);
        self.renderer.params = params;
        if changed.contains(&true) {
            self.install_plain_trees(Some(&changed));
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

    /// Installs plain trees for the installed params: for the surfaces
    /// `wanted` says, or for all.
    fn install_plain_trees(&mut self, wanted: Option<&[bool]>) {
        let plain = self
            .renderer
            .fields
            .build_trees(
                &self.renderer.params,
                0,
                wanted,
                &self.renderer.slices(),
                &|| false,
                &|_| {},
            )
            .expect("a tree of depth 0 is its root alone");
        self.renderer.install_trees(plain);
    }

    /// Cancels any background build, then starts one for the installed
    /// params of every tree not of the settings' depth, if there is one.
    fn build_in_background(&mut self) {
        let depth = self.renderer.prepared.settings.tree_depth;
        let wanted: Vec<bool> = self
            .renderer
            .surfaces()
            .iter()
            .map(|s| s.tree.depth != depth)
            .collect();
        if wanted.contains(&true) {
            let job = Job {
                generation: 0,
                params: self.renderer.params.clone(),
                depth,
                wanted,
                slices: self.renderer.slices(),
            };
            self.builds.start(&self.renderer.fields, job);
        } else {
            self.builds.cancel();
        }
    }
}

/// A tree build asked of the build thread.
struct Job {
    generation: u64,
    params: Vec<f64>,
    depth: u32,
    /// By surface, whether to build its tree.
    wanted: Vec<bool>,
    /// By surface, the hyperplane to build it for ([`super::TreeScope`]).
    slices: Vec<Option<Slice>>,
}

/// A build's trees (`Some` for those it was asked for).
struct Built {
    generation: u64,
    trees: Result<Vec<Option<Tree16>>, TreeError>,
}

/// The background builds: a generation counter and, from the first
/// background build on, the one thread that builds.
#[derive(Default)]
struct Builds {
    /// The newest request's number; a build of an older one is stale.
    latest: Arc<AtomicU64>,
    /// The request whose trees are wanted and not yet installed.
    pending: Option<u64>,
    thread: Option<BuildThread>,
}

struct BuildThread {
    jobs: mpsc::Sender<Job>,
    built: mpsc::Receiver<Built>,
    handle: JoinHandle<()>,
}

impl Builds {
    /// Makes every build under way stale, and wants none.
    fn cancel(&mut self) {
        self.latest.fetch_add(1, Ordering::Relaxed);
        self.pending = None;
    }

    /// Wants the `wanted` trees of `params` at `depth`, cancelling any older build.
    /// Starts `job`, numbered here.
    fn start(&mut self, fields: &Fields, job: Job) {
        let generation = self.latest.fetch_add(1, Ordering::Relaxed) + 1;
        self.pending = Some(generation);
        let thread = self
            .thread
            .get_or_insert_with(|| BuildThread::spawn(fields.clone(), Arc::clone(&self.latest)));
        let job = Job { generation, ..job };
        if thread.jobs.send(job).is_err() {
            // The thread is gone only if a build panicked: say so here.
            self.rethrow();
        }
    }

    /// The wanted build's trees once it is done (waiting for them when
    /// `wait`), throwing away what stale builds sent. A panic on the build
    /// thread resumes here.
    fn finished(&mut self, wait: bool) -> Option<Built> {
        let generation = self.pending?;
        let thread = self.thread.as_ref().expect("a pending build has a thread");
        loop {
            let built = if wait {
                thread
                    .built
                    .recv()
                    .map_err(|_| mpsc::TryRecvError::Disconnected)
            } else {
                thread.built.try_recv()
            };
            match built {
                Ok(built) if built.generation == generation => {
                    self.pending = None;
                    return Some(built);
                }
                Ok(_) => {}
                Err(mpsc::TryRecvError::Empty) => return None,
                Err(mpsc::TryRecvError::Disconnected) => self.rethrow(),
            }
        }
    }

    /// Resumes the build thread's panic on this thread.
    fn rethrow(&mut self) -> ! {
        let thread = self.thread.take().expect("a build thread");
        match thread.handle.join() {
            Err(panic) => std::panic::resume_unwind(panic),
            Ok(()) => panic!("the tree build thread ended while the engine lives"),
        }
    }
}

impl BuildThread {
    /// The thread builds the newest job it has (older ones are stale) with
    /// the tree's own rayon parallelism, and sends the trees unless they
    /// went stale meanwhile. It ends when the engine drops `jobs`.
    fn spawn(fields: Fields, latest: Arc<AtomicU64>) -> BuildThread {
        let (jobs, inbox) = mpsc::channel::<Job>();
        let (outbox, built) = mpsc::channel();
        let handle = std::thread::Builder::new()
            .name("imp4 trees".to_string())
            .spawn(move || {
                while let Ok(mut job) = inbox.recv() {
                    while let Ok(newer) = inbox.try_recv() {
                        job = newer;
                    }
                    let generation = job.generation;
                    let stale = || latest.load(Ordering::Relaxed) != generation;
                    if stale() {
                        continue;
                    }
                    let trees = fields.build_trees(
                        &job.params,
                        job.depth,
                        Some(&job.wanted),
                        &job.slices,
                        &stale,
                        &|_| {},
                    );
                    let built = Built { generation, trees };
                    if !stale() && outbox.send(built).is_err() {
                        return;
                    }
                }
            })
            .expect("the OS starts a thread");
        BuildThread {
            jobs,
            built,
            handle,
        }
    }
}

impl Drop for Builds {
    /// Cancels the build under way and waits for the thread to end, so
    /// that no build outlives its engine.
    fn drop(&mut self) {
        if let Some(thread) = self.thread.take() {
            self.latest.fetch_add(1, Ordering::Relaxed);
            drop(thread.jobs);
            // A panic there was reported by the hook; the engine is gone.
            let _ = thread.handle.join();
        }
    }
}
