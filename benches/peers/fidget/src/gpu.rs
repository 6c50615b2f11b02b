//! The GPU peers (`--gpu`): imp4's GPU backend and fidget-wgpu 0.5.1's
//! voxel renderer (`fidget::wgpu::voxel`, Keeter's MPR: 64^3, 16^3 and 4^3
//! tiles of interval code with a simplified tape per tile, then voxels and
//! normals) on the same cross-section and the same 1024 x 1024 x 1024
//! view as the CPU rows.
//!
//! In: the checked scene and its [`Renderer`] (trees and view), and
//! fidget's [`Tree`] of F(x, y, z, 0.3) with the CPU rows' transform.
//! Out: per round, each one's render time and picture.
//!
//! What holds: each peer has its own device on the adapter wgpu prefers
//! (lavapipe on a machine without a GPU), opened, compiled and warmed up
//! by one untimed frame before the rounds (imp4 uploads its trees, fidget
//! builds its pipelines lazily, per register count). A timed frame is
//! what a caller waits for: imp4's `GpuRenderer::render` (frame uniforms,
//! the tiles' dispatches, the read-back into a `Picture`) and fidget's
//! `voxel::Context::run` (the tape and config upload, the passes, the
//! read-back of its `GeometryPixel` heightmap).

use std::time::{Duration, Instant};

use fidget::context::Tree;
use fidget::raster::voxel::{Image, RenderConfig};
use fidget::vm::VmShape;
use fidget::wgpu::{self as fidget_wgpu, wgpu};
use imp4::ir::Scene;
use imp4::render::gpu::{Gpu, GpuRenderer};
use imp4::render::{Picture, Renderer};

/// What each peer cost before the rounds: the device, the pipelines and
/// the first frame, which uploads imp4's trees and builds fidget's
/// pipelines.
pub struct Warmup {
    pub imp4_pipeline: Duration,
    pub imp4_first: Duration,
    pub fidget_context: Duration,
    pub fidget_first: Duration,
}

pub struct GpuPeers {
    imp4: GpuRenderer,
    fidget: FidgetGpu,
    pub warmup: Warmup,
}

/// fidget-wgpu's voxel renderer with its buffers, kept between frames as
/// its docs advise (one context and one workspace per worker).
struct FidgetGpu {
    context: fidget_wgpu::voxel::Context,
    workspace: fidget_wgpu::voxel::Workspace,
    out: fidget_wgpu::buf::ReadBuffer<fidget_wgpu::voxel::GeomBufferTag>,
    shape: fidget_wgpu::RenderShape,
    config: RenderConfig,
    adapter: String,
}

impl FidgetGpu {
    /// A device as imp4's `Gpu::open` makes one (the adapter wgpu prefers,
    /// its own limits), without `Gpu::init`'s timestamp queries, which
    /// fidget's renders do not use.
    fn new(tree: &Tree, config: RenderConfig) -> Result<FidgetGpu, String> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|e| format!("fidget-wgpu: no adapter: {e}"))?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("fidget-wgpu"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| format!("fidget-wgpu: no device: {e}"))?;
        let gpu = fidget_wgpu::Gpu { device, queue };
        let context = fidget_wgpu::voxel::Context::new(&gpu);
        let mut workspace = context.workspace();
        let out = gpu.read_buffer_for(workspace.output());
        let shape = fidget_wgpu::RenderShape::new(&VmShape::from(tree.clone()))
            .map_err(|e| format!("fidget-wgpu: {e}"))?;
        Ok(FidgetGpu {
            context,
            workspace,
            out,
            shape,
            config,
            adapter: format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type),
        })
    }

    fn render(&mut self) -> (Duration, Image) {
        let start = Instant::now();
        let image = self
            .context
            .run(&self.shape, &mut self.workspace, &mut self.out, self.config)
            .expect("fidget-wgpu renders the cross-section");
        (start.elapsed(), image)
    }
}

impl GpuPeers {
    /// Opens both devices and renders one untimed frame with each;
    /// `renderer` must hold the orthographic view.
    pub fn new(
        scene: &Scene,
        renderer: &Renderer,
        tree: &Tree,
        config: RenderConfig,
    ) -> Result<GpuPeers, String> {
        let gpu = Gpu::new().map_err(|e| format!("imp4: {e}"))?;
        let mut imp4 = GpuRenderer::new(gpu, scene).map_err(|e| format!("imp4: {e}"))?;
        let start = Instant::now();
        imp4.render(renderer, &|| ())
            .map_err(|e| format!("imp4: {e}"))?;
        let imp4_first = start.elapsed();

        let start = Instant::now();
        let mut fidget = FidgetGpu::new(tree, config)?;
        let fidget_context = start.elapsed();
        let (fidget_first, _) = fidget.render();
        Ok(GpuPeers {
            warmup: Warmup {
                imp4_pipeline: imp4.times().pipeline,
                imp4_first,
                fidget_context,
                fidget_first,
            },
            imp4,
            fidget,
        })
    }

    /// Both adapters, as one string when they are the same.
    pub fn adapters(&self) -> String {
        let (imp4, fidget) = (self.imp4.adapter(), &self.fidget.adapter);
        if imp4 == *fidget {
            imp4
        } else {
            format!("imp4 {imp4}, fidget-wgpu {fidget}")
        }
    }

    /// One timed frame of imp4's GPU backend of `renderer`'s view.
    pub fn render_imp4(&mut self, renderer: &Renderer) -> (Duration, Picture) {
        let start = Instant::now();
        let picture = self
            .imp4
            .render(renderer, &|| ())
            .expect("imp4's GPU backend renders the cross-section");
        (start.elapsed(), picture)
    }

    /// One timed frame of fidget-wgpu.
    pub fn render_fidget(&mut self) -> (Duration, Image) {
        self.fidget.render()
    }
}
