//! A bounding volume hierarchy over the bubbles, so that a ray tests the few bubbles near it
//! rather than all of them: with thousands of bubbles, a frame's cost follows the pixels they
//! cover, not bubbles times pixels. Twin of `next_crossings` in `shaders/trace.wgsl`.
//!
//! Nodes are stored depth first, each with the index of the node after its subtree (`skip`), so
//! the walk needs no stack: enter a box the ray meets, else skip it.

use crate::crossing::{shell_roots, Crossing};
use crate::layout::{BubbleData, BvhNode, NO_BUBBLE};
use bytemuck::Zeroable;
use glam::Vec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    pub nodes: Vec<BvhNode>,
}

/// The leaf node at index `at` of bubble `bubble`: its box, widened by a few ulps so that
/// rounding in the slab test never loses a crossing.
fn leaf(b: &BubbleData, bubble: u32, at: usize) -> BvhNode {
    let r = Vec3::splat(b.radius * (1.0 + 1e-5) + 1e-6);
    let (lo, hi) = (Vec3::from_array(b.center) - r, Vec3::from_array(b.center) + r);
    BvhNode { lo: lo.to_array(), skip: at as u32 + 1, hi: hi.to_array(), bubble }
}

impl Bvh {
    /// Splits at the median centre along the widest axis of the centres, down to one bubble a leaf.
    pub fn build(bubbles: &[BubbleData]) -> Bvh {
        let mut order: Vec<u32> = (0..bubbles.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * bubbles.len());
        if !bubbles.is_empty() {
            split(bubbles, &mut order, &mut nodes);
        }
        Bvh { nodes }
    }

    /// Every bubble a leaf of one flat list: each ray tests every bubble's box (the walk without
    /// a hierarchy, to measure what the hierarchy gains).
    pub fn flat(bubbles: &[BubbleData]) -> Bvh {
        let nodes = bubbles.iter().enumerate().map(|(i, b)| leaf(b, i as u32, i)).collect();
        Bvh { nodes }
    }

    /// The nearest film crossing beyond `t_min`.
    pub fn next_crossing(
        &self,
        bubbles: &[BubbleData],
        origin: Vec3,
        dir: Vec3,
        t_min: f32,
    ) -> Option<Crossing> {
        self.next_crossings(bubbles, origin, dir, t_min).first
    }

    /// The nearest film crossing beyond `t_min`, and whether the ray meets a film beyond that:
    /// the walk takes the boxes the ray meets before the second-nearest crossing found so far.
    /// Twin of `next_crossings`.
    pub fn next_crossings(&self, bubbles: &[BubbleData], origin: Vec3, dir: Vec3, t_min: f32) -> Crossings {
        let (mut first, mut second) = (None::<Crossing>, 3.4e38f32);
        let inv_dir = Vec3::ONE / Vec3::select(dir.abs().cmplt(Vec3::splat(1e-20)), Vec3::splat(1e-20), dir);
        let mut i = 0;
        while i < self.nodes.len() {
            let node = &self.nodes[i];
            let t_lo = (Vec3::from_array(node.lo) - origin) * inv_dir;
            let t_hi = (Vec3::from_array(node.hi) - origin) * inv_dir;
            let t_near = t_lo.min(t_hi).max_element();
            let t_far = t_lo.max(t_hi).min_element();
            let enters = t_near <= t_far && t_far > t_min && t_near < second;
            if enters && node.bubble != NO_BUBBLE {
                if let Some((t0, t1)) = shell_roots(&bubbles[node.bubble as usize], origin, dir) {
                    for t in [t0, t1] {
                        let first_t = first.map_or(3.4e38, |c| c.t);
                        if t > t_min && t < first_t {
                            second = first_t;
                            first = Some(Crossing { t, bubble: node.bubble });
                        } else if t > t_min && t < second {
                            second = t;
                        }
                    }
                }
            }
            i = if enters { i + 1 } else { node.skip as usize };
        }
        Crossings { first, beyond: second < 3.4e38 }
    }
}

/// The nearest crossing of a ray, and whether it meets a film beyond it (`Bvh::next_crossings`).
#[derive(Clone, Copy, Debug)]
pub struct Crossings {
    pub first: Option<Crossing>,
    pub beyond: bool,
}

