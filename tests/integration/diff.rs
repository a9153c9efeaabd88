//! `gearsweep diff A B`: agreement of equal runs, and every kind of difference counted.
//! (Parts roll over per chunk of 256 jobs once `part_rows` is reached: 600 jobs make 3.)

use crate::common;

use common::parquet::row_count;
use common::{dataset, fresh_dir, gearsweep};
use gearsweep::store::diff::{diff, DiffOptions};
use gearsweep::store::read::{committed_parts, read_table};

const SPEC: &str = "name = \"d\"\nbase = \"feki2017-case1\"\ndesign = \"grid\"\n\
[[axis]]\nparam = \"input_speed_hz\"\nrange = { from = 5.0, to = 10.0, steps = 300 }\n\
[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 153]\n\
[gearbox]\nassembly = \"warn\"\n\
[output]\npart_rows = 1000\n";

#[test]
fn equal_runs_agree_and_the_command_exits_0() {
    let d = fresh_dir("diff", "equal");
    let a = dataset(&d, "a", SPEC, &["--threads", "1"]);
    let b = dataset(&d, "b", SPEC, &["--threads", "2", "--shard", "0/1"]);
    let r = diff(&a, &b, &DiffOptions::default()).unwrap();
    assert!(r.agree(), "{r:?}");
    assert_eq!(r.jobs_compared, 600);
    assert!(r.lines_compared > 1000);
    let o = gearsweep(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("AGREE"));
}

#[test]
fn lost_parts_are_removed_jobs_and_lines() {
    let d = fresh_dir("diff", "lost");
    let a = dataset(&d, "a", SPEC, &[]);
    let b = dataset(&d, "b", SPEC, &[]);
    // drop one committed part pair of B (the jobs part is the commit record)
    let jobs = committed_parts(&b, "jobs").unwrap();
    let lines = committed_parts(&b, "sidebands").unwrap();
    assert!(jobs.len() >= 2, "the spec makes several parts");
    let (lost_jobs, lost_lines) = (row_count(&jobs[1]), row_count(&lines[1]));
    std::fs::remove_file(&jobs[1]).unwrap();
    let r = diff(&a, &b, &DiffOptions::default()).unwrap();
    assert!(!r.agree());
    assert_eq!(r.jobs_removed as usize, lost_jobs);
    assert_eq!(r.lines_removed as usize, lost_lines);
    assert_eq!(
        (r.jobs_added, r.lines_added, r.jobs_changed, r.lines_changed),
        (0, 0, 0, 0)
    );
    // the same in many passes over ranges of job ids
    let many = DiffOptions {
        lines_per_pass: 2000,
        ..DiffOptions::default()
    };
    let rm = diff(&a, &b, &many).unwrap();
    assert!(rm.passes > 10, "{}", rm.passes);
    assert_eq!(
        (
            rm.jobs_removed,
            rm.lines_removed,
            rm.jobs_compared,
            rm.lines_compared
        ),
        (
            r.jobs_removed,
            r.lines_removed,
            r.jobs_compared,
            r.lines_compared
        )
    );
    // and the other way round they are added
    let r = diff(&b, &a, &DiffOptions::default()).unwrap();
    assert_eq!(r.jobs_added as usize, lost_jobs);
    assert_eq!(r.lines_added as usize, lost_lines);
    let o = gearsweep(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("DIFFER") && text.contains(&format!("{lost_jobs} removed")));
}

