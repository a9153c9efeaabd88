//! The writer: the only code that writes parts. It receives finished chunks, either record
//! batches built by the workers ([`Chunk`], encoded here) or row groups the workers encoded
//! themselves ([`EncodedChunk`], only appended here), and rolls part pairs over by size and age.

use super::dataset::{part_name, KEY_FORMAT, KEY_SPEC_HASH};
use super::encode::{EncodedGroup, TableEncoder};
use super::error::StoreError;
use super::part::{sync_dir, writer_properties, FinishedPart, PartWriter};
use super::sidebands::{sidebands_schema, SidebandColumns};
use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use parquet::file::properties::WriterProperties;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The results of a run of consecutive jobs, ready to write.
#[derive(Debug, Clone)]
pub struct Chunk {
    /// `jobs` rows.
    pub jobs: RecordBatch,
    /// `sidebands` rows.
    pub sidebands: RecordBatch,
    /// `signals` rows (sweeps with `[output] signals`).
    pub signals: Option<RecordBatch>,
    /// Jobs by status: ok, failed, infeasible.
    pub statuses: [u64; 3],
}

/// The results of a run of consecutive jobs as finished row groups (one per table), encoded
/// by the worker that ran them ([`Writer::encoders`]).
#[derive(Debug)]
pub struct EncodedChunk {
    /// The `jobs` row group.
    pub jobs: EncodedGroup,
    /// The `sidebands` row group.
    pub sidebands: EncodedGroup,
    /// Jobs by status: ok, failed, infeasible.
    pub statuses: [u64; 3],
}

impl Chunk {
    /// A chunk of rows as record batches, its sideband rows taken from their column buffers.
    pub fn from_rows(
        jobs: RecordBatch,
        mut sidebands: SidebandColumns,
        signals: Option<RecordBatch>,
        statuses: [u64; 3],
    ) -> Result<Chunk, StoreError> {
        Ok(Chunk {
            jobs,
            sidebands: sidebands
                .take_batch(&sidebands_schema())
                .map_err(super::error::batch_error)?,
            signals,
            statuses,
        })
    }
}

/// Settings of the writer.
#[derive(Debug, Clone)]
pub struct WriterConfig {
    /// Dataset directory.
    pub dir: PathBuf,
    /// Shard index and count.
    pub shard: (u64, u64),
    /// First part sequence number.
    pub first_seq: u64,
    /// Schema of `jobs`.
    pub jobs_schema: SchemaRef,
    /// Spec hash (footer metadata).
    pub spec_hash: String,
    /// Commit a part once it holds this many sideband rows...
    pub part_rows: u64,
    /// ... or has been open this long.
    pub part_age: Duration,
    /// Rows per row group.
    pub row_group_rows: usize,
    /// Schema of `signals` and its rows per row group, for sweeps that write it.
    pub signals: Option<(SchemaRef, usize)>,
}

/// A part pair also commits once its `signals` part holds this many samples (both channels):
/// about 128 MB before compression.
pub const PART_SIGNAL_VALUES: u64 = 1 << 24;

/// Totals written.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WriterStats {
    /// Jobs rows.
    pub jobs: u64,
    /// Sideband rows.
    pub rows: u64,
    /// Part pairs committed.
    pub parts: u64,
    /// Jobs by status.
    pub statuses: [u64; 3],
}

struct Open {
    jobs: PartWriter,
    sidebands: PartWriter,
    signals: Option<PartWriter>,
    signal_values: u64,
    since: Instant,
    statuses: [u64; 3],
}

/// Samples in a `signals` batch (both channels).
fn signal_values(batch: &RecordBatch) -> u64 {
    use arrow_array::Array;
    ["sensor", "tach"]
        .iter()
        .filter_map(|c| batch.column_by_name(c))
        .filter_map(|c| {
            c.as_any()
                .downcast_ref::<arrow_array::ListArray>()
                .map(|l| l.values().len() as u64)
        })
        .sum()
}

/// Writes chunks into part pairs.
pub struct Writer {
    cfg: WriterConfig,
    jobs_props: WriterProperties,
    sb_props: WriterProperties,
    sig_props: Option<WriterProperties>,
    seq: u64,
    open: Option<Open>,
    stats: WriterStats,
    syncer: Option<Syncer>,
}

/// A part pair whose bytes are written, to be made durable in commit order: signals and
/// sidebands first, then jobs (the commit record).
struct PendingCommit {
    signals: Option<FinishedPart>,
    sidebands: FinishedPart,
    jobs: FinishedPart,
}

/// Pending commits in flight at most before the committing thread waits for the disk.
const PENDING_COMMITS: usize = 2;

