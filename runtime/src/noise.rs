//! Film thickness over a bubble: the f32 twin of `shaders/noise.wgsl` (same operations, same
//! order), so the CPU path shades the same film as the GPU. See that file for the model.

use crate::layout::BubbleData;
use glam::{UVec3, Vec3};

/// Twin of `NOISE_FOLD`, whose comment cites the folding.
const FOLD: UVec3 = UVec3::new(73856093, 19349663, 83492791);

/// Three random integers in [0, 1023] for a lattice cell; twin of `noise_cell`, whose comment
/// cites the hash.
fn cell(folded: u32) -> Vec3 {
    let state = folded.wrapping_mul(747796405).wrapping_add(2891336453);
    let h = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (UVec3::new(h, h >> 11, h >> 22) & UVec3::splat(1023)).as_vec3()
}

/// Twin of `NOISE_UNIT`: a cell's integers n map to `UNIT * n - 1` in [-1, 1].
const UNIT: f32 = 2.0 / 1023.0;

fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// The lattice cell of `p`, its folded index, the position in it and the faded weights.
fn lattice(p: Vec3) -> (u32, Vec3, Vec3) {
    let cell = p.floor();
    let f = p - cell;
    let c = cell.as_ivec3().as_uvec3();
    let folded =
        c.x.wrapping_mul(FOLD.x)
            .wrapping_add(c.y.wrapping_mul(FOLD.y))
            .wrapping_add(c.z.wrapping_mul(FOLD.z));
    (folded, f, Vec3::new(fade(f.x), fade(f.y), fade(f.z)))
}

/// The corners' values `at(x, y, z)` blended with the faded weights `u`, along x, then y, then z
/// (the order of both shader functions, which WGSL cannot share).
fn trilinear<T>(u: Vec3, at: impl Fn(u32, u32, u32) -> T) -> T
where
    T: std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Mul<f32, Output = T> + Copy,
{
    let lerp = |a: T, b: T, t: f32| a + (b - a) * t;
    let x00 = lerp(at(0, 0, 0), at(1, 0, 0), u.x);
    let x10 = lerp(at(0, 1, 0), at(1, 1, 0), u.x);
    let x01 = lerp(at(0, 0, 1), at(1, 0, 1), u.x);
    let x11 = lerp(at(0, 1, 1), at(1, 1, 1), u.x);
    lerp(lerp(x00, x10, u.y), lerp(x01, x11, u.y), u.z)
}

/// The folded index of the corner `o` of the cell `folded`.
fn corner(folded: u32, o: UVec3) -> u32 {
    folded.wrapping_add((o * FOLD).element_sum())
}

/// Perlin gradient noise with a quintic fade, roughly in [-1, 1]; twin of `noise_gradient_3d`.
pub fn gradient_3d(p: Vec3) -> f32 {
    let (c, f, u) = lattice(p);
    let n = |x: u32, y: u32, z: u32| {
        let o = UVec3::new(x, y, z);
        cell(corner(c, o)).dot(f - o.as_vec3())
    };
    UNIT * trilinear(u, n) - (f - u).element_sum()
}

/// Value noise of three channels in [-1, 1]; twin of `noise_value_3d`.
pub fn value_3d(p: Vec3) -> Vec3 {
    let (c, _, u) = lattice(p);
    UNIT * trilinear(u, |x, y, z| cell(corner(c, UVec3::new(x, y, z)))) - Vec3::ONE
}

/// Fractal sum, lacunarity 2 and gain 1/2, normalised by the sum of the amplitudes.
pub fn fbm(p: Vec3, octaves: u32) -> f32 {
    let (mut sum, mut amplitude, mut total, mut q) = (0.0, 1.0, 0.0, p);
    for _ in 0..octaves {
        sum += amplitude * gradient_3d(q);
        total += amplitude;
        amplitude *= 0.5;
        q = q * 2.0 + Vec3::new(17.0, 31.0, 47.0);
    }
    sum / total
}

/// The film parameters the thickness field needs (WGSL `NoiseFilm`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseFilm {
    pub thickness_min_nm: f32,
    pub thickness_max_nm: f32,
    pub scale: f32,
    pub octaves: u32,
    pub speed: f32,
    pub drainage: f32,
    /// Decorrelates bubbles: an offset into the noise domain.
    pub seed: f32,
}

