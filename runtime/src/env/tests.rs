//! The environment's tests: lookups, the pyramid, the sky, files and their errors.

use super::angular::dir_to_angular_probe;
use super::sample::uv_to_dir;
use super::*;
use glam::{Vec2, Vec3};
use half::f16;
use std::f32::consts::PI;
use std::fs::File;
use std::path::Path;

const CITY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/envmaps/city_512x256_half.exr");
const FOREST: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/envmaps/forest_1024x512.exr");

fn file(path: &Path, mapping: Mapping) -> EnvSource {
    EnvSource::File { path: path.to_owned(), mapping }
}

fn level(width: usize, height: usize, rgb: impl Fn(usize, usize) -> [f32; 3]) -> EnvLevel {
    let texels = (0..width * height)
        .map(|i| {
            let [r, g, b] = rgb(i % width, i / width);
            [r, g, b, 1.0]
        })
        .collect();
    EnvLevel { width, height, texels }
}

fn mean_radiance(map: &EnvMap) -> Vec3 {
    let base = &map.levels[0];
    let sum: Vec3 = base.texels.iter().map(|t| Vec3::from_slice(t)).sum();
    sum / base.texels.len() as f32 * map.scale
}

fn max_radiance(map: &EnvMap) -> f32 {
    let base = &map.levels[0];
    base.texels.iter().map(|t| Vec3::from_slice(t).max_element()).fold(0.0, f32::max) * map.scale
}

fn assert_close(actual: Vec3, expected: Vec3, relative: f32) {
    let error = (actual - expected).abs() / expected.abs();
    assert!(
        error.max_element() <= relative,
        "{actual} differs from {expected} by more than {relative} (relative {error})"
    );
}

fn load_error(source: &EnvSource) -> String {
    load(source, &EnvOptions::default()).expect_err("loading should fail").to_string()
}

fn write_exr(path: &Path, width: usize, height: usize, rgb: impl Fn(usize, usize) -> [f32; 3] + Sync) {
    exr::prelude::write_rgb_file(path, width, height, |x, y| {
        let [r, g, b] = rgb(x, y);
        (r, g, b)
    })
    .expect("writing a test EXR");
}

#[test]
fn dir_to_uv_puts_minus_z_at_centre_up_at_top_and_plus_x_at_three_quarters() {
    assert_eq!(dir_to_uv(Vec3::NEG_Z), Vec2::new(0.5, 0.5));
    assert_eq!(dir_to_uv(Vec3::Y).y, 0.0);
    assert_eq!(dir_to_uv(Vec3::NEG_Y).y, 1.0);
    assert!((dir_to_uv(Vec3::X) - Vec2::new(0.75, 0.5)).abs().max_element() < 1e-6);
    assert!((dir_to_uv(Vec3::NEG_X) - Vec2::new(0.25, 0.5)).abs().max_element() < 1e-6);
}

#[test]
fn uv_to_dir_inverts_dir_to_uv() {
    for uv in [Vec2::new(0.1, 0.2), Vec2::new(0.5, 0.5), Vec2::new(0.9, 0.7)] {
        let round_trip = dir_to_uv(uv_to_dir(uv));
        assert!((round_trip - uv).abs().max_element() < 1e-5, "{uv} -> {round_trip}");
    }
}

#[test]
fn uniform_colour_samples_exactly_everywhere() {
    // Components representable in half, so the only rounding left would be a bug.
    let color = [0.25, 1.5, 3.0];
    let options = EnvOptions { rotation_deg: 33.0, intensity: 2.0, ..EnvOptions::default() };
    let map = load(&EnvSource::Color(color), &options).unwrap();
    let expected = Vec3::from(color) * 2.0;
    for dir in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.3, 0.5, -0.8).normalize(), Vec3::Z] {
        for level in [0.0, 0.4, 3.0] {
            assert_eq!(map.sample(dir, level), expected, "dir {dir} level {level}");
        }
    }
    // Other colours come back as the half-float texture holds them.
    let map = load(&EnvSource::Color([0.3, 0.7, 1.1]), &EnvOptions::default()).unwrap();
    assert_close(map.sample(Vec3::Y, 0.0), Vec3::new(0.3, 0.7, 1.1), 1e-3);
}

