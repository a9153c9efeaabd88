//! Atomic Parquet part files.
//!
//! A part is written as `DIR/.NAME.tmp` (a leading dot and no `.parquet` suffix, so readers'
//! globs skip it), finished (footer written exactly once), fsynced, renamed to
//! `DIR/NAME.parquet`, and the directory is fsynced. A crash leaves at most a `.tmp` file,
//! which the next run of the same shard removes.

use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::schema::types::ColumnPath;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// An I/O or encoding failure, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct StoreError {
    /// The file or directory.
    pub path: String,
    /// What failed.
    pub message: String,
}

impl StoreError {
    /// An error about `path`.
    pub fn new(path: &Path, message: impl std::fmt::Display) -> Self {
        StoreError {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}

/// Writer properties of every part: Parquet 2, ZSTD, chunk statistics, dictionary encoding
/// for ids, orders and strings (not for measured floats), footer metadata.
pub(crate) fn writer_properties(
    schema: &SchemaRef,
    row_group_rows: usize,
    metadata: &[(String, String)],
) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_2_0)
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(3).expect("level 3 is valid"),
        ))
        .set_statistics_enabled(EnabledStatistics::Chunk)
        .set_max_row_group_row_count(Some(row_group_rows))
        .set_created_by(format!("gearsweep {}", env!("CARGO_PKG_VERSION")))
        .set_key_value_metadata(Some(
            metadata
                .iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                .collect(),
        ));
    for f in schema.fields() {
        if f.data_type() == &arrow_schema::DataType::Float64 {
            b = b.set_column_dictionary_enabled(ColumnPath::from(f.name().as_str()), false);
        }
    }
    b.build()
}

/// Fsyncs a directory (so a rename in it is durable).
pub(crate) fn sync_dir(dir: &Path) -> Result<(), StoreError> {
    File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(|e| StoreError::new(dir, format!("cannot sync directory: {e}")))
}

/// A part being written.
pub(crate) struct PartWriter {
    tmp: PathBuf,
    dest: PathBuf,
    writer: Option<ArrowWriter<BufWriter<File>>>,
    rows: u64,
}

impl PartWriter {
    /// Starts `DIR/NAME.parquet` (written as `DIR/.NAME.tmp`).
    pub fn create(
        dir: &Path,
        name: &str,
        schema: &SchemaRef,
        props: WriterProperties,
    ) -> Result<Self, StoreError> {
        let tmp = dir.join(format!(".{name}.tmp"));
        let dest = dir.join(format!("{name}.parquet"));
        let file =
            File::create(&tmp).map_err(|e| StoreError::new(&tmp, format!("cannot create: {e}")))?;
        let writer = ArrowWriter::try_new(
            BufWriter::with_capacity(1 << 20, file),
            schema.clone(),
            Some(props),
        )
        .map_err(|e| StoreError::new(&tmp, e))?;
        Ok(PartWriter {
            tmp,
            dest,
            writer: Some(writer),
            rows: 0,
        })
    }

    /// Appends a batch.
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), StoreError> {
        let w = self.writer.as_mut().expect("part is open");
        w.write(batch).map_err(|e| StoreError::new(&self.tmp, e))?;
        self.rows += batch.num_rows() as u64;
        Ok(())
    }

    /// Rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Finishes, fsyncs and renames the part into place; returns its path.
    pub fn commit(mut self) -> Result<PathBuf, StoreError> {
        let w = self.writer.take().expect("part is open");
        let buf = w.into_inner().map_err(|e| StoreError::new(&self.tmp, e))?;
        let file = buf
            .into_inner()
            .map_err(|e| StoreError::new(&self.tmp, format!("cannot write: {}", e.error())))?;
        file.sync_all()
            .map_err(|e| StoreError::new(&self.tmp, format!("cannot sync: {e}")))?;
        drop(file);
        std::fs::rename(&self.tmp, &self.dest)
            .map_err(|e| StoreError::new(&self.dest, format!("cannot rename into place: {e}")))?;
        Ok(self.dest.clone())
    }
}

impl Drop for PartWriter {
    fn drop(&mut self) {
        if self.writer.is_some() {
            // Abandoned (an error elsewhere): leave no partial file behind.
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
