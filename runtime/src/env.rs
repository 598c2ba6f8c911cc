//! The HDR environment probe that lights and is reflected by the bubble, prefiltered into a mip
//! pyramid so that blurry reflections (wide pixel footprints) read a pre-averaged level instead of
//! aliasing.
//!
//! Everything the renderer sees is an equirectangular (lat-long) map: +Y up, -Z (the default view
//! direction) in the centre column, row 0 at the zenith. Texels are stored exactly as the GPU's
//! `Rgba16Float` texture will hold them, and [`EnvMap::sample`] emulates `textureSampleLevel`, so
//! the CPU reference path and the GPU read the same radiance. `shaders/env.wgsl` holds the twins of
//! the lookup functions.

use std::f32::consts::{PI, TAU};
use std::fs::File;
use std::io::{BufReader, ErrorKind};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use glam::{Vec2, Vec3};
use half::f16;
use image::codecs::hdr::HdrDecoder;
use image::ImageDecoder;
use rayon::prelude::*;

/// Larger images are almost certainly corrupt headers, and would need gigabytes of texels.
pub const MAX_SIZE: usize = 16384;

/// Negatives down to this fraction of the image's peak are lossy-compression ringing (the city
/// test map dips to -0.7% of its peak), not a wrong file (a signed image dips by as much as it
/// rises).
pub const NEGATIVE_TOLERANCE: f32 = 0.1;

/// Half floats overflow at 65504; keeping the peak at 2^15 leaves headroom for filtering and
/// rounding while still using the full exponent range.
const HALF_HEADROOM: f32 = 32768.0;

/// The built-in sky's sun: 35 degrees up, 30 degrees to the right (+X) of the default view (-Z),
/// so it lights the bubble from above and to the side and is visible in its reflection.
pub const SKY_SUN_DIRECTION: Vec3 = Vec3::new(0.409_576_02, 0.573_576_4, -0.709_406_5);

const SKY_WIDTH: usize = 1024;
const SKY_HEIGHT: usize = 512;

/// How the file's pixels map to directions; light probes come in both layouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mapping {
    /// Latitude-longitude, the renderer's native layout.
    Equirect,
    /// Debevec's angular map ("light probe"): square, centre = +Z, edge circle = -Z, up = +Y.
    Angular,
}

impl FromStr for Mapping {
    type Err = EnvError;

    fn from_str(spec: &str) -> Result<Self, Self::Err> {
        match spec {
            "equirect" => Ok(Mapping::Equirect),
            "angular" => Ok(Mapping::Angular),
            _ => Err(EnvError::BadMapping { spec: spec.to_owned() }),
        }
    }
}

/// Where the environment comes from; the built-in ones let renders and tests run without files.
#[derive(Debug, Clone, PartialEq)]
pub enum EnvSource {
    /// The procedural daytime sky with a sun (see [`SKY_SUN_DIRECTION`]).
    Sky,
    /// Uniform radiance, for furnace tests and neutral lighting.
    Color([f32; 3]),
    /// An OpenEXR (`.exr`) or Radiance (`.hdr`) file.
    File { path: PathBuf, mapping: Mapping },
}

impl FromStr for EnvSource {
    type Err = EnvError;

    /// `sky`, `color:R,G,B`, or else a path to an equirect file (write `./sky` for a file so named).
    fn from_str(spec: &str) -> Result<Self, Self::Err> {
        if spec == "sky" {
            return Ok(EnvSource::Sky);
        }
        match spec.strip_prefix("color:") {
            Some(components) => parse_color(components)
                .map(EnvSource::Color)
                .map_err(|reason| EnvError::BadSpec { spec: spec.to_owned(), reason }),
            None => Ok(EnvSource::File { path: PathBuf::from(spec), mapping: Mapping::Equirect }),
        }
    }
}

/// Artistic controls that must apply identically on the CPU and GPU paths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvOptions {
    /// Turns the environment about +Y; positive angles move the map's centre column from -Z
    /// toward +X (at 90 degrees, looking along +X shows what was at -Z).
    pub rotation_deg: f32,
    /// Multiplies all radiance, to match an HDR file's arbitrary units to the scene.
    pub intensity: f32,
}

impl Default for EnvOptions {
    fn default() -> Self {
        EnvOptions { rotation_deg: 0.0, intensity: 1.0 }
    }
}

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

/// The lat-long mapping shared by every lookup; twin of `env_dir_to_uv` in `shaders/env.wgsl`.
pub fn dir_to_uv(dir: Vec3) -> Vec2 {
    let u = 0.5 + dir.x.atan2(-dir.z) / (2.0 * PI);
    let v = dir.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u, v)
}

/// Inverse of [`dir_to_uv`], for generating and resampling maps texel by texel.
pub fn uv_to_dir(uv: Vec2) -> Vec3 {
    let phi = (uv.x - 0.5) * TAU;
    let (sin_theta, cos_theta) = (uv.y * PI).sin_cos();
    Vec3::new(phi.sin() * sin_theta, cos_theta, -phi.cos() * sin_theta)
}

