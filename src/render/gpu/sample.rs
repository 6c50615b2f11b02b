//! The shader's fields evaluated at given points: how the tests hold the
//! generated f32 WGSL to the IR's semantics, builtin by builtin, without
//! going through a picture.
//!
//! In: a [`GpuRenderer`] (its device and validated module), a surface,
//! param values and points. Out: F and its gradient at each point, as the
//! shader's `field_value` and `field_gradient` compute them (sample.wgsl).
//! A pipeline of its own is made per call: this is for tests, not frames.

use glam::DVec4;

use super::layout::StructBytes;
use super::{bind_group_layout, param_bytes, tile_timeout, GpuError, GpuRenderer};
use crate::codegen::wgsl::{param_slots, SAMPLE_ENTRY_POINT};

/// The sampler's bindings in sample.wgsl: the frame (for the constants
/// WGSL cannot write), the params, the sampling header and the points
/// (read-only storage, like every input: raycast.wgsl says why), and the
/// values.
const SAMPLE_BINDINGS: [(u32, wgpu::BufferBindingType); 5] = [
    (0, wgpu::BufferBindingType::Storage { read_only: true }),
    (2, wgpu::BufferBindingType::Storage { read_only: true }),
    (7, wgpu::BufferBindingType::Storage { read_only: true }),
    (8, wgpu::BufferBindingType::Storage { read_only: true }),
    (9, wgpu::BufferBindingType::Storage { read_only: false }),
];

/// F and its gradient at one point.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Sample {
    pub value: f32,
    pub gradient: [f32; 4],
}

impl GpuRenderer {
    /// F and its gradient of surface `surface` at `points`, with `params`
    /// (one per scene param), as the shader computes them.
    pub fn sample(
        &self,
        surface: usize,
        params: &[f64],
        points: &[DVec4],
    ) -> Result<Vec<Sample>, GpuError> {
        let gpu = &self.gpu;
        let mut frame = StructBytes::new(&self.module, "Frame");
        frame.f32("infinity", f32::INFINITY);
        frame.f32("not_a_number", f32::NAN);
        let mut sampling = StructBytes::new(&self.module, "Sampling");
        sampling.u32("surface", surface as u32);
        sampling.u32("count", points.len() as u32);
        let point_bytes: Vec<u8> = points
            .iter()
            .flat_map(|p| p.to_array())
            .flat_map(|v| (v as f32).to_le_bytes())
            .collect();
        let value_bytes = 32 * points.len().max(1) as u64;

        let (pipeline, readback, submission) = gpu.scoped(|device| {
            let upload = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
                let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: bytes.len().max(16) as u64,
                    usage: usage | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                gpu.queue.write_buffer(&buffer, 0, bytes);
                buffer
            };
            let input = wgpu::BufferUsages::STORAGE;
            let buffers = [
                upload("frame", &frame.bytes, input),
                upload(
                    "params",
                    &param_bytes(param_slots(params.len()), params),
                    input,
                ),
                upload("sampling", &sampling.bytes, input),
                upload("points", &point_bytes, wgpu::BufferUsages::STORAGE),
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("values"),
                    size: value_bytes,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
            ];
            let readback = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("values readback"),
                size: value_bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let layout = bind_group_layout(device, &SAMPLE_BINDINGS);
            let entries: Vec<wgpu::BindGroupEntry> = SAMPLE_BINDINGS
                .iter()
                .zip(&buffers)
                .map(|(&(binding, _), buffer)| wgpu::BindGroupEntry {
                    binding,
                    resource: buffer.as_entire_binding(),
                })
                .collect();
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("imp4 sample"),
                layout: &layout,
                entries: &entries,
            });
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("imp4 sample"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("imp4 sample"),
                layout: Some(&pipeline_layout),
                module: &self.shader,
                entry_point: Some(SAMPLE_ENTRY_POINT),
                compilation_options: Default::default(),
                cache: None,
            });
            let mut encoder =
                device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("imp4 sample"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups((points.len() as u32).div_ceil(64), 1, 1);
            }
            encoder.copy_buffer_to_buffer(&buffers[4], 0, &readback, 0, value_bytes);
            let submission = gpu.queue.submit([encoder.finish()]);
            (pipeline, readback, submission)
        })?;
        drop(pipeline);
        let mut values = Vec::new();
        gpu.read_vec4s(&readback, value_bytes, submission, tile_timeout(), |v| {
            values.push(v)
        })?;
        Ok(values
            .chunks_exact(2)
            .take(points.len())
            .map(|pair| Sample {
                value: pair[0][0],
                gradient: pair[1],
            })
            .collect())
    }
}
