//! Tabulating the spectral sum over the LUT's grid, in parallel over rows of constant angle: by
//! the spectrum's Fourier transform where the film's harmonics allow (MODEL.md, Eq. 19-22), by the
//! direct sum elsewhere (near grazing incidence).

use crate::airy::{FilmStack, Polarised};
use crate::coherence;
use crate::fresnel::{cos_theta_in, fresnel_r};
use crate::lut::{Lut, LutSpec};
use crate::spectral::{DirectSum, Scratch, Spectrum, WavelengthGrid};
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
    bake_with_transform(spec, progress).0
}

/// `bake`, and the transform it built (`SpectralTransform::for_lut` of `spectrum_for(spec)`),
/// for an error report to reuse.
pub fn bake_with_transform(spec: &LutSpec, progress: &(dyn Fn(usize) + Sync)) -> (Lut, SpectralTransform) {
    let (texels, transform) = bake_spectrum(spec, &spectrum_for(spec), progress);
    (Lut::new(*spec, texels), transform)
}

/// The texels of a table over `spec`'s grid of the sum over `spectrum`'s samples, whatever their
/// weights mean (`bands::BandTables` sums band means with it), and the transform built for it.
pub fn bake_spectrum(
    spec: &LutSpec,
    spectrum: &Spectrum,
    progress: &(dyn Fn(usize) + Sync),
) -> (Vec<Polarised<[f32; 3]>>, SpectralTransform) {
    let envelope = transform::envelope_for(spec, spectrum);
    let done = AtomicUsize::new(0);
    let white: DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight).sum();
    // In a table of thick films, each row's texels past that row's own coherence limit take the
    // incoherent sum, within INCOHERENT_DE of their colour: near grazing incidence that is from a
    // few micrometres on, where the direct sum would take the closed form at every sample.
    let columns: Vec<usize> = match envelope.as_ref().filter(|_| transform::of_thick_films(spec)) {
        Some(envelope) => coherence::row_limits(spec, spectrum, envelope)
            .into_iter()
            .map(|limit| match limit {
                Some(limit) => (0..spec.width).take_while(|&i| spec.thickness_at(i) < limit).count().max(1),
                None => spec.width,
            })
            .collect(),
        None => vec![spec.width; spec.height],
    };
    let (harmonics, reach) = transform::lut_rows(spec, spectrum, envelope.as_deref(), &columns);
    let finish_row = |row: usize, mut rgb: Vec<Polarised<DVec3>>| -> Row {
        let incoherent = coherence::incoherent(&spec.stack, spec.cos_at(row)).map(|r| white * r);
        rgb.resize(spec.width, incoherent);
        if spec.incoherent_tail {
            *rgb.last_mut().expect("a row of at least two texels") = incoherent;
        }
        progress(done.fetch_add(1, Ordering::Relaxed) + 1);
        let texel = |rgb: DVec3| rgb.as_vec3().to_array().map(|c| spec.precision.round(c));
        rgb.into_iter().map(|rgb| rgb.map(texel)).collect()
    };
    // The directly summed rows are few and each costs as much as dozens of the others: one task
    // each, so that both cores share them while the transform's table is built.
    let direct: Vec<usize> = (0..spec.height).filter(|&row| harmonics[row].is_none()).collect();
    let (transform, direct_rows): (SpectralTransform, Vec<Row>) = rayon::join(
        || SpectralTransform::new(spectrum, reach, envelope),
        || {
            direct
                .par_iter()
                .with_max_len(1)
                .map(|&row| finish_row(row, bake_row(spec, spectrum, spec.cos_at(row), columns[row])))
                .collect()
        },
    );
    let mut rows: Vec<Option<Row>> = vec![None; spec.height];
    for (&row, texels) in direct.iter().zip(direct_rows) {
        rows[row] = Some(texels);
    }
    rows.par_iter_mut().zip(&harmonics).enumerate().for_each(|(row, (texels, h))| {
        if let Some(h) = h {
            *texels = Some(finish_row(
                row,
                transform_row(spec, spectrum, &transform, spec.cos_at(row), h, columns[row]),
            ));
        }
    });
    (rows.into_iter().flatten().flatten().collect(), transform)
}

/// One row of constant cos(theta_1) by the transform (Eq. 20), the film's harmonics given. The
/// thinnest films, whose series are too long for the table, are summed directly with the row's
/// stepped phasors (`bake_row`); a later texel that the transform cannot serve is summed on its own.
pub fn transform_row(
    spec: &LutSpec,
    spectrum: &Spectrum,
    transform: &SpectralTransform,
    cos_theta_1: f64,
    harmonics: &Polarised<Harmonics>,
    columns: usize,
) -> Vec<Polarised<DVec3>> {
    let film = spec.stack.at(cos_theta_1);
    let sum = DirectSum::new(spectrum);
    // d = 0 is the bare interface (Eq. 9), which has no harmonics.
    let d: Vec<f64> = (0..columns).map(|i| spec.thickness_at(i)).collect();
    let by_transform = transform.film_rgb_polarised_along(harmonics, &d);
    let leading = by_transform.iter().take_while(|rgb| rgb.is_none()).count();
    let mut rgb = bake_row(spec, spectrum, cos_theta_1, leading);
    rgb.extend(
        by_transform[leading..]
            .iter()
            .zip(leading..)
            .map(|(rgb, i)| rgb.unwrap_or_else(|| sum.film_rgb_polarised_at(&film, d[i]))),
    );
    rgb
}