/// Decodes, validates and prefilters an environment, once, before rendering starts.
pub fn load(source: &EnvSource, options: &EnvOptions) -> Result<EnvMap, EnvError> {
    validate_options(options)?;
    let base = match source {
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
    Ok(EnvMap::from_base_level(base, options))
}

impl EnvMap {
    /// Builds the half-float pyramid from full-precision level-0 radiance.
    pub fn from_base_level(mut base: EnvLevel, options: &EnvOptions) -> EnvMap {
        let peak = base.texels.iter().flat_map(|texel| texel[..3].iter().copied()).fold(0.0_f32, f32::max);
        let headroom = if peak > HALF_HEADROOM { peak / HALF_HEADROOM } else { 1.0 };
        for texel in &mut base.texels {
            for channel in &mut texel[..3] {
                *channel /= headroom;
            }
        }

        let mut levels = vec![base];
        while let Some(finest) = levels.last().filter(|level| level.width > 1 || level.height > 1) {
            let coarser = downsample(finest);
            levels.push(coarser);
        }
        // Round after filtering, exactly once, because the GPU stores each uploaded level in half.
        for level in &mut levels {
            for texel in &mut level.texels {
                for channel in texel.iter_mut() {
                    *channel = f16::from_f32(*channel).to_f32();
                }
            }
        }

        let (sin, cos) = options.rotation_deg.to_radians().sin_cos();
        let texel_angle = TAU / levels[0].width as f32;
        EnvMap {
            levels,
            scale: headroom * options.intensity,
            rotation_cos_sin: Vec2::new(cos, sin),
            first_level: 0,
            texel_angle,
        }
    }

    /// Drops the levels finer than a lookup of `footprint` radians reads. No lookup is finer than
    /// a pixel, so a map with more texels than the image has pixels across the view need not be
    /// uploaded (or held) at full size. Every lookup samples exactly what it did before.
    pub fn keep_levels_for(&mut self, footprint: f32) {
        let finest = (footprint / self.texel_angle).log2().floor().max(0.0) as usize;
        let drop = finest.saturating_sub(self.first_level).min(self.levels.len() - 1);
        self.levels.drain(..drop);
        self.first_level += drop;
    }

    /// The full pyramid's index of the coarsest level held.
    pub fn max_level(&self) -> usize {
        self.first_level + self.levels.len() - 1
    }

    /// The CPU twin of `env_sample` (trilinear `textureSampleLevel`, U repeats, V clamps), so the
    /// reference path sees the GPU's radiance.
    pub fn sample(&self, dir: Vec3, level: f32) -> Vec3 {
        let uv = dir_to_uv(self.rotate(dir));
        // Exact for every level the clamp lets through: the first level is a small integer, and
        // so is a multiple of the level's last place.
        let first = self.first_level as f32;
        let level = level.clamp(first, self.max_level() as f32) - first;
        let lower = level.floor();
        let fraction = level - lower;
        let fine = bilinear(&self.levels[lower as usize], uv);
        let filtered = if fraction > 0.0 {
            let coarse = bilinear(&self.levels[lower as usize + 1], uv);
            lerp(fine, coarse, fraction)
        } else {
            fine
        };
        filtered * self.scale
    }

    /// The angle one texel of the full pyramid's level 0 spans, so a footprint angle converts to
    /// a level as `log2(footprint / texel_angle)`.
    pub fn texel_angle(&self) -> f32 {
        self.texel_angle
    }

    /// Every lookup goes through this, so the rotation is defined in one place; twin of
    /// `env_rotate`.
    pub fn rotate(&self, dir: Vec3) -> Vec3 {
        let Vec2 { x: cos, y: sin } = self.rotation_cos_sin;
        Vec3::new(cos * dir.x + sin * dir.z, dir.y, -sin * dir.x + cos * dir.z)
    }
}

/// Bilinear filtering at texel centres as a WebGPU sampler does it, minus its fixed-point weights.
fn bilinear(level: &EnvLevel, uv: Vec2) -> Vec3 {
    let x = uv.x * level.width as f32 - 0.5;
    let y = uv.y * level.height as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let column = |offset: isize| (x0 as isize + offset).rem_euclid(level.width as isize) as usize;
    let row = |offset: isize| (y0 as isize + offset).clamp(0, level.height as isize - 1) as usize;
    let texel = |column: usize, row: usize| Vec3::from_slice(&level.texels[row * level.width + column]);
    let top = lerp(texel(column(0), row(0)), texel(column(1), row(0)), fx);
    let bottom = lerp(texel(column(0), row(1)), texel(column(1), row(1)), fx);
    lerp(top, bottom, fy)
}

/// In this form equal endpoints give exactly themselves, so uniform maps sample exactly.
fn lerp(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    a + (b - a) * t
}

/// Area-weighted box filter to WebGPU's next mip size (`max(1, size / 2)`): a 2x2 average for even
/// sizes; for odd ones each coarse texel covers a fractional span (2.5 texels for 5 -> 2), so no
/// texel is dropped and the mean is preserved.
fn downsample(fine: &EnvLevel) -> EnvLevel {
    let width = (fine.width / 2).max(1);
    let height = (fine.height / 2).max(1);
    let column_taps = box_taps(fine.width, width);
    let row_taps = box_taps(fine.height, height);

    let mut narrowed = vec![[0.0_f32; 4]; width * fine.height];
    narrowed.par_chunks_mut(width).zip(fine.texels.par_chunks(fine.width)).for_each(
        |(narrow_row, fine_row)| {
            for (texel, taps) in narrow_row.iter_mut().zip(&column_taps) {
                *texel = weighted_sum(taps.iter().map(|&(x, weight)| (fine_row[x], weight)));
            }
        },
    );

    let mut texels = vec![[0.0_f32; 4]; width * height];
    texels.par_chunks_mut(width).zip(&row_taps).for_each(|(coarse_row, taps)| {
        for (x, texel) in coarse_row.iter_mut().enumerate() {
            *texel = weighted_sum(taps.iter().map(|&(y, weight)| (narrowed[y * width + x], weight)));
        }
    });
    EnvLevel { width, height, texels }
}

/// For each coarse texel along one axis, the fine texels it overlaps and the fraction of it each
/// covers.
fn box_taps(fine: usize, coarse: usize) -> Vec<Vec<(usize, f32)>> {
    let ratio = fine as f64 / coarse as f64;
    (0..coarse)
        .map(|i| {
            let (start, end) = (i as f64 * ratio, (i + 1) as f64 * ratio);
            (start.floor() as usize..(end.ceil() as usize).min(fine))
                .map(|j| {
                    let overlap = end.min(j as f64 + 1.0) - start.max(j as f64);
                    (j, (overlap / ratio) as f32)
                })
                .filter(|&(_, weight)| weight > 0.0)
                .collect()
        })
        .collect()
}

fn weighted_sum(taps: impl Iterator<Item = ([f32; 4], f32)>) -> [f32; 4] {
    taps.fold([0.0; 4], |mut sum, (texel, weight)| {
        for (total, value) in sum.iter_mut().zip(texel) {
            *total += value * weight;
        }
        sum
    })
}

fn validate_options(options: &EnvOptions) -> Result<(), EnvError> {
    if !options.rotation_deg.is_finite() {
        return Err(EnvError::BadOption {
            name: "rotation_deg",
            value: options.rotation_deg,
            reason: "must be finite",
        });
    }
    if !(options.intensity.is_finite() && options.intensity >= 0.0) {
        return Err(EnvError::BadOption {
            name: "intensity",
            value: options.intensity,
            reason: "must be finite and non-negative",
        });
    }
    Ok(())
}

fn parse_color(components: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = components.split(',').map(str::trim).collect();
    let [r, g, b] = parts.as_slice() else {
        return Err(format!("expected three comma-separated components R,G,B, got {}", parts.len()));
    };
    let parse = |part: &str| {
        part.parse::<f32>().map_err(|error| format!("component {part:?} is not a number ({error})"))
    };
    validate_color([parse(r)?, parse(g)?, parse(b)?])
}

fn validate_color(color: [f32; 3]) -> Result<[f32; 3], String> {
    if color.iter().any(|c| !c.is_finite()) {
        Err("components must be finite".to_owned())
    } else if color.iter().any(|&c| c < 0.0) {
        Err("components must be non-negative (they are radiance)".to_owned())
    } else {
        Ok(color)
    }
}

fn read_file(path: &Path) -> Result<EnvLevel, EnvError> {
    let extension =
        path.extension().map(|extension| extension.to_string_lossy().to_lowercase()).unwrap_or_default();
    if extension != "exr" && extension != "hdr" {
        return Err(EnvError::UnsupportedExtension { path: path.to_owned(), extension });
    }
    let metadata = std::fs::metadata(path).map_err(|source| match source.kind() {
        ErrorKind::NotFound => EnvError::Missing { path: path.to_owned() },
        _ => EnvError::Io { path: path.to_owned(), source },
    })?;
    if metadata.len() == 0 {
        return Err(EnvError::Empty { path: path.to_owned() });
    }
    let mut image = if extension == "exr" { read_exr(path)? } else { read_hdr(path)? };
    check_size(path, image.width, image.height)?;
    sanitize_radiance(path, &mut image)?;
    Ok(image)
}

fn read_exr(path: &Path) -> Result<EnvLevel, EnvError> {
    let decode_error = |error: exr::error::Error| EnvError::Decode {
        path: path.to_owned(),
        format: "OpenEXR",
        message: error.to_string(),
    };
    // The size comes from the header first so that an absurd one is refused before allocating.
    let metadata = exr::meta::MetaData::read_from_file(path, false).map_err(decode_error)?;
    let rgb_layer = metadata.headers.iter().find(|header| {
        ["R", "G", "B"].iter().all(|name| header.channels.list.iter().any(|channel| channel.name.eq(name)))
    });
    let Some(header) = rgb_layer else {
        let names: Vec<String> = metadata
            .headers
            .iter()
            .flat_map(|h| h.channels.list.iter().map(|c| c.name.to_string()))
            .collect();
        return Err(EnvError::NoColour { path: path.to_owned(), found: names.join(", ") });
    };
    check_size(path, header.layer_size.width(), header.layer_size.height())?;
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |resolution, _| EnvLevel {
            width: resolution.width(),
            height: resolution.height(),
            texels: vec![[0.0, 0.0, 0.0, 1.0]; resolution.area()],
        },
        // Alpha means nothing for an environment, so it is ignored rather than validated.
        |level: &mut EnvLevel, position, (r, g, b, _alpha): (f32, f32, f32, f32)| {
            let index = position.y() * level.width + position.x();
            level.texels[index] = [r, g, b, 1.0];
        },
    )
    .map_err(decode_error)?;
    Ok(image.layer_data.channel_data.pixels)
}

