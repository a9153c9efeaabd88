//! The data side of a sweep map (`gearsweep plot map`): one line's amplitude per job of a
//! dataset, gathered into the cells of a grid of two swept parameters.
//!
//! - The amplitude of a job is its rows' `amplitude` for the line (stage, `k,q,l`, model); a
//!   finished (`ok`) job without the row has the line cancelled by the planet phasing (the
//!   phenomenological rows leave cancelled lines out) and counts as 0. Failed and infeasible
//!   jobs give no value but their group still marks the cell.
//! - An axis with at most `MAX_CATEGORIES` distinct values, or with any value that is not a
//!   number (list-valued parameters such as `stage1_spacing_deg`), has one cell per distinct
//!   value, ordered numbers numerically, lists element-wise, then text. A numeric axis with
//!   more distinct values (random, LHS, Sobol designs) is cut into `bins` equal bins between
//!   its smallest and largest value.
//! - A cell's value is the [`Aggregate`] of its jobs' amplitudes; its group is the sorted,
//!   comma-joined distinct groups of its jobs.
//! - `--where COLUMN=VALUE` filters keep the jobs whose column equals the value
//!   ([`crate::store::filter`]: numbers to 1e-9 relative, lists and text by their
//!   display, spaces ignored; nothing matching lists the values present).
//!
//! [`map_data`] reads and aggregates; [`MapData::figure`] turns the result into a
//! [`MapFigure`]. Error messages name the `gearsweep plot map` flag they concern.

use super::canvas::short_number;
use super::map::MapFigure;
use crate::models::ModelKind;
use crate::store::columns::jobs as jc;
use crate::store::dataset::Manifest;
use crate::store::filter::{apply, split, Filter};
use crate::store::lines::{line_per_job, LineKey, LineValue};
use crate::store::read::{column_names, read_table, require_dataset, Value};
use crate::store::schema::Status;
use crate::store::StoreError;
use std::cmp::Ordering;
use std::collections::BTreeMap;
use std::path::Path;

/// How the jobs of one cell are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aggregate {
    /// The mean of the cell's amplitudes.
    Mean,
    /// The largest.
    Max,
    /// The smallest.
    Min,
}

impl Aggregate {
    /// The name shown in the figure (`mean`, `max`, `min`).
    pub fn name(self) -> &'static str {
        match self {
            Aggregate::Mean => "mean",
            Aggregate::Max => "max",
            Aggregate::Min => "min",
        }
    }

    /// The aggregate of `v`, `None` when empty.
    pub fn apply(self, v: &[f64]) -> Option<f64> {
        if v.is_empty() {
            return None;
        }
        Some(match self {
            Aggregate::Mean => v.iter().sum::<f64>() / v.len() as f64,
            Aggregate::Max => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Aggregate::Min => v.iter().copied().fold(f64::INFINITY, f64::min),
        })
    }
}

/// What to map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapQuery {
    /// The parameter along x: a jobs column (`stage1_ring_teeth`) or a parameter path
    /// (`stage1.ring_teeth`).
    pub x: String,
    /// The parameter along y, likewise.
    pub y: String,
    /// The line's orders `(k, q, l)`.
    pub line: (i32, i32, i32),
    /// The stage of the line (1-based); its groups mark the cells.
    pub stage: u8,
    /// The model whose rows are used (`phenomenological` or `lumped`).
    pub model: String,
    /// How a cell's jobs are combined.
    pub agg: Aggregate,
    /// `COLUMN=VALUE` filters, as given; only matching jobs are mapped.
    pub filters: Vec<String>,
    /// The sensor whose rows are read (0 with one).
    pub sensor: u8,
    /// Which value of the rows is read (the sensor's reading by default).
    pub value: LineValue,
}

/// Why a map cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The dataset cannot be read.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The query does not fit the dataset (no such column, stage, model or line; nothing
    /// matches the filters); the message names the flag.
    #[error("{0}")]
    Query(String),
}

/// A map's cells, aggregated (amplitudes, not dB).
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    /// The sweep's name (manifest).
    pub name: String,
    /// The jobs column along x.
    pub x_column: String,
    /// The jobs column along y.
    pub y_column: String,
    /// Column labels, left to right.
    pub x_ticks: Vec<String>,
    /// Row labels, bottom to top.
    pub y_ticks: Vec<String>,
    /// Cell values, row by row from the bottom (`values[j * nx + i]`); `None` for a cell
    /// without a finished job.
    pub values: Vec<Option<f64>>,
    /// Cell groups of the query's stage (`"A"`, or `"A,D"` when the cell's jobs differ), same
    /// layout; `None` for a cell without jobs.
    pub groups: Vec<Option<String>>,
    /// The most finished jobs in any one cell.
    pub per_cell: usize,
}

