//! How a film crossing gets its colour, on the CPU: each method the renderer offers, the same as
//! the shader computes it (`shaders/film_lut.wgsl`, `film_spectral.wgsl`, `film_belcour.wgsl`).

use glam::Vec3;
use thinfilm_bake::bands::{BandMeans, BandTables};
use thinfilm_bake::belcour::belcour_rgb;
use thinfilm_bake::lut::Lut;
pub use thinfilm_bake::method::{FilmMethod, CONSTANT_REFLECTANCE};
use thinfilm_bake::{FilmStack, Polarised, Spectrum};

/// The films of a scene, one per distinct film index ("layer"), ready to shade.
pub enum FilmShading<'a> {
    /// One LUT per layer, all of one spec (they share the shader's texture array), and the band
    /// tables of each layer where the bands are carried (else none).
    Lut { luts: &'a [Lut], bands: &'a [BandTables] },
    /// One stack per layer, and the wavelength samples to sum (f64, the reference).
    Spectral { stacks: &'a [FilmStack], spectrum: &'a Spectrum },
    /// One stack per layer, coloured by Belcour & Barla's analytic integration (f64).
    Belcour(&'a [FilmStack]),
    /// Every film the same colour.
    Constant(Vec3),
}

impl FilmShading<'_> {
    /// Linear RGB reflectance of film `layer` at thickness `d_nm` and cos(theta), for s and for
    /// p light. Belcour and Barla's integration and the constant colour have one value for both.
    pub fn reflectance(&self, layer: u32, d_nm: f32, cos_theta: f32) -> Polarised<Vec3> {
        let both = |rgb: Vec3| Polarised { s: rgb, p: rgb };
        match self {
            FilmShading::Lut { luts, .. } => {
                luts[layer as usize].sample(d_nm, cos_theta).map(Vec3::from_array)
            }
            FilmShading::Spectral { stacks, spectrum } => spectrum
                .film_rgb_polarised_at(&stacks[layer as usize].at(cos_theta as f64), d_nm as f64)
                .map(|rgb| rgb.as_vec3()),
            FilmShading::Belcour(stacks) => {
                both(belcour_rgb(&stacks[layer as usize], d_nm as f64, cos_theta as f64).as_vec3())
            }
            FilmShading::Constant(rgb) => both(*rgb),
        }
    }

    /// The band means of film `layer` (Eq. M7), where its band tables are held.
    pub fn band_means(&self, layer: u32, d_nm: f32, cos_theta: f32) -> Option<BandMeans> {
        match self {
            FilmShading::Lut { bands, .. } => bands.get(layer as usize).map(|b| b.sample(d_nm, cos_theta)),
            _ => None,
        }
    }

    /// The mean of s and p: what unpolarised light reflects.
    pub fn unpolarised(&self, layer: u32, d_nm: f32, cos_theta: f32) -> Vec3 {
        let r = self.reflectance(layer, d_nm, cos_theta);
        0.5 * (r.s + r.p)
    }

    /// Whether shading needs the film's thickness (the constant colour does not).
    pub fn needs_thickness(&self) -> bool {
        !matches!(self, FilmShading::Constant(_))
    }
}
