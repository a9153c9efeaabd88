//! Interrupted runs keep their finished jobs: SIGINT and SIGTERM commit every finished job,
//! print one line with the command that resumes, and exit 130; a SIGKILL loses at most
//! the jobs finished since the last time-based commit (`[output] commit_every_s`). Every
//! interrupted dataset resumes into one that `gearsweep diff` finds equal to an uninterrupted
//! run, and `gearsweep status` prints a command that can be pasted.
//!
//! The sweeps are lumped (about 10 ms a job by harmonic balance), so a run of 120 jobs takes
//! a second or so on two threads: long enough to be interrupted, short enough for the fast
//! tier. Each signal is sent once the run has shown the state it needs (a part open, parts
//! committed), not after a fixed delay.

use crate::common::parquet::part_count;
use crate::common::{fresh_dir, gearsweep, run_sweep, stderr, stdout};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Jobs of the test sweeps.
const JOBS: u64 = 120;

/// A lumped sweep of [`JOBS`] jobs whose parts commit every `commit_every_s` seconds.
fn spec(commit_every_s: f64) -> String {
    format!(
        "name = \"intr\"\nbase = \"feki2017-case1\"\nmodels = [\"lumped\"]\n\
         design = \"random\"\nsamples = {JOBS}\nseed = 5\n\
         [[axis]]\nparam = \"input_speed_hz\"\nrange = {{ from = 5.0, to = 10.0 }}\n\
         [output]\nharmonics = 2\nsidebands = 6\nintermod = 1\ncommit_every_s = {commit_every_s}\n"
    )
}

