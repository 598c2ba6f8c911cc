//! The CPU path: the same rays, shell crossings and environment lookups as `shaders/trace.wgsl`,
//! function for function, in f32. A bubble is a thin spherical shell: at every film crossing it
//! reflects R times the radiance from the mirror direction and passes (1 - R) straight on.

use crate::bvh::{Bvh, Crossings};
use crate::camera::{sample_offset, View};
use crate::crossing::{shell_crossing, shell_roots, Crossing};
use crate::env::EnvMap;
use crate::film::{FilmMethod, FilmShading};
use crate::frame::Aov;
use crate::layout::BubbleData;
use crate::noise::{thickness_nm, NoiseFilm};
use crate::polarisation::{diagonal_sign, BandColours, Diattenuation, Weight};
use glam::Vec3;
use thinfilm_bake::bands::{BandMeans, SPECTRAL_BANDS};
use thinfilm_bake::Polarised;

/// Film crossings followed along one ray, front to back; beyond this a ray goes on unshaded
/// (it would take 16 bubbles in a row).
pub const MAX_CROSSINGS: u32 = 32;

/// Below this |dir x normal| a crossing is taken as normal incidence, where s and p are one.
const S_AXIS_MIN: f32 = 1e-6;

/// How far along a ray that leaves a film its own film is not met again (rounding would find it
/// at t ~ 0); twin of `self_offset`.
fn self_offset(b: &BubbleData) -> f32 {
    1e-4 * b.radius
}

/// Most reflected bounces a run may ask for: past this the weight left is below any colour's
/// resolution except at the very rim, and each bounce costs a crossing.
pub const MAX_REFLECTED_BOUNCES: u32 = 16;

/// A reflected ray whose weight has fallen below this in every channel and polarisation is not
/// reflected again: what is left leaves whole, as after the last bounce, so no light is lost,
/// only sent one bounce early. It spares the interior, where R ~ 0.05, every bounce after the
/// second; only rays near the rim, where R -> 1, take them all. Measured on the image scenes,
/// 1e-3 and 1e-4 give the same image error to 0.03 dE2000 (p99). Twin of `REFLECTED_CUT`.
pub const REFLECTED_CUT: f32 = 1e-3;

/// An onward reflection (Eq. M6) weaker than this in every channel and polarisation reads the
/// environment in its mirror direction instead of being followed: what a followed ray adds is
/// the films it meets beyond, a few percent of its weight. Over the overlapping bubbles 1e-2 gives
/// the image of REFLECTED_CUT to the third decimal in p99 (interior max 1.406 against 1.378, a
/// build with REFLECTED_CUT here) and spares the interior's weak onward rays (about 4% of the
/// built-in scene's frame on llvmpipe, the two builds timed in turns).
/// Twin of `ONWARD_CUT`.
pub const ONWARD_CUT: f32 = 1e-2;

/// The real-time path's shortcuts that can be turned off (runtime/MODEL.md §10); each is a
/// pipeline constant on the GPU (`POLARISED`, `DIAGONAL`, `REFLECTED_BOUNCES`, `CHORD_REST`,
/// `ONWARD_REFLECTIONS`, `SPECTRAL_BANDS`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Transport {
    /// s and p carried apart along each ray (Eq. M1-M3); false averages them at every crossing.
    pub polarised: bool,
    /// With `polarised`, the diagonal linear polarisation (w_U) that a turn of the plane of
    /// incidence between bubbles moves light into is carried too (Eq. M2); false drops it.
    pub diagonal: bool,
    /// How many times a reflected ray is reflected again at the first film it meets before what
    /// is left goes on as `chord_rest` says (Eq. M4).
    pub reflected_bounces: u32,
    /// What is left inside a bubble after the last bounce leaves along the rest of its chord
    /// series (Eq. M5); false: whole, in its last direction.
    pub chord_rest: bool,
    /// The films that the light passed at a followed bounce crosses on its way on reflect into
    /// followed rays too, up to ONWARD_RAYS of them a camera ray (Eq. M6); false: they reflect
    /// the environment only.
    pub onward_reflections: bool,
    /// With the LUT, the products of film colours along a ray are corrected by the films'
    /// means over SPECTRAL_BANDS bands of the spectrum (Eq. M7-M9); false: RGB products alone.
    /// Other film methods carry none (`Transport::for_film`).
    pub bands: bool,
}

