//! The cross-stage lines `(stage S, k = 0, q, l > 0)`: the other stage's mesh order `l` seen
//! through stage `S`'s ring forces and window, at `q fc_S + l fm'` (docs/models/sensor.md).
//! Checked against independent answers: the kinematic frequencies and the closed-form row
//! counts, the planet phasing summed here, Newmark's FFT bins extrapolated to a zero step
//! (stored, `tests/data/newmark/feki2017-case1-cross-stage.csv`), the FFT of the harmonic
//! balance's own steady-state signal, the magnitudes issue 29 measured, and for the
//! phenomenological model the FFT of its synthesized signal (whose `k = 0` terms are zero).

use crate::common::{self, reference};

use common::design;
use gearsweep::gearbox::Design;
use gearsweep::lumped::harmonic::{self, HbSettings, Reading};
use gearsweep::lumped::newmark::{self, plan};
use gearsweep::lumped::System;
use gearsweep::phenomenological::Model;
use gearsweep::spectrum::{Line, OutputRange};
use rustfft::num_complex::Complex64;

fn phasor(l: &Line) -> Complex64 {
    Complex64::from_polar(l.amplitude, l.phase_rad)
}

/// `|sum_i W_i e^{-j [q psi_i + l Zr' psi'_i]}| / sum W_i` from the design's spacing, loads
/// and the other stage's ring teeth (`psi'` its planets' angles when `paired`, else 0).
fn phasing(d: &Design, stage: usize, q: i64, l: i64, paired: bool) -> f64 {
    let s = &d.stages[stage];
    let o = &d.stages[1 - stage];
    let mut sum = Complex64::new(0.0, 0.0);
    for (i, (&psi, &w)) in s.spacing_deg.iter().zip(&s.load_share).enumerate() {
        let psi2 = if paired { o.spacing_deg[i] } else { 0.0 };
        let deg = q as f64 * psi + (l * i64::from(o.ring_teeth)) as f64 * psi2;
        sum += w * Complex64::from_polar(1.0, -deg.to_radians());
    }
    sum.norm() / s.load_share.iter().sum::<f64>()
}

/// Every lumped cross-stage line of case 1 and case 2 (both methods' list) is listed once,
/// `l = 1..=L` only, at `|q fc_S + l fm'|` of the design's own frequencies (to 1e-12), with
/// the stage's planet phasing of order `q` and the other stage's `l` (stage 1: stage 2's
/// angles, paired, as the list pairs equal planet counts; stage 2: none, the stage-1 orders
/// come through one shaft); the rows are `2 (2S + 1) (H (2I + 1) + I)` in all, the `k = 0`
/// ones first in each stage. The phenomenological list has them on stage 1 only.
#[test]
fn cross_stage_lines_are_listed_once_at_their_kinematic_frequencies() {
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = design(preset, &[]);
        for range in [OutputRange::default(), OutputRange::new(2, 4, 1).unwrap()] {
            let (h, s, i) = (
                range.harmonics as usize,
                range.sidebands as usize,
                range.intermod as usize,
            );
            let hb = harmonic::run(&d, &range).unwrap();
            let lines = &hb.lines;
            assert_eq!(
                lines.len(),
                2 * (2 * s + 1) * (h * (2 * i + 1) + i),
                "{preset}"
            );
            assert_eq!(lines.len(), range.lumped_line_count(2));
            let mut seen = std::collections::HashSet::new();
            for st in [1u8, 2] {
                let own: Vec<&Line> = lines.iter().filter(|l| l.stage == st).collect();
                let cross: Vec<&Line> = own.iter().copied().filter(|l| l.k == 0).collect();
                assert_eq!(cross.len(), (2 * s + 1) * i, "{preset} stage {st}");
                // First in the stage.
                assert!(own[..cross.len()].iter().all(|l| l.k == 0));
                let (me, other) = (&d.stages[st as usize - 1], &d.stages[2 - st as usize]);
                for l in cross {
                    assert!(l.l >= 1 && l.l as usize <= i && l.q.unsigned_abs() as usize <= s);
                    assert!(seen.insert((l.stage, l.q, l.l)), "{l:?} twice");
                    let f = f64::from(l.q) * me.carrier_hz + f64::from(l.l) * other.mesh_hz;
                    assert!(
                        (l.freq_hz - f.abs()).abs() <= 1e-12 * f.abs(),
                        "{preset} {l:?}: want {f}"
                    );
                    let p = phasing(&d, st as usize - 1, l.q.into(), l.l.into(), st == 1);
                    assert!((l.phasing - p).abs() < 1e-12, "{l:?}: phasing {p}");
                }
            }
            // The phenomenological list: stage 1's cross-stage lines only.
            let m = Model::new(&d, &range);
            let all = m.spectrum(true);
            assert_eq!(
                all.len(),
                h * (2 * s + 1) * (2 * i + 1) + (2 * s + 1) * i + h * (2 * s + 1)
            );
            assert_eq!(all.len(), range.line_count(2));
            assert_eq!(
                all.iter().filter(|l| l.k == 0 && l.stage == 1).count(),
                (2 * s + 1) * i
            );
            assert!(all.iter().all(|l| l.k != 0 || l.stage == 1));
        }
    }
}

