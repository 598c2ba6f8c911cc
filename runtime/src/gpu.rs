//! The GPU path: `shaders/*.wgsl` as two compute dispatches over tiles (the environment alone where
//! no bubble is, the tracer where one may be) into a storage buffer, read back. Setup is linear:
//! adapter, device, resources, pipelines; each frame only updates the time.

use crate::frame::Frame;
use crate::layout::{Params, SpectralSampleData};
use crate::prepare::Prepared;
use crate::reuse::Reuse;
use bytemuck::Zeroable;
use std::sync::mpsc;
use thinfilm_bake::bands::BandMeans;
use thinfilm_bake::lut::{Lut, Precision};
use thinfilm_bake::Polarised;

/// The shader, as the runtime loads it: the files are concatenated (WGSL declarations may come
/// in any order).
pub const SHADER_SOURCE: &str = concat!(
    include_str!("../../shaders/trace.wgsl"),
    include_str!("../../shaders/noise.wgsl"),
    include_str!("../../shaders/env.wgsl"),
    include_str!("../../shaders/film_lut.wgsl"),
    include_str!("../../shaders/bands.wgsl"),
    include_str!("../../shaders/film_spectral.wgsl"),
    include_str!("../../shaders/film_belcour.wgsl"),
);

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error("no GPU adapter found ({0}); use --backend cpu to render on the CPU")]
    NoAdapter(String),
    #[error("no adapter {index}: wgpu sees {count} here (thinfilm-render --list-adapters numbers them)")]
    NoSuchAdapter { index: usize, count: usize },
    #[error("the GPU adapter refused a device: {0}")]
    Device(String),
    #[error("{what} {value} exceeds this adapter's limit of {limit} ({adapter})")]
    Limit { what: &'static str, value: u64, limit: u64, adapter: String },
    #[error("GPU error: {0}")]
    Wgpu(String),
}

/// An adapter and its device, shared by whatever runs on it.
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
}

impl Gpu {
    /// The adapter wgpu prefers among those `WGPU_BACKEND` allows (all when unset).
    pub fn new() -> Result<Gpu, GpuError> {
        crate::adapter::open(crate::adapter::Backend::Gpu, None)
    }

    pub fn from_adapter(adapter: wgpu::Adapter) -> Result<Gpu, GpuError> {
        let info = adapter.get_info();
        // The adapter's own limits, so large frames fit wherever the hardware allows.
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("thinfilm"),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu { device, queue, info })
    }

    /// "name (backend, device type)", for logs and benchmark lines.
    pub fn describe(&self) -> String {
        crate::adapter::describe(&self.info)
    }

    /// Refuses an image this device cannot hold, before any work is done.
    pub fn check_image_size(&self, width: u32, height: u32) -> Result<(), GpuError> {
        let max_2d = self.max_texture_side() as u64;
        self.limit("image width", width as u64, max_2d)?;
        self.limit("image height", height as u64, max_2d)
    }

    /// The largest side of a 2D texture on this device.
    pub fn max_texture_side(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    fn limit(&self, what: &'static str, value: u64, limit: u64) -> Result<(), GpuError> {
        if value > limit {
            Err(GpuError::Limit { what, value, limit, adapter: self.describe() })
        } else {
            Ok(())
        }
    }

    /// Refuses resources this device cannot hold.
    pub fn check_limits(&self, prepared: &Prepared) -> Result<(), GpuError> {
        let limits = self.device.limits();
        let limit = |what, value, limit| self.limit(what, value, limit);
        let max_2d = limits.max_texture_dimension_2d as u64;
        limit("image width", prepared.view.width as u64, max_2d)?;
        limit("image height", prepared.view.height as u64, max_2d)?;
        limit("environment width", prepared.env.levels[0].width as u64, max_2d)?;
        limit("LUT width", prepared.luts[0].spec.width as u64, max_2d)?;
        let spec = prepared.luts[0].spec;
        limit(
            "LUT layers (two per distinct film)",
            lut_layers(prepared.luts.len(), spec.precision, spec.width, spec.height) as u64,
            limits.max_texture_array_layers as u64,
        )?;
        // GLES 3.1 guarantees only four storage buffers to a compute shader; the tracer binds more.
        let storage_buffers = trace_bindings()
            .iter()
            .filter(|b| {
                matches!(b, wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { .. }, .. })
            })
            .count();
        limit(
            "storage buffers per shader stage",
            storage_buffers as u64,
            limits.max_storage_buffers_per_shader_stage as u64,
        )?;
        let storage = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
        let pixels = prepared.view.width as u64 * prepared.view.height as u64;
        limit("output buffer bytes", pixels * output_words(prepared) as u64 * 4, storage)?;
        let bubble_bytes = std::mem::size_of_val(prepared.bubbles.as_slice()) as u64;
        limit("bubble buffer bytes", bubble_bytes, storage)?;
        limit("bubble hierarchy bytes", std::mem::size_of_val(prepared.bvh.nodes.as_slice()) as u64, storage)
    }
}

