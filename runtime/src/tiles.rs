//! Which 8x8 pixel tiles any bubble may cover. A frame dispatches the full tracer only over those
//! and a cheap environment-only pass over the rest, so the film code runs for the pixels the
//! bubbles cover (on a software adapter a branch does not skip work: every lane of a group runs
//! both sides). Bubbles and camera are fixed for a run, so the lists are built once.

use crate::camera::View;
use crate::layout::BubbleData;
use glam::Vec3;

/// Pixels per tile side (the shader's `TILE` and workgroup size).
pub const TILE: u32 = 8;

/// Tiles by index `ty * tiles_x + tx`, split into those a bubble may cover and the rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Tiles {
    pub tiles_x: u32,
    pub covered: Vec<u32>,
    pub uncovered: Vec<u32>,
}

impl Tiles {
    /// With `cull` false every tile counts as covered (one full-screen tracer pass, to measure
    /// what the split gains).
    pub fn new(view: &View, bubbles: &[BubbleData], cull: bool) -> Tiles {
        let tiles_x = view.width.div_ceil(TILE);
        let tiles_y = view.height.div_ceil(TILE);
        let mut covered = vec![!cull; (tiles_x * tiles_y) as usize];
        let culled = if cull { bubbles } else { &[] };
        for b in culled {
            let Some([x0, y0, x1, y1]) = pixel_bounds(view, b) else { continue };
            for ty in y0 / TILE..=y1 / TILE {
                for tx in x0 / TILE..=x1 / TILE {
                    covered[(ty * tiles_x + tx) as usize] = true;
                }
            }
        }
        let (covered, uncovered): (Vec<u32>, Vec<u32>) =
            (0..tiles_x * tiles_y).partition(|&i| covered[i as usize]);
        Tiles { tiles_x, covered, uncovered }
    }
}

/// Inclusive pixel rectangle [x0, y0, x1, y1] holding every pixel whose rays may meet bubble `b`
/// (none if it is wholly behind the camera). The sphere's box corners, projected, bound the
/// sphere's image when all lie in front of the eye; otherwise the whole image is taken.
fn pixel_bounds(view: &View, b: &BubbleData) -> Option<[u32; 4]> {
    let whole = [0, 0, view.width - 1, view.height - 1];
    let centre = Vec3::from_array(b.center);
    let mut lo = [f32::INFINITY; 2];
    let mut hi = [f32::NEG_INFINITY; 2];
    let mut behind = 0;
    for corner in 0..8 {
        let sign = |bit: u32| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
        let p = centre + Vec3::new(sign(0), sign(1), sign(2)) * b.radius - view.origin;
        let z = p.dot(view.forward);
        if z <= 1e-6 * b.radius {
            behind += 1;
            continue;
        }
        // Inverse of `View::ray`: pixel coordinates of the direction p.
        let sx = p.dot(view.right) / z / (view.aspect() * view.tan_half_fov_y);
        let sy = p.dot(view.up) / z / view.tan_half_fov_y;
        let px = [(sx + 1.0) * 0.5 * view.width as f32, (1.0 - sy) * 0.5 * view.height as f32];
        for k in 0..2 {
            lo[k] = lo[k].min(px[k]);
            hi[k] = hi[k].max(px[k]);
        }
    }
    match behind {
        8 => return None,
        0 => {}
        _ => return Some(whole),
    }
    // A pixel's rays leave through [x, x + 1): one pixel of margin each side covers that and rounding.
    let clamp = |v: f32, n: u32| (v.max(0.0) as u32).min(n - 1);
    let (x0, x1) = (lo[0].floor() - 1.0, hi[0].ceil() + 1.0);
    let (y0, y1) = (lo[1].floor() - 1.0, hi[1].ceil() + 1.0);
    if x1 < 0.0 || y1 < 0.0 || x0 >= view.width as f32 || y0 >= view.height as f32 {
        return None;
    }
    Some([clamp(x0, view.width), clamp(y0, view.height), clamp(x1, view.width), clamp(y1, view.height)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::sample_offset;
    use crate::crossing::shell_crossing;
    use crate::scene::Scene;
    use bytemuck::Zeroable;

    #[test]
    fn every_pixel_whose_rays_meet_a_bubble_is_in_a_covered_tile() {
        let scene = Scene::builtin();
        let view = View::new(&scene.camera, 160, 90);
        // Bubbles of the built-in scene, one straddling the eye plane and one behind the camera.
        let mut bubbles: Vec<BubbleData> = scene
            .bubbles
            .iter()
            .map(|b| BubbleData { center: b.center.to_array(), radius: b.radius, ..Zeroable::zeroed() })
            .collect();
        bubbles.push(BubbleData { center: [3.0, 0.0, 6.0], radius: 0.5, ..Zeroable::zeroed() });
        bubbles.push(BubbleData { center: [0.0, 0.0, 9.0], radius: 0.5, ..Zeroable::zeroed() });
        for subset in [&bubbles[..3], &bubbles[3..4], &bubbles[4..]] {
            let tiles = Tiles::new(&view, subset, true);
            let mut hit_tiles = std::collections::BTreeSet::new();
            for y in 0..view.height {
                for x in 0..view.width {
                    let hits = (0..4).any(|s| {
                        let dir = view.ray(x, y, sample_offset(s));
                        subset.iter().any(|b| shell_crossing(b, view.origin, dir, 0.0) > 0.0)
                    });
                    if hits {
                        hit_tiles.insert((y / TILE) * tiles.tiles_x + x / TILE);
                    }
                }
            }
            for t in &hit_tiles {
                assert!(tiles.covered.contains(t), "tile {t} is hit but not covered");
            }
            assert_eq!(tiles.covered.len() + tiles.uncovered.len(), (20 * 12) as usize);
            if subset.len() == 3 {
                // Bounds tight enough to matter: about a ring of tiles beyond the hit ones.
                let (covered, hit) = (tiles.covered.len(), hit_tiles.len());
                assert!(covered <= hit + hit / 2 + 20, "{covered} covered for {hit} hit");
            }
        }
        assert!(
            Tiles::new(&view, &bubbles[4..], true).covered.is_empty(),
            "a bubble behind the eye covers nothing"
        );
        assert_eq!(Tiles::new(&view, &bubbles, false).uncovered, Vec::<u32>::new());
    }
}
