//! Colour spaces: XYZ to linear RGB in the working primaries for a given white (Rec.709, Rec.2020,
//! ACEScg), Bradford adaptation, CIELAB, and CIEDE2000 (MODEL.md, Eq. 11-13).

use glam::{DMat3, DVec2, DVec3};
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
    let f = |t: f64| if t > EPSILON { cbrt(t) } else { (KAPPA * t + 16.0) / 116.0 };
    let r = xyz / white_xyz;
    let (fx, fy, fz) = (f(r.x), f(r.y), f(r.z));
    DVec3::new(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz))
}

/// The cube root of a positive normal `x`, within 2 ulp of `f64::cbrt`: the exponent divided by
/// three in the bits (exact at 1) is within 6%, and three Halley steps y (y^3 + 2x) / (2y^3 + x),
/// each cubing the relative error, reach the last bits. Four times as fast as `f64::cbrt`, which
/// the error report calls three times a CIELAB conversion, six conversions a point.
fn cbrt(x: f64) -> f64 {
    const ONE_BITS: u64 = 0x3FF0_0000_0000_0000;
    let mut y = f64::from_bits(x.to_bits() / 3 + ONE_BITS / 3 * 2);
    for _ in 0..3 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y
}

/// cos and sin of the hue offsets in CIEDE2000's T (30, 6 and 63 degrees).
const COS_30: f64 = 0.866_025_403_784_438_6;
const SIN_30: f64 = 0.5;
const COS_6: f64 = 0.994_521_895_368_273_3;
const SIN_6: f64 = 0.104_528_463_267_653_47;
const COS_63: f64 = 0.453_990_499_739_546_8;
const SIN_63: f64 = 0.891_006_524_188_367_8;