/// One dispatch of a frame: a pipeline over a list of tiles.
struct TilePass {
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    groups: [u32; 2],
}

/// Everything on the device for one prepared scene; `render` draws a frame at a time.
pub struct GpuRenderer<'g> {
    gpu: &'g Gpu,
    passes: Vec<TilePass>,
    params: wgpu::Buffer,
    output: wgpu::Buffer,
    readback: wgpu::Buffer,
    half: bool,
    base: Params,
}

/// Workgroups along x of a dispatch over a list of tiles (within every adapter's 65535 limit);
/// the shader flattens the grid back to a list index.
const MAX_GROUPS_X: u32 = 32768;

impl<'g> GpuRenderer<'g> {
    /// Uploads everything a frame reads and builds the pipelines, once: a frame then only writes
    /// the time and dispatches.
    pub fn new(gpu: &'g Gpu, prepared: &Prepared) -> Result<Self, GpuError> {
        GpuRenderer::build(gpu, prepared, &mut Reuse::nothing())
    }

    /// As `new`, taking from `reuse` the pipelines and textures an earlier renderer on this device
    /// built that this one would build alike, and leaving there what this one builds.
    pub fn reusing(gpu: &'g Gpu, prepared: &Prepared, reuse: &mut Reuse) -> Result<Self, GpuError> {
        let renderer = GpuRenderer::build(gpu, prepared, reuse.on(&gpu.device));
        if renderer.is_err() {
            reuse.clear();
        }
        renderer
    }