impl Transport {
    /// The one-bounce, unpolarised transport of the first real-time path.
    pub const SIMPLE: Transport = Transport {
        polarised: false,
        diagonal: false,
        reflected_bounces: 1,
        chord_rest: false,
        onward_reflections: false,
        bands: false,
    };
    /// What the renderer draws with unless told otherwise. Two bounces, not more: the rest of
    /// each chord series (Eq. M5) takes the later ones, and the frame time the bounces after the
    /// second took pays for the onward reflections (Eq. M6), which bring overlapping bubbles to
    /// the truth; the spectral bands (Eq. M9) bring the two-tone sky's interior within the aims
    /// (runtime/MODEL.md, "The default transport").
    pub const DEFAULT: Transport = Transport {
        polarised: true,
        diagonal: true,
        reflected_bounces: 2,
        chord_rest: true,
        onward_reflections: true,
        bands: true,
    };
    /// The default with RGB products alone (`--no-spectral-bands`).
    pub const RGB_PRODUCTS: Transport = Transport { bands: false, ..Transport::DEFAULT };

    /// This transport as `film` carries it: the bands are baked beside a LUT (Eq. M7), so other
    /// film methods carry none.
    pub fn for_film(self, film: FilmMethod) -> Transport {
        Transport { bands: self.bands && film == FilmMethod::Lut, ..self }
    }
}

/// Everything the tracer reads, for one frame.
pub struct Tracer<'a> {
    pub view: View,
    pub samples: u32,
    pub aov: Aov,
    pub time: f32,
    pub bubbles: &'a [BubbleData],
    pub bvh: &'a Bvh,
    /// Whether a reflected ray can meet another bubble (false: only the shell it leaves).
    pub reflection_tests: bool,
    pub env: &'a EnvMap,
    pub film: &'a FilmShading<'a>,
    pub transport: Transport,
    /// The band colours (Eq. M8) where the bands are carried (`Transport::bands` with a LUT).
    pub band_colours: Option<BandColours>,
}

/// A film crossing, shaded.
struct Shaded {
    point: Vec3,
    /// The direction of the ray that met the film.
    dir: Vec3,
    reflected: Vec3,
    thickness_nm: f32,
    reflectance: Polarised<Vec3>,
    /// The unit normal of the plane of incidence (zero at normal incidence).
    s_axis: Vec3,
    /// The sign of the film's r_s conj(r_p) (`diagonal_sign`) where w_U is carried
    /// (`Transport::diagonal`), else None.
    diagonal_sign: Option<f32>,
    /// The reflected cone's half-width grows by this over a curved film (ray-cone widening).
    spread_gain: f32,
    /// The film's band means where the bands are carried.
    band_means: Option<BandMeans>,
}

impl Shaded {
    /// The weights of the reflected and of the transmitted light, for the weight `w` of the ray
    /// that met the film. Near grazing incidence a film's RGB reflectance can exceed 1 in a
    /// channel (the out-of-gamut colour of a spectrum just under 1, bake/MODEL.md Eq. 11): it is
    /// capped at 1 here, so that no crossing passes a negative share of a channel, and a chord
    /// series R^k inside a bubble dies out instead of growing (Eq. M2). Twin of `split_weight`.
    fn split(&self, w: Weight, band_colours: Option<&BandColours>) -> (Weight, Weight) {
        let w = w.turned(self.s_axis, self.dir, self.diagonal_sign.is_some());
        let bands = self.band_means.zip(band_colours);
        let (reflected, passed) =
            Diattenuation::reflected_and_passed(self.capped(), self.diagonal_sign, bands);
        (w.times(reflected), w.times(passed))
    }

    /// The reflected ray of weight `w` that leaves this crossing of `bubble`, met with footprint
    /// `spread`; twin of `reflection`.
    fn reflection(&self, bubble: u32, spread: f32, w: Weight) -> Ray {
        Ray {
            origin: self.point,
            dir: self.reflected,
            spread: spread + self.spread_gain,
            from_bubble: bubble,
            w,
        }
    }

