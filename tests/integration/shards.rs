//! Sharded sweeps in one shared directory: `status`, shards started at the same moment,
//! `--overwrite` of one shard, and the union of the shards against a single run.

use crate::common;

use gearsweep::store::dataset::{lock_name, shard_prefix};
use gearsweep::store::read::{read_table, Table};
use std::path::Path;
use std::process::{Command, Output};

use common::{fresh_dir, gearsweep, run_sweep};

/// A 10-job grid with infeasible designs (require policy: Zr = 151 cannot be assembled
/// with three equally spaced planets).
const SPEC: &str = "name = \"shards\"\nbase = \"feki2017-case1\"\ndesign = \"grid\"\n\
[gearbox]\nassembly = \"require\"\n\
[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 151]\n\
[[axis]]\nparam = \"input_speed_hz\"\nvalues = [5.0, 6.0, 7.0, 8.0, 9.0]\n";

fn spec_file(d: &Path) -> String {
    let p = d.join("s.toml");
    std::fs::write(&p, SPEC).unwrap();
    p.to_str().unwrap().to_string()
}

fn run_shard(spec: &str, out: &Path, shard: &str, extra: &[&str]) -> Output {
    let mut args = vec!["--shard", shard];
    args.extend_from_slice(extra);
    run_sweep(spec, out, &args)
}

fn status_json(out: &Path) -> (i32, serde_json::Value) {
    let o = gearsweep(&["status", out.to_str().unwrap(), "--json"]);
    let v = serde_json::from_slice(&o.stdout).expect("status --json prints JSON");
    (o.status.code().unwrap(), v)
}

/// Every row of both tables without the timing column, sorted.
fn content(out: &Path) -> (Vec<String>, Vec<String>) {
    let rows = |t: Table| {
        let skip = t.index("elapsed_s");
        let mut v: Vec<String> = t
            .rows
            .iter()
            .map(|r| {
                r.iter()
                    .enumerate()
                    .filter(|(i, _)| Some(*i) != skip)
                    .map(|(_, v)| format!("{v:?}"))
                    .collect::<Vec<_>>()
                    .join("|")
            })
            .collect();
        v.sort();
        v
    };
    let cols = |table: &str| gearsweep::store::read::column_names(out, table).unwrap();
    let jc = cols("jobs");
    let sc = cols("sidebands");
    let j = read_table(
        out,
        "jobs",
        &jc.iter().map(String::as_str).collect::<Vec<_>>(),
        |_| true,
    )
    .unwrap();
    let s = read_table(
        out,
        "sidebands",
        &sc.iter().map(String::as_str).collect::<Vec<_>>(),
        |_| true,
    )
    .unwrap();
    (rows(j), rows(s))
}

