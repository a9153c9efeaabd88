//! The harmonic-balance steady state of the lumped model ([`gearsweep::lumped::harmonic`])
//! against independent answers: a Mathieu oscillator integrated by RK4, the Newmark job at
//! finer steps (with Richardson extrapolation), the planet phasing's cancellations, and a
//! parametric instability confirmed by integration.

use crate::common::{self, reference};

use common::{design, GROUP_C_UNEQUAL, GROUP_D_UNEQUAL};
use gearsweep::gearbox::Design;
use gearsweep::lumped::assembly::{Contact, MeshKind};
use gearsweep::lumped::damping::{Damping, RayleighDamping};
use gearsweep::lumped::harmonic::{self, HbError, HbSettings, Lattice, Reading};
use gearsweep::lumped::newmark::{self, plan};
use gearsweep::lumped::{Assembly, Family, Mode, System};
use gearsweep::mesh::{HelicalMesh, MeshStiffness};
use gearsweep::spectrum::{Line, OutputRange};
use rustfft::num_complex::Complex64;
use std::f64::consts::TAU;

/// `m x'' + c x' + (ks + kc k(t)) x = f`, `k(t) = 1 + 2 c1 cos(2 pi (fm t - lag))` (one
/// stiffness harmonic of a spur mesh of profile ratio `profile`), as a one-DOF assembly with
/// its one mode.
struct Mathieu {
    m: f64,
    c: f64,
    ks: f64,
    kc: f64,
    fm: f64,
    lag: f64,
    f: f64,
    wave: MeshStiffness,
}

impl Mathieu {
    fn new(profile: f64, fm: f64) -> Self {
        Mathieu {
            m: 2.0,
            c: 2.0 * 0.05 * 2.0 * TAU * 10.0,
            ks: 0.3 * 2.0 * (TAU * 10.0).powi(2),
            kc: 0.7 * 2.0 * (TAU * 10.0).powi(2),
            fm,
            lag: 0.137,
            f: 5.0,
            wave: MeshStiffness::new(
                HelicalMesh {
                    profile,
                    overlap: 0.0,
                },
                1,
            ),
        }
    }

    fn stiffness(&self, t: f64) -> f64 {
        self.ks + self.kc * self.wave.eval(self.fm * t - self.lag)
    }

    fn assembly(&self) -> (Assembly, Vec<Mode>, Damping) {
        let mut w = [0.0; 12];
        w[0] = 1.0;
        let asm = Assembly {
            n: 1,
            bodies: vec![],
            mass: vec![self.m],
            k_static: vec![self.ks],
            contacts: vec![Contact {
                stage: 0,
                planet: 0,
                kind: MeshKind::Ring,
                dofs: [0; 12],
                w,
                k_mean: self.kc,
                lag: self.lag,
                mesh_hz: self.fm,
                waveform: self.wave.clone(),
                fault: None,
            }],
            twists: vec![],
            force: vec![self.f],
        };
        let mode = Mode {
            frequency_hz: ((self.ks + self.kc) / self.m).sqrt() / TAU,
            family: Family::Mixed,
            shape: vec![1.0 / self.m.sqrt()],
            stage_energy: vec![1.0],
        };
        let damping = Damping::Rayleigh(RayleighDamping {
            alpha: self.c / self.m,
            beta: 0.0,
        });
        (asm, vec![mode], damping)
    }