    fn build(gpu: &'g Gpu, prepared: &Prepared, reuse: &mut Reuse) -> Result<Self, GpuError> {
        gpu.check_limits(prepared)?;
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let base = prepared.params(0.0);
        let params = buffer(
            device,
            "params",
            bytemuck::bytes_of(&base),
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let storage = wgpu::BufferUsages::STORAGE;
        // A storage binding cannot be empty: an empty list binds one unused entry.
        fn nonempty<T: bytemuck::Pod + Zeroable>(list: &[T]) -> Vec<u8> {
            let list = if list.is_empty() { &[T::zeroed()] } else { list };
            bytemuck::cast_slice(list).to_vec()
        }
        let bubbles = buffer(device, "bubbles", &nonempty(&prepared.bubbles), storage);
        let nodes = buffer(device, "bvh", &nonempty(&prepared.bvh.nodes), storage);
        let spectral = SpectralSampleData::of(prepared.spectral_samples());
        let spectral =
            buffer(device, "spectral", bytemuck::cast_slice(&spectral), wgpu::BufferUsages::STORAGE);
        let env = reuse.env(&prepared.env.levels, || upload_env(gpu, prepared));
        let env_view = env.create_view(&Default::default());
        let env_sampler = env_sampler(device);
        let array_view = wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        };
        let lut = reuse.luts(&prepared.luts, || upload_luts(gpu, &prepared.luts));
        let lut_view = lut.create_view(&array_view);
        // The band tables have a layer a film, fewer than the LUT's: within the limit it passed.
        let band_view = upload_bands(gpu, prepared).create_view(&array_view);
        let (width, height) = (prepared.view.width, prepared.view.height);
        let half = prepared.output_is_half();
        let words = output_words(prepared);
        let size = width as u64 * height as u64 * words as u64 * 4;
        let (output, readback) = output_and_readback(device, "output", size);
        let mut constants = shader_constants(prepared);
        constants.push(("OUTPUT_WORDS", words as f64));
        let layout = reuse.layout(|| trace_layout(device));
        let mut passes = Vec::new();
        for (entry_point, tiles) in
            [("background", &prepared.tiles.uncovered), ("bubbles_covered", &prepared.tiles.covered)]
        {
            if tiles.is_empty() {
                continue;
            }
            let pipeline = reuse.pipeline(entry_point, &constants, || {
                compute_pipeline(device, SHADER_SOURCE, entry_point, &constants, Some(&layout.1))
            });
            let n = tiles.len() as u32;
            let tiles = buffer(device, "tiles", bytemuck::cast_slice(tiles), storage);
            let groups = [n.min(MAX_GROUPS_X), n.div_ceil(MAX_GROUPS_X)];
            let texture = |view| wgpu::BindingResource::TextureView(view);
            let resources = [
                (0, params.as_entire_binding()),
                (1, bubbles.as_entire_binding()),
                (2, texture(&env_view)),
                (3, wgpu::BindingResource::Sampler(&env_sampler)),
                (4, texture(&lut_view)),
                (5, spectral.as_entire_binding()),
                (6, output.as_entire_binding()),
                (7, tiles.as_entire_binding()),
                (8, nodes.as_entire_binding()),
                (9, texture(&band_view)),
            ];
            let bind_group = bind_group(device, &layout.0, resources);
            passes.push(TilePass { pipeline, bind_group, groups });
        }
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Wgpu(error.to_string()));
        }
        Ok(GpuRenderer { gpu, passes, params, output, readback, half, base })
    }

    /// Renders the frame at `time` seconds and reads it back.
    pub fn render(&mut self, time: f32) -> Result<Frame, GpuError> {
        let Gpu { device, queue, .. } = self.gpu;
        queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&Params { time, ..self.base }));
        let (width, height) = (self.base.width, self.base.height);
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            for p in &self.passes {
                pass.set_pipeline(&p.pipeline);
                pass.set_bind_group(0, &p.bind_group, &[]);
                pass.dispatch_workgroups(p.groups[0], p.groups[1], 1);
            }
        }
        encoder.copy_buffer_to_buffer(&self.output, 0, &self.readback, 0, None);
        queue.submit([encoder.finish()]);
        let pixels = read_buffer(self.gpu, &self.readback, |bytes| {
            if self.half {
                let halves: &[half::f16] = bytemuck::cast_slice(bytes);
                halves.chunks(4).map(|p| [p[0].to_f32(), p[1].to_f32(), p[2].to_f32()]).collect()
            } else {
                let floats: &[f32] = bytemuck::cast_slice(bytes);
                floats.chunks(4).map(|p| [p[0], p[1], p[2]]).collect()
            }
        })?;
        Ok(Frame { width, height, pixels })
    }
}

/// 32-bit words a pixel takes in the output buffer (`OUTPUT_WORDS`): RGBA as halves or as f32.
fn output_words(prepared: &Prepared) -> u32 {
    if prepared.output_is_half() {
        2
    } else {
        4
    }
}

