//! The thin-film limit (MODEL.md Eq. 25, 26): a film of a few nanometres between two like media
//! reflects sigma^2 / (lambda^2 + sigma^2) of each polarisation, a spectrum smooth enough to be
//! summed at a few nodes. The table cannot follow such a film near grazing incidence, where its
//! colour hangs on d / cos(theta_1) alone, so the sampler takes the limit instead.

use crate::airy::{FilmStack, Polarised};
use crate::spectral::{SpectralSample, Spectrum};

/// Films whose optical thickness n2 d is under this (3 nm of soap) take the thin-film limit
/// instead of the table, in every sampler of a table whose film lies between like media. The
/// limit drops terms of order (n2 d / lambda)^2 (Eq. 25): over every angle it is within dE2000
/// 0.006 of the direct sum up to here for soap (s or p light apart 0.006), 0.009 for a film of
/// index 2.4 (s or p 0.012; test
/// `limit_is_the_direct_sum_below_thin_film_optical_nm`), while the table, bilinear in sqrt(d)
/// and sqrt(cos), misses the corner d, cos -> 0 by up to dE2000 1.2 (MODEL.md Eq. 25). Twin of
/// `LUT_THIN_FILM_OPTICAL_NM`.
pub const THIN_FILM_OPTICAL_NM: f32 = 4.0;

/// Nodes of the limit's spectral sum (Eq. 26): within dE2000 4e-4 of the 1 nm sum of the limit
/// at every sigma (12 nodes: 1.3e-3, 8: 5.5e-3; test `nodes_sum_the_limit_as_the_samples_do`).
pub const THIN_FILM_NODES: usize = 16;

/// The thin-film limit of one film: its media and the nodes of its spectral sum.
#[derive(Clone, Debug, PartialEq)]
pub struct ThinFilm {
    pub nodes: Vec<SpectralSample>,
    eta_outer: f32,
    eta_film: f32,
}

impl ThinFilm {
    /// The limit of `stack`'s film under `spectrum`, where it holds: the same medium on both
    /// sides (r23 = -r12, Eq. 25) and a film denser than it (no total internal reflection).
    pub fn new(stack: &FilmStack, spectrum: &Spectrum) -> Option<ThinFilm> {
        (stack.eta_outer == stack.eta_inner && stack.eta_film > stack.eta_outer).then(|| ThinFilm {
            nodes: spectrum.smooth_nodes(THIN_FILM_NODES),
            eta_outer: stack.eta_outer as f32,
            eta_film: stack.eta_film as f32,
        })
    }

    /// Whether a film `d_nm` thick takes the limit; twin of the test in `lut_sample`.
    pub fn covers(&self, d_nm: f32) -> bool {
        self.eta_film * d_nm < THIN_FILM_OPTICAL_NM
    }

    /// Linear RGB reflectance of s and of p light of a film `d_nm` thick at `cos_theta_1` (Eq.
    /// 25, 26), in f32 as the shader's `lut_thin_film` computes it.
    pub fn reflectance(&self, d_nm: f32, cos_theta_1: f32) -> Polarised<[f32; 3]> {
        let (a_s, a_p, b) = thin_film_terms(self.eta_outer, self.eta_film, d_nm, cos_theta_1);
        let mut r = Polarised { s: [0.0f32; 3], p: [0.0f32; 3] };
        for node in &self.nodes {
            let lb = node.lambda_nm as f32 * b;
            let (r_s, r_p) = (thin_film_share(a_s, lb), thin_film_share(a_p, lb));
            for c in 0..3 {
                let w = node.rgb_weight[c] as f32;
                r.s[c] += w * r_s;
                r.p[c] += w * r_p;
            }
        }
        r
    }
}

/// sigma_s, sigma_p of Eq. 25 as ratios (a_s / b, a_p / b), free of a division that would reach
/// infinity at grazing incidence; twin of `lut_thin_film_terms`.
fn thin_film_terms(eta_outer: f32, eta_film: f32, d_nm: f32, cos_theta_1: f32) -> (f32, f32, f32) {
    let (n1, n2) = (eta_outer * eta_outer, eta_film * eta_film);
    let a_s = std::f32::consts::PI * d_nm.max(0.0) * (n2 - n1);
    let a_p = a_s * ((n1 + n2) * cos_theta_1 * cos_theta_1 - n1).abs() / n2;
    (a_s, a_p, eta_outer * cos_theta_1)
}

