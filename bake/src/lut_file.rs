//! The LUT as an OpenEXR file: the channels s.R, s.G, s.B, p.R, p.G, p.B (half or float) over width = thickness samples and
//! height = cos(theta) samples, with every parameter a reader needs in one header attribute.
//!
//! The parameters are `key = value` lines of a single text attribute named `thinfilm`, in a fixed
//! order. One attribute rather than one per key because the `exr` crate keeps custom attributes in
//! a hash map and writes them in its random order, which would break byte-for-byte reproducible
//! files. Readers reject a header with a key missing, repeated, unknown, or contradicting the image.

use crate::airy::FilmStack;
use crate::airy::Polarised;
use crate::atomic_file::write_atomically;
use crate::cie::{Illuminant, LAMBDA_MAX_NM, LAMBDA_MIN_NM, OBSERVER};
use crate::colour::Primaries;
use crate::lut::{Axis, Lut, LutSpec, Precision, FORMAT_VERSION};
use exr::prelude::*;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::result::Result;

/// Name of the header attribute that carries the LUT parameters.
pub const ATTRIBUTE: &str = "thinfilm";
const FORMAT_NAME: &str = "thinfilm-lut";
const QUANTITY: &str =
    "reflectance factor of s and of p light, linear RGB in the primaries below, white = illuminant";
/// The channels: the colour of s light's reflectance, then of p light's.
pub const CHANNELS: [&str; 6] = ["s.R", "s.G", "s.B", "p.R", "p.G", "p.B"];
const PLACEMENT: &str = "endpoints";

#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", path.display())]
pub struct LutError {
    pub path: PathBuf,
    pub kind: LutErrorKind,
}

#[derive(Debug, thiserror::Error)]
pub enum LutErrorKind {
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("not a readable OpenEXR image: {0}")]
    Exr(#[from] exr::error::Error),
    #[error("header attribute '{ATTRIBUTE}' is missing: not a thinfilm LUT")]
    NoAttribute,
    #[error("header key '{key}': {message}")]
    Key { key: String, message: String },
    #[error("channels: {0}")]
    Channels(String),
    #[error("texel ({x}, {y}) channel {channel} is {value}: a LUT holds finite reflectances")]
    Texel { x: usize, y: usize, channel: String, value: f32 },
}

/// The header text for a spec, keys in their fixed order.
pub fn header_text(spec: &LutSpec) -> String {
    header_entries(spec).iter().map(|(k, v)| format!("{k} = {v}\n")).collect()
}

fn header_entries(s: &LutSpec) -> Vec<(&'static str, String)> {
    vec![
        ("format", FORMAT_NAME.into()),
        ("version", FORMAT_VERSION.to_string()),
        ("quantity", QUANTITY.into()),
        ("thickness_min_nm", s.thickness_nm.0.to_string()),
        ("thickness_max_nm", s.thickness_nm.1.to_string()),
        ("thickness_axis", s.thickness_axis.name().into()),
        ("thickness_samples", s.width.to_string()),
        ("incoherent_tail", s.incoherent_tail.to_string()),
        ("cos_min", s.cos_range.0.to_string()),
        ("cos_max", s.cos_range.1.to_string()),
        ("cos_axis", s.cos_axis.name().into()),
        ("cos_samples", s.height.to_string()),
        ("sample_placement", PLACEMENT.into()),
        ("n_outer", s.stack.eta_outer.to_string()),
        ("n_film", s.stack.eta_film.to_string()),
        ("n_inner", s.stack.eta_inner.to_string()),
        ("illuminant", s.illuminant.name().into()),
        ("observer", OBSERVER.into()),
        ("wavelength_min_nm", LAMBDA_MIN_NM.to_string()),
        ("wavelength_max_nm", LAMBDA_MAX_NM.to_string()),
        ("wavelength_step_nm", s.step_nm.to_string()),
        ("precision", s.precision.name().into()),
        ("primaries", s.primaries.name().into()),
    ]
}

/// Writes `lut` to `path` atomically: a temporary file in the same directory, renamed into place,
/// so a failure never leaves a partial LUT behind. The bytes depend on the LUT alone.
pub fn write_lut(path: &Path, lut: &Lut) -> Result<(), LutError> {
    let err = |kind: LutErrorKind| LutError { path: path.to_path_buf(), kind };
    let bytes = encode(lut).map_err(|e| err(e.into()))?;
    write_atomically(path, &bytes).map_err(|e| err(e.into()))
}

