//! Time of a whole LUT bake against the plain 1 nm point sum of the same size:
//! `cargo bench -p thinfilm-bake --bench bake` (`thinfilm-bake bake-times` prints more sizes, and
//! with `--numpy` the same sum in numpy, `point_sum.py` beside this file).
//! The parts that the bake's cost model weighs (`transform::lut_rows`), on one core:
//! `RAYON_NUM_THREADS=1 cargo bench -p thinfilm-bake --bench bake -- parts`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use thinfilm_bake::bake;
use thinfilm_bake::lut::LutSpec;
use thinfilm_bake::spectral::DirectSum;
use thinfilm_bake::transform::{Harmonics, SpectralTransform};

fn bake_time(c: &mut Criterion) {
    let mut group = c.benchmark_group("bake");
    // A point sum of the default size takes seconds: ten samples are enough to compare.
    group.sample_size(10);
    for (width, height) in [(256, 64), (1024, 256)] {
        let spec = LutSpec { width, height, ..LutSpec::soap_default() };
        let size = format!("{width}x{height}");
        group.bench_with_input(BenchmarkId::new("transform", &size), &spec, |b, spec| {
            b.iter(|| bake::bake(black_box(spec), &|_| {}))
        });
        group.bench_with_input(BenchmarkId::new("plain 1 nm point sum", &size), &spec, |b, spec| {
            b.iter(|| bake::bake_point_sum(black_box(spec)))
        });
    }
    group.finish();
}

/// Each part per unit (criterion's throughput): a sample of the transform's table, a harmonic of
/// a texel (s and p counted apart), a texel of a directly summed row, and a texel summed on its own.
fn bake_parts(c: &mut Criterion) {
    let mut group = c.benchmark_group("parts");
    group.sample_size(10);
    let spec = LutSpec::soap_default();
    let spectrum = bake::spectrum_for(&spec);
    let samples = 2000;
    let transform = SpectralTransform::new(&spectrum, 217.0 * samples as f64, None);
    group.throughput(Throughput::Elements(samples));
    group.bench_function("table sample", |b| {
        b.iter(|| SpectralTransform::new(&spectrum, black_box(transform.u_max()), None))
    });
    // Texels at an angle the transform serves, every 8th column.
    let film = spec.stack.at(0.3);
    let harmonics = Harmonics::of(&film).expect("a propagating film");
    let texels: Vec<f64> = (1..spec.width).step_by(8).map(|i| spec.thickness_at(i)).collect();
    let count = |h: &Harmonics, d: f64| h.count_at(h.phase_per_nm * d, None).expect("within the series");
    let total: usize = texels.iter().map(|&d| count(&harmonics.s, d) + count(&harmonics.p, d)).sum();
    group.throughput(Throughput::Elements(total as u64));
    group.bench_function("harmonic", |b| {
        b.iter(|| {
            texels
                .iter()
                .filter_map(|&d| transform.film_rgb_polarised(&harmonics, black_box(d)))
                .map(|c| c.s.x)
                .sum::<f64>()
        })
    });
    // A row the direct sum serves.
    let cos = 0.01;
    group.throughput(Throughput::Elements(spec.width as u64));
    group.bench_function("direct texel", |b| {
        b.iter(|| bake::bake_row(&spec, &spectrum, black_box(cos), spec.width))
    });
    let film = spec.stack.at(cos);
    let sum = DirectSum::new(&spectrum);
    let lone: Vec<f64> = (0..spec.width).step_by(16).map(|i| spec.thickness_at(i)).collect();
    group.throughput(Throughput::Elements(lone.len() as u64));
    group.bench_function("lone texel", |b| {
        b.iter(|| lone.iter().map(|&d| sum.film_rgb_polarised_at(&film, black_box(d)).s.x).sum::<f64>())
    });
    group.finish();
}

criterion_group!(benches, bake_time, bake_parts);
criterion_main!(benches);
