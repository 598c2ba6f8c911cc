//! Colour spaces: XYZ to linear Rec.709 for a given white, CIELAB, and CIEDE2000 (MODEL.md, Eq. 11-13).

use glam::{DMat3, DVec3};
use palette::color_difference::Ciede2000;

/// ITU-R BT.709-6, Table 1, item 1.3: chromaticities (x, y) of the red, green and blue primaries.
pub const REC709_PRIMARIES_XY: [[f64; 2]; 3] = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];

/// Linear Rec.709 RGB to XYZ, with the white scaled so that RGB (1, 1, 1) is `white_xyz` exactly
/// (SMPTE RP 177-1993, Sec. 3.3): the columns are the primaries, each scaled by the factor that
/// makes them add up to the white.
pub fn rec709_to_xyz(white_xyz: DVec3) -> DMat3 {
    let column = |[x, y]: [f64; 2]| DVec3::new(x / y, 1.0, (1.0 - x - y) / y);
    let primaries = DMat3::from_cols(
        column(REC709_PRIMARIES_XY[0]),
        column(REC709_PRIMARIES_XY[1]),
        column(REC709_PRIMARIES_XY[2]),
    );
    let scale = primaries.inverse() * white_xyz;
    primaries * DMat3::from_diagonal(scale)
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
        let white = DVec3::new(0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290);
        let m = rec709_to_xyz(white);
        let published = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
        for (r, row) in published.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert!((m.row(r)[c] - v).abs() < 6e-5, "row {r} col {c}: {}", m.row(r)[c]);
            }
        }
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
