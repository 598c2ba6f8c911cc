//! The camera's weight for s and for p light along a ray of the real-time path (runtime/MODEL.md
//! §10, Eq. M1-M3): the ground truth's Mueller row (TRANSPORT.md, Eq. T1) cut to its intensity
//! and linear-polarisation parts in the frame of the last film crossed. Twin of `Weight` in
//! `shaders/trace.wgsl`.

use glam::Vec3;
use thinfilm_bake::bands::{BandMeans, SPECTRAL_BANDS};
use thinfilm_bake::Polarised;

/// The colour m_b of each spectral band (Eq. M8), in the run's primaries.
pub type BandColours = [Vec3; SPECTRAL_BANDS];

/// The colour sum_b m_b B_b of band values B (Eq. M8).
fn band_colour(m: &BandColours, b: &[f32; SPECTRAL_BANDS]) -> Vec3 {
    m.iter().zip(b).map(|(m, b)| *m * *b).sum()
}

/// What a weight or a crossing carries of the spectral bands (Eq. M9), for s and for p: the
/// product of the band means of the films crossed, and the product of their band colours. The
/// two differ by what the RGB product misses; for one film they agree and correct nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bands {
    pub means: BandMeans,
    pub colour: Polarised<Vec3>,
}

impl Bands {
    /// The factors of a crossing whose film has band means `r`: reflected r, passed 1 - r, whose
    /// colour is white less the reflected one's (the band colours sum to white, Eq. M8).
    pub fn reflected_and_passed(r: BandMeans, m: &BandColours) -> (Bands, Bands) {
        let colour = Polarised { s: band_colour(m, &r.s), p: band_colour(m, &r.p) };
        let passed = Bands {
            means: r.map(|r| r.map(|r| 1.0 - r)),
            colour: Polarised { s: Vec3::ONE - colour.s, p: Vec3::ONE - colour.p },
        };
        (Bands { means: r, colour }, passed)
    }

    fn times(self, f: Bands) -> Bands {
        let times = |a: [f32; SPECTRAL_BANDS], b: [f32; SPECTRAL_BANDS]| std::array::from_fn(|k| a[k] * b[k]);
        Bands {
            means: Polarised { s: times(self.means.s, f.means.s), p: times(self.means.p, f.means.p) },
            colour: Polarised { s: self.colour.s * f.colour.s, p: self.colour.p * f.colour.p },
        }
    }

    /// s and p mixed as `Weight::turned` mixes their RGB weights; the bands carry no w_U.
    fn turned(self, cos_2phi: f32) -> Bands {
        let mix = |s: f32, p: f32| {
            let (i, q) = (0.5 * (s + p), 0.5 * (s - p) * cos_2phi);
            (i + q, i - q)
        };
        let mut means = self.means;
        for k in 0..SPECTRAL_BANDS {
            (means.s[k], means.p[k]) = mix(self.means.s[k], self.means.p[k]);
        }
        let (i, q) =
            (0.5 * (self.colour.s + self.colour.p), 0.5 * (self.colour.s - self.colour.p) * cos_2phi);
        Bands { means, colour: Polarised { s: i + q, p: i - q } }
    }

    /// What the RGB product misses, per polarisation: the colour of the product of the band
    /// means less the product of the band colours (Eq. M9).
    fn correction(self, m: &BandColours) -> Polarised<Vec3> {
        Polarised {
            s: band_colour(m, &self.means.s) - self.colour.s,
            p: band_colour(m, &self.means.p) - self.colour.p,
        }
    }

    /// The mean of the two corrections, what unpolarised light sees (Eq. M3, M9).
    fn mean_correction(self, m: &BandColours) -> Vec3 {
        let sum: [f32; SPECTRAL_BANDS] = std::array::from_fn(|k| self.means.s[k] + self.means.p[k]);
        0.5 * (band_colour(m, &sum) - (self.colour.s + self.colour.p))
    }
}

/// How much the camera sees of light arriving along a ray, for s and for p (RGB each, Eq. M1),
/// and of its diagonal linear polarisation (w_U, RGB), in the frame whose s axis is `s_axis`
/// (zero: no frame yet, the weight is unpolarised).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weight {
    pub s: Vec3,
    pub p: Vec3,
    pub u: Vec3,
    pub s_axis: Vec3,
    /// The spectral bands (Eq. M9) of the films crossed, where they are carried; None before the
    /// first such film (every band passes whole, and nothing is corrected).
    pub bands: Option<Bands>,
}

