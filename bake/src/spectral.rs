//! Spectral integration of film reflectance against the CIE observer under an illuminant, straight
//! to linear RGB: Rec.709, or other primaries by `Spectrum::in_primaries` (MODEL.md, Eq. 10-11b).

use crate::airy::{bin_averages, AirySeries, FilmAtAngle, FilmStack, Hat, PastThird, Polarised};
use crate::cie::{cmf_xyz, Illuminant, LAMBDA_MAX_NM, LAMBDA_MIN_NM};
use crate::colour::{delta_e_2000, rec709_to_xyz, xyz_to_lab, Primaries, REC709_PRIMARIES_XY};
use glam::{DMat3, DVec3};

/// Where the spectrum is sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WavelengthGrid {
    /// 360, 360 + step, ... up to 830 nm: the CIE tabulation practice (step 1 is the reference).
    Step(f64),
    /// `n` equal bins over 360-830 nm, sampled at their centres: for few-sample methods.
    Count(usize),
}

/// One wavelength sample: its bin, and its weight in the spectrum's linear RGB.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpectralSample {
    pub lambda_nm: f64,
    pub bin_nm: f64,
    pub rgb_weight: DVec3,
}

/// A spectral sum ready to run: the samples, and the colour space they land in.
#[derive(Clone, Debug)]
pub struct Spectrum {
    pub illuminant: Illuminant,
    pub grid: WavelengthGrid,
    pub samples: Vec<SpectralSample>,
    /// XYZ of a perfect reflector (Y = 1), the white of the RGB space and of CIELAB.
    pub white_xyz: DVec3,
    pub rgb_to_xyz: DMat3,
    /// The RGB space of the weights (and so of `film_rgb`).
    pub primaries: Primaries,
}

impl Spectrum {
    pub fn new(illuminant: Illuminant, grid: WavelengthGrid) -> Self {
        let span = LAMBDA_MAX_NM - LAMBDA_MIN_NM;
        let (lambdas, bin_nm): (Vec<f64>, f64) = match grid {
            WavelengthGrid::Step(step) => {
                let n = (span / step + 1e-9).floor() as usize + 1;
                ((0..n).map(|k| LAMBDA_MIN_NM + k as f64 * step).collect(), step)
            }
            WavelengthGrid::Count(n) => {
                let bin = span / n as f64;
                ((0..n).map(|k| LAMBDA_MIN_NM + (k as f64 + 0.5) * bin).collect(), bin)
            }
        };
        let xyz_weights: Vec<DVec3> =
            lambdas.iter().map(|&l| DVec3::from_array(cmf_xyz(l)) * illuminant.spd(l)).collect();
        // k = 1 / sum(S y_bar): a perfect reflector has Y = 1 (Eq. 10).
        let k = 1.0 / xyz_weights.iter().map(|w| w.y).sum::<f64>();
        let white_xyz = xyz_weights.iter().sum::<DVec3>() * k;
        let rgb_to_xyz = rec709_to_xyz(white_xyz);
        let xyz_to_rgb = rgb_to_xyz.inverse();
        let samples = lambdas
            .iter()
            .zip(&xyz_weights)
            .map(|(&lambda_nm, &w)| SpectralSample { lambda_nm, bin_nm, rgb_weight: xyz_to_rgb * (w * k) })
            .collect();
        Spectrum { illuminant, grid, samples, white_xyz, rgb_to_xyz, primaries: Primaries::Rec709 }
    }

    /// The same sum in other primaries: every weight goes through the Rec.709-to-`primaries`
    /// matrix (Eq. 11b), so a perfect reflector stays (1, 1, 1) and XYZ is unchanged. The same
    /// primaries return the spectrum as it is, bit for bit.
    pub fn in_primaries(self, primaries: Primaries) -> Spectrum {
        if primaries == self.primaries {
            return self;
        }
        let convert = primaries.from_rec709() * self.primaries.from_rec709().inverse();
        let samples = self
            .samples
            .iter()
            .map(|s| SpectralSample { rgb_weight: convert * s.rgb_weight, ..*s })
            .collect();
        Spectrum { samples, rgb_to_xyz: self.rgb_to_xyz * convert.inverse(), primaries, ..self }
    }

