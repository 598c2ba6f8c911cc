//! Time of a whole LUT bake against the plain 1 nm point sum of the same size:
//! `cargo bench -p thinfilm-bake --bench bake` (`thinfilm-bake bake-times` prints more sizes).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use thinfilm_bake::bake;
use thinfilm_bake::lut::LutSpec;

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

criterion_group!(benches, bake_time);
criterion_main!(benches);