    /// RK4 from rest over `periods` stiffness periods, `steps` per period; then the Fourier
    /// coefficients `X_h` (`x = sum X_h e^{j 2 pi h fm t}`) of the last period (trapezoid
    /// rule: spectral for a periodic signal), and `|x|` growth between the last two periods.
    fn rk4(&self, periods: usize, steps: usize, harmonics: i64) -> (Vec<Complex64>, f64) {
        let h = 1.0 / (self.fm * steps as f64);
        let acc = |t: f64, x: f64, v: f64| (self.f - self.c * v - self.stiffness(t) * x) / self.m;
        let (mut x, mut v) = (0.0_f64, 0.0_f64);
        let mut coef = vec![Complex64::new(0.0, 0.0); (2 * harmonics + 1) as usize];
        let (mut prev_max, mut last_max) = (0.0_f64, 0.0_f64);
        for p in 0..periods {
            for s in 0..steps {
                let t = (p * steps + s) as f64 * h;
                if p == periods - 1 {
                    for (i, c) in coef.iter_mut().enumerate() {
                        let hh = i as i64 - harmonics;
                        *c += x * Complex64::from_polar(
                            1.0,
                            -TAU * hh as f64 * s as f64 / steps as f64,
                        );
                    }
                }
                if p == periods - 2 {
                    prev_max = prev_max.max(x.abs());
                }
                if p == periods - 1 {
                    last_max = last_max.max(x.abs());
                }
                let k1x = v;
                let k1v = acc(t, x, v);
                let k2x = v + 0.5 * h * k1v;
                let k2v = acc(t + 0.5 * h, x + 0.5 * h * k1x, v + 0.5 * h * k1v);
                let k3x = v + 0.5 * h * k2v;
                let k3v = acc(t + 0.5 * h, x + 0.5 * h * k2x, v + 0.5 * h * k2v);
                let k4x = v + h * k3v;
                let k4v = acc(t + h, x + h * k3x, v + h * k3v);
                x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            }
        }
        // The record starts at t = (periods - 1) / fm, a whole number of periods: no shift.
        for c in &mut coef {
            *c /= steps as f64;
        }
        (coef, last_max / prev_max)
    }
}

#[test]
fn a_mathieu_oscillator_matches_rk4_to_1e_8() {
    // fn = 10 Hz, fm = 7 Hz, k(t) varies by +-(2 * 0.7 * 0.109) = 15 %.
    let sys = Mathieu::new(0.9, 7.0);
    let (asm, modes, damping) = sys.assembly();
    let s = HbSettings::default();
    let hb =
        harmonic::solve_contacts(&asm, &modes, &damping, [sys.fm, 0.0], [24, 0], None, &s).unwrap();
    // Transient: zeta w t = 0.05 * 62.8 * 14 = 44 decay times (e^-44 = 8e-20).
    let periods = (14.0 * sys.fm) as usize;
    let (x, _) = sys.rk4(periods, 4000, 4);
    for h in 0..=4_i64 {
        let a = hb.get(0, h, 0);
        let b = x[(h + 4) as usize];
        let rel = (a - b).norm() / b.norm();
        println!("harmonic {h}: HB {a:.12e}  RK4 {b:.12e}  rel {rel:.2e}");
        assert!(rel < 1e-8, "harmonic {h}: {a} vs {b} ({rel:e})");
    }
    // The parametric terms matter: the first harmonic is 7 % of the mean deflection.
    assert!(hb.get(0, 1, 0).norm() > 0.01 * hb.get(0, 0, 0).norm());
}

#[test]
fn a_mathieu_oscillator_in_its_principal_instability_tongue_is_flagged() {
    // fm = 2 fn with a 52 % fluctuation: inside the first tongue (growth confirmed by RK4).
    let fn_hz = ((0.3 + 0.7_f64) * (TAU * 10.0).powi(2)).sqrt() / TAU;
    let sys = Mathieu::new(0.7, 2.0 * fn_hz);
    let (asm, modes, damping) = sys.assembly();
    let (margin, stage, h, f1, f2) =
        harmonic::parametric_margin(&asm, &modes, &damping, [sys.fm, 0.0]);
    let (_, growth) = sys.rk4(400, 400, 1);
    println!("margin {margin:.3} (stage {stage}, h {h}, {f1:.2} + {f2:.2} Hz); RK4 growth per period {growth:.3}");
    assert!(margin < 1.0, "{margin}");
    assert!(growth > 1.01, "RK4 does not grow: {growth}");
    // Well away from the tongue the margin is large and RK4 settles.
    let calm = Mathieu::new(0.7, 1.3 * fn_hz);
    let (asm, modes, damping) = calm.assembly();
    let (margin, ..) = harmonic::parametric_margin(&asm, &modes, &damping, [calm.fm, 0.0]);
    let (_, growth) = calm.rk4(400, 400, 1);
    assert!(margin > 1.5 && growth < 1.0 + 1e-9, "{margin} {growth}");
}