/// Jobs columns that are not parameters (left out of the list of columns a message offers).
const NOT_PARAMETERS: [&str; 6] = [
    jc::JOB_ID.name,
    jc::STATUS.name,
    jc::ERROR.name,
    jc::ELAPSED_S.name,
    jc::LUMPED_STEPS.name,
    jc::LUMPED_DOF.name,
];

/// Reads the jobs and the line's rows of the dataset in `dir` and aggregates them into cells.
pub fn map_data(dir: &Path, q: &MapQuery) -> Result<MapData, MapError> {
    let manifest = require_dataset(dir)?;
    let names = column_names(dir, "jobs")?;
    if names.is_empty() {
        return Err(MapError::Query(format!(
            "--dataset {}: the dataset holds no finished jobs yet",
            dir.display()
        )));
    }
    let column = |flag: &str, p: &str| -> Result<String, MapError> {
        let c = p.replace('.', "_");
        if names.contains(&c) {
            return Ok(c);
        }
        let swept: Vec<&str> = names
            .iter()
            .map(|s| s.as_str())
            .filter(|n| !NOT_PARAMETERS.contains(n))
            .collect();
        Err(MapError::Query(format!(
            "{flag} {p}: {} has no jobs column '{c}' (columns: {})",
            dir.display(),
            swept.join(", ")
        )))
    };
    let xc = column("--x", &q.x)?;
    let yc = column("--y", &q.y)?;
    check_line(&manifest, dir, &q.model, q.stage, q.line)?;
    let group_col = format!("stage{}_group", q.stage);
    if !names.contains(&group_col) {
        return Err(MapError::Query(format!(
            "--stage {}: {} has no stage {} (no column {group_col})",
            q.stage,
            dir.display(),
            q.stage
        )));
    }
    let mut filters = Vec::new();
    for f in &q.filters {
        let (c, v) = split(f).map_err(MapError::Query)?;
        filters.push(Filter {
            column: column("--where", c)?,
            value: v.to_string(),
            given: f.trim().to_string(),
        });
    }
    let mut cols: Vec<&str> = vec![jc::JOB_ID.name, jc::STATUS.name, &xc, &yc, &group_col];
    cols.extend(filters.iter().map(|f| f.column.as_str()));
    let all = read_table(dir, "jobs", &cols, |_| true)?;
    let rows = apply(all.rows, &filters, 5, &dir.display().to_string()).map_err(MapError::Query)?;
    let (k, l_q, l) = q.line;
    let model = ModelKind::from_name(&q.model)
        .ok_or_else(|| MapError::Query(format!("--model {}: no such model", q.model)))?;
    // The fault-free line, `r = 0` (format-1 parts read as zeros).
    let key = LineKey {
        model,
        sensor: q.sensor,
        value: q.value,
        stage: q.stage,
        k,
        q: l_q,
        l,
        r: 0,
    };
    let amplitude = line_per_job(dir, &key)?.amplitude;
    let points: Vec<JobPoint> = rows
        .into_iter()
        .map(|r| {
            let mut r = r.into_iter();
            let id = r.next().and_then(|v| v.as_u64()).unwrap_or(u64::MAX);
            let ok = r.next() == Some(Value::Str(Status::Ok.as_str().into()));
            let x = r.next().unwrap_or(Value::Null);
            let y = r.next().unwrap_or(Value::Null);
            let group = match r.next() {
                Some(Value::Str(g)) => Some(g),
                _ => None,
            };
            JobPoint {
                id,
                ok,
                x,
                y,
                group,
            }
        })
        .collect();
    let c = cells(&points, &amplitude, q.agg);
    Ok(MapData {
        name: manifest.name,
        x_column: xc,
        y_column: yc,
        x_ticks: c.x_ticks,
        y_ticks: c.y_ticks,
        values: c.values,
        groups: c.groups,
        per_cell: c.per_cell,
    })
}

