//! Every struct that crosses to the GPU, mirroring the WGSL structs of `shaders/` field by field;
//! the tests below check sizes and offsets through naga.

use bytemuck::{Pod, Zeroable};
use thinfilm_bake::bands::SPECTRAL_BANDS;
use thinfilm_bake::spectral::SpectralSample;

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
    /// Nodes of the bubble hierarchy (`Bvh`).
    pub node_count: u32,
    pub env_max_level: f32,
    pub env_scale: f32,
    pub env_texel_angle: f32,
    pub env_rotation: [f32; 2],
    /// Tiles per image row (`Tiles`).
    pub tiles_x: u32,
    pub spectral_count: u32,
    pub lut_size: [u32; 2],
    pub lut_axes: [u32; 2],
    pub lut_thickness_nm: [f32; 2],
    pub lut_cos: [f32; 2],
    /// The full pyramid's index of the first level uploaded (`EnvMap::first_level`).
    pub env_first_level: f32,
    /// Aligns `lut_band_size` as WGSL does.
    pub _pad: u32,
    /// The band tables' samples (`Prepared::band_table_size`).
    pub lut_band_size: [u32; 2],
    /// Their thickness range (`bands::BandTables::spec_for`).
    pub band_thickness_nm: [f32; 2],
    /// Aligns `band_colours` as WGSL does.
    pub _pad_bands: [u32; 2],
    /// m_b of runtime/MODEL.md Eq. M8, one column (padded to 16 bytes) a band.
    pub band_colours: [[f32; 4]; SPECTRAL_BANDS],
}

/// `BvhNode::bubble` of an inner node.
pub const NO_BUBBLE: u32 = u32::MAX;

/// One box of the bubble hierarchy (WGSL `BvhNode`, built by `bvh::Bvh`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    pub lo: [f32; 3],
    pub skip: u32,
    pub hi: [f32; 3],
    /// The bubble of a leaf, or `NO_BUBBLE`.
    pub bubble: u32,
}

/// One wavelength sample of the spectral path (WGSL `SpectralSample`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct SpectralSampleData {
    pub lambda_nm: f32,
    pub bin_nm: f32,
    pub _pad: [f32; 2],
    pub rgb_weight: [f32; 4],
}

