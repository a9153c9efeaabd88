//! Local tooth faults (issue 16) in the phenomenological model: the line table against the
//! FFT of the time-domain signal (whose dips are evaluated in time, independently of the
//! Fourier coefficients), the kinematic fault frequencies, the closed-form sideband families,
//! depth 0 as no fault, and the lumped model's Newmark path and time signal.

use crate::common::{self, reference};

use common::*;
use gearsweep::gearbox::Design;
use gearsweep::phenomenological::Model;
use gearsweep::spectrum::{Line, OutputRange};

fn range(faults: i64) -> OutputRange {
    OutputRange::default().with_faults(faults).unwrap()
}

/// Every line of `d` (cancelled ones included) against the FFT bin of one exact period of
/// the synthesized signal ([`check_synthesis_with`]), and each table line against its own
/// closed form; returns the lines.
fn check_against_fft(name: &str, d: &Design, range: OutputRange) -> Vec<Line> {
    let (lines, worst) = check_synthesis_with(name, d, range, 8192);
    let model = Model::new(d, &range);
    let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    for l in &lines {
        let direct = model.line(l.stage, l.k.into(), l.q.into(), l.l.into(), l.r.into());
        assert!(
            (direct.amplitude - l.amplitude).abs() <= 1e-13 * max,
            "{name} {l:?}"
        );
    }
    eprintln!(
        "{name}: {} lines ({} with r != 0), worst relative error against the FFT {worst:.2e}",
        lines.len(),
        lines.iter().filter(|l| l.r != 0).count()
    );
    lines
}

#[test]
fn a_sun_fault_spectrum_equals_the_fft_of_its_signal() {
    let d = design(
        "feki2017-case1",
        &[
            "stage1.fault_member=\"sun\"",
            "stage1.fault_depth=0.4",
            "stage1.fault_width=1.2",
            "stage1.fault_angle_deg=30",
        ],
    );
    let lines = check_against_fft("case 1, sun fault", &d, range(3));
    assert!(lines.iter().any(|l| l.r != 0 && l.amplitude > 0.0));
}

#[test]
fn a_planet_fault_spectrum_equals_the_fft_of_its_signal() {
    // Case 2 stage 1 is group B; the fault sits on planet 2, on both flanks.
    let d = design(
        "feki2017-case2",
        &[
            "stage1.fault_member=\"planet\"",
            "stage1.fault_planet=2",
            "stage1.fault_depth=0.5",
            "stage1.fault_width=1.5",
        ],
    );
    check_against_fft("case 2, planet fault", &d, range(4));
}

#[test]
fn a_ring_fault_spectrum_equals_the_fft_of_its_signal() {
    let d = design(
        "feki2017-case1",
        &[
            "stage1.fault_member=\"ring\"",
            "stage1.fault_depth=0.6",
            "stage1.fault_width=2.0",
            "stage1.fault_angle_deg=-9",
            "stage1.sensor_angle_deg=25",
        ],
    );
    let lines = check_against_fft("case 1, ring fault", &d, range(3));
    // A ring fault's frequency is fc: its lines are the carrier sidebands (r = 0).
    assert!(lines.iter().all(|l| l.r == 0));
}

#[test]
fn a_stage_2_sun_fault_in_group_d_with_unequal_loads_equals_the_fft() {
    let mut sets: Vec<&str> = GROUP_D_UNEQUAL.to_vec();
    sets.extend([
        "stage2.fault_member=\"sun\"",
        "stage2.fault_depth=1.0",
        "stage2.fault_width=0.7",
    ]);
    let d = design("feki2017-case1", &sets);
    check_against_fft("group D, stage-2 sun fault", &d, range(2));
}

/// A fault line `(k, q, l, r)` sits at `|k fm + q fc + l fm2 + r fm / Z|` from the design's
/// own frequencies (Z: the faulty member's teeth), for each member.
#[test]
fn fault_lines_sit_at_the_kinematic_fault_frequencies() {
    for (member, teeth) in [("sun", 21.0), ("planet", 64.0)] {
        let d = design(
            "feki2017-case1",
            &[
                &format!("stage1.fault_member=\"{member}\""),
                "stage1.fault_depth=0.3",
            ],
        );
        let s1 = &d.stages[0];
        let fm2 = d.stages[1].mesh_hz;
        let lines = Model::new(&d, &range(6)).spectrum(false);
        let faulty: Vec<&Line> = lines.iter().filter(|l| l.r != 0).collect();
        assert!(faulty.len() > 20, "{member}: {} fault lines", faulty.len());
        for l in faulty {
            assert_eq!(l.stage, 1);
            let f = f64::from(l.k) * s1.mesh_hz
                + f64::from(l.q) * s1.carrier_hz
                + f64::from(l.l) * fm2
                + f64::from(l.r) * s1.mesh_hz / teeth;
            assert!(
                (l.freq_hz - f.abs()).abs() <= 1e-9 * f.abs().max(1.0),
                "{member} {l:?}: want {f}"
            );
        }
        // Stage 2 is healthy: no fault orders there.
        assert!(lines.iter().filter(|l| l.stage == 2).all(|l| l.r == 0));
    }
}

