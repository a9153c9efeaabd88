//! The fixed transfer path ([`gearsweep::lumped::fixed`]): the ring body's acceleration at a
//! sensor on the housing, in the inertial frame, against independent answers: Parker's rule
//! for the net force of equally spaced planets, Newmark's record (two steps, extrapolated),
//! the FFT of the written time signal, and the sensor angle's closed form.

use crate::common::{self, design, GROUP_C_UNEQUAL};
use gearsweep::gearbox::Design;
use gearsweep::lumped::fixed::{Direction, FixedStage};
use gearsweep::lumped::harmonic::{self, Reading};
use gearsweep::lumped::newmark::{self, plan};
use gearsweep::lumped::System;
use gearsweep::spectrum::{Line, OutputRange};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

fn phasor(l: &Line) -> Complex64 {
    Complex64::from_polar(l.amplitude, l.phase_rad)
}

const DIRECTIONS: [Direction; 2] = [Direction::Radial, Direction::Tangential];

/// Parker's rule for the net force and torque of equally spaced, equally loaded planets on a
/// stage with `n` planets and `zr` ring teeth: the ring translates only at `q = +-1` with
/// `k Zr + q = 0 (mod N)` and turns only at `q = 0` with `k Zr = 0 (mod N)`.
fn allowed(direction: Direction, zr: i64, n: i64, k: i64, q: i64) -> bool {
    let translation = q.abs() == 1 && (k * zr + q).rem_euclid(n) == 0;
    let rotation = q == 0 && (k * zr).rem_euclid(n) == 0;
    match direction {
        Direction::Radial => translation,
        Direction::Tangential => translation || rotation,
    }
}

/// With equally spaced, equally loaded planets (case 1: groups A and A; case 2: group B on
/// stage 1) the harmonic balance's fixed-path lines hold only what Parker's rule allows:
/// every other line is below 1e-9 of its stage's strongest line (of either direction; measured
/// 8.6e-13 at most), and where the rule allows lines they are there (the strongest above 1e-3
/// of the stage's strongest). In-phase planets (case 1, and stage 2 of case 2) leave no radial
/// line at all.
#[test]
fn equally_spaced_planets_keep_only_the_lines_parkers_rule_allows() {
    let range = OutputRange::default();
    for preset in ["feki2017-case1", "feki2017-case2"] {
        let d = design(preset, &[]);
        let st = harmonic::steady_state(&d, &range).unwrap();
        let mut ms = Vec::new();
        let both: Vec<Vec<Line>> = DIRECTIONS
            .iter()
            .map(|&dir| {
                let clock = std::time::Instant::now();
                let lines = harmonic::fixed_lines(&d, &range, &st, &FixedStage::of(&d), dir);
                ms.push(clock.elapsed().as_secs_f64() * 1e3);
                lines
            })
            .collect();
        println!(
            "{preset}: fixed lines in {:.2} ms (the ring's motion made on this first call), then {:.2} ms ({} lattice points)",
            ms[0], ms[1], st.outcome.points
        );
        for (direction, lines) in DIRECTIONS.into_iter().zip(&both) {
            for (si, s) in d.stages.iter().enumerate() {
                let (zr, n) = (i64::from(s.ring_teeth), s.planets() as i64);
                let of_stage = |ls: &[Line]| -> Vec<Line> {
                    ls.iter()
                        .filter(|l| l.stage as usize == si + 1)
                        .cloned()
                        .collect()
                };
                // The stage's strongest line of either direction (case 1's in-phase planets
                // move their rings in rotation only: no radial line is allowed).
                let top = both
                    .iter()
                    .flat_map(|ls| of_stage(ls))
                    .map(|l| l.amplitude)
                    .fold(0.0, f64::max);
                let (mut worst, mut strongest_allowed, mut count) = (0.0f64, 0.0f64, 0);
                for l in &of_stage(lines) {
                    if allowed(direction, zr, n, l.k.into(), l.q.into()) {
                        strongest_allowed = strongest_allowed.max(l.amplitude / top);
                        count += 1;
                    } else {
                        worst = worst.max(l.amplitude / top);
                    }
                }
                println!(
                    "{preset} stage {} {direction:?}: strongest line {top:.4e} m/s^2; {count} allowed lines, strongest {strongest_allowed:.2e}; others at most {worst:.1e}",
                    s.index
                );
                assert!(top > 0.0, "{preset} stage {}", s.index);
                assert!(
                    worst < 1e-9,
                    "{preset} stage {} {direction:?}: {worst:e}",
                    s.index
                );
                // Where the rule allows lines, they are there.
                assert!(
                    count == 0 || strongest_allowed > 1e-3,
                    "{preset} stage {} {direction:?}: {strongest_allowed:e}",
                    s.index
                );
            }
        }
    }
}