impl From<&BubbleData> for NoiseFilm {
    fn from(b: &BubbleData) -> Self {
        NoiseFilm {
            thickness_min_nm: b.thickness_min_nm,
            thickness_max_nm: b.thickness_max_nm,
            scale: b.noise_scale,
            octaves: b.noise_octaves,
            speed: b.noise_speed,
            drainage: b.drainage,
            seed: b.seed,
        }
    }
}

/// How far the warp displaces the fBm, in lattice cells; twin of `NOISE_WARP`, which says why.
pub const WARP: f32 = 0.7;

/// Seconds over which drainage thins a film by a factor e at full strength.
pub const DRAIN_SECONDS: f32 = 30.0;

/// Thickness in nm at a point `p` on the unit sphere around the bubble's centre, at `time` seconds.
pub fn thickness_nm(p: Vec3, film: &NoiseFilm, time: f32) -> f32 {
    let flow = Vec3::new(film.seed, film.seed * 1.7 - film.speed * time, film.seed * 2.3);
    let q = p * film.scale + flow;
    let swirl = film.speed * time * 0.5;
    let warp = value_3d(q + Vec3::new(5.2, 1.3, swirl));
    let n = (0.5 + 0.5 * fbm(q + WARP * warp, film.octaves) * 1.6).clamp(0.0, 1.0);
    let drain = (1.0 - film.drainage * 0.5 * (1.0 + p.y)) * (-film.drainage * time / DRAIN_SECONDS).exp();
    film.thickness_min_nm + (film.thickness_max_nm - film.thickness_min_nm) * n * drain
}

#[cfg(test)]
mod tests {
    use super::*;

    fn film() -> NoiseFilm {
        NoiseFilm {
            thickness_min_nm: 20.0,
            thickness_max_nm: 900.0,
            scale: 2.0,
            octaves: 5,
            speed: 0.2,
            drainage: 0.5,
            seed: 3.0,
        }
    }

    #[test]
    fn value_noise_spans_minus_one_to_one_and_hits_the_cell_values() {
        let mut extremes = (0.0f32, 0.0f32);
        for i in 0..20_000 {
            let p = Vec3::new(i as f32 * 0.137, i as f32 * -0.291, i as f32 * 0.053);
            let v = value_3d(p);
            assert!(v.abs().max_element() <= 1.0, "{p}: {v}");
            extremes = (extremes.0.min(v.min_element()), extremes.1.max(v.max_element()));
        }
        assert!(extremes.0 < -0.9 && extremes.1 > 0.9, "{extremes:?}");
        // At a lattice point the fade weights are 0: exactly that cell's numbers.
        let at = Vec3::new(3.0, -2.0, 7.0);
        let c = lattice(at).0;
        assert_eq!(value_3d(at), UNIT * cell(c) - Vec3::ONE);
    }

    #[test]
    fn noise_is_zero_on_lattice_points_and_bounded() {
        assert_eq!(gradient_3d(Vec3::new(3.0, -2.0, 7.0)), 0.0);
        for i in 0..2000 {
            let p = Vec3::new(i as f32 * 0.137, i as f32 * -0.291, i as f32 * 0.053);
            assert!(gradient_3d(p).abs() <= 1.8, "{p}");
        }
    }

    #[test]
    fn thickness_stays_in_range_and_drains() {
        let f = film();
        let (mut top, mut bottom) = (0.0, 0.0);
        for i in 0..500 {
            let a = i as f32 * 0.7;
            let ring = Vec3::new(a.cos(), 0.0, a.sin()) * 0.3;
            let d_top = thickness_nm(ring + Vec3::Y * 0.95, &f, 0.0);
            let d_bottom = thickness_nm(ring - Vec3::Y * 0.95, &f, 0.0);
            for d in [d_top, d_bottom] {
                assert!((f.thickness_min_nm..=f.thickness_max_nm).contains(&d), "{d}");
            }
            top += d_top;
            bottom += d_bottom;
        }
        assert!(top < 0.8 * bottom, "drainage thins the top: {top} vs {bottom}");
        let p = Vec3::new(0.2, 0.5, 0.84);
        let later = NoiseFilm { speed: 0.0, ..f };
        assert!(thickness_nm(p, &later, 60.0) < thickness_nm(p, &later, 0.0), "and thins with time");
    }
}
