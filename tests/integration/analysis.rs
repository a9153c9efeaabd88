//! The commands that read one line of a dataset, and the printed tables: a line outside the
//! dataset's output range is refused by every command that takes `--line`; a line cancelled
//! in every job has undefined Sobol' indices, not zero; `spectrum --model both`,
//! `--threshold-db` and the amplitude units; `plot spectrum --stage` windows; `--where` on
//! floats and the colour bar's ticks of `plot map`.

use crate::common::{self, fresh_dir, gearsweep, stderr, stdout};
use std::path::{Path, PathBuf};

/// A small Saltelli sweep of case 1 over the stage-1 ring teeth 150..151 and the input speed,
/// with output range `harmonics = 2, sidebands = 4, intermod = 1` (8 base rows, 32 jobs).
fn saltelli(d: &Path) -> PathBuf {
    common::dataset(
        d,
        "sal",
        "base = \"feki2017-case1\"\ndesign = \"saltelli\"\nsamples = 8\n\
         [gearbox]\nassembly = \"warn\"\n\
         [[axis]]\nparam = \"stage1.ring_teeth\"\nrange = { from = 150, to = 151 }\n\
         [[axis]]\nparam = \"input_speed_hz\"\nrange = { from = 6.0, to = 8.0 }\n\
         [output]\nharmonics = 2\nsidebands = 4\nintermod = 1\n",
        &[],
    )
}

/// The argument lists of every command that takes `--line`, for `line` and `stage` on the
/// dataset `ds`, figures written under `d` (with the figure file, if any).
fn line_commands(
    ds: &Path,
    d: &Path,
    line: &str,
    stage: &str,
) -> Vec<(Vec<String>, Option<PathBuf>)> {
    let ds = ds.to_str().unwrap().to_string();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let fig = |name: &str| d.join(format!("{name}.svg"));
    let common_args = ["--line", line, "--stage", stage];
    let mut out = Vec::new();
    for cmd in ["sensitivity", "summary"] {
        let mut a = s(&[cmd, &ds]);
        a.extend(s(&common_args));
        out.push((a, None));
    }
    for (kind, extra) in [
        ("sensitivity", vec![]),
        ("dist", vec![]),
        (
            "map",
            vec!["--x", "stage1.ring_teeth", "--y", "input_speed_hz"],
        ),
    ] {
        let f = fig(kind);
        let mut a = s(&["plot", kind, "--dataset", &ds]);
        a.extend(s(&extra));
        a.extend(s(&common_args));
        a.extend(s(&["-o", f.to_str().unwrap()]));
        out.push((a, Some(f)));
    }
    out
}

fn run(args: &[String]) -> std::process::Output {
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    gearsweep(&refs)
}

