//! The `sidebands` table's schema and its column buffers (the contract columns:
//! [`super::schema`] module docs): the rows a job writes ([`SidebandColumns`]), a job's lines
//! kept for reuse ([`LineBlock`]), and rows held by reference to a kept block while a unit may
//! share its encoded columns ([`DeferredBlock`]).

use super::columns::{self, Column};
use super::schema::{dict, group_key, GROUPS, MODELS};
use crate::group::Group;
use crate::models::ModelKind;
use crate::spectrum::Line;
use arrow_array::{Float64Array, Int32Array, RecordBatch, UInt16Array, UInt64Array, UInt8Array};
use arrow_schema::{ArrowError, Schema, SchemaRef};
use std::sync::Arc;

/// The schema of the `sidebands` table.
pub fn sidebands_schema() -> SchemaRef {
    Arc::new(Schema::new(
        columns::sidebands::ALL
            .iter()
            .map(Column::field)
            .collect::<Vec<_>>(),
    ))
}

/// Column buffers of `sidebands` rows: the job id and model of each row beside its line.
///
/// Buffers made with [`SidebandColumns::deferring`] hold the rows of jobs that wrote one
/// known block ([`DeferredBlock`]) as one job id per job, until something else is written or
/// the rows are read: a unit of jobs that all wrote a block whose encoded columns are kept
/// encodes its `job_id` column only ([`SidebandColumns::deferred_jobs`]), and copying the
/// other eleven columns of every job first (or even its job id into every row) would be most
/// of its work.
#[derive(Debug, Default, Clone)]
pub struct SidebandColumns {
    job_id: Vec<u64>,
    model: Vec<i32>,
    lines: LineBlock,
    /// While set, the rows are one copy of this block per job id listed, in order (the
    /// other columns are empty).
    deferred: Option<(DeferredBlock, Vec<u64>)>,
}

/// A line block that [`SidebandColumns`] may hold by reference: the block a workspace
/// numbered `generation`, written by one model.
#[derive(Debug, Clone)]
pub struct DeferredBlock {
    /// The block's lines.
    pub block: Arc<LineBlock>,
    /// Its number in the workspace that computed it.
    pub generation: u64,
    /// The model that wrote it.
    pub model: ModelKind,
}

impl SidebandColumns {
    /// The highest line frequency of the rows from `from` on (0 without any), Hz.
    pub fn max_freq_hz(&self, from: usize) -> f64 {
        let max = |f: &[f64]| f.iter().fold(0.0, |m: f64, f| m.max(f.abs()));
        match &self.deferred {
            Some((d, ids)) if from < self.len() => {
                // The rows from `from` on: the tail of one copy, then whole copies.
                let n = d.block.len();
                let whole = from.div_ceil(n) < ids.len();
                if whole {
                    max(&d.block.freq_hz)
                } else {
                    max(&d.block.freq_hz[from % n..])
                }
            }
            _ => max(&self.lines.freq_hz[from.min(self.lines.freq_hz.len())..]),
        }
    }

    /// Empty buffers that hold the rows of jobs writing `of` as their job ids only (room for
    /// `jobs` of them), until another row is written or the rows are read.
    pub fn deferring(jobs: usize, of: DeferredBlock) -> Self {
        SidebandColumns {
            deferred: Some((of, Vec::with_capacity(jobs))),
            ..Default::default()
        }
    }

    /// Whether every row held is a deferred copy of the block (true when empty).
    pub fn all_deferred(&self) -> bool {
        self.deferred.is_some()
    }

    /// Writes the deferred rows out in full (they stop being deferred).
    fn materialize(&mut self) {
        if let Some((d, ids)) = self.deferred.take() {
            let n = d.block.len();
            let rows = n * ids.len();
            self.job_id.reserve(rows);
            self.model.reserve(rows);
            self.lines.reserve(rows);
            for &id in &ids {
                self.job_id.extend(std::iter::repeat_n(id, n));
                self.lines.extend(&d.block);
            }
            self.model.extend(std::iter::repeat_n(d.model.key(), rows));
        }
    }

    /// For [`SidebandColumns::all_deferred`] buffers: the job of each block copy, in order,
    /// and the block's rows (each job id fills that many rows of the `job_id` column).
    pub fn deferred_jobs(&self) -> Option<(&[u64], usize)> {
        self.deferred
            .as_ref()
            .map(|(d, ids)| (ids.as_slice(), d.block.len()))
    }