/// sigma^2 / (lambda^2 + sigma^2) with sigma = a / b and lb = lambda b; no film (a = 0) reflects
/// nothing, even at grazing incidence (b = 0). Twin of `lut_thin_film_share`.
fn thin_film_share(a: f32, lb: f32) -> f32 {
    if a == 0.0 {
        return 0.0;
    }
    a * a / (lb * lb + a * a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cie::Illuminant;
    use glam::DVec3;

    fn limit_against_direct(stack: &FilmStack, d_max_nm: f64) -> (f64, f64) {
        let spectrum = Spectrum::reference(Illuminant::D65);
        let thin = ThinFilm::new(stack, &spectrum).expect("a film between like media");
        let (mut unpolarised, mut s_or_p) = (0.0f64, 0.0f64);
        let n = 60;
        for i in 0..=n {
            for j in 0..=n {
                let d_nm = d_max_nm * i as f64 / n as f64;
                // Dense towards grazing incidence, cos 0 and 1 included.
                let cos = (j as f64 / n as f64).powi(3);
                let exact = spectrum.film_rgb_polarised_at(&stack.at(cos), d_nm);
                let got = thin.reflectance(d_nm as f32, cos as f32).map(|c| DVec3::from(c.map(f64::from)));
                unpolarised = unpolarised.max(spectrum.delta_e(got.unpolarised(), exact.unpolarised()));
                s_or_p = s_or_p.max(spectrum.delta_e(got.s, exact.s).max(spectrum.delta_e(got.p, exact.p)));
            }
        }
        (unpolarised, s_or_p)
    }

    #[test]
    fn limit_is_the_direct_sum_below_thin_film_optical_nm() {
        for eta_film in [1.33, 1.5, 2.4] {
            let stack = FilmStack { eta_outer: 1.0, eta_film, eta_inner: 1.0 };
            let d_max_nm = THIN_FILM_OPTICAL_NM as f64 / eta_film;
            let (unpolarised, s_or_p) = limit_against_direct(&stack, d_max_nm);
            eprintln!("n {eta_film}: max dE2000 {unpolarised:.4}, s or p {s_or_p:.4}");
            // The table's own bound where cos >= 0.02 is about 0.04 (0.05 for s or p): the limit
            // is well within it (measured above: soap 0.0057 / 0.0061, index 2.4 0.0092 / 0.0116).
            assert!(unpolarised < 0.01 && s_or_p < 0.015, "n {eta_film}: {unpolarised} {s_or_p}");
        }
    }

    #[test]
    fn the_limit_grows_away_from_the_direct_sum_as_the_film_thickens() {
        // Eq. 25 drops terms of order delta^2: at 10 nm the limit is visibly off, so the test
        // above is one that a wrong threshold fails.
        let (unpolarised, _) = limit_against_direct(&FilmStack::SOAP_BUBBLE, 10.0);
        assert!(unpolarised > 0.05, "{unpolarised}");
    }

    #[test]
    fn nodes_sum_the_limit_as_the_samples_do() {
        let spectrum = Spectrum::reference(Illuminant::D65);
        let worst = |count: usize| {
            let nodes = spectrum.smooth_nodes(count);
            let mut worst = 0.0f64;
            for j in 0..1000 {
                // sigma from 0 to far past the visible range.
                let t = (j as f64 + 0.5) / 1000.0;
                let sigma = 500.0 * t / (1.0 - t);
                let limit = |lambda_nm: f64| sigma * sigma / (lambda_nm * lambda_nm + sigma * sigma);
                let sum = |samples: &[SpectralSample]| {
                    samples.iter().map(|s| s.rgb_weight * limit(s.lambda_nm)).sum::<DVec3>()
                };
                worst = worst.max(spectrum.delta_e(sum(&nodes), sum(&spectrum.samples)));
            }
            worst
        };
        for count in [8, 12] {
            eprintln!("{count} nodes: max dE2000 {:.1e}", worst(count));
        }
        let chosen = worst(THIN_FILM_NODES);
        eprintln!("{THIN_FILM_NODES} nodes: max dE2000 {chosen:.1e}");
        assert!(chosen < 1e-3, "{chosen}");
    }

    #[test]
    fn the_limit_holds_only_between_like_media_around_a_denser_film() {
        let spectrum = Spectrum::reference(Illuminant::D65);
        assert!(ThinFilm::new(&FilmStack::SOAP_BUBBLE, &spectrum).is_some());
        assert!(ThinFilm::new(&FilmStack::OIL_ON_WATER, &spectrum).is_none());
        let rarer = FilmStack { eta_outer: 1.0, eta_film: 0.7, eta_inner: 1.0 };
        assert!(ThinFilm::new(&rarer, &spectrum).is_none());
    }

    #[test]
    fn the_limit_is_black_without_a_film_and_white_at_grazing_incidence() {
        let spectrum = Spectrum::reference(Illuminant::D65);
        let thin = ThinFilm::new(&FilmStack::SOAP_BUBBLE, &spectrum).unwrap();
        for cos in [0.0, 0.3, 1.0] {
            let r = thin.reflectance(0.0, cos);
            assert_eq!((r.s, r.p), ([0.0; 3], [0.0; 3]), "cos {cos}");
        }
        let r = thin.reflectance(1.0, 0.0);
        for c in r.s.into_iter().chain(r.p) {
            assert!((c - 1.0).abs() < 1e-5, "{r:?}");
        }
    }
}