/// The pipeline constants (WGSL `override`s) a scene fixes for a whole run.
pub fn shader_constants(prepared: &Prepared) -> Vec<(&'static str, f64)> {
    vec![
        ("FILM_METHOD", prepared.film.code() as f64),
        ("REFLECTION_TESTS", prepared.reflection_tests as u8 as f64),
        ("POLARISED", prepared.transport.polarised as u8 as f64),
        ("DIAGONAL", prepared.transport.diagonal as u8 as f64),
        ("REFLECTED_BOUNCES", prepared.transport.reflected_bounces as f64),
        ("CHORD_REST", prepared.transport.chord_rest as u8 as f64),
        ("ONWARD_REFLECTIONS", prepared.transport.onward_reflections as u8 as f64),
        ("LUT_HALF", (prepared.luts[0].spec.precision == Precision::Half) as u8 as f64),
        ("LUT_THIN_FILM", prepared.thin_films as u8 as f64),
        ("SPECTRAL_BANDS", !prepared.bands.is_empty() as u8 as f64),
    ]
}

/// A storage buffer a shader writes `size` bytes to, and the buffer they are copied to for reading.
pub fn output_and_readback(device: &wgpu::Device, label: &str, size: u64) -> (wgpu::Buffer, wgpu::Buffer) {
    let make = |label: &str, usage| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    use wgpu::BufferUsages as U;
    (make(label, U::STORAGE | U::COPY_SRC), make(&format!("{label} readback"), U::MAP_READ | U::COPY_DST))
}

/// Waits for the GPU, maps `buffer` (whose copy was submitted), returns what `read` makes of its
/// bytes, and unmaps it.
pub fn read_buffer<T>(
    gpu: &Gpu,
    buffer: &wgpu::Buffer,
    read: impl FnOnce(&[u8]) -> T,
) -> Result<T, GpuError> {
    let slice = buffer.slice(..);
    let (sender, receiver) = mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    let wgpu_error = |e: &dyn std::fmt::Display| GpuError::Wgpu(e.to_string());
    gpu.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| wgpu_error(&e))?;
    receiver.recv().map_err(|e| wgpu_error(&e))?.map_err(|e| wgpu_error(&e))?;
    let value = read(&slice.get_mapped_range().map_err(|e| wgpu_error(&e))?);
    buffer.unmap();
    Ok(value)
}

/// The tracer's bindings by number, shared by its two entry points (each uses only some of them).
fn trace_bindings() -> [wgpu::BindingType; 10] {
    use wgpu::{BindingType as B, BufferBindingType as Buf};
    let buffer = |ty| B::Buffer { ty, has_dynamic_offset: false, min_binding_size: None };
    let texture = |filterable, view_dimension| B::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable },
        view_dimension,
        multisampled: false,
    };
    let read = Buf::Storage { read_only: true };
    let tables = B::Texture {
        sample_type: wgpu::TextureSampleType::Uint,
        view_dimension: wgpu::TextureViewDimension::D2Array,
        multisampled: false,
    };
    [
        buffer(Buf::Uniform),
        buffer(read),
        texture(true, wgpu::TextureViewDimension::D2),
        B::Sampler(wgpu::SamplerBindingType::Filtering),
        tables,
        buffer(read),
        buffer(Buf::Storage { read_only: false }),
        buffer(read),
        buffer(read),
        tables,
    ]
}

fn trace_layout(device: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
    let entries: Vec<wgpu::BindGroupLayoutEntry> = trace_bindings()
        .into_iter()
        .enumerate()
        .map(|(i, ty)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        })
        .collect();
    let group = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("trace"),
        entries: &entries,
    });
    let pipeline = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("trace"),
        bind_group_layouts: &[Some(&group)],
        immediate_size: 0,
    });
    (group, pipeline)
}

/// A bind group of `layout` from (binding, resource) pairs.
pub fn bind_group<'a>(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    resources: impl IntoIterator<Item = (u32, wgpu::BindingResource<'a>)>,
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry> =
        resources.into_iter().map(|(binding, resource)| wgpu::BindGroupEntry { binding, resource }).collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout, entries: &entries })
}

