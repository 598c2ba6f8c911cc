//! Where a ray meets a bubble's shell: the one intersection test that the hierarchy walk
//! (`bvh.rs`) and the tracer (`trace.rs`) share, twin of `shell_crossing` in `shaders/trace.wgsl`.

use crate::layout::BubbleData;
use glam::Vec3;

/// A ray meeting a bubble's film.
#[derive(Clone, Copy, Debug)]
pub struct Crossing {
    pub t: f32,
    pub bubble: u32,
}

/// Where a ray (unit `dir`) meets bubble `b`'s shell beyond `t_min` (negative: never); twin of
/// `shell_crossing`. The discriminant comes from the ray's closest approach to the centre, and
/// the nearer root from the farther one, as in Haines et al., "Precision Improvements for
/// Ray/Sphere Intersection" (Ray Tracing Gems, 2019, ch. 7): the textbook b^2 - c loses the
/// discriminant of a small, distant bubble to cancellation, so its silhouette would depend on
/// rounding.
pub fn shell_crossing(b: &BubbleData, origin: Vec3, dir: Vec3, t_min: f32) -> f32 {
    match shell_roots(b, origin, dir) {
        Some((t0, _)) if t0 > t_min => t0,
        Some((_, t1)) if t1 > t_min => t1,
        _ => -1.0,
    }
}

/// Both t at which the line of the ray meets the shell, nearer first (None: it misses); the
/// roots `shell_crossing` chooses from. Twin of `shell_roots`.
pub fn shell_roots(b: &BubbleData, origin: Vec3, dir: Vec3) -> Option<(f32, f32)> {
    let oc = origin - Vec3::from_array(b.center);
    let half_b = oc.dot(dir);
    let closest = oc - dir * half_b;
    let disc = b.radius * b.radius - closest.dot(closest);
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let far = -half_b - if half_b < 0.0 { -root } else { root };
    if far == 0.0 {
        return None;
    }
    let near = (oc.dot(oc) - b.radius * b.radius) / far;
    Some((near.min(far), near.max(far)))
}
