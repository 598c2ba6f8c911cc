//! Physical laws and textbook cases for the f64 core.

use num_complex::Complex64;
use std::f64::consts::PI;
use thinfilm_bake::fresnel::{cos_theta_in, fresnel_r};
use thinfilm_bake::{FilmStack, Illuminant, Spectrum, WavelengthGrid};

const MONOCHROMATIC: f64 = 0.0;

fn stacks() -> [FilmStack; 4] {
    [
        FilmStack::SOAP_BUBBLE,
        FilmStack::OIL_ON_WATER,
        FilmStack { eta_outer: 1.0, eta_film: 1.38, eta_inner: 1.52 },
        FilmStack { eta_outer: 1.5, eta_film: 1.0, eta_inner: 1.5 },
    ]
}

#[test]
fn quarter_wave_film_reaches_the_textbook_extremum() {
    // Hecht, Optics, Sec. 9.7.2: at lambda = 4 n2 d and normal incidence,
    // R = ((n1 n3 - n2^2) / (n1 n3 + n2^2))^2.
    for stack in stacks() {
        let (n1, n2, n3) = (stack.eta_outer, stack.eta_film, stack.eta_inner);
        let want = ((n1 * n3 - n2 * n2) / (n1 * n3 + n2 * n2)).powi(2);
        let d_nm = 100.0;
        let r = stack.at(1.0).reflectance(d_nm, 4.0 * n2 * d_nm, MONOCHROMATIC);
        assert!((r.s - want).abs() < 1e-12 && (r.p - want).abs() < 1e-12, "{stack:?}: {r:?} vs {want}");
    }
}

#[test]
fn half_wave_film_and_no_film_equal_the_bare_interface() {
    for stack in stacks() {
        for cos in [1.0, 0.7, 0.3, 0.05] {
            let film = stack.at(cos);
            let c1 = Complex64::new(cos, 0.0);
            let c3 = cos_theta_in(stack.eta_outer, cos, stack.eta_inner);
            let (r_s, r_p) = fresnel_r(stack.eta_outer, c1, stack.eta_inner, c3);
            let no_film = film.reflectance(0.0, 550.0, MONOCHROMATIC);
            assert_eq!((no_film.s, no_film.p), (r_s.norm_sqr(), r_p.norm_sqr()), "{stack:?} cos {cos}");
            // Half wave: the round-trip phase is 2 pi, at lambda = 2 n2 d cos(theta_2).
            let cos_2 = cos_theta_in(stack.eta_outer, cos, stack.eta_film);
            if cos_2.im == 0.0 {
                let d_nm = 250.0;
                let half = film.reflectance(d_nm, 2.0 * stack.eta_film * d_nm * cos_2.re, MONOCHROMATIC);
                assert!(
                    (half.s - no_film.s).abs() < 1e-12 && (half.p - no_film.p).abs() < 1e-12,
                    "{stack:?} cos {cos}"
                );
            }
        }
    }
}

#[test]
fn degenerate_points_are_defined() {
    let bubble = FilmStack::SOAP_BUBBLE;
    for cos in [0.0, 1e-300, 0.01, 0.5, 1.0] {
        let r = bubble.at(cos).reflectance(0.0, 500.0, 1.0);
        assert_eq!((r.s, r.p), (0.0, 0.0), "a bubble with no film reflects nothing, cos {cos}");
    }
    for stack in stacks() {
        for d_nm in [1e-9, 1.0, 500.0, 1e6] {
            let r = stack.at(0.0).reflectance(d_nm, 500.0, 1.0);
            assert_eq!((r.s, r.p), (1.0, 1.0), "grazing incidence on a film reflects everything");
        }
    }
    let spectrum = Spectrum::reference(Illuminant::D65);
    assert_eq!(spectrum.film_rgb(&bubble, 0.0, 0.0).to_array(), [0.0; 3]);
}

