//! The sensor reading (`sensor_amplitude`, `sensor_phase_rad`, `shared`): what a sensor
//! measures at each line's frequency, against independent measurements: the FFT of the
//! written time signal over one exact period (both models), and the harmonic balance against
//! Newmark.

use crate::common::{design, fresh_dir, gearsweep, stderr};
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use gearsweep::spectrum::OutputRange;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use rustfft::num_complex::Complex64;
use std::path::Path;

/// Case 1 with stage 2 as 30/30/90 and four planets: stage 2's lines share frequencies with
/// stage 1's (the design with commensurate stages).
const COMMENSURATE: [&str; 3] = [
    "stage2.planets=4",
    "stage2.sun_teeth=30",
    "stage2.planet_teeth=30",
];

/// One row of `spectrum --csv`: stage, k, q, l, r, freq, amplitude, phase, sensor amplitude,
/// sensor phase, shared.
#[derive(Debug, Clone)]
struct Row {
    stage: u8,
    k: i32,
    q: i32,
    l: i32,
    freq_hz: f64,
    amplitude: f64,
    phase_rad: f64,
    sensor_amplitude: f64,
    sensor_phase_rad: f64,
    shared: u16,
}

fn spectrum_rows(args: &[&str]) -> Vec<Row> {
    let mut all = vec!["spectrum", "--csv", "--all"];
    all.extend_from_slice(args);
    let o = gearsweep(&all);
    assert!(o.status.success(), "{all:?}: {}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (st, k, q, l) = (at("stage"), at("k"), at("q"), at("l"));
    let (f, a, p) = (at("freq_hz"), at("amplitude"), at("phase_rad"));
    let (sa, sp, sh) = (at("sensor_amplitude"), at("sensor_phase_rad"), at("shared"));
    lines
        .map(|line| {
            let c: Vec<&str> = line.split(',').collect();
            let num = |i: usize| c[i].parse::<f64>().unwrap();
            Row {
                stage: c[st].parse().unwrap(),
                k: c[k].parse().unwrap(),
                q: c[q].parse().unwrap(),
                l: c[l].parse().unwrap(),
                freq_hz: num(f),
                amplitude: num(a),
                phase_rad: num(p),
                sensor_amplitude: num(sa),
                sensor_phase_rad: num(sp),
                shared: c[sh].parse().unwrap(),
            }
        })
        .collect()
}

fn column(path: &Path, name: &str) -> Vec<f64> {
    let r = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(path).unwrap())
        .unwrap()
        .build()
        .unwrap();
    r.flat_map(|b| {
        let b = b.unwrap();
        b.column_by_name(name)
            .unwrap()
            .as_primitive::<Float64Type>()
            .values()
            .to_vec()
    })
    .collect()
}

