//! `gearsweep run`: a sweep into a dataset directory.

use super::args::RunArgs;
use super::CliError;
use crate::store::dataset::{DatasetError, OpenMode, Refusal};
use crate::sweep::progress::ProgressMode;
use crate::sweep::{self, RunError, RunOptions, Spec};

/// Bytes as MiB.
pub(super) fn mib(b: u64) -> f64 {
    b as f64 / (1024.0 * 1024.0)
}

/// A word for a shell command line: as it is when it has only safe characters, else in
/// single quotes (so a printed command can be pasted).
pub(super) fn shell_word(s: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c);
    if !s.is_empty() && s.chars().all(safe) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The command that resumes a run: `gearsweep run SPEC --out DIR --resume`, with the
/// `--shard K/N` of a sharded run.
pub(super) fn resume_command(spec: &str, out: &str, shard: Option<crate::sweep::Shard>) -> String {
    let shard = match shard {
        Some(s) if s.count > 1 => format!(" --shard {s}"),
        _ => String::new(),
    };
    format!(
        "gearsweep run {} --out {} --resume{shard}",
        shell_word(spec),
        shell_word(out)
    )
}

/// The library's refusal with the flag that would change the answer.
fn refusal_with_hint(r: &Refusal) -> String {
    let hint = match r {
        Refusal::NotADataset { .. } | Refusal::FormatVersion { .. } => String::new(),
        Refusal::NotEmpty { .. } => " (choose an empty or new --out)".into(),
        Refusal::OtherSweep { .. } => "; choose another --out, or --overwrite to replace it".into(),
        Refusal::ShardCount { started, .. } => {
            format!(": run every shard with --shard K/{started}")
        }
        Refusal::TableSchema { .. } => {
            "; resume it with the gearsweep that started it, or run with --overwrite".into()
        }
        Refusal::AlreadyHolds { .. } => {
            "; use --resume to continue or --overwrite to start again".into()
        }
    };
    format!("{r}{hint}")
}

pub(super) fn run(a: &RunArgs) -> Result<(), CliError> {
    if let Some(t) = a.threads {
        if !(1..=1024).contains(&t) {
            return Err(CliError::usage(format!(
                "--threads {t}: must be from 1 to 1024"
            )));
        }
    }
    let spec = Spec::load(&a.spec).map_err(|e| CliError::usage(e.to_string()))?;
    for w in spec.warnings().iter().filter(|_| !a.quiet) {
        eprintln!("gearsweep: warning: {w}");
    }
    if a.out.exists() && !a.out.is_dir() {
        return Err(CliError::usage(format!(
            "--out {}: is a file, not a dataset directory",
            a.out.display()
        )));
    }
    // A missing parent is created with the dataset directory: said, in case of a typo.
    if !a.out.exists() {
        let mut missing = None;
        let mut p = a.out.parent();
        while let Some(d) = p.filter(|d| !d.as_os_str().is_empty() && !d.exists()) {
            missing = Some(d);
            p = d.parent();
        }
        if let Some(d) = missing {
            eprintln!(
                "gearsweep: creating {} (missing parent of --out {})",
                d.display(),
                a.out.display()
            );
        }
    }
    // SIGINT/SIGTERM: finish what runs, commit it, say how to resume (exit 130).
    sweep::interrupt::install()
        .map_err(|e| CliError::failure(format!("cannot install the signal handlers: {e}")))?;
    let opts = RunOptions {
        threads: a.threads,
        mode: if a.resume {
            OpenMode::Resume
        } else if a.overwrite {
            OpenMode::Overwrite
        } else {
            OpenMode::Fresh
        },
        shard: a.shard.unwrap_or_default(),
        progress: if a.quiet {
            ProgressMode::Quiet
        } else {
            ProgressMode::Auto
        },
    };
    let summary = sweep::run(&spec, &a.out, &opts).map_err(|e| match e {
        RunError::Dataset(DatasetError::Refused(r)) => CliError::usage(refusal_with_hint(&r)),
        RunError::Dataset(DatasetError::Locked {
            dir,
            lock,
            overwriting: true,
            ..
        }) => CliError::failure(format!(
            "{dir}: another gearsweep process is running there (lock {lock} held); --overwrite would remove its results"
        )),
        RunError::Store(e) => CliError::failure(format!(
            "{e} (committed parts are intact: fix the cause and run again with --resume)"
        )),
        e => CliError::failure(e.to_string()),
    })?;
    let w = summary.written;
    let [ok, failed, infeasible] = w.statuses;
    if summary.interrupted {
        return Err(CliError::interrupted(
            sweep::interrupt::EXIT,
            format!(
                "interrupted: {} of {} jobs kept; resume with {}",
                summary.already_done + w.jobs,
                summary.shard_jobs,
                resume_command(
                    &a.spec.display().to_string(),
                    &a.out.display().to_string(),
                    a.shard
                )
            ),
        ));
    }
    if !a.quiet {
        let done = summary.already_done + w.jobs;
        eprintln!(
            "gearsweep: {} jobs this run ({ok} ok, {failed} failed, {infeasible} infeasible), {} rows in {} part(s), {:.2} s ({:.0} jobs/s, {:.0} rows/s){}; shard {} has {done}/{} jobs",
            w.jobs,
            w.rows,
            w.parts,
            summary.elapsed.as_secs_f64(),
            w.jobs as f64 / summary.elapsed.as_secs_f64().max(1e-9),
            w.rows as f64 / summary.elapsed.as_secs_f64().max(1e-9),
            summary
                .peak_rss_bytes
                .map(|b| format!(", peak RSS {:.1} MiB", mib(b)))
                .unwrap_or_default(),
            opts.shard,
            summary.shard_jobs
        );
    }
    if summary.aliased > 0 {
        if let Some(g) = &spec.output.signals {
            eprintln!(
                "gearsweep: warning: the signals of {} of {} jobs alias lines above the Nyquist frequency {} Hz (signals.rate {} Hz); see the warnings column of {}/jobs",
                summary.aliased,
                w.jobs,
                g.rate_hz / 2.0,
                g.rate_hz,
                a.out.display()
            );
        }
    }
    // The three most frequent kinds of reason, even with --quiet when no job is ok.
    let none_ok = w.jobs > 0 && ok == 0;
    if !a.quiet || none_ok {
        for r in summary.reasons.iter().take(3) {
            eprintln!(
                "gearsweep: {} {}: {}",
                r.count,
                r.status.as_str(),
                r.summary
            );
        }
        if summary.reasons.len() > 3 {
            let rest: u64 = summary.reasons[3..].iter().map(|r| r.count).sum();
            eprintln!(
                "gearsweep: {rest} more job(s) with {} other reason(s): see the error column of {}/jobs",
                summary.reasons.len() - 3,
                a.out.display()
            );
        }
    }
    if none_ok {
        return Err(CliError::failure(format!(
            "no job is ok ({failed} failed, {infeasible} infeasible); see the error column of {}/jobs",
            a.out.display()
        )));
    }
    Ok(())
}
