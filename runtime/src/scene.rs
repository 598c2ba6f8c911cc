//! Scenes: a camera, an environment and bubbles, read from TOML (see `runtime/scenes/example.toml`) or the
//! built-in default. Every value is checked on load, and an error names the file and the field.

use crate::env::{EnvError, EnvSource, Mapping};
use glam::Vec3;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub camera: Camera,
    pub environment: Environment,
    pub bubbles: Vec<Bubble>,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    pub position: Vec3,
    pub look_at: Vec3,
    #[serde(default = "default_up")]
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
}

fn default_up() -> Vec3 {
    Vec3::Y
}

#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    pub source: EnvSource,
    pub rotation_deg: f32,
    pub intensity: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bubble {
    pub center: Vec3,
    pub radius: f32,
    /// Refractive index of the soap film (air on both sides).
    #[serde(default = "default_film_ior")]
    pub film_ior: f64,
    /// Thinnest and thickest film in nm: thickness = mix(min, max, field), as glTF
    /// `KHR_materials_iridescence`'s `iridescenceThicknessMinimum` / `Maximum`.
    pub thickness_min_nm: f32,
    pub thickness_max_nm: f32,
    /// Noise frequency over the unit sphere, octaves of fBm, and how fast the pattern flows (1/s).
    #[serde(default = "default_noise_scale")]
    pub noise_scale: f32,
    #[serde(default = "default_noise_octaves")]
    pub noise_octaves: u32,
    #[serde(default = "default_noise_speed")]
    pub noise_speed: f32,
    /// 0 = none, 1 = strongest: how much gravity thins the top and the whole film over time.
    #[serde(default)]
    pub drainage: f32,
}

fn default_film_ior() -> f64 {
    1.33
}
fn default_noise_scale() -> f32 {
    1.5
}
fn default_noise_octaves() -> u32 {
    5
}
fn default_noise_speed() -> f32 {
    0.1
}

/// Most octaves a film's noise may have: beyond this the octaves are finer than any pixel.
pub const MAX_OCTAVES: u32 = 8;

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{}: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: {message}", path.display())]
    Syntax { path: PathBuf, message: String },
    #[error("{}: {field}: {message}", path.display())]
    Field { path: PathBuf, field: String, message: String },
}

/// The file as written; turned into a `Scene` by `check`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: Camera,
    #[serde(default)]
    environment: EnvironmentFile,
    #[serde(rename = "bubble", default)]
    bubbles: Vec<Bubble>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentFile {
    /// "sky", "color:R,G,B", or an image path relative to the scene file.
    #[serde(default = "default_source")]
    source: String,
    #[serde(default = "default_mapping")]
    mapping: String,
    #[serde(default)]
    rotation_deg: f32,
    #[serde(default = "default_intensity")]
    intensity: f32,
}

impl Default for EnvironmentFile {
    fn default() -> Self {
        EnvironmentFile {
            source: default_source(),
            mapping: default_mapping(),
            rotation_deg: 0.0,
            intensity: 1.0,
        }
    }
}

fn default_source() -> String {
    "sky".into()
}
fn default_mapping() -> String {
    "equirect".into()
}
fn default_intensity() -> f32 {
    1.0
}