/// CIEDE2000 colour difference (CIE 142-2001, k_L = k_C = k_H = 1, in Sharma, Wu & Dalal's
/// notation), with the hues handled as directions in the (a', b) plane instead of angles: the
/// hue difference Delta H' from the two directions' dot and cross products, the mean hue as their
/// bisector, and T's four cosines from the bisector's cos and sin by the multiple-angle formulas.
/// That leaves one atan2 (for Delta theta, the one term not periodic in the mean hue), one exp
/// and one sin, against eleven transcendental calls in the textbook form: the error report takes
/// three differences a point. Sharma's published pairs and `palette`'s textbook form check it.
pub fn delta_e_2000(lab_1: DVec3, lab_2: DVec3) -> f64 {
    const POW7_25: f64 = 6_103_515_625.0;
    let ab = |lab: DVec3| DVec2::new(lab.y, lab.z);
    let chroma_bar = 0.5 * (ab(lab_1).length() + ab(lab_2).length());
    let c7 = chroma_bar.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + POW7_25)).sqrt());
    let primed = |lab: DVec3| DVec2::new((1.0 + g) * lab.y, lab.z);
    let (w_1, w_2) = (primed(lab_1), primed(lab_2));
    let (c_1, c_2) = (w_1.length(), w_2.length());
    let c_12 = c_1 * c_2;
    let (dot, cross) = (w_1.dot(w_2), w_1.perp_dot(w_2));
    // Exactly opposite hues (no cross product, dot < 0) are the one case the directions leave
    // open: the standard takes Delta h' = h2' - h1' = +-180 degrees there, by which angle is larger.
    let opposite = c_12 > 0.0 && cross == 0.0 && dot < 0.0;
    let hue = |w: DVec2| w.y.atan2(w.x).rem_euclid(std::f64::consts::TAU);
    let turn = if opposite { hue(w_2) - hue(w_1) } else { cross };
    // Delta H' = 2 sqrt(C1' C2') sin(Delta h' / 2), Delta h' in [-180, 180]: by the half-angle
    // formula through cos(Delta h' / 2) where the hues are within 90 degrees, through
    // sin(Delta h' / 2) beyond, so that neither form cancels; 0 where a chroma is 0.
    let delta_big_h = if c_12 == 0.0 {
        0.0
    } else if dot >= 0.0 {
        cross * (2.0 / (c_12 + dot)).sqrt()
    } else {
        (2.0 * (c_12 - dot)).sqrt().copysign(turn)
    };
    // The mean hue h-bar' bisects the shorter arc between the hues (the standard's cases of
    // |h1' - h2'| up to and past 180 degrees), is a quarter turn from h1' towards h2' where they
    // are opposite, and is the other's hue where a chroma is 0.
    let bisector = if c_12 == 0.0 {
        w_1 + w_2
    } else if opposite {
        w_1.perp() * turn.signum()
    } else {
        w_1 * c_2 + w_2 * c_1
    };
    let length = bisector.length();
    let (cos_h, sin_h) = if length == 0.0 { (1.0, 0.0) } else { (bisector.x / length, bisector.y / length) };
    let h_bar_deg = bisector.y.atan2(bisector.x).to_degrees().rem_euclid(360.0);
    let (cos_2h, sin_2h) = (cos_h * cos_h - sin_h * sin_h, 2.0 * sin_h * cos_h);
    let (cos_3h, sin_3h) = (cos_2h * cos_h - sin_2h * sin_h, sin_2h * cos_h + cos_2h * sin_h);
    let (cos_4h, sin_4h) = (cos_2h * cos_2h - sin_2h * sin_2h, 2.0 * sin_2h * cos_2h);
    let t = 1.0 - 0.17 * (cos_h * COS_30 + sin_h * SIN_30)
        + 0.24 * cos_2h
        + 0.32 * (cos_3h * COS_6 - sin_3h * SIN_6)
        - 0.20 * (cos_4h * COS_63 + sin_4h * SIN_63);
    let l_bar_50_sq = (0.5 * (lab_1.x + lab_2.x) - 50.0).powi(2);
    let c_bar_prime = 0.5 * (c_1 + c_2);
    let s_l = 1.0 + 0.015 * l_bar_50_sq / (20.0 + l_bar_50_sq).sqrt();
    let s_c = 1.0 + 0.045 * c_bar_prime;
    let s_h = 1.0 + 0.015 * c_bar_prime * t;
    let delta_theta_deg = 30.0 * (-((h_bar_deg - 275.0) / 25.0).powi(2)).exp();
    let c7_prime = c_bar_prime.powi(7);
    let r_c = 2.0 * (c7_prime / (c7_prime + POW7_25)).sqrt();
    let r_t = -(2.0 * delta_theta_deg).to_radians().sin() * r_c;
    let (l, c, h) = ((lab_2.x - lab_1.x) / s_l, (c_2 - c_1) / s_c, delta_big_h / s_h);
    (l * l + c * c + h * h + r_t * c * h).sqrt()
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

    /// Sharma, Wu & Dalal's 34 pairs (data/ciede2000_sharma2005.csv), published to four decimals,
    /// each way round.
    #[test]
    fn delta_e_2000_reproduces_sharma_test_data() {
        let rows: Vec<[f64; 7]> = include_str!("../data/ciede2000_sharma2005.csv")
            .lines()
            .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|f| f.parse().expect("a number")).collect();
                v.try_into().expect("seven columns")
            })
            .collect();
        assert_eq!(rows.len(), 34);
        for [l_1, a_1, b_1, l_2, a_2, b_2, want] in rows {
            let (lab_1, lab_2) = (DVec3::new(l_1, a_1, b_1), DVec3::new(l_2, a_2, b_2));
            for got in [delta_e_2000(lab_1, lab_2), delta_e_2000(lab_2, lab_1)] {
                assert!((got - want).abs() <= 0.5e-4, "{lab_1} {lab_2}: {got} against {want}");
            }
        }
    }

    /// The textbook form (hue angles, eleven transcendental calls), as the `palette` crate writes
    /// it, at random pairs: near ones as the error report measures and far ones, neutral and
    /// vivid. They differ only where the mean hue is near 0 degrees, where `palette` takes
    /// h-bar' past 360 in Delta theta (the standard brings it back), and there by under 1e-5.
    #[test]
    fn delta_e_2000_is_the_textbook_form() {
        use palette::color_difference::Ciede2000;
        use rand::{RngExt, SeedableRng};
        type Lab = palette::Lab<palette::white_point::D65, f64>;
        let textbook = |a: DVec3, b: DVec3| Lab::new(a.x, a.y, a.z).difference(Lab::new(b.x, b.y, b.z));
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let mut worst = [0.0f64; 2];
        for i in 0..200_000 {
            let scale = [0.01, 1.0, 100.0][i % 3];
            let lab_1 = DVec3::new(
                rng.random_range(0.0..100.0),
                rng.random_range(-1.0..1.0) * scale,
                rng.random_range(-1.0..1.0) * scale,
            );
            let offset = [1e-3, 1.0, 50.0][i / 3 % 3];
            let lab_2 = lab_1
                + DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                ) * offset;
            let (got, want) = (delta_e_2000(lab_1, lab_2), textbook(lab_1, lab_2));
            let error = (got - want).abs() / want.max(1e-3);
            // palette's h-bar' is past 360 where the hues straddle 0 by the longer arc.
            let hue = |lab: DVec3| lab.z.atan2(lab.y).to_degrees().rem_euclid(360.0);
            let (h_1, h_2) = (hue(lab_1), hue(lab_2));
            let past_360 = (h_1 - h_2).abs() > 180.0 && h_1 + h_2 >= 360.0;
            worst[past_360 as usize] = worst[past_360 as usize].max(error);
            assert!(error <= if past_360 { 1e-5 } else { 1e-9 }, "{lab_1} {lab_2}: {got} against {want}");
        }
        eprintln!(
            "CIEDE2000 against the textbook form: worst relative difference {:.1e}, {:.1e} where palette's mean hue passes 360",
            worst[0], worst[1]
        );
    }

    #[test]
    fn cbrt_is_within_two_ulp() {
        for i in 0..1_000_000 {
            let x = 1e-3 * 1.00002f64.powi(i);
            let (got, want) = (cbrt(x), x.cbrt());
            assert!((got - want).abs() <= 2.0 * f64::EPSILON * want, "{x}: {got} against {want}");
        }
    }

    #[test]
    fn hue_offsets_are_their_angles() {
        for (deg, cos, sin) in [(30.0f64, COS_30, SIN_30), (6.0, COS_6, SIN_6), (63.0, COS_63, SIN_63)] {
            assert!((deg.to_radians().cos() - cos).abs() <= f64::EPSILON, "{deg}");
            assert!((deg.to_radians().sin() - sin).abs() <= f64::EPSILON, "{deg}");
        }
    }
}
