//! Colour spaces: XYZ to linear RGB in the working primaries for a given white (Rec.709, Rec.2020,
//! ACEScg), Bradford adaptation, CIELAB, and CIEDE2000 (MODEL.md, Eq. 11-13).

use glam::{DMat3, DVec3};
use palette::color_difference::Ciede2000;
use std::str::FromStr;

/// ITU-R BT.709-6, Table 1, item 1.3: chromaticities (x, y) of the red, green and blue primaries.
pub const REC709_PRIMARIES_XY: [[f64; 2]; 3] = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];

/// The RGB spaces a LUT, a frame and the renderer's transport can be in (MODEL.md, Eq. 11b).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Primaries {
    /// ITU-R BT.709-6 (and sRGB), D65 white.
    Rec709,
    /// ITU-R BT.2020-2, Table 3, D65 white.
    Rec2020,
    /// ACES AP1 (Academy S-2014-004, ACEScg), the ACES white of SMPTE ST 2065-1 (~D60).
    AcesCg,
}

impl Primaries {
    pub const ALL: [Primaries; 3] = [Primaries::Rec709, Primaries::Rec2020, Primaries::AcesCg];

    pub fn name(self) -> &'static str {
        match self {
            Primaries::Rec709 => "rec709",
            Primaries::Rec2020 => "rec2020",
            Primaries::AcesCg => "acescg",
        }
    }

    /// Chromaticities (x, y) of the red, green and blue primaries, as published.
    pub fn primaries_xy(self) -> [[f64; 2]; 3] {
        match self {
            Primaries::Rec709 => REC709_PRIMARIES_XY,
            Primaries::Rec2020 => [[0.708, 0.292], [0.170, 0.797], [0.131, 0.046]],
            Primaries::AcesCg => [[0.713, 0.293], [0.165, 0.830], [0.128, 0.044]],
        }
    }

    /// Chromaticity (x, y) of the space's white: D65 as BT.709 and BT.2020 give it, and the ACES
    /// white of SMPTE ST 2065-1.
    pub fn white_xy(self) -> [f64; 2] {
        match self {
            Primaries::Rec709 | Primaries::Rec2020 => [0.3127, 0.3290],
            Primaries::AcesCg => [0.32168, 0.33767],
        }
    }

    /// Linear RGB in these primaries to XYZ, RGB (1, 1, 1) being the space's own white, Y = 1.
    pub fn to_xyz(self) -> DMat3 {
        rgb_to_xyz(self.primaries_xy(), xy_to_xyz(self.white_xy()))
    }

    /// Linear Rec.709 to these primaries (Eq. 11b): to XYZ, Bradford from D65 to the space's white
    /// where they differ, and into the space. Rec.709 itself is the identity, exactly.
    pub fn from_rec709(self) -> DMat3 {
        if self == Primaries::Rec709 {
            return DMat3::IDENTITY;
        }
        let adapt = bradford(xy_to_xyz(Primaries::Rec709.white_xy()), xy_to_xyz(self.white_xy()));
        self.to_xyz().inverse() * adapt * Primaries::Rec709.to_xyz()
    }
}

impl FromStr for Primaries {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Primaries::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| format!("unknown primaries '{s}' (expected rec709, rec2020 or acescg)"))
    }
}