/// Depth 0 is no fault, whatever the member: the spectrum is the healthy one, bit for bit.
#[test]
fn a_fault_of_depth_zero_is_no_fault() {
    let healthy = Model::new(&design("feki2017-case1", &[]), &range(6)).spectrum(false);
    for member in ["sun", "planet", "ring"] {
        let d = design(
            "feki2017-case1",
            &[
                &format!("stage1.fault_member=\"{member}\""),
                "stage1.fault_depth=0",
                "stage1.fault_width=2",
            ],
        );
        assert!(d.stages[0].fault.is_none());
        let lines = Model::new(&d, &range(6)).spectrum(false);
        assert!(lines.iter().all(|l| l.r == 0), "{member}");
        assert!(lines == healthy, "{member}");
    }
}

/// The closed form of the sun fault's sideband families with equal spacing and equal loads
/// (group A, case 1): planet `i` meets the faulty tooth at `c_i = Zs (theta_f + 360 - psi_i)
/// / 360` mesh periods, so its fault phasor is `e^{-j 2 pi r c_i / Zs} = e^{j r (psi_i -
/// theta_f)}` and the phasing sum is `sum_i e^{-j (k Zr + q - r) psi_i}`: a fault line
/// survives exactly when `k Zr + q - r = 0 (mod N)`, with `P = 1`, and the surviving orders
/// of one `(k, q)` are `N` apart, i.e. the families are spaced by `N fm / Zs`. Its amplitude
/// is `2 |alpha_q beta_k g_l| d d_r N` (`d_r` the raised cosine's coefficient).
#[test]
fn sun_fault_sidebands_follow_the_closed_form_of_group_a() {
    let (depth, width, zs, zr, n) = (0.25, 1.4, 21.0, 150i32, 3i32);
    let d = design(
        "feki2017-case1",
        &[
            "stage1.fault_member=\"sun\"",
            &format!("stage1.fault_depth={depth}"),
            &format!("stage1.fault_width={width}"),
            "stage1.fault_angle_deg=40",
        ],
    );
    let healthy = design("feki2017-case1", &[]);
    let hm = Model::new(&healthy, &range(0));
    let m = Model::new(&d, &range(5));
    let all = m.spectrum(true);
    let mut checked = 0;
    for l in all.iter().filter(|l| l.stage == 1 && l.r != 0) {
        let survives = (l.k * zr + l.q - l.r).rem_euclid(n) == 0;
        if !survives {
            assert!(l.phasing < 1e-9, "{l:?} should cancel");
            continue;
        }
        assert!((l.phasing - 1.0).abs() < 1e-12, "{l:?}");
        // |alpha_q beta_k g_l| from the healthy line (k, q, l) divided by its phasing N.
        let h = hm.line(1, l.k.into(), l.q.into(), l.l.into(), 0);
        if h.phasing < 1e-9 {
            continue; // the healthy (k, q, l) cancels: its |alpha beta g| is not readable
        }
        let abg = h.amplitude / (2.0 * h.phasing * f64::from(n));
        let x = f64::from(l.r) * width / zs;
        let rho = width / zs;
        let dr = 0.5 * rho * (std::f64::consts::PI * x).sin()
            / (std::f64::consts::PI * x)
            / (1.0 - x * x);
        let want = 2.0 * abg * depth * dr.abs() * f64::from(n);
        assert!(
            (l.amplitude - want).abs() <= 1e-12 * want.max(1e-300) + 1e-18,
            "{l:?}: want {want}"
        );
        checked += 1;
    }
    assert!(checked > 50, "{checked} surviving fault lines checked");
    // Families: within one (k, q, l) the surviving orders are N apart.
    let k1q0: Vec<i32> = all
        .iter()
        .filter(|l| l.stage == 1 && l.k == 1 && l.q == 0 && l.l == 0 && l.phasing > 0.5)
        .map(|l| l.r)
        .collect();
    assert!(k1q0.windows(2).all(|w| w[1] - w[0] == n), "{k1q0:?}");
}

