//! The dataset directory: manifest, per-shard lock, committed parts, resume.
//!
//! ```text
//! DIR/manifest.json                         spec (given and resolved), hash, version, counts
//! DIR/jobs/part-KKKKKofNNNNN-SSSSSS.parquet      one row per job
//! DIR/sidebands/part-KKKKKofNNNNN-SSSSSS.parquet one row per line
//! DIR/signals/part-KKKKKofNNNNN-SSSSSS.parquet   one row per job and model (`[output] signals`)
//! DIR/.lock-KKKKKofNNNNN                    held while shard K of N runs
//! ```
//!
//! A part pair shares its name. The sidebands part (and the signals part, for sweeps that write
//! one) is renamed into place first and the jobs part last: a jobs part is the commit record of
//! its jobs. On start, a shard removes its own `.tmp` leftovers and any sidebands or signals
//! part without a jobs twin (written by a run killed between the renames), then reads `job_id`
//! of its committed jobs parts to skip finished jobs.

use super::error::StoreError;
use super::part::sync_dir;
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ProjectionMask;
use serde::{Deserialize, Serialize};
use std::fs::{self, File};
use std::path::{Path, PathBuf};

/// Footer key of the format version.
pub(crate) const KEY_FORMAT: &str = "gearsweep.format_version";
/// Footer key of the spec hash.
pub(crate) const KEY_SPEC_HASH: &str = "gearsweep.spec_hash";

/// The tables whose parts a jobs part commits: written first, removed when their jobs part is
/// missing. (`signals` exists only for sweeps with `[output] signals`.)
pub(crate) const DATA_TABLES: [&str; 2] = ["sidebands", "signals"];

/// `DIR/manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Dataset format version.
    pub format_version: u32,
    /// gearsweep version that created the dataset.
    pub gearsweep_version: String,
    /// Sweep name.
    pub name: String,
    /// Hash of the resolved spec.
    pub spec_hash: String,
    /// The spec file as named.
    pub spec_file: String,
    /// The spec text as given.
    pub spec_text: String,
    /// The resolved spec.
    pub spec_resolved: serde_json::Value,
    /// Jobs in the whole plan.
    pub job_count: u64,
    /// Number of shards the plan is cut into.
    pub shards: u64,
    /// Creation time (UTC, RFC 3339).
    pub created: String,
}

/// Why a directory is not ours to write, or the open mode does not allow it. The CLI adds
/// which flag would change the answer.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    /// The directory has a manifest that cannot be read.
    #[error("{dir} is not a gearsweep dataset ({reason}); refusing to write there")]
    NotADataset {
        /// The directory.
        dir: String,
        /// Why the manifest could not be read.
        reason: String,
    },
    /// The directory holds other files and no manifest.
    #[error("{dir} is not empty and holds no gearsweep manifest.json; refusing to write there")]
    NotEmpty {
        /// The directory.
        dir: String,
    },
    /// The directory holds a dataset of another spec.
    #[error("{dir} holds another sweep ('{name}', spec hash {hash}; this spec {this_hash})")]
    OtherSweep {
        /// The directory.
        dir: String,
        /// The other sweep's name.
        name: String,
        /// The other sweep's spec hash.
        hash: String,
        /// This spec's hash.
        this_hash: String,
    },
    /// The dataset was written in another format version (it is read, not continued).
    #[error("{dir} was written in dataset format version {found} (this gearsweep writes version {this}); it can be read (status, diff, figures) but not resumed: write to a new --out or use --overwrite")]
    FormatVersion {
        /// The directory.
        dir: String,
        /// The dataset's version.
        found: u32,
        /// This build's version.
        this: u32,
    },
    /// The dataset was started with another shard count.
    #[error("{dir} was started with {started} shard(s); this run uses {this}")]
    ShardCount {
        /// The directory.
        dir: String,
        /// Shards of the existing dataset.
        started: u64,
        /// Shards of this run.
        this: u64,
    },
    /// The dataset's committed parts of a table have another Arrow schema than this run
    /// writes (columns added or retyped by a gearsweep of the same format version): parts of
    /// both in one directory could not be read as one table.
    #[error("{dir}: its {table} parts were written with another {table} schema ({difference})")]
    TableSchema {
        /// The directory.
        dir: String,
        /// The table (`jobs`, `sidebands`, `signals`).
        table: String,
        /// The first difference, in words.
        difference: String,
    },
    /// A fresh run of a shard that already has committed parts.
    #[error("{dir} already holds results of this sweep (shard {k}/{n})")]
    AlreadyHolds {
        /// The directory.
        dir: String,
        /// The shard.
        k: u64,
        /// Shard count.
        n: u64,
    },
}

