//! Running one job: its design built, each model run, its signals made, its row filled; a
//! failure or a panic becomes the row's status and error, with no lines left behind.

use super::context::JobContext;
use super::design::{record_draws, stage_rows, Built};
use super::error::{JobError, JobErrorKind};
use super::signals;
use super::workspace::Workspace;
use crate::group::Group;
use crate::spectrum::Line;
use crate::store::schema::{JobRow, Status};
use crate::store::sidebands::SidebandColumns;
use crate::sweep::plan::Job;
use crate::sweep::spec::ModelKind;
use std::time::Instant;

/// Runs job `id`, appending its lines to `out`; returns its `jobs` row.
pub fn run(ctx: &JobContext<'_>, id: u64, ws: &mut Workspace, out: &mut SidebandColumns) -> JobRow {
    let start = Instant::now();
    let job = ctx.plan.job(id);
    let mut row = empty_row(ctx, &job);
    let rows_before = out.len();
    let signals_before = ws.signals.len();
    ws.last_block = None;
    let result = crate::panics::catch_in_job(|| run_models(ctx, &job, ws, out, &mut row))
        .unwrap_or_else(|msg| Err(JobError::new(JobErrorKind::Panic, msg)));
    match result {
        Ok(block) => ws.last_block = block,
        Err(e) => {
            out.truncate(rows_before);
            ws.signals.truncate(signals_before);
            row.status = e.status();
            row.error = Some(e.to_string());
            if let Ok(mut r) = ctx.reasons.lock() {
                r.add(&e);
            }
        }
    }
    row.elapsed_s = start.elapsed().as_secs_f64();
    row
}

/// Job `job`'s row before it runs: its parameters, no stage figures yet, status ok.
fn empty_row(ctx: &JobContext<'_>, job: &Job) -> JobRow {
    JobRow {
        job_id: job.id,
        status: Status::Ok,
        error: None,
        warnings: None,
        elapsed_s: 0.0,
        params: job.values.clone(),
        drawn: vec![None; ctx.tolerance_axes.iter().filter(|a| a.is_none()).count()],
        design_point: job.replicate.map(|_| job.point),
        replicate: job.replicate,
        nominal_groups: if job.replicate.is_some() {
            vec![None; ctx.stages]
        } else {
            Vec::new()
        },
        stages: vec![None; ctx.stages],
        lumped: None,
    }
}

/// Builds `job`'s design and runs every model on it, filling `row` as it goes; returns the
/// phenomenological block the job wrote if its sideband rows are that block alone.
fn run_models(
    ctx: &JobContext<'_>,
    job: &Job,
    ws: &mut Workspace,
    out: &mut SidebandColumns,
    row: &mut JobRow,
) -> Result<Option<u64>, JobError> {
    let id = job.id;
    let rows_before = out.len();
    let Built {
        design: d,
        drawn,
        nominal_groups,
        feasibility,
    } = ws.designs.build(ctx, job)?;
    record_draws(ctx, drawn, nominal_groups, row);
    if ctx.inject_panic == Some(id) {
        injected_panic(id, out);
    }
    row.stages = stage_rows(&d, ctx.stages);
    let warnings = feasibility?;
    if !warnings.is_empty() {
        row.warnings = Some(warnings.join("; "));
    }
    let mut block = None;
    let mut lumped = None;
    for &m in ctx.models {
        match m {
            ModelKind::Phenomenological => {
                if let Some(why) = crate::sensor::route::phenomenological_refusal(&d) {
                    return Err(JobError::new(JobErrorKind::Model(m), why));
                }
                let (lines, generation) =
                    ws.phenomenological
                        .lines(&d, &ctx.range, ctx.keep_cancelled);
                out.extend_numbered(id, m, lines, generation);
                block = Some(generation);
            }
            ModelKind::Lumped => {
                let (figures, outcome) = ws.lumped.run(id, &d, &ctx.range, out)?;
                row.lumped = Some(figures);
                lumped = Some(outcome);
            }
        }
    }
    if ctx.signals.is_some() {
        let top_hz = out.max_freq_hz(rows_before);
        signals::push(ctx, id, &d, lumped.as_ref(), top_hz, row, &mut ws.signals);
    }
    Ok(block.filter(|_| ctx.models == [ModelKind::Phenomenological]))
}

/// The injected failure: a line written, then a panic (the line must not reach the table).
fn injected_panic(id: u64, out: &mut SidebandColumns) {
    let l = Line {
        stage: 1,
        k: 1,
        q: 0,
        l: 0,
        r: 0,
        freq_hz: 1.0,
        amplitude: 1.0,
        phase_rad: 0.0,
        phasing: 1.0,
        ..Default::default()
    }
    .alone();
    out.push(id, ModelKind::Phenomenological, Group::A, &l);
    panic!("injected failure in job {id}");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::plan::Plan;
    use crate::sweep::Spec;

    #[test]
    fn a_panicking_job_is_a_failed_row_and_leaves_no_lines() {
        let spec = Spec::parse(
            std::path::Path::new("t.toml"),
            "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\nvalues = [6.0, 7.0, 8.0]\n",
        )
        .unwrap();
        let plan = Plan::new(&spec);
        let ctx = JobContext::new(&spec, &plan);
        let mut ws = Workspace::default();
        let mut out = SidebandColumns::default();
        let ctx = JobContext {
            inject_panic: Some(1),
            ..ctx
        };
        let rows: Vec<JobRow> = (0..3).map(|id| run(&ctx, id, &mut ws, &mut out)).collect();
        assert_eq!(rows[0].status, Status::Ok);
        assert_eq!(rows[1].status, Status::Failed);
        assert!(rows[1]
            .error
            .as_deref()
            .unwrap()
            .contains("injected failure in job 1"));
        assert_eq!(rows[2].status, Status::Ok);
        // Jobs 0 and 2 wrote their lines; job 1's half-written line was dropped.
        let per_job = out.len() / 2;
        assert!(per_job > 0 && out.len() == 2 * per_job);
    }
}
