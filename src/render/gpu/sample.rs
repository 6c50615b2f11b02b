//! The shader's fields evaluated at given points and enclosed over given
//! boxes: how the tests hold the generated f32 WGSL to the IR's semantics,
//! builtin by builtin, without going through a picture.
//!
//! In: a [`GpuRenderer`] (its device and validated module), param values,
//! and a surface with points, or boxes each of a surface. Out: F and its
//! gradient at each point, as the shader's `field_value` and
//! `field_gradient` compute them, or F's enclosure over each box, as
//! `field_interval` computes it (sample.wgsl). A pipeline of its own is
//! made per call: this is for tests, not frames.

use glam::{DVec4, Vec2, Vec4};

use super::layout::StructBytes;
use super::{bind_group_layout, param_bytes, tile_timeout, GpuError, GpuRenderer};
use crate::codegen::wgsl::{param_slots, ENCLOSE_ENTRY_POINT, SAMPLE_ENTRY_POINT};

const INPUT: wgpu::BufferBindingType = wgpu::BufferBindingType::Storage { read_only: true };

/// The frame (for the constants WGSL cannot write) and the params, then
/// the sampling header: the bindings both entry points of sample.wgsl
/// read (read-only storage, like every input: raycast.wgsl says why).
const SHARED_BINDINGS: [u32; 3] = [0, 2, 7];
/// Where each entry point finds its inputs.
const POINTS_BINDING: u32 = 8;
const BOXES_BINDING: u32 = 10;
/// Where both write their values.
const VALUES_BINDING: u32 = 9;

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
        let point_bytes: Vec<u8> = points
            .iter()
            .flat_map(|p| p.to_array())
            .flat_map(|v| (v as f32).to_le_bytes())
            .collect();
        let values = self.run_sampler(
            SAMPLE_ENTRY_POINT,
            (surface, points.len()),
            params,
            (POINTS_BINDING, &point_bytes),
            2,
        )?;
        Ok(values
            .chunks_exact(2)
            .map(|pair| Sample {
                value: pair[0][0],
                gradient: pair[1],
            })
            .collect())
    }

    /// The enclosure of F that the shader's `field_interval` computes over
    /// each box `(surface, lo, hi)`, with `params`: a `Vec2` of the lower
    /// and upper bounds, either NaN where it may hold anything, the lower
    /// above the upper where the box misses F's domain. The boxes are f32,
    /// as the shader takes them, so that no rounding comes between.
    pub fn enclose(
        &self,
        params: &[f64],
        boxes: &[(usize, Vec4, Vec4)],
    ) -> Result<Vec<Vec2>, GpuError> {
        let mut box_bytes = Vec::new();
        for &(surface, lo, hi) in boxes {
            let mut query = StructBytes::new(&self.module, "Enclosing");
            query.vec4("lo", lo.as_dvec4());
            query.vec4("hi", hi.as_dvec4());
            query.u32("surface", surface as u32);
            box_bytes.extend_from_slice(&query.bytes);
        }
        let values = self.run_sampler(
            ENCLOSE_ENTRY_POINT,
            (0, boxes.len()),
            params,
            (BOXES_BINDING, &box_bytes),
            1,
        )?;
        Ok(values.iter().map(|v| Vec2::new(v[0], v[1])).collect())
    }

    /// Runs sample.wgsl's `entry` over `count` items (of `surface`, for
    /// the point sampler) read from `inputs` (a binding and its bytes),
    /// and returns the `per_item` vec4s each wrote.
    fn run_sampler(
        &self,
        entry: &str,
        (surface, count): (usize, usize),
        params: &[f64],
        inputs: (u32, &[u8]),
        per_item: usize,
    ) -> Result<Vec<[f32; 4]>, GpuError> {
        let gpu = &self.gpu;
        let mut frame = StructBytes::new(&self.module, "Frame");
        frame.f32("infinity", f32::INFINITY);
        frame.f32("not_a_number", f32::NAN);
        let mut sampling = StructBytes::new(&self.module, "Sampling");
        sampling.u32("surface", surface as u32);
        sampling.u32("count", count as u32);
        let value_bytes = 16 * (per_item * count.max(1)) as u64;
        let bindings: Vec<(u32, wgpu::BufferBindingType)> = SHARED_BINDINGS
            .iter()
            .chain(&[inputs.0])
            .map(|&binding| (binding, INPUT))
            .chain([(
                VALUES_BINDING,
                wgpu::BufferBindingType::Storage { read_only: false },
            )])
            .collect();

        let (pipeline, readback, submission) = pollster::block_on(gpu.scoped(|device| {
            let upload = |label: &str, bytes: &[u8]| {
                let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size: bytes.len().max(16) as u64,
                    usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                gpu.queue.write_buffer(&buffer, 0, bytes);
                buffer
            };
            let buffers = [
                upload("frame", &frame.bytes),
                upload("params", &param_bytes(param_slots(params.len()), params)),
                upload("sampling", &sampling.bytes),
                upload("inputs", inputs.1),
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
            let layout = bind_group_layout(device, &bindings);
            let entries: Vec<wgpu::BindGroupEntry> = bindings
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
                entry_point: Some(entry),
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
                pass.dispatch_workgroups((count as u32).div_ceil(64), 1, 1);
            }
            encoder.copy_buffer_to_buffer(&buffers[4], 0, &readback, 0, value_bytes);
            let submission = gpu.queue.submit([encoder.finish()]);
            (pipeline, readback, submission)
        }))?;
        drop(pipeline);
        let mut values = Vec::new();
        pollster::block_on(gpu.read_vec4s(
            &readback,
            value_bytes,
            submission,
            tile_timeout(),
            |v| values.push(v),
        ))?;
        values.truncate(per_item * count);
        Ok(values)
    }
}
