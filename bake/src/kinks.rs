//! The spectral density's kinks (MODEL.md, Eq. 19). The density is piecewise linear in wavenumber
//! and zero one step beyond the tables (Eq. 8), so its transform is, exactly for u != 0,
//! F_c(u) = -(1 / u^2) sum_k s_c,k e^{i u kappa_k}, s_c,k the jumps of its slope at its nodes: one
//! complex exponential a node, where each sample's hat transform costs several and two divisions.
//! The transform's table (`transform::SpectralTransform`) and the envelope of thick films
//! (`coherence::Envelope`) are both sums over them.

use crate::airy::Hat;
use crate::spectral::Spectrum;
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;

/// Partial sums a weighted sum over the nodes keeps (`chunk_sums`); the nodes are padded to a
/// whole number of them.
const LANES: usize = 4;

/// The density's nodes in order of wavenumber and the jumps of its slope there, per channel.
pub struct Kinks {
    kappa: Vec<f64>,
    jumps: Vec<DVec3>,
}

impl Kinks {
    /// None for a spectrum of points, which has no density.
    pub fn of(spectrum: &Spectrum) -> Option<Kinks> {
        // Each sample's hat peaks at its node and ends at its neighbours' (Hat::new).
        let mut nodes: Vec<(f64, DVec3)> = Vec::with_capacity(3 * spectrum.samples.len());
        for s in &spectrum.samples {
            if s.bin_nm <= 0.0 {
                return None;
            }
            let (kappa, hat) = Hat::new(s.lambda_nm, s.bin_nm);
            nodes.push((kappa, s.rgb_weight * (2.0 / (hat.below + hat.above))));
            nodes.push((hat.lo, DVec3::ZERO));
            nodes.push((hat.hi, DVec3::ZERO));
        }
        nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
        // The end nodes of neighbouring samples are the samples' own nodes: keep each kappa once,
        // the sample's density where it has one.
        nodes.dedup_by(|later, earlier| {
            let same = (later.0 - earlier.0).abs() <= 1e-12 * earlier.0;
            if same && earlier.1 == DVec3::ZERO {
                earlier.1 = later.1;
            }
            same
        });
        let slope = |i: usize| (nodes[i + 1].1 - nodes[i].1) / (nodes[i + 1].0 - nodes[i].0);
        let jumps = (0..nodes.len())
            .map(|i| {
                let left = if i > 0 { slope(i - 1) } else { DVec3::ZERO };
                let right = if i + 1 < nodes.len() { slope(i) } else { DVec3::ZERO };
                right - left
            })
            .collect();
        Some(Kinks { kappa: nodes.iter().map(|n| n.0).collect(), jumps })
    }

    /// sum_k |s_c,k|: |F_c(u)| <= that / u^2.
    pub fn abs_sum(&self) -> DVec3 {
        self.jumps.iter().map(|s| s.abs()).sum()
    }

    /// The density's span in kappa, from its first node to its last.
    pub fn span(&self) -> (f64, f64) {
        (self.kappa[0], self.kappa[self.kappa.len() - 1])
    }

