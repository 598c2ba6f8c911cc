//! The film-only GPU pass (`shaders/film_pass.wgsl`): evaluates a scene's film method at a list of
//! (d, cos) pairs, timed, to measure the cost of each film method by itself.

use crate::gpu::{
    bind_group, buffer, compute_pipeline, output_and_readback, read_buffer, shader_constants,
    spectral_sample_data, upload_luts, Gpu, GpuError, SHADER_SOURCE,
};
use crate::prepare::Prepared;
use std::time::Instant;

pub struct FilmPass<'g> {
    gpu: &'g Gpu,
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    outputs: wgpu::Buffer,
    readback: wgpu::Buffer,
    count: u32,
}

impl<'g> FilmPass<'g> {
    /// A pass over `points` = (d_nm, cos_theta) for the first film of `prepared`.
    pub fn new(gpu: &'g Gpu, prepared: &Prepared, points: &[[f32; 2]]) -> Result<Self, GpuError> {
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline =
            compute_pipeline(device, SHADER_SOURCE, "film_only", &shader_constants(prepared), None);
        let storage = wgpu::BufferUsages::STORAGE;
        let params =
            buffer(device, "params", bytemuck::bytes_of(&prepared.params(0.0)), wgpu::BufferUsages::UNIFORM);
        let bubbles = buffer(device, "bubbles", bytemuck::cast_slice(&prepared.bubbles[..1]), storage);
        let spectral = match &prepared.spectrum {
            Some(spectrum) => spectral_sample_data(spectrum),
            None => vec![bytemuck::Zeroable::zeroed()],
        };
        let spectral = buffer(device, "spectral", bytemuck::cast_slice(&spectral), storage);
        let lut = upload_luts(gpu, prepared);
        let lut_view = lut.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let inputs = buffer(device, "film inputs", bytemuck::cast_slice(points), storage);
        let size = (points.len() * 16) as u64;
        let (outputs, readback) = output_and_readback(device, "film outputs", size);
        let bind_group = bind_group(
            device,
            &pipeline.get_bind_group_layout(0),
            [
                (0, params.as_entire_binding()),
                (1, bubbles.as_entire_binding()),
                (4, wgpu::BindingResource::TextureView(&lut_view)),
                (5, spectral.as_entire_binding()),
                (9, inputs.as_entire_binding()),
                (10, outputs.as_entire_binding()),
            ],
        );
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Wgpu(error.to_string()));
        }
        Ok(FilmPass { gpu, pipeline, bind_group, outputs, readback, count: points.len() as u32 })
    }

    /// Runs the pass once, waits for it, and returns the seconds it took and its results.
    pub fn run(&self) -> Result<(f64, Vec<[f32; 4]>), GpuError> {
        let Gpu { device, queue, .. } = self.gpu;
        let started = Instant::now();
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.dispatch_workgroups(self.count.div_ceil(64), 1, 1);
        }
        queue.submit([encoder.finish()]);
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Wgpu(e.to_string()))?;
        let seconds = started.elapsed().as_secs_f64();
        let mut encoder = device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(&self.outputs, 0, &self.readback, 0, self.count as u64 * 16);
        queue.submit([encoder.finish()]);
        let values = read_buffer(self.gpu, &self.readback, |bytes| bytemuck::cast_slice(bytes).to_vec())?;
        Ok((seconds, values))
    }
}
