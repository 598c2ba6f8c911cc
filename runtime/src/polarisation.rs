//! The camera's weight for s and for p light along a ray of the real-time path (runtime/MODEL.md
//! §10, Eq. M1-M3): the ground truth's Mueller row (TRANSPORT.md, Eq. T1) cut to its intensity
//! and linear-polarisation parts in the frame of the last film crossed. Twin of `Weight` in
//! `shaders/trace.wgsl`.

use glam::Vec3;
use thinfilm_bake::Polarised;

/// How much the camera sees of light arriving along a ray, for s and for p (RGB each, Eq. M1),
/// in the frame whose s axis is `s_axis` (zero: no frame yet, the weight is unpolarised).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weight {
    pub s: Vec3,
    pub p: Vec3,
    pub s_axis: Vec3,
}

impl Weight {
    /// The camera's detector: intensity alone, in any frame.
    pub const DETECTOR: Weight = Weight { s: Vec3::ONE, p: Vec3::ONE, s_axis: Vec3::ZERO };

    /// The weight in the frame of a crossing whose s axis is `s_axis` (a unit vector normal to
    /// its plane of incidence, or zero at normal incidence, where s and p are one): the
    /// intensity part kept, the polarised part turned by cos 2 phi, and the part that the turn
    /// moves into the other diagonal dropped (Eq. M2). Within one bubble every crossing of a
    /// chord shares a plane, cos 2 phi = +-1, and nothing is dropped.
    pub fn turned(self, s_axis: Vec3) -> Weight {
        if s_axis == Vec3::ZERO {
            return self;
        }
        let cos_phi = self.s_axis.dot(s_axis);
        let cos_2phi = 2.0 * cos_phi * cos_phi - 1.0;
        let (i, q) = (0.5 * (self.s + self.p), 0.5 * (self.s - self.p) * cos_2phi);
        Weight { s: i + q, p: i - q, s_axis }
    }

    /// The weight before a film that passes the fraction `f` of each polarisation.
    pub fn times(self, f: Polarised<Vec3>) -> Weight {
        Weight { s: self.s * f.s, p: self.p * f.p, s_axis: self.s_axis }
    }

    /// The largest magnitude over the channels and polarisations: what the cut (`REFLECTED_CUT`)
    /// reads. Twin of `weight_largest`.
    pub fn largest(self) -> f32 {
        self.s.abs().max(self.p.abs()).max_element()
    }

    /// What the camera sees of unpolarised radiance `l` arriving along the ray (Eq. M3).
    pub fn of(self, l: Vec3) -> Vec3 {
        0.5 * (self.s + self.p) * l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_swaps_s_and_p_and_a_half_turn_keeps_them() {
        let w = Weight { s: Vec3::splat(0.9), p: Vec3::splat(0.1), s_axis: Vec3::X };
        let quarter = w.turned(Vec3::Y);
        assert!((quarter.s - w.p).abs().max_element() < 1e-7 && (quarter.p - w.s).abs().max_element() < 1e-7);
        assert_eq!(w.turned(-Vec3::X).s, w.s);
        // An eighth of a turn leaves no linear polarisation in the new frame.
        let eighth = w.turned(Vec3::new(1.0, 1.0, 0.0).normalize());
        assert!((eighth.s - eighth.p).abs().max_element() < 1e-6);
        assert_eq!(eighth.of(Vec3::ONE), w.of(Vec3::ONE));
    }
}
