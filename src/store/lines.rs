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
use super::read::{committed_parts, projected_reader, Source, LINE_COLUMNS};
use crate::models::ModelKind;
use crate::spectrum::Line;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type, UInt16Type, UInt64Type, UInt8Type};
use arrow_array::{Array, ArrayRef, Int32Array, RecordBatch, UInt16Array, UInt8Array};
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
    /// The sensor (0 with one).
    pub sensor: u8,
    /// Which value of the row is read.
    pub value: LineValue,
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
            && l.sensor == self.sensor
            && (l.stage, l.k, l.q, l.l, l.r) == (self.stage, self.k, self.q, self.l, self.r)
    }
}

crate::choice! {
    /// Which value of a line's row a dataset command reads.
    pub enum LineValue {
        /// What the sensor reads at the line's frequency (`sensor_amplitude`): every term
        /// there summed, both stages and every label.
        Sensor = "sensor",
        /// The line's own contribution (`amplitude`): its origin alone.
        Contribution = "contribution",
    }
}

impl LineValue {
    /// The value of `line`.
    pub fn of(self, line: &Line) -> f64 {
        match self {
            LineValue::Sensor => line.sensor_amplitude,
            LineValue::Contribution => line.amplitude,
        }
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
            // An older part lacks the optional columns (`r` before format 2: fault-free
            // lines; the sensor columns before format 3: one sensor, each row alone).
            let rows = batch.num_rows();
            let constants: Vec<ArrayRef> = at
                .iter()
                .zip(LINE_COLUMNS)
                .map(|(s, name)| -> ArrayRef {
                    let v = match s {
                        Source::Constant(v) => *v,
                        Source::Column(_) => 0,
                    };
                    match name {
                        n if n == sb::SENSOR.name => {
                            Arc::new(UInt8Array::from(vec![v as u8; rows]))
                        }
                        n if n == sb::SHARED.name => {
                            Arc::new(UInt16Array::from(vec![v as u16; rows]))
                        }
                        _ => Arc::new(Int32Array::from(vec![v as i32; rows])),
                    }
                })
                .collect();
            let col = |i: usize| at[i].index().map_or(&constants[i], |a| batch.column(a));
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
                .chain(12..14)
                .map(|i| col(i).as_primitive_opt::<Float64Type>())
                .collect::<Option<_>>()
                .ok_or_else(|| bad("freq_hz, amplitude, phase_rad, phasing, sensor_amplitude, sensor_phase_rad"))?;
            let sensor = col(11)
                .as_primitive_opt::<UInt8Type>()
                .ok_or_else(|| bad(sb::SENSOR.name))?;
            let shared = col(14)
                .as_primitive_opt::<UInt16Type>()
                .ok_or_else(|| bad(sb::SHARED.name))?;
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
                        sensor: sensor.value(r),
                        sensor_amplitude: floats[4].value(r),
                        sensor_phase_rad: floats[5].value(r),
                        shared: shared.value(r),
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
        if row.model != key.model || row.line.sensor != key.sensor {
            return;
        }
        let v = key.value.of(&row.line);
        let top = out.strongest.entry(row.job_id).or_insert(0.0);
        *top = top.max(v);
        if key.matches(row) && out.amplitude.insert(row.job_id, v).is_some() && twice.is_none() {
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

/// The orders a dataset holds for one model and stage, from its manifest's output range
/// (`[output]` of the resolved spec): `k = 1..=harmonics`, `q = -sidebands..=sidebands`,
/// `l = -intermod..=intermod` where the stage has other-stage orders (stage 1 of two; stage 2
/// of two in the lumped model, which carries the stage-1 orders through the shaft), with the
/// cross-stage lines `k = 0`, `l = 1..=intermod` there, and `l = 0` elsewhere, and
/// `r = -faults..=faults` on a stage with a tooth fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StoredRange {
    /// Stages of the dataset's gearbox.
    pub stages: u8,
    /// Largest `k`.
    pub harmonics: i64,
    /// Largest `|q|`.
    pub sidebands: i64,
    /// Largest `|l|` of the stage and model (0: the stage has no other-stage orders).
    pub intermod: i64,
    /// Largest `|r|` of a faulty stage (`None` in a dataset that does not record it).
    pub faults: Option<i64>,
}

impl StoredRange {
    /// The range of `model`'s stage-`stage` lines in the dataset of `m`; `Err` names a stage
    /// the gearbox does not have (`--stage S: ...`). `Ok(None)` when the manifest records no
    /// output range (the orders cannot be checked).
    pub fn of(
        m: &super::dataset::Manifest,
        dir: &Path,
        model: ModelKind,
        stage: u8,
    ) -> Result<Option<StoredRange>, String> {
        let r = &m.spec_resolved;
        let stages: u8 = if r["base_gearbox"].get("stage2").is_some() {
            2
        } else {
            1
        };
        if stage == 0 || stage > stages {
            return Err(format!(
                "--stage {stage}: the gearbox of {} has {stages} stage(s) (--stage 1..{stages})",
                dir.display()
            ));
        }
        let out = &r["output"];
        let get = |key: &str| out.get(key).and_then(|v| v.as_i64());
        let (Some(harmonics), Some(sidebands), Some(intermod)) =
            (get("harmonics"), get("sidebands"), get("intermod"))
        else {
            return Ok(None);
        };
        let has_l = stages == 2 && (stage == 1 || model == ModelKind::Lumped);
        Ok(Some(StoredRange {
            stages,
            harmonics,
            sidebands,
            intermod: if has_l { intermod } else { 0 },
            faults: get("faults"),
        }))
    }

    /// Whether the fault-free line `(k, q, l)` is within the range (a cross-stage line
    /// `(0, q, l)` with `l = 1..=intermod` included).
    pub fn holds(&self, (k, q, l): (i32, i32, i32)) -> bool {
        let (k, q, l) = (i64::from(k), i64::from(q), i64::from(l));
        let kl = (1..=self.harmonics).contains(&k) && l.abs() <= self.intermod
            || k == 0 && (1..=self.intermod).contains(&l);
        kl && q.abs() <= self.sidebands
    }

    /// The range as a message shows it: `k = 1..3, q = -6..6, l = -3..3 (and k = 0 with l =
    /// 1..3), r = -6..6`.
    pub fn describe(&self) -> String {
        let sym = |n: i64| {
            if n == 0 {
                "0".to_string()
            } else {
                format!("-{n}..{n}")
            }
        };
        let mut s = format!(
            "k = 1..{}, q = {}, l = {}",
            self.harmonics,
            sym(self.sidebands),
            sym(self.intermod)
        );
        if self.intermod > 0 {
            s.push_str(&format!(" (and k = 0 with l = 1..{})", self.intermod));
        }
        if let Some(f) = self.faults {
            s.push_str(&format!(
                ", r = {} on a stage with a tooth fault (--line reads r = 0)",
                sym(f)
            ));
        }
        s
    }
}

/// Refuses a `--line` the dataset in `dir` cannot hold: a stage its gearbox does not have, or
/// orders outside its output range for the model and stage ([`StoredRange`]). Such a line has
/// no row in any job, and reading it as cancelled everywhere would answer with zeros. The
/// message is one line naming the flag, the dataset and the range.
pub fn check_line(
    m: &super::dataset::Manifest,
    dir: &Path,
    model: ModelKind,
    stage: u8,
    line: (i32, i32, i32),
) -> Result<(), String> {
    let Some(range) = StoredRange::of(m, dir, model, stage)? else {
        return Ok(());
    };
    if range.holds(line) {
        return Ok(());
    }
    let (k, q, l) = line;
    Err(format!(
        "--line {k},{q},{l}: outside the output range of {}: stage {stage} (of {}) of the {model} model holds {}",
        dir.display(),
        range.stages,
        range.describe()
    ))
}