impl MapData {
    /// The figure of these cells for query `q`: amplitudes, or with `db_floor` dB relative to
    /// the strongest cell, no lower than the floor; `size` in pixels.
    pub fn figure(&self, q: &MapQuery, db_floor: Option<f64>, size: (u32, u32)) -> MapFigure {
        let mut values = self.values.clone();
        if let Some(floor) = db_floor {
            to_db(&mut values, floor);
        }
        let (k, l_q, l) = q.line;
        MapFigure {
            title: format!(
                "{}: stage {} line k,q,l = {k},{l_q},{l} ({})",
                self.name, q.stage, q.model
            ),
            subtitle: format!(
                "{} of up to {} job(s) per cell; stage-{} groups marked{}",
                q.agg.name(),
                self.per_cell,
                q.stage,
                if q.filters.is_empty() {
                    String::new()
                } else {
                    format!("; {}", q.filters.join(", "))
                }
            ),
            x_label: self.x_column.clone(),
            y_label: self.y_column.clone(),
            x_ticks: self.x_ticks.clone(),
            y_ticks: self.y_ticks.clone(),
            values,
            groups: self.groups.clone(),
            value_label: if db_floor.is_some() {
                "amplitude, dB re strongest cell".into()
            } else {
                match ModelKind::from_name(&q.model) {
                    Some(m) => crate::store::columns::amplitude_label(m),
                    None => crate::store::columns::sidebands::AMPLITUDE.name.into(),
                }
            },
            size,
        }
    }
}

/// Values in dB relative to the largest, no lower than `floor` (zero and a zero peak give the
/// floor).
pub(crate) fn to_db(values: &mut [Option<f64>], floor: f64) {
    let peak = values.iter().flatten().copied().fold(0.0, f64::max);
    for v in values.iter_mut().flatten() {
        *v = if peak > 0.0 && *v > 0.0 {
            (20.0 * (*v / peak).log10()).max(floor)
        } else {
            floor
        };
    }
}

