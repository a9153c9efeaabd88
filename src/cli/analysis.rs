//! `gearsweep sensitivity` and `gearsweep summary`: statistics of one line over a dataset.

use super::args::parse_line;
use super::args::{
    LineArgs, MetricArg, PlotDistArgs, PlotSensitivityArgs, SensitivityArgs, SummaryArgs,
};
use super::error::plot_error;
use super::{emit, CliError};
use crate::analysis::{self, LineQuery, Metric};
use crate::models::ModelKind;
use crate::plot::stats::{DistBox, DistFigure, IndexBars, SensitivityFigure};
use crate::plot::Format;
use crate::store::columns;
use crate::store::columns::sidebands::AMPLITUDE;

fn query(a: &LineArgs) -> Result<LineQuery, CliError> {
    Ok(LineQuery {
        model: a.model.map(|m| ModelKind::from(m).as_str().to_string()),
        stage: a.stage,
        line: parse_line(&a.line)?,
        sensor: a.value.sensor,
        value: a.value.value.into(),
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

/// An index or half-width as the table prints it: 4 decimals, `undefined` for NaN.
fn index(v: f64) -> String {
    if v.is_nan() {
        "undefined".into()
    } else {
        format!("{v:.4}")
    }
}

/// The amplitude with the model's unit ([`columns::amplitude_label`]).
fn amplitude_label(model: &str) -> String {
    match ModelKind::from_name(model) {
        Some(m) => columns::amplitude_label(m),
        None => AMPLITUDE.name.into(),
    }
}

fn metric(m: MetricArg) -> Metric {
    match m {
        MetricArg::Amplitude => Metric::Amplitude,
        MetricArg::Db => Metric::Db,
    }
}

fn metric_name(m: Metric) -> &'static str {
    match m {
        Metric::Amplitude => AMPLITUDE.name,
        Metric::Db => "level in dB",
    }
}

pub(super) fn plot_sensitivity(a: &PlotSensitivityArgs) -> Result<(), CliError> {
    Format::of(&a.out).map_err(plot_error)?;
    let q = query(&a.line)?;
    let m = metric(a.metric);
    let s = analysis::sensitivity(&a.dataset, &q, m).map_err(|e| CliError::usage(e.0))?;
    if let Some(why) = &s.undefined {
        return Err(CliError::usage(format!(
            "no figure: the Sobol' indices of the {} are undefined: {why}",
            label(&s.line)
        )));
    }
    let fig = SensitivityFigure {
        title: format!("Sobol' indices: {}", label(&s.line)),
        subtitle: format!(
            "{} of {} base rows, {}; {}",
            s.base_rows,
            s.design_base_rows,
            metric_name(m),
            a.dataset.display()
        ),
        bars: s
            .parameters
            .iter()
            .map(|p| IndexBars {
                param: p.param.clone(),
                s1: (p.s1, p.s1_conf),
                st: (p.st, p.st_conf),
            })
            .collect(),
        size: (a.size.0, a.size.1),
    };
    fig.render(&a.out).map_err(plot_error)?;
    eprintln!("gearsweep: wrote {}", a.out.display());
    Ok(())
}

pub(super) fn plot_dist(a: &PlotDistArgs) -> Result<(), CliError> {
    Format::of(&a.out).map_err(plot_error)?;
    let q = query(&a.line)?;
    let s =
        analysis::summary(&a.dataset, &q, &a.by, &a.filters).map_err(|e| CliError::usage(e.0))?;
    let fig = DistFigure {
        title: format!("Distribution: {}", label(&s.line)),
        subtitle: format!(
            "{} ok jobs; boxes p25-p75 with the median, whiskers p5-p95, dots the mean; {}",
            s.ok_jobs,
            a.dataset.display()
        ),
        value_label: if a.db {
            "level, dB re the job's strongest line".into()
        } else {
            amplitude_label(&s.line.model)
        },
        boxes: s
            .rows
            .iter()
            .map(|r| {
                let st = if a.db { &r.level_db } else { &r.amplitude };
                DistBox {
                    label: format!("{} = {}", r.by, r.value),
                    count: r.count,
                    percentiles: [st.p5, st.p25, st.p50, st.p75, st.p95],
                    mean: st.mean,
                }
            })
            .collect(),
        size: (a.size.0, a.size.1),
    };
    fig.render(&a.out).map_err(plot_error)?;
    eprintln!("gearsweep: wrote {}", a.out.display());
    Ok(())
}

pub(super) fn sensitivity(a: &SensitivityArgs) -> Result<(), CliError> {
    let q = query(&a.line)?;
    let metric = metric(a.metric);
    let s = analysis::sensitivity(&a.dir, &q, metric).map_err(|e| CliError::usage(e.0))?;
    if a.json {
        if let Some(why) = &s.undefined {
            eprintln!("gearsweep: undefined indices: {why}");
        }
        return emit_json(&s);
    }
    let mut t = format!(
        "Sobol' indices of the {} ({}), {} of {} base rows{}{}\n",
        label(&s.line),
        metric_name(metric),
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
        "{:<w$}  {:>9} {:>9}  {:>9} {:>9}\n",
        "parameter", "S1", "+-95%", "ST", "+-95%"
    ));
    for p in &s.parameters {
        t.push_str(&format!(
            "{:<w$}  {:>9} {:>9}  {:>9} {:>9}\n",
            p.param,
            index(p.s1),
            index(p.s1_conf),
            index(p.st),
            index(p.st_conf)
        ));
    }
    emit(&t)?;
    if s.parameters.iter().any(|p| p.s1.is_nan() || p.st.is_nan()) {
        eprintln!(
            "gearsweep: undefined indices: {}",
            s.undefined.as_deref().unwrap_or(
                "the outputs of the A and B samples are constant for that parameter (variance 0)"
            )
        );
    }
    Ok(())
}

pub(super) fn summary(a: &SummaryArgs) -> Result<(), CliError> {
    let q = query(&a.line)?;
    let s = analysis::summary(&a.dir, &q, &a.by, &a.filters).map_err(|e| CliError::usage(e.0))?;
    if let Some(why) = &s.note {
        eprintln!("gearsweep: note: {why} (amplitudes 0, levels at the -300 dB floor)");
    }
    if a.json {
        return emit_json(&s);
    }
    let mut t = format!(
        "{}: {} ok jobs ({} others left out); {}{}\n",
        label(&s.line),
        s.ok_jobs,
        s.other_jobs,
        amplitude_label(&s.line.model),
        if a.filters.is_empty() {
            String::new()
        } else {
            format!("; where {}", a.filters.join(", "))
        }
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
