//! The lumped model's numbers depend on the gearbox only: not on the output range, hardly on
//! the time step, and the planet phasing cancels in the dynamic model what it cancels in the
//! phenomenological one (docs/models/lumped.md: numerical settings never change the physics).

use crate::common;

use common::design;
use gearsweep::gearbox::Design;
use gearsweep::lumped::damping::Damping;
use gearsweep::lumped::newmark::{plan, run};
use gearsweep::lumped::System;
use gearsweep::spectrum::{Line, OutputRange};
use std::collections::BTreeMap;

fn range(harmonics: u32, sidebands: u32, intermod: u32) -> OutputRange {
    OutputRange::new(harmonics.into(), sidebands.into(), intermod.into()).unwrap()
}

fn lines(d: &Design, r: &OutputRange) -> BTreeMap<(u8, i32, i32, i32), Line> {
    run(d, r)
        .unwrap()
        .lines
        .into_iter()
        .map(|l| ((l.stage, l.k, l.q, l.l), l))
        .collect()
}

/// A group B stage 1 with `n` equally spaced planets that can be mounted and clear each
/// other: 56/29/114 (N = 5) and 68/23/114 (N = 7); `(Zs + Zr) / N` is an integer and
/// `Zr mod N != 0`.
fn group_b(n: u32) -> Design {
    let (zs, zp) = match n {
        5 => (56, 29),
        7 => (68, 23),
        _ => unreachable!(),
    };
    let d = design(
        "feki2017-case1",
        &[
            &format!("stage1.sun_teeth={zs}"),
            &format!("stage1.planet_teeth={zp}"),
            "stage1.ring_teeth=114",
            &format!("stage1.planets={n}"),
        ],
    );
    assert_eq!(d.stages[0].classification.group.as_str(), "B");
    assert!(d.feasibility().is_ok());
    d
}

/// The same line of the same design is identical whatever the output range asks for: the
/// damping, the step and the record come from the design (the (1, 1, 0) line of case 2
/// moved 622 -> 707 -> 727 for harmonics 1, 3, 6).
#[test]
fn a_line_does_not_depend_on_the_output_range() {
    let d = design("feki2017-case2", &[]);
    let base = lines(&d, &range(1, 2, 0));
    for h in [3, 6] {
        let wide = lines(&d, &range(h, 2, 0));
        for (key, l) in &base {
            let w = &wide[key];
            assert!(
                (w.amplitude - l.amplitude).abs() <= 1e-9 * l.amplitude.max(1e-300),
                "{key:?} at harmonics {h}: {} vs {}",
                w.amplitude,
                l.amplitude
            );
            if l.amplitude > 1e-6 * base.values().map(|x| x.amplitude).fold(0.0, f64::max) {
                assert!((w.phase_rad - l.phase_rad).abs() < 1e-9, "{key:?}");
            }
        }
    }
    let p = plan(&d, &System::new(&d)).unwrap();
    assert!(matches!(p.damping, Damping::Modal { ratio } if ratio == 0.05));
}

/// Every line the planet phasing cancels is at least 100 dB below the strongest line of its
/// stage and harmonic, at default settings: both paper cases and group B stages of 5 and 7
/// planets.
#[test]
fn cancelled_lines_are_100_db_down() {
    let r = range(3, 6, 0);
    let designs = [
        ("case1", design("feki2017-case1", &[])),
        ("case2", design("feki2017-case2", &[])),
        ("B5", group_b(5)),
        ("B7", group_b(7)),
    ];
    for (name, d) in &designs {
        let ls = lines(d, &r);
        let mut cancelled = 0;
        for stage in 1..=2u8 {
            for k in 1..=3 {
                let of: Vec<&Line> = ls
                    .values()
                    .filter(|l| l.stage == stage && l.k == k)
                    .collect();
                let top = of.iter().map(|l| l.amplitude).fold(0.0, f64::max);
                assert!(top > 0.0, "{name} stage {stage} k {k}");
                for l in of.iter().filter(|l| l.phasing < 1e-9) {
                    cancelled += 1;
                    let db = 20.0 * (l.amplitude / top).log10();
                    assert!(
                        db < -100.0,
                        "{name}: cancelled line {stage} ({}, {}, {}) at {db:.1} dB",
                        l.k,
                        l.q,
                        l.l
                    );
                }
            }
        }
        assert!(cancelled > 10, "{name}: only {cancelled} cancelled lines");
    }
}

