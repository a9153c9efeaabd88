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
        ("0,0,0", "1", "k = 1..2, q = -4..4, l = -1..1"),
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
            // The stage-2 line depends on neither swept parameter: its indices are undefined,
            // and `plot sensitivity` draws no figure of them.
            if stage == "2" && args[..2] == ["plot", "sensitivity"] {
                assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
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
