//! Environment radiance into the run's working primaries, once, at load: maps are read as linear
//! Rec.709 (or the primaries `EnvOptions::file_primaries` names), the built-in city map, the sky
//! and uniform colours are Rec.709, and the renderer transports light in `EnvOptions::working_primaries`.

use super::{EnvLevel, EnvOptions, EnvSource};
use thinfilm_bake::Primaries;

/// The primaries the source's radiance is given in.
pub(super) fn source_primaries(source: &EnvSource, options: &EnvOptions) -> Primaries {
    match source {
        EnvSource::File { .. } => options.file_primaries,
        EnvSource::City | EnvSource::Sky | EnvSource::Color(_) => Primaries::Rec709,
    }
}

/// Every texel of `level` re-expressed from `from` into `to` primaries with the matrix of
/// `bake/MODEL.md` Eq. 11b (Bradford between D65 and the ACES white). Rec.709 maps are inside
/// Rec.2020 and ACEScg, so they stay non-negative there.
pub fn into_primaries(mut level: EnvLevel, from: Primaries, to: Primaries) -> EnvLevel {
    if from == to {
        return level;
    }
    let convert = (to.from_rec709() * from.from_rec709().inverse()).as_mat3();
    for texel in &mut level.texels {
        let rgb = convert * glam::Vec3::new(texel[0], texel[1], texel[2]);
        texel[..3].copy_from_slice(&rgb.to_array());
    }
    level
}
