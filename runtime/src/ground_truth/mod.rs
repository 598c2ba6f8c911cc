//! The ground truth (`--backend cpu --film spectral`): every path through the scene's films,
//! spectral and polarised, with none of the real-time path's shortcuts (`runtime/TRANSPORT.md`).
//!
//! Geometry is wavelength-free, so each path's geometry is traced once, in f64, and carries one
//! Mueller row vector per wavelength sample (`stokes`). At every film crossing a path splits into
//! its reflected and its transmitted part, both followed, inside a bubble and between bubbles,
//! until the part's weight falls below [`WEIGHT_CUT`]. A path that leaves every bubble behind
//! ends in the environment: its spectral weight, integrated with the CIE observer under the
//! spectrum's illuminant (white-balanced: a weight of 1 gives (1, 1, 1)), filters the
//! environment's RGB radiance in its exit direction (Eq. T8).

pub mod stokes;

use crate::camera::{sample_offset, View};
use crate::env::EnvMap;
use crate::film::FilmMethod;
use crate::frame::{Aov, Frame};
use crate::image_error::Grid;
use crate::layout::BubbleData;
use crate::noise::{thickness_nm, NoiseFilm};
use crate::polarisation::diagonal_sign;
use crate::prepare::Prepared;
use glam::DVec3;
use num_complex::Complex64;
use rayon::prelude::*;
use stokes::{Diattenuator, Rotation, Row, DETECTOR};
use thinfilm_bake::{FilmStack, Polarised, Spectrum};

/// A path part is followed through films until the largest of its intensity weights over the
/// wavelengths falls below this. Where bubbles overlap, a ray's paths branch into hundreds of
/// parts, and the cut drops a little of each: 1e-9 keeps their sum under the 1e-6 the ground
/// truth is held to (each `Traced` reports it; the furnace test measures it).
pub const WEIGHT_CUT: f64 = 1e-9;

/// Film crossings one path may make before it is stopped (its weight then counts as dropped).
/// Only a ray all but tangent to a film, where R -> 1, bounces this long.
pub const MAX_PATH_CROSSINGS: u32 = 1_000_000;

/// Where the radiance at a path's end comes from.
#[derive(Clone, Copy)]
pub enum Radiance<'a> {
    /// The scene's environment map at its finest level (level 0, bilinear), whatever the
    /// footprint: the truth does not depend on the real-time path's prefiltering heuristic.
    Map(&'a EnvMap),
    /// Any function of direction (the tests' analytic environments).
    Function(&'a (dyn Fn(DVec3) -> DVec3 + Sync)),
}

impl Radiance<'_> {
    fn at(&self, dir: DVec3) -> DVec3 {
        match self {
            Radiance::Map(env) => env.sample(dir.as_vec3(), 0.0).as_dvec3(),
            Radiance::Function(f) => f(dir),
        }
    }
}

/// Everything the ground truth reads, for one frame.
pub struct GroundTruth<'a> {
    pub bubbles: &'a [BubbleData],
    /// The film stack of each film layer (`BubbleData::film_layer`).
    pub stacks: &'a [FilmStack],
    /// The wavelength samples each path carries a weight for.
    pub spectrum: &'a Spectrum,
    pub time: f32,
    pub radiance: Radiance<'a>,
    /// How much of the polarisation is carried: all of it (`Stokes`, the ground truth), or less,
    /// as a diagnostic that measures what the rest accounts for.
    pub polarisation: Polarisation,
}

/// What the ground truth carries of the light's polarisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Polarisation {
    /// The whole Stokes row (Eq. T1-T5): the ground truth.
    Stokes,
    /// w_U and w_V dropped where the plane of incidence turns (Eq. T2 without the w_U it gains):
    /// s and p light apart and nothing more, as the real-time path carries them (runtime/MODEL.md,
    /// Eq. M2).
    SAndP,
    /// The films' cross terms (Eq. T4) taken as the real-time path takes them (runtime/MODEL.md,
    /// Eq. M2): a conj(b) = +-sqrt(R_s R_p) on reflection and sqrt(T_s T_p) on transmission, the
    /// film's retardance 0; everything else as `Stokes`.
    NoRetardance,
    /// s and p averaged at every crossing, as the first real-time model did.
    Averaged,
}