/// A planet fault reaches one planet on two flanks half a planet turn apart: the odd fault
/// orders cancel exactly, the even ones have `P = W_p / sum W = 1 / N`.
#[test]
fn a_planet_fault_has_only_even_orders_on_its_one_planet() {
    let d = design(
        "feki2017-case1",
        &[
            "stage1.fault_member=\"planet\"",
            "stage1.fault_planet=3",
            "stage1.fault_depth=0.5",
        ],
    );
    let lines = Model::new(&d, &range(6)).spectrum(true);
    let mut even = 0;
    for l in lines.iter().filter(|l| l.stage == 1 && l.r != 0) {
        if l.r % 2 != 0 {
            assert!(l.phasing < 1e-12, "{l:?}");
        } else {
            assert!((l.phasing - 1.0 / 3.0).abs() < 1e-12, "{l:?}");
            even += 1;
        }
    }
    assert!(even > 100);
}

/// A ring fault reshapes every planet's window alike: the planet phasing of every line is
/// the healthy one (a cancelled line stays cancelled), while the amplitudes change.
#[test]
fn a_ring_fault_keeps_the_planet_phasing_and_changes_the_amplitudes() {
    let healthy = Model::new(&design("feki2017-case1", &[]), &range(6)).spectrum(true);
    let d = design(
        "feki2017-case1",
        &[
            "stage1.fault_member=\"ring\"",
            "stage1.fault_depth=0.8",
            "stage1.fault_width=3",
        ],
    );
    let faulty = Model::new(&d, &range(6)).spectrum(true);
    assert_eq!(healthy.len(), faulty.len());
    let mut changed = 0;
    for (h, f) in healthy.iter().zip(&faulty) {
        assert_eq!((h.stage, h.k, h.q, h.l), (f.stage, f.k, f.q, f.l));
        assert!((h.phasing - f.phasing).abs() < 1e-15, "{f:?}");
        if f.stage == 1 && (f.amplitude - h.amplitude).abs() > 1e-6 * h.amplitude {
            changed += 1;
        }
        if f.stage == 2 {
            // Its own contributions; the sensor's sums take in stage 1's faulty lines.
            let own =
                |l: &gearsweep::spectrum::Line| (l.freq_hz, l.amplitude, l.phase_rad, l.phasing);
            assert_eq!(own(h), own(f), "stage 2 is healthy");
        }
    }
    assert!(changed > 50, "{changed} stage-1 lines changed");
}

