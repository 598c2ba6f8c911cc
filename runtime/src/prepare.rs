//! From a scene and the render settings to what a backend draws: the camera, the bubbles as the
//! shader reads them, the prefiltered environment, and one LUT per distinct film (loaded, taken
//! from the built-in soap LUT, or baked in process). Both backends draw from the same `Prepared`.

use crate::bvh::Bvh;
use crate::camera::View;
use crate::env::{self, EnvError, EnvMap, EnvOptions};
use crate::film::{FilmMethod, FilmShading, CONSTANT_REFLECTANCE};
use crate::frame::Aov;
use crate::layout::{BubbleData, Params};
use crate::polarisation::BandColours;
use crate::scene::Scene;
use crate::tiles::Tiles;
use crate::trace::{Transport, MAX_REFLECTED_BOUNCES};
use rayon::prelude::*;
use std::path::PathBuf;
use thinfilm_bake::bands::{BandTables, SPECTRAL_BANDS};
use thinfilm_bake::lut::{Lut, LutSpec};
use thinfilm_bake::lut_file::{self, LutError};
use thinfilm_bake::spectral::SpectralSample;
use thinfilm_bake::thin_film::THIN_FILM_OPTICAL_NM;
use thinfilm_bake::Polarised;
use thinfilm_bake::{progress, sizing, FilmStack, Illuminant, Primaries, Spectrum};

/// The soap-film LUT committed in `luts/`, built into the binary so that no file is needed.
const BUILTIN_LUT: &[u8] = include_bytes!("../../luts/soap.exr");

/// What the command line decides about a render, beyond the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub film: FilmMethod,
    pub aov: Aov,
    pub lut: Option<PathBuf>,
    /// Where LUTs baked for films without one are kept between runs (none: bake every time).
    pub lut_cache: Option<PathBuf>,
    pub skips: Skips,
    /// The RGB space light is transported in: the LUTs', the spectral weights' and the output's.
    pub primaries: Primaries,
    /// The primaries environment files are read in (converted to `primaries` at load).
    pub env_primaries: Primaries,
    /// The real-time path's transport (the ground truth ignores it).
    pub transport: Transport,
}

/// Work a scene does not need, skipped (all on by default; off only to measure each gain).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Skips {
    /// Trace only the tiles a bubble may cover; the rest get the environment alone.
    pub tiles: bool,
    /// Walk a bounding volume hierarchy rather than test every bubble.
    pub bvh: bool,
    /// No tests against other bubbles along reflected rays when there is no other bubble.
    pub reflections: bool,
    /// Hold and upload only the environment levels a pixel's footprint or a wider one reads.
    pub env_levels: bool,
}

impl Settings {
    /// A render of `width` x `height` at `samples` per pixel with `film`, writing `aov`, from the
    /// built-in LUTs, with every skip on and no LUT cache, in Rec.709.
    pub fn new(width: u32, height: u32, samples: u32, film: FilmMethod, aov: Aov) -> Settings {
        Settings {
            width,
            height,
            samples,
            film,
            aov,
            lut: None,
            lut_cache: None,
            skips: Skips::default(),
            primaries: Primaries::Rec709,
            env_primaries: Primaries::Rec709,
            transport: Transport::DEFAULT,
        }
    }
}

impl Default for Skips {
    fn default() -> Self {
        Skips { tiles: true, bvh: true, reflections: true, env_levels: true }
    }
}

/// Largest image side on any backend (a GPU may allow less; it is asked).
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// Most samples per pixel: beyond this supersampling stops paying (and a frame takes minutes).
pub const MAX_SAMPLES: u32 = 1024;
/// Most bubbles a scene may hold. Rays walk a hierarchy, so the cost is in the pixels they cover;
/// the bound keeps the GPU buffers (64 bytes a bubble, and 64 of hierarchy) far under any limit.
pub const MAX_BUBBLES: usize = 65536;

#[derive(Debug, thiserror::Error)]
pub enum PrepareError {
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error(transparent)]
    Lut(#[from] LutError),
    #[error("{0}")]
    Settings(String),
}