#[test]
fn pyramid_of_4x2_averages_2x2_blocks_and_tops_out_at_the_mean() {
    let values = [[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]];
    let base = level(4, 2, |x, y| [values[y][x], 2.0 * values[y][x], 0.0]);
    let map = EnvMap::from_base_level(base, &EnvOptions::default());
    let sizes: Vec<_> = map.levels.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, [(4, 2), (2, 1), (1, 1)]);
    assert_eq!(map.levels[1].texels, [[3.5, 7.0, 0.0, 1.0], [5.5, 11.0, 0.0, 1.0]]);
    assert_eq!(map.levels[2].texels, [[4.5, 9.0, 0.0, 1.0]]);
}

#[test]
fn pyramid_of_odd_sizes_uses_webgpu_mip_sizes_and_keeps_the_mean() {
    let base = level(5, 3, |x, y| [(x * 3 + y) as f32, 1.0, 0.0]);
    let mean = base.texels.iter().map(|t| t[0]).sum::<f32>() / 15.0;
    let map = EnvMap::from_base_level(base, &EnvOptions::default());
    let sizes: Vec<_> = map.levels.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
    for level in &map.levels[1..] {
        let level_mean = level.texels.iter().map(|t| t[0]).sum::<f32>() / level.texels.len() as f32;
        assert!((level_mean - mean).abs() < 1e-2, "{level_mean} vs {mean}");
        assert!(level.texels.iter().all(|t| t[1] == 1.0));
    }
}

#[test]
fn levels_finer_than_the_footprint_are_dropped_and_lookups_are_unchanged() {
    let full = load(&EnvSource::Sky, &EnvOptions::default()).unwrap();
    let texel = full.texel_angle();
    let mut kept = full.clone();
    kept.keep_levels_for(texel * 5.0);
    // log2(5) = 2.3: levels 0 and 1 (1024 and 512 wide) are finer than any lookup.
    assert_eq!(kept.first_level, 2);
    assert_eq!((kept.levels[0].width, kept.levels.len()), (256, full.levels.len() - 2));
    assert_eq!((kept.max_level(), kept.texel_angle()), (full.max_level(), texel));
    for i in 0..500 {
        let dir = uv_to_dir(Vec2::new((i as f32 * 0.618_034).fract(), (i as f32 * 0.414_214).fract()));
        let level = (5.0 + i as f32 * 0.7).log2();
        assert_eq!(kept.sample(dir, level), full.sample(dir, level), "dir {dir} level {level}");
    }
    // A footprint finer than the base texel, or a second call with a finer one, drops nothing.
    kept.keep_levels_for(texel);
    assert_eq!(kept.first_level, 2);
    let mut sharp = full.clone();
    sharp.keep_levels_for(texel * 0.3);
    assert_eq!(sharp.levels.len(), full.levels.len());
    // Far coarser than the whole map: the 1x1 level stays.
    sharp.keep_levels_for(texel * 1e6);
    assert_eq!((sharp.levels.len(), sharp.first_level), (1, full.max_level()));
}

#[test]
fn trilinear_lerps_between_levels_and_u_wraps_at_the_seam() {
    let values = [[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, 7.0, 8.0]];
    let map = EnvMap::from_base_level(level(4, 2, |x, y| [values[y][x], 0.0, 0.0]), &EnvOptions::default());
    // +Z is u = 0 (and 1): halfway between the last and first columns, at the vertical centre.
    let seam = map.sample(Vec3::Z, 0.0).x;
    assert!((seam - (4.0 + 1.0 + 8.0 + 5.0) / 4.0).abs() < 1e-5, "{seam}");
    let dir = uv_to_dir(Vec2::new(0.375, 0.25));
    let (fine, coarse) = (map.sample(dir, 0.0).x, map.sample(dir, 1.0).x);
    let halfway = map.sample(dir, 0.5).x;
    assert!((halfway - (fine + coarse) / 2.0).abs() < 1e-5, "{fine} {coarse} {halfway}");
    assert_eq!(map.sample(dir, 7.0), map.sample(dir, 2.0), "levels clamp");
}

