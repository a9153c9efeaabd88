//! `gearsweep signal`: the written time signal's FFT over one exact period equals the line
//! table (faulty and healthy), the three formats hold the same samples, the noise has the
//! asked SNR and is reproducible, a dataset job gives its design's signal, and bad input is
//! exit 2 with nothing written.

use crate::common;

use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use common::{fresh_dir, gearbox, gearsweep, stderr};
use gearsweep::phenomenological::Model;
use gearsweep::spectrum::OutputRange;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use rustfft::num_complex::Complex64;
use std::path::Path;

/// A column of a signal file.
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

fn ok(args: &[&str]) {
    let o = gearsweep(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

/// A single-stage gearbox file (case 2's group B stage 1, unequal loads) with `sets` on top.
fn single_stage(dir: &Path, name: &str, fault: Option<(&str, f64)>) -> std::path::PathBuf {
    let mut gb = gearbox("feki2017-case2");
    gb.stage2 = None;
    gb.stage1.load_share = Some(vec![1.0, 1.3, 0.8]);
    if let Some((member, depth)) = fault {
        gb.stage1.fault_member = match member {
            "sun" => gearsweep::gearbox::FaultMember::Sun,
            "planet" => gearsweep::gearbox::FaultMember::Planet,
            _ => gearsweep::gearbox::FaultMember::Ring,
        };
        gb.stage1.fault_depth = depth;
        gb.stage1.fault_width = 1.3;
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, toml::to_string(&gb).unwrap()).unwrap();
    path
}

/// The FFT of one exact period of the written signal (`seconds = 1 / f0`, `rate = M f0`)
/// equals every line of the table at its bin, to 1e-9 of the strongest line.
#[test]
fn the_fft_of_a_written_period_equals_the_line_table() {
    let d = fresh_dir("signal", "fft");
    for (name, fault) in [
        ("healthy", None),
        ("sun", Some(("sun", 0.4))),
        ("planet", Some(("planet", 0.6))),
        ("ring", Some(("ring", 0.5))),
    ] {
        let file = single_stage(&d, name, fault);
        let design =
            gearsweep::gearbox::load(&gearsweep::gearbox::Source::File(file.clone()), &[]).unwrap();
        let model = Model::new(&design, &OutputRange::default());
        let f0 = model.grid().base_hz;
        let m: usize = 1 << 18;
        let rate = m as f64 * f0;
        let out = d.join(format!("{name}.parquet"));
        ok(&[
            "signal",
            "--gearbox",
            file.to_str().unwrap(),
            "--rate",
            &format!("{rate:?}"),
            "--seconds",
            &format!("{:?}", 1.0 / f0),
            "-o",
            out.to_str().unwrap(),
        ]);
        let x = column(&out, "sensor");
        assert_eq!(x.len(), m, "{name}");
        let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        rustfft::FftPlanner::new()
            .plan_fft_forward(m)
            .process(&mut buf);
        let lines = model.spectrum(false);
        let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
        let mut worst = 0.0f64;
        for l in &lines {
            let idx = model.freq_index(l.stage, l.k.into(), l.q.into(), l.l.into(), l.r.into());
            let bin = buf[idx.rem_euclid(m as i64) as usize] / m as f64;
            let err = (model.coefficient_at(idx) - bin).norm() * 2.0 / max;
            worst = worst.max(err);
            assert!(err < 1e-9, "{name} {l:?}: {err:e}");
        }
        if fault.is_some_and(|(m, _)| m != "ring") {
            assert!(lines.iter().any(|l| l.r != 0), "{name}");
        }
        eprintln!("{name}: {} lines, worst {worst:.1e}", lines.len());
    }
}

/// Parquet, WAV and CSV hold the same samples; the tachometer is one pulse per input
/// revolution.
#[test]
fn the_three_formats_hold_the_same_samples_and_the_tachometer_counts_revolutions() {
    let d = fresh_dir("signal", "formats");
    let base = [
        "signal",
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.fault_member=\"planet\"",
        "--set",
        "stage1.fault_depth=0.3",
        "--rate",
        "4000",
        "--seconds",
        "2.5",
    ];
    let pq = d.join("s.parquet");
    let wav = d.join("s.wav");
    let csv = d.join("s.csv");
    for out in [&pq, &wav, &csv] {
        let mut args = base.to_vec();
        args.extend(["-o", out.to_str().unwrap()]);
        ok(&args);
    }
    let x = column(&pq, "sensor");
    let tach = column(&pq, "tach");
    let time = column(&pq, "time_s");
    assert_eq!(x.len(), 10_000);
    assert!((time[1] - 1.0 / 4000.0).abs() < 1e-15);
    // Rising edges: one per revolution of sun 1 (7.166 Hz over 2.5 s: 18 revolutions, the
    // first at t = 0).
    let rising =
        (1..tach.len()).filter(|&i| tach[i] > tach[i - 1]).count() + usize::from(tach[0] > 0.0);
    assert_eq!(rising, (7.166f64 * 2.5).ceil() as usize);
    // WAV: 32-bit float, two channels, the same samples as f32.
    let bytes = std::fs::read(&wav).unwrap();
    assert_eq!(&bytes[0..4], b"RIFF");
    assert_eq!(&bytes[8..12], b"WAVE");
    assert_eq!(u16::from_le_bytes([bytes[20], bytes[21]]), 3, "IEEE float");
    assert_eq!(u16::from_le_bytes([bytes[22], bytes[23]]), 2, "channels");
    assert_eq!(
        u32::from_le_bytes(bytes[24..28].try_into().unwrap()),
        4000,
        "rate"
    );
    let data = bytes
        .windows(4)
        .position(|w| w == b"data")
        .expect("a data chunk")
        + 8;
    assert_eq!(bytes.len() - data, 10_000 * 8);
    for (i, (&xs, &ts)) in x.iter().zip(&tach).enumerate().step_by(97) {
        let at = data + 8 * i;
        let s = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
        let t = f32::from_le_bytes(bytes[at + 4..at + 8].try_into().unwrap());
        assert_eq!((s, t), (xs as f32, ts as f32), "sample {i}");
    }
    // CSV: the same values to the last bit.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut rows = text.lines();
    assert_eq!(rows.next(), Some("time_s,sensor,tach"));
    let parsed: Vec<Vec<f64>> = rows
        .map(|r| r.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(parsed.len(), 10_000);
    for (i, r) in parsed.iter().enumerate() {
        assert_eq!(r, &vec![time[i], x[i], tach[i]], "row {i}");
    }
}

/// The noise has the asked SNR (over 1e5 samples, within 0.1 dB), the same seed gives the
/// same file and another seed another noise.
#[test]
fn noise_has_the_asked_snr_and_the_seed_reproduces_it() {
    let d = fresh_dir("signal", "noise");
    let write = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut args = vec![
            "signal",
            "--preset",
            "feki2017-case1",
            "--rate",
            "20000",
            "--seconds",
            "5",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        ok(&args);
        column(&out, "sensor")
    };
    let clean = write("clean.parquet", &[]);
    let a = write("a.parquet", &["--noise-snr-db", "6", "--seed", "11"]);
    let b = write("b.parquet", &["--noise-snr-db", "6", "--seed", "11"]);
    let c = write("c.parquet", &["--noise-snr-db", "6", "--seed", "12"]);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let p = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64;
    let noise: Vec<f64> = a.iter().zip(&clean).map(|(x, y)| x - y).collect();
    let snr = 10.0 * (p(&clean) / p(&noise)).log10();
    assert!((snr - 6.0).abs() < 0.1, "measured SNR {snr} dB");
    let mean = noise.iter().sum::<f64>() / noise.len() as f64;
    assert!(mean.abs() < 5.0 * (p(&noise) / noise.len() as f64).sqrt());
}

/// `--dataset DIR --job ID` writes the signal of that job's design with the dataset's output
/// range: the same samples as the preset with the job's parameters set.
#[test]
fn a_dataset_job_gives_its_design_s_signal() {
    let d = fresh_dir("signal", "dataset");
    let spec = "name = \"f\"\nbase = \"feki2017-case1\"\nmodels = [\"phenomenological\"]\n\
design = \"grid\"\n[[axis]]\nparam = \"stage1.fault_member\"\nvalues = [\"sun\", \"ring\"]\n\
[[axis]]\nparam = \"stage1.fault_depth\"\nvalues = [0.0, 0.5]\n[output]\nharmonics = 2\n";
    let ds = common::dataset(&d, "ds", spec, &[]);
    let from_job = d.join("job.parquet");
    let from_preset = d.join("preset.parquet");
    let common_args = ["--rate", "3000", "--seconds", "1"];
    let mut args = vec![
        "signal",
        "--dataset",
        ds.to_str().unwrap(),
        "--job",
        "3",
        "-o",
        from_job.to_str().unwrap(),
    ];
    args.extend(common_args);
    ok(&args);
    let mut args = vec![
        "signal",
        "--preset",
        "feki2017-case1",
        "--set",
        "stage1.fault_member=\"ring\"",
        "--set",
        "stage1.fault_depth=0.5",
        "--harmonics",
        "2",
        "-o",
        from_preset.to_str().unwrap(),
    ];
    args.extend(common_args);
    ok(&args);
    assert_eq!(column(&from_job, "sensor"), column(&from_preset, "sensor"));
    // Job 0 is the healthy sun column: another signal.
    let mut args = vec![
        "signal",
        "--dataset",
        ds.to_str().unwrap(),
        "--job",
        "0",
        "-o",
        from_job.to_str().unwrap(),
    ];
    args.extend(common_args);
    ok(&args);
    assert_ne!(column(&from_job, "sensor"), column(&from_preset, "sensor"));
}

/// Bad input: exit 2, one line naming the flag, nothing written.
#[test]
fn bad_signal_input_is_exit_2_and_writes_nothing() {
    let d = fresh_dir("signal", "bad");
    let out = d.join("x.wav");
    for (extra, want) in [
        (vec!["--rate", "0", "--seconds", "1"], "--rate"),
        (vec!["--rate", "100", "--seconds", "-1"], "--seconds"),
        (vec!["--rate", "1e9", "--seconds", "1"], "samples"),
        (vec!["--rate", "100.5", "--seconds", "1"], "WAV"),
    ] {
        let mut args = vec![
            "signal",
            "--preset",
            "feki2017-case1",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend(extra.iter().copied());
        let o = gearsweep(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let e = stderr(&o);
        assert!(
            e.contains(want) && e.trim().lines().count() == 1,
            "{extra:?}: {e}"
        );
        assert!(!out.exists(), "{extra:?}");
    }
    let o = gearsweep(&[
        "signal",
        "--preset",
        "feki2017-case1",
        "--rate",
        "100",
        "--seconds",
        "1",
        "-o",
        d.join("x.txt").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(std::fs::read_dir(&d).unwrap().next().is_none());
}

/// The worst difference, relative to the strongest line, between the FFT of `x` (one exact
/// period of `1 / f0`) and `lines` at their bins.
fn fft_worst(x: &[f64], lines: &[gearsweep::spectrum::Line], f0: f64) -> f64 {
    let m = x.len();
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(m)
        .process(&mut buf);
    let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    assert!(max > 0.0);
    lines
        .iter()
        .map(|l| {
            let bin = (l.freq_hz / f0).round() as usize;
            let measured = buf[bin] / m as f64;
            let want = Complex64::from_polar(0.5 * l.amplitude, l.phase_rad);
            (measured - want).norm() * 2.0 / max
        })
        .fold(0.0, f64::max)
}

/// The lumped signal (the harmonic-balance steady state in time, through each planet's
/// window) over one exact period: its FFT is the harmonic balance's lines read by bin, to 1e-9
/// of the strongest line. The windowing is done in time here and by the window's closed-form
/// coefficients in the harmonic balance's sensor, so this checks that reading too. The same
/// for a faulty design (its fault orders on the lattice), which is also the Newmark record's
/// steady state.
#[test]
fn the_lumped_signal_s_fft_equals_the_harmonic_balance_lines() {
    use gearsweep::lumped::harmonic::{run_with, HbSettings, Reading};
    let d = fresh_dir("signal", "lumped");
    let file = single_stage(&d, "lumped", None);
    let design =
        gearsweep::gearbox::load(&gearsweep::gearbox::Source::File(file.clone()), &[]).unwrap();
    let range = OutputRange::default();
    let settings = HbSettings {
        reading: Reading::Bin,
        ..HbSettings::default()
    };
    let lines = run_with(&design, &range, &settings).unwrap().lines;
    let f0 = Model::new(&design, &range).grid().base_hz;
    let m: usize = 1 << 15;
    let out = d.join("lumped.parquet");
    ok(&[
        "signal",
        "--gearbox",
        file.to_str().unwrap(),
        "--model",
        "lumped",
        "--rate",
        &format!("{:?}", m as f64 * f0),
        "--seconds",
        &format!("{:?}", 1.0 / f0),
        "-o",
        out.to_str().unwrap(),
    ]);
    let x = column(&out, "sensor");
    assert_eq!(x.len(), m);
    let worst = fft_worst(&x, &lines, f0);
    assert!(worst < 1e-9, "{worst:e}");
    eprintln!("lumped signal: {} lines, worst {worst:.1e}", lines.len());
    // A faulty design's steady state carries the fault orders (orders of fm / Zs along its
    // axis): over one exact period of the fault-refined grid, its signal's FFT is its lines
    // (read by bin for a faulty design) to the same 1e-9.
    let faulty = single_stage(&d, "faulty", Some(("sun", 0.3)));
    let faulty = gearsweep::gearbox::load(&gearsweep::gearbox::Source::File(faulty), &[]).unwrap();
    let hb = gearsweep::lumped::harmonic::run(&faulty, &range).unwrap();
    let f0 = Model::new(&faulty, &range).grid().base_hz;
    // Above twice the lattice's highest frequency: no aliasing.
    let top_hz = (hb.k1 + 1) as f64 * faulty.stages[0].mesh_hz;
    let m = ((2.0 * top_hz / f0).ceil() as usize).next_power_of_two();
    let out = d.join("faulty.parquet");
    let (rate, seconds) = (m as f64 * f0, 1.0 / f0);
    let file = d.join("faulty.toml");
    ok(&[
        "signal",
        "--gearbox",
        file.to_str().unwrap(),
        "--model",
        "lumped",
        "--rate",
        &format!("{rate:?}"),
        "--seconds",
        &format!("{seconds:?}"),
        "-o",
        out.to_str().unwrap(),
    ]);
    let x = column(&out, "sensor");
    assert_eq!(x.len(), m);
    let worst = fft_worst(&x, &hb.lines, f0);
    let fault_lines = hb.lines.iter().filter(|l| l.r != 0).count();
    eprintln!("faulty lumped signal: {m} samples a period, {} lines ({fault_lines} fault lines), worst {worst:.1e}", hb.lines.len());
    assert!(worst < 1e-9, "{worst:e}");
    assert!(fault_lines > 0);
    // And it is the Newmark record's steady state, to Newmark's own step error (about 1e-3
    // of the lines at the default step, tests/lumped_harmonic.rs).
    let newmark = gearsweep::lumped::newmark::run(&faulty, &range)
        .unwrap()
        .series[0]
        .sample(rate, 4096);
    let (diff, peak) = common::worst_and_peak(&x, &newmark);
    eprintln!(
        "faulty lumped signal against the Newmark record: {:.1e} of the peak",
        diff / peak
    );
    assert!(diff < 1e-2 * peak, "{diff:e} of {peak:e}");
}