/// Why a dataset directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The directory is not ours to write, or the flags do not allow it (exit code 2).
    #[error(transparent)]
    Refused(#[from] Refusal),
    /// Another process holds the shard, or a shard that overwriting would remove (exit
    /// code 1).
    #[error("{dir}: another gearsweep process is running{} there (lock {lock} held){}", shard.map(|(k, n)| format!(" shard {k}/{n}")).unwrap_or_default(), if *overwriting { "; overwriting would remove its results" } else { "" })]
    Locked {
        /// The directory.
        dir: String,
        /// The shard that is running, when this run wants the same one.
        shard: Option<(u64, u64)>,
        /// The lock file held.
        lock: String,
        /// Whether this run meant to replace the whole dataset.
        overwriting: bool,
    },
    /// I/O failure (exit code 1).
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// What to do with an existing dataset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpenMode {
    /// Start; refuse if this shard already has parts.
    Fresh,
    /// Continue this shard (or start it if there is nothing yet).
    Resume,
    /// Remove the dataset's files and start again.
    Overwrite,
}

/// `KKKKKofNNNNN`: shard `k` of `n` as it appears in part and lock file names.
fn shard_tag(k: u64, n: u64) -> String {
    format!("{k:05}of{n:05}")
}

/// The part name stem of shard `k` of `n`: `part-KKKKKofNNNNN-`.
pub fn shard_prefix(k: u64, n: u64) -> String {
    format!("part-{}-", shard_tag(k, n))
}

/// How every shard lock file name starts.
pub(crate) const LOCK_PREFIX: &str = ".lock-";

/// The lock file name (in the dataset directory) of shard `k` of `n`: `.lock-KKKKKofNNNNN`,
/// held while a process runs the shard.
pub fn lock_name(k: u64, n: u64) -> String {
    format!("{LOCK_PREFIX}{}", shard_tag(k, n))
}

/// The name (without `.parquet`) of part `seq` of shard `k` of `n`.
pub(crate) fn part_name(k: u64, n: u64, seq: u64) -> String {
    format!("{}{seq:06}", shard_prefix(k, n))
}

/// Finished jobs of a plan, one bit per job.
#[derive(Debug, Clone, Default)]
pub(crate) struct DoneSet {
    words: Vec<u64>,
    count: u64,
}

impl DoneSet {
    /// An empty set for `total` jobs.
    pub fn new(total: u64) -> Self {
        DoneSet {
            words: vec![0; total.div_ceil(64) as usize],
            count: 0,
        }
    }

    /// Marks a job; false when it was marked already (or is out of range).
    pub fn insert(&mut self, id: u64) -> bool {
        let (w, b) = ((id / 64) as usize, id % 64);
        match self.words.get_mut(w) {
            Some(word) if *word & (1 << b) == 0 => {
                *word |= 1 << b;
                self.count += 1;
                true
            }
            _ => false,
        }
    }

    /// Whether a job is marked.
    pub fn contains(&self, id: u64) -> bool {
        self.words
            .get((id / 64) as usize)
            .is_some_and(|w| w & (1 << (id % 64)) != 0)
    }

    /// Marked jobs.
    pub fn len(&self) -> u64 {
        self.count
    }
}

/// A dataset directory opened for one shard's run.
#[derive(Debug)]
pub struct Opened {
    /// The directory.
    pub dir: PathBuf,
    /// Finished jobs of this shard.
    pub(crate) done: DoneSet,
    /// Next part sequence number of this shard.
    pub next_seq: u64,
    /// Held for the run.
    _lock: File,
}

fn io(path: &Path, what: &str, e: std::io::Error) -> StoreError {
    StoreError::new(path, format!("{what}: {e}"))
}

/// Writes a file atomically (temporary file, fsync, rename, directory fsync).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.tmp",
        path.file_name().unwrap_or_default().to_string_lossy()
    ));
    {
        use std::io::Write;
        let mut f = File::create(&tmp).map_err(|e| io(&tmp, "cannot create", e))?;
        f.write_all(bytes)
            .map_err(|e| io(&tmp, "cannot write", e))?;
        f.sync_all().map_err(|e| io(&tmp, "cannot sync", e))?;
    }
    fs::rename(&tmp, path).map_err(|e| io(path, "cannot rename into place", e))?;
    sync_dir(dir)
}

