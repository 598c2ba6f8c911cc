//! Where the environment comes from, and the artistic options applied to it, parsed and checked.

use super::EnvError;
use std::path::PathBuf;
use std::str::FromStr;
use thinfilm_bake::Primaries;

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
    /// Poly Haven's CC0 "city" HDRI (`runtime/data/envmaps/city_512x256_half.exr`), built into
    /// the binary: the built-in scene's environment.
    City,
    /// The procedural daytime sky with a sun (see [`super::SKY_SUN_DIRECTION`]).
    Sky,
    /// Uniform radiance, for furnace tests and neutral lighting.
    Color([f32; 3]),
    /// An OpenEXR (`.exr`) or Radiance (`.hdr`) file.
    File { path: PathBuf, mapping: Mapping },
}

impl FromStr for EnvSource {
    type Err = EnvError;

    /// `city`, `sky`, `color:R,G,B`, or else a path to an equirect file (write `./sky` for a file
    /// so named).
    fn from_str(spec: &str) -> Result<Self, Self::Err> {
        match spec {
            "city" => return Ok(EnvSource::City),
            "sky" => return Ok(EnvSource::Sky),
            _ => {}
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
    /// The primaries of environment files (Rec.709 unless told otherwise).
    pub file_primaries: Primaries,
    /// The primaries the renderer works in, into which the radiance is converted once.
    pub working_primaries: Primaries,
}

impl Default for EnvOptions {
    fn default() -> Self {
        EnvOptions {
            rotation_deg: 0.0,
            intensity: 1.0,
            file_primaries: Primaries::Rec709,
            working_primaries: Primaries::Rec709,
        }
    }
}

pub(super) fn validate_options(options: &EnvOptions) -> Result<(), EnvError> {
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

pub(super) fn parse_color(components: &str) -> Result<[f32; 3], String> {
    let parts: Vec<&str> = components.split(',').map(str::trim).collect();
    let [r, g, b] = parts.as_slice() else {
        return Err(format!("expected three comma-separated components R,G,B, got {}", parts.len()));
    };
    let parse = |part: &str| {
        part.parse::<f32>().map_err(|error| format!("component {part:?} is not a number ({error})"))
    };
    validate_color([parse(r)?, parse(g)?, parse(b)?])
}

pub(super) fn validate_color(color: [f32; 3]) -> Result<[f32; 3], String> {
    if color.iter().any(|c| !c.is_finite()) {
        Err("components must be finite".to_owned())
    } else if color.iter().any(|&c| c < 0.0) {
        Err("components must be non-negative (they are radiance)".to_owned())
    } else {
        Ok(color)
    }
}
