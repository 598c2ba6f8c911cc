//! Scenes that the image error (`image_error`) is measured on: uniform films of index 1.33 (400
//! and 800 nm) before smooth, low-frequency environments built in code, seen from outside one
//! bubble, from inside a large one, and across two overlapping ones.

use crate::env::{into_primaries, uv_to_dir, EnvLevel, EnvMap, EnvOptions, EnvSource};
use crate::prepare::{PrepareError, Prepared, Settings};
use crate::scene::{Bubble, Camera, Environment, Scene};
use glam::{Vec2, Vec3};
use thinfilm_bake::Primaries;

/// A smooth environment, as a function of direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sky {
    /// A bright sky over a dark ground, blended across +-10 degrees of the horizon.
    TwoTone,
    /// Three broad coloured lobes (red, green, blue, cos^2 falloff) over a dim grey.
    Lobes,
}

impl Sky {
    pub fn radiance(self, dir: Vec3) -> Vec3 {
        match self {
            Sky::TwoTone => {
                let t = ((dir.y + 0.17) / 0.34).clamp(0.0, 1.0);
                let blend = t * t * (3.0 - 2.0 * t);
                Vec3::new(0.12, 0.1, 0.08).lerp(Vec3::new(0.8, 0.88, 1.0), blend)
            }
            Sky::Lobes => {
                let lobe = |axis: Vec3, colour: Vec3| colour * dir.dot(axis.normalize()).max(0.0).powi(2);
                Vec3::splat(0.08)
                    + lobe(Vec3::new(1.0, 0.6, 0.3), Vec3::new(0.9, 0.15, 0.05))
                    + lobe(Vec3::new(-0.8, 0.3, 0.5), Vec3::new(0.1, 0.8, 0.15))
                    + lobe(Vec3::new(0.0, -0.4, -1.0), Vec3::new(0.1, 0.2, 0.9))
            }
        }
    }

    /// The equirect map (512x256: smooth, so finer maps change nothing the error shows), its
    /// Rec.709 radiance expressed in `primaries` as the renderer converts a map file.
    pub fn map(self, rotation_deg: f32, primaries: Primaries) -> EnvMap {
        let (width, height) = (512, 256);
        let texels = (0..width * height)
            .map(|i| {
                let uv = Vec2::new(
                    ((i % width) as f32 + 0.5) / width as f32,
                    ((i / width) as f32 + 0.5) / height as f32,
                );
                self.radiance(uv_to_dir(uv)).extend(1.0).to_array()
            })
            .collect();
        EnvMap::from_base_level(
            into_primaries(EnvLevel { width, height, texels }, Primaries::Rec709, primaries),
            &EnvOptions { rotation_deg, ..EnvOptions::default() },
        )
    }
}

/// One test scene: bubbles, a camera and its environment.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageScene {
    pub name: &'static str,
    pub scene: Scene,
    pub sky: Sky,
    pub rotation_deg: f32,
}

impl ImageScene {
    /// The scene prepared for `settings`, with its environment.
    pub fn prepare(&self, settings: &Settings) -> Result<Prepared, PrepareError> {
        let mut prepared = Prepared::new(&self.scene, settings)?;
        prepared.set_environment(self.sky.map(self.rotation_deg, settings.primaries), settings);
        Ok(prepared)
    }
}

/// A bubble of uniform soap film, `d_nm` thick.
pub fn uniform_bubble(center: Vec3, radius: f32, d_nm: f32) -> Bubble {
    Bubble {
        center,
        radius,
        film_ior: 1.33,
        thickness_min_nm: d_nm,
        thickness_max_nm: d_nm,
        noise_scale: 1.0,
        noise_octaves: 1,
        noise_speed: 0.0,
        drainage: 0.0,
    }
}

/// The five scenes of the kinds the image error is reported on.
pub fn image_scenes() -> Vec<ImageScene> {
    let outside =
        Camera { position: Vec3::new(0.0, 0.3, 3.6), look_at: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 40.0 };
    // 2.88 from the centre of a bubble of radius 3, looking along its wall: rays across the
    // middle of the view meet it at cos(theta) down to 0.28.
    let inside = Camera {
        position: Vec3::new(0.0, 0.0, 2.88),
        look_at: Vec3::new(-3.0, 0.2, 2.3),
        up: Vec3::Y,
        fov_y_deg: 70.0,
    };
    // The environment is replaced by `ImageScene::prepare`; this stands for it in the scene.
    let environment = Environment { source: EnvSource::Color([0.0; 3]), rotation_deg: 0.0, intensity: 1.0 };
    let scene =
        |camera: Camera, bubbles: Vec<Bubble>| Scene { camera, environment: environment.clone(), bubbles };
    let one = |d_nm: f32| vec![uniform_bubble(Vec3::ZERO, 1.0, d_nm)];
    let entry = |name, scene, sky, rotation_deg| ImageScene { name, scene, sky, rotation_deg };
    vec![
        entry("one bubble, 400 nm, two-tone sky", scene(outside, one(400.0)), Sky::TwoTone, 0.0),
        entry("one bubble, 400 nm, coloured lobes", scene(outside, one(400.0)), Sky::Lobes, 0.0),
        entry("one bubble, 800 nm, coloured lobes", scene(outside, one(800.0)), Sky::Lobes, 0.0),
        entry(
            "camera inside a bubble, 400 nm",
            scene(inside, vec![uniform_bubble(Vec3::ZERO, 3.0, 400.0)]),
            Sky::Lobes,
            0.0,
        ),
        entry(
            "two overlapping bubbles, rotated",
            scene(
                outside,
                vec![
                    uniform_bubble(Vec3::new(-0.45, 0.0, 0.0), 0.8, 400.0),
                    uniform_bubble(Vec3::new(0.5, 0.15, -0.3), 0.7, 600.0),
                ],
            ),
            Sky::Lobes,
            60.0,
        ),
    ]
}
