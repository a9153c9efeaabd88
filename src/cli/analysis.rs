//! `gearsweep sensitivity` and `gearsweep summary`: statistics of one line over a dataset.

use super::args::{LineArgs, MetricArg, SensitivityArgs, SummaryArgs};
use super::plot::parse_line;
use super::{emit, CliError};
use crate::analysis::{self, LineQuery, Metric};
use crate::models::ModelKind;

fn query(a: &LineArgs) -> Result<LineQuery, CliError> {
    Ok(LineQuery {
        model: a.model.map(|m| ModelKind::from(m).as_str().to_string()),
        stage: a.stage,
        line: parse_line(&a.line)?,
    })
}

fn emit_json(v: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(v)
        .map_err(|e| CliError::failure(format!("cannot write JSON: {e}")))?;
    emit(&format!("{text}\n"))
}

fn label(l: &analysis::LineLabel) -> String {
    format!(
        "{} line (k, q, l) = ({}, {}, {}) of stage {}",
        l.model, l.k, l.q, l.l, l.stage
    )
}

pub(super) fn sensitivity(a: &SensitivityArgs) -> Result<(), CliError> {
    let q = query(&a.line)?;
    let metric = match a.metric {
        MetricArg::Amplitude => Metric::Amplitude,
        MetricArg::Db => Metric::Db,
    };
    let s = analysis::sensitivity(&a.dir, &q, metric).map_err(|e| CliError::usage(e.0))?;
    if a.json {
        return emit_json(&s);
    }
    let mut t = format!(
        "Sobol' indices of the {} ({}), {} of {} base rows{}{}\n",
        label(&s.line),
        match metric {
            Metric::Amplitude => "amplitude",
            Metric::Db => "level in dB",
        },
        s.base_rows,
        s.design_base_rows,
        if s.left_out.is_empty() {
            String::new()
        } else {
            format!(
                " (left out: {})",
                s.left_out
                    .iter()
                    .map(|(k, v)| format!("{v} {k}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
        if s.replicates > 1 {
            format!(
                ", each design point the mean of {} replicates",
                s.replicates
            )
        } else {
            String::new()
        }
    );
    let w = s
        .parameters
        .iter()
        .map(|p| p.param.len())
        .max()
        .unwrap_or(5)
        .max(9);
    t.push_str(&format!(
        "{:<w$}  {:>8} {:>8}  {:>8} {:>8}\n",
        "parameter", "S1", "+-95%", "ST", "+-95%"
    ));
    for p in &s.parameters {
        t.push_str(&format!(
            "{:<w$}  {:>8.4} {:>8.4}  {:>8.4} {:>8.4}\n",
            p.param, p.s1, p.s1_conf, p.st, p.st_conf
        ));
    }
    emit(&t)
}

pub(super) fn summary(a: &SummaryArgs) -> Result<(), CliError> {
    let q = query(&a.line)?;
    let s = analysis::summary(&a.dir, &q, &a.by).map_err(|e| CliError::usage(e.0))?;
    if a.json {
        return emit_json(&s);
    }
    let mut t = format!(
        "{}: {} ok jobs ({} others left out)\n",
        label(&s.line),
        s.ok_jobs,
        s.other_jobs
    );
    let w = s
        .rows
        .iter()
        .map(|r| r.by.len() + r.value.len() + 3)
        .max()
        .unwrap_or(10)
        .max(10);
    t.push_str(&format!(
        "{:<w$} {:>6}  {:>11} {:>11} {:>11} {:>11}  {:>8} {:>8} {:>8}\n",
        "jobs", "count", "mean", "p5", "p50", "p95", "p5 dB", "p50 dB", "p95 dB"
    ));
    for r in &s.rows {
        t.push_str(&format!(
            "{:<w$} {:>6}  {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e}  {:>8.1} {:>8.1} {:>8.1}\n",
            format!("{} = {}", r.by, r.value),
            r.count,
            r.amplitude.mean,
            r.amplitude.p5,
            r.amplitude.p50,
            r.amplitude.p95,
            r.level_db.p5,
            r.level_db.p50,
            r.level_db.p95
        ));
    }
    emit(&t)
}