fn encode(lut: &Lut) -> exr::error::Result<Vec<u8>> {
    let s = &lut.spec;
    let channel = |c: usize, name: &str| {
        let values = lut.texels.iter().map(|t| if c < 3 { t.s[c] } else { t.p[c - 3] });
        let samples = match s.precision {
            Precision::Half => FlatSamples::F16(values.map(f16::from_f32).collect()),
            Precision::Float => FlatSamples::F32(values.collect()),
        };
        AnyChannel::new(name, samples)
    };
    let mut attributes = LayerAttributes::named("thinfilm-lut");
    attributes.software_name = Some(Text::from(concat!("thinfilm-bake ", env!("CARGO_PKG_VERSION"))));
    attributes.other.insert(Text::from(ATTRIBUTE), AttributeValue::Text(Text::from(header_text(s).as_str())));
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let channels = AnyChannels::sort(CHANNELS.iter().enumerate().map(|(c, name)| channel(c, name)).collect());
    let image = Image::from_layer(Layer::new((s.width, s.height), attributes, encoding, channels));
    let mut bytes = Vec::new();
    image.write().non_parallel().to_buffered(Cursor::new(&mut bytes))?;
    Ok(bytes)
}

/// Reads and checks a LUT file.
pub fn read_lut(path: &Path) -> Result<Lut, LutError> {
    let bytes = std::fs::read(path).map_err(|e| LutError { path: path.to_path_buf(), kind: e.into() })?;
    decode(&bytes).map_err(|kind| LutError { path: path.to_path_buf(), kind })
}

/// Parses LUT file contents; any input gives a LUT or an error, never a panic.
pub fn decode(bytes: &[u8]) -> Result<Lut, LutErrorKind> {
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_buffered(Cursor::new(bytes))?;
    let layer = image.layer_data;
    let text = match layer.attributes.other.get(&Text::from(ATTRIBUTE)) {
        Some(AttributeValue::Text(t)) => t.to_string(),
        Some(_) => return Err(key_error(ATTRIBUTE, "must be a text attribute")),
        None => return Err(LutErrorKind::NoAttribute),
    };
    let spec = parse_header(&text)?;
    let (w, h) = (layer.size.width(), layer.size.height());
    if (w, h) != (spec.width, spec.height) {
        return Err(key_error(
            "thickness_samples",
            format!("header says {}x{} samples but the image is {w}x{h}", spec.width, spec.height),
        ));
    }
    let mut planes = Vec::new();
    let all = CHANNELS.join(", ");
    for name in CHANNELS {
        let channel =
            layer.channel_data.list.iter().find(|c| c.name == *name).ok_or_else(|| {
                LutErrorKind::Channels(format!("channel {name} is missing (a LUT has {all})"))
            })?;
        let values: Vec<f32> = match (&channel.sample_data, spec.precision) {
            (FlatSamples::F16(v), Precision::Half) => v.iter().map(|x| x.to_f32()).collect(),
            (FlatSamples::F32(v), Precision::Float) => v.clone(),
            (other, p) => {
                let kind = match other {
                    FlatSamples::F16(_) => "half",
                    FlatSamples::F32(_) => "float",
                    FlatSamples::U32(_) => "uint",
                };
                return Err(key_error(
                    "precision",
                    format!("header says {} but channel {name} holds {kind}", p.name()),
                ));
            }
        };
        planes.push(values);
    }
    if let Some(extra) = layer.channel_data.list.iter().find(|c| !CHANNELS.iter().any(|n| c.name == **n)) {
        return Err(LutErrorKind::Channels(format!(
            "unexpected channel {} (a LUT has {all} only)",
            extra.name
        )));
    }
    for (plane, name) in planes.iter().zip(CHANNELS) {
        if let Some((i, &value)) = plane.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(LutErrorKind::Texel { x: i % w, y: i / w, channel: name.to_string(), value });
        }
    }
    let texels = (0..w * h)
        .map(|i| Polarised {
            s: [planes[0][i], planes[1][i], planes[2][i]],
            p: [planes[3][i], planes[4][i], planes[5][i]],
        })
        .collect();
    Ok(Lut::new(spec, texels))
}

fn key_error(key: &str, message: impl Into<String>) -> LutErrorKind {
    LutErrorKind::Key { key: key.into(), message: message.into() }
}

/// Largest number of samples along an axis that a reader accepts: beyond any sensible table and
/// beyond the texture size limit of every GPU.
pub const MAX_SAMPLES: usize = 16384;