/// Transmittance from the transmitted amplitude (Born & Wolf, Sec. 7.6.1), independent of R.
pub(crate) fn airy_transmittance(stack: &FilmStack, cos: f64, d_nm: f64, lambda_nm: f64) -> (f64, f64) {
    let (n1, n2, n3) = (stack.eta_outer, stack.eta_film, stack.eta_inner);
    let c1 = Complex64::new(cos, 0.0);
    let c2 = cos_theta_in(n1, cos, n2);
    let c3 = cos_theta_in(n1, cos, n3);
    let t_s = |ni: f64, ci: Complex64, nt: f64, ct: Complex64| 2.0 * ni * ci / (ni * ci + nt * ct);
    let t_p = |ni: f64, ci: Complex64, nt: f64, ct: Complex64| 2.0 * ni * ci / (nt * ci + ni * ct);
    let (r12_s, r12_p) = fresnel_r(n1, c1, n2, c2);
    let (r23_s, r23_p) = fresnel_r(n2, c2, n3, c3);
    // The same rounding of the phase as the core's, (4 pi n2 cos(theta_2)) d (1 / lambda): at
    // d = 10^6 nm the phase is ~10^5 rad, and one ulp of it would move R + T by ~1e-12.
    let delta = 4.0 * PI * n2 * c2 * d_nm * (1.0 / lambda_nm);
    let half = (Complex64::i() * delta * 0.5).exp();
    let full = half * half;
    let flux = (n3 * c3).re / (n1 * cos);
    let t = |a: Complex64, b: Complex64, ra: Complex64, rb: Complex64| {
        flux * (a * b * half / (1.0 + ra * rb * full)).norm_sqr()
    };
    (
        t(t_s(n1, c1, n2, c2), t_s(n2, c2, n3, c3), r12_s, r23_s),
        t(t_p(n1, c1, n2, c2), t_p(n2, c2, n3, c3), r12_p, r23_p),
    )
}

#[test]
fn reflectance_and_transmittance_add_up_to_one() {
    for stack in stacks() {
        for cos in [1.0, 0.8, 0.4, 0.1, 0.01] {
            let film = stack.at(cos);
            for d_nm in [0.5, 80.0, 333.0, 1500.0] {
                for lambda in [380.0, 510.0, 700.0] {
                    let r = film.reflectance(d_nm, lambda, MONOCHROMATIC);
                    let (t_s, t_p) = airy_transmittance(&stack, cos, d_nm, lambda);
                    assert!((r.s + t_s - 1.0).abs() < 1e-12, "{stack:?} cos {cos} d {d_nm}: {} + {t_s}", r.s);
                    assert!((r.p + t_p - 1.0).abs() < 1e-12, "{stack:?} cos {cos} d {d_nm}: {} + {t_p}", r.p);
                }
            }
        }
    }
}

#[test]
fn s_and_p_agree_only_at_normal_incidence() {
    for stack in stacks() {
        let r = stack.at(1.0).reflectance(300.0, 550.0, MONOCHROMATIC);
        assert!((r.s - r.p).abs() < 1e-15, "{stack:?}");
        let r = stack.at(0.6).reflectance(300.0, 550.0, MONOCHROMATIC);
        assert!((r.s - r.p).abs() > 1e-3, "{stack:?}: {r:?}");
    }
}

#[test]
fn a_perfect_reflector_is_rgb_white() {
    for illuminant in Illuminant::ALL {
        for grid in [WavelengthGrid::Step(1.0), WavelengthGrid::Step(5.0), WavelengthGrid::Count(16)] {
            let spectrum = Spectrum::new(illuminant, grid);
            let white: glam::DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight).sum();
            assert!((white - glam::DVec3::ONE).abs().max_element() < 1e-12, "{illuminant} {grid:?}: {white}");
            assert!((spectrum.white_xyz.y - 1.0).abs() < 1e-12);
        }
    }
}

/// Hue families along CIELAB hue angle, with chroma high enough for the name to mean something.
fn hue_name(lab: glam::DVec3) -> Option<&'static str> {
    let chroma = lab.y.hypot(lab.z);
    let hue = lab.z.atan2(lab.y).to_degrees().rem_euclid(360.0);
    if chroma < 15.0 {
        return None;
    }
    match hue {
        h if (60.0..110.0).contains(&h) => Some("yellow"),
        h if !(55.0..320.0).contains(&h) => Some("red"),
        h if (230.0..300.0).contains(&h) => Some("blue"),
        h if (120.0..180.0).contains(&h) => Some("green"),
        _ => None,
    }
}

