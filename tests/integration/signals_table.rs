//! A sweep's `signals` table (`[output] signals`): each row's FFT over one exact period equals
//! its job's model at the job's sideband lines, the rows carry the jobs' labels, a row equals
//! `gearsweep signal --dataset --job` (noise included), the lumped model writes rows for
//! healthy designs (its harmonic-balance steady state) and faulty ones (its Newmark record's),
//! resume leaves every job's rows once, and bad settings are exit 2 with nothing written.

use crate::common;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use common::parquet::read_batches;
use common::{fresh_dir, gearbox, gearsweep, stderr};
use gearsweep::phenomenological::Model;
use gearsweep::sweep::job::{design, JobContext};
use gearsweep::sweep::{Plan, Spec};
use rustfft::num_complex::Complex64;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn ok(args: &[&str]) -> String {
    let o = gearsweep(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stderr(&o)
}

/// One signals row: job, model, labels and the two channels.
#[derive(Debug, Clone, PartialEq)]
struct SignalRow {
    job: u64,
    model: String,
    rate: f64,
    group: String,
    fault: String,
    depth: f64,
    sensor: Vec<f64>,
    tach: Vec<f64>,
}

fn dict_str(col: &dyn Array, i: usize) -> String {
    let d = col.as_any_dictionary();
    let k = d.normalized_keys()[i];
    d.values().as_string::<i32>().value(k).to_string()
}

fn list(col: &dyn Array, i: usize) -> Vec<f64> {
    col.as_list::<i32>()
        .value(i)
        .as_primitive::<Float64Type>()
        .values()
        .to_vec()
}

fn signal_rows(out: &Path) -> Vec<SignalRow> {
    let mut rows = Vec::new();
    for b in read_batches(&out.join("signals")) {
        let col = |n: &str| b.column_by_name(n).unwrap().clone();
        for i in 0..b.num_rows() {
            rows.push(SignalRow {
                job: col("job_id").as_primitive::<UInt64Type>().value(i),
                model: dict_str(col("model").as_ref(), i),
                rate: col("rate_hz").as_primitive::<Float64Type>().value(i),
                group: dict_str(col("stage1_group").as_ref(), i),
                fault: col("stage1_fault").as_string::<i32>().value(i).to_string(),
                depth: col("stage1_fault_depth")
                    .as_primitive::<Float64Type>()
                    .value(i),
                sensor: list(col("sensor").as_ref(), i),
                tach: list(col("tach").as_ref(), i),
            });
            assert_eq!(
                col("samples").as_primitive::<UInt64Type>().value(i) as usize,
                rows.last().unwrap().sensor.len()
            );
        }
    }
    rows
}

/// A line's `(stage, k, q, l, r)`.
type LineKey = (u8, i64, i64, i64, i64);

/// The line keys of every phenomenological sideband row, by job.
fn line_keys(out: &Path) -> BTreeMap<u64, Vec<LineKey>> {
    let mut m: BTreeMap<u64, Vec<_>> = BTreeMap::new();
    for b in read_batches(&out.join("sidebands")) {
        let get = |n: &str| b.column_by_name(n).unwrap().clone();
        let i32s = |n: &str| {
            get(n)
                .as_primitive::<arrow_array::types::Int32Type>()
                .values()
                .to_vec()
        };
        let (k, q, l, r) = (i32s("k"), i32s("q"), i32s("l"), i32s("r"));
        let stage = get("stage");
        let stage = stage.as_primitive::<arrow_array::types::UInt8Type>();
        let jobs = get("job_id");
        let jobs = jobs.as_primitive::<UInt64Type>();
        for i in 0..b.num_rows() {
            if dict_str(get("model").as_ref(), i) != "phenomenological" {
                continue;
            }
            m.entry(jobs.value(i)).or_default().push((
                stage.value(i),
                k[i].into(),
                q[i].into(),
                l[i].into(),
                r[i].into(),
            ));
        }
    }
    m
}

fn jobs_warnings(out: &Path) -> BTreeMap<u64, Option<String>> {
    let mut m = BTreeMap::new();
    for b in read_batches(&out.join("jobs")) {
        let ids = b
            .column_by_name("job_id")
            .unwrap()
            .as_primitive::<UInt64Type>()
            .clone();
        let w = b
            .column_by_name("warnings")
            .unwrap()
            .as_string::<i32>()
            .clone();
        for i in 0..b.num_rows() {
            m.insert(
                ids.value(i),
                (!w.is_null(i)).then(|| w.value(i).to_string()),
            );
        }
    }
    m
}

/// A single-stage base gearbox (case 2's group B stage 1, unequal loads) in `dir`.
fn single_stage(dir: &Path) -> PathBuf {
    let mut gb = gearbox("feki2017-case2");
    gb.stage2 = None;
    gb.stage1.load_share = Some(vec![1.0, 1.3, 0.8]);
    gb.stage1.fault_width = 1.3;
    let path = dir.join("base.toml");
    std::fs::write(&path, toml::to_string(&gb).unwrap()).unwrap();
    path
}

fn write_spec(dir: &Path, body: &str) -> PathBuf {
    let p = dir.join("s.toml");
    std::fs::write(&p, body).unwrap();
    p
}

fn designs(spec: &Path) -> (Spec, Plan) {
    let s = Spec::load(spec).unwrap();
    let p = Plan::new(&s);
    (s, p)
}

/// Over one exact period (`seconds = 1 / f0`, `rate = M f0`, f0 that of the sun fault, which
/// the healthy job's lines divide too) every row's FFT equals its job's model at each of the
/// job's sideband lines, to 1e-9 of the strongest; the labels are the job's.
#[test]
fn each_signal_rows_fft_over_a_period_equals_its_jobs_lines() {
    let dir = fresh_dir("signals-table", "fft");
    let base = single_stage(&dir);
    // f0 of the faulty design: the grid the fault frequency fm / Zs is on.
    let faulty = gearsweep::gearbox::load(
        &gearsweep::gearbox::Source::File(base.clone()),
        &[
            "stage1.fault_member=\"sun\"".parse().unwrap(),
            "stage1.fault_depth=0.4".parse().unwrap(),
        ],
    )
    .unwrap();
    let f0 = Model::new(&faulty, &gearsweep::spectrum::OutputRange::default())
        .grid()
        .base_hz;
    let m: usize = 1 << 16;
    let spec = write_spec(
        &dir,
        &format!(
            "base = \"base.toml\"\n[gearbox]\nstage1.fault_member = \"sun\"\n\
             [[axis]]\nparam = \"stage1.fault_depth\"\nvalues = [0.0, 0.4]\n\
             [output]\nsignals = {{ rate = {:?}, seconds = {:?} }}\n",
            m as f64 * f0,
            1.0 / f0
        ),
    );
    let out = dir.join("out");
    ok(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let rows = signal_rows(&out);
    assert_eq!(rows.len(), 2);
    let lines = line_keys(&out);
    let (s, plan) = designs(&spec);
    let ctx = JobContext::new(&s, &plan);
    for row in &rows {
        assert_eq!(row.model, "phenomenological");
        assert_eq!(row.sensor.len(), m);
        let d = design(&ctx, row.job).unwrap();
        assert_eq!(row.group, d.stages[0].classification.group.to_string());
        let depth = if row.job == 0 { 0.0 } else { 0.4 };
        assert_eq!(
            (row.fault.as_str(), row.depth),
            (if row.job == 0 { "none" } else { "sun" }, depth)
        );
        let model = Model::new(&d, &s.output.range);
        // The healthy job's grid is coarser: its f0 a whole multiple of the fault's.
        let ratio = model.grid().base_hz / f0;
        assert!(
            (ratio - ratio.round()).abs() < 1e-9 && ratio >= 1.0,
            "{ratio}"
        );
        let ratio = ratio.round() as i64;
        let mut buf: Vec<Complex64> = row.sensor.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        rustfft::FftPlanner::new()
            .plan_fft_forward(m)
            .process(&mut buf);
        let keys = &lines[&row.job];
        let coeffs: Vec<(Complex64, Complex64)> = keys
            .iter()
            .map(|&(st, k, q, l, r)| {
                let idx = model.freq_index(st, k, q, l, r);
                let bin = (idx * ratio).rem_euclid(m as i64) as usize;
                (model.coefficient_at(idx), buf[bin] / m as f64)
            })
            .collect();
        let max = coeffs.iter().map(|c| 2.0 * c.0.norm()).fold(0.0, f64::max);
        assert!(max > 0.0);
        for ((want, got), key) in coeffs.iter().zip(keys) {
            let err = (want - got).norm() * 2.0 / max;
            assert!(err < 1e-9, "job {} line {key:?}: {err:e}", row.job);
        }
        // The faulty job has fault lines; the healthy one none.
        assert_eq!(keys.iter().any(|k| k.4 != 0), row.job == 1);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A row with noise equals `gearsweep signal --dataset DIR --job ID` with the same settings,
/// sample for sample; the tachometer counts the input shaft's revolutions.
#[test]
fn a_signal_row_equals_the_signal_command_for_its_job() {
    let dir = fresh_dir("signals-table", "cli");
    let spec = write_spec(
        &dir,
        "base = \"feki2017-case1\"\n[gearbox]\nassembly = \"warn\"\n\
         [[axis]]\nparam = \"stage1.fault_member\"\nvalues = [\"planet\", \"ring\"]\n\
         [[axis]]\nparam = \"stage1.fault_depth\"\nvalues = [0.2]\n\
         [output]\nsignals = { rate = 5000, seconds = 0.8, noise_snr_db = 12.0, seed = 9 }\n",
    );
    let out = dir.join("out");
    ok(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let rows = signal_rows(&out);
    assert_eq!(rows.iter().map(|r| r.job).collect::<Vec<_>>(), [0, 1]);
    assert_eq!(rows[0].fault, "planet1");
    assert_eq!(rows[1].fault, "ring");
    for row in &rows {
        assert_eq!(row.rate, 5000.0);
        assert_eq!(row.sensor.len(), 4000);
        let file = dir.join(format!("job{}.parquet", row.job));
        ok(&[
            "signal",
            "--dataset",
            out.to_str().unwrap(),
            "--job",
            &row.job.to_string(),
            "--rate",
            "5000",
            "--seconds",
            "0.8",
            "--noise-snr-db",
            "12",
            "--seed",
            "9",
            "-o",
            file.to_str().unwrap(),
        ]);
        let b: Vec<RecordBatch> =
            parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
                std::fs::File::open(&file).unwrap(),
            )
            .unwrap()
            .build()
            .unwrap()
            .map(|b| b.unwrap())
            .collect();
        let col = |n: &str| -> Vec<f64> {
            b.iter()
                .flat_map(|b| {
                    b.column_by_name(n)
                        .unwrap()
                        .as_primitive::<Float64Type>()
                        .values()
                        .to_vec()
                })
                .collect()
        };
        assert_eq!(col("sensor"), row.sensor, "job {}", row.job);
        assert_eq!(col("tach"), row.tach, "job {}", row.job);
        // Case 1's input shaft turns at 7.166 Hz: 6 rising edges in 0.8 s (one at t = 0).
        let rising = (1..row.tach.len())
            .filter(|&i| row.tach[i] > row.tach[i - 1])
            .count()
            + usize::from(row.tach[0] > 0.0);
        assert_eq!(rising, (7.166f64 * 0.8).ceil() as usize);
    }
    // Another job: another fault and other noise draws.
    assert_ne!(rows[0].sensor, rows[1].sensor);
    std::fs::remove_dir_all(&dir).ok();
}

/// With both models, every job gets a lumped row from its harmonic-balance steady state,
/// faulty ones included (their fault orders on the lattice); resuming after losing the last commit (a
/// signals part without its jobs part) gives every row once.
#[test]
fn lumped_rows_for_every_design_and_resume_gives_every_row_once() {
    let dir = fresh_dir("signals-table", "lumped");
    let spec = write_spec(
        &dir,
        "base = \"feki2017-case1\"\nmodels = [\"phenomenological\", \"lumped\"]\n\
         [[axis]]\nparam = \"stage1.fault_depth\"\nvalues = [0.0, 0.3]\n\
         [[axis]]\nparam = \"input_speed_hz\"\nvalues = [7.166, 7.5]\n\
         [gearbox]\nstage1.fault_member = \"sun\"\n\
         [output]\npart_rows = 1000\nsignals = { rate = 2000, seconds = 0.25 }\n",
    );
    let out = dir.join("out");
    ok(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let rows = signal_rows(&out);
    let keys: Vec<(u64, &str)> = rows.iter().map(|r| (r.job, r.model.as_str())).collect();
    assert_eq!(
        keys,
        [
            (0, "phenomenological"),
            (0, "lumped"),
            (1, "phenomenological"),
            (1, "lumped"),
            (2, "phenomenological"),
            (2, "lumped"),
            (3, "phenomenological"),
            (3, "lumped")
        ]
    );
    let warnings = jobs_warnings(&out);
    assert!(warnings.values().all(|w| w.is_none()), "{warnings:?}");
    // The lumped row is the steady state's sensor signal.
    let (s, plan) = designs(&spec);
    let d = design(&JobContext::new(&s, &plan), 0).unwrap();
    let want = gearsweep::lumped::harmonic::steady_state(&d, &s.output.range)
        .unwrap()
        .sensor(&d, 2000.0, 500);
    assert_eq!(rows[1].sensor, want);
    // A faulty design's lumped row too (its fault orders on the lattice), which is also its
    // Newmark record's steady state, to Newmark's step error.
    let d = design(&JobContext::new(&s, &plan), 2).unwrap();
    assert!(d.has_fault());
    let want = gearsweep::lumped::harmonic::steady_state(&d, &s.output.range)
        .unwrap()
        .sensor(&d, 2000.0, 500);
    assert_eq!(rows[5].sensor, want);
    let newmark = gearsweep::lumped::newmark::run(&d, &s.output.range)
        .unwrap()
        .series[0]
        .sample(2000.0, 500);
    let (diff, peak) = common::worst_and_peak(&want, &newmark);
    assert!(diff < 1e-2 * peak, "{diff:e} of {peak:e}");
    // Lose the last commit's jobs part: its signals and sidebands parts are orphans, removed
    // on resume, and the job runs again.
    let mut jobs_parts = common::parquet::parts(&out.join("jobs"));
    assert!(
        jobs_parts.len() >= 2,
        "part_rows = 1000 commits every few lumped jobs"
    );
    let last = jobs_parts.pop().unwrap();
    std::fs::remove_file(&last).unwrap();
    let name = last.file_name().unwrap().to_owned();
    assert!(out.join("signals").join(&name).exists());
    ok(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    let again = signal_rows(&out);
    let mut keys2: Vec<(u64, String)> = again.iter().map(|r| (r.job, r.model.clone())).collect();
    keys2.sort();
    let mut keys1: Vec<(u64, String)> = rows.iter().map(|r| (r.job, r.model.clone())).collect();
    keys1.sort();
    assert_eq!(keys2, keys1);
    std::fs::remove_dir_all(&dir).ok();
}

/// Bad `[output] signals` settings: exit 2, one line naming the file, field and value, and no
/// output directory.
#[test]
fn bad_signal_settings_are_exit_2_and_write_nothing() {
    let dir = fresh_dir("signals-table", "bad");
    for (body, field) in [
        (
            "signals = { rate = 0, seconds = 1 }",
            "output.signals.rate = 0",
        ),
        (
            "signals = { rate = 1000, seconds = -2 }",
            "output.signals.seconds = -2",
        ),
        (
            "signals = { rate = 1e9, seconds = 1 }",
            "output.signals.rate x seconds = 1000000000 x 1",
        ),
        // Within one signal's limit, beyond a sweep job's (memory stays flat).
        (
            "signals = { rate = 1e6, seconds = 10 }",
            "output.signals = 1000000 Hz x 10 s",
        ),
        (
            "signals = { rate = 1000, seconds = 1, seed = -1 }",
            "output.signals.seed = -1",
        ),
        ("signals = { rate = 1000 }", "output.signals"),
        (
            "signals = { rate = 1000, seconds = 1, colour = 3 }",
            "output.signals",
        ),
    ] {
        let spec = write_spec(
            &dir,
            &format!("base = \"feki2017-case1\"\n[output]\n{body}\n"),
        );
        let out = dir.join("out");
        let o = gearsweep(&[
            "run",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{body}: {e}");
        assert!(e.contains(field) && e.contains("s.toml"), "{body}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(!out.exists(), "{body}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `gearsweep plan` states the signals table's rows (one per feasible job and model) and its
/// size on disk, at most the size before compression (two float64 channels of
/// `rate x seconds` samples a row; `tests/integration/plan.rs` compares it with a run).
#[test]
fn plan_states_the_signals_rows_and_size() {
    let dir = fresh_dir("signals-table", "plan");
    let spec = write_spec(
        &dir,
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\n\
         values = [5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0, 8.5]\n\
         [output]\nsignals = { rate = 10000, seconds = 3.2, noise_snr_db = 15.0 }\n",
    );
    let text = String::from_utf8(gearsweep(&["plan", spec.to_str().unwrap()]).stdout).unwrap();
    let want = "signals rows: about 8 of 32000 samples (10000 Hz x 3.2 s, noise at 15 dB SNR)\n";
    assert!(text.contains(want), "{text}");
    // 8 rows of 32 000 samples: 8 x 32 000 x 2 x 8 bytes = 3.906 MiB before compression.
    let disk = text.lines().find(|l| l.starts_with("on disk:")).unwrap();
    let sig = disk
        .split(", signals ")
        .nth(1)
        .unwrap_or_else(|| panic!("{disk}"));
    let (x, unit) = sig.trim_end_matches(')').split_once(' ').unwrap();
    let x: f64 = x.parse().unwrap();
    let mib = match unit {
        "MiB" => x,
        "KiB" => x / 1024.0,
        u => panic!("{u} in {disk}"),
    };
    assert!(mib > 0.5 && mib <= 3.91, "{disk}");
    // Without signals, no such line.
    let plain = write_spec(&dir, "base = \"feki2017-case1\"\n");
    let text = String::from_utf8(gearsweep(&["plan", plain.to_str().unwrap()]).stdout).unwrap();
    assert!(!text.contains("signals rows"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}