/// Every row's sensor reading equals the FFT bin of one exact period of the signal that
/// `gearsweep signal` writes, to 1e-9 of the strongest line, in both models, on a design whose
/// stages share frequencies; rows at one frequency read one value and count each other.
#[test]
fn the_sensor_reading_of_every_row_is_the_fft_of_the_written_signal() {
    let dir = fresh_dir("sensor_reading", "fft");
    let mut sets: Vec<String> = Vec::new();
    for s in COMMENSURATE {
        sets.push("--set".into());
        sets.push(s.into());
    }
    let d = design("feki2017-case1", &COMMENSURATE);
    let f0 = gearsweep::phenomenological::Model::new(&d, &OutputRange::default())
        .grid()
        .base_hz;
    let m: usize = 1 << 18;
    let rate = m as f64 * f0;
    for model in ["phenomenological", "lumped"] {
        let mut args: Vec<&str> = vec!["--preset", "feki2017-case1", "--model", model];
        args.extend(sets.iter().map(String::as_str));
        let rows = spectrum_rows(&args);
        let out = dir.join(format!("{model}.parquet"));
        let (r, s) = (format!("{rate:?}"), format!("{:?}", 1.0 / f0));
        let mut sig = vec!["signal", "--rate", &r, "--seconds", &s, "-o"];
        sig.push(out.to_str().unwrap());
        sig.extend_from_slice(&args);
        let o = gearsweep(&sig);
        assert!(o.status.success(), "{sig:?}: {}", stderr(&o));
        let x = column(&out, "sensor");
        assert_eq!(x.len(), m, "{model}");
        let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        rustfft::FftPlanner::new()
            .plan_fft_forward(m)
            .process(&mut buf);
        let max = rows.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        let (mut worst, mut worst_own, mut shared) = (0.0f64, 0.0f64, 0);
        for l in &rows {
            let idx = (l.freq_hz / f0).round() as usize;
            let bin = 2.0 * buf[idx % m] / m as f64;
            let read = Complex64::from_polar(l.sensor_amplitude, l.sensor_phase_rad);
            let err = (read - bin).norm() / max;
            worst = worst.max(err);
            assert!(
                err < 1e-9,
                "{model} stage {} ({}, {}, {}) at {} Hz: sensor {read}, FFT {bin}: {err:e}",
                l.stage,
                l.k,
                l.q,
                l.l,
                l.freq_hz
            );
            let same = rows
                .iter()
                .filter(|o| (o.freq_hz - l.freq_hz).abs() <= 1e-9 * l.freq_hz)
                .count();
            assert_eq!(usize::from(l.shared), same, "{model} {l:?}");
            shared += usize::from(l.shared > 1);
            let own = Complex64::from_polar(l.amplitude, l.phase_rad);
            if l.shared == 1 {
                worst_own = worst_own.max((own - read).norm() / max);
            }
        }
        // The lumped stage 2 carries stage 1's orders: its rows meet stage 1's.
        if model == "lumped" {
            assert!(shared > 10, "{model}: {shared} rows share a frequency");
        }
        eprintln!(
            "{model}: {} rows, {shared} sharing a frequency; sensor against the FFT {worst:.1e}, alone rows' own against their sensor {worst_own:.1e} of the strongest",
            rows.len()
        );
    }
}

/// The harmonic balance and Newmark read the same sensor: on the two designs (stage 2
/// commensurate with stage 1; case 1 itself, whose stage-1 mesh line shares its frequency with
/// stage 2's cross-stage line) every line within 20 dB of the strongest agrees to Newmark's
/// step error at its default step (documented: 7e-4 on those lines), and the mesh line of
/// case 1 reads the sum (about 535 N, not the 558 N of its own row).
#[test]
fn harmonic_balance_and_newmark_read_the_same_sensor() {
    for (name, sets) in [("commensurate", &COMMENSURATE[..]), ("case 1", &[][..])] {
        let mut args: Vec<String> = vec!["--preset".into(), "feki2017-case1".into()];
        args.extend(["--model".into(), "lumped".into()]);
        for s in sets {
            args.push("--set".into());
            args.push((*s).into());
        }
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let hb = spectrum_rows(&a);
        let mut nm_args = a.clone();
        nm_args.extend(["--set", "lumped.method=\"newmark\""]);
        let nm = spectrum_rows(&nm_args);
        assert_eq!(hb.len(), nm.len(), "{name}");
        let max = hb.iter().map(|l| l.sensor_amplitude).fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for (h, n) in hb.iter().zip(&nm) {
            assert_eq!((h.stage, h.k, h.q, h.l), (n.stage, n.k, n.q, n.l));
            if h.sensor_amplitude < 0.1 * max {
                continue;
            }
            let (x, y) = (
                Complex64::from_polar(h.sensor_amplitude, h.sensor_phase_rad),
                Complex64::from_polar(n.sensor_amplitude, n.sensor_phase_rad),
            );
            let err = (x - y).norm() / h.sensor_amplitude;
            worst = worst.max(err);
            assert!(err < 2e-3, "{name} {h:?} against Newmark {n:?}: {err:e}");
        }
        eprintln!("{name}: harmonic balance against Newmark, within 20 dB: {worst:.1e}");
        if sets.is_empty() {
            let mesh = hb
                .iter()
                .find(|l| (l.stage, l.k, l.q, l.l) == (1, 1, 0, 0))
                .unwrap();
            assert!((mesh.amplitude - 558.3).abs() < 0.5, "{mesh:?}");
            assert!((mesh.sensor_amplitude - 535.0).abs() < 2.0, "{mesh:?}");
        }
    }
}
