//! The fixed sensor path routed (`sensor.path = "fixed"`, `"window+fixed"`): the CLI's rows
//! against `harmonic::fixed_lines` called directly, the row-by-row sum of the window and the
//! fixed rows, the sensor reading against the rows' sum by frequency, Parker's rule through
//! the CLI, and a sweep over every path.

use crate::common;

use arrow_array::cast::AsArray;
use arrow_array::types::UInt8Type;
use common::{design, fresh_dir, gearsweep, stderr, stdout};
use gearsweep::lumped::harmonic::{fixed_lines, fixed_lines_by, steady_state, Reading};
use gearsweep::sensor::fixed::{Direction, FixedStage};
use gearsweep::spectrum::{Line, OutputRange};
use rustfft::num_complex::Complex64;
use std::collections::HashMap;

/// A row of `spectrum --csv`: (sensor, stage, k, q, l) -> (freq, amplitude, phase,
/// sensor_amplitude, sensor_phase).
type Rows = HashMap<(u8, u8, i32, i32, i32), [f64; 5]>;

fn csv_rows(text: &str) -> Rows {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let c = [
        "sensor",
        "stage",
        "k",
        "q",
        "l",
        "freq_hz",
        "amplitude",
        "phase_rad",
        "sensor_amplitude",
        "sensor_phase_rad",
    ]
    .map(col);
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            let f = |i: usize| v[c[i]].parse::<f64>().unwrap();
            (
                (
                    v[c[0]].parse().unwrap(),
                    v[c[1]].parse().unwrap(),
                    v[c[2]].parse().unwrap(),
                    v[c[3]].parse().unwrap(),
                    v[c[4]].parse().unwrap(),
                ),
                [f(5), f(6), f(7), f(8), f(9)],
            )
        })
        .collect()
}