#[test]
fn a_sun_brighter_than_half_allows_is_rescaled_without_overflow() {
    let sun = Vec2::new(10.5 / 16.0, 3.5 / 8.0);
    let base = level(16, 8, |x, y| if (x, y) == (10, 3) { [1.0e5, 9.0e4, 8.0e4] } else { [1.0; 3] });
    let map = EnvMap::from_base_level(base, &EnvOptions::default());
    assert!(map.scale > 1.0, "scale {}", map.scale);
    assert!(map.levels.iter().flat_map(|l| &l.texels).flatten().all(|&c| c.is_finite() && c <= 65504.0));
    let radiance = map.sample(uv_to_dir(sun), 0.0);
    assert_close(radiance, Vec3::new(1.0e5, 9.0e4, 8.0e4), 2e-3);
    assert_close(map.sample(Vec3::NEG_Y, 0.0), Vec3::ONE, 2e-3);
}

#[test]
fn rotating_90_degrees_moves_the_centre_column_to_plus_x() {
    let feature = |x: usize, _| if x == 8 { [10.0; 3] } else { [0.0; 3] };
    let options = EnvOptions { rotation_deg: 90.0, intensity: 1.0, ..EnvOptions::default() };
    let still = EnvMap::from_base_level(level(16, 8, feature), &EnvOptions::default());
    let rotated = EnvMap::from_base_level(level(16, 8, feature), &options);
    // Texel column 8 is centred half a texel right of -Z; look there and at its image.
    let feature_dir = uv_to_dir(Vec2::new(8.5 / 16.0, 0.5));
    let moved_dir = Vec3::new(-feature_dir.z, feature_dir.y, feature_dir.x);
    assert!(still.sample(feature_dir, 0.0).x > 9.9);
    assert!(rotated.sample(feature_dir, 0.0).x < 0.1);
    assert!(rotated.sample(moved_dir, 0.0).x > 9.9);
    assert!((rotated.rotate(Vec3::X) - Vec3::NEG_Z).length() < 1e-6);
}

#[test]
fn built_in_sky_has_a_dominant_sun_a_blue_zenith_and_a_darker_ground() {
    let map = load(&EnvSource::Sky, &EnvOptions::default()).unwrap();
    assert_eq!((map.levels[0].width, map.levels[0].height), (1024, 512));
    assert_eq!(map.levels.len(), 11);
    let sun = map.sample(SKY_SUN_DIRECTION, 0.0);
    assert!((sun.x - 2.0e4).abs() < 0.05 * 2.0e4, "sun {sun}");
    assert!((max_radiance(&map) - sun.max_element()).abs() < 0.05 * sun.x);
    let zenith = map.sample(Vec3::Y, 0.0);
    assert!(zenith.z > 2.0 * zenith.x, "zenith {zenith}");
    let horizon = map.sample(Vec3::new(0.0, 0.02, 1.0).normalize(), 0.0);
    let ground = map.sample(Vec3::new(0.0, -0.3, 1.0).normalize(), 0.0);
    assert!(ground.max_element() < horizon.min_element(), "{ground} vs {horizon}");
    assert!(map.levels.iter().flat_map(|l| &l.texels).flatten().all(|c| c.is_finite()));
}

#[test]
fn city_map_loads_with_the_readme_mean_and_max() {
    let map = load(&file(Path::new(CITY), Mapping::Equirect), &EnvOptions::default()).unwrap();
    assert_eq!((map.levels[0].width, map.levels[0].height), (512, 256));
    assert_eq!(map.levels.len(), 10);
    assert_close(mean_radiance(&map), Vec3::new(0.682, 0.672, 0.788), 0.01);
    assert!((max_radiance(&map) - 11.05).abs() < 0.05, "{}", max_radiance(&map));
    let brighter = load(
        &file(Path::new(CITY), Mapping::Equirect),
        &EnvOptions { rotation_deg: 0.0, intensity: 3.0, ..EnvOptions::default() },
    )
    .unwrap();
    assert_close(mean_radiance(&brighter), 3.0 * mean_radiance(&map), 1e-6);
}

