//! The pinhole camera and the sub-pixel sample pattern, shared by the CPU path and (as uniforms)
//! the shader's `primary_ray`.

use crate::scene::Camera;
use glam::{Vec2, Vec3};

/// An orthonormal view basis and the image geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    pub origin: Vec3,
    pub forward: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    pub tan_half_fov_y: f32,
    pub width: u32,
    pub height: u32,
}

impl View {
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let forward = (camera.look_at - camera.position).normalize();
        let right = forward.cross(camera.up).normalize();
        let up = right.cross(forward);
        let tan_half_fov_y = (camera.fov_y_deg.to_radians() * 0.5).tan();
        View { origin: camera.position, forward, right, up, tan_half_fov_y, width, height }
    }

    pub fn aspect(&self) -> f32 {
        self.width as f32 / self.height as f32
    }

    /// The angle a pixel subtends at the centre of the image: the cone a primary ray stands for.
    pub fn pixel_angle(&self) -> f32 {
        2.0 * self.tan_half_fov_y / self.height as f32
    }

    /// Direction through point `offset` (in [0, 1)^2) of pixel (x, y); twin of `primary_ray`.
    pub fn ray(&self, x: u32, y: u32, offset: Vec2) -> Vec3 {
        let sx =
            ((x as f32 + offset.x) / self.width as f32 * 2.0 - 1.0) * self.aspect() * self.tan_half_fov_y;
        let sy = (1.0 - (y as f32 + offset.y) / self.height as f32 * 2.0) * self.tan_half_fov_y;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }
}

/// Offset of sample `s` within a pixel: the R2 low-discrepancy sequence (Roberts 2018), which
/// starts at the pixel centre; twin of `sample_offset`.
pub fn sample_offset(s: u32) -> Vec2 {
    const A1: f32 = 0.754_877_7;
    const A2: f32 = 0.569_840_3;
    let s = s as f32;
    Vec2::new((0.5 + s * A1).fract(), (0.5 + s * A2).fract())
}