/// Issue 29's measurement of case 1: the stage-2 ring forces carry about 17 N at
/// `fm1 +- 3 fc2` (stage 2's strongest own line is 33 N) and stage 1 about 1.7 N at
/// `fm2 +- 3 fc1`. Each within 10 % of the issue's figure, both sidebands alike (equal
/// planets, equal loads), and the strongest stage-2 mesh line near 33 N.
#[test]
fn case_1_cross_stage_lines_have_the_magnitudes_the_issue_measured() {
    let d = design("feki2017-case1", &[]);
    let hb = harmonic::run(&d, &OutputRange::default()).unwrap();
    let find = |st: u8, q: i32| {
        hb.lines
            .iter()
            .find(|l| (l.stage, l.k, l.q, l.l, l.r) == (st, 0, q, 1, 0))
            .unwrap()
            .amplitude
    };
    let own2 = hb
        .lines
        .iter()
        .filter(|l| l.stage == 2 && l.k >= 1 && l.l == 0)
        .map(|l| l.amplitude)
        .fold(0.0, f64::max);
    let (a, b, c, e) = (find(2, 3), find(2, -3), find(1, 3), find(1, -3));
    println!(
        "case 1: stage 2 at fm1 +- 3 fc2: {a:.4} N, {b:.4} N (stage 2's strongest own line \
         {own2:.2} N); stage 1 at fm2 +- 3 fc1: {c:.4} N, {e:.4} N; stage 2 at fm1: {:.4} N",
        find(2, 0)
    );
    assert!((a - 17.0).abs() < 1.7 && (b - 17.0).abs() < 1.7, "{a} {b}");
    assert!((c - 1.7).abs() < 0.17 && (e - 1.7).abs() < 0.17, "{c} {e}");
    assert!((a - b).abs() < 1e-9 * a && (c - e).abs() < 1e-9 * c);
    assert!((own2 - 33.0).abs() < 3.3, "{own2}");
}

/// The Newmark lines of case 1 at `1 / divide` of the default step, three times the
/// default transient.
fn newmark_case1(divide: f64) -> Vec<Line> {
    let d = design("feki2017-case1", &[]);
    let sys = System::new(&d);
    let p = plan(&d, &sys).unwrap();
    let dt = format!("lumped.dt_s={:e}", p.dt / divide);
    let tr = format!(
        "lumped.transient_s={:e}",
        3.0 * p.transient_steps as f64 * p.dt
    );
    newmark::run(
        &design("feki2017-case1", &[&dt, &tr]),
        &OutputRange::default(),
    )
    .unwrap()
    .lines
}

fn cross(lines: &[Line]) -> Vec<Line> {
    lines.iter().filter(|l| l.k == 0).copied().collect()
}