    /// Empty buffers with room for `rows` rows.
    pub fn with_capacity(rows: usize) -> Self {
        SidebandColumns {
            job_id: Vec::with_capacity(rows),
            model: Vec::with_capacity(rows),
            lines: LineBlock::with_capacity(rows),
            deferred: None,
        }
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        match &self.deferred {
            Some((d, ids)) => d.block.len() * ids.len(),
            None => self.job_id.len(),
        }
    }

    /// Whether no row is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends one line of a model.
    pub fn push(&mut self, job_id: u64, model: ModelKind, group: Group, line: &Line) {
        self.materialize();
        self.job_id.push(job_id);
        self.model.push(model.key());
        self.lines.push(group, line);
    }

    /// Appends one job's copy of a block of lines (column by column: the block of a geometry
    /// is reused by every job that shares it).
    pub fn extend_block(&mut self, job_id: u64, model: ModelKind, block: &LineBlock) {
        self.materialize();
        let n = block.len();
        self.job_id.extend(std::iter::repeat_n(job_id, n));
        self.model.extend(std::iter::repeat_n(model.key(), n));
        self.lines.extend(block);
    }

    /// Appends one job's copy of the block numbered `generation` ([`DeferredBlock`]): as its
    /// job ids only if the buffers defer that block and hold nothing else.
    pub fn extend_numbered(
        &mut self,
        job_id: u64,
        model: ModelKind,
        block: &LineBlock,
        generation: u64,
    ) {
        if let Some((d, ids)) = &mut self.deferred {
            if d.generation == generation && d.model == model {
                ids.push(job_id);
                return;
            }
        }
        self.extend_block(job_id, model, block);
    }

    /// Drops rows beyond `len` (a job that failed half-way).
    pub fn truncate(&mut self, len: usize) {
        self.materialize();
        self.job_id.truncate(len);
        self.model.truncate(len);
        self.lines.truncate(len);
    }

    /// Moves the rows into a record batch.
    pub fn take_batch(&mut self, schema: &SchemaRef) -> Result<RecordBatch, ArrowError> {
        self.materialize();
        let SidebandColumns {
            job_id,
            model,
            lines: l,
            deferred: _,
        } = std::mem::take(self);
        RecordBatch::try_new(
            schema.clone(),
            vec![
                Arc::new(UInt64Array::from(job_id)),
                dict(Int32Array::from(model), MODELS)?,
                Arc::new(UInt8Array::from(l.stage)),
                dict(Int32Array::from(l.group), GROUPS)?,
                Arc::new(Int32Array::from(l.k)),
                Arc::new(Int32Array::from(l.q)),
                Arc::new(Int32Array::from(l.l)),
                Arc::new(Int32Array::from(l.r)),
                Arc::new(Float64Array::from(l.freq_hz)),
                Arc::new(Float64Array::from(l.amplitude)),
                Arc::new(Float64Array::from(l.phase_rad)),
                Arc::new(Float64Array::from(l.phasing)),
                Arc::new(UInt8Array::from(l.sensor)),
                Arc::new(Float64Array::from(l.sensor_amplitude)),
                Arc::new(Float64Array::from(l.sensor_phase_rad)),
                Arc::new(UInt16Array::from(l.shared)),
            ],
        )
    }
}

/// Lines of the `sidebands` table in column form, without the job id and model: the line
/// columns of [`SidebandColumns`], and a job's lines kept for reuse
/// ([`SidebandColumns::extend_block`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LineBlock {
    stage: Vec<u8>,
    group: Vec<i32>,
    k: Vec<i32>,
    q: Vec<i32>,
    l: Vec<i32>,
    r: Vec<i32>,
    freq_hz: Vec<f64>,
    amplitude: Vec<f64>,
    phase_rad: Vec<f64>,
    phasing: Vec<f64>,
    sensor: Vec<u8>,
    sensor_amplitude: Vec<f64>,
    sensor_phase_rad: Vec<f64>,
    shared: Vec<u16>,
}

