//! Debevec's angular light probes, resampled once into the renderer's lat-long layout.

use super::sample::{lerp, uv_to_dir};
use super::{EnvError, EnvLevel};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::f32::consts::PI;
use std::path::Path;

/// Where a direction lies in Debevec's angular map, as in Radiance's `angmap.cal`: image
/// coordinates p in [-1, 1]^2 (+x right, +y up) with |p| = theta / pi, theta the angle from +Z, and
/// p pointing along the direction's (x, y). So the centre is +Z (back toward the camera that
/// photographed the mirror ball) and the edge circle is -Z (the way that camera looked): the
/// default -Z view sees what the photographer saw behind the ball, the right way round. `atan2`
/// keeps it defined at both poles.
pub(super) fn dir_to_angular_probe(dir: Vec3) -> Vec2 {
    let theta = dir.x.hypot(dir.y).atan2(dir.z);
    let phi = dir.y.atan2(dir.x);
    theta / PI * Vec2::new(phi.cos(), phi.sin())
}

/// Resamples an angular probe into a 2N x N equirect map, so the renderer needs only one layout.
pub(super) fn angular_to_equirect(path: &Path, probe: &EnvLevel) -> Result<EnvLevel, EnvError> {
    if probe.width != probe.height {
        return Err(EnvError::NotSquare { path: path.to_owned(), width: probe.width, height: probe.height });
    }
    let size = probe.width;
    let (width, height) = (2 * size, size);
    let mut texels = vec![[0.0_f32; 4]; width * height];
    texels.par_chunks_mut(width).enumerate().for_each(|(row, texels)| {
        for (column, texel) in texels.iter_mut().enumerate() {
            let uv = Vec2::new((column as f32 + 0.5) / width as f32, (row as f32 + 0.5) / height as f32);
            let p = dir_to_angular_probe(uv_to_dir(uv));
            let radiance = bilinear_clamped(probe, Vec2::new(p.x + 1.0, 1.0 - p.y) * 0.5);
            *texel = [radiance.x, radiance.y, radiance.z, 1.0];
        }
    });
    Ok(EnvLevel { width, height, texels })
}

/// Bilinear filtering with both axes clamped: a probe, unlike a lat-long map, does not wrap.
fn bilinear_clamped(image: &EnvLevel, uv: Vec2) -> Vec3 {
    let x = (uv.x * image.width as f32 - 0.5).clamp(0.0, (image.width - 1) as f32);
    let y = (uv.y * image.height as f32 - 0.5).clamp(0.0, (image.height - 1) as f32);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(image.width - 1), (y0 + 1).min(image.height - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let texel = |x: usize, y: usize| Vec3::from_slice(&image.texels[y * image.width + x]);
    let top = lerp(texel(x0, y0), texel(x1, y0), fx);
    let bottom = lerp(texel(x0, y1), texel(x1, y1), fx);
    lerp(top, bottom, fy)
}
