//! One job: parameters -> gearbox -> design -> every model's lines.
//!
//! A job never fails the sweep: a design that cannot be built (invalid combination of
//! parameters, assembly under `require`) is `infeasible` with the reason; a model error or a
//! panic is `failed` with the message; either way the job is a row.

use super::plan::{Job, Plan};
use super::spec::{ModelKind, Spec, Tolerances};
use crate::gearbox::{self, Design, Gearbox};
use crate::group::Group;
use crate::param::ParamValue;
use crate::phenomenological::{Model, ModelInputs};
use crate::spectrum::{Line, OutputRange};
use crate::store::schema::{JobRow, LumpedRow, StageRow, Status};
use crate::store::sidebands::{DeferredBlock, LineBlock, SidebandColumns};
use crate::store::signals::{SignalColumns, StageLabel};
use std::borrow::Cow;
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
    /// Manufacturing tolerances drawn around every design point.
    pub tolerances: Option<&'a Tolerances>,
    /// Per tolerance entry: the axis of the same parameter, if one is swept (the drawn value
    /// then replaces the axis value in the row; otherwise it has a column of its own).
    pub tolerance_axes: Vec<Option<usize>>,
    /// Why jobs of this run failed or were infeasible, counted ([`Reasons`]).
    pub reasons: std::sync::Mutex<Reasons>,
    /// Each ok job's time signals (`[output] signals`), if asked for.
    pub signals: Option<super::spec::SignalSpec>,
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
            tolerances: spec.tolerances.as_ref(),
            tolerance_axes: tolerance_axes(spec),
            signals: spec.output.signals,
            reasons: Default::default(),
            inject_panic: std::env::var(INJECT_PANIC_ENV)
                .ok()
                .and_then(|v| v.parse().ok()),
        }
    }
}

/// The reasons of a run's failed and infeasible jobs, counted by kind: a reason's numbers are
/// replaced by `#` (a planet's angle, a frequency), so that jobs that fail the same way count
/// together; one full reason of each kind is kept as an example.
#[derive(Debug, Default)]
pub struct Reasons {
    counts: std::collections::HashMap<(Status, String), (u64, String)>,
}

/// One kind of reason, with its count.
#[derive(Debug, Clone, PartialEq)]
pub struct ReasonCount {
    /// `failed` or `infeasible`.
    pub status: Status,
    /// The reason with its numbers replaced by `#`.
    pub kind: String,
    /// One reason of this kind, as given.
    pub example: String,
    /// Jobs.
    pub count: u64,
}

impl Reasons {
    /// Counts one job's reason.
    pub fn add(&mut self, status: Status, reason: &str) {
        let e = self
            .counts
            .entry((status, reason_kind(reason)))
            .or_insert_with(|| (0, reason.to_string()));
        e.0 += 1;
    }

    /// Every kind, most frequent first (ties by text).
    pub fn sorted(&self) -> Vec<ReasonCount> {
        let mut v: Vec<ReasonCount> = self
            .counts
            .iter()
            .map(|((status, kind), (count, example))| ReasonCount {
                status: *status,
                kind: kind.clone(),
                example: example.clone(),
                count: *count,
            })
            .collect();
        v.sort_by(|a, b| b.count.cmp(&a.count).then_with(|| a.kind.cmp(&b.kind)));
        v
    }
}

