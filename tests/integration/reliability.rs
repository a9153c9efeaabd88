//! Nothing is lost: kills at several points, write failures (full and read-only directories),
//! two processes on one directory, a fuzzed spec parser, and the command-line mistakes.
//!
//! Each interrupted or failed dataset must resume into one equal to an uninterrupted run:
//! checked with `gearsweep status` (every job once) and `gearsweep diff` against the
//! uninterrupted run (every job and line equal; diff itself is tested in tests/diff.rs).
//!
//! Kills are checked to have interrupted the run before the resume is tested: the process died
//! of SIGKILL (not a normal exit) and `gearsweep status` reports jobs missing. A kill after a
//! fixed delay that finds the run already finished (a fast machine) is retried with half the
//! delay, so the interruption is certain without timing asserts.
//!
//! Skipped cases are said and counted. Two cases need a capability the machine may lack:
//! refusing root a write (`chattr +i`, else mode 0555 for a non-root user) and mounting a
//! tmpfs. Where it is missing the case writes `SKIPPED: reliability::<test>: <reason>` straight
//! to stderr (past the harness's capture, so `cargo test` shows it) and passes, and the test
//! `skipped_cases_are_counted` runs the same probes and prints
//! `SKIPPED: reliability: N of 2 capability cases skipped (...)`. With
//! `GEARSWEEP_NO_SKIP=1` (a CI runner that has the capabilities) a missing capability fails
//! the case and the count instead.

use crate::common;

use common::parquet::part_count;
use common::{fresh_dir, gearsweep, run_sweep, stderr};
use gearsweep::sweep::Spec;
use std::io::Write;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};
use std::time::{Duration, Instant};

/// 40 000 quick jobs in parts of 8 000 lines (about 30 parts): a run takes a second or two.
const SPEC: &str = "name = \"rel\"\nbase = \"feki2017-case1\"\ndesign = \"random\"\n\
samples = 40000\nseed = 11\n\
[[axis]]\nparam = \"input_speed_hz\"\nrange = { from = 5.0, to = 10.0 }\n\
[output]\nharmonics = 2\nsidebands = 3\nintermod = 1\npart_rows = 8000\n";

struct Case {
    dir: PathBuf,
    spec: String,
    full: PathBuf,
}

