//! Tabulating the spectral sum over the LUT's grid, in parallel over rows of constant angle: by
//! the spectrum's Fourier transform where the film's harmonics allow (MODEL.md, Eq. 19-22), by the
//! direct sum elsewhere (near grazing incidence).

use crate::airy::FilmStack;
use crate::airy::{PhaseBin, Polarised};
use crate::fresnel::{cos_theta_in, fresnel_r};
use crate::lut::{Lut, LutSpec};
use crate::spectral::{Spectrum, WavelengthGrid};
use crate::transform::{self, Harmonics, SpectralTransform};
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One row of texels, s and p.
type Row = Vec<Polarised<[f32; 3]>>;

/// The spectral sum that a LUT of this spec tabulates.
pub fn spectrum_for(spec: &LutSpec) -> Spectrum {
    Spectrum::new(spec.illuminant, WavelengthGrid::Step(spec.step_nm)).in_primaries(spec.primaries)
}

/// Bakes the table. `progress` is called with the number of rows done after each row. Rows near
/// grazing incidence, whose harmonics are too many for the transform, are summed directly while
/// the transform's table is built; then the other rows read it.
pub fn bake(spec: &LutSpec, progress: &(dyn Fn(usize) + Sync)) -> Lut {
    let spectrum = spectrum_for(spec);
    let harmonics = transform::lut_rows(spec, &spectrum);
    let done = AtomicUsize::new(0);
    let finish_row = |rgb: Vec<Polarised<DVec3>>| -> Row {
        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        let texel = |rgb: DVec3| rgb.as_vec3().to_array().map(|c| spec.precision.round(c));
        rgb.into_iter().map(|rgb| rgb.map(texel)).collect()
    };
    let (transform, mut rows): (SpectralTransform, Vec<Option<Row>>) = rayon::join(
        || SpectralTransform::new(&spectrum, transform::u_max_of(&harmonics, spec)),
        || {
            (0..spec.height)
                .into_par_iter()
                .map(|row| match harmonics[row] {
                    Some(_) => None,
                    None => Some(finish_row(bake_row(spec, &spectrum, spec.cos_at(row)))),
                })
                .collect()
        },
    );
    rows.par_iter_mut().zip(&harmonics).enumerate().for_each(|(row, (texels, h))| {
        if let Some(h) = h {
            *texels = Some(finish_row(transform_row(spec, &spectrum, &transform, spec.cos_at(row), h)));
        }
    });
    Lut { spec: *spec, texels: rows.into_iter().flatten().flatten().collect() }
}

/// One row of constant cos(theta_1) by the transform (Eq. 20), the film's harmonics given.
pub fn transform_row(
    spec: &LutSpec,
    spectrum: &Spectrum,
    transform: &SpectralTransform,
    cos_theta_1: f64,
    harmonics: &Polarised<Harmonics>,
) -> Vec<Polarised<DVec3>> {
    let film = spec.stack.at(cos_theta_1);
    (0..spec.width)
        .map(|i| {
            let d_nm = spec.thickness_at(i);
            // d = 0 is the bare interface (Eq. 9), which has no harmonics.
            match (transform.film_rgb(&harmonics.s, d_nm), transform.film_rgb(&harmonics.p, d_nm)) {
                (Some(s), Some(p)) => Polarised { s, p },
                _ => spectrum.film_rgb_polarised_at(&film, d_nm),
            }
        })
        .collect()
}