fn read_hdr(path: &Path) -> Result<EnvLevel, EnvError> {
    let decode_error = |error: image::ImageError| EnvError::Decode {
        path: path.to_owned(),
        format: "Radiance HDR",
        message: error.to_string(),
    };
    let file = File::open(path).map_err(|source| EnvError::Io { path: path.to_owned(), source })?;
    let decoder = HdrDecoder::new(BufReader::new(file)).map_err(decode_error)?;
    let (width, height) = decoder.dimensions();
    check_size(path, width as usize, height as usize)?;
    let image = image::DynamicImage::from_decoder(decoder).map_err(decode_error)?.into_rgb32f();
    Ok(EnvLevel {
        width: width as usize,
        height: height as usize,
        texels: image.pixels().map(|p| [p[0], p[1], p[2], 1.0]).collect(),
    })
}

fn check_size(path: &Path, width: usize, height: usize) -> Result<(), EnvError> {
    if width == 0 || height == 0 {
        Err(EnvError::ZeroSize { path: path.to_owned(), width, height })
    } else if width > MAX_SIZE || height > MAX_SIZE {
        Err(EnvError::TooLarge { path: path.to_owned(), width, height })
    } else {
        Ok(())
    }
}

/// NaN, infinity or real negative radiance would poison every mip level above them, so they are
/// refused at the texel that carries them. Lossy codecs (DWAA/DWAB, as in both test maps) ring
/// slightly below zero next to bright edges, though; negatives within [`NEGATIVE_TOLERANCE`] of
/// the peak are that noise and are clamped to zero instead.
fn sanitize_radiance(path: &Path, image: &mut EnvLevel) -> Result<(), EnvError> {
    let position = |index: usize| (index % image.width, index / image.width);
    let mut peak = 0.0_f32;
    for (index, texel) in image.texels.iter().enumerate() {
        for &value in &texel[..3] {
            if !value.is_finite() {
                let (x, y) = position(index);
                return Err(EnvError::NonFinite { path: path.to_owned(), x, y, value });
            }
            peak = peak.max(value);
        }
    }
    let floor = -NEGATIVE_TOLERANCE * peak;
    if let Some((index, value)) = image.texels.iter().enumerate().find_map(|(index, texel)| {
        texel[..3].iter().find(|&&value| value < floor).map(|&value| (index, value))
    }) {
        let (x, y) = position(index);
        return Err(EnvError::Negative { path: path.to_owned(), x, y, value, peak });
    }
    for texel in &mut image.texels {
        for value in &mut texel[..3] {
            *value = value.max(0.0);
        }
    }
    Ok(())
}

