//! Two result datasets compared job by job and line by line (`gearsweep diff A B`).
//!
//! Jobs are matched by `job_id`, lines by `(job_id, model, stage, k, q, l)`. Values agree
//! when:
//! - integers, strings, nulls: equal;
//! - floats of the jobs table and `freq_hz`, `phasing`: `|a - b| <= rtol max(|a|, |b|)` (plus
//!   `1e-300` so that zeros agree);
//! - `amplitude`: `|a - b| <= rtol max(|a|, |b|) + floor * peak`, `peak` the strongest line of
//!   that job and model in either dataset: a lumped spectrum carries every line down to its
//!   leakage floor, whose last digits depend on the processor's rounding;
//! - `phase_rad`: compared (modulo `2 pi`, to `phase_tol`) only for lines above
//!   `1e-6 * peak` in both datasets; the phase of a line at the noise floor is noise.
//!
//! Columns ignored by default: `elapsed_s` (timing). Large datasets are compared in passes
//! over ranges of job ids, so memory stays bounded (about two million lines per pass); each
//! pass reads only the row groups whose `job_id` statistics overlap its range.

use super::columns::{jobs, sidebands as sb};
use super::error::StoreError;
use super::lines::for_each_line;
use super::read::{committed_parts, read_part_ids, require_dataset, Value};
use super::schema::MODELS;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;

/// Tolerances and what to skip.
#[derive(Debug, Clone, PartialEq)]
pub struct DiffOptions {
    /// Relative tolerance of floats.
    pub rtol: f64,
    /// Amplitude floor, relative to the strongest line of the job and model.
    pub floor: f64,
    /// Phase tolerance, rad.
    pub phase_tol: f64,
    /// Jobs columns not compared.
    pub ignore: Vec<String>,
    /// Lines held in memory per pass (per dataset), about.
    pub lines_per_pass: u64,
}

impl Default for DiffOptions {
    fn default() -> Self {
        DiffOptions {
            rtol: 1e-9,
            floor: 1e-9,
            phase_tol: 1e-6,
            ignore: vec!["elapsed_s".into()],
            lines_per_pass: 2_000_000,
        }
    }
}

/// One difference, for the list of the largest.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    /// Where: job, line, column.
    pub place: String,
    /// Value in A.
    pub a: String,
    /// Value in B.
    pub b: String,
    /// Size relative to the values (1 for non-numeric differences).
    pub score: f64,
}

/// The outcome.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DiffReport {
    /// Jobs in both.
    pub jobs_compared: u64,
    /// Jobs in both with a differing column.
    pub jobs_changed: u64,
    /// Jobs only in A.
    pub jobs_removed: u64,
    /// Jobs only in B.
    pub jobs_added: u64,
    /// Lines in both.
    pub lines_compared: u64,
    /// Lines in both with a differing value.
    pub lines_changed: u64,
    /// Lines only in A.
    pub lines_removed: u64,
    /// Lines only in B.
    pub lines_added: u64,
    /// Jobs columns only in A.
    pub columns_removed: Vec<String>,
    /// Jobs columns only in B.
    pub columns_added: Vec<String>,
    /// The largest differences, largest first.
    pub largest: Vec<Difference>,
    /// Spec hashes of A and B.
    pub spec_hash: (String, String),
    /// Passes over the job ids.
    pub passes: u64,
}

impl DiffReport {
    /// Whether the datasets agree.
    pub fn agree(&self) -> bool {
        self.jobs_changed == 0
            && self.jobs_removed == 0
            && self.jobs_added == 0
            && self.lines_changed == 0
            && self.lines_removed == 0
            && self.lines_added == 0
            && self.columns_removed.is_empty()
            && self.columns_added.is_empty()
    }

    fn note(&mut self, mut d: Difference) {
        const KEEP: usize = 10;
        if !d.score.is_finite() {
            // NaN against a number (or an infinity) is the largest difference there is.
            d.score = f64::INFINITY;
        }
        for v in [&mut d.a, &mut d.b] {
            if v.chars().count() > 60 {
                *v = format!("{}...", v.chars().take(57).collect::<String>());
            }
        }
        if self.largest.len() < KEEP || d.score > self.largest[KEEP - 1].score {
            let at = self
                .largest
                .iter()
                .position(|x| x.score < d.score)
                .unwrap_or(self.largest.len());
            self.largest.insert(at, d);
            self.largest.truncate(KEEP);
        }
    }
}

/// A line, compact.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Row {
    /// Job, model, sensor, stage, k, q, l, r.
    key: (u64, u8, u8, u8, i32, i32, i32, i32),
    /// `freq_hz`, `amplitude`, `phase_rad`, `phasing`, `sensor_amplitude`.
    v: [f64; 5],
}

