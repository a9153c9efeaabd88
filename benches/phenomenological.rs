//! One two-stage design's analytic spectrum (default output range: harmonics 3, sidebands 6,
//! intermod 3). Target: under 20 us per design on one core.
//!
//! `model`: building the model (tables of planet phasors, window and mesh coefficients) plus
//! the line list, from a validated design; `lines`: the line list alone.

use criterion::{criterion_group, criterion_main, Criterion};
use gearsweep::gearbox::{load, Source};
use gearsweep::phenomenological::Model;
use gearsweep::spectrum::OutputRange;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let range = OutputRange::default();
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let design = load(&Source::Preset(preset.into()), &[]).unwrap();
        let mut out = Vec::with_capacity(range.line_count(2));
        c.bench_function(&format!("phenomenological/{preset}/model+lines"), |b| {
            b.iter(|| {
                out.clear();
                let m = Model::new(black_box(&design), &range);
                m.spectrum_into(false, &mut out);
                black_box(out.len())
            })
        });
        let m = Model::new(&design, &range);
        c.bench_function(&format!("phenomenological/{preset}/lines"), |b| {
            b.iter(|| {
                out.clear();
                black_box(&m).spectrum_into(false, &mut out);
                black_box(out.len())
            })
        });
    }
    c.bench_function(
        "phenomenological/feki2017-case1/validate+model+lines",
        |b| {
            let gb = gearsweep::gearbox::preset("feki2017-case1").unwrap();
            let mut out = Vec::new();
            b.iter(|| {
                out.clear();
                let d = black_box(&gb).validate().unwrap();
                Model::new(&d, &range).spectrum_into(false, &mut out);
                black_box(out.len())
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
