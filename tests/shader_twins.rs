//! WGSL functions run on the GPU (a compute pass over a list of inputs) against their Rust twins:
//! the thickness noise, and the f32 spectral film against the f64 core, on ordinary and adversarial
//! inputs.

use glam::Vec3;
use thinfilm_bake::method::FilmMethod;
use thinfilm_bake::{FilmStack, Illuminant, Spectrum};
use thinfilm_render::compute::{ListPass, LIST_INPUTS_BINDING, LIST_OUTPUTS_BINDING, LIST_WORKGROUP_SIZE};
use thinfilm_render::gpu::{buffer, SHADER_SOURCE};
use thinfilm_render::layout::SpectralSampleData;
use thinfilm_render::noise::{self, NoiseFilm};
use thinfilm_tests::gpu;

/// Evaluates `expression` (WGSL, over `input: vec4<f32>`, giving a vec4<f32>) for every input.
/// With `spectral`, the shader's params and wavelength samples are bound as the renderer binds them.
fn run_wgsl(expression: &str, inputs: &[[f32; 4]], spectral: Option<&Spectrum>) -> Vec<[f32; 4]> {
    let gpu = gpu();
    let source = format!(
        "{SHADER_SOURCE}
@group(0) @binding({LIST_INPUTS_BINDING}) var<storage, read> test_inputs: array<vec4<f32>>;
@group(0) @binding({LIST_OUTPUTS_BINDING}) var<storage, read_write> test_outputs: array<vec4<f32>>;
@compute @workgroup_size({LIST_WORKGROUP_SIZE})
fn test_main(@builtin(global_invocation_id) id: vec3<u32>) {{
    if id.x >= arrayLength(&test_inputs) {{ return; }}
    let input = test_inputs[id.x];
    test_outputs[id.x] = {expression};
}}"
    );
    let usage = wgpu::BufferUsages::STORAGE;
    let buffers = spectral.map(|spectrum| {
        let mut p: thinfilm_render::layout::Params = bytemuck::Zeroable::zeroed();
        p.spectral_count = spectrum.samples.len() as u32;
        let params = buffer(&gpu.device, "params", bytemuck::bytes_of(&p), wgpu::BufferUsages::UNIFORM);
        let data = SpectralSampleData::of(&spectrum.samples);
        (params, buffer(&gpu.device, "spectral", bytemuck::cast_slice(&data), usage))
    });
    let resources = match &buffers {
        Some((params, samples)) => vec![(0, params.as_entire_binding()), (5, samples.as_entire_binding())],
        None => Vec::new(),
    };
    let pass = ListPass::new(gpu, (&source, "test_main"), &[], inputs, 16, resources).unwrap();
    pass.run().unwrap().1
}

/// A deterministic spread of values (a Weyl sequence), so inputs need no random generator.
fn spread(i: usize, k: f64) -> f32 {
    ((i as f64 * k).fract()) as f32
}

#[test]
fn noise_matches_the_cpu_twin() {
    let film = NoiseFilm {
        thickness_min_nm: 20.0,
        thickness_max_nm: 1200.0,
        scale: 1.7,
        octaves: 5,
        speed: 0.3,
        drainage: 0.4,
        seed: 48.7,
    };
    let mut inputs = Vec::new();
    for i in 0..4096 {
        let (a, b) =
            (spread(i, 0.618_033_988_7) * std::f32::consts::TAU, spread(i, 0.414_213_562_4) * 2.0 - 1.0);
        let r = (1.0 - b * b).sqrt();
        inputs.push([r * a.cos(), b, r * a.sin(), spread(i, 0.732_050_807_5) * 100.0]);
    }
    // Adversarial: lattice points, the poles, far away in time (large noise coordinates).
    for p in [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]] {
        for t in [0.0, 1e3, 1e5] {
            inputs.push([p[0], p[1], p[2], t]);
        }
    }
    let expression = "vec4<f32>(noise_thickness_nm(input.xyz, NoiseFilm(20.0, 1200.0, 1.7, 5u, 0.3, 0.4, 48.7), input.w), \
        noise_gradient_3d(input.xyz * 5.0 + input.w), noise_value_3d(input.xyz * 5.0 - input.w).xz)";
    let gpu_values = run_wgsl(expression, &inputs, None);
    let mut worst = (0.0f32, 0.0f32, 0.0f32);
    for (input, got) in inputs.iter().zip(&gpu_values) {
        let p = Vec3::new(input[0], input[1], input[2]);
        let d = noise::thickness_nm(p, &film, input[3]);
        let n = noise::gradient_3d(p * 5.0 + input[3]);
        let v = noise::value_3d(p * 5.0 - input[3]);
        let v_error = (got[2] - v.x).abs().max((got[3] - v.z).abs());
        worst = (worst.0.max((got[0] - d).abs()), worst.1.max((got[1] - n).abs()), worst.2.max(v_error));
    }
    eprintln!(
        "noise: worst |GPU - CPU| thickness {} nm, gradient noise {}, value noise {}",
        worst.0, worst.1, worst.2
    );
    // f32 twins with different exp and fused multiply-adds: well under a nanometre of film.
    assert!(
        worst.0 < 0.05 && worst.1 < 1e-4 && worst.2 < 1e-4,
        "thickness differs by {} nm, gradient noise by {}, value noise by {}",
        worst.0,
        worst.1,
        worst.2
    );
}