/// Bad fault values get one-line errors naming the field and value (exit 2).
#[test]
fn bad_fault_values_are_refused_with_the_field_named() {
    for (set, field) in [
        ("stage1.fault_depth=1.5", "stage1.fault_depth"),
        ("stage1.fault_planet=4", "stage1.fault_planet"),
        ("stage1.fault_member=\"carrier\"", "stage1.fault_member"),
        ("stage1.fault_width=-1", "stage1.fault_width"),
    ] {
        let o = gearsweep(&["spectrum", "--preset", "feki2017-case1", "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        let e = stderr(&o);
        assert!(e.contains(field) && e.lines().count() == 1, "{set}: {e}");
    }
    // A dip wider than the planet's half turn (Zp / 2 = 32 mesh periods).
    let o = gearsweep(&[
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.fault_member=\"planet\"",
        "--set",
        "stage1.fault_depth=0.5",
        "--set",
        "stage1.fault_width=40",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("stage1.fault_width = 40"),
        "{}",
        stderr(&o)
    );
}

/// Case 1's stage 1 alone (group A, equal loads) with a sun fault of `depth`.
fn single_stage_sun_fault(depth: f64) -> Design {
    let mut gb = gearbox("feki2017-case1");
    gb.stage2 = None;
    gb.stage1.fault_member = gearsweep::gearbox::FaultMember::Sun;
    gb.stage1.fault_depth = depth;
    gb.stage1.fault_width = 1.5;
    gb.validate().unwrap()
}

/// Newmark (`lumped.method = "newmark"`) runs a faulty design with the dips in time, and its
/// fault lines follow the physics: the equally spaced, equally loaded set turns the sun
/// fault into the same selection rule as the phenomenological model (a fault line survives
/// only where `k Zr + q - r = 0 mod N`: planet `i`'s response is planet 1's delayed by the
/// whole number of mesh periods the dip takes to reach it), and for small depths the fault
/// lines grow linearly with the depth (first-order perturbation: twice the depth, twice the
/// line, to O(depth)).
#[test]
fn the_lumped_model_runs_a_faulty_design_by_newmark_with_the_fault_physics() {
    let range = range(3);
    let run = |depth: f64| {
        let mut d = single_stage_sun_fault(depth);
        d.lumped.method = gearsweep::gearbox::LumpedMethod::Newmark;
        let o = gearsweep::lumped::solve(&d, &range).unwrap();
        assert_eq!(o.method, gearsweep::gearbox::LumpedMethod::Newmark);
        o.lines
    };
    let (a, b, c) = (run(0.005), run(0.01), run(0.02));
    let top = b
        .iter()
        .filter(|x| x.r != 0)
        .map(|x| x.amplitude)
        .fold(0.0, f64::max);
    let (zr, n) = (150, 3);
    let (mut kept, mut fault_lines) = (0, 0);
    let mut worst_cancelled = 0.0f64;
    for ((x, y), z) in a.iter().zip(&b).zip(&c) {
        assert_eq!((x.k, x.q, x.l, x.r), (z.k, z.q, z.l, z.r));
        if x.r == 0 {
            continue;
        }
        fault_lines += 1;
        if (y.k * zr + y.q - y.r).rem_euclid(n) != 0 {
            worst_cancelled = worst_cancelled.max(y.amplitude / top);
            continue;
        }
        if y.amplitude > 1e-3 * top {
            // A(d) = a d + b d^2: the ratio's departure from 2 halves with the depth.
            let (low, high) = (
                y.amplitude / x.amplitude - 2.0,
                z.amplitude / y.amplitude - 2.0,
            );
            assert!(
                (low - 0.5 * high).abs() < 0.1 * high.abs() + 2e-4,
                "{y:?}: departures {low:e} and {high:e} are not first order in the depth"
            );
            kept += 1;
        }
    }
    eprintln!(
        "lumped sun fault: {fault_lines} fault lines, {kept} strong ones linear in the depth to first order, cancelled ones at most {worst_cancelled:.1e} of the strongest"
    );
    assert!(kept > 10);
    // The cancelled ones sit at the Newmark record's floor (the transient's residue, 1.5e-8
    // of the mesh line, is ~1e-6 of these weak fault lines), four decades below the strong.
    assert!(worst_cancelled < 1e-5, "{worst_cancelled:e}");
}

/// The dataset commands read a line `K,Q,L` as the fault-free one (`r = 0`), not a fault
/// order of the same `(k, q, l)`: `summary` over `sweeps/faults.toml` gives, per group, the
/// mean of the mesh line's amplitudes the model computes directly for each job.
#[test]
fn summary_over_a_fault_dataset_reads_the_fault_free_line() {
    let d = fresh_dir("faults", "summary");
    let out = d.join("faults");
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/faults.toml");
    let o = run_sweep(spec, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = gearsweep(&[
        "summary",
        out.to_str().unwrap(),
        "--line",
        "1,0,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let range = range(6);
    for (zr, group) in [(150, "A"), (152, "B")] {
        let mut want = Vec::new();
        for member in ["sun", "planet", "ring"] {
            for depth in [0.0, 0.1, 0.3, 0.6] {
                let design = design(
                    "feki2017-case1",
                    &[
                        "assembly=\"warn\"",
                        &format!("stage1.ring_teeth={zr}"),
                        &format!("stage1.fault_member=\"{member}\""),
                        &format!("stage1.fault_depth={depth}"),
                    ],
                );
                // `summary` reads the sensor at the line's frequency by default, where the
                // table has a row of the line (a line the phasing cancels has none: 0).
                let lines = Model::new(&design, &range).spectrum(false);
                let mesh = lines
                    .iter()
                    .find(|l| (l.stage, l.k, l.q, l.l, l.r) == (1, 1, 0, 0, 0));
                want.push(mesh.map_or(0.0, |l| l.sensor_amplitude));
            }
        }
        let mean = want.iter().sum::<f64>() / want.len() as f64;
        let row = v["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["by"] == "group" && r["value"] == group)
            .unwrap_or_else(|| panic!("no group {group} row"));
        let got = row["amplitude"]["mean"].as_f64().unwrap();
        assert!(
            (got - mean).abs() <= 1e-12 * mean + 1e-15,
            "group {group}: summary {got}, model {mean}"
        );
    }
}

/// A faulty design's lumped time signal is its Newmark record's steady state: sampled at the
/// record's own rate over one exact period `1 / f0`, its FFT gives back every line the Newmark
/// job read (amplitude and phase, each referred to `t = 0` by its own code path); between the
/// record's samples (any other rate) it is the record's trigonometric interpolation, the
/// exact Fourier sum of the steady state the step resolves, which the windowed sinc reads to
/// 1e-7 of the signal's peak (measured 3.7e-8).
#[test]
fn a_faulty_lumped_signal_is_the_newmark_steady_state() {
    use rustfft::num_complex::Complex64;
    use std::f64::consts::{PI, TAU};
    let range = range(3);
    let d = single_stage_sun_fault(0.3);
    let o = gearsweep::lumped::newmark::run(&d, &range).unwrap();
    let m = o.plan.record_steps as usize;
    let f0 = o.series[0].base_hz;
    assert_eq!(o.series[0].values.len(), m);
    assert!((m as f64 * o.plan.dt * f0 - 1.0).abs() < 1e-12);
    let x = o.series[0].sample(m as f64 * f0, m);
    let mut bins: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(m)
        .process(&mut bins);
    let top = o.lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for l in &o.lines {
        let b = (l.freq_hz / f0).round() as i64;
        assert!((b as f64 * f0 - l.freq_hz).abs() < 1e-6 * f0, "{l:?}");
        let c = bins[b.rem_euclid(m as i64) as usize] / m as f64;
        let amp = if b == 0 { c.norm() } else { 2.0 * c.norm() };
        worst = worst.max((amp - l.amplitude).abs() / top);
        if l.amplitude > 1e-6 * top && b != 0 {
            let dphi = (c.arg() - l.phase_rad + PI).rem_euclid(TAU) - PI;
            assert!(
                dphi.abs() < 1e-6,
                "{l:?}: phase {} against {}",
                c.arg(),
                l.phase_rad
            );
        }
    }
    assert!(worst < 1e-9, "{worst:e}");
    // Between the samples: the exact Fourier sum of the record at instants off its grid
    // (`bins` is the record's DFT, referred to t = 0).
    let peak = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let rate = 20_000.0;
    let times: Vec<usize> = (0..40).map(|i| 1 + i * 997).collect();
    let got = o.series[0].sample(rate, times.last().unwrap() + 1);
    let mut worst_between = 0.0f64;
    for &n in &times {
        let t = n as f64 / rate;
        let exact: f64 = (0..=m / 2)
            .map(|b| {
                let w = if b == 0 || (m.is_multiple_of(2) && b == m / 2) {
                    1.0
                } else {
                    2.0
                };
                let turns = (b as f64 * f0 * t).rem_euclid(1.0);
                w * (bins[b] / m as f64 * Complex64::from_polar(1.0, TAU * turns)).re
            })
            .sum();
        worst_between = worst_between.max((got[n] - exact).abs() / peak);
    }
    eprintln!(
        "faulty lumped signal: {m} samples a period, {} lines, worst amplitude error {worst:.1e} of the strongest, between samples {worst_between:.1e} of the peak",
        o.lines.len()
    );
    assert!(worst_between < 1e-7, "{worst_between:e}");
}

/// A stage-1 sun fault reaches the stage-2 sensor signal through the shaft (the stage-1
/// carrier is the stage-2 sun), and the lumped line table carries it there: stage-2 lines
/// `(k, q, l, r)` at `k fm2 + q fc2 + l fm1 + r fm1 / Zs1`, the kinematic frequencies worked
/// out here from the design's speeds and the sun's 21 teeth (the default method, harmonic
/// balance, which matches Newmark on these lines:
/// [`harmonic_balance_matches_newmark_on_a_two_stage_fault`]). That the response at those
/// bins is the fault's and not a healthy line's sharing the bin: the strong ones (not
/// cancelled by stage 2's planet phasing) grow linearly with the depth to first order (as on
/// stage 1,
/// [`the_lumped_model_runs_a_faulty_design_by_newmark_with_the_fault_physics`]).
#[test]
fn a_stage_1_fault_shows_on_the_stage_2_lumped_lines_at_its_kinematic_frequencies() {
    let range = range(3);
    let faulty = |depth: f64| {
        design(
            "feki2017-case1",
            &[
                "stage1.fault_member=\"sun\"",
                &format!("stage1.fault_depth={depth}"),
                "stage1.fault_width=1.5",
            ],
        )
    };
    let run = |depth: f64| {
        gearsweep::lumped::solve(&faulty(depth), &range)
            .unwrap()
            .lines
    };
    let (a, b, c) = (run(0.02), run(0.04), run(0.08));
    let d = faulty(0.04);
    let (s1, s2) = (&d.stages[0], &d.stages[1]);
    let stage2: Vec<usize> = (0..b.len()).filter(|&i| b[i].stage == 2).collect();
    let top2 = stage2.iter().map(|&i| b[i].amplitude).fold(0.0, f64::max);
    let top = stage2
        .iter()
        .filter(|&&i| b[i].r != 0)
        .map(|&i| b[i].amplitude)
        .fold(0.0, f64::max);
    // A floor well above the harmonic balance's (its truncation tolerance is 1e-10 of the
    // strongest line) and at Newmark's (its transient's residue, 1.5e-8 of the mesh line).
    let floor = 2e-8 * top2;
    let (mut fault_lines, mut kept) = (0, 0);
    for &i in &stage2 {
        let (x, y, z) = (&a[i], &b[i], &c[i]);
        assert_eq!((x.k, x.q, x.l, x.r), (z.k, z.q, z.l, z.r));
        let f = f64::from(y.k) * s2.mesh_hz
            + f64::from(y.q) * s2.carrier_hz
            + f64::from(y.l) * s1.mesh_hz
            + f64::from(y.r) * s1.mesh_hz / 21.0;
        assert!(
            (y.freq_hz - f.abs()).abs() <= 1e-9 * f.abs().max(1.0),
            "{y:?}: want {f}"
        );
        if y.r == 0 {
            continue;
        }
        fault_lines += 1;
        // The carried orders take stage 2's planet phasing of `(k, q)`: where it cancels, the
        // bin holds no fault response (only the floor or a line of another label at that
        // frequency, read as the Newmark record's bin is).
        // An additive floor `e` on each amplitude moves `low - high / 2` by about `4.5 e / x`.
        if y.phasing > 0.5 && x.amplitude > 100.0 * floor {
            let (low, high) = (
                y.amplitude / x.amplitude - 2.0,
                z.amplitude / y.amplitude - 2.0,
            );
            let tol = 0.1 * high.abs() + 6.0 * floor / x.amplitude;
            assert!(
                (low - 0.5 * high).abs() < tol,
                "{y:?}: departures {low:e} and {high:e} are not first order in the depth (within {tol:e})"
            );
            kept += 1;
        }
    }
    eprintln!(
        "stage-1 sun fault on stage 2: {fault_lines} fault lines, the strongest {:.1e} of stage 2's strongest line, {kept} strong ones linear in the depth to first order",
        top / top2
    );
    assert_eq!(fault_lines, 2 * 3 * range.lumped_line_count(2) / 2);
    // Well above the record's floor (1.5e-8 of the mesh line): the fault's own response.
    assert!(top > 1e-6 * top2, "{top:e} against {top2:e}");
    assert!(kept > 10, "{kept}");
}

/// A single-stage case 1 with a fault on `member` of depth 0.3.
fn single_stage_fault(member: &str) -> Design {
    let mut gb = gearbox("feki2017-case1");
    gb.stage2 = None;
    gb.stage1.fault_member = match member {
        "sun" => gearsweep::gearbox::FaultMember::Sun,
        "planet" => gearsweep::gearbox::FaultMember::Planet,
        _ => gearsweep::gearbox::FaultMember::Ring,
    };
    gb.stage1.fault_depth = 0.3;
    gb.stage1.fault_width = 1.5;
    gb.validate().unwrap()
}

/// Newmark's lines of `gb` at `1 / divide` of its default step, three times its transient.
fn newmark_at(d: &Design, divide: f64) -> Vec<Line> {
    let sys = gearsweep::lumped::system::System::new(d);
    let p = gearsweep::lumped::newmark::plan(d, &sys).unwrap();
    let mut d = d.clone();
    d.lumped.dt_s = p.dt / divide;
    d.lumped.transient_s = 3.0 * p.transient_steps as f64 * p.dt;
    gearsweep::lumped::newmark::run(&d, &range(3))
        .unwrap()
        .lines
}

/// Case 1 with a fault of depth 0.3 on `member` of stage `stage`.
fn case1_fault(stage: u8, member: &str) -> Design {
    design(
        "feki2017-case1",
        &[
            &format!("stage{stage}.fault_member=\"{member}\""),
            &format!("stage{stage}.fault_depth=0.3"),
        ],
    )
}

/// A line's complex coefficient.
fn phasor(l: &Line) -> rustfft::num_complex::Complex64 {
    rustfft::num_complex::Complex64::from_polar(l.amplitude, l.phase_rad)
}

/// The stored Newmark reference `name` extrapolated to a zero step (second order:
/// `(4 c_(dt/4) - c_(dt/2)) / 3`; [`reference`]).
fn newmark_extrapolated(name: &str) -> Vec<Line> {
    reference::load(name).extrapolated()
}

/// Recomputes the stored reference `name` of `d` and checks it against the file.
fn regenerate(name: &str, about: &str, d: &Design) {
    // The two steps on two threads: the slow tier's longest test is this one.
    let (half, quarter) = std::thread::scope(|s| {
        let half = s.spawn(|| newmark_at(d, 2.0));
        let quarter = newmark_at(d, 4.0);
        (half.join().unwrap(), quarter)
    });
    let (half, quarter) = (
        reference::mesh_lines(&half),
        reference::mesh_lines(&quarter),
    );
    reference::check_regenerated(name, about, &half, &quarter);
}

#[test]
#[ignore = "slow: recomputes three stored Newmark references (about 60 s)"]
fn regenerate_newmark_references_single_stage_faults() {
    for member in ["sun", "planet", "ring"] {
        regenerate(
            &format!("single-stage-{member}-fault"),
            &format!("case 1 without stage 2, a {member} fault of depth 0.3 and width 1.5"),
            &single_stage_fault(member),
        );
    }
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 45 s)"]
fn regenerate_newmark_reference_case1_stage1_sun_fault() {
    regenerate(
        "case1-stage1-sun-fault",
        "case 1 with a stage-1 sun fault of depth 0.3",
        &case1_fault(1, "sun"),
    );
}

#[test]
#[ignore = "slow: recomputes a stored Newmark reference (about 30 s)"]
fn regenerate_newmark_reference_case1_stage2_sun_fault() {
    regenerate(
        "case1-stage2-sun-fault",
        "case 1 with a stage-2 sun fault of depth 0.3",
        &case1_fault(2, "sun"),
    );
}

/// Harmonic balance against Newmark on stage `stage` of a faulty design: the worst relative
/// error `|c - c_ref| / |c_ref|` of the lines within 20 dB and within 60 dB of the stage's
/// strongest, and the worst error of its fault lines (`r != 0`) relative to its strongest
/// fault line.
fn hb_against(hb: &[Line], reference: &[Line], stage: u8) -> (f64, f64, f64) {
    let own = |l: &&Line| l.stage == stage;
    let top = reference
        .iter()
        .filter(own)
        .map(|l| l.amplitude)
        .fold(0.0, f64::max);
    let top_f = reference
        .iter()
        .filter(own)
        .filter(|l| l.r != 0)
        .map(|l| l.amplitude)
        .fold(0.0, f64::max);
    let (mut w20, mut w60, mut wf) = (0.0f64, 0.0f64, 0.0f64);
    // The references hold the mesh lines `k >= 1` ([`reference::mesh_lines`]).
    let hb = reference::mesh_lines(hb);
    for (a, b) in hb.iter().zip(reference).filter(|(a, _)| a.stage == stage) {
        assert_eq!((a.stage, a.k, a.q, a.l, a.r), (b.stage, b.k, b.q, b.l, b.r));
        assert!((a.freq_hz - b.freq_hz).abs() <= 1e-9 * b.freq_hz.max(1.0));
        let e = (phasor(a) - phasor(b)).norm();
        if b.amplitude >= 0.1 * top {
            w20 = w20.max(e / b.amplitude);
        }
        if b.amplitude >= 1e-3 * top {
            w60 = w60.max(e / b.amplitude);
        }
        if a.r != 0 {
            wf = wf.max(e / top_f);
        }
    }
    (w20, w60, wf)
}

/// The harmonic balance carries a tooth fault's orders (issue 16: the faulty stage's axis
/// counts orders of `fm / Z`) and gives Newmark's lines, Newmark extrapolated to a zero step
/// (the independent method: the dips stepped through in time). Single-stage case 1 with a
/// sun, a planet and a ring fault of depth 0.3: within 20 dB to 1e-6 and within 60 dB to
/// 1e-5 (the bounds of the healthy comparison, `tests/lumped_harmonic.rs`; measured 4e-8 and
/// 6e-7), the fault lines to 1e-6 of the strongest fault line (measured 1.1e-7). Before
/// Newmark's step times were products (`newmark::next_time`), its running sum of steps drifted
/// over the planet fault's 10^6-step record and the two differed by 2e-4 near the mesh line.
#[test]
fn harmonic_balance_carries_tooth_faults_and_matches_newmark() {
    let r = range(3);
    for member in ["sun", "planet", "ring"] {
        let d = single_stage_fault(member);
        let o = gearsweep::lumped::solve(&d, &r).unwrap();
        // A ring fault (its dips at the carrier frequency) leaves the Newmark record as short
        // as a healthy design's: Newmark is the cheaper method, and the job runs by it.
        let want = if member == "ring" {
            gearsweep::gearbox::LumpedMethod::Newmark
        } else {
            gearsweep::gearbox::LumpedMethod::HarmonicBalance
        };
        assert_eq!(o.method, want, "{member}: {}", o.summary);
        let hb = gearsweep::lumped::harmonic::run(&d, &r).unwrap();
        let reference = newmark_extrapolated(&format!("single-stage-{member}-fault"));
        let (w20, w60, wf) = hb_against(&hb.lines, &reference, 1);
        eprintln!(
            "{member} fault, harmonic balance against Newmark extrapolated: 20 dB {w20:.1e}, 60 dB {w60:.1e}, fault lines {wf:.1e} of the strongest ({} points, {} iterations; the job: {})",
            hb.points, hb.iterations, o.summary
        );
        assert!(w20 < 1e-6 && w60 < 1e-5, "{member}: {w20:e} {w60:e}");
        assert!(wf < 1e-6, "{member}: fault lines {wf:e}");
        if member != "ring" {
            assert!(o.lines.iter().any(|l| l.r != 0 && l.amplitude > 1e-3));
        }
    }
}

/// The same on the two-stage case 1 with a stage-1 sun fault: both stages' lines, the
/// stage-2 lines with stage 1's fault orders (carried through the shaft) among them. Within
/// 20 dB to 1e-6 and 60 dB to 1e-5 on each stage (measured 4.7e-8 and 1.3e-6); the fault
/// lines to 1e-5 of each stage's strongest fault line (the stage-2 ones are 1e-3 of stage 2's
/// strongest line, near Newmark's floor).
#[test]
fn harmonic_balance_matches_newmark_on_a_two_stage_fault() {
    let r = range(3);
    let d = case1_fault(1, "sun");
    let o = gearsweep::lumped::solve(&d, &r).unwrap();
    assert_eq!(o.method, gearsweep::gearbox::LumpedMethod::HarmonicBalance);
    let reference = newmark_extrapolated("case1-stage1-sun-fault");
    for stage in [1, 2] {
        let (w20, w60, wf) = hb_against(&o.lines, &reference, stage);
        eprintln!(
            "case 1 sun fault, stage {stage}: 20 dB {w20:.1e}, 60 dB {w60:.1e}, fault lines {wf:.1e} of the strongest ({})",
            o.summary
        );
        assert!(w20 < 1e-6 && w60 < 1e-5, "stage {stage}: {w20:e} {w60:e}");
        assert!(wf < 1e-5, "stage {stage}: fault lines {wf:e}");
    }
}

/// A two-stage ring fault (`Z = Zr = 150`: its dips repeat at the carrier frequency) would
/// refine the stage-1 axis 150 times, a first lattice of 150 000 points (9.5 s, 2 GB),
/// while its Newmark record is no longer than a healthy design's (1 s and 33 MB): the
/// harmonic balance declines it (`HbSettings::max_fault_points`), the record's length makes
/// Newmark the cheaper method (`solve::newmark_is_cheaper`), and the job runs by Newmark,
/// its outcome saying why, with exactly Newmark's lines. So does case 1's stage-2 sun fault,
/// whose period divides the healthy record too (harmonic balance 3.0 s, Newmark 0.7 s).
#[test]
fn a_two_stage_ring_fault_runs_by_newmark_and_says_why() {
    let r = range(3);
    let d = case1_fault(1, "ring");
    let e = gearsweep::lumped::harmonic::run(&d, &r).unwrap_err();
    assert!(
        matches!(
            e,
            gearsweep::lumped::harmonic::HbError::Fault { stage: 1, .. }
        ),
        "{e}"
    );
    let o = gearsweep::lumped::solve(&d, &r).unwrap();
    assert_eq!(o.method, gearsweep::gearbox::LumpedMethod::Newmark);
    assert!(o.summary.contains("cheaper"), "{}", o.summary);
    assert_eq!(
        o.lines,
        gearsweep::lumped::newmark::run(&d, &r).unwrap().lines
    );
    let d = case1_fault(2, "sun");
    assert!(gearsweep::lumped::solve::newmark_is_cheaper(&d).is_some());
    // A stage-1 sun fault lengthens the record 7 times: harmonic balance.
    let d = case1_fault(1, "sun");
    assert!(gearsweep::lumped::solve::newmark_is_cheaper(&d).is_none());
}

/// A stage-2 fault on the harmonic balance (its axis `l` refined, its contacts convolved
/// down the lattice's columns) against Newmark extrapolated to a zero step: case 1 with a
/// stage-2 sun fault (`Z = 27`). Newmark is the cheaper method for this one (its record is a
/// healthy design's; the harmonic balance takes 3.0 s), which makes it the cheap reference
/// here; the harmonic balance is run directly. Bounds as above (measured 1.3e-8 and 5.8e-7
/// on stage 1, 5.1e-8 and 1.2e-6 on stage 2, fault lines 3.6e-8). A stage-2 planet fault
/// (`Z = 31`, record 31 times longer) is one the jobs run by harmonic balance.
#[test]
fn harmonic_balance_matches_newmark_on_a_stage_2_fault() {
    let r = range(3);
    let d = case1_fault(2, "sun");
    let hb = gearsweep::lumped::harmonic::run(&d, &r).unwrap();
    assert_eq!(hb.fault_teeth, [1, 27]);
    let reference = newmark_extrapolated("case1-stage2-sun-fault");
    for stage in [1, 2] {
        let (w20, w60, wf) = hb_against(&hb.lines, &reference, stage);
        eprintln!(
            "case 1 stage-2 sun fault, stage {stage}: 20 dB {w20:.1e}, 60 dB {w60:.1e}, fault lines {wf:.1e} of the strongest ({} points, {} iterations)",
            hb.points, hb.iterations
        );
        assert!(w20 < 1e-6 && w60 < 1e-5, "stage {stage}: {w20:e} {w60:e}");
        if stage == 2 {
            assert!(wf < 1e-6, "fault lines {wf:e}");
        }
    }
    let planet = case1_fault(2, "planet");
    assert!(gearsweep::lumped::solve::newmark_is_cheaper(&planet).is_none());
}
