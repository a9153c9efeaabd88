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
