//! A worker's state between its jobs: the model runners with what they reuse, the design
//! memo, the signal rows of the chunk being run, and the executor's unit cache.

use super::design::DesignMemo;
use super::lumped::LumpedRunner;
use super::phenomenological::PhenomenologicalRunner;
use crate::store::share::SharedUnit;
use crate::store::sidebands::DeferredBlock;
use crate::store::signals::SignalColumns;

/// A worker's reusable buffers.
#[derive(Debug, Default)]
pub struct Workspace {
    /// The last gearbox validated and its design.
    pub(super) designs: DesignMemo,
    /// The phenomenological model, with the previous job's lines.
    pub(super) phenomenological: PhenomenologicalRunner,
    /// The lumped model.
    pub(super) lumped: LumpedRunner,
    /// Sideband rows of the worker's previous chunk (a capacity hint).
    pub rows_hint: usize,
    /// The block the last job wrote, if its sideband rows were exactly that block (status ok,
    /// the phenomenological model only): jobs with the same block write the same rows but for
    /// the job id.
    pub last_block: Option<u64>,
    /// The last uniform unit's sideband columns but the job id, spliced
    /// ([`crate::store::share`]).
    pub unit_cache: Option<SharedUnit>,
    /// `signals` rows of the chunk being run (sweeps with `[output] signals`).
    pub signals: SignalColumns,
}

impl Workspace {
    /// The phenomenological block the last job that computed one wrote, numbered
    /// ([`Workspace::last_block`]), as the block of a [`SharedUnit`].
    pub fn current_block(&self) -> DeferredBlock {
        self.phenomenological.current_block()
    }
}
