//! Belcour & Barla's analytic spectral integration of thin-film interference (MODEL.md, Eq. 14-18):
//! L. Belcour and P. Barla, "A Practical Extension to Microfacet Theory for the Modeling of Varying
//! Iridescence", ACM Transactions on Graphics 36(4), article 65 (SIGGRAPH 2017), the model behind
//! glTF's KHR_materials_iridescence.
//!
//! The Airy sum (the paper's Eq. 3, MODEL.md Eq. 5) is rewritten as a Fourier series in the phase
//! 2 pi D / lambda of the optical path difference D (the paper's Sec. 4, "analytical spectral
//! integration"): a constant term, the incoherent sum, and harmonics m = 1, 2, ... whose
//! amplitudes fall as (R12 R23)^(m/2). Each harmonic is a cosine in 1 / lambda, so its integral
//! against a colour matching function is that function's Fourier transform at m D, which the
//! paper fits with Gaussians (its `evalSensitivity`; `SENSITIVITY_FIT` here). As in the paper's
//! code the sum stops at m = 3, s and p are summed apart and averaged, and the indices are taken
//! as constant over the spectrum.
//!
//! White: the sensitivities are the bare CIE 1931 functions, with no illuminant in the integral,
//! so the method sees equal-energy light (illuminant E). The paper's code converts its XYZ to
//! CIE 1931 RGB with the matrix for an E white, so that a perfect reflector is neutral.
//! KHR_materials_iridescence converts with the sRGB matrix instead, whose white is D65: it turns
//! the E white of the harmonics into RGB (1.205, 0.948, 0.909) while it adds the constant term as
//! a neutral grey, two whites in one sum. Here XYZ goes to linear Rec.709 with the primaries'
//! matrix scaled to the E white of the CIE tables (SMPTE RP 177, as `Spectrum` builds it for any
//! illuminant): the paper's white convention with this crate's primaries. So the result is the
//! film's colour under illuminant E, comparable with `Spectrum::reference(Illuminant::E)`, and a
//! colourless film is grey. Out-of-gamut colours stay signed as the reference's do, where the
//! paper's code clamps to [0, 1] and glTF's to >= 0.

use crate::airy::FilmStack;
use crate::cie::{cmf_xyz, LAMBDA_MAX_NM, LAMBDA_MIN_NM};
use crate::colour::rec709_to_xyz;
use crate::fresnel::{cos_theta_in, fresnel_r};
use glam::{DMat3, DVec3};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Harmonics summed after the constant term: m = 1..=HARMONICS (the paper's code stops at 3).
pub const HARMONICS: u32 = 3;

/// One Gaussian of the fit, in SI units as published: it adds
/// `amplitude sqrt(2 pi variance) cos(wavenumber phase + shift) exp(-variance phase^2)` to one
/// tristimulus value, with phase = 2 pi D for an optical path difference D in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensitivityLobe {
    /// The tristimulus value it adds to: 0 X, 1 Y, 2 Z.
    pub channel: usize,
    /// `val`: with sqrt(2 pi var), the lobe's share of the function's integral over lambda in metres.
    pub amplitude: f64,
    /// `pos`: where the function sits in wavenumber 1 / lambda, in 1/m.
    pub wavenumber_per_m: f64,
    /// `var`: how fast the transform falls with D, in 1/m^2.
    pub variance_per_m2: f64,
}

/// The paper's fit of the Fourier transforms of the CIE 1931 colour matching functions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensitivityFit {
    /// One Gaussian each for X, Y and Z, and a second one for X (its blue lobe near 440 nm).
    pub lobes: [SensitivityLobe; 4],
    /// The normalisation: the integral of y_bar over lambda, in metres, so that S_Y(0) = 1.
    pub y_integral_m: f64,
}