/// Writes `DIR/manifest.json` atomically.
fn write_manifest(dir: &Path, manifest: &Manifest) -> Result<(), StoreError> {
    let text = serde_json::to_string_pretty(manifest).expect("manifest serializes");
    write_atomic(&dir.join("manifest.json"), text.as_bytes())
}

/// Reads `DIR/manifest.json`, if there is one.
pub(crate) fn read_manifest(dir: &Path) -> Result<Option<Manifest>, StoreError> {
    let p = dir.join("manifest.json");
    match fs::read_to_string(&p) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| StoreError::new(&p, format!("not a gearsweep manifest: {e}"))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io(&p, "cannot read", e)),
    }
}

/// Whether `dir` holds nothing but what an interrupted start of a gearsweep run leaves
/// before its manifest exists: empty `jobs/` and `sidebands/`, lock files, temporary files.
/// (A missing directory counts as empty.)
fn is_empty_dir(dir: &Path) -> Result<bool, StoreError> {
    let rd = match fs::read_dir(dir) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(true),
        Err(e) => return Err(io(dir, "cannot read directory", e)),
    };
    for entry in rd {
        let entry = entry.map_err(|e| io(dir, "cannot read directory", e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        let ours = match name.as_str() {
            "jobs" | "sidebands" | "signals" => {
                path.is_dir()
                    && fs::read_dir(&path)
                        .map_err(|e| io(&path, "cannot read directory", e))?
                        .next()
                        .is_none()
            }
            n => {
                (n.starts_with(LOCK_PREFIX) || (n.starts_with('.') && n.ends_with(".tmp")))
                    && path.is_file()
            }
        };
        if !ours {
            return Ok(false);
        }
    }
    Ok(true)
}

/// Opens a lock file for reading and writing (NFS emulates `flock` with byte-range locks,
/// which need a descriptor open for writing).
fn open_lock_file(path: &Path, create: bool) -> std::io::Result<File> {
    fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(create)
        .truncate(false)
        .open(path)
}

/// Whether a process holds the lock file at `path` now. Only `WouldBlock` means held: a file
/// system without locks is an error, not a running shard.
pub(crate) fn lock_held(path: &Path) -> Result<bool, StoreError> {
    let f = match open_lock_file(path, false) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(io(path, "cannot open", e)),
    };
    match f.try_lock() {
        Ok(()) => Ok(false),
        Err(std::fs::TryLockError::WouldBlock) => Ok(true),
        Err(std::fs::TryLockError::Error(e)) => Err(io(
            path,
            "cannot lock (does this file system support locks?)",
            e,
        )),
    }
}

/// Files of a table directory whose names start with `prefix` and end with `suffix`.
pub(crate) fn files(dir: &Path, prefix: &str, suffix: &str) -> Result<Vec<PathBuf>, StoreError> {
    let mut out = Vec::new();
    let rd = match fs::read_dir(dir) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
        Err(e) => return Err(io(dir, "cannot read directory", e)),
    };
    for entry in rd {
        let entry = entry.map_err(|e| io(dir, "cannot read directory", e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(prefix) && name.ends_with(suffix) {
            out.push(entry.path());
        }
    }
    out.sort();
    Ok(out)
}

/// The committed jobs parts of shard `k` of `n` (sorted).
pub(crate) fn jobs_parts(dir: &Path, k: u64, n: u64) -> Result<Vec<PathBuf>, StoreError> {
    files(&dir.join("jobs"), &shard_prefix(k, n), ".parquet")
}

/// Reads the `job_id` column of a jobs part, checking its spec hash.
pub(crate) fn read_job_ids(path: &Path, spec_hash: &str) -> Result<Vec<u64>, StoreError> {
    let file = File::open(path).map_err(|e| io(path, "cannot open", e))?;
    let builder =
        ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| StoreError::new(path, e))?;
    let kv = builder.metadata().file_metadata().key_value_metadata();
    let hash = kv
        .and_then(|kv| kv.iter().find(|k| k.key == KEY_SPEC_HASH))
        .and_then(|k| k.value.clone());
    if hash.as_deref() != Some(spec_hash) {
        return Err(StoreError::new(
            path,
            format!(
                "part of another sweep (spec hash {}, expected {spec_hash})",
                hash.unwrap_or_default()
            ),
        ));
    }
    let mask = ProjectionMask::columns(builder.parquet_schema(), [super::columns::JOB_ID.name]);
    let reader = builder
        .with_projection(mask)
        .build()
        .map_err(|e| StoreError::new(path, e))?;
    let mut ids = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| StoreError::new(path, e))?;
        let col = batch
            .column(0)
            .as_any()
            .downcast_ref::<arrow_array::UInt64Array>()
            .ok_or_else(|| StoreError::new(path, "job_id is not uint64"))?;
        ids.extend(col.values().iter().copied());
    }
    Ok(ids)
}

