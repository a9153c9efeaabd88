//! The lumped model of a worker's jobs.

use super::error::{JobError, JobErrorKind};
use crate::gearbox::Design;
use crate::lumped::solve::Outcome;
use crate::spectrum::OutputRange;
use crate::store::schema::LumpedRow;
use crate::store::sidebands::SidebandColumns;
use crate::sweep::spec::ModelKind;

/// Runs the lumped model for a worker's jobs in turn. Nothing of the previous job is reused
/// yet (every solve starts afresh): what a job may take from the last one belongs here.
#[derive(Debug, Default)]
pub struct LumpedRunner {}

impl LumpedRunner {
    /// Solves job `id`'s design `d` and appends its lines to `out`; returns the `jobs` row's
    /// lumped figures and the outcome (whose steady state or record serves the job's signal).
    pub fn run(
        &mut self,
        id: u64,
        d: &Design,
        range: &OutputRange,
        out: &mut SidebandColumns,
    ) -> Result<(LumpedRow, Outcome), JobError> {
        let o = crate::lumped::solve(d, range)
            .map_err(|e| JobError::new(JobErrorKind::Model(ModelKind::Lumped), e.to_string()))?;
        let row = LumpedRow {
            method: o.method.as_str(),
            steps: o.steps,
            dof: o.dof as u64,
            capacitance_fallbacks: o.capacitance_fallbacks,
            harmonics_k: o.harmonics.map(|h| h.0),
            harmonics_l: o.harmonics.map(|h| h.1),
            iterations: o.iterations,
            residual: o.residual,
        };
        for l in &o.lines {
            let g = d.stages[l.stage as usize - 1].classification.group;
            out.push(id, ModelKind::Lumped, g, l);
        }
        Ok((row, o))
    }
}
