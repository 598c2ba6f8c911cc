//! The HDR environment probe that lights and is reflected by the bubble, prefiltered into a mip
//! pyramid so that blurry reflections (wide pixel footprints) read a pre-averaged level instead of
//! aliasing.
//!
//! Everything the renderer sees is an equirectangular (lat-long) map: +Y up, -Z (the default view
//! direction) in the centre column, row 0 at the zenith. Texels are stored exactly as the GPU's
//! `Rgba16Float` texture will hold them, and [`EnvMap::sample`] emulates `textureSampleLevel`, so
//! the CPU reference path and the GPU read the same radiance. `shaders/env.wgsl` holds the twins of
//! the lookup functions.

//!
//! One job a file: `source` (what the scene or `--env` names), `decode` (reading and checking
//! files), `angular` (light probes resampled to lat-long), `sky` (the procedural sky), `pyramid`
//! (the half-float mip pyramid), `convert` (into the working primaries) and `sample` (lookups exactly as the GPU's sampler makes them).

mod angular;
mod convert;
mod decode;
mod pyramid;
mod sample;
mod sky;
mod source;

pub use sample::{dir_to_uv, uv_to_dir};
pub use sky::SKY_SUN_DIRECTION;
pub use source::{EnvOptions, EnvSource, Mapping};

use angular::angular_to_equirect;
pub use convert::into_primaries;
use convert::source_primaries;
use decode::{city_level, read_file};
use glam::Vec2;
use sky::sky_level;
use source::{validate_color, validate_options};
use std::path::PathBuf;

/// Larger images are almost certainly corrupt headers, and would need gigabytes of texels.
pub const MAX_SIZE: usize = 16384;

/// Negatives down to this fraction of the image's peak are lossy-compression ringing (the city
/// test map dips to -0.7% of its peak), not a wrong file (a signed image dips by as much as it
/// rises).
pub const NEGATIVE_TOLERANCE: f32 = 0.1;

/// The prefiltered environment, ready to upload as one mip-mapped `Rgba16Float` texture.
#[derive(Debug, Clone)]
pub struct EnvMap {
    /// Mip levels with WebGPU's sizes (`max(1, size >> n)`), so they upload level for level.
    pub levels: Vec<EnvLevel>,
    /// Texels are stored divided by this (headroom for half floats, times the intensity), so
    /// radiance = texel * scale on both paths.
    pub scale: f32,
    /// cos and sin of the rotation: the shader gets these rather than the angle, so both paths
    /// rotate with identical numbers (see `env_rotate`).
    pub rotation_cos_sin: Vec2,
    /// The full pyramid's index of `levels[0]`: more than 0 once [`EnvMap::keep_levels_for`] has
    /// dropped levels no footprint reads. Lookups keep the full pyramid's numbering.
    pub first_level: usize,
    /// The angle one texel of the full pyramid's level 0 spans.
    texel_angle: f32,
}

/// One mip level, laid out as the texture upload wants it.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvLevel {
    /// Texels along u (longitude).
    pub width: usize,
    /// Texels along v (latitude).
    pub height: usize,
    /// Row-major, row 0 at the zenith (v = 0); values already rounded to half precision; alpha 1.
    pub texels: Vec<[f32; 4]>,
}

/// Why an environment could not be used; file errors name the file, so a typo is obvious.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    #[error("environment file {path}: not found")]
    Missing { path: PathBuf },
    #[error("environment file {path}: cannot read: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("environment file {path}: file is empty (0 bytes)")]
    Empty { path: PathBuf },
    #[error(
        "environment file {path}: unsupported extension {extension:?}; expected .exr (OpenEXR) or .hdr (Radiance RGBE)"
    )]
    UnsupportedExtension { path: PathBuf, extension: String },
    #[error("environment file {path}: not a decodable {format} file (truncated or corrupt?): {message}")]
    Decode { path: PathBuf, format: &'static str, message: String },
    #[error("environment file {path}: no layer has R, G and B channels (channels found: {found})")]
    NoColour { path: PathBuf, found: String },
    #[error("environment file {path}: image has zero size ({width}x{height})")]
    ZeroSize { path: PathBuf, width: usize, height: usize },
    #[error(
        "environment file {path}: image is {width}x{height}, larger than the limit of {MAX_SIZE} texels per side"
    )]
    TooLarge { path: PathBuf, width: usize, height: usize },
    #[error("environment file {path}: texel ({x}, {y}) is not finite ({value})")]
    NonFinite { path: PathBuf, x: usize, y: usize, value: f32 },
    #[error(
        "environment file {path}: texel ({x}, {y}) has negative radiance {value}, beyond compression noise for a peak of {peak}; environments must be non-negative"
    )]
    Negative { path: PathBuf, x: usize, y: usize, value: f32, peak: f32 },
    #[error("environment file {path}: an angular light probe must be square, but it is {width}x{height}")]
    NotSquare { path: PathBuf, width: usize, height: usize },
    #[error("invalid environment source {spec:?}: {reason}")]
    BadSpec { spec: String, reason: String },
    #[error("invalid environment mapping {spec:?}: expected \"equirect\" or \"angular\"")]
    BadMapping { spec: String },
    #[error("invalid environment option {name} = {value}: {reason}")]
    BadOption { name: &'static str, value: f32, reason: &'static str },
}

/// Decodes, validates and prefilters an environment, once, before rendering starts. The last
/// built-in one (city, sky or a colour: a function of the source and the options alone) is kept:
/// the start-up self-check prefilters the city map, and the built-in scene's render then takes the
/// same pyramid instead of filtering it again. A file is read every time (it may change).
pub fn load(source: &EnvSource, options: &EnvOptions) -> Result<EnvMap, EnvError> {
    validate_options(options)?;
    if matches!(source, EnvSource::File { .. }) {
        return prefiltered(source, options);
    }
    type Last = Option<(EnvSource, EnvOptions, EnvMap)>;
    static LAST: std::sync::Mutex<Last> = std::sync::Mutex::new(None);
    // Not held while filtering, so that loads on other threads do not wait on this one.
    let last = || LAST.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((_, _, env)) = last().as_ref().filter(|(s, o, _)| s == source && o == options) {
        return Ok(env.clone());
    }
    let env = prefiltered(source, options)?;
    *last() = Some((source.clone(), *options, env.clone()));
    Ok(env)
}

/// `load` without keeping anything.
fn prefiltered(source: &EnvSource, options: &EnvOptions) -> Result<EnvMap, EnvError> {
    let base = match source {
        EnvSource::City => city_level(),
        EnvSource::Sky => sky_level(),
        EnvSource::Color(color) => {
            let color = validate_color(*color).map_err(|reason| EnvError::BadSpec {
                spec: format!("color:{},{},{}", color[0], color[1], color[2]),
                reason,
            })?;
            EnvLevel { width: 1, height: 1, texels: vec![[color[0], color[1], color[2], 1.0]] }
        }
        EnvSource::File { path, mapping } => {
            let image = read_file(path)?;
            match mapping {
                Mapping::Equirect => image,
                Mapping::Angular => angular_to_equirect(path, &image)?,
            }
        }
    };
    let base = into_primaries(base, source_primaries(source, options), options.working_primaries);
    Ok(EnvMap::from_base_level(base, options))
}

#[cfg(test)]
mod tests;
