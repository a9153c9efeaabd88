//! The statistics engineers run on a design space: Sobol' sensitivity indices of a `saltelli`
//! dataset ([`sensitivity`]) and distributions of a line per group and parameter value
//! ([`summary`], e.g. over the replicates of a tolerance study).

pub mod data;
pub mod sobol;

use crate::store::columns::{jobs, sidebands};
use crate::store::read::{committed_parts, read_part, Value};
use crate::store::schema::Status;
pub use data::{line_data, DataError, JobLine, LineData, LineQuery, DB_FLOOR};
use serde::Serialize;
use sobol::Indices;
use std::collections::BTreeMap;
use std::path::Path;

/// What a sensitivity analysis reads of a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// The amplitude.
    Amplitude,
    /// The level in dB re the job's strongest line ([`DB_FLOOR`] for a zero amplitude).
    Db,
}

/// One parameter's indices, as `--json` writes them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamIndices {
    /// Parameter path.
    pub param: String,
    /// First-order index.
    #[serde(rename = "S1")]
    pub s1: f64,
    /// Its 95% half-width.
    #[serde(rename = "S1_conf")]
    pub s1_conf: f64,
    /// Total index.
    #[serde(rename = "ST")]
    pub st: f64,
    /// Its 95% half-width.
    #[serde(rename = "ST_conf")]
    pub st_conf: f64,
}

/// The line analysed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LineLabel {
    /// Model.
    pub model: String,
    /// Stage.
    pub stage: u8,
    /// Mesh harmonic.
    pub k: i32,
    /// Carrier sideband.
    pub q: i32,
    /// Other stage's order.
    pub l: i32,
}

/// A sensitivity analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    /// The line.
    pub line: LineLabel,
    /// The metric.
    pub metric: Metric,
    /// Base rows used.
    pub base_rows: usize,
    /// Base rows of the design.
    pub design_base_rows: u64,
    /// Base rows left out, by why (`failed`, `infeasible`, `missing`: a job of the row is
    /// not in the dataset).
    pub left_out: BTreeMap<String, u64>,
    /// Replicates per design point averaged into its output (1 without tolerances).
    pub replicates: u64,
    /// Indices per axis, in axis order (NaN, `null` in JSON, where undefined).
    pub parameters: Vec<ParamIndices>,
    /// Why the indices are undefined, when every one is (the line is cancelled in every job,
    /// or its value is constant over the sample: variance 0); `None` otherwise.
    pub undefined: Option<String>,
}

fn resolved_u64(m: &crate::store::dataset::Manifest, key: &str) -> Option<u64> {
    m.spec_resolved[key].as_u64()
}