/// The thread that makes finished part pairs durable ([`Writer::sync_in_background`]): it
/// spends its time waiting in `fsync`, not on a core.
struct Syncer {
    tx: Option<SyncSender<PendingCommit>>,
    thread: Option<JoinHandle<()>>,
    /// The first failure; the part pairs after it are removed, not committed.
    failure: Arc<Mutex<Option<StoreError>>>,
}

impl Syncer {
    fn start(dir: PathBuf) -> Result<Syncer, StoreError> {
        let (tx, rx) = sync_channel::<PendingCommit>(PENDING_COMMITS);
        let failure = Arc::new(Mutex::new(None));
        let seen = failure.clone();
        let named = dir.clone();
        let thread = std::thread::Builder::new()
            .name("gearsweep-sync".into())
            .spawn(move || {
                for pending in rx {
                    let failed = seen.lock().map(|f| f.is_some()).unwrap_or(true);
                    if failed {
                        continue; // dropped: its .tmp files are removed
                    }
                    if let Err(e) = make_durable(&dir, pending) {
                        if let Ok(mut f) = seen.lock() {
                            f.get_or_insert(e);
                        }
                    }
                }
            })
            .map_err(|e| StoreError::new(&named, format!("cannot start the sync thread: {e}")))?;
        Ok(Syncer {
            tx: Some(tx),
            thread: Some(thread),
            failure,
        })
    }

    /// The first failure so far, if any.
    fn failed(&self) -> Option<StoreError> {
        match self.failure.lock() {
            Ok(f) => f.as_ref().map(|e| StoreError {
                path: e.path.clone(),
                message: e.message.clone(),
            }),
            Err(_) => Some(StoreError::new(
                Path::new("(sync)"),
                "the sync thread panicked",
            )),
        }
    }