impl Scene {
    /// The thickness range over all of the scene's films, in nm.
    pub fn thickness_range(&self) -> (f64, f64) {
        self.bubbles.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), b| {
            (lo.min(b.thickness_min_nm as f64), hi.max(b.thickness_max_nm as f64))
        })
    }

    /// Three bubbles of different sizes and films in the built-in city HDRI, turned by 150 degrees:
    /// the scene `runtime/scenes/city.toml` writes down.
    pub fn builtin() -> Scene {
        let bubble = |center: Vec3, radius: f32, min: f32, max: f32, seed_scale: f32, drainage: f32| Bubble {
            center,
            radius,
            film_ior: 1.33,
            thickness_min_nm: min,
            thickness_max_nm: max,
            noise_scale: seed_scale,
            noise_octaves: 5,
            noise_speed: 0.1,
            drainage,
        };
        Scene {
            camera: Camera {
                position: Vec3::new(0.0, 0.3, 6.0),
                look_at: Vec3::new(0.0, 0.1, 0.0),
                up: Vec3::Y,
                fov_y_deg: 40.0,
            },
            environment: Environment { source: EnvSource::City, rotation_deg: 150.0, intensity: 1.0 },
            bubbles: vec![
                bubble(Vec3::new(-0.3, 0.1, 0.0), 1.25, 20.0, 900.0, 1.3, 0.6),
                bubble(Vec3::new(1.75, -0.55, 0.8), 0.6, 60.0, 500.0, 2.0, 0.3),
                bubble(Vec3::new(-2.1, 0.95, -1.2), 0.45, 250.0, 1500.0, 1.7, 0.2),
            ],
        }
    }

    /// The built-in scene with `n` bubbles in one layer across its view, smaller as they get more,
    /// so that together they cover about the same share of the image and a ray meets about one:
    /// a frame's cost should then stay with the pixels covered, whatever `n` is.
    pub fn bubble_layer(n: usize) -> Scene {
        let mut scene = Scene::builtin();
        let template = scene.bubbles[0];
        // 7 x 3.6 scene units seen at about 6 units; n pi r^2 = 8 of its 25.
        let radius = (8.0 / (std::f32::consts::PI * n as f32)).sqrt().min(1.2);
        scene.bubbles = (0..n)
            .map(|i| {
                let weyl = |a: f32| (0.5 + i as f32 * a).fract();
                let center = Vec3::new(
                    (weyl(0.754_877_7) - 0.5) * 7.0,
                    (weyl(0.569_840_3) - 0.5) * 3.6,
                    -weyl(0.1) * radius,
                );
                Bubble { center, radius, ..template }
            })
            .collect();
        scene
    }

    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| SceneError::Read { path: path.into(), source })?;
        Scene::parse(&text, path)
    }

    /// Parses scene text; `path` names the file in errors and anchors relative image paths.
    pub fn parse(text: &str, path: &Path) -> Result<Scene, SceneError> {
        // toml's message carries the line and column and shows the offending line.
        let file: SceneFile = toml::from_str(text)
            .map_err(|e| SceneError::Syntax { path: path.into(), message: e.to_string() })?;
        let field = |field: &str, message: String| SceneError::Field {
            path: path.into(),
            field: field.into(),
            message,
        };
        let env = &file.environment;
        let mapping: Mapping =
            env.mapping.parse().map_err(|e: EnvError| field("environment.mapping", e.to_string()))?;
        let source =
            match env.source.parse::<EnvSource>().map_err(|e| field("environment.source", e.to_string()))? {
                EnvSource::File { path: image, .. } => {
                    let base = path.parent().unwrap_or(Path::new("."));
                    EnvSource::File { path: base.join(image), mapping }
                }
                other => other,
            };
        let scene = Scene {
            camera: file.camera,
            environment: Environment { source, rotation_deg: env.rotation_deg, intensity: env.intensity },
            bubbles: file.bubbles,
        };
        scene.check().map_err(|(f, m)| field(&f, m))?;
        Ok(scene)
    }

    /// The first field with a value the renderer cannot use, and why.
    pub fn check(&self) -> Result<(), (String, String)> {
        let c = &self.camera;
        finite_vec("camera.position", c.position)?;
        finite_vec("camera.look_at", c.look_at)?;
        finite_vec("camera.up", c.up)?;
        if (c.look_at - c.position).length() == 0.0 {
            return Err(("camera.look_at".into(), "equals camera.position: the camera looks nowhere".into()));
        }
        if (c.look_at - c.position).cross(c.up).length() == 0.0 {
            return Err(("camera.up".into(), "is parallel to the view direction (or zero)".into()));
        }
        if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
            return Err((
                "camera.fov_y_deg".into(),
                format!("{}: expected degrees in (0, 180)", c.fov_y_deg),
            ));
        }
        let e = &self.environment;
        if !(e.intensity.is_finite() && e.intensity >= 0.0) {
            return Err((
                "environment.intensity".into(),
                format!("{}: expected a finite value >= 0", e.intensity),
            ));
        }
        if !e.rotation_deg.is_finite() {
            return Err((
                "environment.rotation_deg".into(),
                format!("{}: expected a finite angle", e.rotation_deg),
            ));
        }
        for (i, b) in self.bubbles.iter().enumerate() {
            let name = |f: &str| format!("bubble[{i}].{f}");
            finite_vec(&name("center"), b.center)?;
            let positive = |f: &str, v: f32| -> Result<(), (String, String)> {
                if v.is_finite() && v > 0.0 {
                    Ok(())
                } else {
                    Err((name(f), format!("{v}: expected a finite value > 0")))
                }
            };
            positive("radius", b.radius)?;
            positive("film_ior", b.film_ior as f32)?;
            positive("noise_scale", b.noise_scale)?;
            if !(b.thickness_min_nm.is_finite() && b.thickness_min_nm >= 0.0) {
                return Err((name("thickness_min_nm"), format!("{}: expected nm >= 0", b.thickness_min_nm)));
            }
            if !(b.thickness_max_nm.is_finite() && b.thickness_max_nm >= b.thickness_min_nm) {
                return Err((
                    name("thickness_max_nm"),
                    format!(
                        "{}: expected at least thickness_min_nm = {}",
                        b.thickness_max_nm, b.thickness_min_nm
                    ),
                ));
            }
            if !(1..=MAX_OCTAVES).contains(&b.noise_octaves) {
                return Err((
                    name("noise_octaves"),
                    format!("{}: expected 1..={MAX_OCTAVES}", b.noise_octaves),
                ));
            }
            if !b.noise_speed.is_finite() {
                return Err((name("noise_speed"), format!("{}: expected a finite value", b.noise_speed)));
            }
            if !(0.0..=1.0).contains(&b.drainage) {
                return Err((name("drainage"), format!("{}: expected 0..=1", b.drainage)));
            }
        }
        Ok(())
    }
}