#[test]
fn soap_film_colours_follow_newtons_series() {
    // A draining soap film at normal incidence runs through Newton's series (Isenberg, The Science
    // of Soap Films and Soap Bubbles, Ch. 3): black, then white, first-order yellow and red, then
    // second-order blue, green, yellow, red.
    let spectrum = Spectrum::reference(Illuminant::D65);
    let lab = |d: f64| spectrum.lab(spectrum.film_rgb(&FilmStack::SOAP_BUBBLE, d, 1.0));
    assert!(lab(10.0).x < 5.0, "a 10 nm film is black: {}", lab(10.0));
    let grey = lab(95.0);
    assert!(grey.x > 25.0 && grey.y.hypot(grey.z) < 5.0, "a 95 nm film is white-grey: {grey}");
    let mut series: Vec<&str> = Vec::new();
    for step in 0..=600 {
        if let Some(name) = hue_name(lab(step as f64)) {
            if series.last() != Some(&name) {
                series.push(name);
            }
        }
    }
    assert_eq!(series[..7], ["yellow", "red", "blue", "green", "yellow", "red", "blue"], "{series:?}");
}

#[test]
fn thick_films_converge_to_the_incoherent_sum() {
    let spectrum = Spectrum::reference(Illuminant::D65);
    for stack in stacks() {
        for cos in [1.0, 0.5, 0.05] {
            let film = stack.at(cos);
            let Some((_, airy_s, airy_p)) = film.propagating() else { continue };
            let incoherent = 0.5 * (airy_s.incoherent() + airy_p.incoherent());
            let want: glam::DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight * incoherent).sum();
            for d_nm in [1e5, 1e6] {
                let got = spectrum.film_rgb_at(&film, d_nm);
                let tolerance = if d_nm == 1e6 { 2e-4 } else { 2e-3 };
                assert!(
                    (got - want).abs().max_element() < tolerance,
                    "{stack:?} cos {cos} d {d_nm}: {got} vs {want}"
                );
            }
        }
    }
}

/// Where thick films become colourless (MODEL.md, Eq. 23): the thickness past which a film stays
/// within dE2000 0.01 of the incoherent sum at every angle, scanned from 2 um to 6 mm, under two
/// readings of the same 1 nm tables. The binned reference (Eq. 8) falls under 0.01 within a few
/// tens of micrometres, then comes back near the alias thickness lambda^2 / (2 n2 cos(theta_2) dl),
/// where neighbouring samples' phases differ by 2 pi and the steps of the binned spectrum show.
/// The same samples joined linearly (a continuous spectral density) keep decaying: the limit a
/// table's thickness axis could stop at is tens of micrometres, not millimetres.
#[test]
fn thick_films_reach_the_incoherent_limit_only_past_the_sampling_alias() {
    let spectrum = Spectrum::reference(Illuminant::D65);
    let joined = JoinedSpectrum::new(&spectrum);
    let cosines = [1.0, 0.7, 0.4, 0.2, 0.1, 0.05, 0.02, 0.005];
    // The largest dE2000 from the incoherent sum over [d, 1.2 d] and every angle, for the binned
    // reference and for the joined spectrum.
    let worst_from = |stack: FilmStack, d_nm: f64| {
        let mut worst = [0.0f64; 2];
        for cos in cosines {
            let film = stack.at(cos);
            let (phase_per_nm, s, p) = film.propagating().expect("a real phase at these angles");
            let incoherent = glam::DVec3::splat(0.5 * (s.incoherent() + p.incoherent()));
            for k in 0..24 {
                let d = d_nm * (1.0 + 0.2 * k as f64 / 24.0);
                let joined = joined.film_rgb(phase_per_nm * d, [s.fourier(), p.fourier()], incoherent);
                let rgb = [spectrum.film_rgb_at(&film, d), joined];
                for (w, rgb) in worst.iter_mut().zip(rgb) {
                    *w = w.max(spectrum.delta_e(rgb, incoherent));
                }
            }
        }
        worst
    };
    for (stack, name) in [(FilmStack::SOAP_BUBBLE, "soap"), (FilmStack::OIL_ON_WATER, "oil on water")] {
        let scan: Vec<(f64, [f64; 2])> =
            (0..45).map(|i| 2000.0 * 1.2f64.powi(i)).map(|d| (d, worst_from(stack, d))).collect();
        let limit =
            |kind: usize| scan.iter().rev().find(|(_, de)| de[kind] >= 0.01).map_or(2000.0, |(d, _)| 1.2 * d);
        let worst_in = |range: std::ops::Range<f64>, kind: usize| {
            scan.iter().filter(|(d, _)| range.contains(d)).map(|s| s.1[kind]).fold(0.0, f64::max)
        };
        let (before, revival) = (worst_in(2.5e4..4.5e4, 0), worst_in(5e4..2.5e5, 0));
        let (binned, continuous) = (limit(0), limit(1));
        eprintln!(
            "{name}, 1 nm bins: dE2000 from the incoherent sum at most {before:.4} over 25-45 um, back \
             to {revival:.4} over 50-250 um, under 0.01 for good past {binned:.0} nm; joined \
             linearly: {:.4} over 50-250 um, under 0.01 for good past {continuous:.0} nm",
            worst_in(5e4..2.5e5, 1)
        );
        assert!(revival > 2.0 * before && binned > 2.5e5, "{name}: {scan:?}");
        assert!(continuous < 5e4 && worst_in(5e4..6e6, 1) < 0.01, "{name}: {scan:?}");
    }
}