#[test]
fn spectral_shader_matches_the_f64_core() {
    let mut inputs = Vec::new();
    for i in 0..512 {
        inputs.push([spread(i, 0.618_033_988_7) * 2000.0, spread(i, 0.414_213_562_4), 1.33, 0.0]);
    }
    // Adversarial: grazing and normal incidence, vanishing and huge films, extreme indices
    // (including a film below the outer index, with total internal reflection).
    for d in [0.0, 1e-3, 0.5, 10.0, 1e4, 1e6] {
        for c in [0.0, 1e-6, 1e-3, 0.02, 0.5, 0.999_999, 1.0] {
            for eta in [0.7, 1.0, 1.33, 3.0] {
                inputs.push([d, c, eta, 0.0]);
            }
        }
    }
    // The 1 nm reference, a coarse grid and the three-wavelength shortcut run the same shader code.
    for method in [FilmMethod::Spectral(None), FilmMethod::Spectral(Some(16)), FilmMethod::Rgb3] {
        let spectrum = method.spectrum(Illuminant::D65).unwrap();
        let mut worst = 0.0f64;
        for light in ["s", "p"] {
            let expression = format!("vec4<f32>(film_spectral(input.x, input.y, input.z).{light}, 0.0)");
            let got = run_wgsl(&expression, &inputs, Some(&spectrum));
            for (input, rgb) in inputs.iter().zip(&got) {
                let stack = FilmStack { eta_outer: 1.0, eta_film: input[2] as f64, eta_inner: 1.0 };
                let want = spectrum.film_rgb_polarised_at(&stack.at(input[1] as f64), input[0] as f64);
                let want = if light == "s" { want.s } else { want.p };
                for c in 0..3 {
                    assert!(rgb[c].is_finite(), "{} {light} {input:?} gave {rgb:?}", method.name());
                    worst = worst.max((rgb[c] as f64 - want[c]).abs());
                }
            }
        }
        eprintln!("{}: worst |f32 GPU - f64 core| {worst:e} over {} inputs", method.name(), inputs.len());
        // The sums form 1 - q and 1 - e^{-x} without cancellation (film_one_minus_qz,
        // film_one_minus_r12_sq), so what is left is f32 rounding of the phase: up to 1e5 rad, it
        // moves a fringe by ~1e-3 rad at d = 10^4 nm, which many samples average down to ~1e-5.
        // Three monochromatic samples keep each polarisation's full fringe (s reaches 1.4 times
        // the amplitude of the mean of s and p near grazing incidence), so their rounding shows more.
        let bound = if method == FilmMethod::Rgb3 { 3e-3 } else { 5e-5 };
        assert!(worst < bound, "{}: worst difference {worst:e}", method.name());
    }
}

#[test]
fn belcour_shader_matches_the_f64_core() {
    let mut inputs = Vec::new();
    for i in 0..2048 {
        let eta = 1.2 + 0.4 * spread(i, 0.732_050_807_5);
        inputs.push([spread(i, 0.618_033_988_7) * 4000.0, spread(i, 0.414_213_562_4), eta, 0.0]);
    }
    // Adversarial, as for the spectral sum.
    for d in [0.0, 1e-3, 0.5, 10.0, 1e4, 1e6] {
        for c in [0.0, 1e-6, 1e-3, 0.02, 0.5, 0.999_999, 1.0] {
            for eta in [0.7, 1.0, 1.33, 3.0] {
                inputs.push([d, c, eta, 0.0]);
            }
        }
    }
    let got = run_wgsl("vec4<f32>(film_belcour(input.x, input.y, input.z), 0.0)", &inputs, None);
    let mut worst = 0.0f64;
    for (input, rgb) in inputs.iter().zip(&got) {
        let stack = FilmStack { eta_outer: 1.0, eta_film: input[2] as f64, eta_inner: 1.0 };
        let want = thinfilm_bake::belcour::belcour_rgb(&stack, input[0] as f64, input[1] as f64);
        for c in 0..3 {
            assert!(rgb[c].is_finite(), "{input:?} gave {rgb:?}");
            worst = worst.max((rgb[c] as f64 - want[c]).abs());
        }
    }
    eprintln!("belcour: worst |f32 GPU - f64 core| {worst:e} over {} inputs", inputs.len());
    // Three harmonics in closed form, no long sums: only the f32 rounding of their phases
    // (measured on llvmpipe: under 1e-6).
    assert!(worst < 1e-5, "worst difference {worst:e}");
}