/// Sobol' indices of a line over a `saltelli` dataset ([`sobol::indices`]). A job without
/// the line's row counts as amplitude 0 (cancelled); a line cancelled in every job, or with
/// a constant value, has undefined indices ([`Sensitivity::undefined`]), not zero. A base row with a job that is not `ok`
/// (or not in the dataset) is left out whole; with tolerances, a design point's output is the
/// mean of its replicates.
pub fn sensitivity(dir: &Path, q: &LineQuery, metric: Metric) -> Result<Sensitivity, DataError> {
    let data = line_data(dir, q)?;
    let m = &data.manifest;
    let saltelli = crate::sweep::DesignKind::Saltelli.as_str();
    if m.spec_resolved["design"].as_str() != Some(saltelli) {
        return Err(DataError(format!(
            "{}: design is \"{}\"; sensitivity indices need a design = \"{saltelli}\" sweep",
            dir.display(),
            m.spec_resolved["design"].as_str().unwrap_or("?")
        )));
    }
    let params: Vec<String> = m.spec_resolved["axes"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|x| x["param"].as_str().map(str::to_string))
                .collect()
        })
        .unwrap_or_default();
    let d = params.len();
    let n = resolved_u64(m, "samples").unwrap_or(0);
    let reps = m.spec_resolved["tolerances"]["replicates"]
        .as_u64()
        .unwrap_or(1);
    let step = d as u64 + 2;
    let mut y = Vec::new();
    let mut left_out: BTreeMap<String, u64> = BTreeMap::new();
    'rows: for b in 0..n {
        let mut row = Vec::with_capacity(step as usize);
        for slot in 0..step {
            let point = b * step + slot;
            let mut sum = 0.0;
            for r in 0..reps {
                let id = point * reps + r;
                match data.jobs.get(&id) {
                    Some(j) if j.status == Status::Ok.as_str() => {
                        sum += match metric {
                            Metric::Amplitude => j.amplitude,
                            Metric::Db => j.level_db,
                        }
                    }
                    other => {
                        let why = other.map_or("missing".to_string(), |j| j.status.clone());
                        *left_out.entry(why).or_default() += 1;
                        continue 'rows;
                    }
                }
            }
            row.push(sum / reps as f64);
        }
        y.extend(row);
    }
    let base_rows = y.len() / step as usize;
    if base_rows < 2 {
        return Err(DataError(format!(
            "{}: {base_rows} complete base row(s) of {n}; sensitivity needs at least 2 (left out: {left_out:?})",
            dir.display()
        )));
    }
    let seed = resolved_u64(m, "seed").unwrap_or(0);
    let got = sobol::indices(&y, d, sobol::RESAMPLES, seed).expect("whole base rows");
    let undefined = if sobol::is_constant(&y) {
        Some(data.cancelled_everywhere().unwrap_or_else(|| {
            format!(
                "the line's {} is constant over the sample (variance 0)",
                match metric {
                    Metric::Amplitude => sidebands::AMPLITUDE.name,
                    Metric::Db => "level",
                }
            )
        }))
    } else {
        None
    };
    let (k, qq, l) = q.line;
    Ok(Sensitivity {
        line: LineLabel {
            model: data.model.clone(),
            stage: q.stage,
            k,
            q: qq,
            l,
        },
        metric,
        base_rows,
        design_base_rows: n,
        left_out,
        replicates: reps,
        parameters: params
            .into_iter()
            .zip(got)
            .map(|(param, i): (String, Indices)| ParamIndices {
                param,
                s1: i.s1,
                s1_conf: i.s1_conf,
                st: i.st,
                st_conf: i.st_conf,
            })
            .collect(),
        undefined,
    })
}

/// Count, mean and percentiles of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Mean.
    pub mean: f64,
    /// 5th percentile.
    pub p5: f64,
    /// 25th percentile.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75th percentile.
    pub p75: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// The `p`-th percentile of sorted values, interpolated linearly between the closest ranks
/// (numpy's default, `np.percentile(x, p)`).
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * p / 100.0;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(n - 1);
    sorted[lo] + (sorted[hi] - sorted[lo]) * frac
}

impl Stats {
    /// The statistics of `x` (not empty).
    pub fn of(x: &[f64]) -> Stats {
        let mut s = x.to_vec();
        s.sort_by(f64::total_cmp);
        Stats {
            mean: x.iter().sum::<f64>() / x.len() as f64,
            p5: percentile(&s, 5.0),
            p25: percentile(&s, 25.0),
            p50: percentile(&s, 50.0),
            p75: percentile(&s, 75.0),
            p95: percentile(&s, 95.0),
            min: s[0],
            max: s[s.len() - 1],
        }
    }
}

/// One group of jobs of a summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryRow {
    /// What the jobs share: `group` (the stage's group) or a jobs column.
    pub by: String,
    /// Its value.
    pub value: String,
    /// Jobs (`ok` ones).
    pub count: usize,
    /// Amplitude.
    pub amplitude: Stats,
    /// Level in dB re the job's strongest line.
    pub level_db: Stats,
}

/// A summary of a line.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The line.
    pub line: LineLabel,
    /// Jobs that are `ok` (the rest are left out).
    pub ok_jobs: usize,
    /// Jobs not `ok`.
    pub other_jobs: usize,
    /// Per group, then per value of every `--by` column.
    pub rows: Vec<SummaryRow>,
    /// Why the statistics say nothing of the line, when the line is cancelled in every `ok`
    /// job (amplitudes 0, levels at the [`DB_FLOOR`]); `None` otherwise.
    pub note: Option<String>,
}

