//! Load: long animations, huge scenes, sizes beyond the device, and renders from many threads.

use glam::Vec3;
use thinfilm_render::film::FilmMethod;
use thinfilm_render::prepare::{Prepared, MAX_BUBBLES, MAX_IMAGE_SIDE};
use thinfilm_render::scene::Scene;
use thinfilm_render::trace::Aov;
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