#[test]
fn forest_map_loads_float_dwab_with_the_readme_mean() {
    let map = load(&file(Path::new(FOREST), Mapping::Equirect), &EnvOptions::default()).unwrap();
    assert_eq!((map.levels[0].width, map.levels[0].height), (1024, 512));
    assert_close(mean_radiance(&map), Vec3::new(0.510, 0.546, 0.628), 0.01);
    assert!((max_radiance(&map) - 1010.5).abs() < 0.01 * 1010.5);
    // Float input: every level must already hold what a half texture would, and no ringing.
    let mut texels = map.levels.iter().flat_map(|level| &level.texels).flatten();
    assert!(texels.clone().all(|&c| f16::from_f32(c).to_f32() == c), "rounded to half");
    assert!(texels.all(|&c| c >= 0.0), "negatives clamped");
}

#[test]
fn radiance_hdr_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("probe.HDR");
    let rgb = |x: usize, y: usize| [0.5 + x as f32, 2.0 + y as f32, 1.0 + 0.25 * x as f32];
    let pixels: Vec<image::Rgb<f32>> = (0..4 * 8).map(|i| image::Rgb(rgb(i % 8, i / 8))).collect();
    let writer = std::io::BufWriter::new(File::create(&path).unwrap());
    image::codecs::hdr::HdrEncoder::new(writer).encode(&pixels, 8, 4).unwrap();
    let map = load(&file(&path, Mapping::Equirect), &EnvOptions::default()).unwrap();
    assert_eq!((map.levels[0].width, map.levels[0].height), (8, 4));
    for (i, texel) in map.levels[0].texels.iter().enumerate() {
        let expected = Vec3::from(rgb(i % 8, i / 8));
        // RGBE keeps 8 bits of mantissa relative to the brightest channel.
        let error = (Vec3::from_slice(texel) - expected).abs().max_element();
        assert!(error <= expected.max_element() / 128.0, "texel {i}: {texel:?} vs {expected}");
    }
}

#[test]
fn missing_empty_and_undecodable_files_are_reported_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nowhere.exr");
    let message = load_error(&file(&missing, Mapping::Equirect));
    assert!(message.contains("nowhere.exr") && message.contains("not found"), "{message}");

    let empty = dir.path().join("empty.hdr");
    std::fs::write(&empty, b"").unwrap();
    let message = load_error(&file(&empty, Mapping::Equirect));
    assert!(message.contains("empty.hdr") && message.contains("empty"), "{message}");

    let random: Vec<u8> = (0..4096_u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 24) as u8).collect();
    for name in ["noise.exr", "noise.hdr"] {
        let path = dir.path().join(name);
        std::fs::write(&path, &random).unwrap();
        let message = load_error(&file(&path, Mapping::Equirect));
        assert!(message.contains(name) && message.contains("not a decodable"), "{message}");
    }

    let truncated = dir.path().join("truncated.exr");
    let city = std::fs::read(CITY).unwrap();
    std::fs::write(&truncated, &city[..city.len() / 2]).unwrap();
    let message = load_error(&file(&truncated, Mapping::Equirect));
    assert!(message.contains("truncated.exr") && message.contains("not a decodable"), "{message}");
}

#[test]
fn unsupported_extensions_are_refused_with_the_supported_ones() {
    let message = load_error(&file(Path::new("studio.png"), Mapping::Equirect));
    assert!(
        message.contains("studio.png") && message.contains(".exr") && message.contains(".hdr"),
        "{message}"
    );
}

#[test]
fn negative_nan_and_infinite_texels_are_refused_at_their_position() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("negative.exr", -0.5, "negative radiance -0.5"),
        ("nan.exr", f32::NAN, "not finite (NaN)"),
        ("infinite.exr", f32::INFINITY, "not finite (inf)"),
    ];
    for (name, bad, problem) in cases {
        let path = dir.path().join(name);
        write_exr(&path, 4, 3, |x, y| if (x, y) == (2, 1) { [1.0, bad, 1.0] } else { [1.0; 3] });
        let message = load_error(&file(&path, Mapping::Equirect));
        assert!(
            message.contains(name) && message.contains("(2, 1)") && message.contains(problem),
            "{message}"
        );
    }

    let ringing = dir.path().join("ringing.exr");
    write_exr(&ringing, 4, 3, |x, y| if (x, y) == (2, 1) { [1.0, -0.05, 1.0] } else { [1.0; 3] });
    let map = load(&file(&ringing, Mapping::Equirect), &EnvOptions::default()).unwrap();
    assert_eq!(map.levels[0].texels[6], [1.0, 0.0, 1.0, 1.0], "clamped to zero");
}