/// Case 1's cross-stage lines by harmonic balance against Newmark's FFT bins extrapolated to
/// a zero step (Richardson from a half and a quarter of the default step, stored): read by
/// bin as Newmark reads, every `k = 0` line within 60 dB of the strongest `k = 0` line
/// agrees to 1e-5 in amplitude and phase, and every one to 1e-8 of the strongest line of the
/// table; read by label (the default), the same wherever no other label of the stage shares
/// the frequency (stage 1 everywhere; the stage-2 line `(0, 0, l)` at `l fm1` shares it with
/// nothing of stage 2 either, its partner there is stage 1's mesh line).
#[test]
fn harmonic_balance_cross_stage_lines_match_newmark() {
    let d = design("feki2017-case1", &[]);
    let r = OutputRange::default();
    let by_bin = HbSettings {
        reading: Reading::Bin,
        ..HbSettings::default()
    };
    let label = harmonic::run(&d, &r).unwrap();
    let bins = harmonic::run_with(&d, &r, &by_bin).unwrap();
    let top_all = label.lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let stored = reference::load("feki2017-case1-cross-stage");
    let rich = stored.extrapolated();
    let plain = stored.quarter.clone();
    for (name, hb) in [("label", cross(&label.lines)), ("bin", cross(&bins.lines))] {
        assert_eq!(hb.len(), rich.len());
        let top = rich.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        for (refname, reference) in [("newmark dt/4", &plain), ("richardson", &rich)] {
            let (mut rel, mut abs, mut n) = (0.0f64, 0.0f64, 0);
            for (a, b) in hb.iter().zip(reference.iter()) {
                assert_eq!((a.stage, a.k, a.q, a.l, a.r), (b.stage, b.k, b.q, b.l, b.r));
                assert!((a.freq_hz - b.freq_hz).abs() <= 1e-9 * b.freq_hz);
                assert_eq!(a.phasing, b.phasing);
                let e = (phasor(a) - phasor(b)).norm();
                abs = abs.max(e / top_all);
                if b.amplitude >= 1e-3 * top {
                    rel = rel.max(e / b.amplitude);
                    n += 1;
                }
            }
            println!(
                "case 1 cross-stage lines, HB by {name} against {refname}: {n} lines within 60 dB \
                 of the strongest k = 0 line ({top:.3} N): rel {rel:.2e}; all {}: {abs:.2e} of the \
                 strongest line",
                hb.len()
            );
            if refname == "richardson" {
                assert!(n >= 10, "{n}");
                assert!(rel < 1e-5, "{name}: {rel:e}");
                assert!(abs < 1e-8, "{name}: {abs:e}");
            }
        }
    }
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 30 s)"]
fn regenerate_newmark_reference_case1_cross_stage() {
    let (half, quarter) = std::thread::scope(|s| {
        let half = s.spawn(|| newmark_case1(2.0));
        let quarter = newmark_case1(4.0);
        (half.join().unwrap(), quarter)
    });
    reference::check_regenerated(
        "feki2017-case1-cross-stage",
        "the paper's case 1, its cross-stage lines k = 0 only",
        &cross(&half),
        &cross(&quarter),
    );
}