fn rows_of(dir: &Path, table: &str) -> Result<u64, StoreError> {
    let mut n = 0;
    for p in committed_parts(dir, table)? {
        let f = File::open(&p).map_err(|e| StoreError::new(&p, e))?;
        let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| StoreError::new(&p, e))?;
        n += b.metadata().file_metadata().num_rows().max(0) as u64;
    }
    Ok(n)
}

/// Reads the lines of `dir` with `job_id` in `[lo, hi)` (row groups outside are skipped by
/// their statistics), sorted by their key.
fn lines(dir: &Path, (lo, hi): (u64, u64)) -> Result<Vec<Row>, StoreError> {
    let mut out = Vec::new();
    for_each_line(dir, Some((lo, hi)), |row| {
        let l = &row.line;
        out.push(Row {
            key: (
                row.job_id,
                row.model.key() as u8,
                l.sensor,
                l.stage,
                l.k,
                l.q,
                l.l,
                l.r,
            ),
            v: [
                l.freq_hz,
                l.amplitude,
                l.phase_rad,
                l.phasing,
                l.sensor_amplitude,
            ],
        });
    })?;
    out.sort_unstable_by_key(|r| r.key);
    Ok(out)
}

fn close(a: f64, b: f64, rtol: f64, atol: f64) -> bool {
    if a.is_nan() || b.is_nan() {
        return a.is_nan() && b.is_nan();
    }
    (a - b).abs() <= rtol * a.abs().max(b.abs()) + atol + 1e-300
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    let s = a.abs().max(b.abs()).max(scale);
    if s > 0.0 {
        (a - b).abs() / s
    } else {
        0.0
    }
}

/// Whether two cells of the jobs table agree.
fn same_value(a: &Value, b: &Value, rtol: f64) -> bool {
    match (a, b) {
        (Value::Float(x), Value::Float(y)) => close(*x, *y, rtol, 0.0),
        (Value::List(x), Value::List(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| close(*p, *q, rtol, 0.0))
        }
        _ => a == b,
    }
}

