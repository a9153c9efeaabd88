//! Time per Newmark step of the 72-DOF case-1 model on one core: the fast integrator (one
//! factorisation, rank-one mesh updates) beside the plain one (dense refactorisation every
//! step). Targets: fast at most 5 us per step and at least 20x the plain one.

use criterion::{criterion_group, criterion_main, Criterion};
use gearsweep::gearbox::{load, Source};
use gearsweep::lumped::damping::RayleighDamping;
use gearsweep::lumped::newmark::{static_solution, Fast, NewmarkConfig, Plain, State};
use gearsweep::lumped::System;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let d = load(&Source::Preset("feki2017-case1".into()), &[]).unwrap();
    let sys = System::new(&d);
    let asm = &sys.assembly;
    let rayleigh = RayleighDamping {
        alpha: 9.0,
        beta: 1.8e-5,
    };
    let damping = rayleigh.matrix(asm, &asm.k_mean());
    let config = NewmarkConfig::average_acceleration(1.263e-4);
    let q0 = static_solution(asm, 0.0, sys.rigid_mode()).unwrap();
    let start = State::at_rest(q0);
    let mut fast = Fast::new(asm, rayleigh, config).unwrap();
    let mut s = start.clone();
    c.bench_function("newmark/case1-72dof/fast-step", |b| {
        b.iter(|| {
            fast.step(black_box(&mut s)).unwrap();
        })
    });
    let mut plain = Plain::new(asm, damping, config);
    let mut s = start;
    c.bench_function("newmark/case1-72dof/plain-step", |b| {
        b.iter(|| {
            plain.step(black_box(&mut s)).unwrap();
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
