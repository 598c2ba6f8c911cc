//! Spectral thin-film interference, written once: Fresnel coefficients, the Airy multiple-beam
//! sum, CIE integration to linear RGB (Rec.709, Rec.2020 or ACEScg), and the EXR lookup table that the renderer samples.
//! The model and its equations are in `MODEL.md` beside this crate.

pub mod accuracy;
pub mod airy;
pub mod atomic_file;
pub mod bake;
pub mod bands;
pub mod belcour;
pub mod cie;
pub mod coherence;
pub mod colour;
pub mod fresnel;
pub mod kinks;
pub mod lut;
pub mod lut_file;
pub mod measure;
pub mod method;
pub mod progress;
pub mod sizing;
pub mod spectral;
pub mod thin_film;
pub mod transform;

pub use airy::{FilmAtAngle, FilmStack, Polarised};
pub use cie::Illuminant;
pub use colour::Primaries;
pub use spectral::{Spectrum, WavelengthGrid};