/// A compute pipeline for `entry_point` of WGSL `source` with its `override` constants set, and
/// `layout` or (none) a bind group layout derived from what that entry point uses.
pub fn compute_pipeline(
    device: &wgpu::Device,
    source: &str,
    entry_point: &str,
    constants: &[(&str, f64)],
    layout: Option<&wgpu::PipelineLayout>,
) -> wgpu::ComputePipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(entry_point),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry_point),
        layout,
        module: &module,
        entry_point: Some(entry_point),
        compilation_options: wgpu::PipelineCompilationOptions { constants, ..Default::default() },
        cache: None,
    })
}

pub fn buffer(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
}

/// Trilinear, longitude repeating and latitude clamped: the lookups `EnvMap::sample` emulates.
fn env_sampler(device: &wgpu::Device) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("env"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

fn upload_env(gpu: &Gpu, prepared: &Prepared) -> wgpu::Texture {
    let levels = &prepared.env.levels;
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("env"),
        size: wgpu::Extent3d {
            width: levels[0].width as u32,
            height: levels[0].height as u32,
            depth_or_array_layers: 1,
        },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (mip, level) in levels.iter().enumerate() {
        let halves: Vec<half::f16> = level.texels.iter().flatten().map(|&v| half::f16::from_f32(v)).collect();
        write_texels(
            gpu,
            &texture,
            (mip as u32, 0),
            bytemuck::cast_slice(&halves),
            (level.width, level.height),
            8,
        );
    }
    texture
}

/// Writes mip level `mip_level` of layer `layer`: `width` x `height` texels of `texel_bytes` each.
fn write_texels(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    (mip_level, layer): (u32, u32),
    bytes: &[u8],
    (width, height): (usize, usize),
    texel_bytes: u32,
) {
    gpu.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level,
            origin: wgpu::Origin3d { x: 0, y: 0, z: layer },
            aspect: wgpu::TextureAspect::All,
        },
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width as u32 * texel_bytes),
            rows_per_image: Some(height as u32),
        },
        wgpu::Extent3d { width: width as u32, height: height as u32, depth_or_array_layers: 1 },
    );
}

/// Layers of the LUT texture array for `films` films of this precision (`lut_words`), and never
/// a count that a backend may create as anything but a 2D array. wgpu's GL backend cannot be told
/// a texture's view dimension and guesses it from the layer count (wgpu-hal
/// `gles::Texture::get_info_from_desc`; wgpu issues 2161, 4665, 7428): one layer makes a plain 2D
/// texture, which the shader's `texture_2d_array` reads as zero (no film reflects), and a multiple
/// of six on a square texture a cube map. The spare layer is never read.
pub(crate) fn lut_layers(films: usize, precision: Precision, width: usize, height: usize) -> u32 {
    let layers = (films as u32 * lut_layers_per_film(precision)).max(2);
    if width == height && layers.is_multiple_of(6) {
        layers + 1
    } else {
        layers
    }
}

/// A film's six numbers (s RGB, then p RGB) as the 32-bit words of `Rgba32Uint` texels: three
/// words of two halves each in one texel, or six f32 bit patterns over two texels (layers 2 i and
/// 2 i + 1), as `lut_texel` unpacks them. One load a corner for the half LUTs the renderer ships.
/// The texels beyond `lut_layers_per_film` are zero.
fn lut_words(t: &Polarised<[f32; 3]>, precision: Precision) -> [[u32; 4]; 2] {
    let [a, b, c, d, e, f] = [t.s[0], t.s[1], t.s[2], t.p[0], t.p[1], t.p[2]];
    match precision {
        Precision::Half => {
            let pack = |lo: f32, hi: f32| {
                half::f16::from_f32(lo).to_bits() as u32 | (half::f16::from_f32(hi).to_bits() as u32) << 16
            };
            [[pack(a, b), pack(c, d), pack(e, f), 0], [0; 4]]
        }
        Precision::Float => [[a, b, c, d].map(f32::to_bits), [e.to_bits(), f.to_bits(), 0, 0]],
    }
}

