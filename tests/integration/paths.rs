//! Transfer paths and sensors (`[sensor]`, `stageS.sensor_gain`): the cosine path through
//! both models against the FFT of their time signals, a ring tooth seen through it anywhere
//! on the ring, the stage gain, several sensors (equal planets: equal amplitudes at every
//! sensor; sensor `j` is the design whose sensor angles are shifted by `angles_deg[j]`; the
//! FFT of each written channel is that sensor's lines), and where the fixed path is refused.

use crate::common;

use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use common::{design, fresh_dir, gearsweep, stderr};
use gearsweep::gearbox::Design;
use gearsweep::lumped::harmonic::{run_with, steady_state, HbSettings, Reading};
use gearsweep::phenomenological::synth::sample_sensor;
use gearsweep::phenomenological::Model;
use gearsweep::spectrum::{Line, OutputRange};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use rustfft::num_complex::Complex64;
use std::collections::HashMap;
use std::path::Path;

/// Case 2's stage 1 alone (22/65/152, three planets) with `sets` on top.
fn single(sets: &[&str]) -> Design {
    let mut gb = gearsweep::gearbox::preset("feki2017-case2").unwrap();
    gb.stage2 = None;
    let sets: Vec<gearsweep::gearbox::Override> = sets.iter().map(|s| s.parse().unwrap()).collect();
    gearsweep::gearbox::overrides::apply(&mut gb, &sets).unwrap();
    gb.validate().unwrap()
}

/// Lines by sensor and label.
fn by_label(lines: &[Line]) -> HashMap<(u8, u8, i32, i32, i32, i32), Line> {
    lines
        .iter()
        .map(|l| ((l.sensor, l.stage, l.k, l.q, l.l, l.r), *l))
        .collect()
}

/// The worst difference of amplitudes between sensor `a` and sensor `b` of `lines`, relative
/// to the strongest line; every label of one is in the other.
fn amplitude_spread(lines: &[Line], a: u8, b: u8) -> f64 {
    let map = by_label(lines);
    let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
    let mut worst = 0.0f64;
    let mut n = 0;
    for l in lines.iter().filter(|l| l.sensor == a) {
        let o = map[&(b, l.stage, l.k, l.q, l.l, l.r)];
        worst = worst.max((l.amplitude - o.amplitude).abs() / max);
        n += 1;
    }
    assert!(n > 0);
    worst
}

/// Sensor rows come in sensor order, each sensor's the same labels in the same order.
fn assert_sensor_blocks(lines: &[Line], sensors: usize) {
    let per = lines.len() / sensors;
    assert_eq!(per * sensors, lines.len());
    for j in 0..sensors {
        for (a, b) in lines[..per].iter().zip(&lines[j * per..(j + 1) * per]) {
            assert_eq!(b.sensor as usize, j);
            assert_eq!((a.stage, a.k, a.q, a.l, a.r), (b.stage, b.k, b.q, b.l, b.r));
        }
    }
}

/// Equally spaced, equally loaded planets: every sensor of `angles_deg = [0, 120, 240]` sees
/// the same amplitudes (the gearbox turned by one planet spacing is itself, a time shift
/// later), by the phenomenological model and the harmonic balance, through the window and
/// the cosine path; the rows are sensor 0's, then sensor 1's, then sensor 2's.
#[test]
fn equal_planets_look_the_same_from_every_sensor() {
    let range = OutputRange::default();
    for path in ["\"window\"", "\"cosine\""] {
        let p = format!("sensor.path={path}");
        let sets = [p.as_str(), "sensor.angles_deg=[0, 120, 240]"];
        let d = design("feki2017-case1", &sets);
        let ph = Model::new(&d, &range).spectrum(true);
        assert_sensor_blocks(&ph, 3);
        let hb = gearsweep::lumped::solve(&d, &range).unwrap().lines;
        assert_sensor_blocks(&hb, 3);
        for j in 1..3 {
            let a = amplitude_spread(&ph, 0, j);
            let b = amplitude_spread(&hb, 0, j);
            eprintln!("{path} sensor {j}: phenomenological {a:.1e}, harmonic balance {b:.1e}");
            assert!(a < 1e-12, "{path} phenomenological sensor {j}: {a:e}");
            assert!(b < 1e-9, "{path} harmonic balance sensor {j}: {b:e}");
        }
    }
    // Not a trivial agreement: unequal planets (group C spacing, unequal loads) do not look
    // the same from every sensor to the lumped model. (At 120 degrees they would: with
    // `Zr = 150` a third of a turn is a whole number of ring teeth, so the ring-force terms'
    // own orders `j Zr` turn the sensor's phase alike; 50 degrees is not.)
    let mut sets = common::GROUP_C_UNEQUAL.to_vec();
    sets.push("sensor.angles_deg=[0, 50]");
    let d = design("feki2017-case1", &sets);
    let hb = gearsweep::lumped::solve(&d, &range).unwrap().lines;
    let spread = amplitude_spread(&hb, 0, 1);
    eprintln!("unequal planets: harmonic balance sensors 0 and 1 differ by {spread:.1e}");
    assert!(spread > 1e-8, "{spread:e}");
}