/// The 1 nm samples read as a continuous spectrum: the spectral density in wavenumber kappa joined
/// linearly between the samples' kappa_j = 1 / lambda_j (each sample's weight w_j spread over the
/// hat that rises from its lower neighbour's kappa to kappa_j and falls to its upper one's, the
/// ends falling to zero one step beyond the tables). A film's colour is then Eq. 20 with F_c the
/// exact transform of that density: the hat of half-widths a, b has transform
/// e^{i u kappa_j} (2 / (a + b)) (a psi(-u a) + b psi(u b)), psi(x) = (1 + i x - e^{i x}) / x^2.
struct JoinedSpectrum {
    /// (kappa_j, a_j, b_j, w_j) per sample.
    hats: Vec<(f64, f64, f64, glam::DVec3)>,
    white: glam::DVec3,
}

impl JoinedSpectrum {
    fn new(spectrum: &Spectrum) -> Self {
        let hats = spectrum
            .samples
            .iter()
            .map(|s| {
                let kappa = 1.0 / s.lambda_nm;
                let a = kappa - 1.0 / (s.lambda_nm + s.bin_nm);
                let b = 1.0 / (s.lambda_nm - s.bin_nm) - kappa;
                (kappa, a, b, s.rgb_weight)
            })
            .collect();
        JoinedSpectrum { hats, white: spectrum.samples.iter().map(|s| s.rgb_weight).sum() }
    }

    fn transform(&self, u: f64) -> [Complex64; 3] {
        let psi = |x: f64| {
            if x.abs() < 1e-3 {
                Complex64::new(0.5 - x * x / 24.0, x / 6.0)
            } else {
                (Complex64::new(1.0, x) - Complex64::from_polar(1.0, x)) / (x * x)
            }
        };
        let mut f = [Complex64::ZERO; 3];
        for &(kappa, a, b, w) in &self.hats {
            let hat = Complex64::from_polar(2.0 / (a + b), u * kappa) * (psi(-u * a) * a + psi(u * b) * b);
            for (f, w) in f.iter_mut().zip(w.to_array()) {
                *f += hat * w;
            }
        }
        f
    }

    /// Eq. 20 for unpolarised light, A0 F_c(0) + Re[sum_m C_m F_c(m u_1)] with
    /// C_m = B_s q_s^(m-1) + B_p q_p^(m-1), from the film's (B, q) for s and p. The sum stops where
    /// the rest is below 1e-7: past m the coefficients weigh at most sum |B| |q|^m / (1 - |q|) and
    /// |F_c(m u_1)| is at most sum_j |w_j| min(1, 4 / ((m u_1)^2 a_j b_j)).
    fn film_rgb(
        &self,
        u_1: f64,
        fourier: [(Complex64, Complex64); 2],
        incoherent: glam::DVec3,
    ) -> glam::DVec3 {
        let mut rgb = self.white * incoherent;
        let mut terms = fourier.map(|(b, _)| b);
        for m in 1.. {
            let u = m as f64 * u_1;
            let c_m = terms[0] + terms[1];
            for (channel, f) in self.transform(u).iter().enumerate() {
                rgb[channel] += (c_m * f).re;
            }
            for (term, (_, q)) in terms.iter_mut().zip(fourier) {
                *term *= q;
            }
            let tail: f64 = terms.iter().zip(fourier).map(|(t, (_, q))| t.norm() / (1.0 - q.norm())).sum();
            if tail * self.transform_bound(u) < 1e-7 {
                break;
            }
        }
        rgb
    }

    fn transform_bound(&self, u: f64) -> f64 {
        self.hats.iter().map(|&(_, a, b, w)| w.abs().max_element() * (4.0 / (u * u * a * b)).min(1.0)).sum()
    }
}