/// A film's four band means for s and for p (`BandMeans`) as the words of one `Rgba32Uint`
/// texel, two halves a word, as `band_texel` unpacks them.
fn band_words(m: &BandMeans) -> [u32; 4] {
    let pack = |lo: f32, hi: f32| {
        half::f16::from_f32(lo).to_bits() as u32 | (half::f16::from_f32(hi).to_bits() as u32) << 16
    };
    [pack(m.s[0], m.s[1]), pack(m.s[2], m.s[3]), pack(m.p[0], m.p[1]), pack(m.p[2], m.p[3])]
}

/// The films' band tables as layers of one texture array, one a film (`band_words`), or 2x2
/// texels of nothing where the bands are not carried (the shader binds a table whatever it reads).
pub fn upload_bands(gpu: &Gpu, prepared: &Prepared) -> wgpu::Texture {
    let (bands, (width, height)) = (&prepared.bands, prepared.band_table_size());
    let texture = table_array(
        gpu,
        "band tables",
        (width, height),
        lut_layers(bands.len(), Precision::Half, width, height),
    );
    for (film, tables) in bands.iter().enumerate() {
        let words: Vec<[u32; 4]> = tables.texels.iter().map(band_words).collect();
        write_texels(gpu, &texture, (0, film as u32), bytemuck::cast_slice(&words), (width, height), 16);
    }
    texture
}

/// Texture layers a film takes (`lut_words`).
fn lut_layers_per_film(precision: Precision) -> u32 {
    match precision {
        Precision::Half => 1,
        Precision::Float => 2,
    }
}

/// An `Rgba32Uint` texture array of `layers`, read with `textureLoad` and filtered in the shader.
fn table_array(gpu: &Gpu, label: &str, (width, height): (usize, usize), layers: u32) -> wgpu::Texture {
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: width as u32, height: height as u32, depth_or_array_layers: layers },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Uint,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// All films' LUTs as layers of one texture array (`lut_words`).
pub fn upload_luts(gpu: &Gpu, luts: &[Lut]) -> wgpu::Texture {
    let spec = luts[0].spec;
    let layers = lut_layers(luts.len(), spec.precision, spec.width, spec.height);
    let texture = table_array(gpu, "lut", (spec.width, spec.height), layers);
    let per_film = lut_layers_per_film(spec.precision);
    for (film, lut) in luts.iter().enumerate() {
        let words: Vec<[[u32; 4]; 2]> = lut.texels.iter().map(|t| lut_words(t, spec.precision)).collect();
        for part in 0..per_film as usize {
            let layer: Vec<[u32; 4]> = words.iter().map(|w| w[part]).collect();
            let at = (0, film as u32 * per_film + part as u32);
            write_texels(gpu, &texture, at, bytemuck::cast_slice(&layer), (spec.width, spec.height), 16);
        }
    }
    texture
}

#[cfg(test)]
mod tests {
    use super::{lut_layers, lut_layers_per_film, Precision};

    #[test]
    fn the_lut_array_never_has_a_layer_count_a_backend_takes_for_another_kind() {
        for films in 1..=40 {
            for ((width, height), precision) in
                [(1024, 256), (64, 64)].into_iter().zip([Precision::Half, Precision::Float])
            {
                let layers = lut_layers(films, precision, width, height);
                let needed = films * lut_layers_per_film(precision) as usize;
                assert!(layers as usize >= needed.max(2), "{films} films: {layers} layers");
                let cube_compatible = width == height && layers.is_multiple_of(6);
                assert!(!cube_compatible, "{films} films, {width}x{height}: {layers} layers");
            }
        }
    }
}