#[test]
fn changed_physics_is_reported_and_tolerances_decide() {
    let d = fresh_dir("diff", "changed");
    // The window of width Tc/N zeroes q = +-2N, +-3N (N = 3, Q = 6) exactly: such lines are
    // written only with keep_cancelled, at amplitude 0.
    let windowed = |dir: &std::path::Path| {
        read_table(dir, "sidebands", &["q", "amplitude"], |r| {
            r[0].as_f64()
                .is_some_and(|q| q.abs() >= 6.0 && q % 3.0 == 0.0)
        })
        .unwrap()
        .rows
    };
    let plain = dataset(&d, "plain", SPEC, &[]);
    assert!(windowed(&plain).is_empty());
    let all = SPEC.replace("[output]\n", "[output]\nkeep_cancelled = true\n");
    let a = dataset(&d, "a", &all, &[]);
    let zeroed = windowed(&a);
    assert!(!zeroed.is_empty());
    assert!(zeroed.iter().all(|r| r[1].as_f64() == Some(0.0)));
    // a wider sensor window changes every amplitude but no job column or frequency
    let wider = all.replace(
        "[gearbox]\n",
        "[gearbox]\nstage1.window_factor = 1.02\nstage2.window_factor = 1.02\n",
    );
    let b = dataset(&d, "b", &wider, &[]);
    let r = diff(&a, &b, &DiffOptions::default()).unwrap();
    assert!(!r.agree());
    assert_eq!(r.jobs_changed, 0, "{:?}", r.largest);
    assert!(r.lines_changed > 100);
    assert_eq!((r.lines_added, r.lines_removed), (0, 0));
    assert!(r
        .largest
        .iter()
        .all(|x| x.place.contains("amplitude") || x.place.contains("phase")));
    assert!(r.largest.windows(2).all(|w| w[0].score >= w[1].score));
    // the relative change of a window factor of 1.02 is a few percent on the strong lines
    // (10 % tolerates it); lines the window had at zero appear below 1 % of the strongest
    let loose = DiffOptions {
        rtol: 0.1,
        floor: 0.01,
        phase_tol: 4.0,
        ..DiffOptions::default()
    };
    let r = diff(&a, &b, &loose).unwrap();
    assert!(r.agree(), "{:?}", r.largest);
    // a changed parameter of the plan: the jobs column differs
    let other = all.replace("values = [150, 153]", "values = [150, 156]");
    let c = dataset(&d, "c", &other, &[]);
    // (Both ring counts miss the planets' centre distance: their warnings differ too.)
    let mut no_warnings = DiffOptions::default();
    no_warnings.ignore.push("warnings".into());
    let r = diff(&a, &c, &no_warnings).unwrap();
    assert_eq!(r.jobs_changed, 300, "{r:?}");
    assert!(r
        .largest
        .iter()
        .any(|x| x.place.contains("stage1_ring_teeth")));
    // bad input
    for args in [
        vec!["diff", a.to_str().unwrap(), d.to_str().unwrap()],
        vec![
            "diff",
            a.to_str().unwrap(),
            c.to_str().unwrap(),
            "--rtol",
            "-1",
        ],
    ] {
        let o = gearsweep(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}

/// Rewrites a dataset as format version 1 wrote it: the `sidebands` parts without `r`, and
/// version 1 in every footer and in the manifest.
fn as_format_1(dir: &std::path::Path) {
    use arrow_array::RecordBatch;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    use parquet::arrow::ArrowWriter;
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    for table in ["jobs", "sidebands"] {
        for part in committed_parts(dir, table).unwrap() {
            let b = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&part).unwrap())
                .unwrap();
            let mut meta: Vec<KeyValue> = b
                .metadata()
                .file_metadata()
                .key_value_metadata()
                .cloned()
                .unwrap_or_default();
            for kv in &mut meta {
                if kv.key == "gearsweep.format_version" {
                    kv.value = Some("1".into());
                }
            }
            let batches: Vec<RecordBatch> = b.build().unwrap().map(|x| x.unwrap()).collect();
            let batches: Vec<RecordBatch> = batches
                .into_iter()
                .map(|x| match x.schema().index_of("r") {
                    Ok(i) => {
                        let mut x = x;
                        x.remove_column(i);
                        x
                    }
                    Err(_) => x,
                })
                .collect();
            let props = WriterProperties::builder()
                .set_key_value_metadata(Some(meta))
                .build();
            let schema = batches[0].schema();
            let mut w =
                ArrowWriter::try_new(std::fs::File::create(&part).unwrap(), schema, Some(props))
                    .unwrap();
            for x in &batches {
                w.write(x).unwrap();
            }
            w.close().unwrap();
        }
    }
    let m = dir.join("manifest.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    v["format_version"] = 1.into();
    std::fs::write(&m, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

/// Format version 2 added `r`: a version-1 dataset still reads (`status`, `diff`, figures)
/// with `r = 0`, agrees with the same sweep written today, and is refused for resuming with
/// the reason.
#[test]
fn a_format_1_dataset_reads_as_fault_free_lines_and_is_not_resumed() {
    let d = fresh_dir("diff", "format1");
    let spec = "name = \"f\"\nbase = \"feki2017-case2\"\ndesign = \"grid\"\n\
[[axis]]\nparam = \"stage1.ring_teeth\"\nvalues = [150, 151, 152]\n";
    let old = dataset(&d, "old", spec, &[]);
    let new = dataset(&d, "new", spec, &[]);
    as_format_1(&old);
    let cols = gearsweep::store::read::column_names(&old, "sidebands").unwrap();
    assert!(!cols.contains(&"r".to_string()), "{cols:?}");
    let r = diff(&old, &new, &DiffOptions::default()).unwrap();
    assert!(r.agree(), "{r:?}");
    assert!(r.lines_compared > 50, "{r:?}");
    let t = read_table(&old, "sidebands", &["job_id", "r"], |_| true).unwrap();
    assert!(!t.rows.is_empty());
    assert!(t
        .rows
        .iter()
        .all(|row| row[1] == gearsweep::store::read::Value::Int(0)));
    let o = gearsweep(&["status", old.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let png = d.join("old.png");
    let o = gearsweep(&[
        "plot",
        "spectrum",
        "--dataset",
        old.to_str().unwrap(),
        "--job",
        "2", // Zr = 152: the one design of the three that mounts
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let file = d.join("old.toml");
    let o = gearsweep(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        old.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = common::stderr(&o);
    assert!(
        e.contains("format version 1") && e.lines().count() == 1,
        "{e}"
    );
}
