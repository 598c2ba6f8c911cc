//! The camera's weight for s and for p light along a ray of the real-time path (runtime/MODEL.md
//! §10, Eq. M1-M3): the ground truth's Mueller row (TRANSPORT.md, Eq. T1) cut to its intensity
//! and linear-polarisation parts in the frame of the last film crossed. Twin of `Weight` in
//! `shaders/trace.wgsl`.

use glam::Vec3;
use thinfilm_bake::Polarised;

/// How much the camera sees of light arriving along a ray, for s and for p (RGB each, Eq. M1),
/// and of its diagonal linear polarisation (w_U, RGB), in the frame whose s axis is `s_axis`
/// (zero: no frame yet, the weight is unpolarised).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weight {
    pub s: Vec3,
    pub p: Vec3,
    pub u: Vec3,
    pub s_axis: Vec3,
}

/// What a film crossing passes of s light, of p light and of the diagonal part: x is the real
/// part of a conj(b) in TRANSPORT.md's Eq. T3 (the film's Mueller matrix), whose imaginary part,
/// the film's retardance, the real-time path takes as 0 (Eq. M2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diattenuation {
    pub s: Vec3,
    pub p: Vec3,
    pub x: Vec3,
}

impl Diattenuation {
    /// A crossing that reflects `r` of s and of p light (each channel at most 1) and passes the
    /// rest: the reflected and the transmitted part, with x = sign sqrt(R_s R_p) and
    /// sqrt(T_s T_p) (Eq. M2) on the side of Brewster's angle that `sign` gives
    /// (`diagonal_sign`), or x = 0 where w_U is not carried (None).
    pub fn reflected_and_passed(r: Polarised<Vec3>, sign: Option<f32>) -> (Diattenuation, Diattenuation) {
        let t = Polarised { s: Vec3::ONE - r.s, p: Vec3::ONE - r.p };
        let (x_r, x_t) = match sign {
            Some(sign) => {
                let x = |f: Polarised<Vec3>| {
                    Vec3::from_array((f.s * f.p).max(Vec3::ZERO).to_array().map(f32::sqrt))
                };
                (sign * x(r), x(t))
            }
            None => (Vec3::ZERO, Vec3::ZERO),
        };
        (Diattenuation { s: r.s, p: r.p, x: x_r }, Diattenuation { s: t.s, p: t.p, x: x_t })
    }
}

/// The sign of a film's r_s conj(r_p) with its retardance taken as 0: that of the bare air-film
/// interface, -1 from normal incidence (where r_p = -r_s, TRANSPORT.md Eq. T3) to Brewster's
/// angle, cos theta_B = 1 / sqrt(1 + eta^2), where r_p passes through 0, and +1 beyond (Eq. M2).
pub fn diagonal_sign(cos_theta: f32, film_ior: f32) -> f32 {
    if cos_theta * cos_theta * (1.0 + film_ior * film_ior) > 1.0 {
        -1.0
    } else {
        1.0
    }
}

impl Weight {
    /// The camera's detector: intensity alone, in any frame.
    pub const DETECTOR: Weight = Weight { s: Vec3::ONE, p: Vec3::ONE, u: Vec3::ZERO, s_axis: Vec3::ZERO };

    /// The weight in the frame of a crossing whose s axis is `s_axis` (a unit vector normal to
    /// its plane of incidence, or zero at normal incidence, where s and p are one), met by a ray
    /// along `dir`: the intensity part kept, the linear part (w_Q, w_U) turned by 2 phi (Eq. M2,
    /// TRANSPORT.md Eq. T2), and w_U kept only if `diagonal`. Within one bubble every crossing
    /// of a chord shares a plane, cos 2 phi = +-1, and w_U stays 0.
    pub fn turned(self, s_axis: Vec3, dir: Vec3, diagonal: bool) -> Weight {
        if s_axis == Vec3::ZERO {
            return self;
        }
        // The light travels along -dir: sin phi = e . (k x s') with k = -dir (Eq. T2).
        let (cos_phi, sin_phi) = (self.s_axis.dot(s_axis), self.s_axis.dot(s_axis.cross(dir)));
        let (cos_2phi, sin_2phi) = (cos_phi * cos_phi - sin_phi * sin_phi, 2.0 * cos_phi * sin_phi);
        let (i, q) = (0.5 * (self.s + self.p), 0.5 * (self.s - self.p));
        let (q, u) = (q * cos_2phi - self.u * sin_2phi, q * sin_2phi + self.u * cos_2phi);
        Weight { s: i + q, p: i - q, u: if diagonal { u } else { Vec3::ZERO }, s_axis }
    }

    /// The weight before a film crossing that passes `f`.
    pub fn times(self, f: Diattenuation) -> Weight {
        Weight { s: self.s * f.s, p: self.p * f.p, u: self.u * f.x, s_axis: self.s_axis }
    }

