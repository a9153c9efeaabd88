//! One whole lumped job of the paper's case 1 on one core, by each method: harmonic balance
//! (the default) and Newmark at its default step, so that their ratio comes from one run.
//! Target (issue 13): harmonic balance at least 30x faster than Newmark.

use criterion::{criterion_group, criterion_main, Criterion};
use gearsweep::gearbox::{load, Source};
use gearsweep::lumped::{harmonic, newmark};
use gearsweep::spectrum::OutputRange;
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let range = OutputRange::default();
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = load(&Source::Preset(preset.into()), &[]).unwrap();
        let mut g = c.benchmark_group(format!("lumped-job/{preset}"));
        g.sample_size(20);
        g.measurement_time(Duration::from_secs(4));
        g.bench_function("harmonic-balance", |b| {
            b.iter(|| harmonic::run(black_box(&d), &range).unwrap())
        });
        g.sample_size(10);
        g.measurement_time(Duration::from_secs(12));
        g.bench_function("newmark", |b| {
            b.iter(|| newmark::run(black_box(&d), &range).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
