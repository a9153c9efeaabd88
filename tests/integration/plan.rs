//! `gearsweep plan` against real runs: sideband rows within 10% (the lumped model's exact),
//! bytes on disk within a factor 2 of the dataset the run writes (signals included), a time
//! estimate from jobs timed on this machine; the infeasibility reasons with the assembly hint,
//! the axes the phenomenological model ignores, the gearbox-file hint, and the one-line errors
//! of missing files.

use crate::common::parquet::{parts, row_count};
use crate::common::{fresh_dir, gearsweep, run_sweep, stderr, stdout};
use std::path::Path;

/// The number after `prefix` in the line of `text` that starts with it.
fn number_after(text: &str, prefix: &str) -> f64 {
    let line = text
        .lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no `{prefix}` in:\n{text}"));
    let rest = &line[prefix.len()..];
    let n: String = rest
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    n.parse()
        .unwrap_or_else(|_| panic!("no number after `{prefix}`: {line}"))
}

/// `on disk: about X UNIT`, bytes.
fn planned_bytes(text: &str) -> f64 {
    let x = number_after(text, "on disk: about ");
    let line = text.lines().find(|l| l.starts_with("on disk:")).unwrap();
    let unit = line["on disk: about ".len()..]
        .split_whitespace()
        .nth(1)
        .unwrap();
    x * match unit {
        "B" => 1.0,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0 * 1024.0 * 1024.0,
        u => panic!("unit {u}"),
    }
}

/// Bytes of every file under `dir`.
fn bytes_under(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            if p.is_dir() {
                bytes_under(&p)
            } else {
                std::fs::metadata(&p).unwrap().len()
            }
        })
        .sum()
}

