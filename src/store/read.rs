//! Reading a result dataset back (figures, `status`, `diff`): the committed parts of a table,
//! any column types the writer produces (and the usual Arrow types of other writers), as
//! plain values.
//!
//! Only committed parts are read: a `sidebands` part counts once the `jobs` part of the same
//! name exists (the writer commits the jobs part last), temporary files are skipped.

use super::columns;
use super::dataset::{files, read_manifest};
use super::error::StoreError;
use arrow_array::cast::AsArray;
use arrow_array::types::{
    Float32Type, Float64Type, Int16Type, Int32Type, Int64Type, Int8Type, UInt16Type, UInt32Type,
    UInt64Type, UInt8Type,
};
use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::{ParquetRecordBatchReader, ParquetRecordBatchReaderBuilder};
use parquet::arrow::ProjectionMask;
use std::fs::File;
use std::path::{Path, PathBuf};

/// The columns of a sidebands row that describe a line, in schema order (without `group`).
pub(crate) const LINE_COLUMNS: [&str; 15] = columns::names(&columns::sidebands::LINE);

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Null.
    Null,
    /// Any integer column.
    Int(i64),
    /// `u64` values above `i64::MAX` (job ids are far below).
    UInt(u64),
    /// Any floating-point column.
    Float(f64),
    /// Strings and dictionary-encoded strings.
    Str(String),
    /// `list<float64>` (the spacing columns).
    List(Vec<f64>),
}