    /// Waits for every pending commit; the first failure, if any.
    fn join(&mut self) -> Result<(), StoreError> {
        self.tx = None;
        if let Some(t) = self.thread.take() {
            if t.join().is_err() {
                return Err(StoreError::new(
                    Path::new("(sync)"),
                    "the sync thread panicked",
                ));
            }
        }
        match self.failed() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl Drop for Syncer {
    fn drop(&mut self) {
        let _ = self.join();
    }
}

/// Makes a part pair durable in commit order, each directory fsynced after its rename.
fn make_durable(dir: &Path, p: PendingCommit) -> Result<(), StoreError> {
    if let Some(s) = p.signals {
        s.durable()?;
        sync_dir(&dir.join("signals"))?;
    }
    p.sidebands.durable()?;
    sync_dir(&dir.join("sidebands"))?;
    p.jobs.durable()?;
    sync_dir(&dir.join("jobs"))
}

impl Writer {
    /// A writer for a dataset opened for one shard.
    pub fn new(cfg: WriterConfig) -> Self {
        let meta = vec![
            (KEY_FORMAT.to_string(), super::FORMAT_VERSION.to_string()),
            (KEY_SPEC_HASH.to_string(), cfg.spec_hash.clone()),
        ];
        let jobs_props = writer_properties(&cfg.jobs_schema, cfg.row_group_rows, &meta);
        let sb_props = writer_properties(&sidebands_schema(), cfg.row_group_rows, &meta);
        let sig_props = cfg
            .signals
            .as_ref()
            .map(|(schema, rows)| writer_properties(schema, *rows, &meta));
        Writer {
            seq: cfg.first_seq,
            cfg,
            jobs_props,
            sb_props,
            sig_props,
            open: None,
            stats: WriterStats::default(),
            syncer: None,
        }
    }

    /// From now on, part pairs are made durable (fsynced and renamed into place, in commit
    /// order) by a thread of their own, so that the thread that writes them goes on with its
    /// work instead of waiting on the disk. [`Writer::finish`] waits for them; a failure is
    /// reported by the next write or commit, or by `finish`.
    pub fn sync_in_background(&mut self) -> Result<(), StoreError> {
        if self.syncer.is_none() {
            self.syncer = Some(Syncer::start(self.cfg.dir.clone())?);
        }
        Ok(())
    }

    /// Encoders of the two tables (`jobs`, `sidebands`) with the parts' own properties, for
    /// workers that encode their row groups themselves.
    pub fn encoders(&self) -> Result<(TableEncoder, TableEncoder), StoreError> {
        Ok((
            TableEncoder::new(&self.cfg.jobs_schema, self.jobs_props.clone())?,
            TableEncoder::new(&sidebands_schema(), self.sb_props.clone())?,
        ))
    }

    /// Appends a chunk; commits the part pair when it is full or old.
    pub fn write(&mut self, chunk: &Chunk) -> Result<(), StoreError> {
        let open = self.open()?;
        if let Some(batch) = &chunk.signals {
            let Some(w) = open.signals.as_mut() else {
                return Err(StoreError::new(
                    &self.cfg.dir.join("signals"),
                    "signals rows for a sweep without [output] signals",
                ));
            };
            w.write(batch)?;
            open.signal_values += signal_values(batch);
        }
        open.sidebands.write(&chunk.sidebands)?;
        open.jobs.write(&chunk.jobs)?;
        self.count(chunk.statuses)
    }

    /// Appends a chunk of row groups encoded elsewhere; commits the part pair when it is full
    /// or old.
    pub fn write_encoded(&mut self, chunk: EncodedChunk) -> Result<(), StoreError> {
        let open = self.open()?;
        open.sidebands.append(chunk.sidebands)?;
        open.jobs.append(chunk.jobs)?;
        self.count(chunk.statuses)
    }

    /// The open part pair (opened if none is).
    fn open(&mut self) -> Result<&mut Open, StoreError> {
        if self.open.is_none() {
            let name = part_name(self.cfg.shard.0, self.cfg.shard.1, self.seq);
            self.open = Some(Open {
                jobs: PartWriter::create(
                    &self.cfg.dir.join("jobs"),
                    &name,
                    &self.cfg.jobs_schema,
                    self.jobs_props.clone(),
                    self.cfg.row_group_rows,
                )?,
                sidebands: PartWriter::create(
                    &self.cfg.dir.join("sidebands"),
                    &name,
                    &sidebands_schema(),
                    self.sb_props.clone(),
                    self.cfg.row_group_rows,
                )?,
                signals: match (&self.cfg.signals, &self.sig_props) {
                    (Some((schema, rows)), Some(props)) => Some(PartWriter::create(
                        &self.cfg.dir.join("signals"),
                        &name,
                        schema,
                        props.clone(),
                        *rows,
                    )?),
                    _ => None,
                },
                signal_values: 0,
                since: Instant::now(),
                statuses: [0; 3],
            });
        }
        Ok(self.open.as_mut().expect("opened above"))
    }

    /// Counts a chunk's jobs; commits the part pair when it is full or old.
    fn count(&mut self, statuses: [u64; 3]) -> Result<(), StoreError> {
        let open = self.open.as_mut().expect("a chunk was written");
        for (a, b) in open.statuses.iter_mut().zip(statuses) {
            *a += b;
        }
        if open.sidebands.rows() >= self.cfg.part_rows
            || open.signal_values >= PART_SIGNAL_VALUES
            || open.since.elapsed() >= self.cfg.part_age
        {
            self.commit()?;
        }
        Ok(())
    }

    /// Commits the open part pair, if any: signals (when written) and sidebands first, then
    /// jobs (the commit record). With [`Writer::sync_in_background`], the pair's bytes are
    /// written here and it is made durable on the sync thread.
    pub fn commit(&mut self) -> Result<(), StoreError> {
        if let Some(e) = self.syncer.as_ref().and_then(Syncer::failed) {
            self.open = None;
            return Err(e);
        }
        let Some(open) = self.open.take() else {
            return Ok(());
        };
        let jobs = open.jobs.rows();
        let rows = open.sidebands.rows();
        let pending = PendingCommit {
            signals: open.signals.map(PartWriter::finish).transpose()?,
            sidebands: open.sidebands.finish()?,
            jobs: open.jobs.finish()?,
        };
        match self.syncer.as_ref().and_then(|s| s.tx.as_ref()) {
            Some(tx) => {
                if tx.send(pending).is_err() {
                    return Err(StoreError::new(&self.cfg.dir, "the sync thread stopped"));
                }
            }
            None => make_durable(&self.cfg.dir, pending)?,
        }
        self.seq += 1;
        self.stats.jobs += jobs;
        self.stats.rows += rows;
        self.stats.parts += 1;
        for (a, b) in self.stats.statuses.iter_mut().zip(open.statuses) {
            *a += b;
        }
        Ok(())
    }

    /// Commits what is open, waits until every part pair is durable, and returns the totals.
    pub fn finish(mut self) -> Result<WriterStats, StoreError> {
        let committed = self.commit();
        let synced = match self.syncer.as_mut() {
            Some(s) => s.join(),
            None => Ok(()),
        };
        committed?;
        synced?;
        Ok(self.stats)
    }

    /// Totals committed so far.
    pub fn stats(&self) -> WriterStats {
        self.stats
    }
}
