//! The lookup table: what it holds, how its axes map to texels, and the bilinear sampler that the
//! renderer's shader (`shaders/film_lut.wgsl`, `lut_sample`) runs, written here in the same f32
//! arithmetic so the CPU can return exactly what the GPU does.

use crate::airy::{FilmStack, Polarised};
use crate::cie::Illuminant;
use crate::colour::Primaries;
use crate::thin_film::ThinFilm;
use std::fmt;
use std::str::FromStr;

/// Bumped whenever the meaning of a header key or of the texels changes.
/// Version 2 adds the `primaries` key; version 1 files, which lack it, are Rec.709. Version 3
/// holds the reflectance of s and of p light apart (channels s.R, s.G, s.B, p.R, p.G, p.B);
/// the files before it hold their mean only, which the renderer cannot split again. Version 4
/// integrates the spectrum joined linearly between its samples (MODEL.md Eq. 8) and adds the
/// `incoherent_tail` key.
pub const FORMAT_VERSION: u32 = 4;

/// How a physical coordinate x in [min, max] maps to the normalised texture coordinate u in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// u = (x - min) / (max - min)
    Linear,
    /// u = (sqrt(x) - sqrt(min)) / (sqrt(max) - sqrt(min)): denser samples near min.
    Sqrt,
}

impl Axis {
    pub fn name(self) -> &'static str {
        match self {
            Axis::Linear => "linear",
            Axis::Sqrt => "sqrt",
        }
    }

    /// The shader's `axis_u`, selected by the same code (0 linear, 1 sqrt).
    pub fn code(self) -> u32 {
        match self {
            Axis::Linear => 0,
            Axis::Sqrt => 1,
        }
    }

    /// The coordinate along which samples are evenly spaced.
    pub fn warp(self, x: f64) -> f64 {
        match self {
            Axis::Linear => x,
            Axis::Sqrt => x.max(0.0).sqrt(),
        }
    }

    fn unwarp(self, y: f64) -> f64 {
        match self {
            Axis::Linear => y,
            Axis::Sqrt => y * y,
        }
    }

    /// Physical coordinate of sample i of n, samples on the end points (u = i / (n - 1)).
    pub fn sample_at(self, i: usize, n: usize, (min, max): (f64, f64)) -> f64 {
        let u = i as f64 / (n - 1) as f64;
        let (a, b) = (self.warp(min), self.warp(max));
        self.unwarp(a + (b - a) * u).clamp(min, max)
    }

    /// [a, b, c] with sample i of n at a + b i + c i^2 (up to rounding).
    pub fn polynomial(self, n: usize, (min, max): (f64, f64)) -> [f64; 3] {
        let steps = (n - 1) as f64;
        match self {
            Axis::Linear => [min, (max - min) / steps, 0.0],
            Axis::Sqrt => {
                let (a, k) = (min.sqrt(), (max.sqrt() - min.sqrt()) / steps);
                [min, 2.0 * a * k, k * k]
            }
        }
    }

    /// u of a physical coordinate, in f32 as the shader computes it.
    pub fn u_f32(self, x: f32, (min, max): (f32, f32)) -> f32 {
        let (x, a, b) = match self {
            Axis::Linear => (x, min, max),
            Axis::Sqrt => (x.max(0.0).sqrt(), min.sqrt(), max.sqrt()),
        };
        ((x - a) / (b - a)).clamp(0.0, 1.0)
    }
}

impl FromStr for Axis {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "linear" => Ok(Axis::Linear),
            "sqrt" => Ok(Axis::Sqrt),
            _ => Err(format!("unknown axis mapping '{s}' (expected linear or sqrt)")),
        }
    }
}

/// Storage precision of the texels in the EXR file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    Half,
    Float,
}

impl Precision {
    pub fn name(self) -> &'static str {
        match self {
            Precision::Half => "half",
            Precision::Float => "float",
        }
    }

    /// What a texel becomes once stored and decoded.
    pub fn round(self, v: f32) -> f32 {
        match self {
            Precision::Half => exr::prelude::f16::from_f32(v).to_f32(),
            Precision::Float => v,
        }
    }
}

impl FromStr for Precision {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "half" => Ok(Precision::Half),
            "float" => Ok(Precision::Float),
            _ => Err(format!("unknown precision '{s}' (expected half or float)")),
        }
    }
}

/// Everything that decides a LUT's texels, and so everything its header records.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LutSpec {
    /// Samples along film thickness (the image width).
    pub width: usize,
    /// Samples along cos(theta_1) (the image height; row 0 is cos_range.0).
    pub height: usize,
    pub thickness_nm: (f64, f64),
    pub thickness_axis: Axis,
    pub cos_range: (f64, f64),
    pub cos_axis: Axis,
    pub stack: FilmStack,
    pub illuminant: Illuminant,
    pub step_nm: f64,
    pub precision: Precision,
    /// The RGB space of the texels.
    pub primaries: Primaries,
    /// The last column holds the incoherent sum (Eq. 7) instead of the film at thickness_nm.1,
    /// which is where every row's colour has come within dE2000 0.01 of it for good
    /// (`coherence::coherence_limit`): the sampler clamps to that column, so thicker films
    /// take the incoherent sum.
    pub incoherent_tail: bool,
}

impl LutSpec {
    /// The default soap-film table: its size and axes are chosen by the measurements in the README.
    pub fn soap_default() -> Self {
        LutSpec {
            width: 1024,
            height: 256,
            thickness_nm: (0.0, 2000.0),
            thickness_axis: Axis::Sqrt,
            cos_range: (0.0, 1.0),
            cos_axis: Axis::Sqrt,
            stack: FilmStack::SOAP_BUBBLE,
            illuminant: Illuminant::D65,
            step_nm: 1.0,
            precision: Precision::Half,
            primaries: Primaries::Rec709,
            incoherent_tail: false,
        }
    }