/// Plans and runs `spec` (on two threads); returns the plan's text and the dataset.
fn plan_and_run(name: &str, spec: &str) -> (String, std::path::PathBuf) {
    let dir = fresh_dir("plan", name);
    let file = dir.join("s.toml");
    std::fs::write(&file, spec).unwrap();
    let p = gearsweep(&["plan", file.to_str().unwrap()]);
    assert!(p.status.success(), "{}", stderr(&p));
    let out = dir.join("out");
    let o = run_sweep(file.to_str().unwrap(), &out, &["--threads", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    (stdout(&p), out)
}

/// The rows, bytes and time of a plan against its run's dataset.
fn check(text: &str, out: &Path, rows_tolerance: f64) {
    let planned = number_after(text, "sidebands rows: ");
    let rows: usize = parts(&out.join("sidebands"))
        .iter()
        .map(|p| row_count(p))
        .sum();
    assert!(rows > 0);
    assert!(
        (planned - rows as f64).abs() <= rows_tolerance * rows as f64,
        "planned {planned} rows, wrote {rows}:\n{text}"
    );
    let bytes = bytes_under(out) as f64;
    let pb = planned_bytes(text);
    assert!(
        pb <= 2.0 * bytes && bytes <= 2.0 * pb,
        "planned {pb} bytes, wrote {bytes}:\n{text}"
    );
    let time = text
        .lines()
        .find(|l| l.starts_with("time: about "))
        .unwrap_or_else(|| panic!("no time estimate:\n{text}"));
    assert!(
        time.contains(" on ") && time.contains("thread(s)"),
        "{time}"
    );
    assert!(text.contains("free space: "), "{text}");
}

#[test]
fn plan_sizes_a_phenomenological_sweep() {
    let (text, out) = plan_and_run(
        "phen",
        "base = \"feki2017-case1\"\ndesign = \"sobol\"\nsamples = 600\nseed = 3\n\
         [gearbox]\nassembly = \"warn\"\n\
         [[axis]]\nparam = \"stage1.ring_teeth\"\nrange = { from = 140, to = 160 }\n\
         [[axis]]\nparam = \"stage1.spacing_deg\"\nvalues = [[0, 120, 240], [0, 118, 242]]\n\
         [[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = { from = 1.0e8, to = 5.0e8 }\n",
    );
    check(&text, &out, 0.10);
    // The stiffness axis changes no phenomenological line; the others do.
    assert!(
        text.contains("note: axis stage1.ring_mesh_stiffness changes no phenomenological line"),
        "{text}"
    );
    assert!(!text.contains("note: axis stage1.ring_teeth"), "{text}");
    assert!(!text.contains("note: axis stage1.spacing_deg"), "{text}");
}

/// The lumped model writes every line of the output range: 2 harmonics x 13 sidebands, on
/// stage 1 with intermodulation orders -1..1 and on stage 2 with the stage-1 orders -1..1
/// too, and on each stage the 13 cross-stage lines `(0, q, 1)`: 2 x (26 x 3 + 13) = 182 rows
/// a job, exactly.
#[test]
fn plan_counts_the_lumped_rows_exactly() {
    let (text, out) = plan_and_run(
        "lumped",
        "base = \"feki2017-case1\"\nmodels = [\"lumped\"]\n\
         [[axis]]\nparam = \"input_speed_hz\"\nrange = { from = 6.0, to = 9.0, steps = 40 }\n\
         [output]\nharmonics = 2\nsidebands = 6\nintermod = 1\n",
    );
    check(&text, &out, 0.0);
    assert_eq!(number_after(&text, "sidebands rows: "), (40 * 182) as f64);
    assert!(text.contains("(lumped 7280 exact)"), "{text}");
}

#[test]
fn plan_sizes_a_sweep_with_signals() {
    let (text, out) = plan_and_run(
        "signals",
        "base = \"feki2017-case1\"\n\
         [[axis]]\nparam = \"input_speed_hz\"\nrange = { from = 5.0, to = 10.0, steps = 60 }\n\
         [output]\nharmonics = 2\nsidebands = 4\nintermod = 1\n\
         signals = { rate = 5000, seconds = 0.5, noise_snr_db = 20 }\n",
    );
    check(&text, &out, 0.10);
    assert!(text.contains("signals "), "{text}");
    // The signals dominate the bytes: the plan counts them.
    assert!(bytes_under(&out.join("signals")) > bytes_under(&out) / 2);
}

/// Infeasible jobs: the most frequent reason, counted, with the policy that runs them.
#[test]
fn plan_gives_the_infeasibility_reasons_with_the_assembly_hint() {
    let dir = fresh_dir("plan", "infeasible");
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "base = \"feki2017-case1\"\n\
         [[axis]]\nparam = \"stage1.ring_teeth\"\nrange = { from = 140, to = 160, steps = 21 }\n",
    )
    .unwrap();
    let p = gearsweep(&["plan", file.to_str().unwrap()]);
    let text = stdout(&p);
    // Case 1's stage 1 (Zs = 21, Zp = 64, three equally spaced planets): a ring count is
    // buildable when (21 + Zr) / 3 is an integer (mounting) and |Zr - 21 - 128| <= 2 (the
    // centre distance); both rules from the gearbox docs, counted here.
    let (mut infeasible, mut mount_only) = (0, 0);
    for zr in 140i64..=160 {
        let mounts = (21 + zr) % 3 == 0;
        let fits = (zr - 21 - 2 * 64).abs() <= 2;
        if !(mounts && fits) {
            infeasible += 1;
        }
        if !mounts && fits {
            mount_only += 1;
        }
    }
    assert!(
        text.contains(&format!("  infeasible: {infeasible}\n")),
        "{infeasible}: {text}"
    );
    let reasons: Vec<&str> = text
        .lines()
        .map(str::trim_start)
        .filter(|l| l.contains(" infeasible: stage 1"))
        .collect();
    assert!(!reasons.is_empty(), "{text}");
    for line in &reasons {
        assert!(line.contains("assembly = \"warn\""), "{line}");
    }
    // The counts are of each kind of reason: together every infeasible job, and the
    // mounting-only kind as many as the rings that fit but cannot be mounted.
    let count = |l: &str| l.split(' ').next().unwrap().parse::<usize>().unwrap();
    assert_eq!(
        reasons.iter().map(|l| count(l)).sum::<usize>(),
        infeasible,
        "{text}"
    );
    assert!(
        reasons.iter().any(|l| count(l) == mount_only
            && l.contains("cannot be mounted")
            && !l.contains("centre distance")),
        "{mount_only}: {text}"
    );
}

/// A gearbox file where a sweep spec belongs: one line saying to use it as `base`, from
/// `plan` and from `run` (exit 2, nothing written).
#[test]
fn a_gearbox_file_is_named_as_such() {
    let dir = fresh_dir("plan", "gearbox");
    let file = dir.join("mine.toml");
    std::fs::write(
        &file,
        "extends = \"feki2017-case1\"\ninput_speed_hz = 8.0\n",
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let out = dir.join("out");
    for args in [
        vec!["plan", f],
        vec!["run", f, "--out", out.to_str().unwrap()],
    ] {
        let o = gearsweep(&args);
        assert_eq!(o.status.code(), Some(2));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("mine.toml: this is a gearbox file; use it as `base`"),
            "{err}"
        );
    }
    assert!(!out.exists());
}

/// A missing spec: `FILE: cannot read: ...`, one colon after the file name.
#[test]
fn a_missing_spec_has_one_colon_after_its_name() {
    let o = gearsweep(&["plan", "nosuch.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("nosuch.toml: cannot read"), "{err}");
    assert!(!err.contains(": :"), "{err}");
}

/// `run --out` under a missing parent says it creates it, and does.
#[test]
fn run_says_it_creates_a_missing_parent() {
    let dir = fresh_dir("plan", "parent");
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\nvalues = [7.0]\n",
    )
    .unwrap();
    let out = dir.join("new").join("deeper").join("out");
    let o = gearsweep(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let said: Vec<&str> = err.lines().filter(|l| l.contains("creating")).collect();
    assert_eq!(
        said,
        [format!(
            "gearsweep: creating {} (missing parent of --out {})",
            dir.join("new").display(),
            out.display()
        )],
        "{err}"
    );
    assert!(out.join("manifest.json").exists());
}