/// Compares the datasets `a` and `b`.
pub fn diff(a: &Path, b: &Path, opt: &DiffOptions) -> Result<DiffReport, StoreError> {
    let ma = require_dataset(a)?;
    let mb = require_dataset(b)?;
    // Datasets before format 3 have no sensor reading (it reads as each row's own).
    let sensor_both = ma.format_version >= 3 && mb.format_version >= 3;
    let mut rep = DiffReport {
        spec_hash: (ma.spec_hash.clone(), mb.spec_hash.clone()),
        ..DiffReport::default()
    };
    let cols_a = super::read::column_names(a, "jobs")?;
    let cols_b = super::read::column_names(b, "jobs")?;
    let keep = |c: &String| !opt.ignore.contains(c);
    rep.columns_removed = cols_a
        .iter()
        .filter(|c| keep(c) && !cols_b.contains(c))
        .cloned()
        .collect();
    rep.columns_added = cols_b
        .iter()
        .filter(|c| keep(c) && !cols_a.contains(c))
        .cloned()
        .collect();
    let mut common: Vec<&str> = vec![jobs::JOB_ID.name];
    common.extend(
        cols_a
            .iter()
            .filter(|c| keep(c) && c.as_str() != jobs::JOB_ID.name && cols_b.contains(c))
            .map(String::as_str),
    );
    let most = rows_of(a, "sidebands")?.max(rows_of(b, "sidebands")?);
    let passes = most.div_ceil(opt.lines_per_pass.max(1)).max(1);
    rep.passes = passes;
    // Passes over ranges of job ids; the last one takes every id above too.
    let ids = ma.job_count.max(mb.job_count);
    let width = ids.div_ceil(passes).max(1);
    for pass in 0..passes {
        let range = (
            pass * width,
            if pass + 1 == passes {
                u64::MAX
            } else {
                (pass + 1) * width
            },
        );
        // Jobs.
        let read_jobs = |dir: &Path| -> Result<BTreeMap<u64, Vec<Value>>, StoreError> {
            let mut m = BTreeMap::new();
            for p in committed_parts(dir, "jobs")? {
                read_part_ids(&p, &common, Some(range), |row| {
                    if let Some(id) = row[0].as_u64() {
                        m.insert(id, row.to_vec());
                    }
                })?;
            }
            Ok(m)
        };
        let (ja, jb) = (read_jobs(a)?, read_jobs(b)?);
        for (id, ra) in &ja {
            let Some(rb) = jb.get(id) else {
                rep.jobs_removed += 1;
                continue;
            };
            rep.jobs_compared += 1;
            let mut changed = false;
            for (c, (x, y)) in common.iter().zip(ra.iter().zip(rb)).skip(1) {
                if !same_value(x, y, opt.rtol) {
                    changed = true;
                    let score = match (x.as_f64(), y.as_f64()) {
                        (Some(p), Some(q)) => rel(p, q, 0.0),
                        _ => 1.0,
                    };
                    rep.note(Difference {
                        place: format!("job {id} {c}"),
                        a: x.display(),
                        b: y.display(),
                        score,
                    });
                }
            }
            rep.jobs_changed += u64::from(changed);
        }
        rep.jobs_added += jb.keys().filter(|id| !ja.contains_key(id)).count() as u64;
        drop((ja, jb));

        // Lines: merge of the two sorted lists, with the peak of each (job, model).
        let (la, lb) = (lines(a, range)?, lines(b, range)?);
        let mut peak: BTreeMap<(u64, u8), f64> = BTreeMap::new();
        for r in la.iter().chain(&lb) {
            let p = peak.entry((r.key.0, r.key.1)).or_insert(0.0);
            if r.v[1].abs() > *p {
                *p = r.v[1].abs();
            }
        }
        let (mut i, mut j) = (0, 0);
        while i < la.len() || j < lb.len() {
            let order = match (la.get(i), lb.get(j)) {
                (Some(x), Some(y)) => x.key.cmp(&y.key),
                (Some(_), None) => std::cmp::Ordering::Less,
                _ => std::cmp::Ordering::Greater,
            };
            match order {
                std::cmp::Ordering::Less => {
                    rep.lines_removed += 1;
                    i += 1;
                }
                std::cmp::Ordering::Greater => {
                    rep.lines_added += 1;
                    j += 1;
                }
                std::cmp::Ordering::Equal => {
                    let (x, y) = (&la[i], &lb[j]);
                    rep.lines_compared += 1;
                    let pk = peak[&(x.key.0, x.key.1)];
                    let mut changed = false;
                    let (id, m, sensor, st, k, q, l, r) = x.key;
                    let orders = if r == 0 {
                        format!("k,q,l {k},{q},{l}")
                    } else {
                        format!("k,q,l,r {k},{q},{l},{r}")
                    };
                    let mut flag = |name: &str, p: f64, q2: f64, score: f64| {
                        changed = true;
                        rep.note(Difference {
                            place: format!(
                                "job {id} {}{} stage {st} {orders} {name}",
                                MODELS.get(m as usize).unwrap_or(&"?"),
                                if sensor > 0 {
                                    format!(" sensor {sensor}")
                                } else {
                                    String::new()
                                }
                            ),
                            a: format!("{p:e}"),
                            b: format!("{q2:e}"),
                            score,
                        });
                    };
                    if !close(x.v[0], y.v[0], opt.rtol, 0.0) {
                        flag(sb::FREQ_HZ.name, x.v[0], y.v[0], rel(x.v[0], y.v[0], 0.0));
                    }
                    if !close(x.v[1], y.v[1], opt.rtol, opt.floor * pk) {
                        flag(
                            sb::AMPLITUDE.name,
                            x.v[1],
                            y.v[1],
                            rel(x.v[1], y.v[1], opt.floor * pk),
                        );
                    }
                    let strong = x.v[1].abs().min(y.v[1].abs()) >= 1e-6 * pk;
                    if strong {
                        let tau = std::f64::consts::TAU;
                        let d = (x.v[2] - y.v[2]).rem_euclid(tau);
                        let d = d.min(tau - d);
                        if d.is_nan() || d > opt.phase_tol {
                            flag(sb::PHASE_RAD.name, x.v[2], y.v[2], d / std::f64::consts::PI);
                        }
                    }
                    if !close(x.v[3], y.v[3], opt.rtol, 1e-12) {
                        flag(sb::PHASING.name, x.v[3], y.v[3], rel(x.v[3], y.v[3], 0.0));
                    }
                    // The sensor's reading, where both datasets record it (format 3 on).
                    if sensor_both && !close(x.v[4], y.v[4], opt.rtol, opt.floor * pk) {
                        flag(
                            sb::SENSOR_AMPLITUDE.name,
                            x.v[4],
                            y.v[4],
                            rel(x.v[4], y.v[4], opt.floor * pk),
                        );
                    }
                    rep.lines_changed += u64::from(changed);
                    i += 1;
                    j += 1;
                }
            }
        }
    }
    Ok(rep)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A NaN difference is kept as the largest (it must not vanish from the list), the list
    /// stays sorted and bounded.
    #[test]
    fn nan_differences_rank_first_and_the_list_is_bounded() {
        let mut r = DiffReport::default();
        for i in 0..20 {
            r.note(Difference {
                place: format!("p{i}"),
                a: "1".into(),
                b: "2".into(),
                score: i as f64 / 100.0,
            });
        }
        r.note(Difference {
            place: "nan".into(),
            a: "1".into(),
            b: "NaN".into(),
            score: f64::NAN,
        });
        assert_eq!(r.largest.len(), 10);
        assert_eq!(r.largest[0].place, "nan");
        assert!(r.largest.windows(2).all(|w| w[0].score >= w[1].score));
        assert_eq!(r.largest[1].place, "p19");
    }
}