#[test]
fn a_line_outside_the_output_range_is_refused_by_every_command_that_takes_it() {
    let d = fresh_dir("analysis", "range");
    let ds = saltelli(&d);
    // Outside the spec's range: k beyond harmonics = 2, |q| beyond sidebands = 4, |l| beyond
    // intermod = 1 on stage 1, and any l != 0 on the phenomenological stage 2 (no
    // other-stage orders there).
    for (line, stage, range) in [
        ("3,0,0", "1", "k = 1..2, q = -4..4, l = -1..1"),
        (
            "0,0,0",
            "1",
            "k = 1..2, q = -4..4, l = -1..1 (and k = 0 with l = 1..1)",
        ),
        (
            "0,1,-1",
            "1",
            "k = 1..2, q = -4..4, l = -1..1 (and k = 0 with l = 1..1)",
        ),
        ("1,-5,0", "1", "k = 1..2, q = -4..4, l = -1..1"),
        ("1,0,2", "1", "k = 1..2, q = -4..4, l = -1..1"),
        ("1,0,1", "2", "k = 1..2, q = -4..4, l = 0"),
    ] {
        for (args, fig) in line_commands(&ds, &d, line, stage) {
            let o = run(&args);
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
            assert_eq!(e.lines().count(), 1, "{args:?}: one line: {e}");
            assert!(e.contains(&format!("--line {line}")), "{args:?}: {e}");
            assert!(e.contains(range), "{args:?}: the range: {e}");
            assert!(
                e.contains(&format!("stage {stage} (of 2)")),
                "{args:?}: {e}"
            );
            assert!(stdout(&o).is_empty(), "{args:?}: nothing printed");
            if let Some(f) = fig {
                assert!(!f.exists(), "{args:?}: no figure written");
            }
        }
    }
    // A stage the gearbox does not have.
    for (args, fig) in line_commands(&ds, &d, "1,0,0", "3") {
        let o = run(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains("--stage 3") && e.contains("2 stage"), "{e}");
        if let Some(f) = fig {
            assert!(!f.exists());
        }
    }
    // The edges of the range are accepted by every command (lines that some job has: with
    // three equal planets (k Zr + q) = 0 mod 3, Zr = 150 or 151, stage 2 Zr = 90).
    for (line, stage) in [("2,4,1", "1"), ("2,-3,-1", "1"), ("2,3,0", "2")] {
        for (args, fig) in line_commands(&ds, &d, line, stage) {
            let o = run(&args);
            let e = stderr(&o);
            // The stage-2 line's own contribution depends on neither swept parameter: its
            // indices are undefined, and `plot sensitivity` draws no figure of them (the
            // sensor's reading there, the default, takes in stage 1's terms and varies).
            if stage == "2" && args[..2] == ["plot", "sensitivity"] {
                assert!(o.status.success(), "{args:?}: {e}");
                let mut own = args.clone();
                own.extend(["--value".to_string(), "contribution".to_string()]);
                let o = run(&own);
                let e = stderr(&o);
                assert_eq!(o.status.code(), Some(2), "{own:?}: {e}");
                assert!(e.contains("constant over the sample (variance 0)"), "{e}");
                continue;
            }
            assert!(o.status.success(), "{args:?}: {e}");
            if let Some(f) = fig {
                assert!(f.exists(), "{args:?}");
                std::fs::remove_file(f).unwrap();
            }
        }
    }
}