/// The Gaussian fits of the sensitivities' Fourier transforms, in the paper's supplemental code
/// (`evalSensitivity` in supplemental-code.zip, hal-01518344; the lobes as (channel, val, pos,
/// var), and the divisor): the values that KHR_materials_iridescence's implementation notes
/// repeat. `shaders/film_belcour.wgsl` holds the same numbers, which the test
/// `shader_twins::belcour_wgsl_constants_equal_the_rust_table` keeps equal.
pub const SENSITIVITY_FIT: SensitivityFit = SensitivityFit {
    lobes: [
        lobe(0, 5.4856e-13, 1.6810e6, 4.3278e9),
        lobe(1, 4.4201e-13, 1.7953e6, 9.3046e9),
        lobe(2, 5.2481e-13, 2.2084e6, 6.6121e9),
        lobe(0, 9.7470e-14, 2.2399e6, 4.5282e9),
    ],
    y_integral_m: 1.0685e-7,
};

const fn lobe(
    channel: usize,
    amplitude: f64,
    wavenumber_per_m: f64,
    variance_per_m2: f64,
) -> SensitivityLobe {
    SensitivityLobe { channel, amplitude, wavenumber_per_m, variance_per_m2 }
}

/// The sensitivity S(D, psi) = int cmf(lambda) cos(2 pi D / lambda + psi) d lambda / int y_bar d lambda
/// (Eq. 16) for an optical path difference `opd_nm`, as XYZ, from the Gaussian fit (Eq. 17).
pub fn sensitivity(opd_nm: f64, shift: f64) -> DVec3 {
    let phase = 2.0 * PI * opd_nm * 1e-9;
    let mut xyz = [0.0; 3];
    for lobe in &SENSITIVITY_FIT.lobes {
        let v = lobe.variance_per_m2;
        xyz[lobe.channel] += lobe.amplitude
            * (2.0 * PI * v).sqrt()
            * (lobe.wavenumber_per_m * phase + shift).cos()
            * (-v * phase * phase).exp();
    }
    DVec3::from_array(xyz) / SENSITIVITY_FIT.y_integral_m
}

/// Linear Rec.709 reflectance of the film by the paper's method: the constant term and the first
/// HARMONICS harmonics of Eq. 14, each integrated through `sensitivity` (Eq. 18), for s and p
/// separately and then averaged. In f64; the shader's f32 twin is `film_belcour`.
pub fn belcour_rgb(stack: &FilmStack, d_nm: f64, cos_theta_1: f64) -> DVec3 {
    let FilmStack { eta_outer: eta_1, eta_film: eta_2, eta_inner: eta_3 } = *stack;
    let bare = || {
        let cos_3 = cos_theta_in(eta_1, cos_theta_1, eta_3);
        let (r13_s, r13_p) = fresnel_r(eta_1, Complex64::new(cos_theta_1, 0.0), eta_3, cos_3);
        DVec3::splat(0.5 * (r13_s.norm_sqr() + r13_p.norm_sqr()))
    };
    // The degenerate points of Eq. 9: no film, and grazing light, which any film reflects whole.
    if d_nm <= 0.0 || (cos_theta_1 <= 0.0 && eta_2 == eta_1) {
        return bare();
    }
    if cos_theta_1 <= 0.0 {
        return DVec3::ONE;
    }
    let Some(([s, p], cos_theta_2)) = harmonics(stack, cos_theta_1) else {
        // Total internal reflection into the film: the paper takes R12 = 1, so T121 = 0 and every
        // term but R12 vanishes. (The Airy sum would let a thin evanescent film leak: Eq. 9.)
        return DVec3::ONE;
    };
    // Eq. 15: the optical path difference of one round trip in the film.
    let opd_nm = 2.0 * eta_2 * d_nm * cos_theta_2;
    // Eq. 18: the constant term, the incoherent sum, integrates to the white itself, RGB (1, 1, 1)
    // (the paper's code weights it by the fit's S(0, 0), within 0.08 % of that), the harmonics
    // through the sensitivities; unpolarised light reflects the mean of s and p.
    let harmonics_xyz = 0.5 * (s.integrated(opd_nm) + p.integrated(opd_nm));
    DVec3::splat(0.5 * (s.c0 + p.c0)) + xyz_to_rec709_e() * harmonics_xyz
}