/// Refuses a line or model the sweep never computed (its rows would all be missing and the
/// map a uniform zero): the orders against the spec's output range for the model and stage
/// ([`crate::store::lines::check_line`]), the model against its models.
fn check_line(
    m: &Manifest,
    dir: &Path,
    model: &str,
    stage: u8,
    line: (i32, i32, i32),
) -> Result<(), MapError> {
    let r = &m.spec_resolved;
    if let Some(models) = r.get("models").and_then(|v| v.as_array()) {
        if !models.iter().any(|x| x.as_str() == Some(model)) {
            return Err(MapError::Query(format!(
                "--model {model}: {} was run with models {}",
                dir.display(),
                models
                    .iter()
                    .filter_map(|x| x.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    if let Some(kind) = ModelKind::from_name(model) {
        crate::store::lines::check_line(m, dir, kind, stage, line).map_err(MapError::Query)?;
    }
    Ok(())
}

/// One job as the map sees it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JobPoint {
    /// Job id.
    pub(crate) id: u64,
    /// Finished with status `ok`.
    pub(crate) ok: bool,
    /// Its x value.
    pub(crate) x: Value,
    /// Its y value.
    pub(crate) y: Value,
    /// Its group in the mapped stage.
    pub(crate) group: Option<String>,
}

/// The grid of [`cells`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cells {
    pub(crate) x_ticks: Vec<String>,
    pub(crate) y_ticks: Vec<String>,
    pub(crate) values: Vec<Option<f64>>,
    pub(crate) groups: Vec<Option<String>>,
    pub(crate) per_cell: usize,
}

/// Gathers `jobs` into cells: their amplitude (`amplitude` by job id, 0 for a finished job
/// without the line) aggregated by `agg`, and their groups.
pub(crate) fn cells(jobs: &[JobPoint], amplitude: &BTreeMap<u64, f64>, agg: Aggregate) -> Cells {
    let xs = Axis::new(&jobs.iter().map(|r| &r.x).collect::<Vec<_>>());
    let ys = Axis::new(&jobs.iter().map(|r| &r.y).collect::<Vec<_>>());
    let (nx, ny) = (xs.ticks.len(), ys.ticks.len());
    let mut cell_values: Vec<Vec<f64>> = vec![Vec::new(); nx * ny];
    let mut cell_groups: Vec<Vec<String>> = vec![Vec::new(); nx * ny];
    for r in jobs {
        let (Some(i), Some(j)) = (xs.index(&r.x), ys.index(&r.y)) else {
            continue;
        };
        let c = j * nx + i;
        if let Some(g) = &r.group {
            if !cell_groups[c].contains(g) {
                cell_groups[c].push(g.clone());
            }
        }
        if r.ok {
            cell_values[c].push(amplitude.get(&r.id).copied().unwrap_or(0.0));
        }
    }
    Cells {
        x_ticks: xs.ticks,
        y_ticks: ys.ticks,
        values: cell_values.iter().map(|v| agg.apply(v)).collect(),
        groups: cell_groups
            .into_iter()
            .map(|mut g| {
                g.sort();
                (!g.is_empty()).then(|| g.join(","))
            })
            .collect(),
        per_cell: cell_values.iter().map(Vec::len).max().unwrap_or(0),
    }
}

/// Orders axis values: numbers numerically, lists element-wise, then text.
fn cmp_values(a: &Value, b: &Value) -> Ordering {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        _ => match (a, b) {
            (Value::List(x), Value::List(y)) => {
                for (p, q) in x.iter().zip(y) {
                    match p.total_cmp(q) {
                        Ordering::Equal => continue,
                        o => return o,
                    }
                }
                x.len().cmp(&y.len())
            }
            _ => a.display().cmp(&b.display()),
        },
    }
}

/// At most this many distinct values make a categorical axis; more are binned.
pub(crate) const MAX_CATEGORIES: usize = 60;

/// Bins per axis of a numeric axis with many distinct values (random, LHS and Sobol
/// designs): about `sqrt(jobs / 2)`, so a cell holds about two jobs, from 5 to 40.
pub(crate) fn bins(jobs: usize) -> usize {
    ((jobs as f64 / 2.0).sqrt().round() as usize).clamp(5, 40)
}

/// One axis of the map: its cells and how a value finds its cell.
#[derive(Debug)]
struct Axis {
    ticks: Vec<String>,
    /// Distinct values (categorical axis), or `None` when binned.
    values: Option<Vec<Value>>,
    /// Bins `(lo, width, count)` of a numeric axis with many distinct values.
    bins: (f64, f64, usize),
}

impl Axis {
    fn new(values: &[&Value]) -> Axis {
        let mut distinct: Vec<Value> = Vec::new();
        let mut sorted: Vec<&Value> = values.to_vec();
        sorted.sort_by(|a, b| cmp_values(a, b));
        for v in sorted {
            if distinct.last().map(|d| cmp_values(d, v)) != Some(Ordering::Equal) {
                distinct.push(v.clone());
            }
        }
        let numeric = distinct.iter().all(|v| v.as_f64().is_some());
        if distinct.len() > MAX_CATEGORIES && numeric {
            let lo = distinct[0].as_f64().unwrap_or(0.0);
            let hi = distinct[distinct.len() - 1].as_f64().unwrap_or(1.0);
            let n = bins(values.len());
            let width = (hi - lo) / n as f64;
            let ticks = (0..n)
                .map(|i| short_number(lo + (i as f64 + 0.5) * width))
                .collect();
            Axis {
                ticks,
                values: None,
                bins: (lo, width, n),
            }
        } else {
            let ticks = distinct
                .iter()
                .map(|v| match v.as_f64() {
                    Some(x) => short_number(x),
                    None => v.display(),
                })
                .collect();
            Axis {
                ticks,
                values: Some(distinct),
                bins: (0.0, 0.0, 0),
            }
        }
    }

    fn index(&self, v: &Value) -> Option<usize> {
        match &self.values {
            Some(d) => d.binary_search_by(|p| cmp_values(p, v)).ok(),
            None => {
                let (lo, width, n) = self.bins;
                let x = v.as_f64()?;
                Some((((x - lo) / width).floor().max(0.0) as usize).min(n - 1))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(id: u64, ok: bool, x: Value, y: Value, group: &str) -> JobPoint {
        JobPoint {
            id,
            ok,
            x,
            y,
            group: Some(group.into()),
        }
    }

    /// Six jobs on a 2 x 2 grid of x = ring teeth (150, 152) and y = spacing (two lists),
    /// amplitudes by hand: cell (150, equal) holds jobs 0 and 1 (2.0 and 4.0); cell
    /// (152, equal) job 2 (1.0) and the failed job 3; cell (150, unequal) job 4, whose line
    /// is cancelled (no row: 0); cell (152, unequal) only the failed job 5.
    fn grid() -> (Vec<JobPoint>, BTreeMap<u64, f64>) {
        let eq = || Value::List(vec![0.0, 120.0, 240.0]);
        let uneq = || Value::List(vec![0.0, 118.0, 242.0]);
        let jobs = vec![
            job(0, true, Value::Int(150), eq(), "A"),
            job(1, true, Value::Int(150), eq(), "A"),
            job(2, true, Value::Int(152), eq(), "B"),
            job(3, false, Value::Int(152), eq(), "D"),
            job(4, true, Value::Int(150), uneq(), "D"),
            job(5, false, Value::Int(152), uneq(), "D"),
        ];
        let amplitude = [(0, 2.0), (1, 4.0), (2, 1.0), (3, 9.0), (5, 9.0)]
            .into_iter()
            .collect();
        (jobs, amplitude)
    }

    #[test]
    fn cells_aggregate_their_finished_jobs_and_mark_every_group() {
        let (jobs, amplitude) = grid();
        let c = cells(&jobs, &amplitude, Aggregate::Mean);
        assert_eq!(c.x_ticks, ["150", "152"]);
        // lists in element-wise order: 118 < 120, so the unequal spacing is the bottom row
        assert_eq!(c.y_ticks, ["[0, 118, 242]", "[0, 120, 240]"]);
        assert_eq!(c.values, [Some(0.0), None, Some(3.0), Some(1.0)]);
        let g = |s: &str| Some(s.to_string());
        assert_eq!(c.groups, [g("D"), g("D"), g("A"), g("B,D")]);
        assert_eq!(c.per_cell, 2);
        let max = cells(&jobs, &amplitude, Aggregate::Max);
        assert_eq!(max.values, [Some(0.0), None, Some(4.0), Some(1.0)]);
        let min = cells(&jobs, &amplitude, Aggregate::Min);
        assert_eq!(min.values, [Some(0.0), None, Some(2.0), Some(1.0)]);
    }

    #[test]
    fn the_grid_does_not_depend_on_the_order_of_the_jobs() {
        let (mut jobs, amplitude) = grid();
        let before = cells(&jobs, &amplitude, Aggregate::Mean);
        jobs.reverse();
        assert_eq!(cells(&jobs, &amplitude, Aggregate::Mean), before);
    }

    #[test]
    fn many_distinct_numbers_are_binned_to_about_two_jobs_a_cell() {
        assert_eq!(bins(2), 5);
        assert_eq!(bins(200), 10);
        assert_eq!(bins(450), 15);
        assert_eq!(bins(100_000), 40);
        // 200 jobs, x = 0, 0.5, ..., 99.5 (200 distinct values): 10 bins of width 9.95
        let jobs: Vec<JobPoint> = (0..200)
            .map(|i| job(i, true, Value::Float(i as f64 * 0.5), Value::Int(1), "A"))
            .collect();
        let amplitude: BTreeMap<u64, f64> = (0..200).map(|i| (i, i as f64)).collect();
        let c = cells(&jobs, &amplitude, Aggregate::Max);
        assert_eq!(c.x_ticks.len(), 10);
        assert_eq!(c.x_ticks[0], short_number(9.95 / 2.0));
        assert_eq!(c.y_ticks, ["1"]);
        // bin b holds x in [9.95 b, 9.95 (b + 1)), i.e. jobs i < 19.9 (b + 1); the largest
        // value closes the last bin
        let w = 99.5 / 10.0;
        let expect: Vec<Option<f64>> = (0..10)
            .map(|b| {
                let last = (0..200u64)
                    .filter(|&i| ((i as f64 * 0.5) / w).floor().min(9.0) as usize == b)
                    .max();
                last.map(|i| i as f64)
            })
            .collect();
        assert_eq!(c.values, expect);
        assert_eq!(c.values[0], Some(19.0));
        assert_eq!(c.values[9], Some(199.0));
        // 60 distinct values stay categories
        let few: Vec<JobPoint> = (0..60)
            .map(|i| job(i, true, Value::Int(i as i64), Value::Int(1), "A"))
            .collect();
        assert_eq!(cells(&few, &amplitude, Aggregate::Mean).x_ticks.len(), 60);
    }

    #[test]
    fn db_is_relative_to_the_strongest_cell_and_floored() {
        let mut v = [Some(10.0), Some(1.0), Some(0.0), None, Some(1e-9)];
        to_db(&mut v, -80.0);
        assert_eq!(v[0], Some(0.0));
        assert!((v[1].unwrap() + 20.0).abs() < 1e-12);
        assert_eq!((v[2], v[3], v[4]), (Some(-80.0), None, Some(-80.0)));
        let mut zero = [Some(0.0)];
        to_db(&mut zero, -40.0);
        assert_eq!(zero, [Some(-40.0)]);
    }
}