fn seq_of(path: &Path, prefix: &str) -> Option<u64> {
    let name = path.file_name()?.to_string_lossy().into_owned();
    name.strip_prefix(prefix)?
        .strip_suffix(".parquet")?
        .parse()
        .ok()
}

/// Opens `dir` for shard `k` of `n` of the sweep described by `manifest`.
///
/// Order: an exclusive lock on the directory itself where the file system offers one
/// (shards of one array may start at the same moment in a new directory; flock of the
/// directory's descriptor creates no file in a directory that turns out to be foreign), the
/// refusals (foreign directory, another sweep, another shard count), the manifest, this
/// shard's lock, `--overwrite` removals; then the directory lock is released and this
/// shard's leftovers are cleaned and its finished jobs read. Without a directory lock (some
/// network file systems) simultaneous starts still work: a directory holding only what a
/// start leaves before its manifest (empty table directories, lock and temporary files)
/// counts as empty, and every shard writes the same manifest atomically.
///
/// `--overwrite` on a dataset of the same sharded sweep replaces this shard's results only
/// (the other shards may be running or done); on any other dataset it removes the dataset's
/// files, refusing while any shard of it is running.
///
/// `schemas` are the Arrow schemas this run writes, by table. A dataset continued (any mode
/// but `--overwrite`: a resume, or another shard of a sharded sweep) is refused, before
/// anything is written or removed, when the first committed part of one of those tables has
/// another schema ([`Refusal::TableSchema`]; [`schema_difference`]): a gearsweep of the same
/// format version that adds columns would otherwise leave parts of two schemas in one
/// directory. One footer read per table.
pub fn open(
    dir: &Path,
    manifest: &Manifest,
    k: u64,
    mode: OpenMode,
    schemas: &[(&str, SchemaRef)],
) -> Result<Opened, DatasetError> {
    let n = manifest.shards;
    let shown = dir.display();
    fs::create_dir_all(dir).map_err(|e| io(dir, "cannot create", e))?;
    let dir_lock = File::open(dir).ok().filter(|d| d.lock().is_ok());
    let existing = read_manifest(dir).map_err(|e| {
        DatasetError::from(Refusal::NotADataset {
            dir: shown.to_string(),
            reason: e.to_string(),
        })
    })?;
    let same_sweep = existing
        .as_ref()
        .is_some_and(|m| m.spec_hash == manifest.spec_hash && m.shards == n);
    match (&existing, mode) {
        (None, _) => {
            if !is_empty_dir(dir)? {
                return Err(Refusal::NotEmpty {
                    dir: shown.to_string(),
                }
                .into());
            }
        }
        (Some(_), OpenMode::Overwrite) => {}
        (Some(m), _) if m.format_version != manifest.format_version => {
            return Err(Refusal::FormatVersion {
                dir: shown.to_string(),
                found: m.format_version,
                this: manifest.format_version,
            }
            .into());
        }
        (Some(m), _) if m.spec_hash != manifest.spec_hash => {
            return Err(Refusal::OtherSweep {
                dir: shown.to_string(),
                name: m.name.clone(),
                hash: m.spec_hash.clone(),
                this_hash: manifest.spec_hash.clone(),
            }
            .into());
        }
        (Some(m), _) if m.shards != n => {
            return Err(Refusal::ShardCount {
                dir: shown.to_string(),
                started: m.shards,
                this: n,
            }
            .into());
        }
        (Some(_), _) => {}
    }
    if existing.is_some() && mode != OpenMode::Overwrite {
        for (table, schema) in schemas {
            let Some(part) = first_committed_part(dir, table)? else {
                continue;
            };
            if let Some(difference) = schema_difference(&part_schema(&part)?, schema) {
                return Err(Refusal::TableSchema {
                    dir: shown.to_string(),
                    table: table.to_string(),
                    difference,
                }
                .into());
            }
        }
    }
    // The manifest before anything else: a start killed after this point leaves a dataset
    // that every later run recognises.
    let replace_all = mode == OpenMode::Overwrite && existing.is_some() && !(same_sweep && n > 1);
    if existing.is_none() {
        write_manifest(dir, manifest)?;
    }
    fs::create_dir_all(dir.join("jobs")).map_err(|e| io(dir, "cannot create", e))?;
    fs::create_dir_all(dir.join("sidebands")).map_err(|e| io(dir, "cannot create", e))?;

    let lock_path = dir.join(lock_name(k, n));
    let lock = open_lock_file(&lock_path, true).map_err(|e| io(&lock_path, "cannot create", e))?;
    // A few tries: `gearsweep status` probes each lock for an instant.
    let mut tries = 0;
    loop {
        match lock.try_lock() {
            Ok(()) => break,
            Err(std::fs::TryLockError::WouldBlock) if tries < 10 => {
                tries += 1;
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(DatasetError::Locked {
                    dir: shown.to_string(),
                    shard: Some((k, n)),
                    lock: lock_path.display().to_string(),
                    overwriting: false,
                });
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(io(
                    &lock_path,
                    "cannot lock (does this file system support locks?)",
                    e,
                )
                .into());
            }
        }
    }
    let prefix = shard_prefix(k, n);
    if mode == OpenMode::Overwrite && existing.is_some() {
        if !replace_all {
            for sub in ["jobs", "sidebands", "signals"] {
                for f in files(&dir.join(sub), &prefix, ".parquet")? {
                    fs::remove_file(&f).map_err(|e| io(&f, "cannot remove", e))?;
                }
            }
        } else {
            if let Some(busy) = running_shard(dir, &lock_path)? {
                return Err(DatasetError::Locked {
                    dir: shown.to_string(),
                    shard: None,
                    lock: busy.display().to_string(),
                    overwriting: true,
                });
            }
            for sub in ["jobs", "sidebands"] {
                let p = dir.join(sub);
                fs::remove_dir_all(&p).map_err(|e| io(&p, "cannot remove", e))?;
                fs::create_dir_all(&p).map_err(|e| io(&p, "cannot create", e))?;
            }
            let p = dir.join("signals");
            if p.is_dir() {
                fs::remove_dir_all(&p).map_err(|e| io(&p, "cannot remove", e))?;
            }
            write_manifest(dir, manifest)?;
        }
    }
    drop(dir_lock);

    // Leftovers of killed runs of this shard.
    for sub in ["jobs", "sidebands", "signals"] {
        for tmp in files(&dir.join(sub), &format!(".{prefix}"), ".tmp")? {
            fs::remove_file(&tmp).map_err(|e| io(&tmp, "cannot remove", e))?;
        }
    }
    let jobs = jobs_parts(dir, k, n)?;
    let job_names: Vec<_> = jobs
        .iter()
        .filter_map(|p| p.file_name().map(|s| s.to_owned()))
        .collect();
    for table in DATA_TABLES {
        for sb in files(&dir.join(table), &prefix, ".parquet")? {
            if !job_names
                .iter()
                .any(|j| Some(j.as_os_str()) == sb.file_name())
            {
                fs::remove_file(&sb).map_err(|e| io(&sb, "cannot remove uncommitted part", e))?;
            }
        }
    }
    let mut done = DoneSet::new(manifest.job_count);
    let mut next_seq = 0;
    for p in &jobs {
        if mode == OpenMode::Fresh {
            return Err(Refusal::AlreadyHolds {
                dir: shown.to_string(),
                k,
                n,
            }
            .into());
        }
        for id in read_job_ids(p, &manifest.spec_hash)? {
            done.insert(id);
        }
        if let Some(s) = seq_of(p, &prefix) {
            next_seq = next_seq.max(s + 1);
        }
    }
    Ok(Opened {
        dir: dir.to_path_buf(),
        done,
        next_seq,
        _lock: lock,
    })
}

