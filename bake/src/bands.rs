//! Spectral bands for the products of film colours (runtime/MODEL.md §11, Eq. M7-M9). The colour
//! of a product of two films' reflectances is not the product of their colours; over a few bands
//! of the spectrum it nearly is. A band's value for a film is the film's mean reflectance over the
//! band's samples, each weighted by its colour weight |w_R| + |w_G| + |w_B| (Eq. M7), and its
//! colour is the sum of those weights (Eq. M8), so that a reflectance constant within each band
//! has the colour sum_b m_b B_b exactly.
//! The band means of every film of a LUT's grid are baked with the LUT's own transform (a
//! spectrum whose three "channels" are up to three bands' normalised weights), on a coarser grid: they
//! only correct the RGB product, by Eq. M9, which vanishes for a single film.

use crate::airy::Polarised;
use crate::bake::{bake_spectrum, spectrum_for};
use crate::lut::{nearest, LutSpec, Precision};
use crate::sizing;
use crate::spectral::{SpectralSample, Spectrum};
use glam::DVec3;

/// Bands of the spectrum: one vec4 a polarisation in the shader, one texel a film.
pub const SPECTRAL_BANDS: usize = 4;

/// Where the bands meet: the first three sixths of 360-830 nm are a band each, and the rest, where
/// the observer's weight falls away, is the fourth. Measured on the image scenes against the
/// ground truth in builds not kept (runtime/MODEL.md §11): narrower bands across the visible (75 nm from 380 nm)
/// gave lower p99s but an outlier over the overlapping bubbles (interior max 2.1 against 1.4
/// without bands; the band colours are signed, so Eq. M9 is not bounded by the films' own
/// colours), and four equal-count bands over 360-830 nm (the last three sixths split) did worse
/// than the RGB product alone under the two-tone sky.
pub const BAND_EDGES_NM: [f64; SPECTRAL_BANDS - 1] = [438.5, 516.5, 595.5];

/// Each band table holds up to this many of the bands, as a LUT holds R, G and B.
pub const BANDS_PER_TABLE: usize = 3;

/// Band tables stop at this thickness and their last column holds the incoherent sum, flat over
/// the bands, which every thicker film takes: a flat band vector makes no correction (Eq. M9).
/// Against the ground truth (uniform films of 2, 3, 4, 6 and 8 um, one bubble under the two-tone
/// sky and under the coloured lobes, 1280x720 at every 20th pixel) the bands moved no p99 by more
/// than 0.04 in the interior and 0.19 at the rim, either way (runtime/MODEL.md §11); their sharp
/// edges keep thicker films' band means from settling, so tables to tens of micrometres cost
/// seconds (3.3 s for runtime/scenes/thick.toml).
pub const BAND_THICKNESS_NM: f64 = 2000.0;

/// A band table has 1/BAND_TABLE_DIVISOR of its LUT's samples along each axis (at least 2): the
/// correction it feeds vanishes for a single film (Eq. M9), and the LUT's own grid moved the image
/// scenes' p99 by at most 0.01 dE2000 (a build not kept; runtime/MODEL.md §11).
pub const BAND_TABLE_DIVISOR: usize = 4;

/// The band of a sample at `lambda_nm`.
pub fn band_of(lambda_nm: f64) -> usize {
    BAND_EDGES_NM.iter().filter(|&&edge| lambda_nm > edge).count()
}

/// Each sample's weight within its band (Eq. M7): |w_R| + |w_G| + |w_B| over the band's sum.
fn band_weights(spectrum: &Spectrum) -> Vec<f64> {
    let v: Vec<f64> = spectrum.samples.iter().map(|s| s.rgb_weight.abs().element_sum()).collect();
    let mut total = [0.0; SPECTRAL_BANDS];
    for (s, v) in spectrum.samples.iter().zip(&v) {
        total[band_of(s.lambda_nm)] += v;
    }
    spectrum.samples.iter().zip(&v).map(|(s, v)| v / total[band_of(s.lambda_nm)]).collect()
}

/// The colour of each band, m_b = sum of its samples' RGB weights (Eq. M8); they sum to the
/// spectrum's white.
pub fn band_colours(spectrum: &Spectrum) -> [DVec3; SPECTRAL_BANDS] {
    let mut m = [DVec3::ZERO; SPECTRAL_BANDS];
    for s in &spectrum.samples {
        m[band_of(s.lambda_nm)] += s.rgb_weight;
    }
    m
}