pub struct Prepared {
    pub view: View,
    pub samples: u32,
    pub aov: Aov,
    pub film: FilmMethod,
    pub bubbles: Vec<BubbleData>,
    pub bvh: Bvh,
    pub tiles: Tiles,
    /// Whether a reflected ray can meet another bubble (`Skips::reflections`).
    pub reflection_tests: bool,
    /// Whether some film can be thin enough for the LUT's thin-film limit (`ThinFilm::covers`,
    /// bake/MODEL.md Eq. 25): where none can, the shader leaves the limit out (`LUT_THIN_FILM`).
    pub thin_films: bool,
    pub env: EnvMap,
    /// One per film layer, all of one spec.
    pub luts: Vec<Lut>,
    /// The band tables of each LUT where the transport carries the bands (`Transport::bands`,
    /// with the LUT), else none.
    pub bands: Vec<BandTables>,
    /// The film stack of each layer.
    pub stacks: Vec<FilmStack>,
    /// The wavelength samples of the spectral and rgb3 methods.
    pub spectrum: Option<Spectrum>,
    /// The RGB space of the films, the environment and so the frame.
    pub primaries: Primaries,
    pub transport: Transport,
}

impl Prepared {
    pub fn new(scene: &Scene, settings: &Settings) -> Result<Prepared, PrepareError> {
        Prepared::with_texture_limit(scene, settings, MAX_IMAGE_SIDE)
    }

    /// As `new`, for a device whose textures are at most `max_texture_side` texels a side: a LUT
    /// that would be wider is refused before it is baked.
    pub fn with_texture_limit(
        scene: &Scene,
        settings: &Settings,
        max_texture_side: u32,
    ) -> Result<Prepared, PrepareError> {
        check(scene, settings)?;
        let (bubbles, stacks) = bubbles_and_stacks(scene);
        let e = &scene.environment;
        let env_options = EnvOptions {
            rotation_deg: e.rotation_deg,
            intensity: e.intensity,
            file_primaries: settings.env_primaries,
            working_primaries: settings.primaries,
        };
        let mut env = env::load(&e.source, &env_options)?;
        let view = View::new(&scene.camera, settings.width, settings.height);
        let skips = settings.skips;
        keep_env_levels(&mut env, &view, settings);
        let luts = match settings.film {
            FilmMethod::Lut => film_luts(scene, &stacks, settings, max_texture_side)?,
            _ => vec![placeholder_lut()],
        };
        let bands = match (settings.film, settings.transport.bands) {
            (FilmMethod::Lut, true) => luts.par_iter().map(|lut| BandTables::bake(&lut.spec)).collect(),
            _ => Vec::new(),
        };
        let spectrum = settings.film.spectrum(Illuminant::D65).map(|s| s.in_primaries(settings.primaries));
        Ok(Prepared {
            view,
            samples: settings.samples,
            aov: settings.aov,
            film: settings.film,
            bvh: if skips.bvh { Bvh::build(&bubbles) } else { Bvh::flat(&bubbles) },
            tiles: Tiles::new(&view, &bubbles, skips.tiles),
            reflection_tests: !skips.reflections || bubbles.len() > 1,
            // A film is never thinner than its bubble's thickness_min_nm (section 3).
            thin_films: bubbles
                .iter()
                .any(|b| b.film_ior > 1.0 && b.film_ior * b.thickness_min_nm < THIN_FILM_OPTICAL_NM),
            bubbles,
            env,
            luts,
            bands,
            stacks,
            spectrum,
            primaries: settings.primaries,
            transport: settings.transport.for_film(settings.film),
        })
    }

    /// Replaces the environment (one built in code), holding the levels `new` would hold.
    pub fn set_environment(&mut self, mut env: EnvMap, settings: &Settings) {
        keep_env_levels(&mut env, &self.view, settings);
        self.env = env;
    }

    /// What the shader's `spectral_samples` holds: the spectral methods' wavelength samples, or for
    /// the LUT the nodes of its thin-film limit (bake/MODEL.md Eq. 26), the same in every layer
    /// (the layers share one spectrum).
    pub fn spectral_samples(&self) -> &[SpectralSample] {
        match (&self.spectrum, self.film) {
            (Some(spectrum), _) => &spectrum.samples,
            (None, FilmMethod::Lut) => {
                self.luts.iter().find_map(|lut| lut.thin_film.as_ref()).map_or(&[], |t| &t.nodes)
            }
            (None, _) => &[],
        }
    }