impl LineBlock {
    /// Empty columns with room for `rows` lines.
    pub fn with_capacity(rows: usize) -> Self {
        LineBlock {
            stage: Vec::with_capacity(rows),
            group: Vec::with_capacity(rows),
            k: Vec::with_capacity(rows),
            q: Vec::with_capacity(rows),
            l: Vec::with_capacity(rows),
            r: Vec::with_capacity(rows),
            freq_hz: Vec::with_capacity(rows),
            amplitude: Vec::with_capacity(rows),
            phase_rad: Vec::with_capacity(rows),
            phasing: Vec::with_capacity(rows),
            sensor: Vec::with_capacity(rows),
            sensor_amplitude: Vec::with_capacity(rows),
            sensor_phase_rad: Vec::with_capacity(rows),
            shared: Vec::with_capacity(rows),
        }
    }

    /// Room for `rows` more lines.
    pub fn reserve(&mut self, rows: usize) {
        self.stage.reserve(rows);
        self.group.reserve(rows);
        self.k.reserve(rows);
        self.q.reserve(rows);
        self.l.reserve(rows);
        self.r.reserve(rows);
        self.freq_hz.reserve(rows);
        self.amplitude.reserve(rows);
        self.phase_rad.reserve(rows);
        self.phasing.reserve(rows);
        self.sensor.reserve(rows);
        self.sensor_amplitude.reserve(rows);
        self.sensor_phase_rad.reserve(rows);
        self.shared.reserve(rows);
    }

    /// Empties the block (keeping its buffers).
    pub fn clear(&mut self) {
        self.truncate(0);
    }

    /// Drops lines beyond `len`.
    pub fn truncate(&mut self, len: usize) {
        self.stage.truncate(len);
        self.group.truncate(len);
        self.k.truncate(len);
        self.q.truncate(len);
        self.l.truncate(len);
        self.r.truncate(len);
        self.freq_hz.truncate(len);
        self.amplitude.truncate(len);
        self.phase_rad.truncate(len);
        self.phasing.truncate(len);
        self.sensor.truncate(len);
        self.sensor_amplitude.truncate(len);
        self.sensor_phase_rad.truncate(len);
        self.shared.truncate(len);
    }

    /// Appends a line of a stage whose group is `group`.
    pub fn push(&mut self, group: Group, line: &Line) {
        self.stage.push(line.stage);
        self.group.push(group_key(group));
        self.k.push(line.k);
        self.q.push(line.q);
        self.l.push(line.l);
        self.r.push(line.r);
        self.freq_hz.push(line.freq_hz);
        self.amplitude.push(line.amplitude);
        self.phase_rad.push(line.phase_rad);
        self.phasing.push(line.phasing);
        self.sensor.push(line.sensor);
        self.sensor_amplitude.push(line.sensor_amplitude);
        self.sensor_phase_rad.push(line.sensor_phase_rad);
        self.shared.push(line.shared);
    }

    /// Appends `lines`, each of a stage whose group is `group_of(stage)` (the same rows as
    /// [`LineBlock::push`] of each line): one column at a time, with room made once.
    pub fn extend_lines(&mut self, lines: &[Line], group_of: impl Fn(u8) -> Group) {
        self.reserve(lines.len());
        self.stage.extend(lines.iter().map(|l| l.stage));
        self.group
            .extend(lines.iter().map(|l| group_key(group_of(l.stage))));
        self.k.extend(lines.iter().map(|l| l.k));
        self.q.extend(lines.iter().map(|l| l.q));
        self.l.extend(lines.iter().map(|l| l.l));
        self.r.extend(lines.iter().map(|l| l.r));
        self.freq_hz.extend(lines.iter().map(|l| l.freq_hz));
        self.amplitude.extend(lines.iter().map(|l| l.amplitude));
        self.phase_rad.extend(lines.iter().map(|l| l.phase_rad));
        self.phasing.extend(lines.iter().map(|l| l.phasing));
        self.sensor.extend(lines.iter().map(|l| l.sensor));
        self.sensor_amplitude
            .extend(lines.iter().map(|l| l.sensor_amplitude));
        self.sensor_phase_rad
            .extend(lines.iter().map(|l| l.sensor_phase_rad));
        self.shared.extend(lines.iter().map(|l| l.shared));
    }