/// What a film crossing passes of s light, of p light and of the diagonal part: x is the real
/// part of a conj(b) in TRANSPORT.md's Eq. T3 (the film's Mueller matrix), whose imaginary part,
/// the film's retardance, the real-time path takes as 0 (Eq. M2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diattenuation {
    pub s: Vec3,
    pub p: Vec3,
    pub x: Vec3,
    /// The crossing's band factors where the bands are carried (`Transport::bands`).
    pub bands: Option<Bands>,
}

impl Diattenuation {
    /// A crossing that reflects `r` of s and of p light (each channel at most 1) and passes the
    /// rest: the reflected and the transmitted part, with x = sign sqrt(R_s R_p) and
    /// sqrt(T_s T_p) (Eq. M2) on the side of Brewster's angle that `sign` gives
    /// (`diagonal_sign`), or x = 0 where w_U is not carried (None).
    /// With the film's band means and the band colours (`bands`), the factors carry the bands too.
    pub fn reflected_and_passed(
        r: Polarised<Vec3>,
        sign: Option<f32>,
        bands: Option<(BandMeans, &BandColours)>,
    ) -> (Diattenuation, Diattenuation) {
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
        let (b_r, b_t) = match bands {
            Some((means, m)) => {
                let (b_r, b_t) = Bands::reflected_and_passed(means, m);
                (Some(b_r), Some(b_t))
            }
            None => (None, None),
        };
        (
            Diattenuation { s: r.s, p: r.p, x: x_r, bands: b_r },
            Diattenuation { s: t.s, p: t.p, x: x_t, bands: b_t },
        )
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
    pub const DETECTOR: Weight =
        Weight { s: Vec3::ONE, p: Vec3::ONE, u: Vec3::ZERO, s_axis: Vec3::ZERO, bands: None };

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
        Weight {
            s: i + q,
            p: i - q,
            u: if diagonal { u } else { Vec3::ZERO },
            s_axis,
            bands: self.bands.map(|b| b.turned(cos_2phi)),
        }
    }

    /// The weight before a film crossing that passes `f`.
    pub fn times(self, f: Diattenuation) -> Weight {
        let bands = match (self.bands, f.bands) {
            (Some(w), Some(f)) => Some(w.times(f)),
            (w, f) => w.or(f),
        };
        Weight { s: self.s * f.s, p: self.p * f.p, u: self.u * f.x, s_axis: self.s_axis, bands }
    }

    /// The largest magnitude over the channels and polarisations: what the cut (`REFLECTED_CUT`)
    /// reads. Twin of `weight_largest`.
    pub fn largest(self) -> f32 {
        self.s.abs().max(self.p.abs()).max_element()
    }

    /// The RGB filters of s and of p light: the weights, corrected by the bands where they are
    /// carried (`band_colours`, Eq. M9).
    pub fn filters(self, band_colours: Option<&BandColours>) -> Polarised<Vec3> {
        match self.bands.zip(band_colours) {
            Some((bands, m)) => {
                let c = bands.correction(m);
                Polarised { s: self.s + c.s, p: self.p + c.p }
            }
            None => Polarised { s: self.s, p: self.p },
        }
    }

    /// What the camera sees of unpolarised radiance `l` arriving along the ray (Eq. M3).
    pub fn of(self, l: Vec3, band_colours: Option<&BandColours>) -> Vec3 {
        let f = 0.5 * (self.s + self.p);
        match self.bands.zip(band_colours) {
            Some((bands, m)) => (f + bands.mean_correction(m)) * l,
            None => f * l,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground_truth::stokes::Rotation;

    const DIR: Vec3 = Vec3::Z;

    /// A weight that sees mostly s light, in the frame whose s axis is x.
    const S_RICH: Weight =
        Weight { s: Vec3::splat(0.9), p: Vec3::splat(0.1), s_axis: Vec3::X, ..Weight::DETECTOR };

    #[test]
    fn a_quarter_turn_swaps_s_and_p_and_a_half_turn_keeps_them() {
        let w = S_RICH;
        let quarter = w.turned(Vec3::Y, DIR, true);
        assert!((quarter.s - w.p).abs().max_element() < 1e-7 && (quarter.p - w.s).abs().max_element() < 1e-7);
        assert!(quarter.u.abs().max_element() < 1e-7);
        assert_eq!(w.turned(-Vec3::X, DIR, true).s, w.s);
    }

    #[test]
    fn an_eighth_of_a_turn_moves_the_linear_part_into_the_diagonal_and_back() {
        let w = S_RICH;
        let eighth = w.turned(Vec3::new(1.0, 1.0, 0.0).normalize(), DIR, true);
        assert!((eighth.s - eighth.p).abs().max_element() < 1e-6, "{eighth:?}");
        assert!((eighth.u - Vec3::splat(0.4)).abs().max_element() < 1e-6, "{eighth:?}");
        assert_eq!(eighth.of(Vec3::ONE, None), w.of(Vec3::ONE, None));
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
                bands: None,
            };
            let turned = w.turned(axis(to), dir, true);
            let rotation = Rotation::between(axis(from).as_dvec3(), axis(to).as_dvec3(), -dir.as_dvec3());
            let [i, q, u, _] = rotation.apply(&[0.45, 0.25, -0.15, 0.0]);
            let want = Vec3::new((i + q) as f32, (i - q) as f32, u as f32);
            let got = Vec3::new(turned.s.x, turned.p.x, turned.u.x);
            assert!((got - want).abs().max_element() < 1e-6, "{from} -> {to}: {got} against {want}");
        }
    }

