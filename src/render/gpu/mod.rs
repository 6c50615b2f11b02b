//! The GPU backend: the scene's WGSL ray-cast shader
//! ([`crate::codegen::wgsl`]) run by wgpu, headless, in a compute pass.
//!
//! In: a [`Renderer`] (the CPU side: 16-trees for the current params, the
//! view and the settings). Out: the same [`Picture`] the CPU backend makes,
//! within f32 precision.
//!
//! Lifetime: a [`GpuRenderer`] owns the device, the pipeline and every
//! buffer, and keeps them between frames. Each [`GpuRenderer::render`]
//! writes the frame (camera, settings, colours), the lights and the
//! surfaces (rotations, materials, where their trees start): the look,
//! which params may drive, is uniforms. The tree cells and the params are
//! uploaded only when the renderer's trees were rebuilt (a param a field
//! reads changed); the shader and the pipeline are made once, in
//! [`GpuRenderer::new`].
//!
//! Each dispatch runs the tile pass first (screen_tiles.rs,
//! screen_tiles.wgsl: interval culling over 16 x 16-pixel tiles x 64
//! t-segments), then the ray cast over its live segments; the walk down
//! the uploaded 16-trees is kept behind [`GpuRenderer::set_screen_tiles`]
//! for the bench and the tests, and draws the same surfaces.
//!
//! Invariants:
//! - The shader is validated by naga before it reaches the device; a
//!   failure is [`GpuError::InvalidShader`], a bug in imp4. Errors the
//!   device reports are caught in error scopes or by the uncaptured-error
//!   handler and returned, never raised as panics inside wgpu.
//! - Host-side buffer layouts are read from the validated naga module
//!   (`StructBytes`), so the Rust side cannot drift from the WGSL structs.
//! - An image is cast in tiles of at most [`TILE_SIDE`]² pixels, fewer
//!   for scenes whose rays cost more ([`RayWork`], [`tile_side`]: at most
//!   [`TILE_WORK_BUDGET`] a tile, down to a single pixel), one submission
//!   each, so that no dispatch runs long enough for a GPU watchdog to kill
//!   it.
//! - Every wait for the device has a limit, [`tile_timeout`] (60 s, or
//!   `IMP4_GPU_TIMEOUT_MS`): a tile that takes longer is
//!   [`GpuError::Timeout`], never a hang. In the browser (wasm32, wgpu's
//!   WebGPU backend) the waits are the browser's promises (web.rs), and
//!   the page bounds a whole call by stopping its worker.
//! - One code path for both: the device, the pipelines and the renders
//!   are `async` ([`Gpu::open`], [`GpuRenderer::new_async`],
//!   [`GpuRenderer::render_async`]); natively [`Gpu::new`],
//!   [`GpuRenderer::new`] and [`GpuRenderer::render`] block on them, and
//!   only the wait for a buffer map differs (`map_read`).
//! - Memory stays flat over a render: one output and one readback buffer
//!   of a tile each, reused by every tile, and each tile is read from the
//!   mapped buffer straight into the [`Picture`]; no buffer, bind group or
//!   pipeline is made per tile, and every input is a storage buffer
//!   (raycast.wgsl says why not uniform).

mod layout;
#[cfg(not(target_arch = "wasm32"))]
mod sample;
mod screen_tiles;
mod tiles;
#[cfg(target_arch = "wasm32")]
mod web;

#[cfg(not(target_arch = "wasm32"))]
pub use sample::Sample;
pub use screen_tiles::GpuTileStats;

pub use tiles::{
    tile_side, tile_timeout, RayWork, CELL_TEST_WORK, DEFAULT_TILE_TIMEOUT, LIGHT_WORK, TILE_SIDE,
    TILE_WORK_BUDGET,
};

use std::sync::{Arc, Mutex};
use std::time::Duration;

use glam::{DVec3, DVec4, Vec3};
use web_time::Instant;

use super::renderer::Renderer;
use super::rules::{wgsl_options, Picture};
use crate::codegen::wgsl::{
    emit_sampled_wgsl, emit_wgsl, light_slots, param_slots, shader_nodes, validate,
    CERTIFIED_OVERRIDE, ENTRY_POINT, MAX_SHADER_NODES, TILE_PASS_ENTRY_POINT, WORKGROUP_SIDE,
};
use crate::ir::{Light, Roots, Scene};
use crate::tree16::Tree16;