    pub fn thickness_at(&self, column: usize) -> f64 {
        self.thickness_axis.sample_at(column, self.width, self.thickness_nm)
    }

    pub fn cos_at(&self, row: usize) -> f64 {
        self.cos_axis.sample_at(row, self.height, self.cos_range)
    }
}

/// A baked or loaded table: `texels[row * width + column]`, the colour of s and of p light's
/// reflectance, already rounded to the file precision, and the thin-film limit that its samplers
/// take for the thinnest films (`ThinFilm::covers`; None unless the film lies between like media).
#[derive(Clone, Debug, PartialEq)]
pub struct Lut {
    pub spec: LutSpec,
    pub texels: Vec<Polarised<[f32; 3]>>,
    pub thin_film: Option<ThinFilm>,
}

impl Lut {
    /// The table of `spec` holding `texels`, with the thin-film limit that its header implies
    /// (built from the spec's spectrum, so a file read back samples as the bake did).
    pub fn new(spec: LutSpec, texels: Vec<Polarised<[f32; 3]>>) -> Lut {
        let thin_film = ThinFilm::new(&spec.stack, &crate::bake::spectrum_for(&spec));
        Lut { spec, texels, thin_film }
    }

    /// Linear RGB reflectance (in `spec.primaries`) of s and of p light at (d, cos theta),
    /// bilinear between the four nearest samples, or for the thinnest films between like media
    /// (`ThinFilm::covers`) their thin-film limit (MODEL.md Eq. 25). The shader's `lut_sample`
    /// does the same operations in the same order.
    pub fn sample(&self, d_nm: f32, cos_theta: f32) -> Polarised<[f32; 3]> {
        if let Some(thin_film) = self.thin_film.as_ref().filter(|t| t.covers(d_nm)) {
            return thin_film.reflectance(d_nm, cos_theta);
        }
        Polarised { s: self.bilinear(d_nm, cos_theta, |t| t.s), p: self.bilinear(d_nm, cos_theta, |t| t.p) }
    }

    /// What unpolarised light reflects: the mean of s and p.
    pub fn sample_unpolarised(&self, d_nm: f32, cos_theta: f32) -> [f32; 3] {
        let r = self.sample(d_nm, cos_theta);
        std::array::from_fn(|c| 0.5 * (r.s[c] + r.p[c]))
    }

    /// The colour that `half` reads of each texel, bilinear between the four texels around
    /// (d, cos theta); twin of the shader's `lut_sample` lerps.
    fn bilinear(&self, d_nm: f32, cos_theta: f32, half: fn(&Polarised<[f32; 3]>) -> [f32; 3]) -> [f32; 3] {
        let ((x0, tx), (y0, ty)) = corner(&self.spec, d_nm, cos_theta);
        let at = |x: usize, y: usize| half(&self.texels[y * self.spec.width + x]);
        let lerp = |a: [f32; 3], b: [f32; 3], t: f32| std::array::from_fn(|c| a[c] + (b[c] - a[c]) * t);
        let bottom = lerp(at(x0, y0), at(x0 + 1, y0), tx);
        let top = lerp(at(x0, y0 + 1), at(x0 + 1, y0 + 1), tx);
        lerp(bottom, top, ty)
    }
}

/// The lower corner of the four samples of `spec`'s grid around (d, cos theta), and the weights
/// towards the upper ones; twin of the shader's `lut_corner`.
fn corner(spec: &LutSpec, d_nm: f32, cos_theta: f32) -> ((usize, f32), (usize, f32)) {
    let range = |(a, b): (f64, f64)| (a as f32, b as f32);
    let u = spec.thickness_axis.u_f32(d_nm, range(spec.thickness_nm));
    let v = spec.cos_axis.u_f32(cos_theta, range(spec.cos_range));
    (texel_and_weight(u, spec.width), texel_and_weight(v, spec.height))
}

/// The one of `texels` (row by row over `spec`'s grid) nearest (d, cos theta) along each of the
/// grid's axes: the band tables' sampler, twin of the shader's `band_sample`.
pub fn nearest<'a, T>(spec: &LutSpec, texels: &'a [T], d_nm: f32, cos_theta: f32) -> &'a T {
    let ((x0, tx), (y0, ty)) = corner(spec, d_nm, cos_theta);
    &texels[(y0 + usize::from(ty > 0.5)) * spec.width + x0 + usize::from(tx > 0.5)]
}

/// Lower texel index and interpolation weight of u in [0, 1] over n end-point samples.
fn texel_and_weight(u: f32, n: usize) -> (usize, f32) {
    let x = u * (n - 1) as f32;
    // `as usize` truncates and saturates at 0: the floor, without a call to libm's floor.
    let i = (x as usize).min(n - 2);
    (i, x - i as f32)
}

impl fmt::Display for LutSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}x{} {} LUT, d {}..{} nm ({}{}), cos {}..{} ({}), n {}|{}|{}, {} at {} nm, {}",
            self.width,
            self.height,
            self.precision.name(),
            self.thickness_nm.0,
            self.thickness_nm.1,
            self.thickness_axis.name(),
            if self.incoherent_tail { ", incoherent beyond" } else { "" },
            self.cos_range.0,
            self.cos_range.1,
            self.cos_axis.name(),
            self.stack.eta_outer,
            self.stack.eta_film,
            self.stack.eta_inner,
            self.illuminant,
            self.step_nm,
            self.primaries
        )
    }
}