fn spectrum(preset: &str, sets: &[&str]) -> Rows {
    let mut args = vec![
        "spectrum", "--preset", preset, "--model", "lumped", "--csv", "--all",
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let o = gearsweep(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    csv_rows(&stdout(&o))
}

fn phasor(a: f64, p: f64) -> Complex64 {
    Complex64::from_polar(a, p)
}

const PATHS: [&str; 2] = ["sensor.angles_deg=[0, 90]", "stage1.sensor_angle_deg=20"];

/// `spectrum --model lumped` with the fixed path on case 2 (its stage 1, 22/65/152 with three
/// planets, has radial lines; two sensors, both directions) writes
/// `harmonic::fixed_lines` of each sensor (angle: the stage's plus `angles_deg[j]`, gain 1;
/// tangential negated: the parameter's sense is the carrier's, clockwise), to 1e-12 of the
/// strongest row; the sensor reading of each row is every ring term at its frequency (the bin
/// reading, to 1e-9), which is the sum of the rows there for the radial direction; the
/// tangential rows miss ring terms (printed: the gap).
#[test]
fn fixed_rows_are_the_harmonic_balance_fixed_lines() {
    for (dir, name, sign) in [
        (Direction::Radial, "radial", 1.0),
        (Direction::Tangential, "tangential", -1.0),
    ] {
        let set = format!("sensor.direction=\"{name}\"");
        let sets = ["sensor.path=\"fixed\"", PATHS[0], PATHS[1], &set];
        let rows = spectrum("feki2017-case2", &sets);
        let d = design("feki2017-case2", &sets);
        let range = OutputRange::default();
        let st = steady_state(&d, &range).unwrap();
        let mut top: f64 = 0.0;
        let mut worst: f64 = 0.0;
        let mut worst_reading: f64 = 0.0;
        let mut worst_bin: f64 = 0.0;
        let mut count = 0;
        for (j, off) in [0.0f64, 90.0].into_iter().enumerate() {
            let stages: Vec<FixedStage> = d
                .stages
                .iter()
                .map(|s| FixedStage {
                    angle_rad: s.sensor_angle_rad + off.to_radians(),
                    gain: sign,
                })
                .collect();
            let direct: Vec<Line> = fixed_lines(&d, &range, &st, &stages, dir);
            let mut sums: HashMap<i64, Complex64> = HashMap::new();
            let f0 = gearsweep::spectrum::LineList::lumped(&d, &range)
                .grid()
                .base_hz;
            for l in &direct {
                *sums.entry((l.freq_hz / f0).round() as i64).or_default() +=
                    phasor(l.amplitude, l.phase_rad);
            }
            // By bin: each row of a stage holds every term of its ring at its frequency.
            let mut bins: HashMap<i64, Complex64> = HashMap::new();
            let mut seen = std::collections::HashSet::new();
            for l in fixed_lines_by(&d, &range, &st, &stages, dir, Reading::Bin) {
                let x = (l.freq_hz / f0).round() as i64;
                if seen.insert((x, l.stage)) {
                    *bins.entry(x).or_default() += phasor(l.amplitude, l.phase_rad);
                }
            }
            for l in &direct {
                let x = (l.freq_hz / f0).round() as i64;
                let b = bins[&x];
                worst_bin = worst_bin.max(
                    (phasor(
                        rows[&(j as u8, l.stage, l.k, l.q, l.l)][3],
                        rows[&(j as u8, l.stage, l.k, l.q, l.l)][4],
                    ) - b)
                        .norm(),
                );
            }
            for l in &direct {
                let r = rows[&(j as u8, l.stage, l.k, l.q, l.l)];
                top = top.max(l.amplitude);
                worst = worst.max((phasor(r[1], r[2]) - phasor(l.amplitude, l.phase_rad)).norm());
                let s = sums[&((l.freq_hz / f0).round() as i64)];
                worst_reading = worst_reading.max((phasor(r[3], r[4]) - s).norm());
                count += 1;
            }
        }
        assert_eq!(count, rows.len());
        println!(
            "{name}: {count} rows, strongest {top:.4e} m/s^2, worst row {:.1e}; reading against the bin sum {:.1e}, against the rows' sum {:.1e} (of the strongest)",
            worst / top,
            worst_bin / top,
            worst_reading / top
        );
        assert!(top > 1e-3);
        assert!(worst <= 1e-12 * top, "{name}: {}", worst / top);
        assert!(worst_bin <= 1e-9 * top, "{name}: {}", worst_bin / top);
        if dir == Direction::Radial {
            // Radial: the rows hold every term of the rings at their frequencies.
            assert!(
                worst_reading <= 1e-9 * top,
                "{name}: {}",
                worst_reading / top
            );
        }
    }
}

/// A `"window+fixed"` row is the window row plus `fixed_gain` times the fixed row (complex,
/// both written by the CLI; case 2, tangential), to 1e-12 of the strongest; `fixed_gain =
/// 1000` N/(m/s^2) makes the two parts comparable.
#[test]
fn window_plus_fixed_is_the_sum_of_the_rows() {
    let gain = 1000.0;
    let g = format!("sensor.fixed_gain={gain}");
    let t = "sensor.direction=\"tangential\"";
    let c2 = "feki2017-case2";
    let window = spectrum(c2, &[PATHS[0], PATHS[1], t]);
    let fixed = spectrum(c2, &["sensor.path=\"fixed\"", PATHS[0], PATHS[1], t]);
    let both = spectrum(
        c2,
        &["sensor.path=\"window+fixed\"", PATHS[0], PATHS[1], t, &g],
    );
    assert_eq!(both.len(), window.len());
    let top = both.values().map(|r| r[1]).fold(0.0, f64::max);
    let (mut worst, mut fixed_top): (f64, f64) = (0.0, 0.0);
    for (key, r) in &both {
        let (w, f) = (window[key], fixed[key]);
        fixed_top = fixed_top.max(gain * f[1]);
        let sum = phasor(w[1], w[2]) + gain * phasor(f[1], f[2]);
        worst = worst.max((phasor(r[1], r[2]) - sum).norm());
    }
    println!(
        "window+fixed: {} rows, strongest {top:.4e}, strongest fixed part {fixed_top:.4e}, worst {:.1e} of the strongest",
        both.len(),
        worst / top
    );
    assert!(fixed_top > 1e-2 * top);
    assert!(worst <= 1e-12 * top, "{}", worst / top);
}

/// Parker's rule through the CLI: case 1's planets are equally spaced and in phase
/// (`Zr = 0 mod N` on both stages), so the radial fixed rows are exactly zero wherever
/// `|q| != 1`, and every row is zero or below 1e-9 of the strongest tangential row.
#[test]
fn radial_fixed_rows_keep_parker_s_rule() {
    let rows = spectrum("feki2017-case1", &["sensor.path=\"fixed\""]);
    let nonzero = rows
        .iter()
        .filter(|((_, _, _, q, _), r)| q.abs() != 1 && r[1] != 0.0)
        .count();
    let tangential = spectrum(
        "feki2017-case1",
        &["sensor.path=\"fixed\"", "sensor.direction=\"tangential\""],
    );
    let top_t = tangential.values().map(|r| r[1]).fold(0.0, f64::max);
    let top_r = rows.values().map(|r| r[1]).fold(0.0, f64::max);
    println!(
        "Parker: {} radial rows, {nonzero} nonzero with |q| != 1; strongest radial {top_r:.2e}, tangential {top_t:.4e} m/s^2",
        rows.len()
    );
    assert_eq!(nonzero, 0);
    assert!(top_t > 1e-3);
    assert!(top_r <= 1e-9 * top_t, "{top_r} {top_t}");
}

/// A sweep with `sensor.path` as an axis over its four values runs both models: every job
/// ok, rows of both sensors.
#[test]
fn a_sweep_over_every_path_runs() {
    let dir = fresh_dir("fixed_route", "sweep");
    let spec = "base = \"feki2017-case1\"\nmodels = [\"phenomenological\", \"lumped\"]\n\
         [gearbox]\nsensor.angles_deg = [0.0, 90.0]\n\
         [[axis]]\nparam = \"sensor.path\"\nvalues = [\"window\", \"cosine\", \"fixed\", \"window+fixed\"]\n";
    let out = common::dataset(&dir, "paths", spec, &[]);
    let mut jobs = 0;
    for b in common::parquet::read_batches(&out.join("jobs")) {
        let err = b.column_by_name("error").unwrap();
        assert_eq!(err.null_count(), b.num_rows(), "a job failed");
        jobs += b.num_rows();
    }
    let mut sensors = [0usize; 2];
    for b in common::parquet::read_batches(&out.join("sidebands")) {
        let s = b
            .column_by_name("sensor")
            .unwrap()
            .as_primitive::<UInt8Type>();
        for v in s.values() {
            sensors[usize::from(*v)] += 1;
        }
    }
    println!("sweep: {jobs} jobs ok, rows per sensor {sensors:?}");
    assert_eq!(jobs, 4);
    assert!(sensors[0] > 0 && sensors[0] == sensors[1]);
    std::fs::remove_dir_all(dir).ok();
}
