//! Load: long animations, huge scenes, sizes beyond the device, and renders from many threads.

use glam::Vec3;
use thinfilm_render::film::FilmMethod;
use thinfilm_render::frame::Aov;
use thinfilm_render::prepare::{Prepared, Settings, MAX_BUBBLES, MAX_IMAGE_SIDE};
use thinfilm_render::scene::Scene;
use thinfilm_render::trace::Transport;
use thinfilm_tests::{gpu, render_gpu, render_on_cpu, settings};

#[test]
fn a_hundred_thousand_bubbles_are_refused_up_front_with_the_limit() {
    let mut scene = Scene::builtin();
    let b = scene.bubbles[0];
    scene.bubbles = (0..100_000)
        .map(|i| thinfilm_render::scene::Bubble { center: Vec3::new(i as f32, 0.0, -10.0), radius: 0.1, ..b })
        .collect();
    let error =
        Prepared::new(&scene, &settings(64, 36, 1, FilmMethod::Lut, Aov::Beauty)).err().expect("refused");
    assert!(error.to_string().contains(&format!("100000 bubbles: at most {MAX_BUBBLES}")), "{error}");
}

#[test]
fn sizes_beyond_the_device_are_refused_with_its_limit() {
    let limit = gpu().device.limits().max_texture_dimension_2d;
    let error = gpu().check_image_size(limit + 1, 16).expect_err("refused").to_string();
    assert!(
        error.contains(&format!("image width {} exceeds this adapter's limit of {limit}", limit + 1)),
        "{error}"
    );
    let too_wide = settings(MAX_IMAGE_SIDE + 1, 16, 1, FilmMethod::Lut, Aov::Beauty);
    let error = Prepared::new(&Scene::builtin(), &too_wide).err().expect("refused").to_string();
    assert!(error.contains(&format!("expected 1..={MAX_IMAGE_SIDE} pixels on each side")), "{error}");
    let error = Prepared::new(&Scene::builtin(), &settings(64, 36, 5000, FilmMethod::Lut, Aov::Beauty))
        .err()
        .unwrap();
    assert!(error.to_string().contains("--samples 5000: expected 1..=1024"), "{error}");
}

/// The default transport carries the spectral bands, which are baked beside a LUT: the LUT takes
/// them, other film methods none, and `--no-spectral-bands` none either.
#[test]
fn the_spectral_bands_are_the_luts_only() {
    let bands_of = |film, transport| {
        let s = Settings { transport, ..settings(64, 36, 1, film, Aov::Beauty) };
        let prepared = Prepared::new(&Scene::builtin(), &s).unwrap();
        (prepared.transport.bands, prepared.bands.len())
    };
    // One band table a LUT layer: the built-in bubbles are all of one soap film.
    assert_eq!(bands_of(FilmMethod::Lut, Transport::DEFAULT), (true, 1));
    assert_eq!(bands_of(FilmMethod::Spectral(Some(16)), Transport::DEFAULT), (false, 0));
    assert_eq!(bands_of(FilmMethod::Lut, Transport::RGB_PRODUCTS), (false, 0));
}

#[test]
fn an_output_beyond_the_device_buffer_limit_is_refused_before_any_allocation() {
    let limits = gpu().device.limits();
    let storage = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    // One pixel more on each side than the largest square f32 AOV (16 bytes a pixel) that fits.
    let side = ((storage / 16) as f64).sqrt() as u32 + 1;
    if side > MAX_IMAGE_SIDE {
        eprintln!("this device holds a {MAX_IMAGE_SIDE}-square f32 frame: nothing to refuse");
        return;
    }
    let too_big = settings(side, side, 1, FilmMethod::Lut, Aov::Reflectance);
    let prepared = Prepared::new(&Scene::builtin(), &too_big).unwrap();
    let error = gpu().check_limits(&prepared).expect_err("refused").to_string();
    assert!(error.contains("output buffer bytes") && error.contains(&storage.to_string()), "{error}");
}

/// A device with GLES 3.1's minimum of four storage buffers per compute shader (the one adapter
/// here, its limits lowered) gets no pipeline it cannot bind: it is refused up front, by name, so
/// that `auto` renders on the CPU instead.
#[test]
fn an_adapter_with_too_few_storage_buffers_is_refused_up_front() {
    use thinfilm_render::adapter::{adapters, Backend};
    let adapter = adapters(Backend::Gpu).into_iter().next().expect("an adapter");
    let required_limits = wgpu::Limits { max_storage_buffers_per_shader_stage: 4, ..adapter.limits() };
    let (device, queue) = pollster::block_on(
        adapter.request_device(&wgpu::DeviceDescriptor { required_limits, ..Default::default() }),
    )
    .unwrap();
    let small = thinfilm_render::gpu::Gpu { device, queue, info: adapter.get_info() };
    let prepared =
        Prepared::new(&Scene::builtin(), &settings(32, 18, 1, FilmMethod::Lut, Aov::Beauty)).unwrap();
    let error = small.check_limits(&prepared).expect_err("refused").to_string();
    assert!(
        error.contains("storage buffers per shader stage 5 exceeds this adapter's limit of 4"),
        "{error}"
    );
}

#[test]
fn renders_from_several_threads_at_once_agree() {
    let scene = Scene::builtin();
    let s = settings(96, 54, 1, FilmMethod::Lut, Aov::Beauty);
    let (gpu_alone, cpu_alone) = (render_gpu(&scene, &s, 0.5), render_on_cpu(&scene, &s, 0.5));
    std::thread::scope(|threads| {
        let handles: Vec<_> = (0..6)
            .map(|i| {
                let (scene, s) = (&scene, &s);
                threads.spawn(move || {
                    if i % 2 == 0 {
                        render_gpu(scene, s, 0.5)
                    } else {
                        render_on_cpu(scene, s, 0.5)
                    }
                })
            })
            .collect();
        for (i, h) in handles.into_iter().enumerate() {
            let frame = h.join().unwrap();
            let alone = if i % 2 == 0 { &gpu_alone } else { &cpu_alone };
            assert!(frame == *alone, "thread {i} rendered a different frame");
        }
    });
}