/// A preset's design with a near-principal parametric resonance of the lumped model: the
/// input speed set so that the stage-1 mesh frequency is twice the elastic mode with the
/// strongest stage-1 parametric coupling, and the mesh made spur (a deep fluctuation).
#[test]
fn a_gearbox_driven_into_a_parametric_resonance_is_an_error() {
    let base = design(
        "feki2017-case1",
        &["stage1.helix_deg=0", "stage2.helix_deg=0"],
    );
    let sys = System::new(&base);
    let damping = plan(&base, &sys).unwrap().damping;
    // Scan the speed: the first-order margin at each (cheap: no solve).
    let fm0 = base.stages[0].mesh_hz;
    let mut worst = (f64::INFINITY, 1.0);
    for i in 0..400 {
        let scale = 0.2 + 4.8 * i as f64 / 400.0;
        let fm = [fm0 * scale, base.stages[1].mesh_hz * scale];
        let (m, ..) = harmonic::parametric_margin(&sys.assembly, &sys.modes, &damping, fm);
        if m < worst.0 {
            worst = (m, scale);
        }
    }
    println!("smallest margin {:.3} at speed x {:.3}", worst.0, worst.1);
    assert!(worst.0 < 1.0, "no tongue found: {}", worst.0);
    let speed = base.input_speed_hz * worst.1;
    let d = design(
        "feki2017-case1",
        &[
            "stage1.helix_deg=0",
            "stage2.helix_deg=0",
            &format!("input_speed_hz={speed}"),
        ],
    );
    match harmonic::run(&d, &OutputRange::default()) {
        Err(e @ HbError::Unstable { .. }) => println!("{e}"),
        other => panic!("expected an instability, got {other:?}"),
    }
}

/// The default settings, lines read by FFT bin as Newmark's record is.
fn by_bin() -> HbSettings {
    HbSettings {
        reading: Reading::Bin,
        ..HbSettings::default()
    }
}

fn phasor(l: &Line) -> Complex64 {
    Complex64::from_polar(l.amplitude, l.phase_rad)
}

/// The Newmark lines at `1 / divide` of the default step with `transient` times the default
/// transient.
fn newmark(d: &Design, preset: &str, sets: &[&str], divide: f64, transient: f64) -> Vec<Line> {
    let sys = System::new(d);
    let p = plan(d, &sys).unwrap();
    let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    all.push(format!("lumped.dt_s={:e}", p.dt / divide));
    all.push(format!(
        "lumped.transient_s={:e}",
        transient * p.transient_steps as f64 * p.dt
    ));
    let refs: Vec<&str> = all.iter().map(String::as_str).collect();
    newmark::run(&design(preset, &refs), &OutputRange::default())
        .unwrap()
        .lines
}

/// Case 1 without its second stage, group D planets with unequal loads, with `extra`
/// overrides.
fn one_stage_group_d(extra: &[String]) -> Design {
    let mut gb = common::gearbox("feki2017-case1");
    gb.stage2 = None;
    let mut sets: Vec<String> = vec![
        "stage1.spacing_deg=[0.0, 110.0, 235.0]".into(),
        "stage1.load_share=[1.0, 0.8, 1.2]".into(),
        "assembly=\"warn\"".into(),
    ];
    sets.extend(extra.iter().cloned());
    let sets: Vec<gearsweep::gearbox::Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    gearsweep::gearbox::overrides::apply(&mut gb, &sets).unwrap();
    gb.validate().unwrap()
}