/// The first committed part of `table` (of any shard), by name: any `jobs` part; a part of
/// another table whose jobs twin exists (one without is a killed run's leftover, removed by
/// its shard's next start).
pub(crate) fn first_committed_part(dir: &Path, table: &str) -> Result<Option<PathBuf>, StoreError> {
    let parts = files(&dir.join(table), "part-", ".parquet")?;
    if table == "jobs" {
        return Ok(parts.into_iter().next());
    }
    let jobs = dir.join("jobs");
    Ok(parts
        .into_iter()
        .find(|p| p.file_name().is_some_and(|n| jobs.join(n).is_file())))
}

/// The Arrow schema of a part, from its footer (the schema its writer embedded).
pub(crate) fn part_schema(path: &Path) -> Result<Schema, StoreError> {
    let file = File::open(path).map_err(|e| io(path, "cannot open", e))?;
    let builder =
        ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| StoreError::new(path, e))?;
    Ok(builder.schema().as_ref().clone())
}

/// The first difference between the schema of a dataset's part (`found`) and the one this
/// run writes (`this`), in words; `None` when their fields have the same names, types
/// (nested field names included) and nullability in the same order. Metadata is ignored.
pub fn schema_difference(found: &Schema, this: &Schema) -> Option<String> {
    for f in this.fields() {
        let Ok(g) = found.field_with_name(f.name()) else {
            return Some(format!("an older gearsweep: no column {}", f.name()));
        };
        if bare(g.data_type()) != bare(f.data_type()) {
            return Some(format!(
                "column {} is {} there, {} in this gearsweep",
                f.name(),
                g.data_type(),
                f.data_type()
            ));
        }
        if g.is_nullable() != f.is_nullable() {
            let say = |n: bool| if n { "nullable" } else { "not nullable" };
            return Some(format!(
                "column {} is {} there, {} in this gearsweep",
                f.name(),
                say(g.is_nullable()),
                say(f.is_nullable())
            ));
        }
    }
    if let Some(g) = found
        .fields()
        .iter()
        .find(|g| this.field_with_name(g.name()).is_err())
    {
        return Some(format!(
            "column {}, which this gearsweep does not write",
            g.name()
        ));
    }
    let names = |s: &Schema| {
        s.fields()
            .iter()
            .map(|f| f.name().clone())
            .collect::<Vec<_>>()
    };
    if names(found) != names(this) {
        return Some("the same columns in another order".into());
    }
    None
}

