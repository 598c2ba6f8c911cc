//! The procedural sky.

use super::sample::uv_to_dir;
use super::EnvLevel;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;

/// The procedural sky's sun: 35 degrees up, 30 degrees to the right (+X) of the default view (-Z),
/// so it lights the bubble from above and to the side and is visible in its reflection.
pub const SKY_SUN_DIRECTION: Vec3 = Vec3::new(0.409_576_02, 0.573_576_4, -0.709_406_5);

const SKY_WIDTH: usize = 1024;
const SKY_HEIGHT: usize = 512;

/// The procedural sky, so that renders without a file still have a horizon, a gradient and a sun to
/// reflect.
pub(super) fn sky_level() -> EnvLevel {
    let mut texels = vec![[0.0_f32; 4]; SKY_WIDTH * SKY_HEIGHT];
    texels.par_chunks_mut(SKY_WIDTH).enumerate().for_each(|(row, texels)| {
        for (column, texel) in texels.iter_mut().enumerate() {
            let uv =
                Vec2::new((column as f32 + 0.5) / SKY_WIDTH as f32, (row as f32 + 0.5) / SKY_HEIGHT as f32);
            let radiance = sky_radiance(uv_to_dir(uv));
            *texel = [radiance.x, radiance.y, radiance.z, 1.0];
        }
    });
    EnvLevel { width: SKY_WIDTH, height: SKY_HEIGHT, texels }
}

/// A cheap analytic daytime sky: not physically exact, but with the dynamic range of one (sky of
/// order 1, sun 2e4), which is what makes reflections on a bubble read as real.
pub(super) fn sky_radiance(dir: Vec3) -> Vec3 {
    const SUN_PEAK: f32 = 2.0e4;
    const SUN_RADIUS: f32 = 0.5 * PI / 180.0;
    const SUN_EDGE: f32 = 0.1 * PI / 180.0;
    let sun_tint = Vec3::new(1.0, 0.93, 0.83);

    let elevation = dir.y.max(0.0);
    let zenith = Vec3::new(0.10, 0.24, 0.70);
    let horizon = Vec3::new(0.70, 0.80, 0.95);
    let gradient = zenith.lerp(horizon, (1.0 - elevation).powi(3));
    let warm_band = Vec3::new(1.0, 0.72, 0.45) * 0.6 * (-elevation / 0.04).exp();
    let sun_angle = dir.dot(SKY_SUN_DIRECTION).clamp(-1.0, 1.0).acos();
    let glow = sun_tint * (4.0 * (-sun_angle / 0.05).exp() + 0.6 * (-sun_angle / 0.35).exp());
    let sky = gradient + warm_band + glow;

    let depth = (-dir.y).max(0.0);
    let ground = Vec3::new(0.27, 0.28, 0.19).lerp(Vec3::new(0.13, 0.14, 0.09), depth.sqrt());

    // A horizon about a degree wide, so the first mip levels do not alias a hard edge.
    let above = smoothstep(-0.01, 0.01, dir.y);
    let disc = smoothstep(SUN_RADIUS + SUN_EDGE, SUN_RADIUS - SUN_EDGE, sun_angle);
    let sun = sun_tint * SUN_PEAK * disc;
    ground.lerp(sky.max(sun), above)
}

fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}