impl SpectralSampleData {
    /// The shader's wavelength samples of a spectral sum; one unused entry where there are
    /// none, as a storage binding cannot be empty.
    pub fn of(samples: &[SpectralSample]) -> Vec<SpectralSampleData> {
        if samples.is_empty() {
            return vec![SpectralSampleData::zeroed()];
        }
        samples
            .iter()
            .map(|s| SpectralSampleData {
                lambda_nm: s.lambda_nm as f32,
                bin_nm: s.bin_nm as f32,
                _pad: [0.0; 2],
                rgb_weight: s.rgb_weight.as_vec3().extend(0.0).to_array(),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};
    use wgpu::naga;

    /// (size, member offsets by name) of a struct in the shader, as naga lays it out.
    fn shader_layout(name: &str) -> (u32, Vec<(String, u32)>) {
        let module = naga::front::wgsl::parse_str(crate::gpu::SHADER_SOURCE).expect("the shader parses");
        let (_, ty) =
            module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).expect("struct exists");
        match &ty.inner {
            naga::TypeInner::Struct { members, span } => {
                (*span, members.iter().map(|m| (m.name.clone().unwrap(), m.offset)).collect())
            }
            _ => panic!("{name} is not a struct"),
        }
    }

    macro_rules! offsets {
        ($t:ty: $($field:ident),*) => { vec![$((stringify!($field).to_string(), offset_of!($t, $field) as u32)),*] };
    }

    #[test]
    fn params_match_the_shader() {
        let (size, members) = shader_layout("Params");
        assert_eq!(size as usize, size_of::<Params>());
        let mut rust = offsets!(Params: origin, tan_half_fov_y, forward, aspect, right, pixel_angle, up, time, width,
            height, samples, aov, node_count, env_max_level, env_scale, env_texel_angle, env_rotation,
            tiles_x, spectral_count, lut_size, lut_axes, lut_thickness_nm, lut_cos, env_first_level);
        rust.push(("pad0".to_string(), offset_of!(Params, _pad) as u32));
        rust.extend(offsets!(Params: lut_band_size, band_thickness_nm));
        rust.push(("pad1".to_string(), offset_of!(Params, _pad_bands) as u32));
        rust.extend(offsets!(Params: band_colours));
        assert_eq!(members, rust);
    }

    #[test]
    fn bubbles_match_the_shader() {
        let (size, members) = shader_layout("Bubble");
        assert_eq!(size as usize, size_of::<BubbleData>());
        let mut rust = offsets!(BubbleData: center, radius, thickness_min_nm, thickness_max_nm, noise_scale,
            noise_octaves, noise_speed, drainage, seed, film_layer, film_ior);
        let pad = offset_of!(BubbleData, _pad) as u32;
        rust.extend((0..3).map(|i| (format!("pad{i}"), pad + 4 * i)));
        assert_eq!(members, rust);
    }

    /// The value of the WGSL `const NAME: u32`.
    fn shader_u32(module: &naga::Module, name: &str) -> u32 {
        match shader_literal(module, name) {
            naga::Literal::U32(v) => v,
            other => panic!("{name} is {other:?}, not a u32"),
        }
    }

    #[test]
    fn shader_codes_match_the_rust_enums() {
        use crate::film::FilmMethod;
        use crate::frame::Aov;
        use thinfilm_bake::lut::Axis;
        let module = naga::front::wgsl::parse_str(crate::gpu::SHADER_SOURCE).expect("the shader parses");
        let code = |name| shader_u32(&module, name);
        assert_eq!(code("FILM_LUT"), FilmMethod::Lut.code());
        assert_eq!(code("FILM_SPECTRAL"), FilmMethod::Spectral(None).code());
        assert_eq!(code("FILM_SPECTRAL"), FilmMethod::Rgb3.code());
        assert_eq!(code("FILM_CONSTANT"), FilmMethod::None.code());
        assert_eq!(code("FILM_BELCOUR"), FilmMethod::Belcour.code());
        assert_eq!(code("AOV_BEAUTY"), Aov::Beauty.code());
        assert_eq!(code("AOV_THICKNESS"), Aov::Thickness.code());
        assert_eq!(code("AOV_REFLECTANCE"), Aov::Reflectance.code());
        assert_eq!(code("LUT_AXIS_LINEAR"), Axis::Linear.code());
        assert_eq!(code("LUT_AXIS_SQRT"), Axis::Sqrt.code());
    }

    /// The literal a WGSL `const` or `override` named `name` starts as.
    fn shader_literal(module: &naga::Module, name: &str) -> naga::Literal {
        let init = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .map(|(_, c)| c.init)
            .or_else(|| {
                module
                    .overrides
                    .iter()
                    .find(|(_, o)| o.name.as_deref() == Some(name))
                    .and_then(|(_, o)| o.init)
            })
            .unwrap_or_else(|| panic!("the shader declares {name} with a value"));
        match module.global_expressions[init] {
            naga::Expression::Literal(literal) => literal,
            ref other => panic!("{name} is {other:?}, not a literal"),
        }
    }

    #[test]
    fn shader_transport_constants_match_the_rust_ones() {
        use crate::trace::{Transport, MAX_CROSSINGS, ONWARD_CUT, REFLECTED_CUT};
        use naga::Literal;
        let module = naga::front::wgsl::parse_str(crate::gpu::SHADER_SOURCE).expect("the shader parses");
        let literal = |name| shader_literal(&module, name);
        assert_eq!(literal("MAX_CROSSINGS"), Literal::U32(MAX_CROSSINGS));
        assert_eq!(literal("REFLECTED_CUT"), Literal::F32(REFLECTED_CUT));
        assert_eq!(literal("ONWARD_CUT"), Literal::F32(ONWARD_CUT));
        assert_eq!(literal("POLARISED"), Literal::Bool(Transport::DEFAULT.polarised));
        assert_eq!(literal("DIAGONAL"), Literal::Bool(Transport::DEFAULT.diagonal));
        assert_eq!(literal("REFLECTED_BOUNCES"), Literal::U32(Transport::DEFAULT.reflected_bounces));
        assert_eq!(literal("CHORD_REST"), Literal::Bool(Transport::DEFAULT.chord_rest));
        assert_eq!(literal("CHORD_EXITS"), Literal::U32(crate::trace::CHORD_EXITS));
        assert_eq!(literal("ONWARD_REFLECTIONS"), Literal::Bool(Transport::DEFAULT.onward_reflections));
        assert_eq!(literal("ONWARD_RAYS"), Literal::U32(crate::trace::ONWARD_RAYS));
        assert_eq!(literal("SPECTRAL_BANDS"), Literal::Bool(Transport::DEFAULT.bands));
    }

    #[test]
    fn the_onward_slots_are_onward_rays() {
        let module = naga::front::wgsl::parse_str(crate::gpu::SHADER_SOURCE).expect("the shader parses");
        let named = |name: &str| {
            module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).map(|(h, t)| (h, &t.inner))
        };
        let (ray, _) = named("Ray").expect("the shader declares Ray");
        let Some((_, naga::TypeInner::Struct { members, .. })) = named("Onward") else {
            panic!("the shader declares the struct Onward")
        };
        let slots = members.iter().filter(|m| m.ty == ray).count();
        assert_eq!(slots as u32, crate::trace::ONWARD_RAYS);
    }

    #[test]
    fn shader_film_constants_match_the_f64_core() {
        use naga::Literal;
        let module = naga::front::wgsl::parse_str(crate::gpu::SHADER_SOURCE).expect("the shader parses");
        let literal = |name| shader_literal(&module, name);
        assert_eq!(
            literal("LUT_THIN_FILM_OPTICAL_NM"),
            Literal::F32(thinfilm_bake::thin_film::THIN_FILM_OPTICAL_NM)
        );
        assert_eq!(
            literal("FILM_TAYLOR_TOLERANCE"),
            Literal::F32(thinfilm_bake::airy::TAYLOR_TOLERANCE as f32)
        );
        assert_eq!(
            literal("FILM_SERIES_MAX_WIDTH"),
            Literal::F32(thinfilm_bake::airy::SERIES_MAX_WIDTH as f32)
        );
    }

    #[test]
    fn bvh_nodes_match_the_shader() {
        let (size, members) = shader_layout("BvhNode");
        assert_eq!(size as usize, size_of::<BvhNode>());
        assert_eq!(members, offsets!(BvhNode: lo, skip, hi, bubble));
    }

    #[test]
    fn spectral_samples_match_the_shader() {
        let (size, members) = shader_layout("SpectralSample");
        assert_eq!(size as usize, size_of::<SpectralSampleData>());
        let mut rust = offsets!(SpectralSampleData: lambda_nm, bin_nm, rgb_weight);
        rust.insert(2, ("pad".to_string(), offset_of!(SpectralSampleData, _pad) as u32));
        assert_eq!(members, rust);
    }
}
