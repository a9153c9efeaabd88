//! How far a sweep has come: per shard, the jobs expected, finished (ok, failed, infeasible)
//! and missing, and whether a process is running the shard now (its lock is held).
//!
//! Shard `K` of `N` owns the jobs `i` with `i mod N == K` (the planner's round robin), so the
//! expected count of a shard follows from the manifest alone, and a dataset written by shards
//! on several machines into one shared directory is surveyed like any other.

use super::columns::jobs;
use super::dataset::{lock_held, lock_name, shard_prefix, DoneSet, Manifest};
use super::error::StoreError;
use super::read::{committed_parts, read_part, require_dataset, Value};
use super::schema::Status;
use std::path::Path;

/// One shard's state.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ShardStatus {
    /// Shard index `K`.
    pub shard: u64,
    /// Jobs the shard owns.
    pub expected: u64,
    /// Finished with status `ok`.
    pub ok: u64,
    /// Finished with status `failed`.
    pub failed: u64,
    /// Finished with status `infeasible`.
    pub infeasible: u64,
    /// A process holds the shard's lock now.
    pub running: bool,
}

impl ShardStatus {
    /// Jobs with a committed row.
    pub fn done(&self) -> u64 {
        self.ok + self.failed + self.infeasible
    }

    /// Jobs without one.
    pub fn missing(&self) -> u64 {
        self.expected - self.done().min(self.expected)
    }
}

/// A failed job (the first few are listed).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    /// Job id.
    pub job_id: u64,
    /// Its error.
    pub error: String,
}

/// The survey of a dataset.
#[derive(Debug, Clone)]
pub struct Survey {
    /// The manifest.
    pub manifest: Manifest,
    /// Every shard, in order.
    pub shards: Vec<ShardStatus>,
    /// Rows of a job already counted (should be none: a sign of parts copied by hand).
    pub duplicates: u64,
    /// Rows whose part name belongs to another shard than the job id, or ids beyond the plan.
    pub misplaced: u64,
    /// The first failed jobs.
    pub failures: Vec<Failure>,
}

impl Survey {
    /// Every job has a committed row.
    pub fn complete(&self) -> bool {
        self.shards.iter().all(|s| s.missing() == 0)
    }
}

/// How many failed jobs [`survey`] lists.
pub(crate) const LISTED_FAILURES: usize = 5;

/// Surveys the dataset in `dir`.
pub fn survey(dir: &Path) -> Result<Survey, StoreError> {
    let manifest = require_dataset(dir)?;
    let n = manifest.shards.max(1);
    let total = manifest.job_count;
    let mut shards = Vec::with_capacity(n as usize);
    for k in 0..n {
        shards.push(ShardStatus {
            shard: k,
            expected: if k < total {
                (total - k).div_ceil(n)
            } else {
                0
            },
            running: lock_held(&dir.join(lock_name(k, n)))?,
            ..ShardStatus::default()
        });
    }
    let mut seen = DoneSet::new(total);
    let (mut duplicates, mut misplaced) = (0, 0);
    let mut failures = Vec::new();
    for part in committed_parts(dir, "jobs")? {
        let name = part
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        // part-KKKKKofNNNNN-SSSSSS.parquet
        let owner = (0..n).find(|&k| name.starts_with(&shard_prefix(k, n)));
        read_part(
            &part,
            &[jobs::JOB_ID.name, jobs::STATUS.name, jobs::ERROR.name],
            |row| {
                let Some(id) = row[0].as_u64() else {
                    misplaced += 1;
                    return;
                };
                if id >= total || owner != Some(id % n) {
                    misplaced += 1;
                    return;
                }
                if !seen.insert(id) {
                    duplicates += 1;
                    return;
                }
                let s = &mut shards[(id % n) as usize];
                match &row[1] {
                    Value::Str(x) if x == Status::Ok.as_str() => s.ok += 1,
                    Value::Str(x) if x == Status::Infeasible.as_str() => s.infeasible += 1,
                    _ => {
                        s.failed += 1;
                        if failures.len() < LISTED_FAILURES {
                            failures.push(Failure {
                                job_id: id,
                                error: row[2].display(),
                            });
                        }
                    }
                }
            },
        )?;
    }
    Ok(Survey {
        manifest,
        shards,
        duplicates,
        misplaced,
        failures,
    })
}