/// A spec file and an uninterrupted run of it.
fn case(name: &str) -> Case {
    let dir = fresh_dir("reliability", name);
    let spec = dir.join("s.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let spec = spec.to_str().unwrap().to_string();
    let full = dir.join("full");
    let o = run_sweep(&spec, &full, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    Case { dir, spec, full }
}

fn spawn_run(spec: &str, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args(["run", spec, "--out", out.to_str().unwrap(), "--quiet"])
        .args(extra)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Committed jobs parts of the dataset `out`.
fn committed(out: &Path) -> usize {
    part_count(&out.join("jobs"))
}

/// Waits until `out` holds `parts` committed jobs parts (or the manifest, for 0).
fn wait_for(out: &Path, parts: usize) {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        if out.join("manifest.json").exists() && committed(out) >= parts {
            return;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("{} never reached {parts} parts", out.display());
}

fn resume(spec: &str, out: &Path) -> Output {
    run_sweep(spec, out, &["--resume"])
}

/// The dataset is complete and equals the uninterrupted run.
fn assert_equal_to_full(c: &Case, out: &Path) {
    let s = gearsweep(&["status", out.to_str().unwrap()]);
    assert_eq!(
        s.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&s.stdout)
    );
    let d = gearsweep(&["diff", c.full.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(
        d.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&d.stdout)
    );
}

/// SIGKILLs `child`; true if it died of the kill, false if it had already exited.
fn kill(mut child: Child) -> bool {
    let _ = child.kill();
    let status = child.wait().unwrap();
    match status.signal() {
        Some(9) => true,
        None => false,
        Some(s) => panic!("the run died of signal {s}, not the test's SIGKILL"),
    }
}

/// The run into `out` was interrupted: `gearsweep status` exits 1 and reports jobs missing.
fn assert_incomplete(out: &Path) {
    let o = gearsweep(&["status", out.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("status --json");
    let missing: u64 = v["shards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["missing"].as_u64().unwrap())
        .sum();
    assert!(missing > 0, "{v}");
}

/// Kills `child`, asserting that it was interrupted and left jobs missing in `out`.
fn kill_and_check(child: Child, out: &Path) {
    assert!(
        kill(child),
        "the run into {} finished before the kill",
        out.display()
    );
    assert_incomplete(out);
}

#[test]
fn sigkill_at_several_points_then_resume_equals_an_uninterrupted_run() {
    let c = case("kill");
    // kill as soon as the run has started, after the first part, after several parts, and
    // after fixed delays (anywhere, e.g. between the two renames of a part pair)
    enum When {
        Parts(usize),
        Millis(u64),
    }
    let points = [
        When::Parts(0),
        When::Parts(1),
        When::Parts(5),
        When::Millis(37),
        When::Millis(260),
        When::Millis(610),
    ];
    for (i, when) in points.iter().enumerate() {
        let out = c.dir.join(format!("cut{i}"));
        match when {
            When::Parts(n) => {
                let child = spawn_run(&c.spec, &out, &["--threads", "2"]);
                wait_for(&out, *n);
                kill_and_check(child, &out);
            }
            When::Millis(ms) => {
                // a run that finished before the delay ran out is no interruption: again,
                // sooner (a delay of 0 still kills a run that has not written its manifest,
                // which the Parts(0) point covers; stop halving at 1 ms)
                let mut ms = *ms;
                loop {
                    let child = spawn_run(&c.spec, &out, &["--threads", "2"]);
                    std::thread::sleep(Duration::from_millis(ms));
                    if kill(child) {
                        break;
                    }
                    assert!(ms > 1, "every run finished within 1 ms");
                    std::fs::remove_dir_all(&out).unwrap();
                    ms /= 2;
                }
                if out.join("manifest.json").exists() {
                    assert_incomplete(&out);
                }
            }
        }
        let o = resume(&c.spec, &out);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_equal_to_full(&c, &out);
    }
    // killed again while resuming, then resumed to the end
    let out = c.dir.join("twice");
    let child = spawn_run(&c.spec, &out, &[]);
    wait_for(&out, 2);
    kill_and_check(child, &out);
    let before = committed(&out);
    let child = spawn_run(&c.spec, &out, &["--resume"]);
    wait_for(&out, before + 2);
    kill_and_check(child, &out);
    assert!(resume(&c.spec, &out).status.success());
    assert_equal_to_full(&c, &out);
}

/// A case that cannot run here: says so past the harness's output capture, or fails when
/// `GEARSWEEP_NO_SKIP=1` asks for every case.
fn skip(test: &str, reason: &str) {
    if no_skip() {
        panic!("{test}: {reason}, and GEARSWEEP_NO_SKIP=1 forbids skipping");
    }
    let _ = writeln!(std::io::stderr(), "SKIPPED: reliability::{test}: {reason}");
}

fn no_skip() -> bool {
    std::env::var("GEARSWEEP_NO_SKIP").is_ok_and(|v| v == "1")
}

/// Whether a new file can be refused in a directory here (see [`make_read_only`]).
fn can_refuse_writes() -> bool {
    let d = fresh_dir("reliability", "probe-readonly");
    let undo = make_read_only(&d);
    let ok = undo.is_some();
    if let Some(undo) = undo {
        undo();
    }
    let _ = std::fs::remove_dir_all(&d);
    ok
}

/// Whether a tmpfs can be mounted here (see [`mount_tmpfs`]).
fn can_mount_tmpfs() -> bool {
    let d = fresh_dir("reliability", "probe-tmpfs");
    let ok = mount_tmpfs(&d, "64k");
    if ok {
        sh(&["umount", d.to_str().unwrap()]);
    }
    let _ = std::fs::remove_dir_all(&d);
    ok
}

const NO_READ_ONLY: &str = "no directory can refuse this user a write (root without chattr +i)";
const NO_TMPFS: &str = "this process may not mount a tmpfs";

#[test]
fn skipped_cases_are_counted() {
    let probes = [
        (
            "a_read_only_directory_ends_with_a_clear_error_and_the_dataset_resumes",
            can_refuse_writes(),
            NO_READ_ONLY,
        ),
        (
            "a_full_disk_ends_with_a_clear_error_and_the_dataset_resumes",
            can_mount_tmpfs(),
            NO_TMPFS,
        ),
    ];
    let skipped: Vec<String> = probes
        .iter()
        .filter(|(_, ok, _)| !ok)
        .map(|(t, _, why)| format!("{t}: {why}"))
        .collect();
    let line = format!(
        "reliability: {} of {} capability cases skipped{}",
        skipped.len(),
        probes.len(),
        if skipped.is_empty() {
            String::new()
        } else {
            format!(" ({})", skipped.join("; "))
        }
    );
    if !skipped.is_empty() {
        assert!(
            !no_skip(),
            "{line}, and GEARSWEEP_NO_SKIP=1 forbids skipping"
        );
        let _ = writeln!(std::io::stderr(), "SKIPPED: {line}");
    }
}

/// Runs `cmd`; true if it succeeded.
fn sh(cmd: &[&str]) -> bool {
    Command::new(cmd[0])
        .args(&cmd[1..])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

fn writable(dir: &Path) -> bool {
    let probe = dir.join(".probe");
    let ok = std::fs::write(&probe, b"x").is_ok();
    let _ = std::fs::remove_file(&probe);
    ok
}

/// Makes `dir` refuse new files: `chattr +i` (which binds root too), else mode 0555 (which
/// binds other users). Returns how to undo it, or None when neither works here.
fn make_read_only(dir: &Path) -> Option<Box<dyn Fn()>> {
    let p = dir.to_str().unwrap().to_string();
    if sh(&["chattr", "+i", &p]) && !writable(dir) {
        return Some(Box::new(move || {
            sh(&["chattr", "-i", &p]);
        }));
    }
    sh(&["chattr", "-i", &p]);
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o555)).ok()?;
    if !writable(dir) {
        let d = dir.to_path_buf();
        return Some(Box::new(move || {
            let _ = std::fs::set_permissions(&d, std::fs::Permissions::from_mode(0o755));
        }));
    }
    let _ = std::fs::set_permissions(dir, std::fs::Permissions::from_mode(0o755));
    None
}

fn one_line_error(o: &Output, want: &[&str]) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(
        !e.contains("panicked") && !e.contains("internal error"),
        "{e}"
    );
    assert!(
        want.iter().any(|w| e.contains(w)),
        "'{e}' should name one of {want:?}"
    );
}

#[test]
fn a_read_only_directory_ends_with_a_clear_error_and_the_dataset_resumes() {
    const TEST: &str = "a_read_only_directory_ends_with_a_clear_error_and_the_dataset_resumes";
    if !can_refuse_writes() {
        // Root on a file system without `chattr +i`: nothing here can refuse root a write
        // (the full-disk case below covers the same error path where tmpfs can be mounted).
        return skip(TEST, NO_READ_ONLY);
    }
    let c = case("readonly");
    let out = c.dir.join("cut");
    let child = spawn_run(&c.spec, &out, &[]);
    wait_for(&out, 3);
    kill_and_check(child, &out);
    let parts_before = committed(&out);
    let Some(undo) = make_read_only(&out.join("sidebands")) else {
        return skip(TEST, NO_READ_ONLY);
    };
    let o = resume(&c.spec, &out);
    undo();
    one_line_error(&o, &["Operation not permitted", "Permission denied"]);
    assert_eq!(committed(&out), parts_before, "a failed run adds no parts");
    assert!(resume(&c.spec, &out).status.success());
    assert_equal_to_full(&c, &out);
}

/// A small tmpfs mounted on `dir`, if this process may mount (root in a sandbox that
/// allows it). Returns false otherwise.
fn mount_tmpfs(dir: &Path, size: &str) -> bool {
    std::fs::create_dir_all(dir).unwrap();
    sh(&[
        "mount",
        "-t",
        "tmpfs",
        "-o",
        &format!("size={size}"),
        "tmpfs",
        dir.to_str().unwrap(),
    ])
}

#[test]
fn a_full_disk_ends_with_a_clear_error_and_the_dataset_resumes() {
    const TEST: &str = "a_full_disk_ends_with_a_clear_error_and_the_dataset_resumes";
    if !can_mount_tmpfs() {
        // Without mount rights, a full disk cannot be made here; the read-only case above
        // covers the same error path (a part that cannot be written).
        return skip(TEST, NO_TMPFS);
    }
    let c = case("full");
    let mnt = c.dir.join("mnt");
    if !mount_tmpfs(&mnt, "400k") {
        return skip(TEST, NO_TMPFS);
    }
    struct Unmount(PathBuf);
    impl Drop for Unmount {
        fn drop(&mut self) {
            sh(&["umount", self.0.to_str().unwrap()]);
        }
    }
    let _guard = Unmount(mnt.clone());
    let out = mnt.join("out");
    let o = gearsweep(&["run", &c.spec, "--out", out.to_str().unwrap(), "--quiet"]);
    one_line_error(&o, &["No space left on device"]);
    let parts = committed(&out);
    // more room, then resume in place
    assert!(sh(&[
        "mount",
        "-o",
        "remount,size=64m",
        mnt.to_str().unwrap()
    ]));
    assert!(resume(&c.spec, &out).status.success());
    assert!(committed(&out) > parts);
    assert_equal_to_full(&c, &out);
}

#[test]
fn two_processes_on_one_directory_cannot_corrupt_it() {
    let c = case("two");
    let out = c.dir.join("out");
    let mut first = spawn_run(&c.spec, &out, &["--threads", "1"]);
    wait_for(&out, 1);
    // Held stopped (its lock held) while the others try, so that it cannot finish first
    // however fast the machine is; resumed after.
    let pid = first.id().to_string();
    assert!(sh(&["kill", "-STOP", &pid]));
    for extra in [&["--resume"][..], &["--overwrite"][..]] {
        let mut args = vec!["run", &c.spec, "--out", out.to_str().unwrap(), "--quiet"];
        args.extend_from_slice(extra);
        let o = gearsweep(&args);
        one_line_error(&o, &["another gearsweep process is running"]);
    }
    assert!(sh(&["kill", "-CONT", &pid]));
    assert!(first.wait().unwrap().success());
    assert_equal_to_full(&c, &out);
}

/// Spec texts that are valid, then mutated.
const SEEDS: [&str; 4] = [
    SPEC,
    "name = \"g\"\nbase = \"feki2017-case2\"\nmodels = [\"phenomenological\", \"lumped\"]\n\
     design = \"grid\"\n[gearbox]\nassembly = \"warn\"\n\
     [[axis]]\nparam = \"stage1.spacing_deg\"\nvalues = [[0, 120, 240], [0, 118, 242]]\n\
     [[axis]]\nparam = \"stage1.ring_mesh_stiffness\"\nrange = { from = 1e8, to = 5e8, steps = 3, scale = \"log\" }\n",
    "base = \"feki2017-case1\"\ndesign = \"sobol\"\nsamples = 64\nseed = 2\n\
     [[axis]]\nparam = \"stage2.planets\"\nvalues = [3, 4, 5]\n\
     [[axis]]\nparam = \"lumped.damping_ratio\"\nrange = { from = 0.01, to = 0.1 }\n",
    "base = \"feki2017-case1\"\ndesign = \"zip\"\n\
     [[axis]]\nparam = \"stage1.sun_teeth\"\nvalues = [21, 22]\n\
     [[axis]]\nparam = \"input_speed_hz\"\nvalues = [7.1, 6.9]\n[output]\nharmonics = 2\n",
];

const ALPHABET: &[u8] = b"[]{}=\",.-+_#\n 0123456789eEaxisparamvaluesrangefromtostepsscalelogtruefalse\\\t'\x7f\xc3\xa9";

#[test]
fn the_spec_parser_never_panics_and_errors_are_one_line() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let path = Path::new("fuzz.toml");
    let (mut ok, mut err) = (0, 0);
    for i in 0..6000 {
        let base = SEEDS[i % SEEDS.len()].as_bytes();
        let mut text = base.to_vec();
        let edits = 1 + next() % 6;
        for _ in 0..edits {
            let at = (next() as usize) % (text.len() + 1);
            match next() % 5 {
                0 if at < text.len() => {
                    text.remove(at);
                }
                1 => text.insert(at, ALPHABET[(next() as usize) % ALPHABET.len()]),
                2 if at < text.len() => text[at] = ALPHABET[(next() as usize) % ALPHABET.len()],
                3 => text.truncate(at),
                _ => {
                    // duplicate a slice (repeated keys, tables)
                    let len = (next() as usize) % 40;
                    let from = (next() as usize) % text.len().max(1);
                    let piece: Vec<u8> = text.iter().skip(from).take(len).copied().collect();
                    let at = at.min(text.len());
                    text.splice(at..at, piece);
                }
            }
        }
        if i % 50 == 0 {
            // plain noise too
            text = (0..(next() % 300)).map(|_| next() as u8).collect();
        }
        let s = String::from_utf8_lossy(&text).into_owned();
        let r = std::panic::catch_unwind(|| Spec::parse(path, &s).map(|_| ()));
        match r {
            Err(_) => panic!("the parser panicked on:\n{s}"),
            Ok(Ok(())) => ok += 1,
            Ok(Err(e)) => {
                let m = e.to_string();
                assert!(!m.is_empty() && !m.contains('\n'), "{m:?} for:\n{s}");
                assert!(m.contains("fuzz.toml"), "{m} names the file");
                err += 1;
            }
        }
    }
    // both outcomes occur: the mutations are not all fatal, nor all harmless
    assert!(ok > 20 && err > 1000, "ok {ok}, err {err}");
}

#[test]
fn command_line_mistakes_are_exit_2_with_one_line_and_nothing_written() {
    let d = fresh_dir("reliability", "cli");
    let spec = d.join("s.toml");
    std::fs::write(&spec, "base = \"feki2017-case1\"\n").unwrap();
    let s = spec.to_str().unwrap();
    let out = d.join("out");
    let o = out.to_str().unwrap();
    let a_file = d.join("file");
    std::fs::write(&a_file, "x").unwrap();
    let f = a_file.to_str().unwrap();
    let dstr = d.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![], "subcommand"),
        (vec!["run"], "SPEC"),
        (vec!["run", s], "--out"),
        (vec!["run", s, "--out"], "--out"),
        (vec!["run", s, "--out", o, "--threads", "0"], "--threads"),
        (vec!["run", s, "--out", o, "--threads", "-1"], "-1"),
        (vec!["run", s, "--out", o, "--threads", "many"], "many"),
        (vec!["run", s, "--out", o, "--shard", "4/4"], "4/4"),
        (vec!["run", s, "--out", o, "--shard", "0/0"], "0/0"),
        (vec!["run", s, "--out", o, "--shard", "a/b"], "a/b"),
        (vec!["run", s, "--out", o, "--shard", "1"], "--shard"),
        (vec!["run", s, "--out", o, "--shard", "-1/4"], "-1"),
        (
            vec!["run", s, "--out", o, "--resume", "--overwrite"],
            "--overwrite",
        ),
        (vec!["run", s, "--out", o, "--bogus"], "--bogus"),
        (
            vec!["run", "/no/such/spec.toml", "--out", o],
            "/no/such/spec.toml",
        ),
        (vec!["run", dstr, "--out", o], dstr),
        (vec!["run", s, "--out", f], f),
        (vec!["plan"], "SPEC"),
        (vec!["status"], "DIR"),
        (vec!["status", dstr], "not a gearsweep dataset"),
        (vec!["diff", dstr], "B"),
        (vec!["diff", dstr, dstr], "not a gearsweep dataset"),
        (
            vec!["spectrum", "--preset", "feki2017-case1", "--model", "fem"],
            "fem",
        ),
        (vec!["modes"], "--preset"),
        (vec!["classify", "--planets", "3"], "--ring-teeth"),
    ];
    for (args, want) in cases {
        let r = gearsweep(&args);
        let e = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains(want), "{args:?}: '{e}' should name '{want}'");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
        assert!(!out.exists(), "{args:?} wrote {o}");
        assert_eq!(std::fs::read_to_string(&a_file).unwrap(), "x");
    }
}