/// Time-step convergence: the default step and one three times finer give the same strong
/// lines. Newmark is second order, so its error grows with a line's sensitivity: lines within
/// 20 dB of the strongest agree to 2e-3 (measured 7e-4 for case 2), lines within 40 dB to
/// 3e-2 (measured 1.4e-2; they are sidebands near antiresonances).
#[test]
fn strong_lines_converge_in_the_time_step() {
    let d = design("feki2017-case2", &[]);
    let r = range(3, 6, 1);
    let sys = System::new(&d);
    let dt = plan(&d, &sys).unwrap().dt;
    let coarse = lines(&d, &r);
    let fine = lines(
        &design("feki2017-case2", &[&format!("lumped.dt_s={:e}", dt / 3.0)]),
        &r,
    );
    let top = coarse.values().map(|l| l.amplitude).fold(0.0, f64::max);
    let mut compared = [0, 0];
    for (key, l) in &coarse {
        let f = fine[key].amplitude;
        let rel = (f - l.amplitude).abs() / l.amplitude;
        for (tier, (floor, tol)) in [(0.1, 2e-3), (0.01, 3e-2)].into_iter().enumerate() {
            if l.amplitude > floor * top {
                compared[tier] += 1;
                assert!(
                    rel <= tol,
                    "{key:?}: {} (default) vs {f} (dt / 3): {rel:.2e} > {tol:e}",
                    l.amplitude
                );
            }
        }
    }
    assert!(
        compared[0] >= 4 && compared[1] > compared[0],
        "{compared:?}"
    );
}

/// Modal damping gives every elastic mode exactly the ratio asked for:
/// `phi_i^T C phi_j = 2 zeta w_i delta_ij`, and the rigid rotation none. Rayleigh damping
/// anchored at two frequencies gives the ratio there: `zeta(w) = alpha / (2 w) + beta w / 2`.
#[test]
fn damping_matches_its_definition() {
    let d = design("feki2017-case1", &[]);
    let sys = System::new(&d);
    let n = sys.assembly.n;
    let p = plan(&d, &sys).unwrap();
    let c = p.damping.matrix(&sys);
    let modal = |a: &[f64], b: &[f64]| -> f64 {
        (0..n)
            .map(|i| a[i] * (0..n).map(|j| c[i * n + j] * b[j]).sum::<f64>())
            .sum()
    };
    let scale =
        sys.modes.iter().map(|m| m.frequency_hz).fold(0.0, f64::max) * std::f64::consts::TAU * 0.1;
    for (i, mi) in sys.modes.iter().enumerate() {
        for mj in sys.modes.iter().skip(i) {
            let got = modal(&mi.shape, &mj.shape);
            let want = if std::ptr::eq(mi, mj) {
                2.0 * 0.05 * std::f64::consts::TAU * mi.frequency_hz
            } else {
                0.0
            };
            assert!((got - want).abs() < 1e-9 * scale, "{got} vs {want}");
        }
    }
    let r = design(
        "feki2017-case1",
        &[
            "lumped.damping=\"rayleigh\"",
            "lumped.rayleigh_hz=[100, 2000]",
        ],
    );
    let Damping::Rayleigh(ray) = plan(&r, &System::new(&r)).unwrap().damping else {
        panic!("rayleigh asked for");
    };
    for f in [100.0, 2000.0] {
        let w = std::f64::consts::TAU * f;
        let zeta = ray.alpha / (2.0 * w) + ray.beta * w / 2.0;
        assert!((zeta - 0.05).abs() < 1e-12, "{f} Hz: {zeta}");
    }
}
