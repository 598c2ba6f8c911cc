//! Environment lookups on the CPU exactly as the GPU's sampler makes them (`shaders/env.wgsl`).

use super::{EnvLevel, EnvMap};
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// The lat-long mapping shared by every lookup; twin of `env_dir_to_uv` in `shaders/env.wgsl`.
pub fn dir_to_uv(dir: Vec3) -> Vec2 {
    let u = 0.5 + dir.x.atan2(-dir.z) / (2.0 * PI);
    let v = dir.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u, v)
}

/// Inverse of [`dir_to_uv`], for generating and resampling maps texel by texel.
pub fn uv_to_dir(uv: Vec2) -> Vec3 {
    let phi = (uv.x - 0.5) * TAU;
    let (sin_theta, cos_theta) = (uv.y * PI).sin_cos();
    Vec3::new(phi.sin() * sin_theta, cos_theta, -phi.cos() * sin_theta)
}

impl EnvMap {
    /// The CPU twin of `env_sample` (trilinear `textureSampleLevel`, U repeats, V clamps), so the
    /// reference path sees the GPU's radiance.
    pub fn sample(&self, dir: Vec3, level: f32) -> Vec3 {
        let uv = dir_to_uv(self.rotate(dir));
        // Exact for every level the clamp lets through: the first level is a small integer, and
        // so is a multiple of the level's last place.
        let first = self.first_level as f32;
        let level = level.clamp(first, self.max_level() as f32) - first;
        let lower = level.floor();
        let fraction = level - lower;
        let fine = bilinear(&self.levels[lower as usize], uv);
        let filtered = if fraction > 0.0 {
            let coarse = bilinear(&self.levels[lower as usize + 1], uv);
            lerp(fine, coarse, fraction)
        } else {
            fine
        };
        filtered * self.scale
    }

    /// The angle one texel of the full pyramid's level 0 spans, so a footprint angle converts to
    /// a level as `log2(footprint / texel_angle)`.
    pub fn texel_angle(&self) -> f32 {
        self.texel_angle
    }

    /// Every lookup goes through this, so the rotation is defined in one place; twin of
    /// `env_rotate`.
    pub fn rotate(&self, dir: Vec3) -> Vec3 {
        let Vec2 { x: cos, y: sin } = self.rotation_cos_sin;
        Vec3::new(cos * dir.x + sin * dir.z, dir.y, -sin * dir.x + cos * dir.z)
    }
}

/// Bilinear filtering at texel centres as a WebGPU sampler does it, minus its fixed-point weights.
pub(super) fn bilinear(level: &EnvLevel, uv: Vec2) -> Vec3 {
    let x = uv.x * level.width as f32 - 0.5;
    let y = uv.y * level.height as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let column = |offset: isize| (x0 as isize + offset).rem_euclid(level.width as isize) as usize;
    let row = |offset: isize| (y0 as isize + offset).clamp(0, level.height as isize - 1) as usize;
    let texel = |column: usize, row: usize| Vec3::from_slice(&level.texels[row * level.width + column]);
    let top = lerp(texel(column(0), row(0)), texel(column(1), row(0)), fx);
    let bottom = lerp(texel(column(0), row(1)), texel(column(1), row(1)), fx);
    lerp(top, bottom, fy)
}

/// In this form equal endpoints give exactly themselves, so uniform maps sample exactly.
pub(super) fn lerp(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    a + (b - a) * t
}