#[test]
fn status_counts_each_shard_until_the_sweep_is_complete() {
    let d = fresh_dir("shards", "status");
    let spec = spec_file(&d);
    let out = d.join("out");
    for k in [0, 2] {
        assert!(run_shard(&spec, &out, &format!("{k}/4"), &[])
            .status
            .success());
    }
    let (code, v) = status_json(&out);
    assert_eq!(code, 1, "incomplete sweep exits 1");
    assert_eq!(v["complete"], false);
    // jobs i with i mod 4 == k: 10 jobs -> 3, 3, 2, 2
    let shards = v["shards"].as_array().unwrap();
    let expected = [3, 3, 2, 2];
    for (k, sh) in shards.iter().enumerate() {
        assert_eq!(sh["jobs"], expected[k]);
        let done = sh["ok"].as_u64().unwrap()
            + sh["failed"].as_u64().unwrap()
            + sh["infeasible"].as_u64().unwrap();
        let ran = k == 0 || k == 2;
        assert_eq!(done, if ran { expected[k] } else { 0 }, "shard {k}");
        assert_eq!(sh["missing"], if ran { 0 } else { expected[k] });
    }
    // the text form names the shards to re-run
    let o = gearsweep(&["status", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("--array=1,3"), "{text}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("incomplete"));

    for k in [1, 3] {
        assert!(run_shard(&spec, &out, &format!("{k}/4"), &[])
            .status
            .success());
        if k == 1 {
            // One shard left: its command to paste, and the Slurm array of that one task.
            let o = gearsweep(&["status", out.to_str().unwrap()]);
            let text = String::from_utf8_lossy(&o.stdout);
            assert!(text.contains("--resume --shard 3/4`"), "{text}");
            assert!(text.contains("--array=3 "), "{text}");
        }
    }
    let (code, v) = status_json(&out);
    assert_eq!(code, 0);
    assert_eq!(v["complete"], true);
    // jobs 5..9 have Zr = 151 (the ring axis is the slow one): infeasible under `require`
    let infeasible: u64 = v["shards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["infeasible"].as_u64().unwrap())
        .sum();
    assert_eq!(infeasible, 5);
    assert_eq!(v["duplicates"], 0);
    assert_eq!(v["misplaced"], 0);
}

#[test]
fn status_sees_a_running_shard_and_refuses_a_foreign_directory() {
    let d = fresh_dir("shards", "running");
    let spec = spec_file(&d);
    let out = d.join("out");
    assert!(run_shard(&spec, &out, "0/2", &[]).status.success());
    // hold shard 1's lock as a running process would
    let lock = std::fs::File::create(out.join(lock_name(1, 2))).unwrap();
    lock.try_lock().unwrap();
    let (code, v) = status_json(&out);
    assert_eq!(code, 1);
    assert_eq!(v["shards"][1]["running"], true);
    assert_eq!(v["shards"][0]["running"], false);
    // and the shard cannot be started twice
    let o = run_shard(&spec, &out, "1/2", &["--resume"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("another gearsweep process"));
    drop(lock);
    let o = gearsweep(&["status", d.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a gearsweep dataset"));
}

#[test]
fn shards_started_together_in_a_new_directory_equal_one_run() {
    let d = fresh_dir("shards", "together");
    let spec = spec_file(&d);
    let single = d.join("single");
    let o = gearsweep(&["run", &spec, "--out", single.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success());
    let want = content(&single);
    for round in 0..4 {
        let out = d.join(format!("out{round}"));
        let children: Vec<_> = (0..4)
            .map(|k| {
                Command::new(env!("CARGO_BIN_EXE_gearsweep"))
                    .args([
                        "run",
                        &spec,
                        "--out",
                        out.to_str().unwrap(),
                        "--shard",
                        &format!("{k}/4"),
                        "--quiet",
                    ])
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success(), "round {round}");
        }
        assert_eq!(status_json(&out).0, 0);
        assert_eq!(content(&out), want, "round {round}");
    }
}

#[test]
fn overwrite_of_one_shard_keeps_the_other_shards() {
    let d = fresh_dir("shards", "overwrite");
    let spec = spec_file(&d);
    let out = d.join("out");
    for k in 0..3 {
        assert!(run_shard(&spec, &out, &format!("{k}/3"), &[])
            .status
            .success());
    }
    let parts = |k: u64| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(out.join("jobs"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(&shard_prefix(k, 3)))
            .collect();
        v.sort();
        v
    };
    let before: Vec<_> = (0..3).map(parts).collect();
    let stamp = |name: &str| {
        std::fs::metadata(out.join("jobs").join(name))
            .unwrap()
            .modified()
            .unwrap()
    };
    let t0 = stamp(&before[0][0]);
    let o = run_shard(&spec, &out, "1/3", &["--overwrite"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(parts(0), before[0]);
    assert_eq!(parts(2), before[2]);
    assert_eq!(stamp(&before[0][0]), t0);
    assert_eq!(status_json(&out).0, 0);
    // the dataset still holds every job once
    let (jobs, _) = content(&out);
    assert_eq!(jobs.len(), 10);
    let ids = read_table(&out, "jobs", &["job_id"], |_| true).unwrap();
    let mut ids: Vec<u64> = ids.rows.iter().map(|r| r[0].as_u64().unwrap()).collect();
    ids.sort();
    assert_eq!(ids, (0..10).collect::<Vec<u64>>());
}

#[test]
fn a_start_killed_before_its_manifest_leaves_a_directory_that_runs() {
    // what a start leaves before the manifest: empty table directories and a lock file
    let d = fresh_dir("shards", "half-started");
    let spec = spec_file(&d);
    let out = d.join("out");
    std::fs::create_dir_all(out.join("jobs")).unwrap();
    std::fs::create_dir_all(out.join("sidebands")).unwrap();
    std::fs::write(out.join(lock_name(0, 1)), "").unwrap();
    let o = gearsweep(&["run", &spec, "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(status_json(&out).0, 0);
    // but a directory with anything else in it stays refused, untouched
    let other = d.join("other");
    std::fs::create_dir_all(other.join("jobs")).unwrap();
    std::fs::write(other.join("jobs").join("notes.txt"), "mine").unwrap();
    let o = gearsweep(&["run", &spec, "--out", other.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(other.join("jobs").join("notes.txt")).unwrap(),
        "mine"
    );
    assert!(!other.join("manifest.json").exists());
}