use layout::StructBytes;
use screen_tiles::record_bytes;

/// Bytes per pixel of the output: a `vec4<f32>` of colour and depth.
const PIXEL_BYTES: u64 = 16;
/// Bytes per tree cell on the GPU: three `u32`s ([`append_cells`]).
const CELL_BYTES: u64 = 12;

pub use super::error::GpuError;

/// A device and its queue on the best adapter there is.
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
    /// Errors the device raised outside an error scope, in order.
    uncaptured: Arc<Mutex<Vec<String>>>,
    loss: DeviceLoss,
}

/// Why the device was lost (the browser may take it away), once it was.
#[derive(Clone, Default)]
pub struct DeviceLoss(Arc<Mutex<Option<String>>>);

impl DeviceLoss {
    /// The reason and the message, once the device is lost.
    pub fn reason(&self) -> Option<String> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
}

impl Gpu {
    /// Opens the adapter wgpu prefers (a discrete GPU over an integrated one
    /// over a software one; `WGPU_BACKEND` and `WGPU_ADAPTER_NAME` steer it).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new() -> Result<Gpu, GpuError> {
        pollster::block_on(Gpu::open())
    }

    /// [`Gpu::new`], resolving once the adapter and its device are up: in
    /// the browser (wasm32), on `navigator.gpu` through wgpu's WebGPU
    /// backend, where there is no blocking form. Requests the adapter's
    /// largest limits: big trees need its largest storage buffers.
    pub async fn open() -> Result<Gpu, GpuError> {
        #[cfg(not(target_arch = "wasm32"))]
        let instance = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        #[cfg(target_arch = "wasm32")]
        let instance = wgpu::InstanceDescriptor {
            backends: wgpu::Backends::BROWSER_WEBGPU,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        };
        let instance = wgpu::Instance::new(instance);
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                ..Default::default()
            })
            .await
            .map_err(|_| GpuError::NoAdapter)?;
        let info = adapter.get_info();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("imp4"),
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Device(e.to_string()))?;
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&uncaptured);
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            sink.lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(error.to_string());
        }));
        let loss = DeviceLoss::default();
        let lost = Arc::clone(&loss.0);
        device.set_device_lost_callback(move |reason, message| {
            *lost.lock().unwrap_or_else(|e| e.into_inner()) =
                Some(format!("{reason:?}: {message}"));
        });
        Ok(Gpu {
            device,
            queue,
            info,
            uncaptured,
            loss,
        })
    }

    /// Says when the device is lost.
    pub fn loss(&self) -> DeviceLoss {
        self.loss.clone()
    }

    /// The adapter's own name (what `navigator.gpu`'s adapter reports).
    pub fn adapter_name(&self) -> &str {
        &self.info.name
    }

    /// Destroys the device, as a browser does when it takes one away: how
    /// the page's tests lose it.
    pub fn destroy(&self) {
        self.device.destroy();
    }

    /// The adapter's name, backend and kind, as `-v` reports it.
    pub fn adapter(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }

    /// The first error the device raised outside a scope since the last call.
    fn take_uncaptured(&self) -> Result<(), GpuError> {
        let mut errors = self.uncaptured.lock().unwrap_or_else(|e| e.into_inner());
        let first = errors.drain(..).next();
        match first {
            Some(message) => Err(GpuError::Runtime(message)),
            None => Ok(()),
        }
    }

    /// Waits at most `limit` for `submission`, then hands each
    /// `vec4<f32>` of the first `bytes` of a mappable buffer to `each`, in
    /// order, straight from the mapped range.
    async fn read_vec4s(
        &self,
        buffer: &wgpu::Buffer,
        bytes: u64,
        submission: wgpu::SubmissionIndex,
        limit: Duration,
        mut each: impl FnMut([f32; 4]),
    ) -> Result<(), GpuError> {
        let slice = buffer.slice(..bytes);
        self.map_read(&slice, submission, limit).await?;
        {
            let data = slice.get_mapped_range().map_err(|e| runtime(&e))?;
            for v in data.chunks_exact(16) {
                each(std::array::from_fn(|k| {
                    f32::from_le_bytes(v[4 * k..4 * k + 4].try_into().expect("4 bytes"))
                }));
            }
        }
        buffer.unmap();
        Ok(())
    }

    /// Maps `slice` for reading once `submission` is done, waiting at most
    /// `limit` for the device (on the web, the browser maps it: web.rs).
    #[cfg(not(target_arch = "wasm32"))]
    async fn map_read(
        &self,
        slice: &wgpu::BufferSlice<'_>,
        submission: wgpu::SubmissionIndex,
        limit: Duration,
    ) -> Result<(), GpuError> {
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |result| {
            // The receiver waits below; a failed send means it gave up.
            let _ = sender.send(result);
        });
        let wait = wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: Some(limit),
        };
        match self.device.poll(wait) {
            Ok(_) => {}
            Err(wgpu::PollError::Timeout) => return Err(GpuError::Timeout { limit }),
            Err(error) => return Err(runtime(&error)),
        }
        self.take_uncaptured()?;
        // The wait above ran the callback, so the result is there now.
        receiver
            .recv_timeout(limit)
            .map_err(|e| runtime(&e))?
            .map_err(|e| runtime(&e))
    }

    /// Runs `build` in a validation and out-of-memory error scope.
    async fn scoped<T>(&self, build: impl FnOnce(&wgpu::Device) -> T) -> Result<T, GpuError> {
        let memory = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = build(&self.device);
        // Popped innermost first; each pop takes effect when called.
        let (validation, memory) = (validation.pop(), memory.pop());
        let errors = [validation.await, memory.await];
        match errors.into_iter().flatten().next() {
            Some(error) => Err(GpuError::Runtime(error.to_string())),
            None => Ok(value),
        }
    }
}

