//! A unit's rows on their way to encoded row groups ([`UnitSink`], ripgrep's `Sink` shape:
//! begin, the rows of each chunk of jobs, finish), and the sharing of repeated sideband
//! columns between units ([`SharedUnit`]).
//!
//! Jobs that differ only in parameters the lines do not depend on (a mesh stiffness, for the
//! phenomenological model) write the same line block but for the job id. A unit whose jobs
//! all wrote one block is encoded once and kept, its columns but `job_id` spliced; the next
//! unit of as many jobs that all write that block holds its rows as job ids only
//! ([`SidebandColumns::deferring`]) and encodes only its `job_id` column, sharing the rest.
//! The parts are byte for byte those of encoding every unit in full (a test compares them
//! with [`NO_SHARING_ENV`] set).

use super::encode::{EncodedColumn, EncodedGroup, OpenGroup, TableEncoder};
use super::error::{batch_error, StoreError};
use super::sidebands::{sidebands_schema, DeferredBlock, SidebandColumns};
use super::writer::EncodedChunk;
use arrow_array::{ArrayRef, RecordBatch, UInt64Array};
use arrow_schema::SchemaRef;
use std::sync::Arc;

/// Environment variable that turns the sharing of repeated sideband columns off (tests
/// compare the parts written either way).
pub const NO_SHARING_ENV: &str = "GEARSWEEP_NO_COLUMN_SHARING";

thread_local! {
    /// Tests: encode every unit in full (no shared columns), to compare the parts.
    static SHARING_OFF: bool = std::env::var_os(NO_SHARING_ENV).is_some();
}

/// Rows of a shared unit's `job_id` column made at a time (64 KiB: the values stay in cache
/// between being written and encoded).
const ID_PIECE_ROWS: usize = 8192;

/// Largest unit whose columns are kept for sharing: a unit that shares them holds its job
/// ids (8 bytes a row) until the unit's end.
pub const MAX_SHARED_ROWS: usize = 1 << 18;

/// The encoded sideband columns (all but `job_id`) of a unit of `jobs` jobs that all wrote
/// the block `deferred` and nothing else: another such unit has the same columns, byte for byte.
#[derive(Debug)]
pub struct SharedUnit {
    /// Jobs in the unit.
    pub jobs: usize,
    /// Rows in the unit.
    pub rows: usize,
    /// The spliced column chunks, `job_id`'s left out.
    pub columns: Vec<EncodedColumn>,
    /// The block itself: a unit that may share the columns holds its jobs' rows as job ids.
    pub deferred: DeferredBlock,
}

/// The two encoders a worker encodes its units with: `jobs` and `sidebands`.
pub type UnitEncoders = (TableEncoder, TableEncoder);

/// One unit's rows being encoded: [`UnitSink::begin`], [`UnitSink::rows`] for each chunk of
/// its jobs, in order, then [`UnitSink::finish`].
pub struct UnitSink<'e> {
    enc: &'e UnitEncoders,
    jobs: OpenGroup,
    sidebands: OpenGroup,
    statuses: [u64; 3],
    /// The block every job of the unit wrote so far (`Some(None)`: not all the same).
    uniform: Option<Option<u64>>,
    /// The kept unit's block, while this unit may still share its columns.
    cached: Option<DeferredBlock>,
    /// Chunks held as job ids while the unit may share the kept columns.
    waiting: Vec<SidebandColumns>,
    sharing: bool,
    schema: SchemaRef,
    /// Jobs in the unit.
    unit_jobs: usize,
}

impl<'e> UnitSink<'e> {
    /// Begins a unit of `jobs` jobs; `kept` is the worker's last shared unit, which this one
    /// may share if it has as many jobs.
    pub fn begin(
        enc: &'e UnitEncoders,
        kept: Option<&SharedUnit>,
        jobs: usize,
    ) -> Result<Self, StoreError> {
        let cached = kept
            .filter(|c| c.jobs == jobs && !SHARING_OFF.with(|o| *o))
            .map(|c| c.deferred.clone());
        Ok(UnitSink {
            enc,
            jobs: enc.0.start()?,
            sidebands: enc.1.start()?,
            statuses: [0; 3],
            uniform: None,
            sharing: cached.is_some(),
            cached,
            waiting: Vec::new(),
            schema: sidebands_schema(),
            unit_jobs: jobs,
        })
    }

    /// The block the next chunk's jobs may hold their rows by reference to
    /// ([`SidebandColumns::deferring`]), while the unit may share the kept columns.
    pub fn deferring(&self) -> Option<&DeferredBlock> {
        self.cached.as_ref().filter(|_| self.sharing)
    }

