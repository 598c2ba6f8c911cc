//! The CPU path: the same rays, shell crossings and environment lookups as `shaders/trace.wgsl`,
//! function for function, in f32. A bubble is a thin spherical shell: at every film crossing it
//! reflects R times the radiance from the mirror direction and passes (1 - R) straight on.

use crate::bvh::Bvh;
use crate::camera::{sample_offset, View};
use crate::crossing::{shell_crossing, Crossing};
use crate::env::EnvMap;
use crate::film::FilmShading;
use crate::frame::Aov;
use crate::layout::BubbleData;
use crate::noise::{thickness_nm, NoiseFilm};
use glam::Vec3;

/// Film crossings followed along one ray, front to back; beyond this a ray goes on unshaded
/// (it would take 16 bubbles in a row).
pub const MAX_CROSSINGS: u32 = 32;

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
}

/// A film crossing, shaded.
struct Shaded {
    point: Vec3,
    reflected: Vec3,
    thickness_nm: f32,
    reflectance: Vec3,
    /// The reflected cone's half-width grows by this over a curved film (ray-cone widening).
    spread_gain: f32,
}

impl Tracer<'_> {
    /// Environment radiance for a cone of angular width `spread`; twin of `env_lookup`.
    fn env(&self, dir: Vec3, spread: f32) -> Vec3 {
        let level = (spread.max(1e-8) / self.env.texel_angle()).log2();
        self.env.sample(dir, level)
    }

    /// Twin of `shade_crossing`.
    fn shade(&self, origin: Vec3, dir: Vec3, hit: Crossing, footprint: f32) -> Shaded {
        let b = &self.bubbles[hit.bubble as usize];
        let point = origin + dir * hit.t;
        let normal = (point - Vec3::from_array(b.center)) / b.radius;
        let cos_theta = dir.dot(normal).abs().min(1.0);
        let film = NoiseFilm::from(b);
        let d_nm = if self.film.needs_thickness() { thickness_nm(normal, &film, self.time) } else { 0.0 };
        let reflectance = self.film.reflectance(b.film_layer, d_nm, cos_theta);
        let reflected = dir - normal * (2.0 * dir.dot(normal));
        Shaded { point, reflected, thickness_nm: d_nm, reflectance, spread_gain: 2.0 * footprint / b.radius }
    }

    /// Twin of `next_crossing`.
    fn next_crossing(&self, origin: Vec3, dir: Vec3, t_min: f32) -> Option<Crossing> {
        self.bvh.next_crossing(self.bubbles, origin, dir, t_min)
    }

    /// Twin of `reflected_crossing`.
    fn reflected_crossing(&self, origin: Vec3, dir: Vec3, t_min: f32, from_bubble: u32) -> Option<Crossing> {
        if self.reflection_tests {
            return self.next_crossing(origin, dir, t_min);
        }
        let t = shell_crossing(&self.bubbles[from_bubble as usize], origin, dir, t_min);
        (t > t_min).then_some(Crossing { t, bubble: from_bubble })
    }

    /// Radiance along a reflected ray: its crossings reflect the environment only (one bounce);
    /// twin of `trace_reflected`.
    fn trace_reflected(&self, origin: Vec3, dir: Vec3, spread: f32, t_start: f32, from_bubble: u32) -> Vec3 {
        let mut radiance = Vec3::ZERO;
        let mut throughput = Vec3::ONE;
        let mut t_min = t_start;
        for _ in 0..MAX_CROSSINGS {
            let Some(hit) = self.reflected_crossing(origin, dir, t_min, from_bubble) else { break };
            let s = self.shade(origin, dir, hit, spread * hit.t);
            radiance += throughput * s.reflectance * self.env(s.reflected, spread + s.spread_gain);
            throughput *= Vec3::ONE - s.reflectance;
            t_min = hit.t;
        }
        radiance + throughput * self.env(dir, spread)
    }

    /// Beauty radiance, and the first crossing's thickness and reflectance; twin of `trace_primary`.
    fn trace_primary(&self, dir: Vec3) -> (Vec3, f32, Vec3) {
        let origin = self.view.origin;
        let spread = self.view.pixel_angle();
        let mut radiance = Vec3::ZERO;
        let mut throughput = Vec3::ONE;
        let mut first: Option<(f32, Vec3)> = None;
        let mut t_min = 0.0;
        for _ in 0..MAX_CROSSINGS {
            let Some(hit) = self.next_crossing(origin, dir, t_min) else { break };
            let s = self.shade(origin, dir, hit, spread * hit.t);
            first.get_or_insert((s.thickness_nm, s.reflectance));
            let self_offset = 1e-4 * self.bubbles[hit.bubble as usize].radius;
            let incoming =
                self.trace_reflected(s.point, s.reflected, spread + s.spread_gain, self_offset, hit.bubble);
            radiance += throughput * s.reflectance * incoming;
            throughput *= Vec3::ONE - s.reflectance;
            t_min = hit.t;
        }
        radiance += throughput * self.env(dir, spread);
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