/// Each fixed-path line holds one term of the ring's motion, carried by `e^{+-j theta}`: a
/// sensor moved by `dtheta` leaves every amplitude the same and turns the phase of a line of
/// carrier order `q` by `-q dtheta` (at a positive frequency), whatever the design (group C
/// with unequal loads here).
#[test]
fn moving_the_sensor_turns_each_line_by_its_carrier_order() {
    let range = OutputRange::default();
    let d = design("feki2017-case1", GROUP_C_UNEQUAL);
    let st = harmonic::steady_state(&d, &range).unwrap();
    let at = FixedStage::of(&d);
    let dtheta = 1.3;
    let moved: Vec<FixedStage> = at
        .iter()
        .map(|s| FixedStage {
            angle_rad: s.angle_rad + dtheta,
            gain: s.gain,
        })
        .collect();
    for direction in DIRECTIONS {
        let a = harmonic::fixed_lines(&d, &range, &st, &at, direction);
        let b = harmonic::fixed_lines(&d, &range, &st, &moved, direction);
        let top = a.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for (x, y) in a.iter().zip(&b) {
            let turn = Complex64::from_polar(1.0, -f64::from(x.q) * dtheta);
            worst = worst.max((phasor(x) * turn - phasor(y)).norm() / top);
        }
        println!("{direction:?}: worst {worst:.1e} of the strongest line");
        assert!(worst < 1e-12, "{direction:?}: {worst:e}");
    }
}

/// A design's Newmark lines at `1 / divide` of its default step, with the ring record.
fn newmark_fixed(d: &Design, preset: &str, sets: &[&str], divide: f64) -> newmark::RingRecord {
    let sys = System::new(d);
    let p = plan(d, &sys).unwrap();
    let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    all.push(format!("lumped.dt_s={:e}", p.dt / divide));
    let refs: Vec<&str> = all.iter().map(String::as_str).collect();
    newmark::run_fixed(&design(preset, &refs), &OutputRange::default())
        .unwrap()
        .1
}

/// The harmonic balance (read by bin, as the FFT reads) against Newmark extrapolated to a
/// zero step from its default step and half of it (second order: `(4 c_(dt/2) - c_dt) / 3`),
/// on case 1 (equal planets) and a group C design with unequal loads, both directions: every
/// line within 40 dB of the strongest (of either direction) agrees to 1e-4 of itself, within
/// 60 dB to 1e-3 (measured 1.8e-5 on case 1, 6.9e-5 on group C; Newmark's own error at its
/// default step, printed beside it, is 1e-2 to 1.7e-2: an acceleration weighs the high
/// frequencies, where the step's period error is largest).
#[test]
fn harmonic_balance_matches_newmark_on_the_fixed_path() {
    let range = OutputRange::default();
    for (name, sets) in [("case 1", &[][..]), ("group C", GROUP_C_UNEQUAL)] {
        let preset = "feki2017-case1";
        let d = design(preset, sets);
        let st = harmonic::steady_state(&d, &range).unwrap();
        let full = newmark_fixed(&d, preset, sets, 1.0);
        let half = newmark_fixed(&d, preset, sets, 2.0);
        let stages = FixedStage::of(&d);
        let newmark_lines =
            |rec: &newmark::RingRecord, dir| newmark::fixed_lines(&d, &range, rec, &stages, dir);
        // The strongest extrapolated line of either direction: case 1's radial lines are
        // rounding (its in-phase planets do not translate the rings).
        let extrapolate = |a: &[Line], b: &[Line]| -> Vec<Complex64> {
            a.iter()
                .zip(b)
                .map(|(x, y)| (4.0 * phasor(y) - phasor(x)) / 3.0)
                .collect()
        };
        let top = DIRECTIONS
            .iter()
            .flat_map(|&dir| extrapolate(&newmark_lines(&full, dir), &newmark_lines(&half, dir)))
            .map(|c| c.norm())
            .fold(0.0, f64::max);
        let mut compared = 0;
        for direction in DIRECTIONS {
            let hb = harmonic::fixed_lines_by(&d, &range, &st, &stages, direction, Reading::Bin);
            let label = harmonic::fixed_lines(&d, &range, &st, &stages, direction);
            let a = newmark_lines(&full, direction);
            let b = newmark_lines(&half, direction);
            let rich = extrapolate(&a, &b);
            for db in [20.0, 40.0, 60.0] {
                let floor = top * 10f64.powf(-db / 20.0);
                let (mut rel, mut step, mut n, mut lab) = (0.0f64, 0.0f64, 0, 0.0f64);
                for (i, r) in rich.iter().enumerate() {
                    if r.norm() < floor {
                        continue;
                    }
                    n += 1;
                    rel = rel.max((phasor(&hb[i]) - r).norm() / r.norm());
                    step = step.max((phasor(&a[i]) - r).norm() / r.norm());
                    lab = lab.max((phasor(&label[i]) - phasor(&hb[i])).norm() / r.norm());
                }
                println!(
                    "{name} {direction:?} {db} dB: {n} lines, HB vs extrapolated {rel:.2e}, Newmark dt vs extrapolated {step:.2e}, label vs bin {lab:.1e}"
                );
                let limit = if db <= 40.0 { 1e-4 } else { 1e-3 };
                assert!(rel < limit, "{name} {direction:?} {db} dB: {rel:e}");
                compared += n;
            }
        }
        assert!(compared > 10, "{name}: {compared} lines compared");
    }
}