/// Newmark's lines extrapolated to a zero step from a quarter and a half of the step (second
/// order: `(4 c_(dt/4) - c_(dt/2)) / 3`).
fn richardson(quarter: &[Line], half: &[Line]) -> Vec<Complex64> {
    quarter
        .iter()
        .zip(half)
        .map(|(q, h)| (4.0 * phasor(q) - phasor(h)) / 3.0)
        .collect()
}

/// Worst relative error `|c - c_ref| / |c_ref|` (amplitude and phase at once) of the lines
/// within `db` of the strongest, and the worst phase difference, rad.
fn worst(hb: &[Line], reference: &[Complex64], db: f64) -> (f64, f64, usize) {
    let top = reference.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let (mut rel, mut ph, mut n) = (0.0_f64, 0.0_f64, 0);
    for (l, r) in hb.iter().zip(reference) {
        if r.norm() >= top * 10f64.powf(-db / 20.0) {
            let c = phasor(l);
            rel = rel.max((c - r).norm() / r.norm());
            ph = ph.max((c / r).arg().abs());
            n += 1;
        }
    }
    (rel, ph, n)
}

/// HB against Newmark on both cases: Newmark at a quarter of the default step (transient three
/// times the default), and its Richardson extrapolation from half and a quarter of the step
/// (second order: `(4 c_(dt/4) - c_(dt/2)) / 3`). Newmark's FFT bin holds every term at a
/// line's frequency, so it is compared with HB read the same way ([`Reading::Bin`]); HB's
/// default reading by label agrees with it wherever no other label shares the frequency
/// (checked on stage 1 and on the stage-2 lines with `l = 0`). A stage-2 line with a stage-1
/// order `l != 0` can share its frequency with a pure stage-2 term: in case 2, `3 fm1 = 1976
/// fc2 = 21 fm2 + 86 fc2`, so the stage-2 line `(k, q, -3)` sits exactly where the stage-2
/// ring forces' own mesh orders land through window order `q + 4`, and its bin
/// holds both (case 1: `fm1 = 650 fc2`, the partner's window order `q - 60` is negligible).
#[test]
fn harmonic_balance_matches_newmark_on_both_cases() {
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = design(preset, &[]);
        let r = OutputRange::default();
        let mut hb = harmonic::run(&d, &r).unwrap();
        let mut bins = harmonic::run_with(&d, &r, &by_bin()).unwrap();
        // The reference holds the mesh lines; the cross-stage lines are checked in
        // `crossstage`.
        hb.lines = reference::mesh_lines(&hb.lines);
        bins.lines = reference::mesh_lines(&bins.lines);
        let stored = reference::load(preset);
        let (half, quarter) = (stored.half, stored.quarter);
        assert_eq!(hb.lines.len(), quarter.len());
        for (a, b) in hb.lines.iter().zip(&quarter) {
            assert_eq!((a.stage, a.k, a.q, a.l), (b.stage, b.k, b.q, b.l));
            assert!((a.freq_hz - b.freq_hz).abs() <= 1e-9 * b.freq_hz.max(1.0));
            assert_eq!(a.phasing, b.phasing);
        }
        let plain: Vec<Complex64> = quarter.iter().map(phasor).collect();
        let rich = richardson(&quarter, &half);
        println!(
            "{preset}: K1 {} L2 {} GMRES {} its, residual {:.1e}, truncation change {:.1e}, margin {:.1}",
            hb.k1, hb.l2, hb.iterations, hb.residual, hb.truncation_change, hb.stability_margin
        );
        for (name, reference) in [("newmark dt/4", &plain), ("richardson", &rich)] {
            for db in [20.0, 60.0] {
                let (rel, ph, n) = worst(&hb.lines, reference, db);
                let (rb, pb, _) = worst(&bins.lines, reference, db);
                println!("  {name}: {n} lines within {db} dB: rel {rel:.2e}, phase {ph:.2e} rad (bins: {rb:.2e}, {pb:.2e})");
            }
        }
        let binned: Vec<Complex64> = bins.lines.iter().map(phasor).collect();
        let (rel, ph, n) = worst(&hb.lines, &binned, 200.0);
        println!("  label vs bin reading: {n} lines, rel {rel:.2e}, phase {ph:.2e}");
        // Newmark at dt/4: lines within 20 dB to 1e-3 in amplitude and phase (measured 7e-5),
        // within 60 dB to 2e-3 (measured 9.4e-4: Newmark's own second-order error).
        let (rel, ph, _) = worst(&bins.lines, &plain, 20.0);
        assert!(
            rel < 1e-3 && ph < 1e-3,
            "{preset} dt/4 20 dB: {rel:e} {ph:e}"
        );
        let (rel, ph, _) = worst(&bins.lines, &plain, 60.0);
        assert!(
            rel < 2e-3 && ph < 2e-3,
            "{preset} dt/4 60 dB: {rel:e} {ph:e}"
        );
        // Extrapolated (error O(dt^4)): within 20 dB to 1e-6 (measured 1.5e-7), within 60 dB
        // to 1e-5 (measured 9.2e-7).
        let (rel, ph, _) = worst(&bins.lines, &rich, 20.0);
        assert!(
            rel < 1e-6 && ph < 1e-6,
            "{preset} Richardson 20 dB: {rel:e} {ph:e}"
        );
        let (rel, ph, _) = worst(&bins.lines, &rich, 60.0);
        assert!(
            rel < 1e-5 && ph < 1e-5,
            "{preset} Richardson 60 dB: {rel:e} {ph:e}"
        );
        // The two readings of the sensor agree on every stage-1 and every stage-2 `l = 0` line
        // within 60 dB to 1e-6 (measured 3e-11 for case 1, 1e-7 for case 2, where another
        // label's term shares a line's frequency; far weaker lines of case 2 differ entirely
        // between the readings).
        let own = |l: &Line| l.stage == 1 || l.l == 0;
        let labels: Vec<Line> = hb.lines.iter().filter(|l| own(l)).cloned().collect();
        let binned_own: Vec<Complex64> = bins.lines.iter().filter(|l| own(l)).map(phasor).collect();
        let (rel, _, _) = worst(&labels, &binned_own, 60.0);
        assert!(rel < 1e-6, "{preset}: label vs bin {rel:e}");
    }
}

