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
    let oc = origin - Vec3::from_array(b.center);
    let half_b = oc.dot(dir);
    let closest = oc - dir * half_b;
    let disc = b.radius * b.radius - closest.dot(closest);
    if disc < 0.0 {
        return -1.0;
    }
    let root = disc.sqrt();
    let far = -half_b - if half_b < 0.0 { -root } else { root };
    if far == 0.0 {
        return -1.0;
    }
    let near = (oc.dot(oc) - b.radius * b.radius) / far;
    let (t0, t1) = (near.min(far), near.max(far));
    if t0 > t_min {
        t0
    } else if t1 > t_min {
        t1
    } else {
        -1.0
    }
}
