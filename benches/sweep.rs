//! End-to-end sweep throughput against the bare Parquet writer (issue 3's target: the sweep
//! reaches at least 70% of the rows/s of the writer alone writing the same batches).
//!
//! `cargo bench --bench sweep [-- JOBS THREADS]` (default 300000 jobs, 2 threads) runs
//! `sweeps/bench-300k.toml` (with JOBS samples) end to end into a temporary directory, then
//! writes batches of the same sweep with the bare writer until as many rows are written, and
//! prints jobs/s, rows/s, the ratio and the peak RSS of the end-to-end run. Peak RSS flatness
//! in the job count is checked by scripts/bench-sweep.sh (one process per job count).

use gearsweep::store::dataset::OpenMode;
use gearsweep::store::schema::sidebands_schema;
use gearsweep::store::writer::{Chunk, Writer, WriterConfig};
use gearsweep::sweep::executor::{jobs_layout, peak_rss_bytes, CHUNK_JOBS};
use gearsweep::sweep::job::{self, JobContext, Workspace};
use gearsweep::sweep::progress::ProgressMode;
use gearsweep::sweep::{Plan, RunOptions, Shard, Spec};
use std::path::Path;
use std::time::{Duration, Instant};

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let jobs: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(300_000);
    let threads: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(2);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("sweeps/bench-300k.toml"))
        .unwrap()
        .replace("samples = 300000", &format!("samples = {jobs}"));
    let spec = Spec::parse(&root.join("sweeps/bench.toml"), &text).unwrap();
    let tmp = std::env::temp_dir().join(format!("gearsweep-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);

    // End to end.
    let opts = RunOptions {
        threads: Some(threads),
        mode: OpenMode::Fresh,
        shard: Shard::default(),
        progress: ProgressMode::Quiet,
    };
    let s = gearsweep::sweep::run(&spec, &tmp.join("e2e"), &opts).unwrap();
    let e2e_s = s.elapsed.as_secs_f64();
    let rows = s.written.rows;
    let rss = peak_rss_bytes().unwrap_or(0);

    // Bare writer: the first 16 chunks of the same sweep, written over and over.
    let plan = Plan::new(&spec);
    let ctx = JobContext::new(&spec, &plan);
    let layout = jobs_layout(&spec);
    let mut ws = Workspace::default();
    let chunks: Vec<Chunk> = (0..16u64)
        .map(|c| {
            let mut sb = gearsweep::store::schema::SidebandColumns::default();
            let ids = (c * CHUNK_JOBS as u64)..((c + 1) * CHUNK_JOBS as u64).min(jobs);
            let rows: Vec<_> = ids.map(|id| job::run(&ctx, id, &mut ws, &mut sb)).collect();
            Chunk {
                jobs: layout.batch(&rows).unwrap(),
                sidebands: sb.take_batch(&sidebands_schema()).unwrap(),
                statuses: [rows.len() as u64, 0, 0],
            }
        })
        .collect();
    let dir = tmp.join("bare");
    std::fs::create_dir_all(dir.join("jobs")).unwrap();
    std::fs::create_dir_all(dir.join("sidebands")).unwrap();
    let mut w = Writer::new(WriterConfig {
        dir: dir.clone(),
        shard: (0, 1),
        first_seq: 0,
        jobs_schema: layout.schema().clone(),
        sidebands_schema: sidebands_schema(),
        spec_hash: spec.hash(),
        part_rows: spec.output.part_rows,
        part_age: Duration::from_secs(3600),
        row_group_rows: spec.output.row_group_rows as usize,
    });
    let t = Instant::now();
    let mut written = 0u64;
    'outer: loop {
        for c in &chunks {
            w.write(c).unwrap();
            written += c.sidebands.num_rows() as u64;
            if written >= rows {
                break 'outer;
            }
        }
    }
    w.finish().unwrap();
    let bare_s = t.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&tmp);

    let e2e_rate = rows as f64 / e2e_s;
    let bare_rate = written as f64 / bare_s;
    println!("sweep end to end: {jobs} jobs on {threads} threads in {e2e_s:.2} s: {:.0} jobs/s, {e2e_rate:.0} rows/s, peak RSS {:.1} MiB", jobs as f64 / e2e_s, rss as f64 / 1048576.0);
    println!("bare writer: {written} rows in {bare_s:.2} s: {bare_rate:.0} rows/s");
    println!(
        "ratio end-to-end / bare writer: {:.2}",
        e2e_rate / bare_rate
    );
}