/// The s and p coefficients of Eq. 14 for light at `cos_theta_1` on `stack`, with the film's real
/// cos(theta_2); none when the film is evanescent (total internal reflection into it).
fn harmonics(stack: &FilmStack, cos_theta_1: f64) -> Option<([Harmonics; 2], f64)> {
    let FilmStack { eta_outer: eta_1, eta_film: eta_2, eta_inner: eta_3 } = *stack;
    let cos_1 = Complex64::new(cos_theta_1, 0.0);
    let cos_2 = cos_theta_in(eta_1, cos_theta_1, eta_2);
    if cos_2.im != 0.0 {
        return None;
    }
    let cos_3 = cos_theta_in(eta_1, cos_theta_1, eta_3);
    let (r12_s, r12_p) = fresnel_r(eta_1, cos_1, eta_2, cos_2);
    let (r23_s, r23_p) = fresnel_r(eta_2, cos_2, eta_3, cos_3);
    Some(([Harmonics::new(r12_s, r23_s), Harmonics::new(r12_p, r23_p)], cos_2.re))
}

/// The Fourier coefficients of one polarisation's Airy reflectance (Eq. 14), in the paper's names.
#[derive(Clone, Copy, Debug)]
struct Harmonics {
    /// C0 = R12 + T121^2 R23 / (1 - R12 R23): the incoherent sum (Eq. 7).
    c0: f64,
    /// C1 = (T121^2 R23 / (1 - R12 R23) - T121) r123; C_m = C1 r123^(m-1).
    c1: f64,
    /// r123 = sqrt(R12 R23) = |r21 r23|.
    r123: f64,
    /// The phase shift of one round trip at the interfaces, arg(r21 r23) (the paper's phi21 + phi23).
    phi: f64,
}

impl Harmonics {
    /// From the amplitudes at the outer face (real: the film is not evanescent) and the inner one.
    fn new(r12: Complex64, r23: Complex64) -> Self {
        let r12_sq = r12.norm_sqr();
        let r23_sq = r23.norm_sqr();
        let t121 = 1.0 - r12_sq;
        let r_star = t121 * t121 * r23_sq / (1.0 - r12_sq * r23_sq);
        // r21 = -r12 (Eq. 2, 3): the product's argument is the paper's phi21 + phi23.
        let round_trip = -r12 * r23;
        let r123 = round_trip.norm();
        Harmonics { c0: r12_sq + r_star, c1: (r_star - t121) * r123, r123, phi: round_trip.arg() }
    }

    /// Harmonics 1..=HARMONICS integrated against the colour matching functions:
    /// sum_m 2 C_m S(m D, m phi) as XYZ (Eq. 18), for an optical path difference `opd_nm`.
    fn integrated(&self, opd_nm: f64) -> DVec3 {
        let mut c_m = self.c1;
        let mut xyz = DVec3::ZERO;
        for m in 1..=HARMONICS {
            let m = m as f64;
            xyz += 2.0 * c_m * sensitivity(m * opd_nm, m * self.phi);
            c_m *= self.r123;
        }
        xyz
    }
}

/// XYZ to linear Rec.709 with the white scaled to the equal-energy white of the CIE tables.
pub fn xyz_to_rec709_e() -> DMat3 {
    static MATRIX: OnceLock<DMat3> = OnceLock::new();
    *MATRIX.get_or_init(|| rec709_to_xyz(equal_energy_white()).inverse())
}

