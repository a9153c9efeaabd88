//! The `signals` table carries the swept parameters' columns, named and typed as the `jobs`
//! table's axis columns, with each job's values: a loader needs no join.

use crate::common::parquet::read_batches;
use crate::common::{fresh_dir, run_sweep, stderr};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type, UInt64Type};
use arrow_array::RecordBatch;
use std::collections::BTreeMap;

/// Per job id: (input_speed_hz, stage1_ring_teeth) of a table's rows.
fn values(batches: &[RecordBatch]) -> Vec<(u64, f64, i64)> {
    let mut v = Vec::new();
    for b in batches {
        let id = b
            .column_by_name("job_id")
            .unwrap()
            .as_primitive::<UInt64Type>();
        let speed = b
            .column_by_name("input_speed_hz")
            .expect("input_speed_hz column")
            .as_primitive::<Float64Type>();
        let teeth = b
            .column_by_name("stage1_ring_teeth")
            .expect("stage1_ring_teeth column")
            .as_primitive::<Int64Type>();
        for i in 0..b.num_rows() {
            v.push((id.value(i), speed.value(i), teeth.value(i)));
        }
    }
    v
}

#[test]
fn signals_rows_carry_the_swept_parameters_of_their_job() {
    let dir = fresh_dir("signals-columns", "params");
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "base = \"feki2017-case1\"\n\
         [gearbox]\nassembly = \"warn\"\n\
         [[axis]]\nparam = \"input_speed_hz\"\nvalues = [6.0, 7.5, 9.0]\n\
         [[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 153]\n\
         [output]\nsignals = { rate = 4000, seconds = 0.05 }\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = run_sweep(file.to_str().unwrap(), &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let jobs: BTreeMap<u64, (f64, i64)> = values(&read_batches(&out.join("jobs")))
        .into_iter()
        .map(|(id, s, t)| (id, (s, t)))
        .collect();
    assert_eq!(jobs.len(), 6);
    let signals = read_batches(&out.join("signals"));
    let rows = values(&signals);
    assert_eq!(rows.len(), 6, "one row per ok job");
    for (id, s, t) in rows {
        assert_eq!(jobs[&id], (s, t), "job {id}");
    }
    // Every speed and tooth count of the grid appears.
    let speeds: std::collections::BTreeSet<u64> = jobs.values().map(|v| v.0.to_bits()).collect();
    assert_eq!(speeds.len(), 3);
    // The columns sit where the jobs table has its axis columns: after the head columns.
    let names: Vec<String> = signals[0]
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    let at = names.iter().position(|n| n == "input_speed_hz").unwrap();
    assert_eq!(names[at + 1], "stage1_ring_teeth", "{names:?}");
    assert_eq!(names[at - 1], "noise_snr_db", "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The sensor and tachometer samples of a table, per job id, as f64 (Float64 or Float32
/// lists).
fn samples(batches: &[RecordBatch]) -> BTreeMap<u64, (Vec<f64>, Vec<f64>, bool)> {
    use arrow_array::types::Float32Type;
    let mut m = BTreeMap::new();
    for b in batches {
        let id = b
            .column_by_name("job_id")
            .unwrap()
            .as_primitive::<UInt64Type>();
        let list = |name: &str, i: usize| -> (Vec<f64>, bool) {
            let l = b.column_by_name(name).unwrap().as_list::<i32>().value(i);
            match l.data_type() {
                arrow_schema::DataType::Float32 => (
                    l.as_primitive::<Float32Type>()
                        .values()
                        .iter()
                        .map(|x| f64::from(*x))
                        .collect(),
                    true,
                ),
                _ => (l.as_primitive::<Float64Type>().values().to_vec(), false),
            }
        };
        for i in 0..b.num_rows() {
            let (s, f32s) = list("sensor", i);
            let (t, f32t) = list("tach", i);
            assert_eq!(f32s, f32t);
            m.insert(id.value(i), (s, t, f32s));
        }
    }
    m
}

/// `signals.dtype = "float32"`: Float32 lists whose values are the float64 run's rounded to
/// f32; a dtype that is neither is a one-line error naming the field and value.
#[test]
fn float32_signals_are_the_float64_ones_rounded() {
    let dir = fresh_dir("signals-columns", "float32");
    let spec = |dtype: &str| {
        format!(
            "base = \"feki2017-case1\"\n[[axis]]\nparam = \"input_speed_hz\"\nvalues = [6.0, 8.0]\n\
             [output]\nsignals = {{ rate = 4000, seconds = 0.05, noise_snr_db = 10{dtype} }}\n"
        )
    };
    let run = |name: &str, text: &str| {
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = dir.join(name);
        let o = run_sweep(file.to_str().unwrap(), &out, &[]);
        (o, out)
    };
    let (o, wide) = run("f64", &spec(""));
    assert!(o.status.success(), "{}", stderr(&o));
    let (o, narrow) = run("f32", &spec(", dtype = \"float32\""));
    assert!(o.status.success(), "{}", stderr(&o));
    let a = samples(&read_batches(&wide.join("signals")));
    let b = samples(&read_batches(&narrow.join("signals")));
    assert_eq!(a.len(), 2);
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (id, (s64, t64, f32a)) in &a {
        let (s32, t32, f32b) = &b[id];
        assert!(!f32a && *f32b, "job {id}: float64 then float32 lists");
        assert_eq!(s64.len(), s32.len());
        for (x, y) in s64.iter().zip(s32).chain(t64.iter().zip(t32)) {
            assert_eq!(*x as f32 as f64, *y, "job {id}");
        }
    }
    let (o, bad) = run("bad", &spec(", dtype = \"int8\""));
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.toml") && err.contains("output.signals.dtype = \"int8\""),
        "{err}"
    );
    assert!(!bad.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// A sweep with `[output] signals` that commits a part per job (lumped jobs run one a chunk,
/// and every chunk's part is old enough to commit): four jobs, four part triples.
const PART_PER_JOB: &str = "base = \"feki2017-case1\"\n\
     models = [\"phenomenological\", \"lumped\"]\n\
     [gearbox]\nassembly = \"warn\"\n\
     [[axis]]\nparam = \"input_speed_hz\"\nvalues = [7.166, 7.5]\n\
     [[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 153]\n\
     [output]\ncommit_every_s = 1e-6\nsignals = { rate = 2000, seconds = 0.1 }\n";

/// Runs [`PART_PER_JOB`] into `dir/out`; returns (spec file, dataset directory).
fn part_per_job_dataset(dir: &std::path::Path) -> (String, std::path::PathBuf) {
    let file = dir.join("s.toml");
    std::fs::write(&file, PART_PER_JOB).unwrap();
    let out = dir.join("out");
    let o = run_sweep(file.to_str().unwrap(), &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let parts = crate::common::parquet::parts(&out.join("jobs"));
    assert!(parts.len() >= 2, "a part per job: {parts:?}");
    (file.to_str().unwrap().to_string(), out)
}

/// Rewrites a part without column `drop` (as a gearsweep that did not write it would have),
/// keeping its footer's key-value metadata.
fn rewrite_without(part: &std::path::Path, drop: &str) {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::arrow::ArrowWriter;
    use parquet::file::properties::WriterProperties;
    let builder =
        ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(part).unwrap()).unwrap();
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .filter(|kv| kv.key != "ARROW:schema")
        .collect();
    let at = builder.schema().index_of(drop).unwrap();
    let batches: Vec<RecordBatch> = builder
        .build()
        .unwrap()
        .map(|b| {
            let mut b = b.unwrap();
            b.remove_column(at);
            b
        })
        .collect();
    let props = WriterProperties::builder()
        .set_key_value_metadata(Some(kv))
        .build();
    let mut w = ArrowWriter::try_new(
        std::fs::File::create(part).unwrap(),
        batches[0].schema(),
        Some(props),
    )
    .unwrap();
    for b in &batches {
        w.write(b).unwrap();
    }
    w.close().unwrap();
    let back = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(part).unwrap())
        .unwrap()
        .schema()
        .clone();
    assert!(back.index_of(drop).is_err(), "{drop} dropped");
}

/// Every file under a directory with its bytes.
fn snapshot(dir: &std::path::Path) -> BTreeMap<std::path::PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p.clone());
                out.insert(p, Vec::new());
            } else {
                let bytes = std::fs::read(&p).unwrap();
                out.insert(p, bytes);
            }
        }
    }
    out
}