    /// The reflectance as `split` applies it, each channel at most 1; twin of `capped_reflectance`.
    fn capped(&self) -> Polarised<Vec3> {
        Polarised { s: self.reflectance.s.min(Vec3::ONE), p: self.reflectance.p.min(Vec3::ONE) }
    }
}

/// Most reflections a camera ray follows onward (Eq. M6): past this they reflect the
/// environment only, as with `Transport::onward_reflections` off. Over the overlapping bubbles 4
/// give the image of 8 to the third decimal (builds with 8 and 3; 3 gave interior max 2.16
/// against 1.38, `onward_reflections_bring_overlapping_bubbles_closer_to_the_truth`), and each ray
/// that can wait costs the shader a slot of registers. Twin of `ONWARD_RAYS`.
pub const ONWARD_RAYS: u32 = 4;

/// A ray that leaves a film: where it leaves, its direction and footprint, the bubble it leaves
/// and its weight. Twin of `Ray`.
#[derive(Clone, Copy)]
struct Ray {
    origin: Vec3,
    dir: Vec3,
    spread: f32,
    from_bubble: u32,
    w: Weight,
}

/// The reflections waiting to be followed onward, and how many a camera ray has taken. Twin of
/// `Onward`.
#[derive(Default)]
struct Onward {
    rays: Vec<Ray>,
    taken: u32,
}

/// The band sums of no bounce yet.
const NO_BAND_SUM: BandMeans = Polarised { s: [0.0; SPECTRAL_BANDS], p: [0.0; SPECTRAL_BANDS] };

/// Exits of a chord series that `Tracer::chord_rest` follows one by one, each one environment
/// lookup, before what is left leaves around their mean (Eq. M5); with the bounces, a chord series
/// is followed for up to MAX_REFLECTED_BOUNCES + CHORD_EXITS crossings. Twin of `CHORD_EXITS`.
pub const CHORD_EXITS: u32 = 16;

/// The mean direction of exits d_k = cos(k alpha) `dir` + sin(k alpha) `across`, k = 0, 1, ...,
/// weighted (1 - rho) rho^k, and the cone they spread over: the standard deviation of their
/// angle, added to the footprint `spread` (Eq. M5). Twin of `chord_mean`.
fn chord_mean(
    dir: Vec3,
    across: Vec3,
    (cos_alpha, sin_alpha): (f32, f32),
    rho: f32,
    spread: f32,
) -> (Vec3, f32) {
    // G = (1 - rho) / (1 - rho e^{i alpha}) = sum_k (1 - rho) rho^k e^{i k alpha}.
    let (den_re, den_im) = (1.0 - rho * cos_alpha, -rho * sin_alpha);
    let scale = (1.0 - rho) / (den_re * den_re + den_im * den_im);
    let mean = dir * (den_re * scale) + across * (-den_im * scale);
    let length = mean.length();
    let deviation = (2.0 * (1.0 - length)).max(0.0).sqrt();
    (if length > 0.0 { mean / length } else { dir }, spread + deviation)
}