/// Appends the subtree over `order` in depth-first order; returns its box.
fn split(bubbles: &[BubbleData], order: &mut [u32], nodes: &mut Vec<BvhNode>) -> (Vec3, Vec3) {
    let at = nodes.len();
    if let [only] = order {
        let node = leaf(&bubbles[*only as usize], *only, at);
        nodes.push(node);
        return (Vec3::from_array(node.lo), Vec3::from_array(node.hi));
    }
    nodes.push(BvhNode::zeroed());
    let centre = |i: &u32| Vec3::from_array(bubbles[*i as usize].center);
    let (c_lo, c_hi) = order
        .iter()
        .map(centre)
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), c| (lo.min(c), hi.max(c)));
    let extent = c_hi - c_lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let half = order.len() / 2;
    order.select_nth_unstable_by(half, |a, b| centre(a)[axis].total_cmp(&centre(b)[axis]));
    let (left, right) = order.split_at_mut(half);
    let (l_lo, l_hi) = split(bubbles, left, nodes);
    let (r_lo, r_hi) = split(bubbles, right, nodes);
    let (lo, hi) = (l_lo.min(r_lo), l_hi.max(r_hi));
    nodes[at] = BvhNode { lo: lo.to_array(), skip: nodes.len() as u32, hi: hi.to_array(), bubble: NO_BUBBLE };
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crossing::shell_crossing;

    fn bubble(center: [f32; 3], radius: f32) -> BubbleData {
        BubbleData { center, radius, ..Zeroable::zeroed() }
    }

    /// Bubbles on a jittered grid, and rays from all around through them.
    fn cloud(n: usize) -> Vec<BubbleData> {
        (0..n)
            .map(|i| {
                let f = |k: f32| ((i as f32 * k).fract() - 0.5) * 20.0;
                bubble([f(0.618_034), f(0.414_214), f(0.732_051)], 0.1 + 0.5 * (i as f32 * 0.236_068).fract())
            })
            .collect()
    }

    fn linear(bubbles: &[BubbleData], origin: Vec3, dir: Vec3, t_min: f32) -> Option<Crossing> {
        (0..bubbles.len() as u32)
            .filter_map(|i| {
                let t = shell_crossing(&bubbles[i as usize], origin, dir, t_min);
                (t > t_min).then_some(Crossing { t, bubble: i })
            })
            .min_by(|a, b| a.t.total_cmp(&b.t))
    }

    #[test]
    fn the_walk_finds_the_same_nearest_crossing_and_films_beyond_as_testing_every_bubble() {
        let bubbles = cloud(300);
        let trees = [Bvh::build(&bubbles), Bvh::flat(&bubbles)];
        assert_eq!(trees[0].nodes.len(), 2 * bubbles.len() - 1);
        let (mut hits, mut beyond_some) = (0, 0);
        for k in 0..4000 {
            let g = |s: f32| ((k as f32 * s).fract() - 0.5) * 2.0;
            let origin = Vec3::new(g(0.754_877), g(0.569_840), g(0.311_2)) * 15.0;
            // Most rays aim near a bubble; some run along an axis, where the slab test divides by zero.
            let jitter = Vec3::new(g(0.13), g(0.71), g(0.37)) * 0.3;
            let aim = Vec3::from_array(bubbles[k % bubbles.len()].center) + jitter;
            let dir = if k % 10 == 0 { Vec3::Y } else { (aim - origin).normalize() };
            let t_min = if k % 3 == 0 { 0.5 } else { 0.0 };
            let want = linear(&bubbles, origin, dir, t_min);
            hits += want.is_some() as u32;
            // A film beyond the nearest: the ray meets shells at two or more t past t_min.
            let beyond = bubbles
                .iter()
                .filter_map(|b| shell_roots(b, origin, dir))
                .flat_map(|(t0, t1)| [t0, t1])
                .filter(|&t| t > t_min)
                .count()
                >= 2;
            beyond_some += beyond as u32;
            for tree in &trees {
                let got = tree.next_crossings(&bubbles, origin, dir, t_min);
                assert_eq!(got.first.map(|c| (c.bubble, c.t)), want.map(|c| (c.bubble, c.t)), "ray {k}");
                assert_eq!(got.beyond, beyond, "ray {k}");
            }
        }
        assert!(hits > 2000, "the rays must meet bubbles often enough to test something: {hits}");
        assert!(
            beyond_some > 1000 && beyond_some < hits,
            "rays with and without films beyond the first: {beyond_some} of {hits}"
        );
    }

    #[test]
    fn skips_point_past_each_subtree() {
        let tree = Bvh::build(&cloud(37));
        for (i, node) in tree.nodes.iter().enumerate() {
            assert!(node.skip as usize > i && node.skip as usize <= tree.nodes.len());
            if node.bubble == NO_BUBBLE {
                // An inner node's subtree holds an odd number of nodes (a full binary tree).
                assert_eq!((node.skip as usize - i) % 2, 1);
            } else {
                assert_eq!(node.skip as usize, i + 1);
            }
        }
    }
}
