//! The executor: jobs on a rayon pool, each finished unit written in order by whichever
//! worker finds the writer free.
//!
//! Pending job ids (this shard's, minus the finished ones when resuming) are cut into units of
//! consecutive ids; one long-lived task per pool thread takes units in turn, each worker
//! owning its buffers; units are written in unit order, at most a few ahead of the one being
//! written (permits), so memory is flat in the job count and the rows are the same for any
//! thread count. There is no writer thread: the worker that finishes the next unit in order
//! writes it (and any later ones already finished) while the others go on computing, and a
//! sync thread that only waits on the disk makes the finished part pairs durable. A run with
//! `--threads N` keeps N cores busy and no more (a Slurm task given N CPUs gets the N it asked
//! for, with no writer thread competing for them).
//!
//! Fast sweeps (no lumped model) encode in the workers: a unit is one row group of each table
//! (about `row_group_rows` sideband rows at most, from the output range's line count), run in
//! sub-chunks of at most [`CHUNK_ROWS`] rows that are encoded as they come
//! ([`crate::store::encode`]), and the writer only appends the finished row groups. Encoding
//! is then spread over every core. Lumped sweeps (slow jobs) hand over one job's batches at
//! a time and the writer encodes them into its row groups.

use super::commit::{Commits, Committer, Piece, Semaphore, Work};
use super::job::{self, JobContext, Workspace};
use super::plan::{Plan, Shard};
use super::progress::{Progress, ProgressMode};
use super::spec::Spec;
use crate::store::dataset::{self, DatasetError, Manifest, OpenMode};
use crate::store::error::batch_error;
use crate::store::schema::JobsLayout;
use crate::store::share::{UnitEncoders, UnitSink};
use crate::store::sidebands::{DeferredBlock, SidebandColumns};
use crate::store::signals::signals_schema;
use crate::store::writer::{Chunk, EncodedChunk, Writer, WriterConfig, WriterStats};
use crate::store::StoreError;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOptions {
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// Fresh, resume or overwrite.
    pub mode: OpenMode,
    /// The slice of the plan to run.
    pub shard: Shard,
    /// Progress reporting.
    pub progress: ProgressMode,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Jobs of this shard.
    pub shard_jobs: u64,
    /// Jobs found finished when the run started.
    pub already_done: u64,
    /// What this run wrote.
    pub written: WriterStats,
    /// Wall time.
    pub elapsed: Duration,
    /// Peak resident memory of the process, bytes (Linux).
    pub peak_rss_bytes: Option<u64>,
    /// Why this run's failed and infeasible jobs were so, by kind, most frequent first.
    pub reasons: Vec<super::job::ReasonCount>,
    /// SIGINT or SIGTERM stopped the run before every job of the shard had a row
    /// ([`super::interrupt`]): the finished jobs are committed, the others left for `--resume`.
    pub interrupted: bool,
    /// Jobs of this run whose signals alias a line they wrote (sweeps with `[output] signals`
    /// whose rate is below twice the job's highest line; each such row has a warning).
    pub aliased: u64,
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The output directory cannot be used.
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    /// Writing failed; committed parts are intact and the run can be resumed.
    #[error("{0} (committed parts are intact: fix the cause and resume the run)")]
    Store(#[from] StoreError),
    /// The thread pool could not start.
    #[error("cannot start {0}")]
    Pool(String),
}

/// Jobs per chunk at most: about 10 ms of work for the phenomenological model.
pub const CHUNK_JOBS: usize = 256;

/// Sideband rows per chunk at most (with the chunks in flight this bounds the memory: about
/// `4 threads x 80 000` rows of ~60 bytes ahead of the writer, whatever the output range).
pub const CHUNK_ROWS: usize = 80_000;

/// Jobs per chunk for a sweep: [`CHUNK_JOBS`], fewer when the output range makes many lines
/// per job (at most [`CHUNK_ROWS`] rows per chunk, counting every line of two stages and every
/// model), one for lumped sweeps (10-40 ms a job by harmonic balance, about a second by
/// Newmark: the writer encodes their few rows as they come, and parts commit often).
pub fn chunk_jobs(spec: &Spec) -> usize {
    if spec.models.contains(&super::spec::ModelKind::Lumped) {
        return 1;
    }
    let rows = spec.lines_per_job().max(1) * spec.models.len().max(1);
    let jobs = (CHUNK_ROWS / rows).clamp(1, CHUNK_JOBS);
    match &spec.output.signals {
        // At most CHUNK_SIGNAL_VALUES samples (both channels, every model) a chunk.
        Some(g) => {
            let per_job = 2 * g.samples * spec.models.len().max(1);
            jobs.min((CHUNK_SIGNAL_VALUES / per_job).max(1))
        }
        None => jobs,
    }
}

/// Signal samples per chunk at most (8 MB), for sweeps with `[output] signals`; a chunk
/// holds one job at least.
pub const CHUNK_SIGNAL_VALUES: usize = 1 << 20;

/// Jobs per unit of a sweep whose workers encode (no lumped model): one row group of about
/// `row_group_rows` sideband rows at most, no more than a part's `part_rows` (a part commits
/// after whole units) and no more than [`UNIT_ROWS`]; at least one chunk.
///
/// The rows a job writes are estimated by [`lines_written`] (cancelled lines are not written:
/// 4 to 14 times fewer than the output range's lines on the bench sweeps, so units sized by
/// the range alone made row groups that much smaller than meant, each with a page per column
/// and a ZSTD context per page in arrow-rs). Should jobs write more lines than the estimate,
/// a unit still holds at most [`UNIT_SPREAD`] times its bound when every line of the range
/// is written.
pub fn unit_jobs(spec: &Spec, plan: &Plan) -> usize {
    let models = spec.models.len().max(1);
    let full = spec.lines_per_job().max(1) * models;
    let written = lines_written(spec, plan).clamp(1, spec.lines_per_job().max(1)) * models;
    let unit_rows = spec
        .output
        .row_group_rows
        .min(spec.output.part_rows)
        .min(UNIT_ROWS as u64) as usize;
    let cap = (UNIT_SPREAD * unit_rows / full).max(1);
    (unit_rows / written).min(cap).max(chunk_jobs(spec))
}

/// Jobs per unit for `pending` jobs in units of at most `most`: as many units as `most`
/// needs, of equal size but for a remainder of fewer jobs than there are units. The
/// remainder unit has a job count of its own, so it is encoded in full (no unit shares its
/// columns) while the other workers wait at the end of the run: a few jobs instead of up to
/// a whole unit. A function of the spec and the pending jobs, like every unit boundary.
pub fn balanced_units(pending: u64, most: usize) -> usize {
    let most = most.max(1) as u64;
    if pending <= most {
        return most as usize;
    }
    (pending / pending.div_ceil(most)).max(1) as usize
}

/// Jobs of the plan [`lines_written`] looks at, evenly spaced.
pub const ESTIMATE_JOBS: u64 = 32;

/// The most phenomenological lines a job writes (the cancelled ones left out unless
/// `keep_cancelled`), over [`ESTIMATE_JOBS`] jobs evenly spaced through the plan (jobs that
/// do not build are passed over): a function of the spec, so units are the same for any
/// thread count and on resume. [`Spec::lines_per_job`] when the jobs may have tooth faults
/// (fault orders are lines that depend on the fault) or none of them builds.
pub fn lines_written(spec: &Spec, plan: &Plan) -> usize {
    if spec.may_have_faults() {
        return spec.lines_per_job();
    }
    let ctx = JobContext::new(spec, plan);
    let n = plan.len();
    let picks = ESTIMATE_JOBS.min(n);
    let mut lines = Vec::new();
    let mut most = None;
    for i in 0..picks {
        let id = (i as u128 * n as u128 / picks as u128) as u64;
        // As a job would (a panic is that job's failure, not the run's).
        let count = crate::panics::catch_in_job(|| {
            job::design(&ctx, id).ok().map(|d| {
                lines.clear();
                crate::phenomenological::Model::new(&d, &spec.output.range)
                    .spectrum_into(spec.output.keep_cancelled, &mut lines);
                lines.len()
            })
        });
        if let Ok(Some(c)) = count {
            most = Some(most.unwrap_or(0).max(c));
        }
    }
    most.unwrap_or_else(|| spec.lines_per_job())
}

/// How many times its row bound a unit may hold when its jobs write every line of the
/// output range while the base design writes fewer ([`unit_jobs`]).
pub const UNIT_SPREAD: usize = 8;

/// Sideband rows per worker-encoded unit at most: an open row group holds its encoded pages
/// in memory until it is finished (about 8 bytes a row for incompressible floats), so this
/// bounds the memory per worker (peak RSS 71 MiB for the geometry bench sweep on 2 threads,
/// 141 MiB with 1 M-row units, for the same bytes on disk).
pub const UNIT_ROWS: usize = crate::store::share::MAX_SHARED_ROWS;

/// Whether a sweep's workers encode their own row groups (no lumped model: fast jobs; no
/// signals, whose third table the writer encodes).
pub fn encode_in_workers(spec: &Spec) -> bool {
    !spec.models.contains(&super::spec::ModelKind::Lumped) && spec.output.signals.is_none()
}

/// Rows per row group of the `signals` table: about [`CHUNK_SIGNAL_VALUES`] samples.
pub fn signal_row_group_rows(samples: usize) -> usize {
    (CHUNK_SIGNAL_VALUES / (2 * samples.max(1))).max(1)
}

/// Peak resident set size of this process (`VmHWM`), bytes.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The manifest of a spec's dataset.
pub fn manifest(spec: &Spec, plan: &Plan, shards: u64) -> Manifest {
    Manifest {
        format_version: crate::store::FORMAT_VERSION,
        gearsweep_version: env!("CARGO_PKG_VERSION").to_string(),
        name: spec.name.clone(),
        spec_hash: spec.hash(),
        spec_file: spec.file.display().to_string(),
        spec_text: spec.text.clone(),
        spec_resolved: spec.resolved_json(),
        job_count: plan.len(),
        shards,
        created: dataset::now_rfc3339(),
    }
}

/// The `jobs` layout of a spec.
pub fn jobs_layout(spec: &Spec) -> JobsLayout {
    let params = spec.axes.iter().map(|a| (a.column(), a.kind)).collect();
    let stages = spec.base_gearbox.stages().count();
    let drawn = match &spec.tolerances {
        None => Vec::new(),
        Some(t) => t
            .entries
            .iter()
            .zip(super::job::tolerance_axes(spec))
            .filter(|(_, axis)| axis.is_none())
            .map(|(e, _)| (e.resolved.column(), e.kind))
            .collect(),
    };
    JobsLayout::with_tolerances(
        params,
        stages,
        spec.models.contains(&super::spec::ModelKind::Lumped),
        drawn,
        spec.tolerances.is_some(),
    )
}

/// Runs a unit of consecutive jobs in chunks of `chunk` ids, each encoded into the unit's row
/// groups as it comes.
///
/// A sweep that varies only what the phenomenological lines do not read (mesh stiffness,
/// load) writes the same sideband rows for every job but the job id. A unit whose jobs all
/// wrote one line block ([`Workspace::last_block`]) is spliced and its columns but `job_id`
/// kept ([`crate::store::share::SharedUnit`]); a later unit of as many jobs that all
/// wrote the same block encodes its `job_id` column only and shares the kept bytes of the
/// others. Since units are the same consecutive id ranges for any thread count and encoding
/// is deterministic, the parts are byte for byte those of encoding every unit in full (a
/// test checks it): this is work that depends only on the geometry done once per geometry.
fn run_unit(
    ctx: &JobContext<'_>,
    layout: &JobsLayout,
    ws: &mut Workspace,
    ids: &[u64],
    chunk: usize,
    enc: &UnitEncoders,
) -> Result<EncodedChunk, StoreError> {
    let mut sink = UnitSink::begin(enc, ws.unit_cache.as_ref(), ids.len())?;
    for part in ids.chunks(chunk.max(1)) {
        let c = run_chunk(ctx, layout, ws, part, sink.deferring())?;
        sink.rows(&c.jobs, c.sidebands, c.statuses, c.block)?;
    }
    let (chunk, keep) = sink.finish(ws.unit_cache.as_ref(), || ws.current_block())?;
    if keep.is_some() {
        ws.unit_cache = keep;
    }
    Ok(chunk)
}

/// A chunk of jobs run: its `jobs` batch, its sideband rows (still in columns: they may be
/// deferred), its `signals` batch, and the line block every job of the chunk wrote
/// ([`Workspace::last_block`]), if they all wrote the same.
struct RanChunk {
    jobs: arrow_array::RecordBatch,
    sidebands: SidebandColumns,
    signals: Option<arrow_array::RecordBatch>,
    statuses: [u64; 3],
    block: Option<u64>,
}

impl RanChunk {
    /// The chunk as record batches, for the writer to encode.
    fn into_chunk(self) -> Result<Chunk, StoreError> {
        Chunk::from_rows(self.jobs, self.sidebands, self.signals, self.statuses)
    }
}

/// Runs a chunk of jobs; with `defer`, the rows of jobs that wrote that block are held as
/// job ids ([`SidebandColumns::deferring`]).
fn run_chunk(
    ctx: &JobContext<'_>,
    layout: &JobsLayout,
    ws: &mut Workspace,
    ids: &[u64],
    defer: Option<&DeferredBlock>,
) -> Result<RanChunk, StoreError> {
    // Sized by the previous chunk's rows: no reallocation (and copy) as the columns grow.
    let mut sb = match defer {
        Some(d) => SidebandColumns::deferring(ids.len(), d.clone()),
        None => SidebandColumns::with_capacity(ws.rows_hint),
    };
    let mut rows = Vec::with_capacity(ids.len());
    let mut statuses = [0u64; 3];
    let mut block: Option<Option<u64>> = None;
    for &id in ids {
        let row = job::run(ctx, id, ws, &mut sb);
        statuses[row.status.key() as usize] += 1;
        rows.push(row);
        let b = *block.get_or_insert(ws.last_block);
        if b != ws.last_block {
            block = Some(None);
        }
    }
    ws.rows_hint = sb.len();
    Ok(RanChunk {
        jobs: layout.batch(&rows).map_err(batch_error)?,
        sidebands: sb,
        signals: match ctx.signals {
            Some(_) => Some(
                ws.signals
                    .take_batch(
                        &signals_schema(
                            ctx.stages,
                            &layout.params,
                            ctx.signals.is_some_and(|g| g.float32),
                        ),
                        &layout.params,
                    )
                    .map_err(batch_error)?,
            ),
            None => None,
        },
        statuses,
        block: block.flatten(),
    })
}

/// Runs (this shard of) a sweep into `out`.
pub fn run(spec: &Spec, out: &Path, opts: &RunOptions) -> Result<Summary, RunError> {
    let start = Instant::now();
    let plan = Plan::new(spec);
    let shard = opts.shard;
    let manifest = manifest(spec, &plan, shard.count);
    let layout = jobs_layout(spec);
    let signals = spec.output.signals.map(|g| {
        (
            signals_schema(layout.stages, &layout.params, g.float32),
            signal_row_group_rows(g.samples),
        )
    });
    // The schemas this run writes: a resumed dataset's parts must have them.
    let mut schemas = vec![
        ("jobs", layout.schema().clone()),
        ("sidebands", crate::store::sidebands::sidebands_schema()),
    ];
    if let Some((s, _)) = &signals {
        schemas.push(("signals", s.clone()));
    }
    let opened = dataset::open(out, &manifest, shard.index, opts.mode, &schemas)?;
    if spec.output.signals.is_some() {
        let dir = opened.dir.join("signals");
        std::fs::create_dir_all(&dir)
            .map_err(|e| StoreError::new(&dir, format!("cannot create: {e}")))?;
    }
    let shard_jobs = shard.len(plan.len());
    let already_done = opened.done.len();
    let ctx = JobContext::new(spec, &plan);

    let threads = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("gearsweep-worker-{i}"))
        .build()
        .map_err(|e| RunError::Pool(format!("{threads} worker threads: {e}")))?;

    let mut writer = Writer::new(WriterConfig {
        dir: opened.dir.clone(),
        shard: (shard.index, shard.count),
        first_seq: opened.next_seq,
        jobs_schema: layout.schema().clone(),
        spec_hash: manifest.spec_hash.clone(),
        part_rows: spec.output.part_rows,
        part_age: Duration::from_secs_f64(spec.output.commit_every_s.min(1e9)),
        row_group_rows: spec.output.row_group_rows as usize,
        signals,
    });
    let pending_total = shard_jobs - already_done;
    let progress = Progress::new(opts.progress, pending_total);
    let encoders = if encode_in_workers(spec) {
        Some(writer.encoders()?)
    } else {
        None
    };
    writer.sync_in_background()?;
    let chunk_jobs = chunk_jobs(spec);
    let unit_jobs = if encoders.is_some() {
        balanced_units(pending_total, unit_jobs(spec, &plan))
    } else {
        chunk_jobs
    };
    // Units computed ahead of the one being written: enough that no worker waits for a
    // permit while another writes, few enough for flat memory. Encoded units are whole row
    // groups (several MB each for incompressible floats), and chunks with signals hold up to
    // CHUNK_SIGNAL_VALUES samples (8 MB; one job's at least, at most
    // MAX_SWEEP_SIGNAL_VALUES): two ahead of the workers for those, more for small chunks.
    let max_in_flight = if encoders.is_some() || spec.output.signals.is_some() {
        threads + 2
    } else {
        threads * 4
    };

    let done = &opened.done;
    let pending = shard.indices(plan.len()).filter(|id| !done.contains(*id));
    let work = std::sync::Mutex::new(Work {
        pending: Box::new(pending),
        next_seq: 0,
        stop: false,
    });
    let permits = Semaphore::new(max_in_flight);
    let commits = Commits {
        ready: std::sync::Mutex::new(BTreeMap::new()),
        writing: std::sync::Mutex::new(Committer {
            writer,
            progress,
            next: 0,
            failure: None,
        }),
    };
    // One long-lived task per pool thread takes units of consecutive ids until none are
    // left, and offers each finished unit to be written; the worker that finds the writer
    // free writes every unit that is next in order ([`Commits::offer`]), the others go on
    // computing. No thread but the workers takes a core (part pairs are made durable by a
    // sync thread that waits on the disk), so `--threads N` keeps N cores busy and no more,
    // and parts hold the same rows for any thread count. Waiting for a permit sleeps.
    pool.in_place_scope(|s| {
        for _ in 0..threads {
            let (work, permits, commits, ctx, layout, encoders) =
                (&work, &permits, &commits, &ctx, &layout, &encoders);
            s.spawn(move |_| {
                let mut ws = Workspace::default();
                loop {
                    permits.acquire();
                    let (seq, ids) = {
                        let mut w = work.lock().unwrap_or_else(|e| e.into_inner());
                        // A signal stops the scheduling; units taken finish and are written.
                        let ids: Vec<u64> = if w.stop || super::interrupt::requested() {
                            Vec::new()
                        } else {
                            w.pending.by_ref().take(unit_jobs).collect()
                        };
                        if ids.is_empty() {
                            permits.release();
                            return;
                        }
                        w.next_seq += 1;
                        (w.next_seq - 1, ids)
                    };
                    let r = match encoders {
                        Some(enc) => run_unit(ctx, layout, &mut ws, &ids, chunk_jobs, enc)
                            .map(Piece::Encoded),
                        None => run_chunk(ctx, layout, &mut ws, &ids, None)
                            .and_then(RanChunk::into_chunk)
                            .map(Piece::Raw),
                    };
                    commits.offer(seq, ids.len(), r, work, permits);
                }
            });
        }
    });
    let committer = commits
        .writing
        .into_inner()
        .unwrap_or_else(|e| e.into_inner());
    committer.progress.finish();
    if let Some(e) = committer.failure {
        // What is committed stays; the parts being written are removed (the writer drops).
        return Err(e.into());
    }
    let stats = committer.writer.finish()?;
    let interrupted = super::interrupt::requested() && already_done + stats.jobs < shard_jobs;
    Ok(Summary {
        interrupted,
        aliased: ctx.aliased.load(std::sync::atomic::Ordering::Relaxed),
        shard_jobs,
        already_done,
        written: stats,
        elapsed: start.elapsed(),
        peak_rss_bytes: peak_rss_bytes(),
        reasons: ctx.reasons.lock().map(|r| r.sorted()).unwrap_or_default(),
    })
}