/// The time signals: the FFT over one period of the harmonic balance's fixed signal
/// (`fixed_signal`) is its lines read by bin to 1e-9 of the strongest, and Newmark's series
/// (`fixed_series`, the exact second derivative of its record) follows the harmonic balance's
/// signal at the record's instants within 3e-2 rms (measured 6.9e-3 radial, 1.3e-2
/// tangential: Newmark's own error at its default step, 1.7e-2 on the lines above); one stage (case 1 without stage 2, group C stage 1 with
/// unequal loads), a sensor angle and a gain.
#[test]
fn the_fixed_signals_are_their_lines_in_time() {
    let mut gb = common::gearbox("feki2017-case1");
    gb.stage2 = None;
    gb.stage1.sensor_angle_deg = 35.0;
    // Group C with unequal loads: the ring translates (in-phase, equally loaded planets would
    // only turn it).
    let sets: Vec<gearsweep::gearbox::Override> = GROUP_C_UNEQUAL
        .iter()
        .filter(|s| s.starts_with("stage1."))
        .map(|s| s.parse().unwrap())
        .collect();
    gearsweep::gearbox::overrides::apply(&mut gb, &sets).unwrap();
    let d = gb.validate().unwrap();
    let range = OutputRange::default();
    let st = harmonic::steady_state(&d, &range).unwrap();
    let stages = vec![FixedStage {
        angle_rad: d.stages[0].sensor_angle_rad + 0.4,
        gain: 2.5,
    }];
    let (_, rec) = newmark::run_fixed(&d, &range).unwrap();
    let m = 1usize << 15;
    let f0 = d.stages[0].carrier_hz;
    let rate = m as f64 * f0;
    let fft = FftPlanner::new().plan_fft_forward(m);
    for direction in DIRECTIONS {
        let lines = harmonic::fixed_lines_by(&d, &range, &st, &stages, direction, Reading::Bin);
        let x = harmonic::fixed_signal(&d, &st, &stages, direction, rate, m);
        let mut spec: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        fft.process(&mut spec);
        let top = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for l in &lines {
            let idx = (l.freq_hz / f0).round() as usize;
            let c = 2.0 * spec[idx] / m as f64;
            worst = worst.max((c - phasor(l)).norm() / top);
        }
        // Newmark's series at its record's instants against the HB signal there.
        let series = newmark::fixed_series(&rec, &stages, direction);
        let n = series.values.len();
        let hb = harmonic::fixed_signal(&d, &st, &stages, direction, 1.0 / series.dt, n);
        let rms = |v: &mut dyn Iterator<Item = f64>| {
            let (s, c) = v.fold((0.0, 0usize), |(s, c), x| (s + x * x, c + 1));
            (s / c as f64).sqrt()
        };
        let diff = rms(&mut hb.iter().zip(&series.values).map(|(a, b)| a - b));
        let size = rms(&mut hb.iter().copied());
        println!(
            "{direction:?}: FFT of the signal vs lines {worst:.1e} of the strongest ({top:.3e} m/s^2); Newmark series vs HB signal rms {:.1e} of {size:.3e}",
            diff / size
        );
        assert!(worst < 1e-9, "{direction:?}: {worst:e}");
        assert!(diff < 3e-2 * size, "{direction:?}: {diff:e} of {size:e}");
    }
}