/// Where a direction lies in Debevec's angular map, as in Radiance's `angmap.cal`: image
/// coordinates p in [-1, 1]^2 (+x right, +y up) with |p| = theta / pi, theta the angle from +Z, and
/// p pointing along the direction's (x, y). So the centre is +Z (back toward the camera that
/// photographed the mirror ball) and the edge circle is -Z (the way that camera looked): the
/// default -Z view sees what the photographer saw behind the ball, the right way round. `atan2`
/// keeps it defined at both poles.
fn dir_to_angular_probe(dir: Vec3) -> Vec2 {
    let theta = dir.x.hypot(dir.y).atan2(dir.z);
    let phi = dir.y.atan2(dir.x);
    theta / PI * Vec2::new(phi.cos(), phi.sin())
}

/// Resamples an angular probe into a 2N x N equirect map, so the renderer needs only one layout.
fn angular_to_equirect(path: &Path, probe: &EnvLevel) -> Result<EnvLevel, EnvError> {
    if probe.width != probe.height {
        return Err(EnvError::NotSquare { path: path.to_owned(), width: probe.width, height: probe.height });
    }
    let size = probe.width;
    let (width, height) = (2 * size, size);
    let mut texels = vec![[0.0_f32; 4]; width * height];
    texels.par_chunks_mut(width).enumerate().for_each(|(row, texels)| {
        for (column, texel) in texels.iter_mut().enumerate() {
            let uv = Vec2::new((column as f32 + 0.5) / width as f32, (row as f32 + 0.5) / height as f32);
            let p = dir_to_angular_probe(uv_to_dir(uv));
            let radiance = bilinear_clamped(probe, Vec2::new(p.x + 1.0, 1.0 - p.y) * 0.5);
            *texel = [radiance.x, radiance.y, radiance.z, 1.0];
        }
    });
    Ok(EnvLevel { width, height, texels })
}