/// A reason with its numbers (runs of digits, with their sign, point and exponent) replaced
/// by `#`, except stage numbers (`stage 1` stays `stage 1`).
pub fn reason_kind(reason: &str) -> String {
    let mut out = String::with_capacity(reason.len());
    let b = reason.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let starts = c.is_ascii_digit()
            || ((c == b'-' || c == b'.') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts && !out.ends_with("stage ") {
            let mut j = i + 1;
            while j < b.len()
                && (b[j].is_ascii_digit()
                    || b[j] == b'.'
                    || ((b[j] == b'e' || b[j] == b'E')
                        && b.get(j + 1)
                            .is_some_and(|n| n.is_ascii_digit() || *n == b'-')))
            {
                j += if b[j] == b'e' || b[j] == b'E' { 2 } else { 1 };
            }
            out.push('#');
            i = j;
        } else {
            let ch = reason[i..].chars().next().expect("in bounds");
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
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
    /// Counts the phenomenological line blocks this worker computed: the block a job wrote
    /// is known by its number.
    generation: u64,
    /// The block the last job wrote, if its sideband rows were exactly that block (status ok,
    /// the phenomenological model only): jobs with the same block write the same rows but for
    /// the job id.
    pub last_block: Option<u64>,
    /// The last uniform unit's sideband columns but the job id, spliced
    /// ([`crate::sweep::executor`]).
    pub unit_cache: Option<UnitCache>,
    /// `signals` rows of the chunk being run (sweeps with `[output] signals`).
    pub signals: SignalColumns,
    /// The last gearbox this worker validated and its design
    /// ([`Gearbox::validate_reusing`](gearbox::Gearbox::validate_reusing)).
    design_memo: Option<(gearbox::Gearbox, Design)>,
    /// The last phenomenological model this worker built: the next one takes the planet
    /// tables it can ([`Model::new_reusing`]).
    model: Option<Model>,
}

/// The encoded sideband columns (all but `job_id`) of a unit of `jobs` jobs that all wrote
/// block `block` and nothing else: another such unit has the same columns, byte for byte.
#[derive(Debug)]
pub struct UnitCache {
    /// The block number ([`Workspace::last_block`]).
    pub block: u64,
    /// Jobs in the unit.
    pub jobs: usize,
    /// Rows in the unit.
    pub rows: usize,
    /// The spliced column chunks, `job_id`'s left out.
    pub columns: Vec<crate::store::encode::EncodedColumn>,
    /// The block itself: a unit that may share the columns holds its jobs' rows as job ids
    /// ([`SidebandColumns::deferring`]).
    pub deferred: DeferredBlock,
}

impl Workspace {
    /// The phenomenological block the last job that computed one wrote, numbered
    /// ([`Workspace::last_block`]), as the block of a [`UnitCache`].
    pub fn current_block(&self) -> DeferredBlock {
        DeferredBlock {
            block: std::sync::Arc::new(self.block.clone()),
            generation: self.generation,
            model: ModelKind::Phenomenological,
        }
    }
}

/// Per tolerance entry of `spec`: the axis that sweeps the same parameter, if any.
pub fn tolerance_axes(spec: &Spec) -> Vec<Option<usize>> {
    spec.tolerances.as_ref().map_or(Vec::new(), |t| {
        t.entries
            .iter()
            .map(|e| spec.axes.iter().position(|a| a.param == e.param))
            .collect()
    })
}

/// A job's design and what its tolerances drew.
#[derive(Debug)]
pub struct Built<'m> {
    /// The design, validated (borrowed from a worker's memo, or owned).
    pub design: Cow<'m, Design>,
    /// The drawn values, in tolerance entry order (empty without tolerances).
    pub drawn: Vec<ParamValue>,
    /// Per stage: the group of the design point without its errors (tolerances only).
    pub nominal_groups: Vec<Option<Group>>,
    /// Whether the design can be assembled (the assembly policy's verdict): judged on the
    /// design point, not on its drawn errors (the carrier's pin-hole errors do not change
    /// which planets the ring and sun let in; a design point that mounts stays mountable).
    pub feasibility: Result<Vec<String>, String>,
}

/// Builds job `id`'s design: its parameters set on the base gearbox through the registry
/// (the same setters and planet-count rule as `--set`), then validated.
pub fn design(ctx: &JobContext<'_>, id: u64) -> Result<Design, String> {
    build(ctx, &ctx.plan.job(id)).map(|b| b.design.into_owned())
}

/// [`design`], with the tolerance draws: the design point's gearbox is built and validated
/// (its groups are the nominal ones), then the replicate's errors are drawn around its values
/// and the result validated again.
pub fn build(ctx: &JobContext<'_>, job: &Job) -> Result<Built<'static>, String> {
    build_with(ctx, job, None)
}

/// [`build`], validating with the worker's memo ([`Gearbox::validate_reusing`]) when it is
/// given: the design is then borrowed from it.
fn build_with<'m>(
    ctx: &JobContext<'_>,
    job: &Job,
    memo: Option<&'m mut Option<(gearbox::Gearbox, Design)>>,
) -> Result<Built<'m>, String> {
    let mut gb = ctx.base_gearbox.clone();
    gearbox::registry::apply(&mut gb, ctx.plan.assignments(job)).map_err(|e| e.to_string())?;
    let verdict = |d: &Design| d.feasibility().map_err(|e| e.reasons.join("; "));
    let (Some(tol), Some(rep)) = (ctx.tolerances, job.replicate) else {
        let design = match memo {
            Some(m) => Cow::Borrowed(gb.validate_reusing(m).map_err(|e| e.to_string())?),
            None => Cow::Owned(gb.validate().map_err(|e| e.to_string())?),
        };
        return Ok(Built {
            feasibility: verdict(&design),
            design,
            drawn: Vec::new(),
            nominal_groups: Vec::new(),
        });
    };
    let nominal = gb
        .validate()
        .map_err(|e| format!("the design point is invalid: {e}"))?;
    let nominal_groups = (0..ctx.stages)
        .map(|s| nominal.stages.get(s).map(|st| st.classification.group))
        .collect();
    let drawn = tol.apply(&mut gb, job.point, rep)?;
    let design = gb
        .validate()
        .map_err(|e| format!("with the drawn manufacturing errors: {e}"))?;
    Ok(Built {
        feasibility: verdict(&nominal),
        design: Cow::Owned(design),
        drawn,
        nominal_groups,
    })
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
                fault: st.fault.as_ref().map(|f| (f.member, f.planet)),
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
    };
    let rows_before = out.len();
    let signals_before = ws.signals.len();
    ws.last_block = None;
    let mut wrote_block = None;
    let mut lumped_steady = None;
    let mut lumped_series = None;
    let result = crate::panics::catch_in_job(|| -> Result<(), (Status, String)> {
        let built = build_with(ctx, &job, Some(&mut ws.design_memo))
            .map_err(|e| (Status::Infeasible, e))?;
        let mut own = 0;
        for (v, axis) in built.drawn.into_iter().zip(&ctx.tolerance_axes) {
            match axis {
                Some(a) => row.params[*a] = v,
                None => {
                    row.drawn[own] = Some(v);
                    own += 1;
                }
            }
        }
        if !built.nominal_groups.is_empty() {
            row.nominal_groups = built.nominal_groups;
        }
        let (d, feasibility) = (built.design, built.feasibility);
        if ctx.inject_panic == Some(id) {
            injected_panic(id, out);
        }
        row.stages = stage_rows(&d, ctx.stages);
        match feasibility {
            Ok(w) if !w.is_empty() => row.warnings = Some(w.join("; ")),
            Ok(_) => {}
            Err(e) => return Err((Status::Infeasible, e)),
        }
        for &m in ctx.models {
            match m {
                ModelKind::Phenomenological => {
                    let inputs = ModelInputs::of(&d);
                    if ws.lines_of.as_ref() != Some(&inputs) {
                        ws.lines_of.take();
                        ws.lines.clear();
                        let model = Model::new_reusing(&d, &ctx.range, ws.model.take());
                        model.spectrum_into(ctx.keep_cancelled, &mut ws.lines);
                        ws.model = Some(model);
                        ws.block.clear();
                        ws.block.extend_lines(&ws.lines, |s| {
                            d.stages[s as usize - 1].classification.group
                        });
                        ws.lines_of = Some(inputs);
                        ws.generation += 1;
                    }
                    out.extend_numbered(id, m, &ws.block, ws.generation);
                    if ctx.models == [ModelKind::Phenomenological] {
                        wrote_block = Some(ws.generation);
                    }
                }
                ModelKind::Lumped => {
                    let mut o = crate::lumped::solve(&d, &ctx.range)
                        .map_err(|e| (Status::Failed, e.to_string()))?;
                    // Its steady state serves the signal (no second solve).
                    lumped_steady = o.steady.take().filter(|_| ctx.signals.is_some());
                    // A faulty design's signal is its Newmark record's (as its lines are).
                    lumped_series = o
                        .series
                        .take()
                        .filter(|_| ctx.signals.is_some() && d.has_fault());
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
        if let Some(sig) = &ctx.signals {
            let labels: Vec<Option<StageLabel>> = row
                .stages
                .iter()
                .enumerate()
                .map(|(s, st)| {
                    st.map(|r| StageLabel {
                        row: r,
                        depth: d.stages[s].fault.as_ref().map_or(0.0, |f| f.depth),
                    })
                })
                .collect();
            let tach = crate::signal::tach(&d, sig.rate_hz, sig.samples);
            // The rate should resolve the lines written: say so when it aliases them.
            let top = out.max_freq_hz(rows_before);
            if 2.0 * top > sig.rate_hz {
                let w = format!(
                    "signals at {} Hz alias the lines above {} Hz (up to {top:.1} Hz)",
                    sig.rate_hz,
                    sig.rate_hz / 2.0
                );
                row.add_warning(w);
            }
            for &m in ctx.models {
                let signal = match (m, &lumped_steady, &lumped_series) {
                    (ModelKind::Lumped, Some(st), _) => Ok(st.sensor(&d, sig.rate_hz, sig.samples)),
                    (ModelKind::Lumped, _, Some(series)) => {
                        Ok(series.sample(sig.rate_hz, sig.samples))
                    }
                    _ => crate::signal::sensor(&d, &ctx.range, m, sig.rate_hz, sig.samples),
                };
                match signal {
                    Ok(mut x) => {
                        if let Some(snr) = sig.noise_snr_db {
                            crate::signal::add_noise(&mut x, snr, sig.seed, id, m);
                        }
                        ws.signals.push(
                            id,
                            m,
                            sig.rate_hz,
                            sig.noise_snr_db,
                            labels.clone(),
                            x,
                            tach.clone(),
                        );
                    }
                    // No row for this model; the jobs row says why.
                    Err(e) => {
                        let w = format!("no {} signal: {e}", m.as_str());
                        row.add_warning(w);
                    }
                }
            }
        }
        Ok(())
    });
    match result {
        Ok(Ok(())) => ws.last_block = wrote_block,
        Ok(Err((status, msg))) => {
            out.truncate(rows_before);
            ws.signals.truncate(signals_before);
            row.status = status;
            row.error = Some(msg);
        }
        Err(msg) => {
            out.truncate(rows_before);
            ws.signals.truncate(signals_before);
            row.status = Status::Failed;
            row.error = Some(format!("internal error (panic): {msg}"));
        }
    }
    if let Some(e) = &row.error {
        if let Ok(mut r) = ctx.reasons.lock() {
            r.add(row.status, e);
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
        r: 0,
        freq_hz: 1.0,
        amplitude: 1.0,
        phase_rad: 0.0,
        phasing: 1.0,
    };
    out.push(id, ModelKind::Phenomenological, Group::A, &l);
    panic!("injected failure in job {id}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_count_together_whatever_their_numbers() {
        assert_eq!(
            reason_kind("stage 2: planet 3 at 239.976 deg cannot be mounted: 1.5e-3 is -4"),
            "stage 2: planet # at # deg cannot be mounted: # is #"
        );
        let mut r = Reasons::default();
        r.add(Status::Infeasible, "stage 1: planet 2 at 119.98 deg");
        r.add(Status::Infeasible, "stage 1: planet 2 at 120.01 deg");
        r.add(Status::Failed, "GMRES did not converge (12 iterations)");
        let s = r.sorted();
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].status, s[0].count), (Status::Infeasible, 2));
        assert_eq!(s[0].example, "stage 1: planet 2 at 119.98 deg");
        assert_eq!(s[1].kind, "GMRES did not converge (# iterations)");
    }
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