/// The spectrum whose channel c is band 3 `table` + c's normalised weights (zero past the last
/// band): summing a film with it gives up to three band means (Eq. M7).
pub fn band_spectrum(spectrum: &Spectrum, table: usize) -> Spectrum {
    let weights = band_weights(spectrum);
    let samples = spectrum
        .samples
        .iter()
        .zip(weights)
        .map(|(s, v)| {
            let channel = band_of(s.lambda_nm) as isize - (BANDS_PER_TABLE * table) as isize;
            let rgb_weight =
                DVec3::from_array(std::array::from_fn(|c| if c as isize == channel { v } else { 0.0 }));
            SpectralSample { rgb_weight, ..*s }
        })
        .collect();
    Spectrum { samples, ..spectrum.clone() }
}

/// A film's band means for s and for p light.
pub type BandMeans = Polarised<[f32; SPECTRAL_BANDS]>;

/// The band means of a LUT's films (Eq. M7), on a grid of its axes BAND_TABLE_DIVISOR times
/// coarser, in half precision.
#[derive(Clone, Debug, PartialEq)]
pub struct BandTables {
    /// The grid (the LUT's spec but for its size and precision).
    pub spec: LutSpec,
    /// Row by row, as a LUT's texels.
    pub texels: Vec<BandMeans>,
    /// m_b of Eq. M8, in the LUT's primaries.
    pub colours: [DVec3; SPECTRAL_BANDS],
}

impl BandTables {
    /// The grid of the band tables of a LUT of `spec`: its films up to BAND_THICKNESS_NM at the
    /// LUT's density along its axes, then the incoherent sum, which every thicker film takes.
    pub fn spec_for(spec: &LutSpec) -> LutSpec {
        let coarser = |n: usize| n.div_ceil(BAND_TABLE_DIVISOR).max(2);
        let (thinnest, thickest) = spec.thickness_nm;
        let end = thickest.min(BAND_THICKNESS_NM);
        let ranged = sizing::for_range(spec, (thinnest.min(end), end));
        LutSpec {
            width: coarser(ranged.width),
            height: coarser(spec.height),
            precision: Precision::Half,
            incoherent_tail: spec.incoherent_tail || end < thickest,
            ..ranged
        }
    }

    /// Bakes the band tables of the films of a LUT of `spec`: bands 0-2 as one table's three
    /// channels, band 3 as another's first.
    pub fn bake(spec: &LutSpec) -> BandTables {
        const _: () = assert!(SPECTRAL_BANDS <= 2 * BANDS_PER_TABLE);
        let band_spec = BandTables::spec_for(spec);
        let spectrum = spectrum_for(spec);
        let table = |t: usize| bake_spectrum(&band_spec, &band_spectrum(&spectrum, t), &|_| {}).0;
        let (low, high) = rayon::join(|| table(0), || table(1));
        let join = |a: [f32; 3], b: [f32; 3]| std::array::from_fn(|i| if i < 3 { a[i] } else { b[i - 3] });
        let texels = low.iter().zip(&high).map(|(l, h)| Polarised { s: join(l.s, h.s), p: join(l.p, h.p) });
        BandTables { spec: band_spec, texels: texels.collect(), colours: band_colours(&spectrum) }
    }