/// One traced ray.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Traced {
    pub radiance: DVec3,
    /// The RGB filter of all the weight that was cut (`WEIGHT_CUT`, `MAX_PATH_CROSSINGS`): what a
    /// uniform environment of radiance 1 would have added.
    pub remainder: DVec3,
    /// Film crossings over all of the ray's paths.
    pub crossings: u64,
}

/// A part of a path still to be followed: a ray, its Stokes frame and its weights.
struct Part {
    origin: DVec3,
    dir: DVec3,
    /// The frame's e: a unit vector perpendicular to `dir`.
    frame: DVec3,
    /// The bubble whose film the ray starts on.
    on: Option<usize>,
    crossings: u32,
    rows: Vec<Row>,
}

impl<'a> GroundTruth<'a> {
    /// The ground truth of a prepared frame, where it draws one: the beauty AOV of the spectral
    /// film methods (`--film spectral`, `spectral:N`) on the CPU.
    pub fn for_prepared(prepared: &'a Prepared, time: f32) -> Option<Self> {
        let spectral = matches!(prepared.film, FilmMethod::Spectral(_));
        let spectrum = prepared.spectrum.as_ref().filter(|_| spectral && prepared.aov == Aov::Beauty)?;
        Some(GroundTruth {
            bubbles: &prepared.bubbles,
            stacks: &prepared.stacks,
            spectrum,
            time,
            radiance: Radiance::Map(&prepared.env),
            polarisation: Polarisation::Stokes,
        })
    }

    /// The pixel's radiance: the mean over its samples, on the real-time path's rays.
    pub fn pixel(&self, view: &View, samples: u32, x: u32, y: u32) -> DVec3 {
        let origin = view.origin.as_dvec3();
        let sum: DVec3 = (0..samples)
            .map(|s| self.trace(origin, view.ray(x, y, sample_offset(s)).as_dvec3()).radiance)
            .sum();
        sum / samples as f64
    }

    /// The pixels of `grid` of the frame `view` draws, as a frame of their own (rows in parallel).
    pub fn grid_frame(&self, view: &View, samples: u32, grid: Grid) -> Frame {
        let pixels: Vec<(u32, u32)> = grid.pixels(view.width, view.height).collect();
        let pixels =
            pixels.par_iter().map(|&(x, y)| self.pixel(view, samples, x, y).as_vec3().to_array()).collect();
        Frame { width: view.width / grid.step, height: view.height / grid.step, pixels }
    }

    /// Everything that reaches `origin` against direction `dir`.
    pub fn trace(&self, origin: DVec3, dir: DVec3) -> Traced {
        let dir = dir.normalize();
        let mut traced = Traced::default();
        let first = Part {
            origin,
            dir,
            frame: dir.any_orthonormal_vector(),
            on: None,
            crossings: 0,
            rows: vec![DETECTOR; self.spectrum.samples.len()],
        };
        let mut pending = vec![first];
        while let Some(part) = pending.pop() {
            let Some((t, b)) = self.nearest_crossing(&part) else {
                traced.radiance += self.filter(&part.rows) * self.radiance.at(part.dir);
                continue;
            };
            // Only a part that would cross another film is cut: one that leaves for the
            // environment costs nothing more, and is always finished.
            if part.crossings >= MAX_PATH_CROSSINGS || part.rows.iter().all(|w| w[0] < WEIGHT_CUT) {
                traced.remainder += self.filter(&part.rows);
                continue;
            }
            traced.crossings += 1;
            pending.extend(self.cross(part, t, b));
        }
        traced
    }

    /// The path's spectral weight as an RGB filter (Eq. T8).
    fn filter(&self, rows: &[Row]) -> DVec3 {
        self.spectrum.samples.iter().zip(rows).map(|(s, w)| s.rgb_weight * w[0]).sum()
    }