    /// The rows of the unit's next chunk of jobs: its `jobs` batch, its sideband rows, the
    /// count of its jobs by status, and the block all its jobs wrote (if one).
    pub fn rows(
        &mut self,
        jobs: &RecordBatch,
        mut sidebands: SidebandColumns,
        statuses: [u64; 3],
        block: Option<u64>,
    ) -> Result<(), StoreError> {
        let defer = self.deferring().cloned();
        self.jobs.write(jobs)?;
        let u = *self.uniform.get_or_insert(block);
        if u != block {
            self.uniform = Some(None);
        }
        for (a, b) in self.statuses.iter_mut().zip(statuses) {
            *a += b;
        }
        if let Some(d) = defer {
            if self.uniform.flatten() == Some(d.generation) && sidebands.all_deferred() {
                self.waiting.push(sidebands);
                return Ok(());
            }
        }
        if self.sharing {
            self.sharing = false;
            self.flush_waiting()?;
        }
        self.sidebands
            .write(&sidebands.take_batch(&self.schema).map_err(batch_error)?)
    }

    /// Writes the chunks held as job ids out in full.
    fn flush_waiting(&mut self) -> Result<(), StoreError> {
        for mut b in std::mem::take(&mut self.waiting) {
            self.sidebands
                .write(&b.take_batch(&self.schema).map_err(batch_error)?)?;
        }
        Ok(())
    }

    /// Finishes the unit: its encoded row groups, and the unit to keep for sharing (`None`:
    /// keep the one kept). `kept` is the unit passed to [`UnitSink::begin`]; `current` gives
    /// the block the unit's jobs wrote, asked for only when the unit is kept.
    pub fn finish(
        mut self,
        kept: Option<&SharedUnit>,
        current: impl FnOnce() -> DeferredBlock,
    ) -> Result<(EncodedChunk, Option<SharedUnit>), StoreError> {
        let rows = self.waiting_rows();
        // Every job wrote the kept block: encode the job ids, share the rest.
        let shared = match kept.filter(|c| self.sharing && c.rows == rows) {
            Some(cache) => Some(self.shared_group(cache)?),
            None => {
                // Not the kept unit after all (cannot happen for one block and as many jobs).
                self.flush_waiting()?;
                None
            }
        };
        let mut keep = None;
        let sidebands = match shared {
            Some(group) => group,
            None => {
                let mut group = self.sidebands.finish()?;
                let uniform = self.uniform.flatten();
                if uniform.is_some() && group.rows() <= MAX_SHARED_ROWS && !SHARING_OFF.with(|o| *o)
                {
                    group = group.into_spliced(&self.enc.1)?;
                    let deferred = current();
                    debug_assert_eq!(Some(deferred.generation), uniform);
                    keep = Some(SharedUnit {
                        jobs: self.unit_jobs,
                        rows: group.rows(),
                        columns: group.columns()[1..]
                            .iter()
                            .filter_map(EncodedColumn::share)
                            .collect(),
                        deferred,
                    });
                }
                group
            }
        };
        let chunk = EncodedChunk {
            jobs: self.jobs.finish()?,
            sidebands,
            statuses: self.statuses,
        };
        Ok((chunk, keep))
    }

    fn waiting_rows(&self) -> usize {
        self.waiting.iter().map(SidebandColumns::len).sum()
    }

    /// The unit's sideband group from the kept columns and its own job ids, expanded a piece
    /// at a time (one row per line of the block).
    fn shared_group(&self, cache: &SharedUnit) -> Result<EncodedGroup, StoreError> {
        let mut ids_only = self.enc.1.start()?;
        let mut piece: Vec<u64> = Vec::with_capacity(ID_PIECE_ROWS);
        for b in &self.waiting {
            let (ids, n) = b.deferred_jobs().ok_or_else(|| {
                StoreError::new(std::path::Path::new("(unit)"), "a chunk is not deferred")
            })?;
            for &id in ids {
                piece.extend(std::iter::repeat_n(id, n));
                if piece.len() >= ID_PIECE_ROWS {
                    let a: ArrayRef = Arc::new(UInt64Array::from(std::mem::replace(
                        &mut piece,
                        Vec::with_capacity(ID_PIECE_ROWS),
                    )));
                    ids_only.write_first_array(&a)?;
                }
            }
        }
        if !piece.is_empty() {
            let a: ArrayRef = Arc::new(UInt64Array::from(piece));
            ids_only.write_first_array(&a)?;
        }
        let mut columns = vec![ids_only.finish_first()?];
        columns.extend(cache.columns.iter().filter_map(EncodedColumn::share));
        Ok(EncodedGroup::from_columns(columns, cache.rows))
    }
}
