//! One line's value in every job of a dataset: the input of `sensitivity` and `summary`.

use crate::models::ModelKind;
use crate::store::columns::jobs;
use crate::store::dataset::{read_manifest, Manifest};
use crate::store::lines::{check_line, line_per_job, LineKey, LineValue};
use crate::store::read::{committed_parts, read_part, Value};
use crate::store::schema::Status;
use std::collections::HashMap;
use std::path::Path;

/// The dB level of a line whose amplitude is zero (cancelled by the phasing, or outside the
/// window): `20 log10(1e-15)`, the rounding level of a line relative to the strongest.
pub const DB_FLOOR: f64 = -300.0;

/// Which line, of which model.
#[derive(Debug, Clone, PartialEq)]
pub struct LineQuery {
    /// The model's name (`phenomenological`, `lumped`); `None`: the dataset's only model.
    pub model: Option<String>,
    /// The stage, 1 or 2.
    pub stage: u8,
    /// Orders `(k, q, l)`.
    pub line: (i32, i32, i32),
    /// The sensor whose rows are read (0 with one).
    pub sensor: u8,
    /// Which value of the rows is read: the sensor's reading (the default) or the line's
    /// own contribution.
    pub value: LineValue,
}

/// A line whose amplitude is at most this fraction of the job's strongest line of the model
/// (-180 dB) is cancelled to rounding and reads as 0. The lumped model writes every line of
/// the range, its cancelled ones with a residue of the solver's tolerance (1e-15 to 1e-12 of
/// the strongest line); so do phenomenological rows kept with `keep_cancelled` (about
/// 1e-16). The bound is the phasing's own zero ([`crate::spectrum::ZERO_PHASING`]).
pub const ROUNDING: f64 = crate::spectrum::ZERO_PHASING;

/// A job's status and its value of the line.
#[derive(Debug, Clone, PartialEq)]
pub struct JobLine {
    /// `ok`, `failed` or `infeasible`.
    pub status: String,
    /// The line's amplitude (0 where the job has no row of it or its row is at most
    /// [`ROUNDING`] of the job's strongest line: a cancelled line).
    pub amplitude: f64,
    /// Its level in dB re the job's strongest line of the model ([`DB_FLOOR`] at zero).
    pub level_db: f64,
}

/// The line in every job, with the dataset's manifest and the model read.
#[derive(Debug, Clone)]
pub struct LineData {
    /// The dataset's manifest.
    pub manifest: Manifest,
    /// The model whose rows were read.
    pub model: String,
    /// Per job id.
    pub jobs: HashMap<u64, JobLine>,
    /// `ok` jobs with a row of the line (cancelled to rounding or not).
    pub rows: usize,
}

impl LineData {
    /// Why the line carries no information over the `ok` jobs, when it does not: it has no
    /// row in any of them, or its amplitude is zero (to rounding, [`ROUNDING`]) in all of
    /// them. `None` when it is non-zero in some job.
    pub fn cancelled_everywhere(&self) -> Option<String> {
        let ok = self
            .jobs
            .values()
            .filter(|j| j.status == Status::Ok.as_str());
        if ok.clone().count() == 0 || ok.clone().any(|j| j.amplitude > 0.0) {
            return None;
        }
        Some(if self.rows == 0 {
            "the line has no row in any ok job: it is cancelled by the planet phasing in every job"
                .into()
        } else {
            "the line's amplitude is zero (to rounding) in every ok job: it is cancelled by the planet phasing in every job".into()
        })
    }
}

/// Why a line could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct DataError(pub String);

/// The models a dataset's spec ran.
pub fn models_of(m: &Manifest) -> Vec<String> {
    m.spec_resolved["models"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

/// Reads the line of `q` in every committed job of `dir`.
pub fn line_data(dir: &Path, q: &LineQuery) -> Result<LineData, DataError> {
    let err = |e: crate::store::StoreError| DataError(e.to_string());
    let manifest = read_manifest(dir).map_err(err)?.ok_or_else(|| {
        DataError(format!(
            "{}: not a gearsweep dataset (no manifest.json)",
            dir.display()
        ))
    })?;
    let models = models_of(&manifest);
    let model = match &q.model {
        Some(m) if models.contains(m) => m.clone(),
        Some(m) => {
            return Err(DataError(format!(
                "--model {m}: the dataset has {}",
                models.join(", ")
            )))
        }
        None if models.len() == 1 => models[0].clone(),
        None => {
            return Err(DataError(format!(
                "the dataset has several models ({}): choose one with --model",
                models.join(", ")
            )))
        }
    };
    let kind = ModelKind::from_name(&model)
        .ok_or_else(|| DataError(format!("the dataset names an unknown model '{model}'")))?;
    check_line(&manifest, dir, kind, q.stage, q.line).map_err(DataError)?;
    let mut jobs: HashMap<u64, JobLine> = HashMap::new();
    for part in committed_parts(dir, "jobs").map_err(err)? {
        read_part(&part, &[jobs::JOB_ID.name, jobs::STATUS.name], |row| {
            if let (Some(id), Value::Str(s)) = (row[0].as_u64(), &row[1]) {
                jobs.insert(
                    id,
                    JobLine {
                        status: s.clone(),
                        amplitude: 0.0,
                        level_db: DB_FLOOR,
                    },
                );
            }
        })
        .map_err(err)?;
    }
    // The fault-free line `(k, q, l)`, `r = 0` (a format-1 part reads as all zeros).
    let (k, qq, l) = q.line;
    let key = LineKey {
        model: kind,
        sensor: q.sensor,
        value: q.value,
        stage: q.stage,
        k,
        q: qq,
        l,
        r: 0,
    };
    let found = line_per_job(dir, &key).map_err(err)?;
    let top = found.strongest;
    let mut rows = 0;
    for (id, a) in &found.amplitude {
        if let Some(j) = jobs.get_mut(id) {
            rows += usize::from(j.status == Status::Ok.as_str());
            let t = top.get(id).copied().unwrap_or(0.0);
            j.amplitude = if *a > ROUNDING * t { *a } else { 0.0 };
        }
    }
    for (id, j) in jobs.iter_mut() {
        let t = top.get(id).copied().unwrap_or(0.0);
        j.level_db = if j.amplitude > 0.0 && t > 0.0 {
            (20.0 * (j.amplitude / t).log10()).max(DB_FLOOR)
        } else {
            DB_FLOOR
        };
    }
    Ok(LineData {
        manifest,
        model,
        jobs,
        rows,
    })
}