/// The spec file in `dir` and an uninterrupted run of it (`dir/full`).
fn setup(dir: &Path, commit_every_s: f64) -> (String, PathBuf) {
    let file = dir.join("s.toml");
    std::fs::write(&file, spec(commit_every_s)).unwrap();
    let file = file.to_str().unwrap().to_string();
    let full = dir.join("full");
    let o = run_sweep(&file, &full, &["--threads", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    (file, full)
}

fn spawn(spec: &str, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args([
            "run",
            spec,
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "2",
        ])
        .args(extra)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Names of the `.tmp` files under `out` (parts being written).
fn tmp_files(out: &Path) -> Vec<String> {
    let mut v = Vec::new();
    for sub in ["", "jobs", "sidebands"] {
        if let Ok(d) = std::fs::read_dir(out.join(sub)) {
            for e in d.flatten() {
                let n = e.file_name().to_string_lossy().into_owned();
                if n.ends_with(".tmp") {
                    v.push(format!("{sub}/{n}"));
                }
            }
        }
    }
    v
}

/// Whether a jobs part is being written (a job was handed to the writer).
fn part_open(out: &Path) -> bool {
    tmp_files(out).iter().any(|f| f.starts_with("jobs/"))
}

/// Waits (at most 60 s) until `ready` holds for `out`.
fn wait_until(out: &Path, what: &str, ready: impl Fn(&Path) -> bool) {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        if ready(out) {
            return;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("{}: never {what}", out.display());
}

fn send(child: &Child, signal: &str) {
    let s = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(s.success());
}

/// `gearsweep status --json`: (jobs with a row, jobs missing), over every shard.
fn kept_and_missing(out: &Path) -> (u64, u64) {
    let o = gearsweep(&["status", out.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("status --json");
    let sum = |k: &str| -> u64 {
        v["shards"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s[k].as_u64().unwrap())
            .sum()
    };
    (
        sum("ok") + sum("failed") + sum("infeasible"),
        sum("missing"),
    )
}

/// Runs a command line printed by gearsweep (plain words, as the tests' paths are).
fn run_printed(cmd: &str) -> std::process::Output {
    let words: Vec<&str> = cmd.split_whitespace().collect();
    assert_eq!(words[0], "gearsweep", "{cmd}");
    Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args(&words[1..])
        .arg("--quiet")
        .output()
        .unwrap()
}

/// `gearsweep diff` finds `a` and `b` equal.
fn assert_agree(a: &Path, b: &Path) {
    let d = gearsweep(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(d.status.code(), Some(0), "{}", stdout(&d));
}

/// SIGINT once a part is open (jobs finished, none committed: `commit_every_s` is 10 s and
/// the part row bound far off): the run commits them, prints the one line, exits 130, and
/// leaves no `.tmp` file; the printed command resumes it to the uninterrupted run's dataset.
#[test]
fn sigint_commits_finished_jobs_and_the_printed_command_resumes() {
    let dir = fresh_dir("interrupt", "sigint");
    let (spec, full) = setup(&dir, 10.0);
    let out = dir.join("cut");
    let child = spawn(&spec, &out, &["--quiet"]);
    wait_until(&out, "opened a part", part_open);
    assert_eq!(part_count(&out.join("jobs")), 0, "a part committed early");
    send(&child, "-INT");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let err = stderr(&o);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    let rest = lines[0]
        .strip_prefix("gearsweep: interrupted: ")
        .unwrap_or_else(|| panic!("{err}"));
    let (kept, rest) = rest.split_once(" of ").unwrap();
    let kept: u64 = kept.parse().unwrap();
    let resume = format!(
        "{JOBS} jobs kept; resume with gearsweep run {spec} --out {} --resume",
        out.display()
    );
    assert_eq!(rest, resume);
    assert!(kept > 0 && kept < JOBS, "{err}");
    assert_eq!(kept_and_missing(&out), (kept, JOBS - kept));
    assert_eq!(tmp_files(&out), Vec::<String>::new());
    // status prints the same command, to paste.
    let s = gearsweep(&["status", out.to_str().unwrap()]);
    assert_eq!(s.status.code(), Some(1));
    let cmd = format!("gearsweep run {spec} --out {} --resume", out.display());
    assert!(
        stdout(&s).contains(&format!("to finish: `{cmd}`")),
        "{}",
        stdout(&s)
    );
    let r = run_printed(&cmd);
    assert!(r.status.success(), "{}", stderr(&r));
    assert_eq!(kept_and_missing(&out), (JOBS, 0));
    assert_agree(&full, &out);
    std::fs::remove_dir_all(&dir).ok();
}

/// SIGKILL after two time-based commits (`commit_every_s = 0.2`; the part row bound is never
/// reached): the committed jobs are kept, and the resume completes to the uninterrupted
/// run's dataset with no `.tmp` file left.
#[test]
fn sigkill_keeps_the_jobs_of_time_based_commits() {
    let dir = fresh_dir("interrupt", "sigkill");
    let (spec, full) = setup(&dir, 0.2);
    let out = dir.join("cut");
    let mut child = spawn(&spec, &out, &["--quiet"]);
    wait_until(&out, "committed two parts", |o| {
        part_count(&o.join("jobs")) >= 2
    });
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9), "not killed: {status:?}");
    let (kept, missing) = kept_and_missing(&out);
    assert!(kept > 0 && missing > 0, "{kept} kept, {missing} missing");
    let o = run_sweep(&spec, &out, &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(tmp_files(&out), Vec::<String>::new());
    assert_agree(&full, &out);
    std::fs::remove_dir_all(&dir).ok();
}

/// SIGTERM to one shard of two: exit 130, the line names the shard in its command, and
/// `status` gives that shard's command too (the other shard is not started).
#[test]
fn sigterm_to_a_shard_names_the_shard_to_resume() {
    let dir = fresh_dir("interrupt", "sigterm");
    let file = dir.join("s.toml");
    std::fs::write(&file, spec(10.0)).unwrap();
    let spec = file.to_str().unwrap();
    let out = dir.join("cut");
    let child = spawn(spec, &out, &["--shard", "1/2"]);
    wait_until(&out, "opened a part", part_open);
    send(&child, "-TERM");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let err = stderr(&o);
    let cmd = format!(
        "gearsweep run {spec} --out {} --resume --shard 1/2",
        out.display()
    );
    let line = err
        .lines()
        .find(|l| l.starts_with("gearsweep: interrupted: "))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        line.ends_with(&format!(" of {} jobs kept; resume with {cmd}", JOBS / 2)),
        "{line}"
    );
    let s = stdout(&gearsweep(&["status", out.to_str().unwrap()]));
    assert!(
        s.contains("re-run shard(s) 0-1 with `for K in 0 1; do "),
        "{s}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `commit_every_s` must be a positive number of seconds: one line naming the file, the
/// field and the value, exit 2, nothing written.
#[test]
fn commit_every_s_must_be_positive() {
    let dir = fresh_dir("interrupt", "bad");
    for bad in ["0", "-1.5", "nan"] {
        let file = dir.join("s.toml");
        std::fs::write(
            &file,
            spec(1.0).replace("commit_every_s = 1", &format!("commit_every_s = {bad}")),
        )
        .unwrap();
        let out = dir.join("out");
        let o = run_sweep(file.to_str().unwrap(), &out, &[]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("s.toml")
                && err.contains("output.commit_every_s")
                && err.to_lowercase().contains(&bad.to_lowercase()),
            "{err}"
        );
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&dir).ok();
}
