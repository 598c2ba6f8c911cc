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
/// readings of the same 1 nm tables. Read as boxes (each sample's weight spread evenly over its
/// 1 nm, a piecewise-constant density: the format's earlier versions), the colour falls under 0.01
/// within a few tens of micrometres, then comes back near the alias thickness
/// lambda^2 / (2 n2 cos(theta_2) dl), where neighbouring samples' phases differ by 2 pi and the
/// steps of the density show. Joined linearly (the model, Eq. 8) it keeps decaying: the limit a
/// table's thickness axis can stop at is tens of micrometres, not millimetres. Both readings are
/// summed here by their exact transforms (Eq. 20); the joined one is checked against the direct
/// sum itself on the way.
#[test]
fn thick_films_reach_the_incoherent_limit_only_past_the_sampling_alias() {
    let spectrum = Spectrum::reference(Illuminant::D65);
    let readings = [Reading::new(&spectrum, Shape::Box), Reading::new(&spectrum, Shape::Hat)];
    for (stack, cos, d_nm) in [(FilmStack::SOAP_BUBBLE, 0.6, 3e3), (FilmStack::OIL_ON_WATER, 0.1, 3e4)] {
        let film = stack.at(cos);
        let (phase_per_nm, s, p) = film.propagating().unwrap();
        let incoherent = glam::DVec3::splat(0.5 * (s.incoherent() + p.incoherent()));
        let joined = readings[1].film_rgb(phase_per_nm * d_nm, [s.fourier(), p.fourier()], incoherent);
        let direct = spectrum.film_rgb_at(&film, d_nm);
        assert!((joined - direct).abs().max_element() < 1e-6, "{stack:?} {d_nm}: {joined} {direct}");
    }
    let cosines = [1.0, 0.7, 0.4, 0.2, 0.1, 0.05, 0.02, 0.005];
    // The largest dE2000 from the incoherent sum over [d, 1.2 d] and every angle, per reading.
    let worst_from = |stack: FilmStack, d_nm: f64| {
        let mut worst = [0.0f64; 2];
        for cos in cosines {
            let film = stack.at(cos);
            let (phase_per_nm, s, p) = film.propagating().expect("a real phase at these angles");
            let incoherent = glam::DVec3::splat(0.5 * (s.incoherent() + p.incoherent()));
            for k in 0..24 {
                let d = d_nm * (1.0 + 0.2 * k as f64 / 24.0);
                for (w, reading) in worst.iter_mut().zip(&readings) {
                    let rgb = reading.film_rgb(phase_per_nm * d, [s.fourier(), p.fourier()], incoherent);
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
        let (boxes, joined) = (limit(0), limit(1));
        eprintln!(
            "{name}, as boxes: dE2000 from the incoherent sum at most {before:.4} over 25-45 um, back \
             to {revival:.4} over 50-250 um, under 0.01 for good past {boxes:.0} nm; joined \
             linearly: {:.4} over 50-250 um, under 0.01 for good past {joined:.0} nm",
            worst_in(5e4..2.5e5, 1)
        );
        assert!(revival > 2.0 * before && boxes > 2.5e5, "{name}: {scan:?}");
        assert!(joined < 5e4 && worst_in(5e4..6e6, 1) < 0.01, "{name}: {scan:?}");
    }
}

/// How a reading spreads a 1 nm sample's weight over wavenumber.
#[derive(Clone, Copy, PartialEq)]
enum Shape {
    /// Evenly over [1 / (lambda + 1/2), 1 / (lambda - 1/2)]: transform e^{i u kappa_c} sinc(u w / 2).
    Box,
    /// The hat from the red neighbour's kappa to the blue one's, peak at kappa_j = 1 / lambda
    /// (Eq. 8): transform e^{i u kappa_j} (2 / (a + b)) (a psi(-u a) + b psi(u b)),
    /// psi(x) = (1 + i x - e^{i x}) / x^2.
    Hat,
}

/// A reading of the samples: each one's (kappa, reach below, reach above, RGB weight).
struct Reading {
    shape: Shape,
    samples: Vec<(f64, f64, f64, glam::DVec3)>,
    white: glam::DVec3,
}

impl Reading {
    fn new(spectrum: &Spectrum, shape: Shape) -> Self {
        let samples = spectrum
            .samples
            .iter()
            .map(|s| {
                let (l, step) = (s.lambda_nm, s.bin_nm);
                match shape {
                    Shape::Box => {
                        let (lo, hi) = (1.0 / (l + 0.5 * step), 1.0 / (l - 0.5 * step));
                        (0.5 * (lo + hi), 0.5 * (hi - lo), 0.5 * (hi - lo), s.rgb_weight)
                    }
                    Shape::Hat => {
                        (1.0 / l, 1.0 / l - 1.0 / (l + step), 1.0 / (l - step) - 1.0 / l, s.rgb_weight)
                    }
                }
            })
            .collect();
        Reading { shape, samples, white: spectrum.samples.iter().map(|s| s.rgb_weight).sum() }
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
        for &(kappa, a, b, w) in &self.samples {
            let shape = match self.shape {
                Shape::Box => {
                    let x = u * a;
                    Complex64::new(if x == 0.0 { 1.0 } else { x.sin() / x }, 0.0)
                }
                Shape::Hat => (psi(-u * a) * a + psi(u * b) * b) * (2.0 / (a + b)),
            };
            let term = Complex64::from_polar(1.0, u * kappa) * shape;
            for (f, w) in f.iter_mut().zip(w.to_array()) {
                *f += term * w;
            }
        }
        f
    }

    /// At most |F_c(u)| per unit of weight: 1 / |x| for a box's sinc(x), 4 / (u^2 a b) for a hat.
    fn transform_bound(&self, u: f64) -> f64 {
        let bound = |a: f64, b: f64| match self.shape {
            Shape::Box => (1.0 / (u * a)).min(1.0),
            Shape::Hat => (4.0 / (u * u * a * b)).min(1.0),
        };
        self.samples.iter().map(|&(_, a, b, w)| w.abs().max_element() * bound(a, b)).sum()
    }

    /// Eq. 20 for unpolarised light, A0 F_c(0) + Re[sum_m C_m F_c(m u_1)] with
    /// C_m = B_s q_s^(m-1) + B_p q_p^(m-1), from the film's (B, q) for s and p. The sum stops where
    /// the rest is below 1e-7: past m the coefficients weigh at most sum |B| |q|^m / (1 - |q|), times
    /// the bound of |F_c(m u_1)|.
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
}