/// A dataset whose signals parts lack a column this gearsweep writes (as one started by a
/// gearsweep from before the parameter columns) is not resumed into parts of two schemas:
/// exit 2, one line naming the directory, the table and the missing column, and not a byte
/// of the directory changed (not even the orphan parts a resume would remove). `--overwrite`
/// then starts it again with one schema.
#[test]
fn resume_refuses_signals_parts_of_another_schema_and_changes_nothing() {
    let dir = fresh_dir("signals-columns", "resume-schema");
    let (spec, out) = part_per_job_dataset(&dir);
    let signals = crate::common::parquet::parts(&out.join("signals"));
    rewrite_without(&signals[0], "stage1_ring_teeth");
    // Work to do: the last job's commit record lost (its sidebands and signals parts are
    // orphans that a resume would remove).
    let jobs = crate::common::parquet::parts(&out.join("jobs"));
    std::fs::remove_file(jobs.last().unwrap()).unwrap();
    let before = snapshot(&out);
    let o = run_sweep(&spec, &out, &["--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains(&format!(
            "{}: its signals parts were written with another signals schema \
             (an older gearsweep: no column stage1_ring_teeth); resume it with the gearsweep \
             that started it, or run with --overwrite",
            out.display()
        )),
        "{err}"
    );
    assert!(
        snapshot(&out) == before,
        "the refused resume changed the directory"
    );
    // Without --quiet too (the progress line must not start before the refusal).
    let o = crate::common::gearsweep(&["run", &spec, "--out", out.to_str().unwrap(), "--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(snapshot(&out) == before);
    // --overwrite starts again: every signals row has the column.
    let o = run_sweep(&spec, &out, &["--overwrite"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = values(&read_batches(&out.join("signals")));
    assert_eq!(rows.len(), 8, "two models of four jobs");
    std::fs::remove_dir_all(&dir).ok();
}

/// The check is one for every table: a jobs part without a column is refused the same way,
/// naming the jobs table.
#[test]
fn resume_refuses_jobs_parts_of_another_schema() {
    let dir = fresh_dir("signals-columns", "resume-jobs-schema");
    let (spec, out) = part_per_job_dataset(&dir);
    let jobs = crate::common::parquet::parts(&out.join("jobs"));
    rewrite_without(&jobs[0], "stage1_ring_teeth");
    std::fs::remove_file(jobs.last().unwrap()).unwrap();
    let before = snapshot(&out);
    let o = run_sweep(&spec, &out, &["--resume"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("its jobs parts were written with another jobs schema")
            && err.contains("no column stage1_ring_teeth")
            && err.contains("--overwrite"),
        "{err}"
    );
    assert!(snapshot(&out) == before);
    std::fs::remove_dir_all(&dir).ok();
}

/// An ordinary resume of a dataset this gearsweep wrote passes the schema check on every
/// table and runs the missing job: each (job, model) row once, the parameter columns right.
#[test]
fn resume_of_an_untouched_signals_dataset_runs_the_missing_job() {
    let dir = fresh_dir("signals-columns", "resume-untouched");
    let (spec, out) = part_per_job_dataset(&dir);
    let jobs = crate::common::parquet::parts(&out.join("jobs"));
    std::fs::remove_file(jobs.last().unwrap()).unwrap();
    let o = run_sweep(&spec, &out, &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let grid: BTreeMap<u64, (f64, i64)> = values(&read_batches(&out.join("jobs")))
        .into_iter()
        .map(|(id, s, t)| (id, (s, t)))
        .collect();
    assert_eq!(grid.len(), 4);
    let mut rows = values(&read_batches(&out.join("signals")));
    rows.sort_by_key(|r| r.0);
    assert_eq!(rows.len(), 8, "two models of four jobs, each once");
    for (id, s, t) in rows {
        assert_eq!(grid[&id], (s, t), "job {id}");
    }
    // Resuming the finished dataset again is fine too.
    let o = run_sweep(&spec, &out, &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}