/// XYZ of a perfect reflector under illuminant E, Y = 1 (MODEL.md Eq. 10 with S = 1).
fn equal_energy_white() -> DVec3 {
    let n = (LAMBDA_MAX_NM - LAMBDA_MIN_NM) as usize + 1;
    let sum: DVec3 = (0..n).map(|i| DVec3::from_array(cmf_xyz(LAMBDA_MIN_NM + i as f64))).sum();
    sum / sum.y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Illuminant, Spectrum};

    const BUBBLE: FilmStack = FilmStack::SOAP_BUBBLE;
    /// Films whose round trip shifts the phase otherwise than a bubble's: oil on water (r12 and
    /// r23 of one sign), a high-index film on glass, and water under glass over air, whose inner
    /// face reflects totally beyond its critical angle (complex r23).
    const STACKS: [FilmStack; 4] = [
        BUBBLE,
        FilmStack::OIL_ON_WATER,
        FilmStack { eta_outer: 1.0, eta_film: 2.4, eta_inner: 1.5 },
        FilmStack { eta_outer: 1.5, eta_film: 1.33, eta_inner: 1.0 },
    ];

    /// Largest difference between `sensitivity` and the transform of the tabulated functions it
    /// fits, over every shift and D up to 20000 nm, in units of S_Y(0) = 1: measured 0.068, and
    /// asserted by `sensitivity_fit_follows_the_cie_functions`.
    const FIT_ERROR: f64 = 0.07;
    /// Allowance for the 1 nm reference's own quadrature, in XYZ (Y of white = 1).
    const REFERENCE_ERROR: f64 = 1e-4;

    /// Test (c)'s grid: d = 0, 10, ..., 1500 nm by cos(theta) = 0.10, 0.15, ..., 1.
    fn grid() -> impl Iterator<Item = (f64, f64)> {
        (0..=150).flat_map(|i| (0..=18).map(move |j| (10.0 * i as f64, 0.1 + 0.05 * j as f64)))
    }

    /// How far from the exact integral the method may land, in XYZ: the fit's error in each of
    /// the HARMONICS harmonics it sums, and the harmonics it leaves out, each at most 2 |C_m| times
    /// the white (the transform of a positive function is largest at D = 0).
    fn error_budget(stack: &FilmStack, cos_theta_1: f64) -> f64 {
        let white = equal_energy_white().max_element();
        let per_polarisation = |h: &Harmonics| {
            let kept: f64 = (0..HARMONICS as i32).map(|k| 2.0 * h.c1.abs() * h.r123.powi(k)).sum();
            let left_out = 2.0 * h.c1.abs() * h.r123.powi(HARMONICS as i32) / (1.0 - h.r123);
            kept * FIT_ERROR + left_out * white
        };
        let ([s, p], _) = harmonics(stack, cos_theta_1).expect("a propagating film");
        0.5 * (per_polarisation(&s) + per_polarisation(&p)) + REFERENCE_ERROR
    }

    /// The transform the fit stands for, from the CIE tables at 0.1 nm.
    fn tabulated_sensitivity(opd_nm: f64, shift: f64) -> DVec3 {
        let (mut xyz, mut y_integral) = (DVec3::ZERO, 0.0);
        for i in 0..=((LAMBDA_MAX_NM - LAMBDA_MIN_NM) * 10.0) as usize {
            let lambda_nm = LAMBDA_MIN_NM + 0.1 * i as f64;
            let cmf = DVec3::from_array(cmf_xyz(lambda_nm));
            xyz += cmf * (2.0 * PI * opd_nm / lambda_nm + shift).cos();
            y_integral += cmf.y;
        }
        xyz / y_integral
    }

    #[test]
    fn no_film_is_the_bare_interface() {
        let reference = Spectrum::reference(Illuminant::E);
        for cos in [0.0, 0.02, 0.3, 0.7, 1.0] {
            // Air | air: nothing reflects, at any angle (Eq. 9).
            assert_eq!(belcour_rgb(&BUBBLE, 0.0, cos), DVec3::ZERO, "cos {cos}");
            // Air | water under no oil: the bare interface, ((1.33 - 1) / 2.33)^2 at normal incidence.
            let oil = FilmStack::OIL_ON_WATER;
            let got = belcour_rgb(&oil, 0.0, cos);
            let want = reference.film_rgb(&oil, 0.0, cos);
            assert!((got - want).abs().max_element() < 1e-12, "cos {cos}: {got} against {want}");
        }
        let water = belcour_rgb(&FilmStack::OIL_ON_WATER, 0.0, 1.0);
        assert!((water.x - (0.33f64 / 2.33).powi(2)).abs() < 1e-15);
    }

    #[test]
    fn degenerate_light_reflects_as_the_airy_sum_does() {
        // Grazing light on a film reflects whole; a film of the outer medium is no film.
        assert_eq!(belcour_rgb(&BUBBLE, 250.0, 0.0), DVec3::ONE);
        let air_film = FilmStack { eta_film: 1.0, ..BUBBLE };
        assert_eq!(belcour_rgb(&air_film, 250.0, 0.0), DVec3::ZERO);
        assert!(belcour_rgb(&air_film, 250.0, 0.5).abs().max_element() < 1e-15);
        // Total internal reflection into the film (glass | air film | glass, beyond 41.8 degrees):
        // the paper's R12 = 1.
        let gap = FilmStack { eta_outer: 1.5, eta_film: 1.0, eta_inner: 1.5 };
        assert_eq!(belcour_rgb(&gap, 250.0, 0.5), DVec3::ONE);
    }

    #[test]
    fn thick_films_converge_to_the_incoherent_sum() {
        for stack in STACKS {
            for cos in [0.05, 0.1, 0.3, 0.6, 1.0] {
                let Some((_, s, p)) = stack.at(cos).propagating() else { continue };
                let incoherent = 0.5 * (s.incoherent() + p.incoherent());
                let got = belcour_rgb(&stack, 20_000.0, cos);
                assert!(
                    (got - DVec3::splat(incoherent)).abs().max_element() < 1e-12,
                    "{stack:?} {cos}: {got}"
                );
            }
        }
    }

    #[test]
    fn harmonics_sum_to_the_airy_reflectance() {
        // Eq. 14 summed far enough is Eq. 5 at one wavelength: the coefficients and the phase shift
        // phi (0 or pi for most films, anything under total reflection at the inner face).
        for stack in STACKS {
            for cos in [0.05, 0.2, 0.5, 0.8, 1.0] {
                let Some(([s, p], cos_2)) = harmonics(&stack, cos) else { continue };
                let film = stack.at(cos);
                for (d, lambda) in [(10.0, 380.0), (250.0, 555.0), (1234.0, 700.0)] {
                    let delta = 2.0 * PI * 2.0 * stack.eta_film * d * cos_2 / lambda;
                    let series = |h: &Harmonics| {
                        let tail = (1..2000)
                            .map(|m| 2.0 * h.c1 * h.r123.powi(m - 1) * (m as f64 * (delta + h.phi)).cos());
                        h.c0 + tail.sum::<f64>()
                    };
                    let want = film.reflectance(d, lambda, 0.0);
                    assert!((series(&s) - want.s).abs() < 1e-12, "{stack:?} {cos} {d} {lambda} s");
                    assert!((series(&p) - want.p).abs() < 1e-12, "{stack:?} {cos} {d} {lambda} p");
                }
            }
        }
    }

    #[test]
    fn sensitivity_fit_follows_the_cie_functions() {
        // The divisor is the integral of y_bar, 106.857 nm in the CIE 1 nm table.
        let y_integral_nm: f64 = (0..=470).map(|i| cmf_xyz(LAMBDA_MIN_NM + i as f64)[1]).sum();
        assert!((SENSITIVITY_FIT.y_integral_m * 1e9 / y_integral_nm - 1.0).abs() < 1e-4);
        // At D = 0 each fit integrates to its function's share of the white, within 0.1 %.
        let at_zero = sensitivity(0.0, 0.0);
        assert!((at_zero - equal_energy_white()).abs().max_element() < 1e-3, "{at_zero}");
        // And it follows the transform, cosine and sine parts (so every shift), out to D = 20000 nm.
        let mut worst = 0.0f64;
        for i in 0..=2000 {
            let opd_nm = 10.0 * i as f64;
            let cos_part = sensitivity(opd_nm, 0.0) - tabulated_sensitivity(opd_nm, 0.0);
            let sin_part = sensitivity(opd_nm, 0.5 * PI) - tabulated_sensitivity(opd_nm, 0.5 * PI);
            let error = (cos_part * cos_part + sin_part * sin_part).max_element().sqrt();
            worst = worst.max(error);
        }
        println!("largest error of the sensitivity fit: {worst:.4}");
        assert!(worst <= FIT_ERROR, "{worst}");
    }

    #[test]
    fn errors_stay_within_the_fit_and_truncation_budget() {
        // Against the exact integral (the 1 nm reference under E), tristimulus value by value, the
        // method is off by no more than its two approximations allow.
        let reference = Spectrum::reference(Illuminant::E);
        let to_xyz = rec709_to_xyz(equal_energy_white());
        let mut worst_share = 0.0f64;
        for stack in STACKS {
            for (d, cos) in grid() {
                if stack.at(cos).propagating().is_none() {
                    continue; // evanescent: the paper's R12 = 1 is no approximation of Eq. 5
                }
                let error = to_xyz * (belcour_rgb(&stack, d, cos) - reference.film_rgb(&stack, d, cos));
                let budget = error_budget(&stack, cos);
                worst_share = worst_share.max(error.abs().max_element() / budget);
                assert!(error.abs().max_element() <= budget, "{stack:?} d {d} cos {cos}: {error} > {budget}");
            }
        }
        println!("largest error as a share of its budget: {worst_share:.3}");
    }

    #[test]
    fn colour_difference_from_the_equal_energy_reference() {
        // The paper states no colour difference; what it sets out to do is end the spectral
        // aliasing of evaluating the Airy sum at three RGB wavelengths. So the bound is that
        // method's colour difference, measured on the same grid against the same reference.
        let reference = Spectrum::reference(Illuminant::E);
        let rgb3 = Spectrum::rgb3(Illuminant::E);
        let stats = |film_rgb: &dyn Fn(f64, f64) -> DVec3| {
            let (mut n, mut sum, mut worst) = (0, 0.0, (0.0, 0.0, 0.0));
            for (d, cos) in grid() {
                let de = reference.delta_e(film_rgb(d, cos), reference.film_rgb(&BUBBLE, d, cos));
                n += 1;
                sum += de;
                if de > worst.0 {
                    worst = (de, d, cos);
                }
            }
            (sum / n as f64, worst)
        };
        let (mean, worst) = stats(&|d, cos| belcour_rgb(&BUBBLE, d, cos));
        let (rgb3_mean, rgb3_worst) = stats(&|d, cos| rgb3.film_rgb(&BUBBLE, d, cos));
        println!(
            "dE2000 against the 1 nm reference under E: mean {mean:.3}, max {:.3} at d {} nm, cos {:.2}; \
             three wavelengths: mean {rgb3_mean:.3}, max {:.3}",
            worst.0, worst.1, worst.2, rgb3_worst.0
        );
        assert!(mean < rgb3_mean && worst.0 < rgb3_worst.0);
    }

    #[test]
    fn reflectance_stays_within_the_physical_range() {
        // A film reflects between none and all of each wavelength, so each tristimulus value lies
        // between 0 and the white's. (Not each Rec.709 channel: film colours leave the gamut, and
        // the bubble's reference red spans -0.059..1.067 on the grid of the dE test.) The fit's own
        // integrals exceed the tabulated white by up to 0.08 % (the sensitivity test allows 0.1 %),
        // which the harmonics carry into films a few nanometres thin: that much slack. Below
        // cos 0.06 the truncated sum does exceed the white on thin films (MODEL.md, Eq. 18).
        let to_xyz = rec709_to_xyz(equal_energy_white());
        let white = equal_energy_white();
        let (mut lowest, mut highest) = (f64::MAX, f64::MIN);
        for stack in STACKS {
            for d in [0.25, 0.5, 1.0].into_iter().chain((1..=1200).map(|i| 2.5 * i as f64)) {
                for j in 10..=100 {
                    let cos = 0.01 * j as f64;
                    let xyz = to_xyz * belcour_rgb(&stack, d, cos) / white;
                    lowest = lowest.min(xyz.min_element());
                    highest = highest.max(xyz.max_element());
                }
            }
        }
        println!("tristimulus values over the white's: {lowest:.3e}..{highest:.6}");
        assert!(lowest >= -1e-3 && highest <= 1.0 + 1e-3, "{lowest} {highest}");
    }
}