/// A device's error as a [`GpuError::Runtime`].
fn runtime(error: &dyn std::fmt::Display) -> GpuError {
    GpuError::Runtime(error.to_string())
}

/// Times `-v` reports for the GPU backend.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GpuTimes {
    /// Generating and validating the shader, and creating the pipeline.
    pub pipeline: Duration,
    /// Uploading the trees, casting and reading back, for the last frame.
    pub render: Duration,
    /// The tile pass's decisions in the last frame (zero without tiles).
    pub tiles: GpuTileStats,
}

/// The scene's pipeline and buffers on one device, kept between frames.
pub struct GpuRenderer {
    gpu: Gpu,
    module: naga::Module,
    /// The whole shader (certified pipelines and the tests' samplers) and
    /// the sampled pipelines' one, without interval code.
    shader: wgpu::ShaderModule,
    sampled_shader: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    /// By root mode (sampled, certified), made when first drawn with.
    pipelines: [Option<wgpu::ComputePipeline>; 2],
    /// The tile pass (screen_tiles.wgsl), made with the first pipeline.
    tile_pass: Option<wgpu::ComputePipeline>,
    /// Whether frames run the tile pass and cast rays over its live
    /// segments (the default), or walk the 16-trees as before.
    screen_tiles: bool,
    /// The tile pass's records of one dispatch.
    live: wgpu::Buffer,
    frame: wgpu::Buffer,
    tile: wgpu::Buffer,
    params: wgpu::Buffer,
    surfaces: wgpu::Buffer,
    lights: wgpu::Buffer,
    /// Made on the first frame, remade when the trees outgrow it.
    cells: Option<wgpu::Buffer>,
    output: wgpu::Buffer,
    readback: wgpu::Buffer,
    bind_group: Option<wgpu::BindGroup>,
    /// The renderer's tree generation that `cells` holds.
    uploaded: Option<u64>,
    /// Where each surface's tree starts in `cells`, and its depth.
    roots: Vec<(u32, u32)>,
    /// The scene's field sizes, for the tile size.
    work: RayWork,
    times: GpuTimes,
}