/// A data type with the metadata of its nested fields removed.
fn bare(t: &DataType) -> DataType {
    let field = |f: &Field| Field::new(f.name(), bare(f.data_type()), f.is_nullable());
    match t {
        DataType::List(f) => DataType::List(field(f).into()),
        DataType::LargeList(f) => DataType::LargeList(field(f).into()),
        DataType::FixedSizeList(f, n) => DataType::FixedSizeList(field(f).into(), *n),
        DataType::Struct(fs) => DataType::Struct(fs.iter().map(|f| field(f)).collect()),
        DataType::Map(f, sorted) => DataType::Map(field(f).into(), *sorted),
        DataType::Dictionary(k, v) => DataType::Dictionary(k.clone(), Box::new(bare(v))),
        other => other.clone(),
    }
}

/// The lock file of a shard that a process other than ours (`own`) holds, if any.
pub(crate) fn running_shard(dir: &Path, own: &Path) -> Result<Option<PathBuf>, StoreError> {
    let rd = fs::read_dir(dir).map_err(|e| io(dir, "cannot read directory", e))?;
    for entry in rd {
        let path = entry
            .map_err(|e| io(dir, "cannot read directory", e))?
            .path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        if path == own || !name.is_some_and(|n| n.starts_with(LOCK_PREFIX)) {
            continue;
        }
        if lock_held(&path)? {
            return Ok(Some(path));
        }
    }
    Ok(None)
}

/// UTC time now in RFC 3339 (seconds).
pub(crate) fn now_rfc3339() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil from days (H. Hinnant).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_file_names_carry_the_shard_in_five_digits() {
        assert_eq!(shard_prefix(3, 12), "part-00003of00012-");
        assert_eq!(part_name(3, 12, 7), "part-00003of00012-000007");
        assert_eq!(lock_name(0, 1), ".lock-00000of00001");
        assert!(lock_name(4, 5).starts_with(LOCK_PREFIX));
    }
}
