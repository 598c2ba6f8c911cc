//! How a film crossing gets its colour on the CPU: from the LUT (as the shader samples it) or from
//! the direct f64 spectral sum (the reference).

use glam::Vec3;
use thinfilm_bake::lut::Lut;
use thinfilm_bake::{FilmStack, Spectrum};

/// What `--film` selects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilmMethod {
    Lut,
    Spectral,
}

impl FilmMethod {
    /// The shader's `params.film_method`.
    pub fn code(self) -> u32 {
        match self {
            FilmMethod::Lut => 0,
            FilmMethod::Spectral => 1,
        }
    }
}

impl std::str::FromStr for FilmMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "lut" => Ok(FilmMethod::Lut),
            "spectral" => Ok(FilmMethod::Spectral),
            _ => Err(format!("unknown film method '{s}' (expected lut or spectral)")),
        }
    }
}

/// The films of a scene, one per distinct film index ("layer"), ready to shade.
pub enum FilmShading<'a> {
    /// One LUT per layer, all of one spec (they share the shader's texture array).
    Lut(&'a [Lut]),
    /// One stack per layer, and the 1 nm spectral sum.
    Spectral { stacks: Vec<FilmStack>, spectrum: Spectrum },
}

impl FilmShading<'_> {
    /// Linear Rec.709 reflectance of film `layer` at thickness `d_nm` and cos(theta).
    pub fn reflectance(&self, layer: u32, d_nm: f32, cos_theta: f32) -> Vec3 {
        match self {
            FilmShading::Lut(luts) => Vec3::from_array(luts[layer as usize].sample(d_nm, cos_theta)),
            FilmShading::Spectral { stacks, spectrum } => {
                spectrum.film_rgb(&stacks[layer as usize], d_nm as f64, cos_theta as f64).as_vec3()
            }
        }
    }
}