/// HB against Newmark run to convergence (Richardson extrapolation from a half and a quarter
/// of the default step, three times the default transient) on a group C and a group D design
/// with unequal planet loads on both stages (group D: four planets on stage 2, a sensor
/// angle): every line within 60 dB of the strongest agrees to 1e-3 in amplitude and phase
/// (the bound; the extrapolation's own error is near 1e-6 on the paper's cases).
#[test]
fn harmonic_balance_matches_newmark_on_groups_c_and_d_with_unequal_loads() {
    for (name, sets) in [("C", GROUP_C_UNEQUAL), ("D", GROUP_D_UNEQUAL)] {
        let preset = "feki2017-case1";
        let d = design(preset, sets);
        // Read as Newmark's FFT reads (see the test above).
        let mut hb = harmonic::run_with(&d, &OutputRange::default(), &by_bin()).unwrap();
        hb.lines = reference::mesh_lines(&hb.lines);
        let stored = reference::load(&format!("group-{}-unequal", name.to_lowercase()));
        let (half, quarter) = (stored.half, stored.quarter);
        assert_eq!(hb.lines.len(), quarter.len());
        let rich = richardson(&quarter, &half);
        let (rel, ph, n) = worst(&hb.lines, &rich, 60.0);
        println!(
            "group {name}: {n} lines within 60 dB: rel {rel:.2e}, phase {ph:.2e} rad ({} points)",
            hb.points
        );
        assert!(n >= 10, "group {name}: {n} lines");
        assert!(rel < 1e-3 && ph < 1e-3, "group {name}: {rel:e} {ph:e}");
    }
}

