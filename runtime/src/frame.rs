//! A rendered frame and how it leaves the program: PNG (exposed, gamut-mapped into sRGB,
//! tone-mapped, 8-bit) or EXR (linear, scene-referred half float, with its chromaticities and the
//! settings that made it), always written whole or not at all.

use crate::display::{into_rec709_gamut, to_rec709};
use glam::Vec3;
use std::path::Path;
use thinfilm_bake::atomic_file::write_atomically;
use thinfilm_bake::Primaries;

/// What a pixel holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    /// Scene-referred linear radiance.
    Beauty,
    /// Film thickness at the first crossing, in micrometres (0 where no bubble).
    Thickness,
    /// RGB reflectance factor of the first film crossed (0 where no bubble).
    Reflectance,
}

impl Aov {
    const ALL: [Aov; 3] = [Aov::Beauty, Aov::Thickness, Aov::Reflectance];

    /// The shader's `params.aov`.
    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn name(self) -> &'static str {
        match self {
            Aov::Beauty => "beauty",
            Aov::Thickness => "thickness",
            Aov::Reflectance => "reflectance",
        }
    }
}

impl std::str::FromStr for Aov {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Aov::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| format!("unknown AOV '{s}' (expected beauty, thickness or reflectance)"))
    }
}

/// Linear RGB pixels, row 0 at the top, each value as the Rgba16Float target holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
}

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("{}: unsupported output extension (expected .png or .exr)", path.display())]
    Extension { path: std::path::PathBuf },
    #[error("{}: cannot write: {source}", path.display())]
    Io { path: std::path::PathBuf, source: std::io::Error },
    #[error("{}: cannot encode: {message}", path.display())]
    Encode { path: std::path::PathBuf, message: String },
}

/// The kinds of file a frame can be written as, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    Exr,
}

impl Format {
    pub fn of(path: &Path) -> Result<Format, OutputError> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            _ => Err(OutputError::Extension { path: path.into() }),
        }
    }
}

/// ACES filmic tone curve, Narkowicz 2015 fit ("ACES Filmic Tone Mapping Curve"): a highlight
/// shoulder so that suns and glints roll off instead of clipping.
pub fn tone_map(x: f32) -> f32 {
    let x = x.max(0.0);
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// The sRGB transfer function (IEC 61966-2-1).
pub fn srgb_encode(linear: f32) -> f32 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// How a frame is written, beyond its pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output<'a> {
    /// Exposure of PNG beauty, in stops.
    pub exposure_ev: f32,
    pub aov: Aov,
    /// The pixels' primaries: the EXR's `chromaticities`, and what the PNG converts from.
    pub primaries: Primaries,
    /// The settings that made the frame (`metadata::frame_settings`), for the EXR header.
    pub settings: &'a str,
}

impl Frame {
    /// 8-bit sRGB: colours (beauty, reflectance) are converted to Rec.709 and gamut-mapped
    /// (`display`); beauty is then exposed by 2^EV and tone mapped; AOVs are data and only encoded.
    pub fn to_srgb8(&self, exposure_ev: f32, aov: Aov, primaries: Primaries) -> Vec<u8> {
        let gain = exposure_ev.exp2();
        let to_display = to_rec709(primaries);
        let encode = |v: f32| {
            let linear = if aov == Aov::Beauty { tone_map(v * gain) } else { v };
            (srgb_encode(linear) * 255.0 + 0.5) as u8
        };
        let display = |p: &[f32; 3]| match aov {
            Aov::Thickness => *p,
            Aov::Beauty | Aov::Reflectance => into_rec709_gamut(to_display * Vec3::from_array(*p)).to_array(),
        };
        self.pixels.iter().flat_map(|p| display(p).map(encode)).collect()
    }

    /// Writes the frame as PNG or EXR (by extension), atomically.
    pub fn write(&self, path: &Path, output: &Output) -> Result<(), OutputError> {
        let encode_error = |message: String| OutputError::Encode { path: path.into(), message };
        let mut bytes = Vec::new();
        match Format::of(path)? {
            Format::Png => {
                let rgb = self.to_srgb8(output.exposure_ev, output.aov, output.primaries);
                let image = image::RgbImage::from_raw(self.width, self.height, rgb).expect("frame size");
                image
                    .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
                    .map_err(|e| encode_error(e.to_string()))?;
            }
            Format::Exr => {
                use exr::prelude::*;
                let (w, h) = (self.width as usize, self.height as usize);
                let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
                    let [r, g, b] = self.pixels[p.y() * w + p.x()];
                    (f16::from_f32(r), f16::from_f32(g), f16::from_f32(b))
                });
                let mut attributes = LayerAttributes::named("thinfilm");
                attributes.software_name =
                    Some(Text::from(concat!("thinfilm-render ", env!("CARGO_PKG_VERSION"))));
                let settings = Text::new_or_none(output.settings)
                    .ok_or_else(|| encode_error("settings text is not Latin-1".into()))?;
                attributes
                    .other
                    .insert(Text::from(crate::metadata::ATTRIBUTE), AttributeValue::Text(settings));
                let layer = Layer::new((w, h), attributes, Encoding::SMALL_LOSSLESS, channels);
                let mut image = Image::from_layer(layer);
                image.attributes.chromaticities = Some(chromaticities(output.primaries));
                image
                    .write()
                    .non_parallel()
                    .to_buffered(std::io::Cursor::new(&mut bytes))
                    .map_err(|e| encode_error(e.to_string()))?;
            }
        }
        write_atomically(path, &bytes).map_err(|source| OutputError::Io { path: path.into(), source })
    }
}

/// The EXR `chromaticities` attribute of `primaries`: its red, green, blue and white (x, y).
pub fn chromaticities(primaries: Primaries) -> exr::meta::attribute::Chromaticities {
    let xy = |[x, y]: [f64; 2]| exr::math::Vec2(x as f32, y as f32);
    let [red, green, blue] = primaries.primaries_xy().map(xy);
    exr::meta::attribute::Chromaticities { red, green, blue, white: xy(primaries.white_xy()) }
}
