//! Parquet parts of a dataset read back in tests.

use arrow_array::RecordBatch;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::{Path, PathBuf};

/// The committed parts (`*.parquet`) of one table directory (`DIR/jobs`, `DIR/sidebands`),
/// sorted by name; none when the directory does not exist.
pub fn parts(table_dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(table_dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = rd
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
        .collect();
    files.sort();
    files
}

/// Number of committed parts of a table directory (0 when it does not exist).
pub fn part_count(table_dir: &Path) -> usize {
    parts(table_dir).len()
}

/// Every record batch of every committed part of a table directory, parts in name order.
pub fn read_batches(table_dir: &Path) -> Vec<RecordBatch> {
    parts(table_dir)
        .into_iter()
        .flat_map(|f| {
            ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(f).unwrap())
                .unwrap()
                .build()
                .unwrap()
                .map(|b| b.unwrap())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Rows of one part file.
pub fn row_count(part: &Path) -> usize {
    ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(part).unwrap())
        .unwrap()
        .metadata()
        .file_metadata()
        .num_rows() as usize
}