/// Count, mean, p5, p50 and p95 of a line's amplitude and level per group of the line's stage
/// (`stageS_group`) and per value of each column of `by` (a jobs column or parameter path),
/// over the jobs that match every `--where COLUMN=VALUE` of `filters`
/// ([`crate::store::filter`]).
pub fn summary(
    dir: &Path,
    q: &LineQuery,
    by: &[String],
    filters: &[String],
) -> Result<Summary, DataError> {
    let data = line_data(dir, q)?;
    let group_col = jobs::STAGE_GROUP.for_stage(usize::from(q.stage));
    let mut cols: Vec<String> = vec![jobs::JOB_ID.name.into(), group_col.clone()];
    let parts = committed_parts(dir, "jobs").map_err(|e| DataError(e.to_string()))?;
    let names = match parts.first() {
        Some(_) => {
            crate::store::read::column_names(dir, "jobs").map_err(|e| DataError(e.to_string()))?
        }
        None => Vec::new(),
    };
    let column = |flag: &str, b: &str| {
        let c = b.replace('.', "_");
        if names.contains(&c) {
            Ok(c)
        } else {
            Err(DataError(format!(
                "{flag} {b}: not a jobs column of {} (columns: {})",
                dir.display(),
                names.join(", ")
            )))
        }
    };
    for b in by {
        cols.push(column("--by", b)?);
    }
    let at = cols.len();
    let mut wheres = Vec::new();
    for f in filters {
        let (c, v) = crate::store::filter::split(f).map_err(DataError)?;
        wheres.push(crate::store::filter::Filter {
            column: column("--where", c)?,
            value: v.to_string(),
            given: f.trim().to_string(),
        });
    }
    cols.extend(wheres.iter().map(|f| f.column.clone()));
    let refs: Vec<&str> = cols.iter().map(String::as_str).collect();
    let mut rows = Vec::new();
    for part in &parts {
        read_part(part, &refs, |row| rows.push(row.to_vec()))
            .map_err(|e| DataError(e.to_string()))?;
    }
    let rows = crate::store::filter::apply(rows, &wheres, at, &dir.display().to_string())
        .map_err(DataError)?;
    // (by index, value) -> the jobs' amplitudes and levels.
    let mut groups: BTreeMap<(usize, String), (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    let (mut ok, mut other) = (0, 0);
    for row in &rows {
        let Some(j) = row[0].as_u64().and_then(|id| data.jobs.get(&id)) else {
            continue;
        };
        if j.status != Status::Ok.as_str() {
            other += 1;
            continue;
        }
        ok += 1;
        for (i, v) in row[1..at].iter().enumerate() {
            let key = match v {
                Value::Null => "null".to_string(),
                v => v.display(),
            };
            let e = groups.entry((i, key)).or_default();
            e.0.push(j.amplitude);
            e.1.push(j.level_db);
        }
    }
    let (k, qq, l) = q.line;
    Ok(Summary {
        line: LineLabel {
            model: data.model.clone(),
            stage: q.stage,
            k,
            q: qq,
            l,
        },
        ok_jobs: ok,
        other_jobs: other,
        rows: groups
            .into_iter()
            .map(|((i, value), (a, db))| SummaryRow {
                by: if i == 0 {
                    sidebands::GROUP.name.into()
                } else {
                    cols[i + 1].clone()
                },
                value,
                count: a.len(),
                amplitude: Stats::of(&a),
                level_db: Stats::of(&db),
            })
            .collect(),
        note: data.cancelled_everywhere(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_ranks_as_numpy_does() {
        // np.percentile([1, 2, 3, 4, 10], [5, 50, 95]) = [1.2, 3.0, 8.8]
        let s = [1.0, 2.0, 3.0, 4.0, 10.0];
        assert!((percentile(&s, 5.0) - 1.2).abs() < 1e-12);
        assert_eq!(percentile(&s, 50.0), 3.0);
        assert!((percentile(&s, 95.0) - 8.8).abs() < 1e-12);
        assert_eq!(percentile(&[7.0], 95.0), 7.0);
    }
}