/// The lines the planet phasing cancels are 1e-12 below the strongest line of their stage and
/// mesh harmonic (5e-12 for case 2 and group B, see below).
#[test]
fn cancelled_lines_vanish() {
    let group_b = [
        "stage1.sun_teeth=56",
        "stage1.planet_teeth=29",
        "stage1.ring_teeth=114",
        "stage1.planets=5",
    ];
    // Case 2's weak second mesh harmonic of stage 1 (6 against 560 for the first) leaves its
    // cancelled lines at 2.4e-12 of it (group B: 1.2e-12): 1.2e-11 absolute, 2e-14 of the
    // stage's strongest line, a rounding floor (solving to a residual of 5e-18 changes
    // nothing).
    let cases: [(&str, &[&str], f64); 3] = [
        ("feki2017-case1", &[], 1e-12),
        ("feki2017-case2", &[], 5e-12),
        ("feki2017-case1", &group_b, 5e-12),
    ];
    for (preset, sets, limit) in cases {
        let d = design(preset, sets);
        let hb = harmonic::run(&d, &OutputRange::default()).unwrap();
        let mut cancelled = 0;
        let mut worst = 0.0_f64;
        for l in hb.lines.iter().filter(|l| l.phasing < 1e-9) {
            // A cross-stage line (k = 0) against its stage's strongest line: its group's own
            // strongest is a weak line (5 N on stage 1 of case 1 against 558 N), and its
            // cancelled lines sit at the stage's rounding floor (3e-11 N there).
            let top = hb
                .lines
                .iter()
                .filter(|m| m.stage == l.stage && (m.k == l.k || l.k == 0))
                .map(|m| m.amplitude)
                .fold(0.0, f64::max);
            worst = worst.max(l.amplitude / top);
            cancelled += 1;
        }
        println!("{preset} {sets:?}: {cancelled} cancelled lines, worst {worst:.1e}");
        assert!(cancelled > 10, "{preset}: {cancelled}");
        assert!(worst < limit, "{preset} {sets:?}: {worst:e}");
    }
}

/// The plus-shaped lattice the truncation grows carries everything the lines see: its lines
/// equal those of the full rectangle `|k|, |l| <= 70` (about 20 000 points, mixed orders
/// included) to 1e-10 of the strongest line on both paper cases (measured 2.4e-12 and 1.7e-13).
#[test]
fn the_grown_lattice_agrees_with_the_full_rectangle() {
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = design(preset, &[]);
        let r = OutputRange::default();
        let hb = harmonic::run(&d, &r).unwrap();
        let full = Lattice::rectangle(70, 70);
        let (reference, _) = harmonic::lines_on(&d, &r, &full, &HbSettings::default()).unwrap();
        let top = reference.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        let worst = hb
            .lines
            .iter()
            .zip(&reference)
            .map(|(a, b)| (phasor(a) - phasor(b)).norm())
            .fold(0.0, f64::max)
            / top;
        println!(
            "{preset}: {} points against {}: worst {worst:.1e} of the strongest line",
            hb.points,
            full.points()
        );
        assert!(hb.points * 10 < full.points());
        assert!(worst < 1e-10, "{preset}: {worst:e}");
    }
}

/// The output range only sets where the truncation starts: the lines two ranges share agree
/// to the truncation tolerance.
#[test]
fn lines_do_not_depend_on_the_output_range() {
    let d = design("feki2017-case2", &[]);
    let small = harmonic::run(&d, &OutputRange::new(2, 3, 1).unwrap()).unwrap();
    let large = harmonic::run(&d, &OutputRange::new(5, 8, 4).unwrap()).unwrap();
    assert_ne!((small.k1, small.l2), (large.k1, large.l2));
    let top = large.lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let mut shared = 0;
    let mut worst = 0.0_f64;
    for a in &small.lines {
        let b = large
            .lines
            .iter()
            .find(|b| (b.stage, b.k, b.q, b.l) == (a.stage, a.k, a.q, a.l))
            .unwrap();
        worst = worst.max((phasor(a) - phasor(b)).norm() / top);
        shared += 1;
    }
    println!(
        "{shared} shared lines (K1 {} vs {}): worst difference {worst:.1e} of the strongest",
        small.k1, large.k1
    );
    assert!(worst < 1e-9, "{worst:e}");
}

