//! `gearsweep plan`: what a spec would run, without running it.

use super::args::PlanArgs;
use super::{emit, CliError};
use crate::phenomenological::Model;
use crate::sweep::job::{design, JobContext};
use crate::sweep::spec::Levels;
use crate::sweep::{Plan, Spec};
use std::collections::BTreeMap;

/// Jobs examined for the group counts and the row estimate; larger plans are sampled.
pub const PLAN_SAMPLE: u64 = 2000;

/// Compressed bytes per sideband row, measured on the paper's cases (ZSTD, 1M-row groups).
pub const BYTES_PER_ROW: f64 = 7.5;

pub(super) fn run(a: &PlanArgs) -> Result<(), CliError> {
    let spec = Spec::load(&a.spec).map_err(|e| CliError::usage(e.to_string()))?;
    let plan = Plan::new(&spec);
    let shard = a.shard.unwrap_or_default();
    let total = shard.len(plan.len());
    let mut text = format!(
        "sweep '{}' ({}), spec hash {}\nbase {}, design {}, models {}\n",
        spec.name,
        a.spec.display(),
        spec.hash(),
        spec.base,
        crate::sweep::spec::design_name(spec.design),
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
    text.push_str(&format!(
        "jobs: {} in the plan, {total} in shard {shard}\n",
        plan.len()
    ));

    let ctx = JobContext::new(&spec, &plan);
    let ids: Vec<u64> = shard.indices(plan.len()).collect::<Vec<_>>();
    let sample: Vec<u64> = if total <= PLAN_SAMPLE {
        ids
    } else {
        (0..PLAN_SAMPLE)
            .map(|i| ids[(i * total / PLAN_SAMPLE) as usize])
            .collect()
    };
    let mut groups: BTreeMap<String, u64> = BTreeMap::new();
    let mut infeasible = 0u64;
    let mut rows = 0u64;
    let mut lines = Vec::new();
    for &id in &sample {
        match design(&ctx, id).and_then(|d| d.feasibility().map(|_| d).map_err(|e| e.to_string())) {
            Ok(d) => {
                let key = d
                    .stages
                    .iter()
                    .map(|s| s.classification.group.as_str())
                    .collect::<Vec<_>>()
                    .join("/");
                *groups.entry(key).or_default() += 1;
                lines.clear();
                Model::new(&d, &spec.output.range)
                    .spectrum_into(spec.output.keep_cancelled, &mut lines);
                rows += lines.len() as u64 * spec.models.len() as u64;
            }
            Err(_) => infeasible += 1,
        }
    }
    let scale = total as f64 / sample.len().max(1) as f64;
    let sampled = if total > PLAN_SAMPLE {
        format!(" (estimated from {} sampled jobs)", sample.len())
    } else {
        String::new()
    };
    text.push_str(&format!("groups (stage 1/stage 2){sampled}:\n"));
    for (g, n) in &groups {
        text.push_str(&format!("  {g}: {:.0}\n", *n as f64 * scale));
    }
    text.push_str(&format!("  infeasible: {:.0}\n", infeasible as f64 * scale));
    let est_rows = rows as f64 * scale;
    text.push_str(&format!(
        "sidebands rows: {:.0}{sampled}, about {:.1} MiB on disk\n",
        est_rows,
        est_rows * BYTES_PER_ROW / (1024.0 * 1024.0)
    ));
    emit(&text)
}