/// One row of constant cos(theta_1) by the direct sum: the same values as `Spectrum::film_rgb` at
/// each thickness.
/// On either thickness axis d is a polynomial of degree 2 in the column index, and so is the phase:
/// the phasor e^{i delta} is advanced by two complex multiplications instead of a sine and cosine.
pub fn bake_row(spec: &LutSpec, spectrum: &Spectrum, cos_theta_1: f64) -> Vec<Polarised<DVec3>> {
    let film = spec.stack.at(cos_theta_1);
    let d: Vec<f64> = (0..spec.width).map(|i| spec.thickness_at(i)).collect();
    let Some((phase_per_nm, airy_s, airy_p)) = film.propagating() else {
        return d.iter().map(|&d_nm| spectrum.film_rgb_polarised_at(&film, d_nm)).collect();
    };
    // Re-anchor the stepped phasor every so often so that rounding cannot accumulate.
    const REANCHOR: usize = 64;
    let [_, d_linear, d_quadratic] = spec.thickness_axis.polynomial(spec.width, spec.thickness_nm);
    let mut rgb = vec![Polarised { s: DVec3::ZERO, p: DVec3::ZERO }; spec.width];
    for s in &spectrum.samples {
        let (centre, width) = PhaseBin::factors(s.lambda_nm, s.bin_nm);
        let mut delta = Phasor::new(phase_per_nm * centre, d_linear, d_quadratic);
        let width_per_nm = phase_per_nm * width;
        for (i, (&d_nm, out)) in d.iter().zip(rgb.iter_mut()).enumerate() {
            if i % REANCHOR == 0 {
                delta.anchor(i, d_nm);
            }
            let r = if d_nm <= 0.0 {
                film.reflectance(d_nm, s.lambda_nm, s.bin_nm)
            } else {
                let bin = PhaseBin { delta: delta.k * d_nm, z: delta.z, width: width_per_nm * d_nm };
                Polarised { s: airy_s.bin_average(&bin), p: airy_p.bin_average(&bin) }
            };
            out.s += s.rgb_weight * r.s;
            out.p += s.rgb_weight * r.p;
            delta.advance();
        }
    }
    rgb
}

/// The plain bake that the transform is timed against (`thinfilm-bake bake-times`, the criterion
/// benchmark `bake`): at each texel, Eq. 5 at every point of the spectrum for s and p, with no bin
/// average and no stepped phasors, in parallel over rows as `bake` is. For timing only: without
/// Eq. 8 thick films alias.
pub fn bake_point_sum(spec: &LutSpec) -> Vec<Polarised<DVec3>> {
    let spectrum = spectrum_for(spec);
    let FilmStack { eta_outer: eta_1, eta_film: eta_2, eta_inner: eta_3 } = spec.stack;
    (0..spec.height)
        .into_par_iter()
        .flat_map_iter(|row| {
            let cos_theta_1 = spec.cos_at(row);
            let cos_2 = cos_theta_in(eta_1, cos_theta_1, eta_2);
            let cos_3 = cos_theta_in(eta_1, cos_theta_1, eta_3);
            let (r12_s, r12_p) = fresnel_r(eta_1, Complex64::new(cos_theta_1, 0.0), eta_2, cos_2);
            let (r23_s, r23_p) = fresnel_r(eta_2, cos_2, eta_3, cos_3);
            let spectrum = &spectrum;
            (0..spec.width).map(move |i| {
                let phase_nm = 4.0 * std::f64::consts::PI * eta_2 * cos_2 * spec.thickness_at(i);
                let airy = |r12: Complex64, r23: Complex64, z: Complex64| {
                    ((r12 + r23 * z) / (1.0 + r12 * r23 * z)).norm_sqr()
                };
                spectrum.samples.iter().fold(Polarised { s: DVec3::ZERO, p: DVec3::ZERO }, |sum, s| {
                    let z = (Complex64::i() * phase_nm / s.lambda_nm).exp();
                    Polarised {
                        s: sum.s + s.rgb_weight * airy(r12_s, r23_s, z),
                        p: sum.p + s.rgb_weight * airy(r12_p, r23_p, z),
                    }
                })
            })
        })
        .collect()
}

/// e^{i k d_i} along the column index i, for d_i = a + b i + c i^2: each step multiplies by
/// e^{i k (d_{i+1} - d_i)}, which itself turns by e^{i 2 k c} per step.
struct Phasor {
    k: f64,
    d_linear: f64,
    d_quadratic: f64,
    z: Complex64,
    step: Complex64,
    step_growth: Complex64,
}

impl Phasor {
    fn new(k: f64, d_linear: f64, d_quadratic: f64) -> Self {
        let step_growth = Complex64::from_polar(1.0, 2.0 * k * d_quadratic);
        Phasor { k, d_linear, d_quadratic, z: Complex64::ONE, step: Complex64::ONE, step_growth }
    }

    fn anchor(&mut self, i: usize, d_nm: f64) {
        self.z = Complex64::from_polar(1.0, self.k * d_nm);
        self.step =
            Complex64::from_polar(1.0, self.k * (self.d_linear + self.d_quadratic * (2.0 * i as f64 + 1.0)));
    }

    fn advance(&mut self) {
        self.z *= self.step;
        self.step *= self.step_growth;
    }
}