    /// S_p,c(u) = sum_k s_c,k x_k^p e^{i u x_k}, x_k = kappa_k - kappa_0, for p < P, at u = j du
    /// for j in 0..n (so that d^p/du^p of sum_k s_c,k e^{i u x_k} is i^p S_p,c). The phasors
    /// are stepped by one complex multiplication a node and sample, re-anchored every CHUNK
    /// samples so that rounding cannot accumulate; four partial sums a channel, so that the
    /// sums over the nodes vectorise.
    pub fn sums<const P: usize>(&self, kappa_0: f64, du: f64, n: usize) -> Vec<[[Complex64; 3]; P]> {
        const CHUNK: usize = 64;
        // Nodes padded to a whole number of lanes with zero jumps.
        let len = self.kappa.len().next_multiple_of(LANES);
        let x: Vec<f64> = (0..len).map(|k| self.kappa.get(k).map_or(0.0, |kappa| kappa - kappa_0)).collect();
        let weights: Vec<[Vec<f64>; 3]> = (0..P)
            .map(|p| {
                std::array::from_fn(|c| {
                    (0..len).map(|k| self.jumps.get(k).map_or(0.0, |s| s[c] * x[k].powi(p as i32))).collect()
                })
            })
            .collect();
        let (step_im, step_re): (Vec<f64>, Vec<f64>) = x.iter().map(|x| (du * x).sin_cos()).unzip();
        (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .flat_map_iter(|chunk| {
                let first = chunk * CHUNK;
                let (mut e_im, mut e_re): (Vec<f64>, Vec<f64>) =
                    x.iter().map(|x| (first as f64 * du * x).sin_cos()).unzip();
                let mut out = vec![[[Complex64::ZERO; 3]; P]; CHUNK.min(n - first)];
                chunk_sums(&weights, (&step_re, &step_im), (&mut e_re, &mut e_im), &mut out);
                out
            })
            .collect()
    }
}

/// One chunk of `Kinks::sums`: at each of its samples (the first at the phasors `e` given, each
/// next one step on), sum_k w_k e_k for each weight row (per power p and channel c) in LANES
/// partial sums, so that the sums over the nodes vectorise. Compiled for AVX2 as well where the
/// CPU has it (without FMA, so that the values are the same on either path).
fn chunk_sums<const P: usize>(
    weights: &[[Vec<f64>; 3]],
    step: (&[f64], &[f64]),
    e: (&mut [f64], &mut [f64]),
    out: &mut [[[Complex64; 3]; P]],
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has just been found to support AVX2.
        return unsafe { chunk_sums_avx2(weights, step, e, out) };
    }
    chunk_sums_body(weights, step, e, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn chunk_sums_avx2<const P: usize>(
    weights: &[[Vec<f64>; 3]],
    step: (&[f64], &[f64]),
    e: (&mut [f64], &mut [f64]),
    out: &mut [[[Complex64; 3]; P]],
) {
    chunk_sums_body(weights, step, e, out)
}

#[inline(always)]
fn chunk_sums_body<const P: usize>(
    weights: &[[Vec<f64>; 3]],
    (step_re, step_im): (&[f64], &[f64]),
    (e_re, e_im): (&mut [f64], &mut [f64]),
    out: &mut [[[Complex64; 3]; P]],
) {
    let len = e_re.len();
    let (e_im, step_re, step_im) = (&mut e_im[..len], &step_re[..len], &step_im[..len]);
    for (i, o) in out.iter_mut().enumerate() {
        if i > 0 {
            for k in 0..len {
                (e_re[k], e_im[k]) = (
                    e_re[k] * step_re[k] - e_im[k] * step_im[k],
                    e_re[k] * step_im[k] + e_im[k] * step_re[k],
                );
            }
        }
        // The three channels of a power in one pass, each phasor loaded once for them.
        for (o, [w_r, w_g, w_b]) in o.iter_mut().zip(weights) {
            let (mut re, mut im) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
            for k in (0..len).step_by(LANES) {
                for (c, w) in
                    [&w_r[k..k + LANES], &w_g[k..k + LANES], &w_b[k..k + LANES]].into_iter().enumerate()
                {
                    for l in 0..LANES {
                        re[c][l] += w[l] * e_re[k + l];
                        im[c][l] += w[l] * e_im[k + l];
                    }
                }
            }
            for (o, (re, im)) in o.iter_mut().zip(re.iter().zip(&im)) {
                *o = Complex64::new((re[0] + re[1]) + (re[2] + re[3]), (im[0] + im[1]) + (im[2] + im[3]));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::airy::hat_transform;
    use crate::Illuminant;

    /// The kink form against each sample's hat transform summed (Eq. 19), and its derivatives.
    #[test]
    fn the_kink_sums_are_the_transform_of_the_hats() {
        let spectrum = Spectrum::reference(Illuminant::D65);
        let kinks = Kinks::of(&spectrum).expect("a spectrum with bins");
        let (lo, hi) = kinks.span();
        let kappa_0 = 0.5 * (lo + hi);
        let du = 997.0;
        let sums = kinks.sums::<3>(kappa_0, du, 200);
        let weight: DVec3 = spectrum.samples.iter().map(|s| s.rgb_weight.abs()).sum();
        eprintln!("sum of |s_k| per channel: {:?}", kinks.abs_sum().to_array().map(|s| format!("{s:.2e}")));
        for j in [1, 2, 63, 64, 65, 199] {
            let u = j as f64 * du;
            // d^p/du^p of G(u) = sum_j w_j e^{i u (kappa_j - kappa_0)} phi_j(u), from the hats.
            let mut want = [[Complex64::ZERO; 3]; 3];
            for s in &spectrum.samples {
                let (kappa, hat) = Hat::new(s.lambda_nm, s.bin_nm);
                let a = Complex64::new(0.0, kappa - kappa_0);
                let e = Complex64::from_polar(1.0, u * (kappa - kappa_0));
                let [h0, h1, h2] = hat_transform(hat.below, hat.above, u);
                let g = [e * h0, e * (a * h0 + h1), e * (a * a * h0 + a * h1 * 2.0 + h2)];
                for (want, g) in want.iter_mut().zip(g) {
                    for (want, w) in want.iter_mut().zip(s.rgb_weight.to_array()) {
                        *want += g * w;
                    }
                }
            }
            // G = -S_0 / u^2, G' = 2 S_0 / u^3 - i S_1 / u^2, G'' = -6 S_0 / u^4 + 4 i S_1 / u^3 + S_2 / u^2.
            let [s0, s1, s2] = sums[j];
            let i = Complex64::i();
            for c in 0..3 {
                let got = [
                    -s0[c] / (u * u),
                    2.0 * s0[c] / (u * u * u) - i * s1[c] / (u * u),
                    -6.0 * s0[c] / u.powi(4) + 4.0 * i * s1[c] / (u * u * u) + s2[c] / (u * u),
                ];
                for p in 0..3 {
                    let scale = weight[c] * (0.5 * (hi - lo)).powi(p as i32);
                    let error = (got[p] - want[p][c]).norm() / scale;
                    assert!(
                        error < 1e-11,
                        "u {u} channel {c} derivative {p}: {} against {}",
                        got[p],
                        want[p][c]
                    );
                }
            }
        }
    }
}
