//! `gearsweep plan`: what a spec would run, without running it.

use super::args::PlanArgs;
use super::{emit, CliError};
use crate::sweep::estimate::{estimate, ignored_axes, parts_estimate, seconds_estimate, time_jobs};
use crate::sweep::job::JobErrorKind;
use crate::sweep::spec::Levels;
use crate::sweep::spec::ModelKind;
use crate::sweep::{Plan, Spec};
use std::path::Path;
use std::time::Duration;

pub(super) fn run(a: &PlanArgs) -> Result<(), CliError> {
    let spec = Spec::load(&a.spec).map_err(|e| CliError::usage(e.to_string()))?;
    let plan = Plan::new(&spec);
    for w in spec.warnings() {
        eprintln!("gearsweep: warning: {w}");
    }
    let shard = a.shard.unwrap_or_default();
    let total = shard.len(plan.len());
    let mut text = format!(
        "sweep '{}' ({}), spec hash {}\nbase {}, design {}, models {}\n",
        spec.name,
        a.spec.display(),
        spec.hash(),
        spec.base,
        spec.design.as_str(),
        spec.models
            .iter()
            .map(|m| m.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    for ax in plan.axes() {
        let desc = match &ax.levels {
            Levels::Values(v) => format!(
                "{} value(s): {}",
                v.len(),
                v.iter()
                    .take(8)
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
                    + if v.len() > 8 { ", ..." } else { "" }
            ),
            Levels::Range {
                from,
                to,
                steps,
                log,
            } => format!(
                "range {from} to {to}{}{}",
                steps
                    .map(|s| format!(", {s} steps"))
                    .unwrap_or_else(|| ", continuous".into()),
                if *log { ", log" } else { "" }
            ),
        };
        text.push_str(&format!("  axis {}: {desc}\n", ax.param));
    }
    if let Some(t) = &spec.tolerances {
        let each = t
            .entries
            .iter()
            .map(|e| match e.spread {
                crate::sweep::Spread::Sd(x) => format!("{} sd {x}", e.param),
                crate::sweep::Spread::RelSd(x) => format!("{} rel_sd {x}", e.param),
            })
            .collect::<Vec<_>>()
            .join(", ");
        text.push_str(&format!(
            "tolerances: {} replicates of each of {} design points (seed {}): {each}\n",
            t.replicates,
            plan.points(),
            t.seed
        ));
    }
    if spec.design == crate::sweep::spec::DesignKind::Saltelli {
        text.push_str(&format!(
            "saltelli: {} base rows of {} jobs (A, AB_1..AB_{}, B)\n",
            spec.samples.unwrap_or(0),
            spec.axes.len() + 2,
            spec.axes.len()
        ));
    }
    text.push_str(&format!(
        "jobs: {} in the plan, {total} in shard {shard}\n",
        plan.len()
    ));

    let e = estimate(&spec, &plan, shard);
    let sampled = if e.sampled() {
        format!(" (estimated from {} sampled jobs)", e.examined)
    } else {
        String::new()
    };
    let stages = if spec.base_gearbox.stage2.is_some() {
        "stage 1/stage 2"
    } else {
        "stage 1"
    };
    text.push_str(&format!("groups ({stages}){sampled}:\n"));
    for (g, n) in &e.groups {
        text.push_str(&format!("  {g}: {:.0}\n", e.scaled(*n)));
    }
    text.push_str(&format!("  infeasible: {:.0}\n", e.scaled(e.infeasible)));
    // The most frequent reasons, with the policy that would run such designs anyway.
    for r in e.reasons.iter().take(3) {
        let hint = if r.kind == JobErrorKind::Unassemblable {
            " (the spec's [gearbox] assembly = \"warn\" runs them anyway)"
        } else {
            ""
        };
        text.push_str(&format!(
            "    {:.0} {}: {}{hint}\n",
            e.scaled(r.count),
            r.status.as_str(),
            r.summary
        ));
    }
    let per_model = e
        .rows_by_model
        .iter()
        .map(|(m, n)| {
            let exact = *m == ModelKind::Lumped && !e.sampled();
            format!(
                "{} {:.0}{}",
                m.as_str(),
                e.scaled(*n),
                if exact { " exact" } else { "" }
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    text.push_str(&format!(
        "sidebands rows: {:.0}{sampled} ({per_model})\n",
        e.rows_estimate(),
    ));
    if let Some(g) = &spec.output.signals {
        // One row per feasible job and model (faulty designs too: their lumped signal is
        // the Newmark record's), two channels of `samples` values.
        let feasible = e.scaled(e.examined.saturating_sub(e.infeasible));
        let rows = feasible * spec.models.len() as f64;
        text.push_str(&format!(
            "signals rows: about {rows:.0} of {} samples ({} Hz x {} s{})\n",
            g.samples,
            g.rate_hz,
            g.seconds,
            g.noise_snr_db
                .map(|x| format!(", noise at {x} dB SNR"))
                .unwrap_or_default(),
        ));
        if e.aliased > 0 {
            text.push_str(&format!(
                "warning: about {:.0} of {} jobs have lines above the Nyquist frequency {} Hz (up to {:.1} Hz): their signals alias them; raise signals.rate above {:.0} Hz\n",
                e.scaled(e.aliased),
                e.jobs,
                g.rate_hz / 2.0,
                e.top_hz,
                2.0 * e.top_hz
            ));
        }
    }
    // Time: a few jobs per model run for real here (a fraction of a second in all).
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let timings = time_jobs(&spec, &plan, shard, Duration::from_millis(300));
    let seconds = seconds_estimate(&spec, &e, &timings, threads);
    let parts = parts_estimate(&spec, &e, seconds);
    let bytes = e.dataset_bytes(&spec, parts, &timings);
    text.push_str(&format!(
        "on disk: about {} in about {parts} part pair(s) (sidebands {}{})\n",
        size(bytes),
        size(e.sideband_bytes(&timings)),
        match &spec.output.signals {
            Some(_) => format!(", signals {}", size(e.signal_bytes(&spec, &timings))),
            None => String::new(),
        }
    ));
    text.push_str(&format!(
        "time: about {} on {threads} thread(s) ({})\n",
        duration(seconds),
        timings
            .iter()
            .map(|t| format!(
                "{} {} a job, timed on {} job(s)",
                t.model.as_str(),
                duration(t.seconds_per_job),
                t.jobs
            ))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    text.push_str(&free_space_line(a.out.as_deref(), bytes));
    for ax in ignored_axes(&spec, &plan, shard) {
        text.push_str(&format!(
            "note: axis {ax} changes no phenomenological line (up to three other values tried on a sampled job; only the lumped model responds to it)\n"
        ));
    }
    emit(&text)
}

/// Bytes with a unit a reader takes in at once: B, KiB, MiB or GiB.
pub(super) fn size(bytes: f64) -> String {
    const K: f64 = 1024.0;
    if bytes < K {
        format!("{bytes:.0} B")
    } else if bytes < K * K {
        format!("{:.1} KiB", bytes / K)
    } else if bytes < K * K * K {
        format!("{:.1} MiB", bytes / (K * K))
    } else {
        format!("{:.2} GiB", bytes / (K * K * K))
    }
}

/// Seconds as `0.25 s`, `12 s`, `3.5 min` or `2.1 h`; a job's time in ms or us.
pub(super) fn duration(s: f64) -> String {
    if s < 1e-3 {
        format!("{:.0} us", s * 1e6)
    } else if s < 1.0 {
        format!("{:.0} ms", s * 1e3)
    } else if s < 10.0 {
        format!("{s:.1} s")
    } else if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// The nearest existing directory of `out` (the current directory without one).
fn existing_dir(out: Option<&Path>) -> std::path::PathBuf {
    let mut p = out.unwrap_or(Path::new(".")).to_path_buf();
    loop {
        if p.is_dir() {
            return p;
        }
        match p.parent() {
            Some(q) if !q.as_os_str().is_empty() => p = q.to_path_buf(),
            _ => return std::path::PathBuf::from("."),
        }
    }
}

/// Free bytes for an unprivileged user on the file system holding `dir` (statvfs), if known.
fn free_bytes(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
    // SAFETY: `c` is a NUL-terminated path and `st` a buffer of the struct statvfs fills.
    let rc = unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) };
    if rc != 0 {
        return None;
    }
    // SAFETY: statvfs returned 0, so it filled `st`.
    let st = unsafe { st.assume_init() };
    // The field types differ between targets (u32 on some 32-bit ones).
    #[allow(clippy::unnecessary_cast)]
    Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
}

/// `free space: ...` for the directory the run writes into, with a warning when the estimate
/// does not fit.
fn free_space_line(out: Option<&Path>, bytes: f64) -> String {
    let dir = existing_dir(out);
    match free_bytes(&dir) {
        Some(free) if bytes > free as f64 => format!(
            "warning: the dataset (about {}) exceeds the free space on {} ({})\n",
            size(bytes),
            dir.display(),
            size(free as f64)
        ),
        Some(free) => format!("free space: {} on {}\n", size(free as f64), dir.display()),
        None => format!("free space: unknown on {}\n", dir.display()),
    }
}