    /// The CIE reference: 1 nm steps.
    pub fn reference(illuminant: Illuminant) -> Self {
        Spectrum::new(illuminant, WavelengthGrid::Step(1.0))
    }

    /// The classic three-wavelength shortcut: the film's monochromatic reflectance at one
    /// wavelength per channel, taken as that channel. The wavelengths are the dominant wavelengths
    /// of the Rec.709 primaries as seen from this illuminant's white (`dominant_wavelength`).
    pub fn rgb3(illuminant: Illuminant) -> Self {
        let reference = Spectrum::reference(illuminant);
        let white = reference.white_xyz / reference.white_xyz.element_sum();
        let samples = REC709_PRIMARIES_XY
            .iter()
            .enumerate()
            .map(|(c, &xy)| SpectralSample {
                lambda_nm: dominant_wavelength(xy, [white.x, white.y]),
                bin_nm: 0.0,
                rgb_weight: DVec3::from_array(std::array::from_fn(|i| (i == c) as u8 as f64)),
            })
            .collect();
        Spectrum { samples, ..reference }
    }

    /// Nodes for the colour of a spectrum that is smooth on their scale: `count` nodes evenly over
    /// 360-830 nm, each weighted so that the nodes' sum is this sum of the spectrum's cubic
    /// interpolant through them (MODEL.md Eq. 26). A node's weight gathers the samples' weights
    /// times its Lagrange basis polynomial over the four nodes around each sample.
    pub fn smooth_nodes(&self, count: usize) -> Vec<SpectralSample> {
        assert!(count >= 4, "a cubic needs four nodes");
        let spacing_nm = (LAMBDA_MAX_NM - LAMBDA_MIN_NM) / (count - 1) as f64;
        let mut nodes: Vec<SpectralSample> = (0..count)
            .map(|k| SpectralSample {
                lambda_nm: LAMBDA_MIN_NM + k as f64 * spacing_nm,
                bin_nm: 0.0,
                rgb_weight: DVec3::ZERO,
            })
            .collect();
        for sample in &self.samples {
            let x = (sample.lambda_nm - LAMBDA_MIN_NM) / spacing_nm;
            let first = (x.floor() as usize).saturating_sub(1).min(count - 4);
            for (a, node) in nodes.iter_mut().enumerate().skip(first).take(4) {
                let basis: f64 = (first..first + 4)
                    .filter(|&b| b != a)
                    .map(|b| (x - b as f64) / (a as f64 - b as f64))
                    .product();
                node.rgb_weight += sample.rgb_weight * basis;
            }
        }
        nodes
    }

    /// Linear RGB reflectance factor of the film (in `primaries`): the direct spectral sum.
    pub fn film_rgb(&self, stack: &FilmStack, d_nm: f64, cos_theta_1: f64) -> DVec3 {
        self.film_rgb_at(&stack.at(cos_theta_1), d_nm)
    }

    pub fn film_rgb_at(&self, film: &FilmAtAngle, d_nm: f64) -> DVec3 {
        self.film_rgb_polarised_at(film, d_nm).unpolarised()
    }

    /// The colour of the film's s and of its p reflectance: the direct spectral sum of each.
    pub fn film_rgb_polarised_at(&self, film: &FilmAtAngle, d_nm: f64) -> Polarised<DVec3> {
        self.samples.iter().fold(Polarised { s: DVec3::ZERO, p: DVec3::ZERO }, |sum, s| {
            let r = film.reflectance(d_nm, s.lambda_nm, s.bin_nm);
            Polarised { s: sum.s + s.rgb_weight * r.s, p: sum.p + s.rgb_weight * r.p }
        })
    }

    /// CIELAB of a linear RGB colour in `primaries`, white = the perfect reflector under this illuminant.
    pub fn lab(&self, rgb: DVec3) -> DVec3 {
        xyz_to_lab(self.rgb_to_xyz * rgb, self.white_xyz)
    }