impl GpuRenderer {
    /// Generates, validates and compiles the scene's shader on `gpu`.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(gpu: Gpu, scene: &Scene) -> Result<GpuRenderer, GpuError> {
        pollster::block_on(GpuRenderer::new_async(gpu, scene))
    }

    /// [`GpuRenderer::new`], resolving once the device has compiled the
    /// pipeline (on the web, the browser compiles it meanwhile).
    pub async fn new_async(gpu: Gpu, scene: &Scene) -> Result<GpuRenderer, GpuError> {
        let start = Instant::now();
        let nodes = shader_nodes(scene);
        if nodes > MAX_SHADER_NODES {
            return Err(GpuError::FieldTooLarge { nodes });
        }
        let options = wgsl_options();
        let source = emit_wgsl(scene, None, &options);
        let sampled_source = emit_sampled_wgsl(scene, &options);
        let (module, _) = validate(&source).map_err(GpuError::InvalidShader)?;
        validate(&sampled_source).map_err(GpuError::InvalidShader)?;
        let (shader, sampled_shader, layout, pipeline_layout) = gpu
            .scoped(|device| {
                let shader_of = |source: &str| {
                    device.create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some("imp4 ray cast"),
                        source: wgpu::ShaderSource::Wgsl(source.into()),
                    })
                };
                let (shader, sampled_shader) = (shader_of(&source), shader_of(&sampled_source));
                let layout = bind_group_layout(device, &RAY_CAST_BINDINGS);
                let pipeline_layout =
                    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("imp4 ray cast"),
                        bind_group_layouts: &[Some(&layout)],
                        immediate_size: 0,
                    });
                (shader, sampled_shader, layout, pipeline_layout)
            })
            .await?;
        let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        // Inputs are storage buffers, never uniform ones (raycast.wgsl says why).
        let input = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let struct_size = |name: &str| u64::from(StructBytes::new(&module, name).size());
        let output_size = u64::from(TILE_SIDE * TILE_SIDE) * PIXEL_BYTES;
        let surfaces_size = struct_size("Surface") * scene.surfaces.len() as u64;
        let live_size = record_bytes((TILE_SIDE, TILE_SIDE), scene.surfaces.len());
        // The largest buffer a surface adds to, per surface.
        let per_surface = struct_size("Surface").max(record_bytes((TILE_SIDE, TILE_SIDE), 1));
        let limits = gpu.device.limits();
        // The tile pass runs a workgroup per surface in z.
        let most = (limits.max_storage_buffer_binding_size / per_surface)
            .min(u64::from(limits.max_compute_workgroups_per_dimension));
        if scene.surfaces.len() as u64 > most {
            return Err(GpuError::TooManySurfaces {
                surfaces: scene.surfaces.len(),
                limit: most as usize,
            });
        }
        let mut renderer = GpuRenderer {
            frame: buffer("frame", struct_size("Frame"), input),
            tile: buffer("tile", struct_size("Tile"), input),
            params: buffer("params", 16 * param_slots(scene.params.len()) as u64, input),
            surfaces: buffer("surfaces", surfaces_size, input),
            lights: buffer(
                "lights",
                struct_size("Light") * light_slots(scene.looks.lights.len()) as u64,
                input,
            ),
            cells: None,
            output: buffer(
                "pixels",
                output_size,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            ),
            live: buffer(
                "live segments",
                live_size,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "readback",
                output_size + live_size,
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            bind_group: None,
            uploaded: None,
            roots: Vec::new(),
            work: RayWork::new(scene),
            times: GpuTimes {
                pipeline: start.elapsed(),
                render: Duration::ZERO,
                tiles: GpuTileStats::default(),
            },
            module,
            shader,
            sampled_shader,
            layout,
            pipeline_layout,
            pipelines: [None, None],
            tile_pass: None,
            screen_tiles: true,
            gpu,
        };
        // The scene's own mode now; the other when a frame asks for it.
        renderer.make_pipeline(scene.render.roots).await?;
        renderer.gpu.take_uncaptured()?;
        Ok(renderer)
    }

    /// Gives the device back, for a renderer of another scene.
    pub fn into_gpu(self) -> Gpu {
        self.gpu
    }

    pub fn times(&self) -> &GpuTimes {
        &self.times
    }

    /// The adapter it renders on ([`Gpu::adapter`]).
    pub fn adapter(&self) -> String {
        self.gpu.adapter()
    }

    /// The device it renders on.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// Renders the renderer's current view, params and trees.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn render(
        &mut self,
        renderer: &Renderer,
        progress: &dyn Fn(),
    ) -> Result<Picture, GpuError> {
        pollster::block_on(self.render_async(renderer, progress))
    }

    /// [`GpuRenderer::render`], resolving once the last tile is read back.
    pub async fn render_async(
        &mut self,
        renderer: &Renderer,
        progress: &dyn Fn(),
    ) -> Result<Picture, GpuError> {
        let slot = self
            .make_pipeline(renderer.prepared().settings.roots)
            .await?;
        let start = Instant::now();
        if self.uploaded != Some(renderer.tree_generation()) {
            self.upload_trees(renderer).await?;
        }
        self.write_frame(renderer);
        self.write_look(renderer);
        self.times.tiles = GpuTileStats::default();
        // The picture is the view's region: tiles of it are cast at their
        // places in the image, so their rays are the whole picture's.
        let region = renderer.prepared().view.region();
        let (width, height) = (region.width, region.height);
        let mut picture = Picture::new(width, height, renderer.prepared().look.background);
        let side = self.tile_side(renderer);
        let limit = tile_timeout();
        for tile_y in (0..height).step_by(side as usize) {
            for tile_x in (0..width).step_by(side as usize) {
                let size = (side.min(width - tile_x), side.min(height - tile_y));
                let tile = Tile {
                    origin: (region.x + tile_x, region.y + tile_y),
                    place: (tile_x, tile_y),
                    size,
                };
                self.cast_tile(slot, &mut picture, tile, limit).await?;
                progress();
            }
        }
        self.times.render = start.elapsed();
        Ok(picture)
    }

    /// Makes the pipeline of root mode `roots` if it is not made yet (its
    /// time counts as pipeline time), and says where it is in `pipelines`.
    async fn make_pipeline(&mut self, roots: Roots) -> Result<usize, GpuError> {
        let slot = usize::from(roots == Roots::Certified);
        if self.pipelines[slot].is_some() {
            return Ok(slot);
        }
        let start = Instant::now();
        let constants = [(CERTIFIED_OVERRIDE, slot as f64)];
        let module = [&self.sampled_shader, &self.shader][slot];
        let pipeline = self
            .compute_pipeline("imp4 ray cast", module, ENTRY_POINT, &constants)
            .await?;
        self.pipelines[slot] = Some(pipeline);
        if self.tile_pass.is_none() {
            let tile_pass = self
                .compute_pipeline("imp4 tile pass", &self.shader, TILE_PASS_ENTRY_POINT, &[])
                .await?;
            self.tile_pass = Some(tile_pass);
        }
        self.times.pipeline += start.elapsed();
        Ok(slot)
    }

    /// A compute pipeline of `module`'s `entry` with the pipeline
    /// constants `constants`, on the ray cast's layout.
    async fn compute_pipeline(
        &self,
        label: &str,
        module: &wgpu::ShaderModule,
        entry: &str,
        constants: &[(&str, f64)],
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        self.gpu
            .scoped(|device| {
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: Some(&self.pipeline_layout),
                    module,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants,
                        ..Default::default()
                    },
                    cache: None,
                })
            })
            .await
    }

    /// Whether frames run the tile pass and search only its live
    /// t-segments (true, the default), or walk the 16-trees instead: the
    /// same pictures (tests/gpu_tiles.rs), measured against each other in
    /// benches/gpu.rs.
    pub fn set_screen_tiles(&mut self, on: bool) {
        self.screen_tiles = on;
    }

    /// The work estimate of one of `renderer`'s rays ([`RayWork`]).
    pub fn ray_work(&self, renderer: &Renderer) -> u64 {
        self.work.per_ray(renderer.prepared())
    }

    /// The side of the tiles `renderer`'s image is cast in.
    pub fn tile_side(&self, renderer: &Renderer) -> u32 {
        tile_side(self.ray_work(renderer))
    }

    /// The number of tiles `renderer`'s image is cast in.
    pub fn tile_count(&self, renderer: &Renderer) -> u64 {
        let (width, height) = renderer.size();
        let side = self.tile_side(renderer);
        u64::from(width.div_ceil(side)) * u64::from(height.div_ceil(side))
    }

    /// The bytes `renderer`'s trees take on the GPU.
    pub fn tree_bytes(renderer: &Renderer) -> u64 {
        let cells: usize = renderer.surfaces().iter().map(|s| s.tree.cells.len()).sum();
        CELL_BYTES * cells as u64
    }

    /// The most bytes one storage buffer binding of the device holds
    /// (WebGPU's `maxStorageBufferBindingSize`, as the adapter allows it).
    pub fn buffer_limit(&self) -> u64 {
        self.gpu.device.limits().max_storage_buffer_binding_size
    }

    /// [`GpuError::TreeTooLarge`] when `renderer`'s trees need more bytes
    /// than one storage buffer binding of the device holds.
    pub fn check_tree_size(&self, renderer: &Renderer) -> Result<(), GpuError> {
        let (bytes, limit) = (GpuRenderer::tree_bytes(renderer), self.buffer_limit());
        if bytes > limit {
            return Err(GpuError::TreeTooLarge { bytes, limit });
        }
        Ok(())
    }

    /// Uploads every surface's tree and the params the trees were built for.
    async fn upload_trees(&mut self, renderer: &Renderer) -> Result<(), GpuError> {
        self.check_tree_size(renderer)?;
        let mut cells: Vec<u32> = Vec::new();
        self.roots.clear();
        for surface in renderer.surfaces() {
            let root = (cells.len() / 3) as u32;
            append_cells(&surface.tree, root, &mut cells);
            self.roots.push((root, surface.tree.depth));
        }
        let bytes: Vec<u8> = cells.iter().flat_map(|c| c.to_le_bytes()).collect();
        let fits = self
            .cells
            .as_ref()
            .is_some_and(|buffer| buffer.size() >= bytes.len() as u64);
        if !fits {
            let buffer = self
                .gpu
                .scoped(|device| {
                    device.create_buffer(&wgpu::BufferDescriptor {
                        label: Some("cells"),
                        size: bytes.len() as u64,
                        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                        mapped_at_creation: false,
                    })
                })
                .await?;
            self.cells = Some(buffer);
            self.bind_group = None;
        }
        let cells_buffer = self.cells.as_ref().expect("made above");
        self.gpu.queue.write_buffer(cells_buffer, 0, &bytes);
        let params = param_bytes(self.params.size() as usize / 16, renderer.params());
        self.gpu.queue.write_buffer(&self.params, 0, &params);
        if self.bind_group.is_none() {
            let entries: Vec<wgpu::BindGroupEntry> = [
                &self.frame,
                &self.tile,
                &self.params,
                &self.surfaces,
                &self.lights,
                cells_buffer,
                &self.output,
                &self.live,
            ]
            .iter()
            .zip(RAY_CAST_BINDINGS)
            .map(|(buffer, (binding, _))| wgpu::BindGroupEntry {
                binding,
                resource: buffer.as_entire_binding(),
            })
            .collect();
            let bind_group = self
                .gpu
                .scoped(|device| {
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("imp4 ray cast"),
                        layout: &self.layout,
                        entries: &entries,
                    })
                })
                .await?;
            self.bind_group = Some(bind_group);
        }
        self.uploaded = Some(renderer.tree_generation());
        Ok(())
    }

    /// Writes the camera and the settings.
    fn write_frame(&self, renderer: &Renderer) {
        let prepared = renderer.prepared();
        let view = &prepared.view;
        let settings = &prepared.settings;
        let mut frame = StructBytes::new(&self.module, "Frame");
        frame.vec4("origin", view.from);
        frame.vec4("right", view.frame.right);
        frame.vec4("up", view.frame.up);
        frame.vec4("over", view.frame.over);
        frame.vec4("back", view.frame.back);
        frame.vec4("background", prepared.look.background.extend(0.0));
        frame.vec4("ambient", prepared.look.ambient.extend(0.0));
        let highlight = |color: Option<DVec3>| match color {
            Some(color) => color.extend(1.0),
            None => DVec4::ZERO,
        };
        frame.vec4("silhouette", highlight(settings.silhouette));
        frame.vec4("boundary", highlight(settings.boundary));
        frame.u32("size", view.width);
        frame.u32_at("size", 4, view.height);
        frame.u32("layers", view.layers);
        frame.f32("half_height", view.half_height() as f32);
        frame.u32("orthographic", u32::from(view.is_orthographic()));
        frame.u32("samples", settings.samples);
        frame.u32("bisection", settings.bisection);
        frame.u32("light_count", prepared.look.lights.len() as u32);
        frame.f32("infinity", f32::INFINITY);
        frame.f32("not_a_number", f32::NAN);
        frame.u32("screen_tiles", u32::from(self.screen_tiles));
        self.gpu.queue.write_buffer(&self.frame, 0, &frame.bytes);
    }

    /// Writes the lights and the surfaces: the look's rotations and
    /// materials, and where the uploaded trees start.
    fn write_look(&self, renderer: &Renderer) {
        let look = &renderer.prepared().look;
        let mut bytes = Vec::new();
        for light in &look.lights {
            let mut light_bytes = StructBytes::new(&self.module, "Light");
            let (vector, color, kind) = match *light {
                Light::Point { position, color } => (position, color, 1.0),
                Light::Directional { direction, color } => (direction, color, 0.0),
            };
            light_bytes.vec4("vector", vector);
            light_bytes.vec4("color", color.extend(kind));
            bytes.extend_from_slice(&light_bytes.bytes);
        }
        if !bytes.is_empty() {
            self.gpu.queue.write_buffer(&self.lights, 0, &bytes);
        }
        let layout = StructBytes::new(&self.module, "Surface");
        let mut surfaces = Vec::new();
        for (index, surface) in renderer.surfaces().iter().enumerate() {
            let mut bytes = layout.clone();
            let columns = look.rotations[index].to_cols_array_2d();
            bytes.mat4("rotate", columns.map(|c| c.map(|v| v as f32)));
            bytes.vec4("domain_lo", surface.domain.lo);
            bytes.vec4("domain_hi", surface.domain.hi);
            let material = &look.materials[index];
            bytes.vec4("ambient", material.ambient.extend(0.0));
            bytes.vec4("diffuse", material.diffuse.extend(0.0));
            bytes.vec4("specular", material.specular.extend(0.0));
            bytes.vec4(
                "phong",
                DVec4::new(material.ka, material.kd, material.ks, material.shininess),
            );
            let (root, depth) = self.roots[index];
            bytes.u32("root_cell", root);
            bytes.u32("tree_depth", depth);
            surfaces.extend_from_slice(&bytes.bytes);
        }
        self.gpu.queue.write_buffer(&self.surfaces, 0, &surfaces);
    }

    /// Casts one tile with the pipeline in `slot`, after the tile pass when
    /// frames use screen tiles, and reads its pixels back into `picture`
    /// (and the tile pass's records into the stats), waiting at most
    /// `limit` for the device.
    async fn cast_tile(
        &mut self,
        slot: usize,
        picture: &mut Picture,
        Tile {
            origin,
            place,
            size,
        }: Tile,
        limit: Duration,
    ) -> Result<(), GpuError> {
        let mut tile = StructBytes::new(&self.module, "Tile");
        tile.u32("origin", origin.0);
        tile.u32_at("origin", 4, origin.1);
        tile.u32("size", size.0);
        tile.u32_at("size", 4, size.1);
        self.gpu.queue.write_buffer(&self.tile, 0, &tile.bytes);

        let bind_group = self.bind_group.as_ref().expect("trees uploaded first");
        let pipeline = self.pipelines[slot]
            .as_ref()
            .expect("made before the frame");
        let bytes = u64::from(size.0 * size.1) * PIXEL_BYTES;
        let records = match self.screen_tiles {
            true => record_bytes(size, self.roots.len()),
            false => 0,
        };
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        if self.screen_tiles {
            let tile_pass = self.tile_pass.as_ref().expect("made with the pipeline");
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("imp4 tile pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(tile_pass);
            pass.set_bind_group(0, bind_group, &[]);
            let (across, down) = screen_tiles::screen_tiles(size);
            let surfaces = u32::try_from(self.roots.len())
                .expect("at most the workgroup limit, as `new` checks");
            pass.dispatch_workgroups(across, down, surfaces);
        }
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("imp4 ray cast"),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.dispatch_workgroups(
                size.0.div_ceil(WORKGROUP_SIDE),
                size.1.div_ceil(WORKGROUP_SIDE),
                1,
            );
        }
        encoder.copy_buffer_to_buffer(&self.output, 0, &self.readback, 0, bytes);
        if records > 0 {
            encoder.copy_buffer_to_buffer(&self.live, 0, &self.readback, bytes, records);
        }
        let submission = self.gpu.queue.submit([encoder.finish()]);

        // The tile's pixels come row-major, then the records; `k` counts them.
        let mut k = 0u32;
        let pixels = size.0 * size.1;
        let stats = &mut self.times.tiles;
        self.gpu
            .read_vec4s(
                &self.readback,
                bytes + records,
                submission,
                limit,
                |pixel| {
                    if k >= pixels {
                        stats.count(pixel.map(f32::to_bits));
                        k += 1;
                        return;
                    }
                    let index = picture.index(place.0 + k % size.0, place.1 + k / size.0);
                    picture.color[index] = Vec3::new(pixel[0], pixel[1], pixel[2]);
                    picture.depth[index] = if pixel[3] < 0.0 {
                        f32::INFINITY
                    } else {
                        pixel[3]
                    };
                    k += 1;
                },
            )
            .await
    }
}