impl std::fmt::Display for Primaries {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// XYZ with Y = 1 of a chromaticity (x, y).
pub fn xy_to_xyz([x, y]: [f64; 2]) -> DVec3 {
    DVec3::new(x / y, 1.0, (1.0 - x - y) / y)
}

/// Linear RGB to XYZ for primaries at `primaries_xy`, with the white scaled so that RGB (1, 1, 1)
/// is `white_xyz` exactly (SMPTE RP 177-1993, Sec. 3.3): the columns are the primaries, each scaled
/// by the factor that makes them add up to the white.
pub fn rgb_to_xyz(primaries_xy: [[f64; 2]; 3], white_xyz: DVec3) -> DMat3 {
    let primaries =
        DMat3::from_cols(xy_to_xyz(primaries_xy[0]), xy_to_xyz(primaries_xy[1]), xy_to_xyz(primaries_xy[2]));
    let scale = primaries.inverse() * white_xyz;
    primaries * DMat3::from_diagonal(scale)
}

/// Linear Rec.709 RGB to XYZ with RGB (1, 1, 1) at `white_xyz` (Eq. 11).
pub fn rec709_to_xyz(white_xyz: DVec3) -> DMat3 {
    rgb_to_xyz(REC709_PRIMARIES_XY, white_xyz)
}

/// Bradford cone response (Lam 1985, as tabulated by Lindbloom): rows are the sharpened cones'
/// responses to X, Y, Z.
const BRADFORD: DMat3 = DMat3::from_cols_array(&[
    0.8951, -0.7502, 0.0389, // column X
    0.2664, 1.7135, -0.0685, // column Y
    -0.1614, 0.0367, 1.0296, // column Z
]);

/// Bradford chromatic adaptation of XYZ from the white `from_xyz` to the white `to_xyz` (Eq. 11c):
/// a von Kries scaling of the Bradford cone responses, so that `from_xyz` maps to `to_xyz`.
pub fn bradford(from_xyz: DVec3, to_xyz: DVec3) -> DMat3 {
    let gain = (BRADFORD * to_xyz) / (BRADFORD * from_xyz);
    BRADFORD.inverse() * DMat3::from_diagonal(gain) * BRADFORD
}

/// CIE 1976 L*a*b* relative to `white_xyz` (CIE 15:2004, Eq. 8.3-8.6). Negative tristimulus values
/// (out-of-gamut colours carried signed) go through the linear branch, which stays defined.
pub fn xyz_to_lab(xyz: DVec3, white_xyz: DVec3) -> DVec3 {
    const EPSILON: f64 = 216.0 / 24389.0;
    const KAPPA: f64 = 24389.0 / 27.0;
    let f = |t: f64| if t > EPSILON { t.cbrt() } else { (KAPPA * t + 16.0) / 116.0 };
    let r = xyz / white_xyz;
    let (fx, fy, fz) = (f(r.x), f(r.y), f(r.z));
    DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

/// CIEDE2000 colour difference (CIE 142-2001), as implemented by the `palette` crate.
pub fn delta_e_2000(lab_1: DVec3, lab_2: DVec3) -> f64 {
    // The white point type parameter does not enter the difference formula.
    type Lab = palette::Lab<palette::white_point::D65, f64>;
    Lab::new(lab_1.x, lab_1.y, lab_1.z).difference(Lab::new(lab_2.x, lab_2.y, lab_2.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65_matrix_matches_the_published_one() {
        // IEC 61966-2-1 (sRGB), Eq. F.7 rounds this matrix to four decimals.
        let published = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
        assert_matrix(Primaries::Rec709.to_xyz(), published, 6e-5);
    }

    fn assert_matrix(m: DMat3, published: [[f64; 3]; 3], tolerance: f64) {
        for (r, row) in published.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert!((m.row(r)[c] - v).abs() < tolerance, "row {r} col {c}: {} against {v}", m.row(r)[c]);
            }
        }
    }

    #[test]
    fn ap1_matrix_matches_the_aces_one() {
        // Academy S-2014-004 (ACEScg), Sec. 4.1.2: AP1 to XYZ, published to ten decimals.
        let published = [
            [0.6624541811, 0.1340042065, 0.1561876870],
            [0.2722287168, 0.6740817658, 0.0536895174],
            [-0.0055746495, 0.0040607335, 1.0103391003],
        ];
        assert_matrix(Primaries::AcesCg.to_xyz(), published, 1e-9);
    }

    #[test]
    fn rec709_to_rec2020_matches_bt2087() {
        // ITU-R BT.2087-0, Eq. 4 (same D65 white: no adaptation), four decimals.
        let published = [[0.6274, 0.3293, 0.0433], [0.0691, 0.9195, 0.0114], [0.0164, 0.0880, 0.8956]];
        assert_matrix(Primaries::Rec2020.from_rec709(), published, 6e-5);
    }

    #[test]
    fn rec709_to_acescg_matches_the_published_bradford_matrix() {
        // Rec.709 (D65) to ACEScg with Bradford adaptation, as the ACES OpenColorIO configs give
        // it ("Utility - Linear - sRGB" to ACEScg), to four decimals.
        let published = [[0.6131, 0.3395, 0.0474], [0.0702, 0.9164, 0.0135], [0.0206, 0.1096, 0.8698]];
        assert_matrix(Primaries::AcesCg.from_rec709(), published, 6e-5);
        for p in Primaries::ALL {
            let white = p.from_rec709() * DVec3::ONE;
            assert!((white - DVec3::ONE).abs().max_element() < 1e-12, "{p}: white {white}");
        }
        assert_eq!(Primaries::Rec709.from_rec709(), DMat3::IDENTITY);
    }

    #[test]
    fn bradford_d65_to_d50_matches_lindblooms_matrix() {
        // Lindbloom, "Chromatic Adaptation", Bradford D65 to D50 with his whites.
        let d65 = DVec3::new(0.95047, 1.0, 1.08883);
        let d50 = DVec3::new(0.96422, 1.0, 0.82521);
        let published = [
            [1.0478112, 0.0228866, -0.0501270],
            [0.0295424, 0.9904844, -0.0170491],
            [-0.0092345, 0.0150436, 0.7521316],
        ];
        assert_matrix(bradford(d65, d50), published, 1e-6);
    }

    #[test]
    fn primaries_parse_by_name_only() {
        for p in Primaries::ALL {
            assert_eq!(p.name().parse::<Primaries>(), Ok(p));
        }
        assert!("aces".parse::<Primaries>().unwrap_err().contains("expected rec709, rec2020 or acescg"));
    }

    #[test]
    fn delta_e_2000_reproduces_sharma_test_data() {
        // Sharma, Wu & Dalal 2005, Table 1, pairs 1, 7 and 17.
        let cases = [
            ([50.0, 2.6772, -79.7751], [50.0, 0.0, -82.7485], 2.0425),
            ([50.0, 0.0, 0.0], [50.0, -1.0, 2.0], 2.3669),
            ([50.0, 2.5, 0.0], [73.0, 25.0, -18.0], 27.1492),
        ];
        for (a, b, want) in cases {
            let got = delta_e_2000(DVec3::from_array(a), DVec3::from_array(b));
            assert!((got - want).abs() < 1e-4, "{a:?} {b:?}: {got}");
        }
    }
}
