//! `gearsweep plan`: what a spec would run, without running it.

use super::args::PlanArgs;
use super::{emit, CliError};
use crate::sweep::estimate::estimate;
use crate::sweep::spec::Levels;
use crate::sweep::{Plan, Spec};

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
    text.push_str(&format!(
        "sidebands rows: {:.0}{sampled}, about {:.1} MiB on disk\n",
        e.rows_estimate(),
        e.mib_estimate()
    ));
    if let Some(g) = &spec.output.signals {
        // One row per feasible job and model (faulty designs too: their lumped signal is
        // the Newmark record's), two float64 channels of `samples` values before
        // compression.
        let feasible = e.scaled(e.examined.saturating_sub(e.infeasible));
        let rows = feasible * spec.models.len() as f64;
        text.push_str(&format!(
            "signals rows: about {rows:.0} of {} samples ({} Hz x {} s{}), at most {:.1} MiB \
             before compression\n",
            g.samples,
            g.rate_hz,
            g.seconds,
            g.noise_snr_db
                .map(|x| format!(", noise at {x} dB SNR"))
                .unwrap_or_default(),
            rows * (2 * g.samples * 8) as f64 / (1024.0 * 1024.0)
        ));
    }
    emit(&text)
}
