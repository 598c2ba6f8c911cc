//! One compute pass over a list: a WGSL entry point runs once per input and its outputs are read
//! back. The benchmark's film-only pass and the shader-twin tests run WGSL this way.

use crate::gpu::{bind_group, buffer, compute_pipeline, output_and_readback, read_buffer, Gpu, GpuError};
use bytemuck::Pod;
use std::time::Instant;

/// Where the entry point reads its inputs (`array<I>`, read-only storage) ...
pub const LIST_INPUTS_BINDING: u32 = 20;
/// ... and writes one output per input (`array<O>`, read-write storage).
pub const LIST_OUTPUTS_BINDING: u32 = 21;
/// The `@workgroup_size` of a list entry point.
pub const LIST_WORKGROUP_SIZE: u32 = 64;

pub struct ListPass<'g> {
    gpu: &'g Gpu,
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    outputs: wgpu::Buffer,
    readback: wgpu::Buffer,
    count: u32,
}

impl<'g> ListPass<'g> {
    /// A pass of `entry_point` in `source` (with its `override` constants) over `inputs`, each
    /// giving `output_bytes`; `resources` binds whatever else the entry point reads.
    pub fn new<I: Pod>(
        gpu: &'g Gpu,
        (source, entry_point): (&str, &str),
        constants: &[(&str, f64)],
        inputs: &[I],
        output_bytes: usize,
        resources: Vec<(u32, wgpu::BindingResource)>,
    ) -> Result<Self, GpuError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = compute_pipeline(device, source, entry_point, constants, None);
        let input = buffer(device, "list inputs", bytemuck::cast_slice(inputs), wgpu::BufferUsages::STORAGE);
        let (outputs, readback) =
            output_and_readback(device, "list outputs", (inputs.len() * output_bytes) as u64);
        let mut resources = resources;
        resources.push((LIST_INPUTS_BINDING, input.as_entire_binding()));
        resources.push((LIST_OUTPUTS_BINDING, outputs.as_entire_binding()));
        let bind_group = bind_group(device, &pipeline.get_bind_group_layout(0), resources);
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Wgpu(error.to_string()));
        }
        Ok(ListPass { gpu, pipeline, bind_group, outputs, readback, count: inputs.len() as u32 })
    }

    /// Runs the pass once and waits for it; returns the seconds the dispatch took (the copy back
    /// is not counted) and the outputs.
    pub fn run<O: Pod>(&self) -> Result<(f64, Vec<O>), GpuError> {
        let Gpu { device, queue, .. } = self.gpu;
        let started = Instant::now();
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.dispatch_workgroups(self.count.div_ceil(LIST_WORKGROUP_SIZE), 1, 1);
        }
        queue.submit([encoder.finish()]);
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Wgpu(e.to_string()))?;
        let seconds = started.elapsed().as_secs_f64();
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(&self.outputs, 0, &self.readback, 0, None);
        queue.submit([encoder.finish()]);
        let values = read_buffer(self.gpu, &self.readback, |bytes| bytemuck::cast_slice(bytes).to_vec())?;
        Ok((seconds, values))
    }
}