#[test]
fn zero_and_absurd_sizes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let wide = dir.path().join("wide.exr");
    write_exr(&wide, MAX_SIZE + 1, 1, |_, _| [1.0; 3]);
    let message = load_error(&file(&wide, Mapping::Equirect));
    assert!(
        message.contains("wide.exr") && message.contains("16385x1") && message.contains("16384"),
        "{message}"
    );

    let zero = dir.path().join("zero.hdr");
    std::fs::write(&zero, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 0\n").unwrap();
    let message = load_error(&file(&zero, Mapping::Equirect));
    assert!(message.contains("zero.hdr") && message.contains("zero size"), "{message}");
}

#[test]
fn bad_colours_options_and_mappings_are_refused() {
    for spec in ["color:1,2", "color:1,x,2", "color:1,-1,2", "color:1,inf,2"] {
        let error = spec.parse::<EnvSource>().expect_err(spec).to_string();
        assert!(error.contains(spec), "{error}");
    }
    let error = load_error(&EnvSource::Color([0.0, f32::NAN, 0.0]));
    assert!(error.contains("finite"), "{error}");
    let options = EnvOptions { rotation_deg: 0.0, intensity: -1.0, ..EnvOptions::default() };
    let error = load(&EnvSource::Sky, &options).unwrap_err().to_string();
    assert!(error.contains("intensity"), "{error}");
    assert!("mirrorball".parse::<Mapping>().unwrap_err().to_string().contains("mirrorball"));
}

/// The built-in map decodes from the binary to the file's texels, as the file itself does.
#[test]
fn the_built_in_city_map_is_the_file_in_the_repository() {
    let options = EnvOptions::default();
    let built_in = load(&EnvSource::City, &options).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/envmaps/city_512x256_half.exr");
    let from_file = load(&file(&path, Mapping::Equirect), &options).unwrap();
    assert_eq!((built_in.levels[0].width, built_in.levels[0].height), (512, 256));
    assert_eq!(built_in.levels, from_file.levels);
}

