//! Tabulating the spectral sum over the LUT's grid, in parallel over rows of constant angle.

use crate::airy::PhaseBin;
use crate::lut::{Lut, LutSpec};
use crate::spectral::{Spectrum, WavelengthGrid};
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The spectral sum that a LUT of this spec tabulates.
pub fn spectrum_for(spec: &LutSpec) -> Spectrum {
    Spectrum::new(spec.illuminant, WavelengthGrid::Step(spec.step_nm)).in_primaries(spec.primaries)
}

/// Bakes the table. `progress` is called with the number of rows done after each row.
pub fn bake(spec: &LutSpec, progress: &(dyn Fn(usize) + Sync)) -> Lut {
    let spectrum = spectrum_for(spec);
    let done = AtomicUsize::new(0);
    let rows: Vec<Vec<[f32; 3]>> = (0..spec.height)
        .into_par_iter()
        .map(|row| {
            let texels = bake_row(spec, &spectrum, spec.cos_at(row))
                .into_iter()
                .map(|rgb| rgb.as_vec3().to_array().map(|c| spec.precision.round(c)))
                .collect();
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            texels
        })
        .collect();
    Lut { spec: *spec, texels: rows.concat() }
}

/// One row of constant cos(theta_1): the same values as `Spectrum::film_rgb` at each thickness.
/// On either thickness axis d is a polynomial of degree 2 in the column index, and so is the phase:
/// the phasor e^{i delta} is advanced by two complex multiplications instead of a sine and cosine.
pub fn bake_row(spec: &LutSpec, spectrum: &Spectrum, cos_theta_1: f64) -> Vec<DVec3> {
    let film = spec.stack.at(cos_theta_1);
    let d: Vec<f64> = (0..spec.width).map(|i| spec.thickness_at(i)).collect();
    let Some((phase_per_nm, airy_s, airy_p)) = film.propagating() else {
        return d.iter().map(|&d_nm| spectrum.film_rgb_at(&film, d_nm)).collect();
    };
    // Re-anchor the stepped phasor every so often so that rounding cannot accumulate.
    const REANCHOR: usize = 64;
    let [_, d_linear, d_quadratic] = spec.thickness_axis.polynomial(spec.width, spec.thickness_nm);
    let mut rgb = vec![DVec3::ZERO; spec.width];
    for s in &spectrum.samples {
        let (centre, width) = PhaseBin::factors(s.lambda_nm, s.bin_nm);
        let mut delta = Phasor::new(phase_per_nm * centre, d_linear, d_quadratic);
        let width_per_nm = phase_per_nm * width;
        for (i, (&d_nm, out)) in d.iter().zip(rgb.iter_mut()).enumerate() {
            if i % REANCHOR == 0 {
                delta.anchor(i, d_nm);
            }
            let r = if d_nm <= 0.0 {
                film.reflectance(d_nm, s.lambda_nm, s.bin_nm).unpolarised()
            } else {
                let bin = PhaseBin { delta: delta.k * d_nm, z: delta.z, width: width_per_nm * d_nm };
                0.5 * (airy_s.bin_average(&bin) + airy_p.bin_average(&bin))
            };
            *out += s.rgb_weight * r;
            delta.advance();
        }
    }
    rgb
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