    pub fn delta_e(&self, rgb_1: DVec3, rgb_2: DVec3) -> f64 {
        delta_e_2000(self.lab(rgb_1), self.lab(rgb_2))
    }
}

/// The direct spectral sum of a `Spectrum` laid out for many films: each sample's node
/// kappa_j, hat (`Hat::new`), hat moments and RGB weight one array each, so that a film's hat
/// means at every wavelength run in one vectorised pass (`airy::bin_averages`). Its colours are
/// `Spectrum::film_rgb_at`'s but for the order of the sum.
pub struct DirectSum<'a> {
    spectrum: &'a Spectrum,
    kappa: Vec<f64>,
    hats: Vec<Hat>,
    /// E[t], E[t^2], E[t^3], E[t^4] and the reach above, per sample.
    moments: Vec<[f64; 5]>,
    weight: [Vec<f64>; 3],
}

impl<'a> DirectSum<'a> {
    pub fn new(spectrum: &'a Spectrum) -> Self {
        let (kappa, hats): (Vec<f64>, Vec<Hat>) =
            spectrum.samples.iter().map(|s| Hat::new(s.lambda_nm, s.bin_nm)).unzip();
        let moments = hats.iter().map(Hat::low_moments).collect();
        let weight = std::array::from_fn(|c| spectrum.samples.iter().map(|s| s.rgb_weight[c]).collect());
        DirectSum { spectrum, kappa, hats, moments, weight }
    }

    /// The samples' nodes kappa_j: their phase per unit of `phase_nm` = 4 pi n2 cos(theta_2) d.
    pub fn centres(&self) -> &[f64] {
        &self.kappa
    }

