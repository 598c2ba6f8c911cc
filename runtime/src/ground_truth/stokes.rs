//! Polarisation along a path, as Mueller row vectors propagated from the camera outward
//! (`runtime/TRANSPORT.md`, Eq. T1-T5). A row vector w weighs the Stokes vector S of the light
//! arriving on its segment: the camera measures w . S. Each segment's Stokes frame is (e, k x e),
//! k the direction the light travels (against the traced ray), e perpendicular to it.

use glam::DVec3;
use num_complex::Complex64;

/// (w_I, w_Q, w_U, w_V): how much the camera sees of each Stokes component (Eq. T1).
pub type Row = [f64; 4];

/// What the camera's detector weighs: intensity alone, in any frame.
pub const DETECTOR: Row = [1.0, 0.0, 0.0, 0.0];

/// A film crossing in its own s-p frame, Jones matrix diag(a, b): the Mueller matrix
/// [[A, B, 0, 0], [B, A, 0, 0], [0, 0, x, y], [0, 0, -y, x]] with A, B = (|a|^2 +- |b|^2) / 2 and
/// x + i y = a conj(b) (Eq. T3).
#[derive(Clone, Copy, Debug)]
pub struct Diattenuator {
    a: f64,
    b: f64,
    cross: Complex64,
}

impl Diattenuator {
    /// From the intensities |a|^2 (s) and |b|^2 (p) and the cross term a conj(b).
    pub fn new(s: f64, p: f64, cross: Complex64) -> Self {
        Diattenuator { a: 0.5 * (s + p), b: 0.5 * (s - p), cross }
    }

    /// w M (Eq. T4).
    pub fn apply(&self, w: &Row) -> Row {
        let Complex64 { re: x, im: y } = self.cross;
        [
            w[0] * self.a + w[1] * self.b,
            w[0] * self.b + w[1] * self.a,
            w[2] * x - w[3] * y,
            w[2] * y + w[3] * x,
        ]
    }
}

/// A change of Stokes frame about the direction of travel (Eq. T2).
#[derive(Clone, Copy, Debug)]
pub struct Rotation {
    cos_2phi: f64,
    sin_2phi: f64,
}

/// Below this, sin(2 phi) is taken as 0: the frames of one plane of incidence, which rounding
/// would otherwise leave 1e-16 apart. What it drops is at most this fraction of w_Q per crossing.
const SNAP: f64 = 1e-12;

impl Rotation {
    /// From the frame (`from`, k x `from`) to (`to`, k x `to`), for light travelling along unit
    /// `k`; `from` and `to` are unit vectors perpendicular to k. phi is the angle with
    /// from = cos(phi) to + sin(phi) (k x to).
    pub fn between(from: DVec3, to: DVec3, k: DVec3) -> Self {
        let (cos_phi, sin_phi) = (from.dot(to), from.dot(k.cross(to)));
        let norm = cos_phi * cos_phi + sin_phi * sin_phi;
        let (cos_2phi, sin_2phi) =
            ((cos_phi * cos_phi - sin_phi * sin_phi) / norm, 2.0 * cos_phi * sin_phi / norm);
        if sin_2phi.abs() < SNAP {
            Rotation { cos_2phi: cos_2phi.signum(), sin_2phi: 0.0 }
        } else {
            Rotation { cos_2phi, sin_2phi }
        }
    }

    /// w Rot(phi): the row vector of the old frame, for Stokes vectors in the new one (Eq. T2).
    pub fn apply(&self, w: &Row) -> Row {
        let (c, s) = (self.cos_2phi, self.sin_2phi);
        [w[0], w[1] * c - w[2] * s, w[1] * s + w[2] * c, w[3]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotation_by_a_quarter_turn_swaps_the_sign_of_q() {
        let (k, e) = (DVec3::Z, DVec3::X);
        let quarter = Rotation::between(e, k.cross(e), k);
        assert_eq!(quarter.apply(&[1.0, 0.5, 0.25, 0.1]), [1.0, -0.5, -0.25, 0.1]);
        let same = Rotation::between(e, -e, k);
        assert_eq!(same.apply(&[1.0, 0.5, 0.25, 0.1]), [1.0, 0.5, 0.25, 0.1]);
        // An eighth of a turn moves Q into U entirely.
        let (c, s) = (std::f64::consts::FRAC_1_SQRT_2, std::f64::consts::FRAC_1_SQRT_2);
        let eighth = Rotation::between(e, e * c - k.cross(e) * s, k);
        let w = eighth.apply(&[1.0, 1.0, 0.0, 0.0]);
        assert!((w[1]).abs() < 1e-15 && (w[2].abs() - 1.0).abs() < 1e-15, "{w:?}");
    }

    #[test]
    fn a_lossless_crossing_conserves_the_intensity_weight() {
        // R + T = 1 per polarisation: the reflected and transmitted rows share w_I exactly.
        let (r_s, r_p) = (0.3, 0.1);
        let reflect = Diattenuator::new(r_s, r_p, Complex64::new(-0.15, 0.05));
        let transmit = Diattenuator::new(1.0 - r_s, 1.0 - r_p, Complex64::new(0.8, 0.1));
        let w = [1.0, -0.4, 0.3, 0.2];
        let total = reflect.apply(&w)[0] + transmit.apply(&w)[0];
        assert!((total - w[0]).abs() < 1e-15);
    }
}