    /// Band colours that sum to white, as the spectrum's do (Eq. M8).
    const M: BandColours = [
        Vec3::new(0.04, -0.04, 0.27),
        Vec3::new(-0.23, 0.20, 0.84),
        Vec3::new(0.25, 0.87, -0.10),
        Vec3::new(0.94, -0.03, -0.01),
    ];

    /// The crossing factors of a film whose reflectance is `r` in band b for s light and half of
    /// it for p light, constant within each band.
    fn band_constant_film(r: [f32; SPECTRAL_BANDS], sign: Option<f32>) -> (Diattenuation, Diattenuation) {
        let means = Polarised { s: r, p: r.map(|r| 0.5 * r) };
        let rgb = Polarised { s: band_colour(&M, &means.s), p: band_colour(&M, &means.p) };
        Diattenuation::reflected_and_passed(rgb, sign, Some((means, &M)))
    }

    #[test]
    fn the_bands_leave_one_film_alone_and_make_a_product_of_band_constant_spectra_exact() {
        let r_1 = [0.10, 0.30, 0.05, 0.60];
        let r_2 = [0.40, 0.02, 0.25, 0.08];
        let (reflected_1, _) = band_constant_film(r_1, None);
        let (_, passed_2) = band_constant_film(r_2, None);
        let one = Weight::DETECTOR.times(reflected_1);
        let close = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 1e-6;
        assert!(close(one.filters(Some(&M)).s, one.s), "{one:?}");
        // Turned a quarter (s and p swap), one film is still its own colour.
        let quarter = Weight { s_axis: Vec3::X, ..one }.turned(Vec3::Y, DIR, false);
        let f = quarter.filters(Some(&M));
        assert!(close(f.s, quarter.s) && close(f.p, quarter.p), "{quarter:?}");
        // Light reflected by the first film and passed by the second: with spectra constant in
        // each band the colour of the product is sum_b m_b r_1 (1 - r_2), exactly.
        let two = one.times(passed_2);
        let want: [f32; SPECTRAL_BANDS] = std::array::from_fn(|b| r_1[b] * (1.0 - r_2[b]));
        let want = band_colour(&M, &want);
        assert!(close(two.filters(Some(&M)).s, want), "{:?} against {want}", two.filters(Some(&M)));
        // ... which the product of the RGB colours alone misses.
        assert!((two.s - want).abs().max_element() > 0.01, "{} against {want}", two.s);
        assert_eq!(two.filters(None).s, two.s);
    }

    #[test]
    fn the_diagonal_sign_changes_at_brewsters_angle() {
        let cos_brewster = 1.0 / (1.0f32 + 1.33 * 1.33).sqrt();
        assert_eq!(diagonal_sign(1.0, 1.33), -1.0);
        assert_eq!(diagonal_sign(cos_brewster + 1e-4, 1.33), -1.0);
        assert_eq!(diagonal_sign(cos_brewster - 1e-4, 1.33), 1.0);
        let r = Polarised { s: Vec3::splat(0.36), p: Vec3::splat(0.04) };
        let (reflected, passed) = Diattenuation::reflected_and_passed(r, Some(-1.0), None);
        assert!((reflected.x - Vec3::splat(-0.12)).abs().max_element() < 1e-6);
        assert!((passed.x - Vec3::splat((0.64f32 * 0.96).sqrt())).abs().max_element() < 1e-6);
    }
}