    /// Linear RGB of s and of p light of a propagating film (`FilmAtAngle::propagating`'s series
    /// `airy`) whose bins have phasors `z` = (real parts, imaginary parts), one a sample, at
    /// `phase_nm` times `centres()`; `scratch` is reused.
    pub fn rgb_from_phasors(
        &self,
        airy: (&AirySeries, &AirySeries),
        phase_nm: f64,
        z: (&[f64], &[f64]),
        scratch: &mut Scratch,
    ) -> Polarised<DVec3> {
        let n = self.kappa.len();
        scratch.reflectance.resize(2 * n, 0.0);
        let (r_s, r_p) = scratch.reflectance.split_at_mut(n);
        let samples = (&self.kappa[..], &self.hats[..], &self.moments[..]);
        bin_averages(airy, phase_nm, samples, z, (r_s, r_p), &mut scratch.past_third);
        // Four partial sums a channel, so that the dot products vectorise.
        let rgb = |r: &[f64]| {
            DVec3::from_array(self.weight.each_ref().map(|w| {
                let mut acc = [0.0; 4];
                let (w_chunks, r_chunks) = (w.chunks_exact(4), r.chunks_exact(4));
                let tail: f64 =
                    w_chunks.remainder().iter().zip(r_chunks.remainder()).map(|(w, r)| w * r).sum();
                for (w, r) in w_chunks.zip(r_chunks) {
                    for j in 0..4 {
                        acc[j] += w[j] * r[j];
                    }
                }
                (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
            }))
        };
        Polarised { s: rgb(r_s), p: rgb(r_p) }
    }

    /// `Spectrum::film_rgb_polarised_at`, faster.
    pub fn film_rgb_polarised_at(&self, film: &FilmAtAngle, d_nm: f64) -> Polarised<DVec3> {
        match film.propagating() {
            Some((phase_per_nm, s, p)) if d_nm > 0.0 => {
                let phase_nm = phase_per_nm * d_nm;
                let (z_im, z_re): (Vec<f64>, Vec<f64>) =
                    self.kappa.iter().map(|c| (phase_nm * c).sin_cos()).unzip();
                self.rgb_from_phasors((&s, &p), phase_nm, (&z_re, &z_im), &mut Scratch::default())
            }
            _ => self.spectrum.film_rgb_polarised_at(film, d_nm),
        }
    }
}

/// The working arrays of `DirectSum::rgb_from_phasors`, reused from film to film.
#[derive(Default)]
pub struct Scratch {
    reflectance: Vec<f64>,
    past_third: [PastThird; 2],
}

/// The wavelength whose spectral colour lies on the ray from `white_xy` through `xy` (CIE 15:2004,
/// Sec. 9.1), found on the 1931 locus to 0.01 nm.
pub fn dominant_wavelength(xy: [f64; 2], white_xy: [f64; 2]) -> f64 {
    let direction = |p: [f64; 2]| (p[1] - white_xy[1]).atan2(p[0] - white_xy[0]);
    let target = direction(xy);
    let locus = |lambda: f64| {
        let [x, y, z] = cmf_xyz(lambda);
        [x / (x + y + z), y / (x + y + z)]
    };
    let steps = ((LAMBDA_MAX_NM - LAMBDA_MIN_NM) * 100.0) as usize;
    (0..=steps)
        .map(|i| LAMBDA_MIN_NM + i as f64 / 100.0)
        .min_by(|&a, &b| {
            let off = |l: f64| {
                (direction(locus(l)) - target).sin().abs() + (1.0 - (direction(locus(l)) - target).cos())
            };
            off(a).total_cmp(&off(b))
        })
        .expect("a non-empty locus")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rec709_primaries_have_their_published_dominant_wavelengths() {
        // The values usually quoted for the sRGB / Rec.709 primaries under D65: 611.3, 549.1, 464.3 nm.
        let spectrum = Spectrum::rgb3(Illuminant::D65);
        let lambdas: Vec<f64> = spectrum.samples.iter().map(|s| s.lambda_nm).collect();
        for (got, want) in lambdas.iter().zip([611.3, 549.1, 464.3]) {
            assert!((got - want).abs() < 0.2, "{lambdas:?}");
        }
    }

    /// The batched sum against the plain one, over the regimes a film can be in.
    #[test]
    fn the_direct_sum_gives_the_plain_sums_colours() {
        let stacks = [
            FilmStack::SOAP_BUBBLE,
            FilmStack::OIL_ON_WATER,
            FilmStack { eta_outer: 1.5, eta_film: 1.33, eta_inner: 1.0 },
        ];
        for spectrum in
            [Spectrum::reference(Illuminant::D65), Spectrum::new(Illuminant::A, WavelengthGrid::Count(16))]
        {
            let sum = DirectSum::new(&spectrum);
            for stack in stacks {
                for cos in [1.0, 0.6, 0.3, 0.02, 1e-4, 0.0] {
                    let film = stack.at(cos);
                    for d_nm in [0.0, 0.5, 40.0, 333.0, 2000.0, 1e5] {
                        let got = sum.film_rgb_polarised_at(&film, d_nm);
                        let want = spectrum.film_rgb_polarised_at(&film, d_nm);
                        for (got, want) in [(got.s, want.s), (got.p, want.p)] {
                            assert!(
                                (got - want).abs().max_element() < 1e-14,
                                "{stack:?} cos {cos} d {d_nm}: {got} {want}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn other_primaries_keep_white_and_xyz() {
        let stack = crate::FilmStack::SOAP_BUBBLE;
        for illuminant in Illuminant::ALL {
            let rec709 = Spectrum::reference(illuminant);
            for p in Primaries::ALL {
                let other = rec709.clone().in_primaries(p);
                let white: DVec3 = other.samples.iter().map(|s| s.rgb_weight).sum();
                assert!((white - DVec3::ONE).abs().max_element() < 1e-12, "{illuminant} {p}: {white}");
                for (d_nm, cos) in [(0.0, 1.0), (250.0, 0.7), (1200.0, 0.1)] {
                    let xyz_709 = rec709.rgb_to_xyz * rec709.film_rgb(&stack, d_nm, cos);
                    let xyz = other.rgb_to_xyz * other.film_rgb(&stack, d_nm, cos);
                    assert!((xyz - xyz_709).abs().max_element() < 1e-12, "{illuminant} {p} {d_nm} {cos}");
                }
            }
        }
    }
}