impl Value {
    /// The value as a number, if it is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Int(i) => Some(*i as f64),
            Value::UInt(u) => Some(*u as f64),
            Value::Float(f) => Some(*f),
            _ => None,
        }
    }

    /// The value as a `u64`, if it is a non-negative integer.
    pub fn as_u64(&self) -> Option<u64> {
        match self {
            Value::Int(i) if *i >= 0 => Some(*i as u64),
            Value::UInt(u) => Some(*u),
            _ => None,
        }
    }

    /// The value as text (for labels and messages).
    pub fn display(&self) -> String {
        match self {
            Value::Null => "null".into(),
            Value::Int(i) => i.to_string(),
            Value::UInt(u) => u.to_string(),
            Value::Float(f) => format!("{f}"),
            Value::Str(s) => s.clone(),
            Value::List(v) => format!(
                "[{}]",
                v.iter()
                    .map(|x| format!("{x}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

/// Rows of a table with the named columns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, values in column order.
    pub rows: Vec<Vec<Value>>,
}

impl Table {
    /// Index of a column.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

/// The committed part files of `table` (`jobs` or `sidebands`) in `dir`, sorted by name.
pub fn committed_parts(dir: &Path, table: &str) -> Result<Vec<PathBuf>, StoreError> {
    let jobs = files(&dir.join("jobs"), "part-", ".parquet")?;
    if table == "jobs" {
        return Ok(jobs);
    }
    let names: Vec<_> = jobs.iter().filter_map(|p| p.file_name()).collect();
    Ok(files(&dir.join(table), "part-", ".parquet")?
        .into_iter()
        .filter(|p| p.file_name().is_some_and(|n| names.contains(&n)))
        .collect())
}

/// Checks that `dir` is a gearsweep dataset (it has a readable manifest).
pub(crate) fn require_dataset(dir: &Path) -> Result<super::dataset::Manifest, StoreError> {
    match read_manifest(dir) {
        Ok(Some(m)) => Ok(m),
        Ok(None) => Err(StoreError::new(
            dir,
            "not a gearsweep dataset (no manifest.json)",
        )),
        Err(e) => Err(e),
    }
}

/// The column names of `table` (from its first committed part; empty when none).
pub fn column_names(dir: &Path, table: &str) -> Result<Vec<String>, StoreError> {
    let Some(first) = committed_parts(dir, table)?.into_iter().next() else {
        return Ok(Vec::new());
    };
    let file = File::open(&first).map_err(|e| StoreError::new(&first, e))?;
    let b =
        ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| StoreError::new(&first, e))?;
    Ok(b.schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect())
}

/// Reads `columns` of `table` from every committed part, keeping the rows for which `keep`
/// is true. A column missing from a part is an error naming the part.
pub fn read_table(
    dir: &Path,
    table: &str,
    columns: &[&str],
    mut keep: impl FnMut(&[Value]) -> bool,
) -> Result<Table, StoreError> {
    let mut out = Table {
        columns: columns.iter().map(|c| c.to_string()).collect(),
        rows: Vec::new(),
    };
    for path in committed_parts(dir, table)? {
        read_part(&path, columns, |row| {
            if keep(row) {
                out.rows.push(row.to_vec());
            }
        })?;
    }
    Ok(out)
}

/// Calls `each` with every row (`columns` in order) of one part file.
pub(crate) fn read_part(
    path: &Path,
    columns: &[&str],
    each: impl FnMut(&[Value]),
) -> Result<(), StoreError> {
    read_part_ids(path, columns, None, each)
}

/// The row groups of a part whose `job_id` statistics overlap `[lo, hi)` (all of them when a
/// group has no statistics).
pub(crate) fn row_groups_for_ids(
    meta: &parquet::file::metadata::ParquetMetaData,
    lo: u64,
    hi: u64,
) -> Vec<usize> {
    use parquet::file::statistics::Statistics;
    let leaf = meta
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .position(|c| c.name() == columns::JOB_ID.name);
    (0..meta.num_row_groups())
        .filter(|&g| {
            let stats = leaf.and_then(|i| meta.row_group(g).column(i).statistics());
            match stats {
                Some(Statistics::Int64(v)) => match (v.min_opt(), v.max_opt()) {
                    (Some(&min), Some(&max)) => (max as u64) >= lo && (min as u64) < hi,
                    _ => true,
                },
                _ => true,
            }
        })
        .collect()
}

/// Where a column of a projection comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Source {
    /// The batch's column at this index.
    Column(usize),
    /// A constant: an optional column the part lacks
    /// ([`columns::sidebands::OPTIONAL`]: zeros or ones).
    Constant(i64),
}

impl Source {
    /// The batch's column index, if the column is read.
    pub(crate) fn index(self) -> Option<usize> {
        match self {
            Source::Column(i) => Some(i),
            Source::Constant(_) => None,
        }
    }
}

/// A reader of `columns` of one part file, limited to the row groups whose `job_id`
/// statistics overlap `ids = [lo, hi)` when given, and where each of `columns` is in its
/// batches (the projection keeps the file's column order). A column of
/// [`columns::sidebands::OPTIONAL`] the part lacks (an older format) reads as its fallback:
/// a constant, or the column it copies.
pub(crate) fn projected_reader(
    path: &Path,
    columns: &[&str],
    ids: Option<(u64, u64)>,
) -> Result<(ParquetRecordBatchReader, Vec<Source>), StoreError> {
    let file = File::open(path).map_err(|e| StoreError::new(path, e))?;
    let mut builder =
        ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| StoreError::new(path, e))?;
    if let Some((lo, hi)) = ids {
        let groups = row_groups_for_ids(builder.metadata(), lo, hi);
        builder = builder.with_row_groups(groups);
    }
    let schema = builder.schema().clone();
    use columns::sidebands::{fallback, Fallback};
    let mut order = Vec::with_capacity(columns.len());
    let missing = |c: &str| StoreError::new(path, format!("has no column '{c}'"));
    for c in columns {
        order.push(match (schema.index_of(c), fallback(c)) {
            (Ok(i), _) => Ok(i),
            (Err(_), Some(Fallback::Zero)) => Err(0),
            (Err(_), Some(Fallback::One)) => Err(1),
            (Err(_), Some(Fallback::Copy(other))) => {
                Ok(schema.index_of(other.name).map_err(|_| missing(c))?)
            }
            (Err(_), None) => return Err(missing(c)),
        });
    }
    let mut sorted: Vec<usize> = order.iter().flatten().copied().collect();
    sorted.sort_unstable();
    sorted.dedup();
    let mask = ProjectionMask::roots(builder.parquet_schema(), sorted.iter().copied());
    let reader = builder
        .with_projection(mask)
        .build()
        .map_err(|e| StoreError::new(path, e))?;
    let at = order
        .iter()
        .map(|i| match i {
            Ok(i) => Source::Column(sorted.binary_search(i).expect("projected")),
            Err(v) => Source::Constant(*v),
        })
        .collect();
    Ok((reader, at))
}

/// [`read_part`] of the rows with `job_id` in `ids = [lo, hi)` only (`columns[0]` must be
/// `job_id` then); row groups outside the range are not read.
pub(crate) fn read_part_ids(
    path: &Path,
    columns: &[&str],
    ids: Option<(u64, u64)>,
    mut each: impl FnMut(&[Value]),
) -> Result<(), StoreError> {
    let (reader, at) = projected_reader(path, columns, ids)?;
    let mut row = Vec::with_capacity(columns.len());
    for batch in reader {
        let batch: RecordBatch = batch.map_err(|e| StoreError::new(path, e))?;
        let cols: Vec<Result<&ArrayRef, i64>> = at
            .iter()
            .map(|s| match s {
                Source::Column(i) => Ok(batch.column(*i)),
                Source::Constant(v) => Err(*v),
            })
            .collect();
        for r in 0..batch.num_rows() {
            if let Some((lo, hi)) = ids {
                let Ok(first) = cols[0] else { break };
                let id = value(first, r)
                    .map_err(|e| StoreError::new(path, e))?
                    .as_u64()
                    .unwrap_or(u64::MAX);
                if id < lo || id >= hi {
                    continue;
                }
            }
            row.clear();
            for c in &cols {
                row.push(match c {
                    Ok(c) => value(c, r).map_err(|e| StoreError::new(path, e))?,
                    Err(v) => Value::Int(*v),
                });
            }
            each(&row);
        }
    }
    Ok(())
}

/// Cell `i` of an Arrow array.
pub fn value(a: &ArrayRef, i: usize) -> Result<Value, String> {
    if a.is_null(i) {
        return Ok(Value::Null);
    }
    Ok(match a.data_type() {
        DataType::Int8 => Value::Int(a.as_primitive::<Int8Type>().value(i) as i64),
        DataType::Int16 => Value::Int(a.as_primitive::<Int16Type>().value(i) as i64),
        DataType::Int32 => Value::Int(a.as_primitive::<Int32Type>().value(i) as i64),
        DataType::Int64 => Value::Int(a.as_primitive::<Int64Type>().value(i)),
        DataType::UInt8 => Value::Int(a.as_primitive::<UInt8Type>().value(i) as i64),
        DataType::UInt16 => Value::Int(a.as_primitive::<UInt16Type>().value(i) as i64),
        DataType::UInt32 => Value::Int(a.as_primitive::<UInt32Type>().value(i) as i64),
        DataType::UInt64 => {
            let u = a.as_primitive::<UInt64Type>().value(i);
            i64::try_from(u).map_or(Value::UInt(u), Value::Int)
        }
        DataType::Float32 => Value::Float(a.as_primitive::<Float32Type>().value(i) as f64),
        DataType::Float64 => Value::Float(a.as_primitive::<Float64Type>().value(i)),
        DataType::Boolean => Value::Int(a.as_boolean().value(i) as i64),
        DataType::Utf8 => Value::Str(a.as_string::<i32>().value(i).to_string()),
        DataType::LargeUtf8 => Value::Str(a.as_string::<i64>().value(i).to_string()),
        DataType::Dictionary(_, _) => {
            let d = a.as_any_dictionary();
            let key = d.normalized_keys()[i];
            value(d.values(), key)?
        }
        DataType::List(_) => {
            let l = a.as_list::<i32>().value(i);
            let mut v = Vec::with_capacity(l.len());
            for j in 0..l.len() {
                match value(&l, j)? {
                    Value::Null => v.push(f64::NAN),
                    x => v.push(x.as_f64().ok_or("a list column that is not numeric")?),
                }
            }
            Value::List(v)
        }
        other => return Err(format!("a column of unsupported type {other}")),
    })
}