/// The same by Newmark on a one-stage design (one run, one record, read per sensor).
#[test]
fn equal_planets_look_the_same_from_every_sensor_by_newmark() {
    let d = single(&["sensor.path=\"cosine\"", "sensor.angles_deg=[0, 120, 240]"]);
    let o = gearsweep::lumped::newmark::run(&d, &OutputRange::default()).unwrap();
    assert_sensor_blocks(&o.lines, 3);
    assert_eq!(o.series.len(), 3);
    for j in 1..3 {
        let a = amplitude_spread(&o.lines, 0, j);
        eprintln!("newmark cosine sensor {j}: {a:.1e}");
        assert!(a < 1e-6, "sensor {j}: {a:e}");
    }
}

/// Sensor `j` of `angles_deg` is the design whose every `sensor_angle_deg` is shifted by
/// `angles_deg[j]` (computed on its own): the lines (both models) and the time signals
/// (both models) of unequal planets, through both moving paths.
#[test]
fn a_sensor_is_the_design_with_its_angle_shifted() {
    let range = OutputRange::default();
    let angles = [0.0, 50.0, 200.0];
    for path in ["\"window\"", "\"cosine\"", "\"cosine\""] {
        let p = format!("sensor.path={path}");
        let mut sets: Vec<String> = common::GROUP_C_UNEQUAL
            .iter()
            .map(|s| s.to_string())
            .collect();
        sets.push(p.clone());
        sets.push("stage1.sensor_angle_deg=10".into());
        sets.push("stage2.sensor_angle_deg=-30".into());
        sets.push("sensor.cosine_power=1.5".into());
        let refs: Vec<&str> = sets.iter().map(String::as_str).collect();
        let mut all = refs.clone();
        all.push("sensor.angles_deg=[0, 50, 200]");
        let d = design("feki2017-case1", &all);
        let model = Model::new(&d, &range);
        let ph = model.spectrum(true);
        let hb = run_with(&d, &range, &HbSettings::default()).unwrap().lines;
        let steady = steady_state(&d, &range).unwrap();
        let f0 = model.grid().base_hz;
        let rate = 4096.0 * f0;
        for (j, a) in angles.iter().enumerate() {
            let s1 = format!("stage1.sensor_angle_deg={}", 10.0 + a);
            let s2 = format!("stage2.sensor_angle_deg={}", -30.0 + a);
            let mut shifted = refs.clone();
            shifted.push(&s1);
            shifted.push(&s2);
            let e = design("feki2017-case1", &shifted);
            let em = Model::new(&e, &range);
            // Lines.
            let want_ph = by_label(&em.spectrum(true));
            let want_hb = by_label(&run_with(&e, &range, &HbSettings::default()).unwrap().lines);
            for (got, want) in [(&ph, &want_ph), (&hb, &want_hb)] {
                let max = want.values().map(|l| l.amplitude).fold(0.0, f64::max);
                let mut n = 0;
                for l in got.iter().filter(|l| l.sensor as usize == j) {
                    let w = want[&(0, l.stage, l.k, l.q, l.l, l.r)];
                    let c = Complex64::from_polar(l.amplitude, l.phase_rad);
                    let cw = Complex64::from_polar(w.amplitude, w.phase_rad);
                    assert!(
                        (c - cw).norm() < 1e-9 * max,
                        "{path} sensor {j} {l:?} vs {w:?}"
                    );
                    n += 1;
                }
                assert_eq!(n, want.len());
            }
            // Time signals.
            let x = sample_sensor(&model, j, rate, 3000);
            let y = sample_sensor(&em, 0, rate, 3000);
            let (worst, peak) = common::worst_and_peak(&y, &x);
            assert!(
                worst < 1e-10 * peak,
                "{path} sensor {j}: {worst:e} of {peak:e}"
            );
            let x = steady.sensor_of(&d, j, rate, 3000);
            let y = steady_state(&e, &range).unwrap().sensor(&e, rate, 3000);
            let (worst, peak) = common::worst_and_peak(&y, &x);
            assert!(
                worst < 1e-9 * peak,
                "{path} lumped sensor {j}: {worst:e} of {peak:e}"
            );
        }
    }
}