/// Bilinear filtering with both axes clamped: a probe, unlike a lat-long map, does not wrap.
fn bilinear_clamped(image: &EnvLevel, uv: Vec2) -> Vec3 {
    let x = (uv.x * image.width as f32 - 0.5).clamp(0.0, (image.width - 1) as f32);
    let y = (uv.y * image.height as f32 - 0.5).clamp(0.0, (image.height - 1) as f32);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(image.width - 1), (y0 + 1).min(image.height - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let texel = |x: usize, y: usize| Vec3::from_slice(&image.texels[y * image.width + x]);
    let top = lerp(texel(x0, y0), texel(x1, y0), fx);
    let bottom = lerp(texel(x0, y1), texel(x1, y1), fx);
    lerp(top, bottom, fy)
}

/// The built-in sky, so that renders without a file still have a horizon, a gradient and a sun to
/// reflect.
fn sky_level() -> EnvLevel {
    let mut texels = vec![[0.0_f32; 4]; SKY_WIDTH * SKY_HEIGHT];
    texels.par_chunks_mut(SKY_WIDTH).enumerate().for_each(|(row, texels)| {
        for (column, texel) in texels.iter_mut().enumerate() {
            let uv =
                Vec2::new((column as f32 + 0.5) / SKY_WIDTH as f32, (row as f32 + 0.5) / SKY_HEIGHT as f32);
            let radiance = sky_radiance(uv_to_dir(uv));
            *texel = [radiance.x, radiance.y, radiance.z, 1.0];
        }
    });
    EnvLevel { width: SKY_WIDTH, height: SKY_HEIGHT, texels }
}

/// A cheap analytic daytime sky: not physically exact, but with the dynamic range of one (sky of
/// order 1, sun 2e4), which is what makes reflections on a bubble read as real.
fn sky_radiance(dir: Vec3) -> Vec3 {
    const SUN_PEAK: f32 = 2.0e4;
    const SUN_RADIUS: f32 = 0.5 * PI / 180.0;
    const SUN_EDGE: f32 = 0.1 * PI / 180.0;
    let sun_tint = Vec3::new(1.0, 0.93, 0.83);

    let elevation = dir.y.max(0.0);
    let zenith = Vec3::new(0.10, 0.24, 0.70);
    let horizon = Vec3::new(0.70, 0.80, 0.95);
    let gradient = zenith.lerp(horizon, (1.0 - elevation).powi(3));
    let warm_band = Vec3::new(1.0, 0.72, 0.45) * 0.6 * (-elevation / 0.04).exp();
    let sun_angle = dir.dot(SKY_SUN_DIRECTION).clamp(-1.0, 1.0).acos();
    let glow = sun_tint * (4.0 * (-sun_angle / 0.05).exp() + 0.6 * (-sun_angle / 0.35).exp());
    let sky = gradient + warm_band + glow;

    let depth = (-dir.y).max(0.0);
    let ground = Vec3::new(0.27, 0.28, 0.19).lerp(Vec3::new(0.13, 0.14, 0.09), depth.sqrt());

    // A horizon about a degree wide, so the first mip levels do not alias a hard edge.
    let above = smoothstep(-0.01, 0.01, dir.y);
    let disc = smoothstep(SUN_RADIUS + SUN_EDGE, SUN_RADIUS - SUN_EDGE, sun_angle);
    let sun = sun_tint * SUN_PEAK * disc;
    ground.lerp(sky.max(sun), above)
}

fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CITY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/envmaps/city_512x256_half.exr");
    const FOREST: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/envmaps/forest_1024x512.exr");

    fn file(path: &Path, mapping: Mapping) -> EnvSource {
        EnvSource::File { path: path.to_owned(), mapping }
    }

    fn level(width: usize, height: usize, rgb: impl Fn(usize, usize) -> [f32; 3]) -> EnvLevel {
        let texels = (0..width * height)
            .map(|i| {
                let [r, g, b] = rgb(i % width, i / width);
                [r, g, b, 1.0]
            })
            .collect();
        EnvLevel { width, height, texels }
    }

    fn mean_radiance(map: &EnvMap) -> Vec3 {
        let base = &map.levels[0];
        let sum: Vec3 = base.texels.iter().map(|t| Vec3::from_slice(t)).sum();
        sum / base.texels.len() as f32 * map.scale
    }

    fn max_radiance(map: &EnvMap) -> f32 {
        let base = &map.levels[0];
        base.texels.iter().map(|t| Vec3::from_slice(t).max_element()).fold(0.0, f32::max) * map.scale
    }

    fn assert_close(actual: Vec3, expected: Vec3, relative: f32) {
        let error = (actual - expected).abs() / expected.abs();
        assert!(
            error.max_element() <= relative,
            "{actual} differs from {expected} by more than {relative} (relative {error})"
        );
    }

    fn load_error(source: &EnvSource) -> String {
        load(source, &EnvOptions::default()).expect_err("loading should fail").to_string()
    }

    fn write_exr(path: &Path, width: usize, height: usize, rgb: impl Fn(usize, usize) -> [f32; 3] + Sync) {
        exr::prelude::write_rgb_file(path, width, height, |x, y| {
            let [r, g, b] = rgb(x, y);
            (r, g, b)
        })
        .expect("writing a test EXR");
    }

    #[test]
    fn dir_to_uv_puts_minus_z_at_centre_up_at_top_and_plus_x_at_three_quarters() {
        assert_eq!(dir_to_uv(Vec3::NEG_Z), Vec2::new(0.5, 0.5));
        assert_eq!(dir_to_uv(Vec3::Y).y, 0.0);
        assert_eq!(dir_to_uv(Vec3::NEG_Y).y, 1.0);
        assert!((dir_to_uv(Vec3::X) - Vec2::new(0.75, 0.5)).abs().max_element() < 1e-6);
        assert!((dir_to_uv(Vec3::NEG_X) - Vec2::new(0.25, 0.5)).abs().max_element() < 1e-6);
    }

    #[test]
    fn uv_to_dir_inverts_dir_to_uv() {
        for uv in [Vec2::new(0.1, 0.2), Vec2::new(0.5, 0.5), Vec2::new(0.9, 0.7)] {
            let round_trip = dir_to_uv(uv_to_dir(uv));
            assert!((round_trip - uv).abs().max_element() < 1e-5, "{uv} -> {round_trip}");
        }
    }

    #[test]
    fn uniform_colour_samples_exactly_everywhere() {
        // Components representable in half, so the only rounding left would be a bug.
        let color = [0.25, 1.5, 3.0];
        let options = EnvOptions { rotation_deg: 33.0, intensity: 2.0 };
        let map = load(&EnvSource::Color(color), &options).unwrap();
        let expected = Vec3::from(color) * 2.0;
        for dir in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.3, 0.5, -0.8).normalize(), Vec3::Z] {
            for level in [0.0, 0.4, 3.0] {
                assert_eq!(map.sample(dir, level), expected, "dir {dir} level {level}");
            }
        }
        // Other colours come back as the half-float texture holds them.
        let map = load(&EnvSource::Color([0.3, 0.7, 1.1]), &EnvOptions::default()).unwrap();
        assert_close(map.sample(Vec3::Y, 0.0), Vec3::new(0.3, 0.7, 1.1), 1e-3);
    }

    #[test]
    fn pyramid_of_4x2_averages_2x2_blocks_and_tops_out_at_the_mean() {
        let values = [[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]];
        let base = level(4, 2, |x, y| [values[y][x], 2.0 * values[y][x], 0.0]);
        let map = EnvMap::from_base_level(base, &EnvOptions::default());
        let sizes: Vec<_> = map.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(4, 2), (2, 1), (1, 1)]);
        assert_eq!(map.levels[1].texels, [[3.5, 7.0, 0.0, 1.0], [5.5, 11.0, 0.0, 1.0]]);
        assert_eq!(map.levels[2].texels, [[4.5, 9.0, 0.0, 1.0]]);
    }

    #[test]
    fn pyramid_of_odd_sizes_uses_webgpu_mip_sizes_and_keeps_the_mean() {
        let base = level(5, 3, |x, y| [(x * 3 + y) as f32, 1.0, 0.0]);
        let mean = base.texels.iter().map(|t| t[0]).sum::<f32>() / 15.0;
        let map = EnvMap::from_base_level(base, &EnvOptions::default());
        let sizes: Vec<_> = map.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
        for level in &map.levels[1..] {
            let level_mean = level.texels.iter().map(|t| t[0]).sum::<f32>() / level.texels.len() as f32;
            assert!((level_mean - mean).abs() < 1e-2, "{level_mean} vs {mean}");
            assert!(level.texels.iter().all(|t| t[1] == 1.0));
        }
    }

    #[test]
    fn levels_finer_than_the_footprint_are_dropped_and_lookups_are_unchanged() {
        let full = load(&EnvSource::Sky, &EnvOptions::default()).unwrap();
        let texel = full.texel_angle();
        let mut kept = full.clone();
        kept.keep_levels_for(texel * 5.0);
        // log2(5) = 2.3: levels 0 and 1 (1024 and 512 wide) are finer than any lookup.
        assert_eq!(kept.first_level, 2);
        assert_eq!((kept.levels[0].width, kept.levels.len()), (256, full.levels.len() - 2));
        assert_eq!((kept.max_level(), kept.texel_angle()), (full.max_level(), texel));
        for i in 0..500 {
            let dir = uv_to_dir(Vec2::new((i as f32 * 0.618_034).fract(), (i as f32 * 0.414_214).fract()));
            let level = (5.0 + i as f32 * 0.7).log2();
            assert_eq!(kept.sample(dir, level), full.sample(dir, level), "dir {dir} level {level}");
        }
        // A footprint finer than the base texel, or a second call with a finer one, drops nothing.
        kept.keep_levels_for(texel);
        assert_eq!(kept.first_level, 2);
        let mut sharp = full.clone();
        sharp.keep_levels_for(texel * 0.3);
        assert_eq!(sharp.levels.len(), full.levels.len());
        // Far coarser than the whole map: the 1x1 level stays.
        sharp.keep_levels_for(texel * 1e6);
        assert_eq!((sharp.levels.len(), sharp.first_level), (1, full.max_level()));
    }

    #[test]
    fn trilinear_lerps_between_levels_and_u_wraps_at_the_seam() {
        let values = [[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]];
        let map =
            EnvMap::from_base_level(level(4, 2, |x, y| [values[y][x], 0.0, 0.0]), &EnvOptions::default());
        // +Z is u = 0 (and 1): halfway between the last and first columns, at the vertical centre.
        let seam = map.sample(Vec3::Z, 0.0).x;
        assert!((seam - (4.0 + 1.0 + 8.0 + 5.0) / 4.0).abs() < 1e-5, "{seam}");
        let dir = uv_to_dir(Vec2::new(0.375, 0.25));
        let (fine, coarse) = (map.sample(dir, 0.0).x, map.sample(dir, 1.0).x);
        let halfway = map.sample(dir, 0.5).x;
        assert!((halfway - (fine + coarse) / 2.0).abs() < 1e-5, "{fine} {coarse} {halfway}");
        assert_eq!(map.sample(dir, 7.0), map.sample(dir, 2.0), "levels clamp");
    }

    #[test]
    fn a_sun_brighter_than_half_allows_is_rescaled_without_overflow() {
        let sun = Vec2::new(10.5 / 16.0, 3.5 / 8.0);
        let base = level(16, 8, |x, y| if (x, y) == (10, 3) { [1.0e5, 9.0e4, 8.0e4] } else { [1.0; 3] });
        let map = EnvMap::from_base_level(base, &EnvOptions::default());
        assert!(map.scale > 1.0, "scale {}", map.scale);
        assert!(map.levels.iter().flat_map(|l| &l.texels).flatten().all(|&c| c.is_finite() && c <= 65504.0));
        let radiance = map.sample(uv_to_dir(sun), 0.0);
        assert_close(radiance, Vec3::new(1.0e5, 9.0e4, 8.0e4), 2e-3);
        assert_close(map.sample(Vec3::NEG_Y, 0.0), Vec3::ONE, 2e-3);
    }

    #[test]
    fn rotating_90_degrees_moves_the_centre_column_to_plus_x() {
        let feature = |x: usize, _| if x == 8 { [10.0; 3] } else { [0.0; 3] };
        let options = EnvOptions { rotation_deg: 90.0, intensity: 1.0 };
        let still = EnvMap::from_base_level(level(16, 8, feature), &EnvOptions::default());
        let rotated = EnvMap::from_base_level(level(16, 8, feature), &options);
        // Texel column 8 is centred half a texel right of -Z; look there and at its image.
        let feature_dir = uv_to_dir(Vec2::new(8.5 / 16.0, 0.5));
        let moved_dir = Vec3::new(-feature_dir.z, feature_dir.y, feature_dir.x);
        assert!(still.sample(feature_dir, 0.0).x > 9.9);
        assert!(rotated.sample(feature_dir, 0.0).x < 0.1);
        assert!(rotated.sample(moved_dir, 0.0).x > 9.9);
        assert!((rotated.rotate(Vec3::X) - Vec3::NEG_Z).length() < 1e-6);
    }

    #[test]
    fn built_in_sky_has_a_dominant_sun_a_blue_zenith_and_a_darker_ground() {
        let map = load(&EnvSource::Sky, &EnvOptions::default()).unwrap();
        assert_eq!((map.levels[0].width, map.levels[0].height), (1024, 512));
        assert_eq!(map.levels.len(), 11);
        let sun = map.sample(SKY_SUN_DIRECTION, 0.0);
        assert!((sun.x - 2.0e4).abs() < 0.05 * 2.0e4, "sun {sun}");
        assert!((max_radiance(&map) - sun.max_element()).abs() < 0.05 * sun.x);
        let zenith = map.sample(Vec3::Y, 0.0);
        assert!(zenith.z > 2.0 * zenith.x, "zenith {zenith}");
        let horizon = map.sample(Vec3::new(0.0, 0.02, 1.0).normalize(), 0.0);
        let ground = map.sample(Vec3::new(0.0, -0.3, 1.0).normalize(), 0.0);
        assert!(ground.max_element() < horizon.min_element(), "{ground} vs {horizon}");
        assert!(map.levels.iter().flat_map(|l| &l.texels).flatten().all(|c| c.is_finite()));
    }

    #[test]
    fn city_map_loads_with_the_readme_mean_and_max() {
        let map = load(&file(Path::new(CITY), Mapping::Equirect), &EnvOptions::default()).unwrap();
        assert_eq!((map.levels[0].width, map.levels[0].height), (512, 256));
        assert_eq!(map.levels.len(), 10);
        assert_close(mean_radiance(&map), Vec3::new(0.682, 0.672, 0.788), 0.01);
        assert!((max_radiance(&map) - 11.05).abs() < 0.05, "{}", max_radiance(&map));
        let brighter = load(
            &file(Path::new(CITY), Mapping::Equirect),
            &EnvOptions { rotation_deg: 0.0, intensity: 3.0 },
        )
        .unwrap();
        assert_close(mean_radiance(&brighter), 3.0 * mean_radiance(&map), 1e-6);
    }

    #[test]
    fn forest_map_loads_float_dwab_with_the_readme_mean() {
        let map = load(&file(Path::new(FOREST), Mapping::Equirect), &EnvOptions::default()).unwrap();
        assert_eq!((map.levels[0].width, map.levels[0].height), (1024, 512));
        assert_close(mean_radiance(&map), Vec3::new(0.510, 0.546, 0.628), 0.01);
        assert!((max_radiance(&map) - 1010.5).abs() < 0.01 * 1010.5);
        // Float input: every level must already hold what a half texture would, and no ringing.
        let mut texels = map.levels.iter().flat_map(|level| &level.texels).flatten();
        assert!(texels.clone().all(|&c| f16::from_f32(c).to_f32() == c), "rounded to half");
        assert!(texels.all(|&c| c >= 0.0), "negatives clamped");
    }

    #[test]
    fn radiance_hdr_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("probe.HDR");
        let rgb = |x: usize, y: usize| [0.5 + x as f32, 2.0 + y as f32, 1.0 + 0.25 * x as f32];
        let pixels: Vec<image::Rgb<f32>> = (0..4 * 8).map(|i| image::Rgb(rgb(i % 8, i / 8))).collect();
        let writer = std::io::BufWriter::new(File::create(&path).unwrap());
        image::codecs::hdr::HdrEncoder::new(writer).encode(&pixels, 8, 4).unwrap();
        let map = load(&file(&path, Mapping::Equirect), &EnvOptions::default()).unwrap();
        assert_eq!((map.levels[0].width, map.levels[0].height), (8, 4));
        for (i, texel) in map.levels[0].texels.iter().enumerate() {
            let expected = Vec3::from(rgb(i % 8, i / 8));
            // RGBE keeps 8 bits of mantissa relative to the brightest channel.
            let error = (Vec3::from_slice(texel) - expected).abs().max_element();
            assert!(error <= expected.max_element() / 128.0, "texel {i}: {texel:?} vs {expected}");
        }
    }

    #[test]
    fn missing_empty_and_undecodable_files_are_reported_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("nowhere.exr");
        let message = load_error(&file(&missing, Mapping::Equirect));
        assert!(message.contains("nowhere.exr") && message.contains("not found"), "{message}");

        let empty = dir.path().join("empty.hdr");
        std::fs::write(&empty, b"").unwrap();
        let message = load_error(&file(&empty, Mapping::Equirect));
        assert!(message.contains("empty.hdr") && message.contains("empty"), "{message}");

        let random: Vec<u8> = (0..4096_u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 24) as u8).collect();
        for name in ["noise.exr", "noise.hdr"] {
            let path = dir.path().join(name);
            std::fs::write(&path, &random).unwrap();
            let message = load_error(&file(&path, Mapping::Equirect));
            assert!(message.contains(name) && message.contains("not a decodable"), "{message}");
        }

        let truncated = dir.path().join("truncated.exr");
        let city = std::fs::read(CITY).unwrap();
        std::fs::write(&truncated, &city[..city.len() / 2]).unwrap();
        let message = load_error(&file(&truncated, Mapping::Equirect));
        assert!(message.contains("truncated.exr") && message.contains("not a decodable"), "{message}");
    }

    #[test]
    fn unsupported_extensions_are_refused_with_the_supported_ones() {
        let message = load_error(&file(Path::new("studio.png"), Mapping::Equirect));
        assert!(
            message.contains("studio.png") && message.contains(".exr") && message.contains(".hdr"),
            "{message}"
        );
    }

    #[test]
    fn negative_nan_and_infinite_texels_are_refused_at_their_position() {
        let dir = tempfile::tempdir().unwrap();
        let cases = [
            ("negative.exr", -0.5, "negative radiance -0.5"),
            ("nan.exr", f32::NAN, "not finite (NaN)"),
            ("infinite.exr", f32::INFINITY, "not finite (inf)"),
        ];
        for (name, bad, problem) in cases {
            let path = dir.path().join(name);
            write_exr(&path, 4, 3, |x, y| if (x, y) == (2, 1) { [1.0, bad, 1.0] } else { [1.0; 3] });
            let message = load_error(&file(&path, Mapping::Equirect));
            assert!(
                message.contains(name) && message.contains("(2, 1)") && message.contains(problem),
                "{message}"
            );
        }

        let ringing = dir.path().join("ringing.exr");
        write_exr(&ringing, 4, 3, |x, y| if (x, y) == (2, 1) { [1.0, -0.05, 1.0] } else { [1.0; 3] });
        let map = load(&file(&ringing, Mapping::Equirect), &EnvOptions::default()).unwrap();
        assert_eq!(map.levels[0].texels[6], [1.0, 0.0, 1.0, 1.0], "clamped to zero");
    }

    #[test]
    fn zero_and_absurd_sizes_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let wide = dir.path().join("wide.exr");
        write_exr(&wide, MAX_SIZE + 1, 1, |_, _| [1.0; 3]);
        let message = load_error(&file(&wide, Mapping::Equirect));
        assert!(
            message.contains("wide.exr") && message.contains("16385x1") && message.contains("16384"),
            "{message}"
        );

        let zero = dir.path().join("zero.hdr");
        std::fs::write(&zero, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 0\n").unwrap();
        let message = load_error(&file(&zero, Mapping::Equirect));
        assert!(message.contains("zero.hdr") && message.contains("zero size"), "{message}");
    }

    #[test]
    fn bad_colours_options_and_mappings_are_refused() {
        for spec in ["color:1,2", "color:1,x,2", "color:1,-1,2", "color:1,inf,2"] {
            let error = spec.parse::<EnvSource>().expect_err(spec).to_string();
            assert!(error.contains(spec), "{error}");
        }
        let error = load_error(&EnvSource::Color([0.0, f32::NAN, 0.0]));
        assert!(error.contains("finite"), "{error}");
        let options = EnvOptions { rotation_deg: 0.0, intensity: -1.0 };
        let error = load(&EnvSource::Sky, &options).unwrap_err().to_string();
        assert!(error.contains("intensity"), "{error}");
        assert!("mirrorball".parse::<Mapping>().unwrap_err().to_string().contains("mirrorball"));
    }

    #[test]
    fn sources_and_mappings_parse() {
        assert_eq!("sky".parse::<EnvSource>().unwrap(), EnvSource::Sky);
        assert_eq!("color:0.5, 1,2e1".parse::<EnvSource>().unwrap(), EnvSource::Color([0.5, 1.0, 20.0]));
        assert_eq!(
            "maps/Studio.EXR".parse::<EnvSource>().unwrap(),
            file(Path::new("maps/Studio.EXR"), Mapping::Equirect)
        );
        assert_eq!("angular".parse::<Mapping>().unwrap(), Mapping::Angular);
        assert_eq!("equirect".parse::<Mapping>().unwrap(), Mapping::Equirect);
    }

    /// Debevec's forward mapping, which the loader only needs inverted.
    fn angular_probe_dir(p: Vec2) -> Vec3 {
        let r = p.length();
        let (sin_theta, cos_theta) = (PI * r).sin_cos();
        let radial = if r > 0.0 { p / r } else { Vec2::ZERO };
        Vec3::new(radial.x * sin_theta, radial.y * sin_theta, cos_theta)
    }

    #[test]
    fn angular_probe_directions_follow_debevec() {
        let cases = [
            (Vec2::ZERO, Vec3::Z),
            (Vec2::new(0.5, 0.0), Vec3::X),
            (Vec2::new(-0.5, 0.0), Vec3::NEG_X),
            (Vec2::new(0.0, 0.5), Vec3::Y),
            (Vec2::new(0.0, -1.0), Vec3::NEG_Z),
        ];
        for (p, expected) in cases {
            let dir = angular_probe_dir(p);
            assert!((dir - expected).length() < 1e-6, "{p} -> {dir}, expected {expected}");
            if p.length() < 1.0 {
                assert!((dir_to_angular_probe(dir) - p).length() < 1e-6);
            }
        }
    }

    #[test]
    fn angular_probe_converts_to_equirect_with_right_as_plus_x_and_top_as_plus_y() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("probe.exr");
        // Left half red, right half blue, top half also green.
        write_exr(&path, 32, 32, |x, y| {
            let right = x >= 16;
            let top = y < 16;
            [f32::from(u8::from(!right)), f32::from(u8::from(top)), f32::from(u8::from(right))]
        });
        let map = load(&file(&path, Mapping::Angular), &EnvOptions::default()).unwrap();
        assert_eq!((map.levels[0].width, map.levels[0].height), (64, 32));
        let probe = |dir: Vec3| map.sample(dir.normalize(), 0.0);
        assert_eq!(probe(Vec3::new(1.0, 0.3, 0.0)), Vec3::new(0.0, 1.0, 1.0));
        assert_eq!(probe(Vec3::new(-1.0, 0.3, 0.0)), Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(probe(Vec3::new(1.0, -0.3, 0.0)), Vec3::new(0.0, 0.0, 1.0));

        let oblong = dir.path().join("oblong.exr");
        write_exr(&oblong, 8, 4, |_, _| [1.0; 3]);
        let message = load_error(&file(&oblong, Mapping::Angular));
        assert!(
            message.contains("oblong.exr") && message.contains("square") && message.contains("8x4"),
            "{message}"
        );
    }
}