/// The built-in environment `load` keeps is what filtering it anew gives, for its own source and
/// options only; a file is read again each time, so a changed file is seen.
#[test]
fn a_kept_environment_is_the_one_asked_for_and_files_are_read_again() {
    let same = |a: &EnvMap, b: &EnvMap| {
        a.levels == b.levels
            && (a.scale, a.rotation_cos_sin, a.first_level, a.texel_angle)
                == (b.scale, b.rotation_cos_sin, b.first_level, b.texel_angle)
    };
    let plain = EnvOptions::default();
    let turned = EnvOptions { rotation_deg: 90.0, intensity: 2.0, ..plain };
    let rec2020 = EnvOptions { working_primaries: thinfilm_bake::Primaries::Rec2020, ..plain };
    for (source, options) in [
        (EnvSource::City, plain),
        (EnvSource::City, plain),
        (EnvSource::City, turned),
        (EnvSource::City, rec2020),
        (EnvSource::Sky, plain),
        (EnvSource::Color([0.5, 1.0, 2.0]), turned),
    ] {
        let loaded = load(&source, &options).unwrap();
        assert!(same(&loaded, &prefiltered(&source, &options).unwrap()), "{source:?} {options:?}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("changing.exr");
    write_exr(&path, 4, 2, |_, _| [1.0; 3]);
    let first = load(&file(&path, Mapping::Equirect), &plain).unwrap();
    write_exr(&path, 4, 2, |_, _| [2.0; 3]);
    let second = load(&file(&path, Mapping::Equirect), &plain).unwrap();
    assert!(!same(&first, &second), "the file's new texels are read");
}

#[test]
fn sources_and_mappings_parse() {
    assert_eq!("sky".parse::<EnvSource>().unwrap(), EnvSource::Sky);
    assert_eq!("city".parse::<EnvSource>().unwrap(), EnvSource::City);
    assert_eq!("color:0.5, 1,2e1".parse::<EnvSource>().unwrap(), EnvSource::Color([0.5, 1.0, 20.0]));
    assert_eq!(
        "maps/Studio.EXR".parse::<EnvSource>().unwrap(),
        file(Path::new("maps/Studio.EXR"), Mapping::Equirect)
    );
    assert_eq!("angular".parse::<Mapping>().unwrap(), Mapping::Angular);
    assert_eq!("equirect".parse::<Mapping>().unwrap(), Mapping::Equirect);
}

/// Debevec's forward mapping, which the loader only needs inverted.
fn angular_probe_dir(p: Vec2) -> Vec3 {
    let r = p.length();
    let (sin_theta, cos_theta) = (PI * r).sin_cos();
    let radial = if r > 0.0 { p / r } else { Vec2::ZERO };
    Vec3::new(radial.x * sin_theta, radial.y * sin_theta, cos_theta)
}

#[test]
fn angular_probe_directions_follow_debevec() {
    let cases = [
        (Vec2::ZERO, Vec3::Z),
        (Vec2::new(0.5, 0.0), Vec3::X),
        (Vec2::new(-0.5, 0.0), Vec3::NEG_X),
        (Vec2::new(0.0, 0.5), Vec3::Y),
        (Vec2::new(0.0, -1.0), Vec3::NEG_Z),
    ];
    for (p, expected) in cases {
        let dir = angular_probe_dir(p);
        assert!((dir - expected).length() < 1e-6, "{p} -> {dir}, expected {expected}");
        if p.length() < 1.0 {
            assert!((dir_to_angular_probe(dir) - p).length() < 1e-6);
        }
    }
}

#[test]
fn angular_probe_converts_to_equirect_with_right_as_plus_x_and_top_as_plus_y() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("probe.exr");
    // Left half red, right half blue, top half also green.
    write_exr(&path, 32, 32, |x, y| {
        let right = x >= 16;
        let top = y < 16;
        [f32::from(u8::from(!right)), f32::from(u8::from(top)), f32::from(u8::from(right))]
    });
    let map = load(&file(&path, Mapping::Angular), &EnvOptions::default()).unwrap();
    assert_eq!((map.levels[0].width, map.levels[0].height), (64, 32));
    let probe = |dir: Vec3| map.sample(dir.normalize(), 0.0);
    assert_eq!(probe(Vec3::new(1.0, 0.3, 0.0)), Vec3::new(0.0, 1.0, 1.0));
    assert_eq!(probe(Vec3::new(-1.0, 0.3, 0.0)), Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(probe(Vec3::new(1.0, -0.3, 0.0)), Vec3::new(0.0, 0.0, 1.0));

    let oblong = dir.path().join("oblong.exr");
    write_exr(&oblong, 8, 4, |_, _| [1.0; 3]);
    let message = load_error(&file(&oblong, Mapping::Angular));
    assert!(
        message.contains("oblong.exr") && message.contains("square") && message.contains("8x4"),
        "{message}"
    );
}

#[test]
fn maps_are_converted_once_into_the_working_primaries() {
    let rec709 = load(&file(Path::new(FOREST), Mapping::Equirect), &EnvOptions::default()).unwrap();
    let options = EnvOptions { working_primaries: thinfilm_bake::Primaries::AcesCg, ..EnvOptions::default() };
    let acescg = load(&file(Path::new(FOREST), Mapping::Equirect), &options).unwrap();
    let convert = thinfilm_bake::Primaries::AcesCg.from_rec709().as_mat3();
    // The mean is linear in the texels, so it converts by the same matrix (up to half rounding).
    assert_close(mean_radiance(&acescg), convert * mean_radiance(&rec709), 2e-3);
    assert_ne!(mean_radiance(&acescg), mean_radiance(&rec709));
    assert!(acescg.levels.iter().flat_map(|l| &l.texels).flatten().all(|&c| c >= 0.0));
    // A uniform Rec.709 colour is Rec.709 whatever the maps are said to be in.
    let grey_file = EnvOptions { file_primaries: thinfilm_bake::Primaries::AcesCg, ..EnvOptions::default() };
    let grey = load(&EnvSource::Color([0.5, 0.25, 0.125]), &grey_file).unwrap();
    assert_eq!(grey.levels[0].texels[0][..3], [0.5, 0.25, 0.125]);
}
