//! The film-only GPU pass (`shaders/film_pass.wgsl`): a scene's film method evaluated at a list of
//! (d, cos) pairs, timed, to measure the cost of each film method by itself.

use thinfilm_render::compute::ListPass;
use thinfilm_render::gpu::{buffer, shader_constants, upload_luts, Gpu, GpuError, SHADER_SOURCE};
use thinfilm_render::layout::SpectralSampleData;
use thinfilm_render::prepare::Prepared;

/// The renderer's shader with the film-only entry point added.
pub fn film_pass_source() -> String {
    format!("{SHADER_SOURCE}{}", include_str!("../../../shaders/film_pass.wgsl"))
}

/// A pass over `points` = (d_nm, cos_theta) for the first film of `prepared`, giving one RGBA
/// reflectance per point.
pub fn film_pass<'g>(
    gpu: &'g Gpu,
    prepared: &Prepared,
    points: &[[f32; 2]],
) -> Result<ListPass<'g>, GpuError> {
    let device = &gpu.device;
    let storage = wgpu::BufferUsages::STORAGE;
    let params =
        buffer(device, "params", bytemuck::bytes_of(&prepared.params(0.0)), wgpu::BufferUsages::UNIFORM);
    let bubbles = buffer(device, "bubbles", bytemuck::cast_slice(&prepared.bubbles[..1]), storage);
    let spectral = SpectralSampleData::of(prepared.spectral_samples());
    let spectral = buffer(device, "spectral", bytemuck::cast_slice(&spectral), storage);
    let lut = upload_luts(gpu, &prepared.luts);
    let lut_view = lut.create_view(&wgpu::TextureViewDescriptor {
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    });
    let source = film_pass_source();
    // The points may be any films the table covers, the thinnest among them.
    let mut constants = shader_constants(prepared);
    constants.retain(|(name, _)| *name != "LUT_THIN_FILM");
    constants.push(("LUT_THIN_FILM", 1.0));
    ListPass::new(
        gpu,
        (&source, "film_only"),
        &constants,
        points,
        std::mem::size_of::<[f32; 4]>(),
        vec![
            (0, params.as_entire_binding()),
            (1, bubbles.as_entire_binding()),
            (4, wgpu::BindingResource::TextureView(&lut_view)),
            (5, spectral.as_entire_binding()),
        ],
    )
}