/// The harmonic balance's steady-state sensor signal of case 1 (both stages, every lattice
/// term through each planet's window, sampled in time) over one exact period `1 / f0`: its
/// FFT at each cross-stage line's frequency is the sum of every row of both stages at that
/// frequency in a table wide enough to list every term that meets there (`l = -40..=40`), to
/// 1e-9 of the strongest line. Where the default table lists the line alone, the line itself
/// (read by label, the default) is within 1e-7 of the FFT: what it leaves out are the other
/// stage's terms of high order (the grids meet: `fc1 = 13/3 fc2`, `fm1 = 650 fc2`,
/// `fm2 = 90 fc2`), e.g. the stage-1 row `(2, 3, -29)` on stage 2's `(0, -3, 2)` at 263.40
/// Hz, 1.8e-8 of the strongest line. The mesh lines `k >= 1` alone in the default table show
/// the same (printed: stage 1 up to 1.6e-6, stage 2 `l != 0` 3.9e-8, `l = 0` 3e-10). The
/// stage-2 lines `(0, 0, l)` sit on stage 1's mesh harmonics `l fm1`.
#[test]
fn the_steady_state_signal_s_fft_holds_the_cross_stage_lines() {
    let d = design("feki2017-case1", &[]);
    let r = OutputRange::default();
    let st = harmonic::steady_state(&d, &r).unwrap();
    let lines = &st.outcome.lines;
    let wide = harmonic::run(&d, &OutputRange::new(3, 6, 40).unwrap()).unwrap();
    let f0 = Model::new(&d, &r).grid().base_hz;
    let top = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let fmax = lines.iter().map(|l| l.freq_hz).fold(0.0, f64::max);
    // Far above the lattice's highest order (K1 fm1), so the window's tail aliases below 1e-12
    // (2^17 to 2^20 samples give the same bins).
    let m = ((16.0 * fmax / f0) as usize).next_power_of_two();
    let x = st.sensor(&d, m as f64 * f0, m);
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(m)
        .process(&mut buf);
    let at = |table: &[Line], f: f64| -> (Complex64, usize) {
        let rows: Vec<&Line> = table
            .iter()
            .filter(|o| (o.freq_hz - f).abs() <= 1e-9 * f)
            .collect();
        (rows.iter().map(|o| phasor(o)).sum(), rows.len())
    };
    // Worst |FFT - line| / top per kind for lines alone in the default table: cross-stage,
    // stage-1 mesh, stage-2 mesh l != 0, stage-2 mesh l = 0; and the cross-stage lines'
    // frequencies against the wide table's sum.
    let mut worst = [0.0f64; 4];
    let (mut summed, mut n, mut shared) = (0.0f64, 0, 0);
    for l in lines {
        let bin = (l.freq_hz / f0).round() as usize;
        let measured = 2.0 * buf[bin] / m as f64;
        if l.k == 0 {
            let (sum, rows) = at(&wide.lines, l.freq_hz);
            assert!(rows >= 1);
            summed = summed.max((measured - sum).norm() / top);
        }
        if at(lines, l.freq_hz).1 > 1 {
            shared += usize::from(l.k == 0);
            continue;
        }
        let kind = match (l.k, l.stage, l.l) {
            (0, _, _) => 0,
            (_, 1, _) => 1,
            (_, _, 0) => 3,
            _ => 2,
        };
        worst[kind] = worst[kind].max((measured - phasor(l)).norm() / top);
        n += usize::from(kind == 0);
    }
    println!(
        "case 1 steady-state signal, {m} samples a period: at the 78 cross-stage lines' \
         frequencies against the sum of the wide table's rows there {summed:.1e} of the \
         strongest line; {n} cross-stage lines alone in the default table ({shared} share \
         their frequency): against the line {:.1e}; the mesh lines alone: stage 1 {:.1e}, \
         stage 2 l != 0 {:.1e}, stage 2 l = 0 {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(summed < 1e-9, "{summed:e}");
    assert!(n >= 60, "{n}");
    assert!(worst[0] < 1e-7, "{:e}", worst[0]);
}

/// The phenomenological model's cross-stage lines are zero by construction (stage 1's
/// signal `W a_1 v_1 u_2` has `beta_0 = 0`, the zero-mean vibration; stage 2's `W a_2 v_2`
/// has no stage-1 order): written as exact zeros with `keep_cancelled` and left out
/// otherwise, as the window's zeros are. The synthesized time signal agrees: the synthesis
/// tests (`phenomenological::analytic_spectrum_matches_synthesized_signal_*`) check every line
/// of `spectrum(true)`, these included, against the FFT of the signal sampled in time, which
/// holds at each cross-stage frequency what the model's other terms put there and nothing more
/// (1e-9 of the strongest line).
#[test]
fn phenomenological_cross_stage_lines_are_zero_by_construction() {
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = design(preset, &[]);
        let r = OutputRange::default();
        let m = Model::new(&d, &r);
        let kept = m.spectrum(true);
        let zeros: Vec<&Line> = kept.iter().filter(|l| l.k == 0).collect();
        assert_eq!(zeros.len(), 13 * 3);
        assert!(zeros.iter().all(|l| l.amplitude == 0.0 && l.stage == 1));
        for l in &zeros {
            let t = m.term(1, 0, l.q.into(), l.l.into(), 0);
            assert_eq!(t, Complex64::new(0.0, 0.0));
        }
        assert!(m.spectrum(false).iter().all(|l| l.k != 0));
    }
}