/// The phasing factor of stage-1 line `(k, q, 0)` of case 1 with `Zr` ring teeth, as
/// `gearsweep spectrum --all` prints it.
fn printed_phasing(zr: i64, k: i32, q: i32) -> f64 {
    let o = gearsweep(&[
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--set",
        &format!("stage1.ring_teeth={zr}"),
        "--set",
        "assembly=\"ignore\"",
        "--all",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let row = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .find(|c| {
            c.len() > 9
                && c[0] == "1"
                && c[2] == k.to_string()
                && c[3] == q.to_string()
                && c[4] == "0"
        })
        .unwrap_or_else(|| panic!("no row of (1, {k}, {q}, 0): {text}"));
    row[9].parse().unwrap()
}

#[test]
fn a_line_cancelled_in_every_job_has_undefined_indices_not_zero() {
    let d = fresh_dir("analysis", "cancelled");
    let ds = saltelli(&d);
    let dss = ds.to_str().unwrap();
    // Three equally spaced planets pass (k Zr + q) = 0 mod 3 only: with Zr = 150 or 151
    // the line (1, 1, 0) is cancelled in every job (151 + 1 = 152, 150 + 1 = 151), while
    // (1, 0, 0) is not for 150 and (1, -1, 0) not for 151.
    for zr in [150, 151] {
        assert!(printed_phasing(zr, 1, 1) < 1e-9, "Zr = {zr}");
    }
    assert!(printed_phasing(151, 1, -1) > 0.99);
    for metric in ["amplitude", "db"] {
        let o = gearsweep(&["sensitivity", dss, "--line", "1,1,0", "--metric", metric]);
        assert!(o.status.success(), "{}", stderr(&o));
        let table = stdout(&o);
        let rows: Vec<&str> = table.lines().skip(2).collect();
        assert_eq!(rows.len(), 2, "{table}");
        for r in &rows {
            let c: Vec<&str> = r.split_whitespace().collect();
            assert_eq!(c[1..], ["undefined"; 4], "{metric}: {table}");
        }
        let e = stderr(&o);
        assert!(
            e.contains("undefined") && e.contains("cancelled") && e.lines().count() == 1,
            "the reason on stderr: {e}"
        );
        let o = gearsweep(&[
            "sensitivity",
            dss,
            "--line",
            "1,1,0",
            "--metric",
            metric,
            "--json",
        ]);
        assert!(o.status.success());
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for p in v["parameters"].as_array().unwrap() {
            for key in ["S1", "S1_conf", "ST", "ST_conf"] {
                assert!(p[key].is_null(), "{metric}: {key} is null: {v}");
            }
        }
        assert!(
            v["undefined"].as_str().unwrap().contains("cancelled"),
            "{v}"
        );
    }
    // A line present in some jobs has indices, and the ring teeth (which switch it on and
    // off) carry them.
    let o = gearsweep(&["sensitivity", dss, "--line", "1,-1,0", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["undefined"].is_null(), "{v}");
    let st = v["parameters"][0]["ST"].as_f64().unwrap();
    assert!(st > 0.5, "{v}");
    // No figure of undefined bars; summary says why its zeros say nothing.
    let fig = d.join("sens.svg");
    let o = gearsweep(&[
        "plot",
        "sensitivity",
        "--dataset",
        dss,
        "--line",
        "1,1,0",
        "-o",
        fig.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("undefined"), "{}", stderr(&o));
    assert!(!fig.exists());
    let o = gearsweep(&["summary", dss, "--line", "1,1,0"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("cancelled"), "{}", stderr(&o));
}

/// The small output range of the spectrum tests (quick for the lumped model).
const RANGE: [&str; 6] = ["--harmonics", "2", "--sidebands", "3", "--intermod", "1"];

/// `gearsweep spectrum --preset feki2017-case1` with the small range and `extra`: stdout.
fn spectrum(extra: &[&str]) -> String {
    let mut args = vec!["spectrum", "--preset", "feki2017-case1"];
    args.extend_from_slice(&RANGE);
    args.extend_from_slice(extra);
    let o = gearsweep(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o)
}

/// A table's sections: per `# model NAME: ...` comment, the model, that comment and the
/// data rows after it (lines not starting with `#` and not the column header).
fn sections(table: &str) -> Vec<(String, String, Vec<String>)> {
    let mut out: Vec<(String, String, Vec<String>)> = Vec::new();
    for line in table.lines() {
        if let Some(rest) = line.strip_prefix("# model ") {
            let name = rest.split(':').next().unwrap().to_string();
            out.push((name, line.to_string(), Vec::new()));
        } else if !line.starts_with('#') && !line.trim_start().starts_with("stage") {
            out.last_mut()
                .expect("rows after a model comment")
                .2
                .push(line.to_string());
        }
    }
    out
}

#[test]
fn spectrum_model_both_prints_each_model_s_rows_under_its_unit() {
    let both = spectrum(&["--model", "both"]);
    let got = sections(&both);
    assert_eq!(
        got.iter().map(|s| s.0.as_str()).collect::<Vec<_>>(),
        ["phenomenological", "lumped"],
        "{both}"
    );
    for (model, comment, rows) in &got {
        let single = spectrum(&["--model", model]);
        let one = sections(&single);
        assert_eq!(one.len(), 1, "{single}");
        assert_eq!(&one[0].2, rows, "{model}: the rows of --model {model}");
        assert!(!rows.is_empty());
        // The unit of each model's amplitude, in its section's header.
        let unit = if model == "lumped" { "N" } else { "1" };
        assert!(
            comment.contains(&format!("amplitude in {unit} (")),
            "{comment}"
        );
        assert_eq!(&one[0].1, comment);
    }
    assert!(got[0].1.contains("dimensionless"), "{}", got[0].1);
    assert!(got[1].1.contains("newtons"), "{}", got[1].1);
    // CSV: one header, the rows of both single-model CSVs.
    let csv = spectrum(&["--model", "both", "--csv"]);
    let mut want: Vec<String> = Vec::new();
    for model in ["phenomenological", "lumped"] {
        let one = spectrum(&["--model", model, "--csv"]);
        want.extend(one.lines().skip(1).map(str::to_string));
    }
    let rows: Vec<String> = csv.lines().skip(1).map(str::to_string).collect();
    assert!(csv.starts_with("model,"), "{csv}");
    assert_eq!(rows, want);
    assert!(rows.iter().all(|r| !r.starts_with('#')));
}

/// `(model, stage, amplitude, row)` of every CSV row.
fn csv_rows(csv: &str) -> Vec<(String, String, f64, String)> {
    csv.lines()
        .skip(1)
        .map(|r| {
            let c: Vec<&str> = r.split(',').collect();
            (
                c[0].into(),
                c[1].into(),
                c[8].parse().unwrap(),
                r.to_string(),
            )
        })
        .collect()
}

#[test]
fn threshold_db_omits_exactly_the_rows_below_the_strongest_line_of_their_model_and_stage() {
    let full = csv_rows(&spectrum(&["--model", "both", "--csv", "--all"]));
    for db in [20.0, 47.5, 120.0] {
        // Recomputed from the full table: the strongest line per (model, stage).
        let mut top: std::collections::HashMap<(String, String), f64> = Default::default();
        for (m, s, a, _) in &full {
            let t = top.entry((m.clone(), s.clone())).or_insert(0.0);
            *t = t.max(*a);
        }
        let want: Vec<&String> = full
            .iter()
            .filter(|(m, s, a, _)| {
                let t = top[&(m.clone(), s.clone())];
                20.0 * (a / t).log10() >= -db
            })
            .map(|r| &r.3)
            .collect();
        assert!(want.len() < full.len() && !want.is_empty(), "{db} dB");
        for arg in [format!("{db}"), format!("-{db}")] {
            let got = spectrum(&["--model", "both", "--csv", "--all", "--threshold-db", &arg]);
            let got: Vec<String> = csv_rows(&got).into_iter().map(|r| r.3).collect();
            assert_eq!(got.iter().collect::<Vec<_>>(), want, "--threshold-db {arg}");
        }
        // The table keeps the same rows and says how many it left out per model.
        let table = spectrum(&[
            "--model",
            "both",
            "--all",
            "--threshold-db",
            &db.to_string(),
        ]);
        let secs = sections(&table);
        for (model, _, rows) in &secs {
            let n = want
                .iter()
                .filter(|r| r.starts_with(&format!("{model},")))
                .count();
            assert_eq!(rows.len(), n, "{model} at {db} dB");
            let all = full.iter().filter(|r| &r.0 == model).count();
            assert!(
                table.contains(&format!("# {n} lines ({} more than {db} dB below", all - n)),
                "{table}"
            );
        }
    }
    let o = gearsweep(&[
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--threshold-db",
        "nan",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--threshold-db"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
}

/// Stem x positions (polylines) and circle centres, in pixels, of `colour` in an SVG figure,
/// and its texts.
fn marks(svg: &Path, colour: &str) -> (Vec<f64>, Vec<f64>, Vec<String>) {
    let text = std::fs::read_to_string(svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let coloured = |n: &roxmltree::Node| {
        n.attribute("stroke")
            .is_some_and(|s| s.eq_ignore_ascii_case(colour))
    };
    let stems = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "polyline" && coloured(n))
        .map(|n| {
            let p = n.attribute("points").unwrap();
            p.split([' ', ',']).next().unwrap().parse::<f64>().unwrap()
        })
        .collect();
    let circles = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "circle" && coloured(n))
        .map(|n| n.attribute("cx").unwrap().parse::<f64>().unwrap())
        .collect();
    let texts = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "text")
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect();
    (stems, circles, texts)
}

#[test]
fn plot_spectrum_stage_2_of_both_models_zooms_on_stage_2_s_cluster() {
    let d = fresh_dir("analysis", "zoom");
    let out = d.join("s2.svg");
    let o = gearsweep(&[
        "plot",
        "spectrum",
        "--preset",
        "feki2017-case1",
        "--model",
        "both",
        "--stage",
        "2",
        "--db",
        "--harmonics",
        "2",
        "--sidebands",
        "3",
        "--intermod",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Stage 2's cluster: k = 1, fm2 + q fc2 for q = -3..3, from the printed spectrum.
    let csv = spectrum(&["--model", "both", "--csv", "--all"]);
    let own: Vec<(String, f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|r| r.split(',').collect::<Vec<_>>())
        .filter(|c| c[1] == "2" && c[3] == "1" && c[5] == "0" && c[6] == "0")
        .map(|c| {
            (
                c[0].to_string(),
                c[7].parse().unwrap(),
                c[8].parse().unwrap(),
            )
        })
        .collect();
    let lo = own.iter().map(|l| l.1).fold(f64::INFINITY, f64::min);
    let hi = own.iter().map(|l| l.1).fold(0.0, f64::max);
    assert!(hi - lo > 1.0 && hi < 20.0, "{lo}..{hi}");
    // The x axis's tick labels (positive numbers; the dB axis is at or below 8) lie within
    // the cluster, padded by at most 10% of its width.
    let (stems, circles, texts) = marks(&out, "#D62728");
    let ticks: Vec<f64> = texts
        .iter()
        .filter_map(|t| t.parse::<f64>().ok())
        .filter(|&v| v > 8.0)
        .collect();
    assert!(ticks.len() >= 3, "{texts:?}");
    let pad = 0.1 * (hi - lo);
    for t in &ticks {
        assert!(
            *t >= lo - pad && *t <= hi + pad,
            "tick {t} outside {lo}..{hi}: {texts:?}"
        );
    }
    // One mark per drawn line of the cluster (at or above -80 dB of its model's strongest
    // stage-2 line, k = 1), at as many distinct x positions as distinct frequencies: the
    // sidebands do not collapse into one stem.
    let visible = |model: &str| {
        let top = csv
            .lines()
            .skip(1)
            .map(|r| r.split(',').collect::<Vec<_>>())
            .filter(|c| c[0] == model && c[1] == "2")
            .map(|c| c[8].parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        own.iter()
            .filter(|l| l.0 == model && l.2 >= 1e-4 * top)
            .count()
    };
    assert_eq!(stems.len(), visible("phenomenological"));
    assert_eq!(circles.len() - 1, visible("lumped"), "one legend circle");
    let mut xs: Vec<f64> = stems.clone();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 2.0);
    assert_eq!(xs.len(), stems.len(), "distinct stems: {stems:?}");
    assert!(
        xs[xs.len() - 1] - xs[0] > 300.0,
        "the cluster is spread: {xs:?}"
    );
}

#[test]
fn the_amplitude_field_carries_each_model_s_unit_as_spectrum_prints_it() {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let d = fresh_dir("analysis", "units");
    let ds = common::dataset(
        &d,
        "both",
        "base = \"feki2017-case1\"\nmodels = [\"phenomenological\", \"lumped\"]\n\
         [[axis]]\nparam = \"input_speed_hz\"\nvalues = [7.0]\n\
         [output]\nharmonics = 2\nsidebands = 3\nintermod = 1\n",
        &[],
    );
    let parts = common::parquet::parts(&ds.join("sidebands"));
    assert!(!parts.is_empty());
    let table = spectrum(&["--model", "both"]);
    for part in parts {
        let b =
            ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&part).unwrap()).unwrap();
        let schema = b.schema();
        let meta = schema.field_with_name("amplitude").unwrap().metadata();
        assert_eq!(
            meta.get("unit").map(String::as_str),
            Some("1 (phenomenological); N (lumped)"),
            "{meta:?}"
        );
        for (model, unit) in [("phenomenological", "1"), ("lumped", "N")] {
            assert_eq!(
                meta.get(&format!("unit.{model}")).map(String::as_str),
                Some(unit),
                "{meta:?}"
            );
            assert!(
                table.contains(&format!("# model {model}: amplitude in {unit} (")),
                "{table}"
            );
        }
        let f = schema.field_with_name("freq_hz").unwrap().metadata();
        assert_eq!(f.get("unit").map(String::as_str), Some("Hz"));
    }
    // summary names the unit of the amplitudes it summarises.
    for (model, unit) in [
        ("lumped", "amplitude, N"),
        ("phenomenological", "amplitude (dimensionless"),
    ] {
        let o = gearsweep(&[
            "summary",
            ds.to_str().unwrap(),
            "--line",
            "1,0,0",
            "--model",
            model,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let head = stdout(&o).lines().next().unwrap().to_string();
        assert!(head.contains(unit), "{model}: {head}");
    }
}

/// A 3 x 3 grid of case 1 over the stage-1 ring teeth 150..152 and a log range of the ring
/// mesh stiffness 1e8..5e8 (its middle value sqrt(5) 1e8 = 223606797.749979 is not round).
fn grid(d: &Path) -> PathBuf {
    common::dataset(
        d,
        "grid",
        "base = \"feki2017-case1\"\n[gearbox]\nassembly = \"warn\"\n\
         [[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 151, 152]\n\
         [[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\n\
         range = { from = 1.0e8, to = 5.0e8, steps = 3, scale = \"log\" }\n",
        &[],
    )
}

/// `summary DS --line 1,0,0 --json` with `extra`: its `ok_jobs`, or the error.
fn summary_jobs(ds: &Path, extra: &[&str]) -> Result<u64, String> {
    let mut args = vec!["summary", ds.to_str().unwrap(), "--line", "1,0,0", "--json"];
    args.extend_from_slice(extra);
    let o = gearsweep(&args);
    if !o.status.success() {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stdout(&o).is_empty());
        return Err(stderr(&o));
    }
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    Ok(v["ok_jobs"].as_u64().unwrap())
}

#[test]
fn where_matches_floats_within_a_relative_tolerance_and_lists_the_values_otherwise() {
    let d = fresh_dir("analysis", "where");
    let ds = grid(&d);
    let middle = 5f64.sqrt() * 1e8;
    // Written otherwise than stored: each is within 1e-9 relative of a stored value.
    for (given, jobs) in [
        ("stage1.ring_mesh_stiffness=1e8", 3),
        ("stage1.ring_mesh_stiffness=100000000.00000001", 3),
        ("stage1_ring_mesh_stiffness=5.0000000001e8", 3),
        (
            &*format!("stage1.ring_mesh_stiffness={:e}", middle * (1.0 + 5e-10)),
            3,
        ),
        ("stage1.ring_teeth=151.0", 3),
    ] {
        assert_eq!(summary_jobs(&ds, &["--where", given]), Ok(jobs), "{given}");
    }
    assert_eq!(
        summary_jobs(
            &ds,
            &[
                "--where",
                "stage1.ring_teeth=150",
                "--where",
                &format!("stage1.ring_mesh_stiffness={middle:.12e}")
            ]
        ),
        Ok(1)
    );
    // Beyond the tolerance nothing matches: the error lists the values present, as they
    // can be typed back.
    let e = summary_jobs(&ds, &["--where", "stage1.ring_mesh_stiffness=2.236068e8"]).unwrap_err();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("--where stage1.ring_mesh_stiffness=2.236068e8"),
        "{e}"
    );
    let listed: Vec<f64> = e
        .rsplit("values: ")
        .next()
        .unwrap()
        .trim()
        .split(", ")
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(listed, [1e8, middle, 5e8], "{e}");
    // The values listed are those the earlier filters left.
    let e = summary_jobs(
        &ds,
        &[
            "--where",
            "stage1.ring_teeth=150",
            "--where",
            "stage1.ring_teeth=151",
        ],
    )
    .unwrap_err();
    assert!(
        e.ends_with("values: 150\n") || e.trim_end().ends_with("values: 150"),
        "{e}"
    );
    // plot map filters the same way, and refuses the same way with nothing written.
    let fig = d.join("map.svg");
    let map = |w: &str| {
        gearsweep(&[
            "plot",
            "map",
            "--dataset",
            ds.to_str().unwrap(),
            "--x",
            "stage1.ring_teeth",
            "--y",
            "stage1.ring_mesh_stiffness",
            "--line",
            "1,0,0",
            "--where",
            w,
            "-o",
            fig.to_str().unwrap(),
        ])
    };
    let o = map("stage1.ring_mesh_stiffness=2.236068e8");
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--where stage1.ring_mesh_stiffness=2.236068e8"),
        "{e}"
    );
    assert!(
        e.contains("values: 100000000, 223606797.749979, 500000000"),
        "{e}"
    );
    assert!(!fig.exists());
    let o = map(&format!("stage1.ring_mesh_stiffness={middle:.10e}"));
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn the_map_colour_bar_is_labelled_at_round_values() {
    let d = fresh_dir("analysis", "colourbar");
    let ds = grid(&d);
    for db in [false, true] {
        let fig = d.join(format!("map{db}.svg"));
        let mut args = vec![
            "plot",
            "map",
            "--dataset",
            ds.to_str().unwrap(),
            "--x",
            "stage1.ring_teeth",
            "--y",
            "stage1.ring_mesh_stiffness",
            "--line",
            "1,-1,0",
            "-o",
            fig.to_str().unwrap(),
        ];
        if db {
            args.extend(["--db", "--floor-db", "-73"]);
        }
        let o = gearsweep(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        // The colour bar's labels: the numeric texts furthest right.
        let text = std::fs::read_to_string(&fig).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap();
        let numbers: Vec<(f64, f64)> = doc
            .descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter_map(|n| {
                let v = n.text()?.trim().parse::<f64>().ok()?;
                Some((n.attribute("x")?.parse::<f64>().ok()?, v))
            })
            .collect();
        let right = numbers.iter().map(|n| n.0).fold(0.0, f64::max);
        let ticks: Vec<f64> = numbers
            .iter()
            .filter(|n| n.0 == right)
            .map(|n| n.1)
            .collect();
        assert!(ticks.len() >= 2, "{ticks:?}");
        let step = ticks[1] - ticks[0];
        let decade = 10f64.powf(step.abs().log10().floor());
        let mantissa = step.abs() / decade;
        assert!(
            [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9),
            "a 1-2-5 step: {ticks:?}"
        );
        for (i, t) in ticks.iter().enumerate() {
            assert!(
                ((t / step) - (t / step).round()).abs() < 1e-6,
                "{t} is a multiple of {step}"
            );
            assert!((t - ticks[0] - i as f64 * step).abs() < 1e-9 * step.abs().max(1.0) * 10.0);
        }
        // Within the cells' range: the line's amplitudes over the jobs (one job a cell), from
        // `summary`; in dB, from the floor to 0 dB.
        let (lo, hi) = if db {
            (-73.0, 0.0)
        } else {
            let o = gearsweep(&[
                "summary",
                ds.to_str().unwrap(),
                "--line",
                "1,-1,0",
                "--json",
            ]);
            let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            let rows = v["rows"].as_array().unwrap();
            let f = |k: &str| -> Vec<f64> {
                rows.iter()
                    .map(|r| r["amplitude"][k].as_f64().unwrap())
                    .collect()
            };
            (
                f("min").into_iter().fold(f64::INFINITY, f64::min),
                f("max").into_iter().fold(0.0, f64::max),
            )
        };
        assert!(hi > lo);
        for t in &ticks {
            assert!(
                *t >= lo - 1e-12 && *t <= hi + 1e-12,
                "{t} in {lo}..{hi}: {ticks:?}"
            );
        }
        assert!(ticks.len() <= 6 && (ticks[ticks.len() - 1] - ticks[0]) >= 0.4 * (hi - lo));
    }
}

#[test]
fn a_lumped_line_cancelled_to_rounding_in_every_job_has_undefined_indices() {
    let d = fresh_dir("analysis", "lumped");
    // Group A throughout (Zr = 150, three equal planets): (1, 1, 0) is cancelled by the
    // phasing; the lumped model writes its row with the solver's residue.
    let ds = common::dataset(
        &d,
        "lumped",
        "base = \"feki2017-case1\"\nmodels = [\"lumped\"]\ndesign = \"saltelli\"\nsamples = 4\n\
         [[axis]]\nparam = \"input_speed_hz\"\nrange = { from = 6.0, to = 8.0 }\n\
         [[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = { from = 2.0e8, to = 6.0e8 }\n\
         [output]\nharmonics = 1\nsidebands = 2\nintermod = 0\n",
        &[],
    );
    let rows = common::parquet::read_batches(&ds.join("sidebands"));
    assert!(rows.iter().map(|b| b.num_rows()).sum::<usize>() > 0);
    let o = gearsweep(&[
        "sensitivity",
        ds.to_str().unwrap(),
        "--line",
        "1,1,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["parameters"][0]["ST"].is_null(), "{v}");
    assert!(
        v["undefined"]
            .as_str()
            .unwrap()
            .contains("zero (to rounding)"),
        "{v}"
    );
    // The mesh line is not: the speed moves the lumped response.
    let o = gearsweep(&[
        "sensitivity",
        ds.to_str().unwrap(),
        "--line",
        "1,0,0",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["undefined"].is_null(), "{v}");
    assert!(v["parameters"][0]["ST"].as_f64().unwrap() > 0.0, "{v}");
}