    /// Appends every line of `other`.
    pub fn extend(&mut self, other: &LineBlock) {
        self.stage.extend_from_slice(&other.stage);
        self.group.extend_from_slice(&other.group);
        self.k.extend_from_slice(&other.k);
        self.q.extend_from_slice(&other.q);
        self.l.extend_from_slice(&other.l);
        self.r.extend_from_slice(&other.r);
        self.freq_hz.extend_from_slice(&other.freq_hz);
        self.amplitude.extend_from_slice(&other.amplitude);
        self.phase_rad.extend_from_slice(&other.phase_rad);
        self.phasing.extend_from_slice(&other.phasing);
        self.sensor.extend_from_slice(&other.sensor);
        self.sensor_amplitude
            .extend_from_slice(&other.sensor_amplitude);
        self.sensor_phase_rad
            .extend_from_slice(&other.sensor_phase_rad);
        self.shared.extend_from_slice(&other.shared);
    }

    /// Lines held.
    pub fn len(&self) -> usize {
        self.stage.len()
    }

    /// Whether no line is held.
    pub fn is_empty(&self) -> bool {
        self.stage.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(lines: i32, f0: f64) -> LineBlock {
        let mut b = LineBlock::default();
        for k in 0..lines {
            let l = Line {
                stage: 1 + (k % 2) as u8,
                k,
                q: -k,
                l: 2 * k,
                r: k % 3,
                freq_hz: f0 + ((3 * k) % 5) as f64,
                amplitude: 0.5 * k as f64,
                phase_rad: 0.1 * k as f64,
                phasing: 1.0,
                ..Default::default()
            }
            .alone();
            b.push(if k % 2 == 0 { Group::A } else { Group::C }, &l);
        }
        b
    }

    /// Deferred rows read back as the rows written in full, whatever comes after them.
    #[test]
    fn deferred_rows_equal_the_rows_written_in_full() {
        let schema = sidebands_schema();
        let (kept, other) = (block(5, 10.0), block(3, 900.0));
        let of = DeferredBlock {
            block: Arc::new(kept.clone()),
            generation: 7,
            model: ModelKind::Phenomenological,
        };
        let ph = ModelKind::Phenomenological;
        // Writes: three jobs of the kept block, then (optionally) one of another block, a
        // single line, and a truncation back to the other block's end.
        for tail in 0..4 {
            let mut lazy = SidebandColumns::deferring(4, of.clone());
            let mut full = SidebandColumns::default();
            for id in [3, 4, 5] {
                lazy.extend_numbered(id, ph, &kept, 7);
                full.extend_block(id, ph, &kept);
            }
            assert_eq!(lazy.len(), 15);
            assert!(lazy.all_deferred());
            assert_eq!(lazy.deferred_jobs(), Some((&[3u64, 4, 5][..], 5)));
            for from in 0..=16 {
                assert_eq!(
                    lazy.max_freq_hz(from),
                    full.max_freq_hz(from),
                    "from {from}"
                );
            }
            if tail >= 1 {
                // Another generation of the same model: written in full.
                lazy.extend_numbered(6, ph, &other, 8);
                full.extend_block(6, ph, &other);
                assert!(!lazy.all_deferred());
            }
            if tail >= 2 {
                let line = Line {
                    stage: 2,
                    k: 1,
                    q: 0,
                    l: 0,
                    r: 0,
                    freq_hz: 5.0,
                    amplitude: 1.0,
                    phase_rad: 0.0,
                    phasing: 1.0,
                    ..Default::default()
                }
                .alone();
                lazy.push(7, ModelKind::Lumped, Group::B, &line);
                full.push(7, ModelKind::Lumped, Group::B, &line);
            }
            if tail >= 3 {
                lazy.truncate(16);
                full.truncate(16);
            }
            assert_eq!(lazy.len(), full.len());
            assert_eq!(lazy.max_freq_hz(2), full.max_freq_hz(2));
            let (a, b) = (lazy.take_batch(&schema), full.take_batch(&schema));
            assert_eq!(a.unwrap(), b.unwrap(), "tail {tail}");
        }
        // A deferred block's own generation, but another model: written in full.
        let mut lazy = SidebandColumns::deferring(1, of);
        lazy.extend_numbered(1, ModelKind::Lumped, &kept, 7);
        assert!(!lazy.all_deferred());
        assert_eq!(lazy.len(), 5);
    }
}