    /// The shader's uniforms at `time` seconds.
    pub fn params(&self, time: f32) -> Params {
        let v = &self.view;
        let spec = &self.luts[0].spec;
        let (band_width, band_height) = self.band_table_size();
        let band_thickness_nm = self.bands.first().map_or((0.0, 1.0), |b| b.spec.thickness_nm);
        let colours = self.band_colours().unwrap_or([glam::Vec3::ZERO; SPECTRAL_BANDS]);
        Params {
            origin: v.origin.to_array(),
            tan_half_fov_y: v.tan_half_fov_y,
            forward: v.forward.to_array(),
            aspect: v.aspect(),
            right: v.right.to_array(),
            pixel_angle: v.pixel_angle(),
            up: v.up.to_array(),
            time,
            width: v.width,
            height: v.height,
            samples: self.samples,
            aov: self.aov.code(),
            node_count: self.bvh.nodes.len() as u32,
            env_max_level: self.env.max_level() as f32,
            env_scale: self.env.scale,
            env_texel_angle: self.env.texel_angle(),
            env_rotation: self.env.rotation_cos_sin.to_array(),
            tiles_x: self.tiles.tiles_x,
            spectral_count: self.spectral_samples().len() as u32,
            lut_size: [spec.width as u32, spec.height as u32],
            lut_axes: [spec.thickness_axis.code(), spec.cos_axis.code()],
            lut_thickness_nm: [spec.thickness_nm.0 as f32, spec.thickness_nm.1 as f32],
            lut_cos: [spec.cos_range.0 as f32, spec.cos_range.1 as f32],
            env_first_level: self.env.first_level as f32,
            _pad: 0,
            lut_band_size: [band_width as u32, band_height as u32],
            band_thickness_nm: [band_thickness_nm.0 as f32, band_thickness_nm.1 as f32],
            _pad_bands: [0; 2],
            band_colours: colours.map(|m| m.extend(0.0).to_array()),
        }
    }

    /// The size of the band tables, or of the 2x2 texels that stand in for them where the bands
    /// are not carried (the shader binds them whatever it reads).
    pub fn band_table_size(&self) -> (usize, usize) {
        self.bands.first().map_or((2, 2), |b| (b.spec.width, b.spec.height))
    }

    /// The band colours (Eq. M8) where the bands are carried: the layers share one spectrum.
    pub fn band_colours(&self) -> Option<BandColours> {
        self.bands.first().map(|b| b.colours.map(|m| m.as_vec3()))
    }

    /// Whether frames hold half floats (beauty, as the image files do) rather than f32 (the AOVs,
    /// which are measured against the reference).
    pub fn output_is_half(&self) -> bool {
        self.aov == Aov::Beauty
    }

    /// The CPU path's film shading, matching the shader's.
    pub fn film_shading(&self) -> FilmShading<'_> {
        match (&self.spectrum, self.film) {
            (Some(spectrum), _) => FilmShading::Spectral { stacks: &self.stacks, spectrum },
            (None, FilmMethod::Belcour) => FilmShading::Belcour(&self.stacks),
            (None, FilmMethod::None) => FilmShading::Constant(glam::Vec3::splat(CONSTANT_REFLECTANCE)),
            (None, _) => FilmShading::Lut { luts: &self.luts, bands: &self.bands },
        }
    }
}

/// What the shader binds for a table the method does not read: 2x2 texels cost nothing.
fn placeholder_lut() -> Lut {
    let spec = LutSpec { width: 2, height: 2, ..LutSpec::soap_default() };
    Lut::new(spec, vec![Polarised { s: [0.0; 3], p: [0.0; 3] }; 4])
}