/// One dispatch's pixels: `size` pixels from pixel `origin` of the image,
/// read back to `place` in the picture (the image's region).
#[derive(Copy, Clone, Debug)]
struct Tile {
    origin: (u32, u32),
    place: (u32, u32),
    size: (u32, u32),
}

/// The bindings of raycast.wgsl, in its order: the frame, tile, params,
/// surfaces, lights and cells (read-only storage, never uniform: see
/// raycast.wgsl), the pixels (read-write storage) and the tile pass's
/// records (live_segments.wgsl; binding 11, after sample.wgsl's):
/// eight storage buffers, WebGPU's least limit a shader stage. Explicit,
/// because a layout derived from the shader would drop the params of a
/// scene without any.
const RAY_CAST_BINDINGS: [(u32, wgpu::BufferBindingType); 8] = [
    (0, wgpu::BufferBindingType::Storage { read_only: true }),
    (1, wgpu::BufferBindingType::Storage { read_only: true }),
    (2, wgpu::BufferBindingType::Storage { read_only: true }),
    (3, wgpu::BufferBindingType::Storage { read_only: true }),
    (4, wgpu::BufferBindingType::Storage { read_only: true }),
    (5, wgpu::BufferBindingType::Storage { read_only: true }),
    (6, wgpu::BufferBindingType::Storage { read_only: false }),
    (11, wgpu::BufferBindingType::Storage { read_only: false }),
];