/// Parses and checks the header text.
pub fn parse_header(text: &str) -> Result<LutSpec, LutErrorKind> {
    let mut map = BTreeMap::new();
    for (n, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let (k, v) = line
            .split_once('=')
            .ok_or_else(|| key_error(line.trim(), format!("line {} is not 'key = value'", n + 1)))?;
        if map.insert(k.trim().to_string(), v.trim().to_string()).is_some() {
            return Err(key_error(k.trim(), "appears twice"));
        }
    }
    let expected: Vec<&str> = header_entries(&LutSpec::soap_default()).iter().map(|(k, _)| *k).collect();
    if let Some(unknown) = map.keys().find(|k| !expected.contains(&k.as_str())) {
        return Err(key_error(
            unknown,
            format!("unknown key (format version {FORMAT_VERSION} has: {})", expected.join(", ")),
        ));
    }
    let get = |key: &str| map.get(key).map(String::as_str).ok_or_else(|| key_error(key, "missing"));
    let exact = |key: &str, want: &str| -> Result<(), LutErrorKind> {
        let got = get(key)?;
        if got == want {
            Ok(())
        } else {
            Err(key_error(key, format!("is '{got}', expected '{want}'")))
        }
    };
    fn parse<T: std::str::FromStr>(key: &str, value: &str, what: &str) -> Result<T, LutErrorKind> {
        value.parse().map_err(|_| key_error(key, format!("'{value}' is not {what}")))
    }
    let number = |key: &str| -> Result<f64, LutErrorKind> {
        let v: f64 = parse(key, get(key)?, "a number")?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(key_error(key, format!("{v} is not finite")))
        }
    };
    let count = |key: &str| -> Result<usize, LutErrorKind> {
        let n: usize = parse(key, get(key)?, "a whole number")?;
        if (2..=MAX_SAMPLES).contains(&n) {
            Ok(n)
        } else {
            Err(key_error(key, format!("{n} is outside 2..={MAX_SAMPLES}")))
        }
    };
    exact("format", FORMAT_NAME)?;
    let version: u32 = parse("version", get("version")?, "a whole number")?;
    let primaries = match version {
        // The renderer carries s and p apart along a ray, which a mean cannot give back.
        1 | 2 => {
            return Err(key_error(
                "version",
                format!(
                    "{version}: this file holds the mean of s and p only; format version \
                     {FORMAT_VERSION} holds them apart: bake it again with thinfilm-bake"
                ),
            ))
        }
        // Integrated against the spectrum in 1 nm boxes, whose steps bring thick films' colour
        // back near the sampling alias (MODEL.md Eq. 23).
        3 => {
            return Err(key_error(
                "version",
                format!(
                    "3: this file integrates the spectrum in boxes; format version {FORMAT_VERSION} \
                     joins its samples linearly: bake it again with thinfilm-bake"
                ),
            ))
        }
        FORMAT_VERSION => get("primaries")?.parse::<Primaries>().map_err(|m| key_error("primaries", m))?,
        _ => {
            return Err(key_error(
                "version",
                format!("{version} is not a version this reader knows ({FORMAT_VERSION})"),
            ))
        }
    };
    exact("quantity", QUANTITY)?;
    exact("sample_placement", PLACEMENT)?;
    exact("observer", OBSERVER)?;
    for (key, want) in [("wavelength_min_nm", LAMBDA_MIN_NM), ("wavelength_max_nm", LAMBDA_MAX_NM)] {
        if number(key)? != want {
            return Err(key_error(key, format!("must be {want}")));
        }
    }
    let range = |lo: &str, hi: &str, floor: f64, ceil: f64| -> Result<(f64, f64), LutErrorKind> {
        let (a, b) = (number(lo)?, number(hi)?);
        if a < floor || b > ceil {
            Err(key_error(lo, format!("range {a}..{b} leaves {floor}..{ceil}")))
        } else if a >= b {
            Err(key_error(lo, format!("{a} is not below {hi} = {b}")))
        } else {
            Ok((a, b))
        }
    };
    let index = |key: &str| -> Result<f64, LutErrorKind> {
        let n = number(key)?;
        if n > 0.0 {
            Ok(n)
        } else {
            Err(key_error(key, format!("{n} is not a positive refractive index")))
        }
    };
    let step_nm = number("wavelength_step_nm")?;
    if !(step_nm > 0.0 && step_nm <= LAMBDA_MAX_NM - LAMBDA_MIN_NM) {
        return Err(key_error(
            "wavelength_step_nm",
            format!("{step_nm} is outside 0..{}", LAMBDA_MAX_NM - LAMBDA_MIN_NM),
        ));
    }
    Ok(LutSpec {
        width: count("thickness_samples")?,
        height: count("cos_samples")?,
        thickness_nm: range("thickness_min_nm", "thickness_max_nm", 0.0, f64::MAX)?,
        thickness_axis: get("thickness_axis")?.parse::<Axis>().map_err(|m| key_error("thickness_axis", m))?,
        cos_range: range("cos_min", "cos_max", 0.0, 1.0)?,
        cos_axis: get("cos_axis")?.parse::<Axis>().map_err(|m| key_error("cos_axis", m))?,
        stack: FilmStack {
            eta_outer: index("n_outer")?,
            eta_film: index("n_film")?,
            eta_inner: index("n_inner")?,
        },
        illuminant: get("illuminant")?.parse::<Illuminant>().map_err(|m| key_error("illuminant", m))?,
        step_nm,
        precision: get("precision")?.parse::<Precision>().map_err(|m| key_error("precision", m))?,
        primaries,
        incoherent_tail: parse("incoherent_tail", get("incoherent_tail")?, "true or false")?,
    })
}