    /// The band means at (d, cos theta): those of the nearest texel (with no thin-film limit:
    /// that is a colour), flat past the tables' end. They only correct a product of films (Eq.
    /// M9), and against bilinear lookups the image scenes' p99 moved by at most 0.035 either way,
    /// for one texel load a crossing instead of four (runtime/MODEL.md §11). Twin of `band_sample`.
    pub fn sample(&self, d_nm: f32, cos_theta: f32) -> BandMeans {
        *nearest(&self.spec, &self.texels, d_nm, cos_theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cie::Illuminant;
    use crate::spectral::WavelengthGrid;

    #[test]
    fn the_bands_share_the_samples_and_their_colours_sum_to_white() {
        let spectrum = Spectrum::new(Illuminant::D65, WavelengthGrid::Step(1.0));
        let sizes: Vec<usize> = (0..SPECTRAL_BANDS)
            .map(|b| spectrum.samples.iter().filter(|s| band_of(s.lambda_nm) == b).count())
            .collect();
        assert_eq!(sizes, [79, 78, 79, 235]);
        let colours = band_colours(&spectrum);
        eprintln!("band colours m_b (Rec.709, D65): {colours:.4?}");
        let white: DVec3 = colours.iter().sum();
        assert!((white - DVec3::ONE).abs().max_element() < 1e-12, "{white}");
        // Each band's weights sum to 1, so that a reflectance r is r in every band; the second
        // table's channels past the last band weigh nothing.
        let wants = [DVec3::ONE, DVec3::X];
        for (t, want) in wants.iter().enumerate() {
            let total: DVec3 = band_spectrum(&spectrum, t).samples.iter().map(|s| s.rgb_weight).sum();
            assert!((total - *want).abs().max_element() < 1e-12, "table {t}: {total}");
        }
    }

    #[test]
    fn thick_films_take_flat_bands_past_the_tables_end() {
        // The table of runtime/scenes/thick.toml: films to 48.7 um, then the incoherent sum.
        let spec = LutSpec {
            width: 4947,
            thickness_nm: (20.0, 48_696.75),
            incoherent_tail: true,
            ..LutSpec::soap_default()
        };
        let band_spec = BandTables::spec_for(&spec);
        assert_eq!(band_spec.thickness_nm, (20.0, BAND_THICKNESS_NM));
        assert!(band_spec.incoherent_tail);
        // The LUT's density along its warped axis, BAND_TABLE_DIVISOR times coarser.
        let lut_density = (spec.width - 1) as f64 / (spec.thickness_nm.1.sqrt() - 20f64.sqrt());
        let band_density = (band_spec.width - 1) as f64 / (BAND_THICKNESS_NM.sqrt() - 20f64.sqrt());
        assert!((band_density * BAND_TABLE_DIVISOR as f64 / lut_density - 1.0).abs() < 0.02);
        let bands = BandTables::bake(&spec);
        for row in [1, 20, 45, band_spec.height - 1] {
            let cos = band_spec.cos_at(row);
            let r = crate::coherence::incoherent(&spec.stack, cos);
            for d_nm in [2500.0f32, 10_000.0, 1.0e6] {
                let got = bands.sample(d_nm, cos as f32);
                for (g, w) in [(got.s, r.s), (got.p, r.p)] {
                    assert!(
                        g.iter().all(|&g| (g as f64 - w).abs() <= 1e-3 * w),
                        "d {d_nm} cos {cos}: {g:?} {w}"
                    );
                }
            }
        }
        // Thinner films keep their band means; a LUT of thicker films only has flat bands for all.
        assert_eq!(BandTables::spec_for(&LutSpec::soap_default()).thickness_nm, (0.0, 2000.0));
        let thicker = LutSpec { width: 64, height: 16, thickness_nm: (5000.0, 8000.0), ..spec };
        let band_spec = BandTables::spec_for(&thicker);
        assert_eq!(
            (band_spec.thickness_nm, band_spec.width),
            ((BAND_THICKNESS_NM, BAND_THICKNESS_NM + 1.0), 2)
        );
        assert!(band_spec.incoherent_tail);
        let bands = BandTables::bake(&thicker);
        let cos = band_spec.cos_at(1);
        let (got, r) = (bands.sample(5000.0, cos as f32), crate::coherence::incoherent(&spec.stack, cos));
        for (g, w) in [(got.s, r.s), (got.p, r.p)] {
            assert!(g.iter().all(|&g| (g as f64 - w).abs() <= 1e-3 * w), "cos {cos}: {g:?} {w}");
        }
        assert!((r.s - r.p).abs() > 0.01, "s and p told apart");
    }

    #[test]
    fn a_band_texel_is_the_band_mean_of_the_direct_sum() {
        let spec = LutSpec { width: 64, height: 16, ..LutSpec::soap_default() };
        let bands = BandTables::bake(&spec);
        let band_spec = BandTables::spec_for(&spec);
        let spectrum = spectrum_for(&spec);
        let weights = band_weights(&spectrum);
        for (column, row) in [(3, 2), (9, 1), (15, 3), (0, 3), (7, 0)] {
            let (d_nm, cos) = (band_spec.thickness_at(column), band_spec.cos_at(row));
            let film = spec.stack.at(cos);
            let mut want = Polarised { s: [0.0; SPECTRAL_BANDS], p: [0.0; SPECTRAL_BANDS] };
            for (j, s) in spectrum.samples.iter().enumerate() {
                let r = film.reflectance(d_nm, s.lambda_nm, s.bin_nm);
                want.s[band_of(s.lambda_nm)] += weights[j] * r.s;
                want.p[band_of(s.lambda_nm)] += weights[j] * r.p;
            }
            let got = bands.sample(d_nm as f32, cos as f32);
            for b in 0..SPECTRAL_BANDS {
                // Half precision: 2^-11 relative.
                for (g, w) in [(got.s[b], want.s[b]), (got.p[b], want.p[b])] {
                    assert!(
                        (g as f64 - w).abs() <= 1e-3 * w.abs() + 1e-6,
                        "d {d_nm} cos {cos} band {b}: {g} {w}"
                    );
                }
            }
        }
    }
}