/// One row of constant cos(theta_1) by the direct sum: `Spectrum::film_rgb_polarised_at` at each
/// thickness (but for the order of the sum). On either thickness axis d is a polynomial of degree 2 in the
/// column index, and so is each bin's phase: the phasors e^{i delta} are advanced by two complex
/// multiplications instead of a sine and cosine, all wavelengths of a column in one pass.
pub fn bake_row(
    spec: &LutSpec,
    spectrum: &Spectrum,
    cos_theta_1: f64,
    columns: usize,
) -> Vec<Polarised<DVec3>> {
    let film = spec.stack.at(cos_theta_1);
    let sum = DirectSum::new(spectrum);
    let d: Vec<f64> = (0..columns).map(|i| spec.thickness_at(i)).collect();
    let Some((phase_per_nm, airy_s, airy_p)) = film.propagating() else {
        return d.iter().map(|&d_nm| spectrum.film_rgb_polarised_at(&film, d_nm)).collect();
    };
    // Re-anchor the stepped phasors every so often so that rounding cannot accumulate.
    const REANCHOR: usize = 64;
    let [_, d_linear, d_quadratic] = spec.thickness_axis.polynomial(spec.width, spec.thickness_nm);
    let mut phasors = Phasors::new(sum.centres().iter().map(|c| phase_per_nm * c), d_linear, d_quadratic);
    let mut scratch = Scratch::default();
    d.iter()
        .enumerate()
        .map(|(i, &d_nm)| {
            if i % REANCHOR == 0 {
                phasors.anchor(i, d_nm);
            }
            let rgb = if d_nm <= 0.0 {
                spectrum.film_rgb_polarised_at(&film, d_nm)
            } else {
                sum.rgb_from_phasors(
                    (&airy_s, &airy_p),
                    phase_per_nm * d_nm,
                    (&phasors.z[0], &phasors.z[1]),
                    &mut scratch,
                )
            };
            phasors.advance();
            rgb
        })
        .collect()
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

/// e^{i k d_i} along the column index i for many k at once, for d_i = a + b i + c i^2: each step
/// multiplies by e^{i k (d_{i+1} - d_i)}, which itself turns by e^{i 2 k c} per step. Real and
/// imaginary parts in arrays of their own, so that a step over all k vectorises.
struct Phasors {
    k: Vec<f64>,
    d_linear: f64,
    d_quadratic: f64,
    z: [Vec<f64>; 2],
    step: [Vec<f64>; 2],
    step_growth: [Vec<f64>; 2],
}

impl Phasors {
    fn new(k: impl Iterator<Item = f64>, d_linear: f64, d_quadratic: f64) -> Self {
        let k: Vec<f64> = k.collect();
        let unit = |phase: &dyn Fn(f64) -> f64| -> [Vec<f64>; 2] {
            let (im, re) = k.iter().map(|&k| phase(k).sin_cos()).unzip();
            [re, im]
        };
        let step_growth = unit(&|k| 2.0 * k * d_quadratic);
        let (z, step) = (unit(&|_| 0.0), unit(&|_| 0.0));
        Phasors { k, d_linear, d_quadratic, z, step, step_growth }
    }

    fn anchor(&mut self, i: usize, d_nm: f64) {
        let step_nm = self.d_linear + self.d_quadratic * (2.0 * i as f64 + 1.0);
        for (j, k) in self.k.iter().enumerate() {
            (self.z[1][j], self.z[0][j]) = (k * d_nm).sin_cos();
            (self.step[1][j], self.step[0][j]) = (k * step_nm).sin_cos();
        }
    }

    fn advance(&mut self) {
        let [z_re, z_im] = &mut self.z;
        let [step_re, step_im] = &mut self.step;
        let [growth_re, growth_im] = &self.step_growth;
        let n = self.k.len();
        let (z_re, z_im, step_re, step_im) =
            (&mut z_re[..n], &mut z_im[..n], &mut step_re[..n], &mut step_im[..n]);
        let (growth_re, growth_im) = (&growth_re[..n], &growth_im[..n]);
        for j in 0..n {
            let (zr, zi, sr, si) = (z_re[j], z_im[j], step_re[j], step_im[j]);
            (z_re[j], z_im[j]) = (zr * sr - zi * si, zr * si + zi * sr);
            (step_re[j], step_im[j]) =
                (sr * growth_re[j] - si * growth_im[j], sr * growth_im[j] + si * growth_re[j]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::airy::TAYLOR_TOLERANCE;
    use crate::lut::Precision;

    /// The default table, baked in f32, against the direct sum at every fifth texel of every row:
    /// each within twice TAYLOR_TOLERANCE per unit of absolute weight (each side is within it of
    /// Eq. 8 summed exactly) and the f32 rounding. The table holds every way a texel is baked:
    /// directly summed rows, the thinnest films of transform rows by the row's stepped phasors,
    /// texels summed on their own, and the transform.
    #[test]
    fn the_bake_is_the_direct_sum_within_its_bound() {
        let spec = LutSpec { precision: Precision::Float, ..LutSpec::soap_default() };
        let spectrum = spectrum_for(&spec);
        let (texels, transform) = bake_spectrum(&spec, &spectrum, &|_| ());
        let weight_abs: DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight.abs()).sum();
        let worst = (0..spec.height)
            .into_par_iter()
            .map(|row| {
                let film = spec.stack.at(spec.cos_at(row));
                (0..spec.width).step_by(5).fold(0.0f64, |worst, i| {
                    let want = spectrum.film_rgb_polarised_at(&film, spec.thickness_at(i));
                    let got = texels[row * spec.width + i].map(|c| DVec3::from_array(c.map(f64::from)));
                    [(got.s, want.s), (got.p, want.p)].into_iter().fold(worst, |worst, (got, want)| {
                        let rounding = want.abs() * f64::from(f32::EPSILON);
                        worst.max(
                            ((got - want).abs() / (2.0 * TAYLOR_TOLERANCE * weight_abs + rounding))
                                .max_element(),
                        )
                    })
                })
            })
            .reduce(|| 0.0, f64::max);
        // How the texels were baked, as bake_spectrum decides it.
        let envelope = transform::envelope_for(&spec, &spectrum);
        let (harmonics, _) =
            transform::lut_rows(&spec, &spectrum, envelope.as_deref(), &vec![spec.width; spec.height]);
        let d: Vec<f64> = (0..spec.width).map(|i| spec.thickness_at(i)).collect();
        let (mut direct_rows, mut leading, mut lone, mut by_transform) = (0, 0, 0, 0);
        for h in &harmonics {
            let Some(h) = h else {
                direct_rows += 1;
                continue;
            };
            let rgb = transform.film_rgb_polarised_along(h, &d);
            let first = rgb.iter().take_while(|rgb| rgb.is_none()).count();
            let on_their_own = rgb[first..].iter().filter(|rgb| rgb.is_none()).count();
            (leading, lone, by_transform) =
                (leading + first, lone + on_their_own, by_transform + rgb.len() - first - on_their_own);
        }
        eprintln!(
            "bake against the direct sum: worst {worst:.2} of the bound; {direct_rows} direct rows, \
             {leading} thinnest films by stepped phasors, {lone} texels on their own, {by_transform} by the transform"
        );
        assert!(worst <= 1.0, "{worst}");
        assert!(
            direct_rows > 0
                && leading > spec.height
                && lone > 0
                && by_transform > spec.width * spec.height / 2
        );
    }

    /// bake/benches/point_sum.py, which `thinfilm-bake bake-times --numpy` times, sums what
    /// `bake_point_sum` sums: each texel within 1e-9 of it. Ignored, as it needs python3 with numpy:
    /// `cargo test --release -p thinfilm-bake --lib numpy -- --ignored`.
    #[test]
    #[ignore]
    fn the_numpy_point_sum_is_the_point_sum() {
        let spec = LutSpec { width: 64, height: 16, ..LutSpec::soap_default() };
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/point_sum.py");
        let output = std::process::Command::new("python3")
            .args([script, "64", "16", "--texels"])
            .output()
            .expect("python3 runs");
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
        let stdout = String::from_utf8(output.stdout).unwrap();
        let numpy: Vec<Vec<f64>> =
            stdout.lines().skip(1).map(|l| l.split(' ').map(|c| c.parse().unwrap()).collect()).collect();
        let rust = bake_point_sum(&spec);
        assert_eq!(numpy.len(), rust.len());
        let mut compared = 0;
        for (i, (n, r)) in numpy.iter().zip(&rust).enumerate() {
            let r = [r.s.to_array(), r.p.to_array()].concat();
            // At grazing incidence on the bare interface Eq. 5 is 0/0 in f64; the script takes its
            // limit, R = 1.
            if r.iter().any(|c| c.is_nan()) {
                assert_eq!((i / spec.width, i % spec.width), (0, 0), "only the corner is 0/0");
                continue;
            }
            for (n, r) in n.iter().zip(&r) {
                assert!((n - r).abs() <= 1e-9 * r.abs().max(1e-3), "texel {i}: {n} against {r}");
            }
            compared += 1;
        }
        assert_eq!(compared, rust.len() - 1);
    }
}