impl Tracer<'_> {
    /// Environment radiance for a cone of angular width `spread`; twin of `env_lookup`.
    fn env(&self, dir: Vec3, spread: f32) -> Vec3 {
        let level = (spread.max(1e-8) / self.env.texel_angle()).log2();
        self.env.sample(dir, level)
    }

    /// What the camera sees through weight `w` of unpolarised radiance `l`; twin of `weight_of`.
    fn seen(&self, w: Weight, l: Vec3) -> Vec3 {
        w.of(l, self.band_colours.as_ref())
    }

    /// Twin of `shade_crossing`.
    fn shade(&self, origin: Vec3, dir: Vec3, hit: Crossing, footprint: f32) -> Shaded {
        let b = &self.bubbles[hit.bubble as usize];
        let point = origin + dir * hit.t;
        let normal = (point - Vec3::from_array(b.center)) / b.radius;
        let cos_theta = dir.dot(normal).abs().min(1.0);
        let film = NoiseFilm::from(b);
        let d_nm = if self.film.needs_thickness() { thickness_nm(normal, &film, self.time) } else { 0.0 };
        let mut reflectance = self.film.reflectance(b.film_layer, d_nm, cos_theta);
        if !self.transport.polarised {
            let mean = 0.5 * (reflectance.s + reflectance.p);
            reflectance = Polarised { s: mean, p: mean };
        }
        let reflected = dir - normal * (2.0 * dir.dot(normal));
        let s_axis = dir.cross(normal);
        let s_axis = if s_axis.length() > S_AXIS_MIN { s_axis.normalize() } else { Vec3::ZERO };
        Shaded {
            point,
            dir,
            reflected,
            thickness_nm: d_nm,
            reflectance,
            s_axis,
            diagonal_sign: (self.transport.polarised && self.transport.diagonal)
                .then(|| diagonal_sign(cos_theta, b.film_ior)),
            spread_gain: 2.0 * footprint / b.radius,
            band_means: self.film.band_means(b.film_layer, d_nm, cos_theta),
        }
    }

    /// The nearest crossing of a reflected ray, and whether it meets a film beyond that (only its
    /// own bubble's shell where no other can be met); twin of `reflected_crossings`.
    fn reflected_crossings(&self, origin: Vec3, dir: Vec3, t_min: f32, from_bubble: u32) -> Crossings {
        if self.reflection_tests {
            return self.bvh.next_crossings(self.bubbles, origin, dir, t_min);
        }
        match shell_roots(&self.bubbles[from_bubble as usize], origin, dir) {
            Some((t0, _)) if t0 > t_min => {
                Crossings { first: Some(Crossing { t: t0, bubble: from_bubble }), beyond: true }
            }
            Some((_, t1)) if t1 > t_min => {
                Crossings { first: Some(Crossing { t: t1, bubble: from_bubble }), beyond: false }
            }
            _ => Crossings { first: None, beyond: false },
        }
    }

    /// What the camera sees, with weight `w`, along a reflected ray (Eq. M4): at the first film
    /// it meets, the bounce, the light it passes goes on through the films beyond, each of them
    /// reflecting into `onward` (Eq. M6) or the environment, and the light it reflects is
    /// followed again, `reflected_bounces` times; what is left then goes on along the rest of its
    /// chord series (`chord_rest`, Eq. M5) or, with that off, below the cut or once it has left
    /// every bubble, leaves whole in its direction. Inside one bubble this is the chord series of
    /// its internal bounces. Each bounce is one walk along the ray, its first crossing the bounce
    /// and the rest those of the light passed on, so that the shader shades crossings at one
    /// place. Twin of `trace_reflected`.
    fn trace_reflected(&self, ray: Ray, onward: &mut Onward) -> Vec3 {
        let Ray { mut origin, mut dir, mut spread, mut from_bubble, mut w } = ray;
        let mut radiance = Vec3::ZERO;
        // The rest takes the mean reflectance of the chord's followed crossings (those in the
        // bubble it ends in): its film where the film is uniform, and closer to what the later
        // crossings see where it varies.
        let mut sum = Polarised { s: Vec3::ZERO, p: Vec3::ZERO };
        let mut band_sum = NO_BAND_SUM;
        let mut bounces = 0.0;
        for _ in 0..self.transport.reflected_bounces {
            if w.largest() < REFLECTED_CUT {
                return radiance + self.seen(w, self.env(dir, spread));
            }
            let (mut walk_origin, mut walk_from) = (origin, from_bubble);
            let mut t_min = self_offset(&self.bubbles[from_bubble as usize]);
            let (mut passed, mut next, mut seen_on) = (w, None, Vec3::ZERO);
            for _ in 0..=MAX_CROSSINGS {
                let crossings = self.reflected_crossings(walk_origin, dir, t_min, walk_from);
                let Some(hit) = crossings.first else { break };
                let s = self.shade(walk_origin, dir, hit, spread * hit.t);
                let (reflected, transmitted) = s.split(passed, self.band_colours.as_ref());
                passed = transmitted;
                if next.is_some() {
                    // A film beyond the bounce, where the light it passed goes on.
                    let reflected = s.reflection(hit.bubble, spread, reflected);
                    if self.transport.onward_reflections
                        && onward.taken < ONWARD_RAYS
                        && reflected.w.largest() >= ONWARD_CUT
                    {
                        onward.rays.push(reflected);
                        onward.taken += 1;
                    } else {
                        seen_on += self.seen(reflected.w, self.env(reflected.dir, reflected.spread));
                    }
                    t_min = hit.t;
                    continue;
                }
                if hit.bubble != from_bubble {
                    (sum, band_sum, bounces) = (Polarised { s: Vec3::ZERO, p: Vec3::ZERO }, NO_BAND_SUM, 0.0);
                }
                let r = s.capped();
                (sum, bounces) = (Polarised { s: sum.s + r.s, p: sum.p + r.p }, bounces + 1.0);
                if let Some(b) = s.band_means {
                    for k in 0..SPECTRAL_BANDS {
                        (band_sum.s[k], band_sum.p[k]) = (band_sum.s[k] + b.s[k], band_sum.p[k] + b.p[k]);
                    }
                }
                next = Some(s.reflection(hit.bubble, spread, reflected));
                if !crossings.beyond {
                    // The passed light meets no film beyond the bounce: the walk ends here.
                    break;
                }
                (walk_origin, walk_from) = (s.point, hit.bubble);
                t_min = self_offset(&self.bubbles[hit.bubble as usize]);
            }
            let Some(bounce) = next else {
                return radiance + self.seen(w, self.env(dir, spread));
            };
            radiance += seen_on + self.seen(passed, self.env(dir, spread));
            Ray { origin, dir, spread, from_bubble, w } = bounce;
        }
        if self.transport.chord_rest {
            let mean = Polarised { s: sum.s / bounces, p: sum.p / bounces };
            let band_mean = band_sum.map(|b| b.map(|b| b / bounces));
            let ray = Ray { origin, dir, spread, from_bubble, w };
            return radiance + self.chord_rest(ray, mean, band_mean);
        }
        radiance + self.seen(w, self.env(dir, spread))
    }

    /// What the camera sees of `ray`, reflected ray with weight `w` that leaves `origin` on
    /// bubble `b`'s shell after its last followed bounce, with footprint `spread`, `r` the mean
    /// reflectance of the crossings followed in `b` and `r_bands` their mean band means (Eq. M5).
    /// Heading out of the bubble, it leaves whole. Heading in, it goes on along its chord family,
    /// each crossing at the last one's cos theta passing 1 - r out and reflecting r on:
    /// CHORD_EXITS exits in their own directions, then what is left around the mean direction of
    /// the rest. Twin of `chord_rest`.
    fn chord_rest(&self, ray: Ray, r: Polarised<Vec3>, r_bands: BandMeans) -> Vec3 {
        let Ray { origin, dir, spread, from_bubble: b, w } = ray;
        let bubble = &self.bubbles[b as usize];
        let offset = self_offset(bubble);
        let t = shell_crossing(bubble, origin, dir, offset);
        if t <= offset {
            return self.seen(w, self.env(dir, spread));
        }
        let normal = (origin + dir * t - Vec3::from_array(bubble.center)) / bubble.radius;
        let next = dir - normal * (2.0 * dir.dot(normal));
        let (cos_alpha, side) = (dir.dot(next), next - dir * dir.dot(next));
        let sin_alpha = side.length();
        let across = if sin_alpha > 0.0 { side / sin_alpha } else { Vec3::ZERO };
        // The footprint widens at each crossing as a bounce's does (section 5), by the chord's t.
        let widening = 1.0 + 2.0 * t / bubble.radius;
        let (mut exit, mut turn, mut spread, mut w) = (dir, (1.0f32, 0.0f32), spread, w);
        let mut radiance = Vec3::ZERO;
        // The exits reach the environment alone, which reads no w_U (Eq. M3): it is not carried.
        let bands = self.band_colours.as_ref().map(|m| (r_bands, m));
        let (rest_reflected, rest_passed) = Diattenuation::reflected_and_passed(r, None, bands);
        for _ in 0..CHORD_EXITS {
            if w.largest() < REFLECTED_CUT {
                return radiance + self.seen(w, self.env(exit, spread));
            }
            let passed = w.times(rest_passed);
            radiance += self.seen(passed, self.env(exit, spread));
            w = w.times(rest_reflected);
            turn = (turn.0 * cos_alpha - turn.1 * sin_alpha, turn.0 * sin_alpha + turn.1 * cos_alpha);
            exit = dir * turn.0 + across * turn.1;
            spread *= widening;
        }
        let across_k = across * turn.0 - dir * turn.1;
        let leave = |rho: Vec3| {
            let (mean, cone) =
                chord_mean(exit, across_k, (cos_alpha, sin_alpha), rho.element_sum() / 3.0, spread);
            self.env(mean, cone)
        };
        let f = w.filters(self.band_colours.as_ref());
        radiance + 0.5 * (f.s * leave(r.s) + f.p * leave(r.p))
    }

    /// Beauty radiance, and the first crossing's thickness and reflectance; twin of `trace_primary`.
    fn trace_primary(&self, dir: Vec3) -> (Vec3, f32, Vec3) {
        let origin = self.view.origin;
        let spread = self.view.pixel_angle();
        let mut radiance = Vec3::ZERO;
        let mut w = Weight::DETECTOR;
        let mut first: Option<(f32, Vec3)> = None;
        let mut onward = Onward::default();
        let mut t_min = 0.0;
        for _ in 0..MAX_CROSSINGS {
            let crossings = self.bvh.next_crossings(self.bubbles, origin, dir, t_min);
            let Some(hit) = crossings.first else { break };
            let s = self.shade(origin, dir, hit, spread * hit.t);
            first.get_or_insert((s.thickness_nm, 0.5 * (s.reflectance.s + s.reflectance.p)));
            let (reflected, transmitted) = s.split(w, self.band_colours.as_ref());
            radiance += self.trace_reflected(s.reflection(hit.bubble, spread, reflected), &mut onward);
            // Then the rays it left in `onward`.
            while let Some(ray) = onward.rays.pop() {
                radiance += self.trace_reflected(ray, &mut onward);
            }
            w = transmitted;
            t_min = hit.t;
            if !crossings.beyond {
                // No film beyond this one: the walk that would look for one is spared.
                break;
            }
        }
        radiance += self.seen(w, self.env(dir, spread));
        let (d_nm, reflectance) = first.unwrap_or((0.0, Vec3::ZERO));
        (radiance, d_nm, reflectance)
    }

    /// A pixel whose rays all miss every bubble; twin of `background`.
    pub fn background(&self, x: u32, y: u32) -> Vec3 {
        if self.aov != Aov::Beauty {
            return Vec3::ZERO;
        }
        let sum: Vec3 = (0..self.samples)
            .map(|s| self.env(self.view.ray(x, y, sample_offset(s)), self.view.pixel_angle()))
            .sum();
        sum / self.samples as f32
    }

    /// The pixel's value: the mean over its samples of the selected AOV; twin of `bubbles_covered`.
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for s in 0..self.samples {
            let (radiance, d_nm, reflectance) = self.trace_primary(self.view.ray(x, y, sample_offset(s)));
            sum += match self.aov {
                Aov::Beauty => radiance,
                Aov::Thickness => Vec3::splat(d_nm / 1000.0),
                Aov::Reflectance => reflectance,
            };
        }
        sum / self.samples as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chord_mean_is_the_mean_of_the_exits_summed_one_by_one() {
        for (alpha, rho) in
            [(0.02f64, 0.99f64), (0.1, 0.9), (1.0, 0.5), (3.0, 0.2), (std::f64::consts::PI, 0.3)]
        {
            // The exits d_k = cos(k alpha) x + sin(k alpha) y, summed until their weight is gone.
            let (mut mean, mut k) = (glam::DVec3::ZERO, 0);
            while rho.powi(k) > 1e-15 {
                let (sin, cos) = (k as f64 * alpha).sin_cos();
                mean += (1.0 - rho) * rho.powi(k) * glam::DVec3::new(cos, sin, 0.0);
                k += 1;
            }
            let (dir, cone) =
                chord_mean(Vec3::X, Vec3::Y, (alpha.cos() as f32, alpha.sin() as f32), rho as f32, 0.01);
            assert!(dir.as_dvec3().angle_between(mean.normalize()) < 1e-3, "alpha {alpha} rho {rho}: {dir}");
            let deviation = (2.0 * (1.0 - mean.length())).sqrt();
            assert!((cone as f64 - 0.01 - deviation).abs() < 1e-3, "alpha {alpha} rho {rho}: {cone}");
        }
    }
}
