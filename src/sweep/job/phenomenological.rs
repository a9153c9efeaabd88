//! The phenomenological model of a worker's jobs, with what the next job reuses.

use crate::gearbox::Design;
use crate::phenomenological::{Model, ModelInputs};
use crate::spectrum::{Line, OutputRange};
use crate::store::sidebands::{DeferredBlock, LineBlock};
use crate::sweep::spec::ModelKind;

/// Runs the phenomenological model for a worker's jobs in turn, keeping what the next job can
/// reuse from the previous one: its lines when its model inputs are the same (a sweep over
/// what the model does not read, such as mesh stiffness), its planet tables otherwise.
#[derive(Debug, Default)]
pub struct PhenomenologicalRunner {
    /// Scratch lines of the model.
    lines: Vec<Line>,
    /// The lines of the last job that computed them, as columns...
    block: LineBlock,
    /// ... and that job's model inputs.
    lines_of: Option<ModelInputs>,
    /// Counts the line blocks computed: the block a job wrote is known by its number.
    generation: u64,
    /// The last model built: the next one takes the planet tables it can
    /// ([`Model::new_reusing`]).
    model: Option<Model>,
}

impl PhenomenologicalRunner {
    /// The lines of design `d` and their block's number: the previous job's block when `d`
    /// has the same model inputs, a new one otherwise.
    pub fn lines(
        &mut self,
        d: &Design,
        range: &OutputRange,
        keep_cancelled: bool,
    ) -> (&LineBlock, u64) {
        let inputs = ModelInputs::of(d);
        if self.lines_of.as_ref() != Some(&inputs) {
            // Forgotten first: a panic below leaves no block that claims these inputs.
            self.lines_of.take();
            self.lines.clear();
            let model = Model::new_reusing(d, range, self.model.take());
            if d.sensor.path.has_fixed() {
                // The fixed path's rows (the caller refused what they cannot be).
                if let Ok(rows) = crate::phenomenological::fixed::route(d, range, keep_cancelled) {
                    self.lines = rows;
                }
            } else {
                model.spectrum_into(keep_cancelled, &mut self.lines);
            }
            self.model = Some(model);
            self.block.clear();
            self.block.extend_lines(&self.lines, |s| {
                d.stages[s as usize - 1].classification.group
            });
            self.lines_of = Some(inputs);
            self.generation += 1;
        }
        (&self.block, self.generation)
    }

    /// The last block computed, numbered, as a unit's shared block
    /// ([`crate::store::share::SharedUnit`]).
    pub fn current_block(&self) -> DeferredBlock {
        DeferredBlock {
            block: std::sync::Arc::new(self.block.clone()),
            generation: self.generation,
            model: ModelKind::Phenomenological,
        }
    }
}
