//! Structs that cross to the GPU, mirroring the WGSL structs in `shaders/trace.wgsl` field by
//! field; the test `gpu::layouts_match_the_shader` checks sizes and offsets through naga.

use bytemuck::{Pod, Zeroable};

/// One bubble as the tracer sees it (WGSL `Bubble`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct BubbleData {
    pub center: [f32; 3],
    pub radius: f32,
    pub thickness_min_nm: f32,
    pub thickness_max_nm: f32,
    pub noise_scale: f32,
    pub noise_octaves: u32,
    pub noise_speed: f32,
    pub drainage: f32,
    pub seed: f32,
    /// Which film (LUT layer) this bubble's film is, and its index (for the spectral path).
    pub film_layer: u32,
    pub film_ior: f32,
    /// WGSL pads the struct to 16-byte multiples.
    pub _pad: [f32; 3],
}

/// Per-frame uniforms (WGSL `Params`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Params {
    pub origin: [f32; 3],
    pub tan_half_fov_y: f32,
    pub forward: [f32; 3],
    pub aspect: f32,
    pub right: [f32; 3],
    pub pixel_angle: f32,
    pub up: [f32; 3],
    pub time: f32,
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    /// 0 beauty, 1 thickness, 2 reflectance (`Aov`).
    pub aov: u32,
    pub bubble_count: u32,
    pub env_max_level: f32,
    pub env_scale: f32,
    pub env_texel_angle: f32,
    pub env_rotation: [f32; 2],
    /// 0 LUT, 1 spectral (`FilmMethod`).
    pub film_method: u32,
    pub spectral_count: u32,
    pub lut_size: [u32; 2],
    pub lut_axes: [u32; 2],
    pub lut_thickness_nm: [f32; 2],
    pub lut_cos: [f32; 2],
}
