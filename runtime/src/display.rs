//! From the working primaries to a display's Rec.709 / sRGB primaries for the PNG output, with the
//! gamut mapping of `runtime/MODEL.md` §9: a colour outside Rec.709 is moved toward the grey of
//! its own luminance until no channel is negative, so it keeps its luminance and its hue, where a
//! per-channel clip of the negative channel would brighten it and turn its hue.

use glam::{Mat3, Vec3};
use thinfilm_bake::Primaries;

/// The Y row of the Rec.709 RGB-to-XYZ matrix (ITU-R BT.709-6, item 3.2): luminance of linear
/// Rec.709 RGB.
pub const REC709_LUMINANCE: Vec3 = Vec3::new(0.2126, 0.7152, 0.0722);

/// The matrix from linear RGB in `primaries` to linear Rec.709 (`bake/MODEL.md` Eq. 11b, inverted).
pub fn to_rec709(primaries: Primaries) -> Mat3 {
    primaries.from_rec709().inverse().as_mat3()
}

/// MODEL.md §9, Eq. (9.1): c' = Y + t (c - Y), with Y the luminance of c and t the largest value in
/// [0, 1] with no channel of c' below 0, t = Y / (Y - min(c)). A colour of no luminance becomes
/// black; one already inside the gamut is returned as it is.
pub fn into_rec709_gamut(rgb: Vec3) -> Vec3 {
    let min = rgb.min_element();
    if min >= 0.0 {
        return rgb;
    }
    let luminance = REC709_LUMINANCE.dot(rgb);
    if luminance <= 0.0 {
        return Vec3::ZERO;
    }
    let t = luminance / (luminance - min);
    (Vec3::splat(luminance) + (rgb - Vec3::splat(luminance)) * t).max(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;
    use thinfilm_bake::spectral::dominant_wavelength;

    /// Chromaticity (x, y) of a linear Rec.709 colour.
    fn xy(rgb: Vec3) -> [f64; 2] {
        let xyz = Primaries::Rec709.to_xyz() * rgb.as_dvec3();
        [xyz.x / xyz.element_sum(), xyz.y / xyz.element_sum()]
    }

    #[test]
    fn an_out_of_gamut_colour_keeps_its_hue_and_luminance_where_a_clip_does_not() {
        let d65 = Primaries::Rec709.white_xy();
        // A saturated thin-film green-cyan seen in ACEScg, outside Rec.709 (negative red).
        let acescg = Vec3::new(0.05, 0.30, 0.22);
        let before = to_rec709(Primaries::AcesCg) * acescg;
        assert!(before.x < 0.0, "{before}");
        let after = into_rec709_gamut(before);
        let clipped = before.max(Vec3::ZERO);
        println!("ACEScg {acescg} -> Rec.709 {before} -> mapped {after}, clipped {clipped}");
        assert!(after.min_element() >= 0.0 && after.min_element() < 1e-6, "{after}");
        assert!((REC709_LUMINANCE.dot(after) - REC709_LUMINANCE.dot(before)).abs() < 1e-6);
        let hue = |c: Vec3| dominant_wavelength(xy(c), d65);
        assert!((hue(after) - hue(before)).abs() < 0.05, "{} against {}", hue(after), hue(before));
        assert!((hue(clipped) - hue(before)).abs() > 1.0, "a clip turns it: {}", hue(clipped));
        assert!(REC709_LUMINANCE.dot(clipped) > REC709_LUMINANCE.dot(before) + 1e-3);
    }

    #[test]
    fn colours_in_gamut_pass_unchanged_and_none_go_negative() {
        for rgb in [Vec3::new(0.2, 0.5, 0.1), Vec3::ZERO, Vec3::splat(3.0)] {
            assert_eq!(into_rec709_gamut(rgb), rgb);
        }
        assert_eq!(into_rec709_gamut(Vec3::new(-1.0, 0.1, 0.0)), Vec3::ZERO);
        assert_eq!(to_rec709(Primaries::Rec709), Mat3::IDENTITY);
        let grey = to_rec709(Primaries::AcesCg) * Vec3::splat(0.5);
        assert!((grey - Vec3::splat(0.5)).abs().max_element() < 1e-6, "white stays white: {grey}");
    }
}