fn finite_vec(field: &str, v: Vec3) -> Result<(), (String, String)> {
    if v.is_finite() {
        Ok(())
    } else {
        Err((field.into(), format!("{v}: expected finite coordinates")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example_text() -> String {
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/example.toml")).unwrap()
    }

    #[test]
    fn the_example_file_is_the_builtin_scene() {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/example.toml"));
        assert_eq!(Scene::load(path).unwrap(), Scene::builtin());
    }

    fn error(text: &str) -> String {
        Scene::parse(text, Path::new("scene.toml")).expect_err("must be refused").to_string()
    }

    #[test]
    fn bad_scenes_name_the_file_the_field_and_the_reason() {
        let base = example_text();
        let cases = [
            (
                base.replace("radius = 0.6", "radius = 0.0"),
                "bubble[1].radius: 0: expected a finite value > 0",
            ),
            (base.replace("radius = 0.6", "radius = -2.0"), "bubble[1].radius: -2"),
            (base.replace("center = [1.75, -0.55, 0.8]", "center = [nan, 0.0, 0.0]"), "bubble[1].center"),
            (
                base.replace("center = [1.75, -0.55, 0.8]", "center = [inf, 0.0, 0.0]"),
                "expected finite coordinates",
            ),
            (
                base.replace("thickness_min_nm = 60.0", "thickness_min_nm = 600.0"),
                "bubble[1].thickness_max_nm: 500: expected at least thickness_min_nm = 600",
            ),
            (
                base.replace("film_ior = 1.33 ", "film_ior = 0.0 "),
                "bubble[0].film_ior: 0: expected a finite value > 0",
            ),
            (
                base.replace("noise_octaves = 5", "noise_octaves = 40"),
                "bubble[0].noise_octaves: 40: expected 1..=8",
            ),
            (base.replace("fov_y_deg = 40.0", "fov_y_deg = 190.0"), "camera.fov_y_deg"),
            (
                base.replace("look_at = [0.0, 0.1, 0.0]", "look_at = [0.0, 0.3, 6.0]"),
                "camera.look_at: equals camera.position",
            ),
            (base.replace("drainage = 0.6", "drainage = 0.6\nwobble = 3"), "unknown field `wobble`"),
            (base.replace("mapping = \"equirect\"", "mapping = \"cube\""), "environment.mapping"),
        ];
        for (text, want) in cases {
            let message = error(&text);
            assert!(message.starts_with("scene.toml: "), "{message}");
            assert!(message.contains(want), "expected '{want}' in: {message}");
        }
    }

    #[test]
    fn syntax_errors_give_line_and_column() {
        let message = error("[camera]\nposition = [0, 0, 5\n");
        assert!(message.contains("line 2, column"), "{message}");
        let message = error("[camera]\nposition = \"here\"\nlook_at = [0,0,0]\nfov_y_deg = 40\n");
        assert!(message.contains("line 2"), "{message}");
    }

    #[test]
    fn relative_environment_paths_follow_the_scene_file() {
        let text = example_text().replace("source = \"city\"", "source = \"maps/city.exr\"");
        let scene = Scene::parse(&text, Path::new("/data/scenes/a.toml")).unwrap();
        assert_eq!(
            scene.environment.source,
            EnvSource::File { path: PathBuf::from("/data/scenes/maps/city.exr"), mapping: Mapping::Equirect }
        );
    }
}