/// A compute bind group layout of the given buffer bindings.
fn bind_group_layout(
    device: &wgpu::Device,
    bindings: &[(u32, wgpu::BufferBindingType)],
) -> wgpu::BindGroupLayout {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = bindings
        .iter()
        .map(|&(binding, ty)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("imp4"),
        entries: &entries,
    })
}

/// `params` as f32s in `slots` vec4 slots, the params buffer's bytes.
fn param_bytes(slots: usize, params: &[f64]) -> Vec<u8> {
    let mut bytes = vec![0u8; 16 * slots];
    for (slot, value) in bytes.chunks_exact_mut(4).zip(params) {
        slot.copy_from_slice(&(*value as f32).to_le_bytes());
    }
    bytes
}

/// Appends `tree`'s cells as (first child, child mask, parent) triples,
/// its root at index `root` of the whole cell array (its own parent).
fn append_cells(tree: &Tree16, root: u32, out: &mut Vec<u32>) {
    let start = out.len();
    out.resize(start + 3 * tree.cells.len(), 0);
    out[start + 2] = root;
    for (index, cell) in tree.cells.iter().enumerate() {
        out[start + 3 * index] = root + cell.first_child;
        out[start + 3 * index + 1] = u32::from(cell.child_mask);
        for child in cell.first_child..cell.first_child + cell.child_count() {
            out[start + 3 * child as usize + 2] = root + index as u32;
        }
    }
}