    /// The largest magnitude over the channels and polarisations: what the cut (`REFLECTED_CUT`)
    /// reads. Twin of `weight_largest`.
    pub fn largest(self) -> f32 {
        self.s.abs().max(self.p.abs()).max_element()
    }

    /// What the camera sees of unpolarised radiance `l` arriving along the ray (Eq. M3).
    pub fn of(self, l: Vec3) -> Vec3 {
        0.5 * (self.s + self.p) * l
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground_truth::stokes::Rotation;

    const DIR: Vec3 = Vec3::Z;

    #[test]
    fn a_quarter_turn_swaps_s_and_p_and_a_half_turn_keeps_them() {
        let w = Weight { s: Vec3::splat(0.9), p: Vec3::splat(0.1), u: Vec3::ZERO, s_axis: Vec3::X };
        let quarter = w.turned(Vec3::Y, DIR, true);
        assert!((quarter.s - w.p).abs().max_element() < 1e-7 && (quarter.p - w.s).abs().max_element() < 1e-7);
        assert!(quarter.u.abs().max_element() < 1e-7);
        assert_eq!(w.turned(-Vec3::X, DIR, true).s, w.s);
    }

    #[test]
    fn an_eighth_of_a_turn_moves_the_linear_part_into_the_diagonal_and_back() {
        let w = Weight { s: Vec3::splat(0.9), p: Vec3::splat(0.1), u: Vec3::ZERO, s_axis: Vec3::X };
        let eighth = w.turned(Vec3::new(1.0, 1.0, 0.0).normalize(), DIR, true);
        assert!((eighth.s - eighth.p).abs().max_element() < 1e-6, "{eighth:?}");
        assert!((eighth.u - Vec3::splat(0.4)).abs().max_element() < 1e-6, "{eighth:?}");
        assert_eq!(eighth.of(Vec3::ONE), w.of(Vec3::ONE));
        let back = eighth.turned(Vec3::X, DIR, true);
        assert!((back.s - w.s).abs().max_element() < 1e-6 && (back.p - w.p).abs().max_element() < 1e-6);
        // Without the diagonal part, what the first turn moved there is lost (as before Eq. M2
        // kept it).
        let lost = w.turned(Vec3::new(1.0, 1.0, 0.0).normalize(), DIR, false).turned(Vec3::X, DIR, false);
        assert!((lost.s - lost.p).abs().max_element() < 1e-6, "{lost:?}");
    }

    #[test]
    fn a_turn_is_the_ground_truths_frame_rotation() {
        // Weight (s, p, u) is the row (w_I, w_Q, w_U, 0) with s = w_I + w_Q, p = w_I - w_Q (Eq. M1).
        let dir = Vec3::new(0.3, -0.5, 0.8).normalize();
        let axis = |angle: f32| {
            let (a, b) = (dir.any_orthonormal_vector(), dir.cross(dir.any_orthonormal_vector()));
            a * angle.cos() + b * angle.sin()
        };
        for (from, to) in
            [(0.1f32, 0.5f32), (0.2, 2.9), (1.0, -0.7), (2.0, 2.0 + std::f32::consts::FRAC_PI_2)]
        {
            let w = Weight {
                s: Vec3::splat(0.7),
                p: Vec3::splat(0.2),
                u: Vec3::splat(-0.15),
                s_axis: axis(from),
            };
            let turned = w.turned(axis(to), dir, true);
            let rotation = Rotation::between(axis(from).as_dvec3(), axis(to).as_dvec3(), -dir.as_dvec3());
            let [i, q, u, _] = rotation.apply(&[0.45, 0.25, -0.15, 0.0]);
            let want = Vec3::new((i + q) as f32, (i - q) as f32, u as f32);
            let got = Vec3::new(turned.s.x, turned.p.x, turned.u.x);
            assert!((got - want).abs().max_element() < 1e-6, "{from} -> {to}: {got} against {want}");
        }
    }

    #[test]
    fn the_diagonal_sign_changes_at_brewsters_angle() {
        let cos_brewster = 1.0 / (1.0f32 + 1.33 * 1.33).sqrt();
        assert_eq!(diagonal_sign(1.0, 1.33), -1.0);
        assert_eq!(diagonal_sign(cos_brewster + 1e-4, 1.33), -1.0);
        assert_eq!(diagonal_sign(cos_brewster - 1e-4, 1.33), 1.0);
        let r = Polarised { s: Vec3::splat(0.36), p: Vec3::splat(0.04) };
        let (reflected, passed) = Diattenuation::reflected_and_passed(r, Some(-1.0));
        assert!((reflected.x - Vec3::splat(-0.12)).abs().max_element() < 1e-6);
        assert!((passed.x - Vec3::splat((0.64f32 * 0.96).sqrt())).abs().max_element() < 1e-6);
    }
}
