//! A job's design: its parameters set on the base gearbox, validated, its manufacturing errors
//! drawn; and what the design puts in its `jobs` row (drawn values, stage figures).

use super::context::JobContext;
use super::error::{JobError, JobErrorKind};
use crate::gearbox::{self, Design, Gearbox, InvalidField};
use crate::group::Group;
use crate::param::ParamValue;
use crate::store::schema::{JobRow, StageRow};
use crate::sweep::plan::Job;
use std::borrow::Cow;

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
    pub feasibility: Result<Vec<String>, JobError>,
}

/// The last gearbox a worker validated and its design
/// ([`Gearbox::validate_reusing`]): the next job's design is patched from it when only what
/// the memo copies differs (a sweep over mesh stiffness), and borrowed from it.
#[derive(Debug, Default)]
pub struct DesignMemo {
    last: Option<(Gearbox, Design)>,
}

impl DesignMemo {
    /// [`build`], validating through the memo: the design is borrowed from it.
    pub fn build(&mut self, ctx: &JobContext<'_>, job: &Job) -> Result<Built<'_>, JobError> {
        build_with(ctx, job, Some(&mut self.last))
    }
}

/// Builds job `id`'s design: its parameters set on the base gearbox through the registry
/// (the same setters and planet-count rule as `--set`), then validated.
pub fn design(ctx: &JobContext<'_>, id: u64) -> Result<Design, JobError> {
    build(ctx, &ctx.plan.job(id)).map(|b| b.design.into_owned())
}

/// [`design`], with the tolerance draws: the design point's gearbox is built and validated
/// (its groups are the nominal ones), then the replicate's errors are drawn around its values
/// and the result validated again.
pub fn build(ctx: &JobContext<'_>, job: &Job) -> Result<Built<'static>, JobError> {
    build_with(ctx, job, None)
}

/// [`build`], validating with the worker's memo ([`Gearbox::validate_reusing`]) when it is
/// given: the design is then borrowed from it.
fn build_with<'m>(
    ctx: &JobContext<'_>,
    job: &Job,
    memo: Option<&'m mut Option<(Gearbox, Design)>>,
) -> Result<Built<'m>, JobError> {
    let mut gb = ctx.base_gearbox.clone();
    gearbox::registry::apply(&mut gb, ctx.plan.assignments(job))
        .map_err(|e| JobError::new(JobErrorKind::Parameter, e.to_string()))?;
    let verdict = |d: &Design| {
        d.feasibility()
            .map_err(|e| JobError::new(JobErrorKind::Unassemblable, e.reasons.join("; ")))
    };
    let (Some(tol), Some(rep)) = (ctx.tolerances, job.replicate) else {
        let design = match memo {
            Some(m) => Cow::Borrowed(
                gb.validate_reusing(m)
                    .map_err(|e| invalid(e, JobErrorKind::InvalidDesign))?,
            ),
            None => Cow::Owned(
                gb.validate()
                    .map_err(|e| invalid(e, JobErrorKind::InvalidDesign))?,
            ),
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
        .map_err(|e| invalid(e, JobErrorKind::InvalidDesignPoint))?;
    let nominal_groups = (0..ctx.stages)
        .map(|s| nominal.stages.get(s).map(|st| st.classification.group))
        .collect();
    let drawn = tol
        .apply(&mut gb, job.point, rep)
        .map_err(|e| JobError::new(JobErrorKind::Draw, e))?;
    let design = gb
        .validate()
        .map_err(|e| invalid(e, JobErrorKind::InvalidDrawnDesign))?;
    Ok(Built {
        feasibility: verdict(&nominal),
        design: Cow::Owned(design),
        drawn,
        nominal_groups,
    })
}

/// A validation error as a job's error of kind `kind`.
fn invalid(e: InvalidField, kind: JobErrorKind) -> JobError {
    JobError::new(kind, e.to_string())
}

/// Puts what a job's tolerances drew in its `jobs` row: each drawn value in the column of the
/// axis that sweeps its parameter, or in a column of its own; the nominal groups.
pub fn record_draws(
    ctx: &JobContext<'_>,
    drawn: Vec<ParamValue>,
    nominal_groups: Vec<Option<Group>>,
    row: &mut JobRow,
) {
    let mut own = 0;
    for (v, axis) in drawn.into_iter().zip(&ctx.tolerance_axes) {
        match axis {
            Some(a) => row.params[*a] = v,
            None => {
                row.drawn[own] = Some(v);
                own += 1;
            }
        }
    }
    if !nominal_groups.is_empty() {
        row.nominal_groups = nominal_groups;
    }
}

/// The `jobs` row's figures of each of the first `stages` stages of `d` (`None` past its own).
pub fn stage_rows(d: &Design, stages: usize) -> Vec<Option<StageRow>> {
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