/// A column of a signal file.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let r = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(path).unwrap())
        .unwrap()
        .build()
        .unwrap();
    r.flat_map(|b| {
        let b = b.unwrap();
        b.column_by_name(name)
            .unwrap_or_else(|| panic!("no column {name}"))
            .as_primitive::<Float64Type>()
            .values()
            .to_vec()
    })
    .collect()
}

fn fft(x: &[f64]) -> Vec<Complex64> {
    let m = x.len();
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    rustfft::FftPlanner::new()
        .plan_fft_forward(m)
        .process(&mut buf);
    buf.iter().map(|c| c / m as f64).collect()
}

/// `gearsweep signal` writes one channel per sensor (`sensor0`, `sensor1`, `sensor2`; CSV
/// the same columns, WAV the same channels): the FFT of each channel over one exact period
/// is that sensor's lines, to 1e-9 of the strongest line (the phenomenological model's full
/// coefficient at each line's frequency, the harmonic balance's lines read by bin), through
/// the cosine path with a non-integer power and the window.
#[test]
fn each_written_channel_is_its_sensor_s_lines() {
    let dir = fresh_dir("paths", "channels");
    let range = OutputRange::default();
    for (name, path) in [("cosine", "\"cosine\""), ("window", "\"window\"")] {
        let p = format!("sensor.path={path}");
        let sets = [
            p.as_str(),
            "sensor.cosine_power=2.5",
            "sensor.angles_deg=[0, 90, 200]",
            "stage1.load_share=[1.0, 1.3, 0.8]",
            "stage1.sensor_gain=0.7",
        ];
        let d = single(&sets);
        let model = Model::new(&d, &range);
        let f0 = model.grid().base_hz;
        let m: usize = 1 << 15;
        let mut toml_sets = Vec::new();
        for s in &sets {
            toml_sets.push("--set".to_string());
            toml_sets.push(s.to_string());
        }
        let file = dir.join(format!("{name}.toml"));
        let mut gb = gearsweep::gearbox::preset("feki2017-case2").unwrap();
        gb.stage2 = None;
        std::fs::write(&file, toml::to_string(&gb).unwrap()).unwrap();
        for model_name in ["phenomenological", "lumped"] {
            let out = dir.join(format!("{name}-{model_name}.parquet"));
            let mut args: Vec<String> = [
                "signal",
                "--gearbox",
                file.to_str().unwrap(),
                "--model",
                model_name,
                "--rate",
                &format!("{:?}", m as f64 * f0),
                "--seconds",
                &format!("{:?}", 1.0 / f0),
                "-o",
                out.to_str().unwrap(),
            ]
            .iter()
            .map(|s| s.to_string())
            .collect();
            args.extend(toml_sets.iter().cloned());
            let refs: Vec<&str> = args.iter().map(String::as_str).collect();
            let o = gearsweep(&refs);
            assert!(o.status.success(), "{}", stderr(&o));
            let lumped = if model_name == "lumped" {
                let settings = HbSettings {
                    reading: Reading::Bin,
                    ..HbSettings::default()
                };
                Some(run_with(&d, &range, &settings).unwrap().lines)
            } else {
                None
            };
            let mut worst = 0.0f64;
            for j in 0..3usize {
                let x = column(&out, &format!("sensor{j}"));
                assert_eq!(x.len(), m);
                let c = fft(&x);
                match &lumped {
                    None => {
                        let lines: Vec<Line> = model
                            .spectrum(false)
                            .into_iter()
                            .filter(|l| l.sensor as usize == j)
                            .collect();
                        let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
                        for l in &lines {
                            let idx = model.freq_index(
                                l.stage,
                                l.k.into(),
                                l.q.into(),
                                l.l.into(),
                                l.r.into(),
                            );
                            let bin = c[idx.rem_euclid(m as i64) as usize];
                            let err =
                                (model.coefficient_at_sensor(j, idx) - bin).norm() * 2.0 / max;
                            worst = worst.max(err);
                            assert!(err < 1e-9, "{name} sensor {j} {l:?}: {err:e}");
                        }
                    }
                    Some(all) => {
                        let lines: Vec<&Line> =
                            all.iter().filter(|l| l.sensor as usize == j).collect();
                        let max = lines.iter().map(|l| l.amplitude).fold(0.0, f64::max);
                        for l in &lines {
                            let bin = c[(l.freq_hz / f0).round() as usize];
                            let want = Complex64::from_polar(0.5 * l.amplitude, l.phase_rad);
                            let err = (bin - want).norm() * 2.0 / max;
                            worst = worst.max(err);
                            assert!(err < 1e-9, "{name} lumped sensor {j} {l:?}: {err:e}");
                        }
                    }
                }
            }
            eprintln!("{name} {model_name}: three channels, worst {worst:.1e}");
            assert!(column(&out, "tach").len() == m);
        }
    }
    // CSV: the same column names.
    let out = dir.join("c.csv");
    let o = gearsweep(&[
        "signal",
        "--preset",
        "feki2017-case1",
        "--set",
        "sensor.angles_deg=[0, 120]",
        "--rate",
        "2000",
        "--seconds",
        "0.01",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().next().unwrap(), "time_s,sensor0,sensor1,tach");
    // WAV: three channels.
    let out = dir.join("c.wav");
    let o = gearsweep(&[
        "signal",
        "--preset",
        "feki2017-case1",
        "--set",
        "sensor.angles_deg=[0, 120]",
        "--rate",
        "2000",
        "--seconds",
        "0.01",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let b = std::fs::read(&out).unwrap();
    assert_eq!(u16::from_le_bytes([b[22], b[23]]), 3);
}

/// The cosine path of integer power `p` has no line beyond `|q| > p` (its coefficients are
/// exactly zero there) and the window none at `q = +-2N, +-3N, ...`; the phenomenological
/// lines against the FFT of the synthesized period (the full analytic coefficient at every
/// line, 1e-9 of the strongest), for integer and non-integer powers.
#[test]
fn the_cosine_path_s_lines_end_at_p_and_match_the_synthesis() {
    let range = OutputRange::new(3, 8, 2).unwrap();
    for p in [1.0f64, 2.0, 3.0, 1.5] {
        let sp = format!("sensor.cosine_power={p}");
        // Unequal planets: the phasing cancels no sideband order.
        let mut sets = common::GROUP_C_UNEQUAL.to_vec();
        sets.extend(["sensor.path=\"cosine\"", &sp]);
        let d = design("feki2017-case1", &sets);
        let (lines, worst) = common::check_synthesis_with(&format!("cosine {p}"), &d, range, 64);
        let top = lines
            .iter()
            .filter(|l| l.amplitude > 0.0)
            .map(|l| l.q.abs())
            .max()
            .unwrap();
        let kept = Model::new(&d, &range).spectrum(false);
        let top_kept = kept.iter().map(|l| l.q.abs()).max().unwrap();
        eprintln!(
            "cosine p = {p}: {} lines, |q| up to {top_kept}, worst {worst:.1e}",
            kept.len()
        );
        if p.fract() == 0.0 {
            assert_eq!(top_kept, p as i32, "p {p}");
            assert!(top <= p as i32);
        } else {
            assert_eq!(top_kept, 8, "p {p}: every order");
        }
    }
}

/// A ring tooth anywhere on the ring is seen through the cosine path: the fault changes the
/// lines at 90 and 180 degrees from the sensor (the window sees exactly nothing there; the
/// cosine gain `cos^2p(theta / 2)` is small but not zero near 180 degrees), and the lines
/// match the synthesis with the fault's dips in time.
#[test]
fn a_ring_tooth_anywhere_is_seen_through_the_cosine_path() {
    let range = OutputRange::default();
    for p in ["2", "1.5"] {
        let sp = format!("sensor.cosine_power={p}");
        let healthy = design("feki2017-case1", &["sensor.path=\"cosine\"", &sp]);
        let base = by_label(&Model::new(&healthy, &range).spectrum(true));
        for angle in ["90", "180"] {
            let a = format!("stage1.fault_angle_deg={angle}");
            let sets = [
                "sensor.path=\"cosine\"",
                sp.as_str(),
                "stage1.fault_member=\"ring\"",
                "stage1.fault_depth=0.3",
                a.as_str(),
            ];
            let d = design("feki2017-case1", &sets);
            let (lines, worst) =
                common::check_synthesis_with(&format!("ring {angle} p {p}"), &d, range, 8192);
            let mesh = base[&(0, 1, 1, 0, 0, 0)].amplitude;
            let change = lines
                .iter()
                .map(|l| {
                    let h = base[&(0, l.stage, l.k, l.q, l.l, l.r)];
                    let c = Complex64::from_polar(l.amplitude, l.phase_rad);
                    (c - Complex64::from_polar(h.amplitude, h.phase_rad)).norm()
                })
                .fold(0.0, f64::max);
            let db = 20.0 * (change / mesh).log10();
            eprintln!("ring tooth at {angle} deg, p = {p}: largest line change {db:.1} dB of the mesh line; synthesis worst {worst:.1e}");
            assert!(change > 1e-12 * mesh, "{angle}: {db}");
            // Through the window the same tooth is not seen at all.
            let w = design(
                "feki2017-case1",
                &["stage1.fault_member=\"ring\"", "stage1.fault_depth=0.3", &a],
            );
            let wl = Model::new(&w, &range).line(1, 1, 0, 0, 0);
            let wh = Model::new(&design("feki2017-case1", &[]), &range).line(1, 1, 0, 0, 0);
            assert_eq!(wl.amplitude, wh.amplitude, "{angle}");
        }
    }
}

/// A model's lines of a design.
type Run = fn(&Design, &OutputRange) -> Vec<Line>;

/// `stageS.sensor_gain` scales everything the stage contributes, in both models: stage 2's
/// lines times the gain, stage 1's unchanged bit for bit.
#[test]
fn the_stage_gain_scales_its_stage_only() {
    let range = OutputRange::default();
    let base = design("feki2017-case1", &[]);
    let gained = design("feki2017-case1", &["stage2.sensor_gain=0.25"]);
    let runs: [(&str, Run); 2] = [
        ("phenomenological", |d, r| Model::new(d, r).spectrum(true)),
        ("lumped", |d, r| {
            gearsweep::lumped::solve(d, r).unwrap().lines
        }),
    ];
    for (name, run) in runs {
        let a = run(&base, &range);
        let b = run(&gained, &range);
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            if x.stage == 1 {
                assert_eq!(x.amplitude.to_bits(), y.amplitude.to_bits(), "{name} {x:?}");
            } else {
                assert!(
                    (0.25 * x.amplitude - y.amplitude).abs() <= 1e-12 * x.amplitude.max(1e-300),
                    "{name} {x:?} {y:?}"
                );
            }
        }
    }
}

/// A path with a fixed part is refused where it is not routed (the phenomenological model
/// with a ring tooth fault, `gearsweep signal`) with the field and value named, and bad
/// sensor settings are refused by validation.
#[test]
fn the_fixed_path_and_bad_settings_are_refused() {
    for path in ["fixed", "window+fixed"] {
        let set = format!("sensor.path=\"{path}\"");
        let o = gearsweep(&[
            "spectrum",
            "--preset",
            "feki2017-case1",
            "--model",
            "phenomenological",
            "--set",
            &set,
            "--set",
            "stage1.fault_member=\"ring\"",
            "--set",
            "stage1.fault_depth=0.1",
        ]);
        assert_eq!(o.status.code(), Some(2), "{path}");
        let e = stderr(&o);
        assert!(e.contains(&format!("sensor.path = \"{path}\"")), "{e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        let dir = fresh_dir("paths", "fixed-signal");
        let wav = dir.join("s.csv");
        let o = gearsweep(&[
            "signal",
            "--preset",
            "feki2017-case1",
            "--set",
            &set,
            "--rate",
            "1000",
            "--seconds",
            "0.01",
            "--out",
            wav.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{path}");
        assert!(stderr(&o).contains(&format!("sensor.path = \"{path}\"")));
    }
    for (set, field) in [
        ("sensor.angles_deg=[]", "sensor.angles_deg"),
        ("sensor.cosine_power=0", "sensor.cosine_power"),
        ("sensor.path=\"housing\"", "sensor.path"),
        ("sensor.direction=\"axial\"", "sensor.direction"),
        ("stage1.sensor_gain=inf", "stage1.sensor_gain"),
    ] {
        let o = gearsweep(&["spectrum", "--preset", "feki2017-case1", "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}");
        assert!(stderr(&o).contains(field), "{set}: {}", stderr(&o));
    }
}

/// A sweep's `signals` table holds one row per job, model and sensor, in sensor order, with
/// `sensor_index`; each row is that sensor's signal computed directly for the job's design.
#[test]
fn the_signals_table_has_a_row_per_sensor() {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{UInt64Type, UInt8Type};
    let dir = fresh_dir("paths", "signals-table");
    let spec = dir.join("s.toml");
    std::fs::write(
        &spec,
        "base = \"feki2017-case1\"\nmodels = [\"phenomenological\", \"lumped\"]\n\
         [gearbox]\nsensor.angles_deg = [0.0, 90.0]\nsensor.path = \"cosine\"\n\
         [[axis]]\nparam = \"stage1.sensor_angle_deg\"\nvalues = [0.0, 25.0]\n\
         [output]\nsignals = { rate = 4000.0, seconds = 0.05 }\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = gearsweep(&[
        "run",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = gearsweep::sweep::Spec::load(&spec).unwrap();
    let plan = gearsweep::sweep::Plan::new(&s);
    let ctx = gearsweep::sweep::job::JobContext::new(&s, &plan);
    let mut seen = Vec::new();
    for b in common::parquet::read_batches(&out.join("signals")) {
        for i in 0..b.num_rows() {
            let job = b
                .column_by_name("job_id")
                .unwrap()
                .as_primitive::<UInt64Type>()
                .value(i);
            let sensor = b
                .column_by_name("sensor_index")
                .unwrap()
                .as_primitive::<UInt8Type>()
                .value(i);
            let d = b.column_by_name("model").unwrap().as_any_dictionary();
            let model = d
                .values()
                .as_string::<i32>()
                .value(d.normalized_keys()[i])
                .to_string();
            let x: Vec<f64> = b
                .column_by_name("sensor")
                .unwrap()
                .as_list::<i32>()
                .value(i)
                .as_primitive::<arrow_array::types::Float64Type>()
                .values()
                .to_vec();
            let design = gearsweep::sweep::job::design(&ctx, job).unwrap();
            let kind = if model == "lumped" {
                gearsweep::models::ModelKind::Lumped
            } else {
                gearsweep::models::ModelKind::Phenomenological
            };
            let want =
                gearsweep::signal::sensors(&design, &s.output.range, kind, 4000.0, 200).unwrap();
            let (worst, peak) = common::worst_and_peak(&want[sensor as usize], &x);
            assert!(
                worst <= 1e-12 * peak,
                "job {job} {model} sensor {sensor}: {worst:e}"
            );
            seen.push((job, model, sensor));
        }
    }
    seen.sort();
    assert_eq!(seen.len(), 8, "{seen:?}");
    for (n, (job, _, sensor)) in seen.iter().enumerate() {
        assert_eq!((*job, *sensor as usize), ((n / 4) as u64, n % 2));
    }
}
