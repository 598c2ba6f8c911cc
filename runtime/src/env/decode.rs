//! Reading environment files (OpenEXR, Radiance HDR) and refusing what is not radiance.

use super::{EnvError, EnvLevel, MAX_SIZE, NEGATIVE_TOLERANCE};
use image::codecs::hdr::HdrDecoder;
use image::ImageDecoder;
use std::fs::File;
use std::io::{BufReader, ErrorKind};
use std::path::Path;

pub(super) fn read_file(path: &Path) -> Result<EnvLevel, EnvError> {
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
    let image = if extension == "exr" {
        let bytes = std::fs::read(path).map_err(|source| EnvError::Io { path: path.to_owned(), source })?;
        decode_exr(path, &bytes)?
    } else {
        read_hdr(path)?
    };
    validated(path, image)
}

/// The built-in city map, and the name its errors would carry.
const CITY_EXR: &[u8] = include_bytes!("../../data/envmaps/city_512x256_half.exr");
const CITY_NAME: &str = "runtime/data/envmaps/city_512x256_half.exr (built in)";

/// The built-in city map's texels, decoded once a process: the start-up self-check and the render
/// both read it.
pub(super) fn city_level() -> EnvLevel {
    static DECODED: std::sync::OnceLock<EnvLevel> = std::sync::OnceLock::new();
    let decode = || validated(Path::new(CITY_NAME), decode_exr(Path::new(CITY_NAME), CITY_EXR)?);
    DECODED.get_or_init(|| decode().expect("the built-in map is checked by its tests")).clone()
}

/// A decoded image whose size and radiance are checked, as every source's base level is.
fn validated(path: &Path, mut image: EnvLevel) -> Result<EnvLevel, EnvError> {
    check_size(path, image.width, image.height)?;
    sanitize_radiance(path, &mut image)?;
    Ok(image)
}

/// The first RGB layer of an OpenEXR file's `bytes`; `path` names the file in errors.
fn decode_exr(path: &Path, bytes: &[u8]) -> Result<EnvLevel, EnvError> {
    use exr::prelude::{ReadChannels as _, ReadLayers as _};
    let decode_error = |error: exr::error::Error| EnvError::Decode {
        path: path.to_owned(),
        format: "OpenEXR",
        message: error.to_string(),
    };
    // The size comes from the header first so that an absurd one is refused before allocating.
    let metadata =
        exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false).map_err(decode_error)?;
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
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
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
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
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
