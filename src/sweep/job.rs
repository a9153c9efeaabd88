//! One job: parameters -> gearbox -> design -> every model's lines.
//!
//! A job never fails the sweep: a design that cannot be built (invalid combination of
//! parameters, assembly under `require`) is `infeasible` with the reason; a model error or a
//! panic is `failed` with the message; either way the job is a row.

use super::plan::Plan;
use super::spec::{ModelKind, Spec};
use crate::gearbox::{self, Design, Gearbox};
use crate::phenomenological::{Model, ModelInputs};
use crate::spectrum::{Line, OutputRange};
use crate::store::schema::{JobRow, LineBlock, LumpedRow, SidebandColumns, StageRow, Status};
use std::time::Instant;

/// What every job of a sweep shares.
#[derive(Debug)]
pub struct JobContext<'a> {
    /// The base gearbox, typed (jobs clone it and set their parameters).
    pub base_gearbox: &'a Gearbox,
    /// The plan: job id -> parameter values.
    pub plan: &'a Plan,
    /// Models to run.
    pub models: &'a [ModelKind],
    /// Which lines every job computes.
    pub range: OutputRange,
    /// Write cancelled lines too.
    pub keep_cancelled: bool,
    /// Stages of the base gearbox.
    pub stages: usize,
    /// Fault injection for tests of the failure path: the job with this id writes a line
    /// and then panics half-way. Read once per sweep from the environment variable
    /// [`INJECT_PANIC_ENV`]; `None` in normal use.
    pub inject_panic: Option<u64>,
}

/// Environment variable naming a job id that panics on purpose (tests of the failure path,
/// through the real binary).
pub const INJECT_PANIC_ENV: &str = "GEARSWEEP_INJECT_PANIC_JOB";

impl<'a> JobContext<'a> {
    /// The context of a spec's jobs.
    pub fn new(spec: &'a Spec, plan: &'a Plan) -> Self {
        JobContext {
            base_gearbox: &spec.base_gearbox,
            plan,
            models: &spec.models,
            range: spec.output.range,
            keep_cancelled: spec.output.keep_cancelled,
            stages: spec.base_gearbox.stages().count(),
            inject_panic: std::env::var(INJECT_PANIC_ENV)
                .ok()
                .and_then(|v| v.parse().ok()),
        }
    }
}

/// A worker's reusable buffers.
#[derive(Debug, Default)]
pub struct Workspace {
    /// Scratch lines of the phenomenological model.
    lines: Vec<Line>,
    /// The phenomenological lines of the last job that computed them, as columns...
    block: LineBlock,
    /// ... and that job's model inputs: a job with the same inputs (a sweep over what the
    /// model does not read, such as mesh stiffness) has the same lines and reuses them.
    lines_of: Option<ModelInputs>,
    /// Sideband rows of the worker's previous chunk (a capacity hint).
    pub rows_hint: usize,
}

/// Builds job `id`'s design: its parameters set on the base gearbox through the registry
/// (the same setters and planet-count rule as `--set`), then validated.
pub fn design(ctx: &JobContext<'_>, id: u64) -> Result<Design, String> {
    let job = ctx.plan.job(id);
    let mut gb = ctx.base_gearbox.clone();
    gearbox::registry::apply(&mut gb, ctx.plan.assignments(&job)).map_err(|e| e.to_string())?;
    gb.validate().map_err(|e| e.to_string())
}

fn stage_rows(d: &Design, stages: usize) -> Vec<Option<StageRow>> {
    (0..stages)
        .map(|s| {
            d.stages.get(s).map(|st| StageRow {
                group: st.classification.group,
                planets: st.planets() as i64,
                ring_teeth: i64::from(st.ring_teeth),
                carrier_hz: st.carrier_hz,
                mesh_hz: st.mesh_hz,
            })
        })
        .collect()
}

/// Runs job `id`, appending its lines to `out`; returns its `jobs` row.
pub fn run(ctx: &JobContext<'_>, id: u64, ws: &mut Workspace, out: &mut SidebandColumns) -> JobRow {
    let start = Instant::now();
    let job = ctx.plan.job(id);
    let mut row = JobRow {
        job_id: id,
        status: Status::Ok,
        error: None,
        warnings: None,
        elapsed_s: 0.0,
        params: job.values.clone(),
        stages: vec![None; ctx.stages],
        lumped: None,
    };
    let rows_before = out.len();
    let result = crate::panics::catch_in_job(|| -> Result<(), (Status, String)> {
        let d = design(ctx, id).map_err(|e| (Status::Infeasible, e))?;
        if ctx.inject_panic == Some(id) {
            injected_panic(id, out);
        }
        row.stages = stage_rows(&d, ctx.stages);
        match d.feasibility() {
            Ok(w) if !w.is_empty() => row.warnings = Some(w.join("; ")),
            Ok(_) => {}
            Err(e) => return Err((Status::Infeasible, e.reasons.join("; "))),
        }
        for &m in ctx.models {
            match m {
                ModelKind::Phenomenological => {
                    let inputs = ModelInputs::of(&d);
                    if ws.lines_of.as_ref() != Some(&inputs) {
                        ws.lines_of.take();
                        ws.lines.clear();
                        Model::new(&d, &ctx.range).spectrum_into(ctx.keep_cancelled, &mut ws.lines);
                        ws.block.clear();
                        for l in &ws.lines {
                            let g = d.stages[l.stage as usize - 1].classification.group;
                            ws.block.push(g, l);
                        }
                        ws.lines_of = Some(inputs);
                    }
                    out.extend_block(id, m, &ws.block);
                }
                ModelKind::Lumped => {
                    let o = crate::lumped::solve(&d, &ctx.range)
                        .map_err(|e| (Status::Failed, e.to_string()))?;
                    row.lumped = Some(LumpedRow {
                        method: o.method.as_str(),
                        steps: o.steps,
                        dof: o.dof as u64,
                        capacitance_fallbacks: o.capacitance_fallbacks,
                        harmonics_k: o.harmonics.map(|h| h.0),
                        harmonics_l: o.harmonics.map(|h| h.1),
                        iterations: o.iterations,
                        residual: o.residual,
                    });
                    for l in &o.lines {
                        let g = d.stages[l.stage as usize - 1].classification.group;
                        out.push(id, m, g, l);
                    }
                }
            }
        }
        Ok(())
    });
    match result {
        Ok(Ok(())) => {}
        Ok(Err((status, msg))) => {
            out.truncate(rows_before);
            row.status = status;
            row.error = Some(msg);
        }
        Err(msg) => {
            out.truncate(rows_before);
            row.status = Status::Failed;
            row.error = Some(format!("internal error (panic): {msg}"));
        }
    }
    row.elapsed_s = start.elapsed().as_secs_f64();
    row
}

/// The injected failure: a line written, then a panic (the line must not reach the table).
fn injected_panic(id: u64, out: &mut SidebandColumns) {
    let l = Line {
        stage: 1,
        k: 1,
        q: 0,
        l: 0,
        freq_hz: 1.0,
        amplitude: 1.0,
        phase_rad: 0.0,
        phasing: 1.0,
    };
    out.push(id, ModelKind::Phenomenological, crate::group::Group::A, &l);
    panic!("injected failure in job {id}");
}

#[cfg(test)]
mod tests {
    use super::*;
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