/// Refuses settings no backend can render, before any work.
fn check(scene: &Scene, settings: &Settings) -> Result<(), PrepareError> {
    let bad = |m: String| Err(PrepareError::Settings(m));
    let sides = 1..=MAX_IMAGE_SIDE;
    if !sides.contains(&settings.width) || !sides.contains(&settings.height) {
        return bad(format!(
            "image size {}x{}: expected 1..={MAX_IMAGE_SIDE} pixels on each side",
            settings.width, settings.height
        ));
    }
    if !(1..=MAX_SAMPLES).contains(&settings.samples) {
        return bad(format!("--samples {}: expected 1..={MAX_SAMPLES}", settings.samples));
    }
    if settings.film == FilmMethod::Belcour && settings.primaries != Primaries::Rec709 {
        return bad(format!(
            "--film belcour with --primaries {}: belcour is Rec.709 only (its shader converts to \
             Rec.709); use another film method or --primaries rec709",
            settings.primaries
        ));
    }
    let bounces = settings.transport.reflected_bounces;
    if !(1..=MAX_REFLECTED_BOUNCES).contains(&bounces) {
        return bad(format!("--reflected-bounces {bounces}: expected 1..={MAX_REFLECTED_BOUNCES}"));
    }
    if scene.bubbles.len() > MAX_BUBBLES {
        return bad(format!("{} bubbles: at most {MAX_BUBBLES} per scene", scene.bubbles.len()));
    }
    Ok(())
}

/// The bubbles as the shader reads them, and the distinct film stacks (one LUT layer each).
fn bubbles_and_stacks(scene: &Scene) -> (Vec<BubbleData>, Vec<FilmStack>) {
    let mut stacks: Vec<FilmStack> = Vec::new();
    let bubbles = scene
        .bubbles
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let stack = FilmStack { eta_outer: 1.0, eta_film: b.film_ior, eta_inner: 1.0 };
            let layer = stacks.iter().position(|s| *s == stack).unwrap_or_else(|| {
                stacks.push(stack);
                stacks.len() - 1
            });
            BubbleData {
                center: b.center.to_array(),
                radius: b.radius,
                thickness_min_nm: b.thickness_min_nm,
                thickness_max_nm: b.thickness_max_nm,
                noise_scale: b.noise_scale,
                noise_octaves: b.noise_octaves,
                noise_speed: b.noise_speed,
                drainage: b.drainage,
                // Far apart in the noise domain, so that bubbles do not share a pattern.
                seed: 17.0 + 31.7 * i as f32,
                film_layer: layer as u32,
                film_ior: b.film_ior as f32,
                _pad: [0.0; 3],
            }
        })
        .collect::<Vec<_>>();
    (bubbles, stacks)
}

/// No lookup is finer than a pixel: primary rays spread by one, reflections by more. The ground
/// truth (the spectral methods' beauty on the CPU) reads level 0 whatever the footprint.
fn keep_env_levels(env: &mut EnvMap, view: &View, settings: &Settings) {
    if settings.skips.env_levels && !matches!(settings.film, FilmMethod::Spectral(_)) {
        env.keep_levels_for(view.pixel_angle());
    }
}

/// The built-in LUT, decoded once a process: the start-up self-check and the render both read it.
fn builtin_lut() -> Lut {
    static DECODED: std::sync::OnceLock<Lut> = std::sync::OnceLock::new();
    DECODED
        .get_or_init(|| lut_file::decode(BUILTIN_LUT).expect("the built-in LUT is checked by its tests"))
        .clone()
}

