//! CPU cost of one film evaluation for each method: `cargo bench -p thinfilm-bake`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use thinfilm_bake::belcour::belcour_rgb;
use thinfilm_bake::lut::LutSpec;
use thinfilm_bake::method::FilmMethod;
use thinfilm_bake::{bake, FilmStack, Illuminant};

fn film_eval(c: &mut Criterion) {
    let mut group = c.benchmark_group("film evaluation");
    let points: Vec<(f32, f32)> = (0..256)
        .map(|i| (((i as f64 * 0.618).fract() * 2000.0) as f32, ((i as f64 * 0.414).fract()) as f32))
        .collect();
    // Reported per evaluation: each iteration evaluates every point once.
    group.throughput(Throughput::Elements(points.len() as u64));
    let lut = bake::bake(&LutSpec::soap_default(), &|_| {});
    group.bench_function("lut 1024x256 half (default)", |b| {
        b.iter(|| points.iter().map(|&(d, cos)| lut.sample(black_box(d), black_box(cos)).s[0]).sum::<f32>())
    });
    group.bench_function("belcour", |b| {
        b.iter(|| {
            points
                .iter()
                .map(|&(d, cos)| belcour_rgb(&FilmStack::SOAP_BUBBLE, black_box(d as f64), cos as f64).x)
                .sum::<f64>()
        })
    });
    for method in [
        FilmMethod::Rgb3,
        FilmMethod::Spectral(Some(8)),
        FilmMethod::Spectral(Some(16)),
        FilmMethod::Spectral(Some(32)),
        FilmMethod::Spectral(Some(81)),
        FilmMethod::Spectral(None),
    ] {
        let spectrum = method.spectrum(Illuminant::D65).expect("a summed method");
        group.bench_with_input(BenchmarkId::from_parameter(method.name()), &spectrum, |b, spectrum| {
            b.iter(|| {
                points
                    .iter()
                    .map(|&(d, cos)| {
                        spectrum.film_rgb(&FilmStack::SOAP_BUBBLE, black_box(d as f64), cos as f64).x
                    })
                    .sum::<f64>()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, film_eval);
criterion_main!(benches);