#[test]
fn the_film_only_pass_evaluates_the_film_methods() {
    use thinfilm_render::prepare::Prepared;
    let mut points: Vec<[f32; 2]> =
        (0..4096).map(|i| [spread(i, 0.618_033_988_7) * 2000.0, spread(i, 0.414_213_562_4)]).collect();
    // The thin-film limit and the table on both sides of where it takes over (3.008 nm of soap).
    for d in [0.0, 1e-3, 0.5, 2.9, 3.0, 3.01, 3.1, 10.0] {
        points.extend([0.0, 1e-6, 1e-3, 0.02, 0.5, 1.0].map(|c| [d, c]));
    }
    for method in [FilmMethod::Lut, FilmMethod::Spectral(Some(16)), FilmMethod::Belcour] {
        let settings = thinfilm_tests::settings(8, 8, 1, method, thinfilm_render::frame::Aov::Beauty);
        let prepared = Prepared::new(&thinfilm_render::scene::Scene::builtin(), &settings).unwrap();
        let (_, got): (_, Vec<[f32; 4]>) =
            thinfilm_bench::film_pass::film_pass(gpu(), &prepared, &points).unwrap().run().unwrap();
        let film = prepared.film_shading();
        let worst = points
            .iter()
            .zip(&got)
            .map(|(p, g)| (film.unpolarised(0, p[0], p[1]) - Vec3::new(g[0], g[1], g[2])).abs().max_element())
            .fold(0.0, f32::max);
        // The LUT is the same f32 arithmetic on both sides; the others are f32 against f64.
        let bound = if method == FilmMethod::Lut { 1e-6 } else { 5e-4 };
        assert!(worst < bound, "{}: the pass differs from the CPU by {worst}", method.name());
    }
}

#[test]
fn belcour_wgsl_constants_equal_the_rust_table() {
    use thinfilm_bake::belcour::{xyz_to_rec709_e, HARMONICS, SENSITIVITY_FIT};
    let source = include_str!("../shaders/film_belcour.wgsl");
    let constant = |name: &str| -> Vec<f64> {
        let start = source.find(&format!("const {name}: ")).unwrap_or_else(|| panic!("no {name}"));
        let value = &source[start..][..source[start..].find(';').unwrap()];
        let value = value.split_once('=').unwrap().1.trim();
        let value = value.trim_end_matches('u').trim_start_matches("mat3x3<f32>(").trim_end_matches(')');
        value.split(',').filter(|v| !v.trim().is_empty()).map(|v| v.trim().parse().unwrap()).collect()
    };
    let mut expected = Vec::new();
    for (lobe, name) in SENSITIVITY_FIT.lobes.iter().zip(["X", "Y", "Z", "X2"]) {
        assert_eq!(lobe.channel, ["X", "Y", "Z"].iter().position(|c| name.starts_with(c)).unwrap());
        expected.push((format!("BELCOUR_{name}_VAL"), lobe.amplitude));
        expected.push((format!("BELCOUR_{name}_POS"), lobe.wavenumber_per_m));
        expected.push((format!("BELCOUR_{name}_VAR"), lobe.variance_per_m2));
    }
    expected.push(("BELCOUR_Y_INTEGRAL_M".into(), SENSITIVITY_FIT.y_integral_m));
    for (name, value) in &expected {
        assert_eq!(constant(name), [*value], "{name}");
    }
    // Every f32 constant of the file is one of these.
    assert_eq!(source.matches(": f32 = ").count(), expected.len());
    assert_eq!(constant("BELCOUR_HARMONICS"), [HARMONICS as f64]);
    // The matrix to ten digits, by columns.
    let matrix = constant("BELCOUR_XYZ_TO_RGB");
    for (got, want) in matrix.iter().zip(xyz_to_rec709_e().to_cols_array()) {
        assert!((got - want).abs() <= 1e-9 * want.abs(), "{matrix:?}");
    }
    assert_eq!(matrix.len(), 9);
}