/// A single-stage gearbox (case 1 without its second stage, group D planets with unequal
/// loads): the lattice is one row, completed from its own mirror half. Harmonic balance
/// against Newmark's Richardson extrapolation (half and a quarter of the default step, three
/// times the default transient): every line within 60 dB of the strongest to 1e-3.
#[test]
fn a_single_stage_gearbox_matches_newmark() {
    let d = one_stage_group_d(&[]);
    assert_eq!(d.stages.len(), 1);
    let r = OutputRange::default();
    let hb = harmonic::run_with(&d, &r, &by_bin()).unwrap();
    assert_eq!(hb.l2, 0);
    let stored = reference::load("single-stage-group-d");
    let (half, quarter) = (stored.half, stored.quarter);
    assert_eq!(hb.lines.len(), quarter.len());
    let rich = richardson(&quarter, &half);
    let (rel, ph, n) = worst(&hb.lines, &rich, 60.0);
    println!(
        "single stage: {n} lines within 60 dB: rel {rel:.2e}, phase {ph:.2e} rad ({} points)",
        hb.points
    );
    assert!(n >= 10, "{n} lines");
    assert!(rel < 1e-3 && ph < 1e-3, "{rel:e} {ph:e}");
}

/// Recomputes the stored Newmark reference `name` of the preset `preset` with `sets` (at a
/// half and a quarter of the default step, three times the default transient) and checks it
/// against the file.
fn regenerate(name: &str, about: &str, preset: &str, sets: &[&str]) {
    let d = design(preset, sets);
    let half = reference::mesh_lines(&newmark(&d, preset, sets, 2.0, 3.0));
    let quarter = reference::mesh_lines(&newmark(&d, preset, sets, 4.0, 3.0));
    reference::check_regenerated(name, about, &half, &quarter);
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 30 s)"]
fn regenerate_newmark_reference_case1() {
    regenerate(
        "feki2017-case1",
        "the paper's case 1",
        "feki2017-case1",
        &[],
    );
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 30 s)"]
fn regenerate_newmark_reference_case2() {
    regenerate(
        "feki2017-case2",
        "the paper's case 2",
        "feki2017-case2",
        &[],
    );
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 30 s)"]
fn regenerate_newmark_reference_group_c() {
    regenerate(
        "group-c-unequal",
        "case 1 with group C stage 1 and unequal loads on both stages (common::GROUP_C_UNEQUAL)",
        "feki2017-case1",
        GROUP_C_UNEQUAL,
    );
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 30 s)"]
fn regenerate_newmark_reference_group_d() {
    regenerate(
        "group-d-unequal",
        "case 1 with group D planets and unequal loads (common::GROUP_D_UNEQUAL)",
        "feki2017-case1",
        GROUP_D_UNEQUAL,
    );
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 30 s)"]
fn regenerate_newmark_reference_single_stage() {
    let d = one_stage_group_d(&[]);
    let sys = System::new(&d);
    let p = plan(&d, &sys).unwrap();
    let nm = |divide: f64| {
        let extra = vec![
            format!("lumped.dt_s={:e}", p.dt / divide),
            format!(
                "lumped.transient_s={:e}",
                3.0 * p.transient_steps as f64 * p.dt
            ),
        ];
        newmark::run(&one_stage_group_d(&extra), &OutputRange::default())
            .unwrap()
            .lines
    };
    reference::check_regenerated(
        "single-stage-group-d",
        "case 1 without stage 2, planets at [0, 110, 235] deg with loads [1, 0.8, 1.2]",
        &nm(2.0),
        &nm(4.0),
    );
}
