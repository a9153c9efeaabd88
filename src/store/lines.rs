//! The `sidebands` table read back as typed lines ([`LineRow`]), and one line's value in every
//! job ([`line_per_job`]): what `diff`, `plot map`, `summary` and `sensitivity` read.
//!
//! The rule for "this line of this job": a job has at most one row per `(model, stage, k, q,
//! l, r)`, as the writer writes it; a dataset with two is damaged (a part copied under a second
//! name, rows of another writer), and [`line_per_job`] refuses it with an error naming the job
//! and the line rather than summing or keeping either row. A job without a row of the line
//! has none (a cancelled line: its value reads as 0).

use super::columns::sidebands as sb;
use super::error::StoreError;
use super::read::{committed_parts, projected_reader, LINE_COLUMNS};
use crate::models::ModelKind;
use crate::spectrum::Line;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type, UInt64Type, UInt8Type};
use arrow_array::{Array, ArrayRef, Int32Array, RecordBatch};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// One `sidebands` row: a job's line of one model (its `group` column aside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineRow {
    /// `job_id`.
    pub job_id: u64,
    /// `model`.
    pub model: ModelKind,
    /// The line (`r` is 0 in a format-1 part).
    pub line: Line,
}

/// Which line, of which model: `r = 0` is the fault-free line `(k, q, l)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineKey {
    /// The model.
    pub model: ModelKind,
    /// The stage, 1 or 2.
    pub stage: u8,
    /// Mesh harmonic `k`.
    pub k: i32,
    /// Carrier sideband `q`.
    pub q: i32,
    /// Other stage's order `l`.
    pub l: i32,
    /// Fault order `r`.
    pub r: i32,
}

impl LineKey {
    /// Whether `row` is this line.
    pub fn matches(&self, row: &LineRow) -> bool {
        let l = &row.line;
        row.model == self.model
            && (l.stage, l.k, l.q, l.l, l.r) == (self.stage, self.k, self.q, self.l, self.r)
    }
}

/// Visits every committed `sidebands` row of `dir` whose `job_id` is in `ids = [lo, hi)`
/// (every row without a range; row groups outside it are skipped by their statistics).
pub fn for_each_line(
    dir: &Path,
    ids: Option<(u64, u64)>,
    mut visit: impl FnMut(&LineRow),
) -> Result<(), StoreError> {
    let (lo, hi) = ids.unwrap_or((0, u64::MAX));
    for path in committed_parts(dir, "sidebands")? {
        let (reader, at) = projected_reader(&path, &LINE_COLUMNS, ids)?;
        let bad = |c: &str| StoreError::new(&path, format!("column '{c}' has an unexpected type"));
        for batch in reader {
            let batch: RecordBatch = batch.map_err(|e| StoreError::new(&path, e))?;
            // A format-1 part has no `r`: its lines are fault-free.
            let zeros: ArrayRef = Arc::new(Int32Array::from(vec![0; batch.num_rows()]));
            let col = |i: usize| at[i].map_or(&zeros, |a| batch.column(a));
            let job = col(0)
                .as_primitive_opt::<UInt64Type>()
                .ok_or_else(|| bad(sb::JOB_ID.name))?;
            let model = col(1)
                .as_any_dictionary_opt()
                .ok_or_else(|| bad(sb::MODEL.name))?;
            let names = model
                .values()
                .as_string_opt::<i32>()
                .ok_or_else(|| bad(sb::MODEL.name))?;
            let models: Vec<Option<ModelKind>> = (0..names.len())
                .map(|i| ModelKind::from_name(names.value(i)))
                .collect();
            let keys = model.normalized_keys();
            let stage = col(2)
                .as_primitive_opt::<UInt8Type>()
                .ok_or_else(|| bad(sb::STAGE.name))?;
            let ints: Vec<_> = (3..7)
                .map(|i| col(i).as_primitive_opt::<Int32Type>())
                .collect::<Option<_>>()
                .ok_or_else(|| bad("k, q, l, r"))?;
            let floats: Vec<_> = (7..11)
                .map(|i| col(i).as_primitive_opt::<Float64Type>())
                .collect::<Option<_>>()
                .ok_or_else(|| bad("freq_hz, amplitude, phase_rad, phasing"))?;
            for r in 0..batch.num_rows() {
                let id = job.value(r);
                if id < lo || id >= hi {
                    continue;
                }
                let Some(m) = models[keys[r]] else {
                    return Err(StoreError::new(&path, "a line of an unknown model"));
                };
                visit(&LineRow {
                    job_id: id,
                    model: m,
                    line: Line {
                        stage: stage.value(r),
                        k: ints[0].value(r),
                        q: ints[1].value(r),
                        l: ints[2].value(r),
                        r: ints[3].value(r),
                        freq_hz: floats[0].value(r),
                        amplitude: floats[1].value(r),
                        phase_rad: floats[2].value(r),
                        phasing: floats[3].value(r),
                    },
                });
            }
        }
    }
    Ok(())
}

/// One line's amplitude in every job that has a row of it, and each job's strongest line of
/// the same model (for levels in dB).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinePerJob {
    /// The line's amplitude, per job with a row of it.
    pub amplitude: BTreeMap<u64, f64>,
    /// The largest amplitude of any line of the job and model, per job with a row.
    pub strongest: BTreeMap<u64, f64>,
}

/// The line `key` in every job of `dir` (see the module docs for the rule): an error names
/// the first job with two rows of it.
pub fn line_per_job(dir: &Path, key: &LineKey) -> Result<LinePerJob, StoreError> {
    let mut out = LinePerJob::default();
    let mut twice = None;
    for_each_line(dir, None, |row| {
        if row.model != key.model {
            return;
        }
        let top = out.strongest.entry(row.job_id).or_insert(0.0);
        *top = top.max(row.line.amplitude);
        if key.matches(row)
            && out
                .amplitude
                .insert(row.job_id, row.line.amplitude)
                .is_some()
            && twice.is_none()
        {
            twice = Some(row.job_id);
        }
    })?;
    match twice {
        Some(id) => Err(StoreError::new(
            dir,
            format!(
                "job {id} has two rows of the {} line stage {} k,q,l,r {},{},{},{}: the dataset is damaged (a part copied twice?)",
                key.model, key.stage, key.k, key.q, key.l, key.r
            ),
        )),
        None => Ok(out),
    }
}