/// One LUT per film stack, all of one spec, in the run's primaries. Where the given (or built-in)
/// LUT's film is in the scene, in the run's primaries, and its range covers the scene's films, it
/// is used and the other films are baked to its layout; otherwise every film is baked over only the
/// thickness range the scene uses, at the given LUT's sample density (so at its accuracy, in a
/// smaller table). A given LUT in other primaries is refused; one that does not fit the scene's
/// films gets a notice naming both.
fn film_luts(
    scene: &Scene,
    stacks: &[FilmStack],
    settings: &Settings,
    max_texture_side: u32,
) -> Result<Vec<Lut>, PrepareError> {
    let on_hand = match &settings.lut {
        Some(path) => lut_file::read_lut(path)?,
        None => builtin_lut(),
    };
    if let Some(path) = settings.lut.as_ref().filter(|_| on_hand.spec.primaries != settings.primaries) {
        return Err(PrepareError::Settings(format!(
            "{}: the LUT is in {} primaries but this run renders in {} (--primaries); bake one with \
             thinfilm-bake --primaries {}",
            path.display(),
            on_hand.spec.primaries,
            settings.primaries,
            settings.primaries
        )));
    }
    if stacks.is_empty() {
        // No bubbles: the shader still binds one layer.
        return Ok(vec![on_hand]);
    }
    let range = scene.thickness_range();
    let (lo, hi) = on_hand.spec.thickness_nm;
    // A table that ends in the incoherent sum holds every thicker film too.
    let fits = stacks.contains(&on_hand.spec.stack)
        && lo <= range.0
        && (range.1 <= hi || on_hand.spec.incoherent_tail);
    if let Some(path) = settings.lut.as_ref().filter(|_| !fits) {
        eprintln!("thinfilm-render: {}", lut_misfit_notice(path, &on_hand.spec, stacks, range));
    }
    let usable = fits && on_hand.spec.primaries == settings.primaries;
    let base = LutSpec { primaries: settings.primaries, ..on_hand.spec };
    let spec = if usable {
        base
    } else {
        // Films past the stacks' coherence limit take the incoherent sum: the table stops there.
        let (coherent, incoherent_tail) = sizing::coherent_range(&base, range, stacks);
        LutSpec { incoherent_tail, ..sizing::for_range(&base, coherent) }
    };
    let limit = (max_texture_side as usize).min(lut_file::MAX_SAMPLES);
    if spec.width > limit {
        return Err(PrepareError::Settings(format!(
            "the films' thickness range {}..{} nm needs a LUT {} samples wide at the LUT's sample \
             density, over the limit of {limit} (the device's texture size or the LUT format's); \
             nothing was baked",
            range.0, range.1, spec.width
        )));
    }
    stacks
        .iter()
        .map(|&stack| {
            let wanted = LutSpec { stack, ..spec };
            if on_hand.spec == wanted {
                Ok(on_hand.clone())
            } else {
                baked_lut(&wanted, settings.lut_cache.as_deref())
            }
        })
        .collect()
}

/// The one line that says why a `--lut` is set aside: its film and range, and the scene's.
fn lut_misfit_notice(
    path: &std::path::Path,
    lut: &LutSpec,
    stacks: &[FilmStack],
    range: (f64, f64),
) -> String {
    let stack = |s: &FilmStack| format!("n {}|{}|{}", s.eta_outer, s.eta_film, s.eta_inner);
    let scene: Vec<String> = stacks.iter().map(stack).collect();
    format!(
        "--lut {} is for the film {} over d {}..{} nm, but the scene's films are {} over d {}..{} nm: \
         baking LUTs for them instead",
        path.display(),
        stack(&lut.stack),
        lut.thickness_nm.0,
        lut.thickness_nm.1,
        scene.join(", "),
        range.0,
        range.1
    )
}

/// A LUT baked for `spec`, from the cache when an earlier run baked it. The file name hashes the
/// LUT's header text, which holds every parameter and the format version, and the file read back
/// must carry exactly `spec`, so a stale or foreign file is baked over, never used.
fn baked_lut(spec: &LutSpec, cache: Option<&std::path::Path>) -> Result<Lut, PrepareError> {
    let path = cache.map(|dir| {
        // FNV-1a: stable across runs and builds, unlike the standard library's seeded hasher.
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        for byte in lut_file::header_text(spec).bytes() {
            hash = (hash ^ byte as u64).wrapping_mul(0x0100_0000_01b3);
        }
        dir.join(format!("lut-{hash:016x}.exr"))
    });
    if let Some(lut) = path.as_ref().and_then(|p| lut_file::read_lut(p).ok()).filter(|l| l.spec == *spec) {
        return Ok(lut);
    }
    eprintln!("thinfilm-render: baking a LUT for {spec}");
    let lut = progress::bake_with_progress(spec);
    if let Some(path) = path {
        // A cache that cannot be written only costs the next run a bake.
        let written =
            std::fs::create_dir_all(path.parent().expect("a file in the cache")).map_err(|e| e.to_string());
        if let Err(e) = written.and_then(|_| lut_file::write_lut(&path, &lut).map_err(|e| e.to_string())) {
            eprintln!("thinfilm-render: not caching the LUT: {e}");
        }
    }
    Ok(lut)
}