    /// The nearest film the part meets, and where.
    fn nearest_crossing(&self, part: &Part) -> Option<(f64, usize)> {
        self.bubbles
            .iter()
            .enumerate()
            .filter_map(|(i, b)| shell_crossing(b, part.origin, part.dir, part.on == Some(i)).map(|t| (t, i)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Splits a part at its crossing of bubble `b`'s film at distance `t` into the reflected and
    /// the transmitted part (Eq. T2-T5).
    fn cross(&self, part: Part, t: f64, b: usize) -> [Part; 2] {
        let bubble = &self.bubbles[b];
        let centre = DVec3::from_array(bubble.center.map(f64::from));
        let point = part.origin + part.dir * t;
        let normal = (point - centre) / bubble.radius as f64;
        let d_dot_n = part.dir.dot(normal);
        let cos_theta = d_dot_n.abs().min(1.0);
        let d_nm = thickness_nm(normal.as_vec3(), &NoiseFilm::from(bubble), self.time) as f64;
        // The s direction is normal to the plane of incidence; at normal incidence every
        // direction is, and the film acts the same on all (R_s = R_p to O(sin^2 theta)).
        let s = part.dir.cross(normal);
        let s = if s.length() > 1e-9 { s.normalize() } else { part.frame };
        let rotation = Rotation::between(part.frame, s, -part.dir);
        let rows: Vec<Row> = part
            .rows
            .iter()
            .map(|w| match (rotation.apply(w), self.polarisation) {
                ([w_i, w_q, ..], Polarisation::SAndP) => [w_i, w_q, 0.0, 0.0],
                (w, _) => w,
            })
            .collect();
        let stack = &self.stacks[bubble.film_layer as usize];
        let film = stack.at(cos_theta);
        // The cross terms act only on w_U and w_V, which stay 0 while a path keeps to one plane
        // of incidence (every path inside one bubble).
        let turned = rows.iter().any(|w| w[2] != 0.0 || w[3] != 0.0);
        let cross = (turned && self.polarisation != Polarisation::NoRetardance)
            .then(|| stack.cross_terms_at(cos_theta));
        let sign = diagonal_sign(cos_theta as f32, stack.eta_film as f32) as f64;
        let (mut reflected, mut transmitted) =
            (Vec::with_capacity(rows.len()), Vec::with_capacity(rows.len()));
        for (sample, w) in self.spectrum.samples.iter().zip(&rows) {
            let r = film.reflectance(d_nm, sample.lambda_nm, sample.bin_nm);
            let r = match self.polarisation {
                Polarisation::Averaged => Polarised { s: r.unpolarised(), p: r.unpolarised() },
                Polarisation::Stokes | Polarisation::SAndP | Polarisation::NoRetardance => r,
            };
            let [r_cross, t_cross] = match &cross {
                Some(c) => c.at(d_nm, sample.lambda_nm, sample.bin_nm),
                None if turned => {
                    let x = |a: f64, b: f64| Complex64::new((a * b).max(0.0).sqrt(), 0.0);
                    [sign * x(r.s, r.p), x(1.0 - r.s, 1.0 - r.p)]
                }
                None => [Complex64::ZERO; 2],
            };
            reflected.push(Diattenuator::new(r.s, r.p, r_cross).apply(w));
            transmitted.push(Diattenuator::new(1.0 - r.s, 1.0 - r.p, t_cross).apply(w));
        }
        let next = |dir: DVec3, rows: Vec<Row>| Part {
            origin: point,
            dir,
            frame: s,
            on: Some(b),
            crossings: part.crossings + 1,
            rows,
        };
        [next(part.dir - normal * (2.0 * d_dot_n), reflected), next(part.dir, transmitted)]
    }
}

/// Where a ray (unit `dir`) from `origin` meets bubble `b`'s shell at t > 0, in f64; for a ray
/// that starts on the shell (`on_shell`) the root at 0 is known, and the other is -2 (o - c) . d.
/// Otherwise the roots come as in `trace::shell_crossing` (Haines et al., Ray Tracing Gems, ch. 7).
fn shell_crossing(b: &BubbleData, origin: DVec3, dir: DVec3, on_shell: bool) -> Option<f64> {
    let oc = origin - DVec3::from_array(b.center.map(f64::from));
    let half_b = oc.dot(dir);
    if on_shell {
        return Some(-2.0 * half_b).filter(|&t| t > 0.0);
    }
    let radius = b.radius as f64;
    let closest = oc - dir * half_b;
    let disc = radius * radius - closest.dot(closest);
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let far = -half_b - if half_b < 0.0 { -root } else { root };
    if far == 0.0 {
        return None;
    }
    let near = (oc.dot(oc) - radius * radius) / far;
    [near.min(far), near.max(far)].into_iter().find(|&t| t > 0.0)
}
