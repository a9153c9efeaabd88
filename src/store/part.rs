//! Atomic Parquet part files.
//!
//! A part is written as `DIR/.NAME.tmp` (a leading dot and no `.parquet` suffix, so readers'
//! globs skip it), finished (footer written exactly once), fsynced, renamed to
//! `DIR/NAME.parquet`, and the directory is fsynced. A crash leaves at most a `.tmp` file,
//! which the next run of the same shard removes.

use super::encode::{EncodedGroup, OpenGroup, TableEncoder};
use super::labels::label_columns;
use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::ColumnPath;
use std::fs::File;
use std::io::BufWriter;
// Kept here too: callers name the error with the part that raises it.
use super::columns::{self, sidebands as sb, Column};
pub use super::error::StoreError;
use std::path::{Path, PathBuf};

/// Writer properties of every part: Parquet 2, ZSTD level 1, chunk statistics, footer
/// metadata; per column: dictionaries for labels only, `job_id` delta-encoded, orders and
/// floats plain, amplitudes and phases at ZSTD level -3; label columns' statistics made from
/// their keys (`super::labels`, the same statistics). Why each choice, with the figures:
/// `scripts/bench/records/2026-12-20-part-encoding.md`.
pub(crate) fn writer_properties(
    schema: &SchemaRef,
    row_group_rows: usize,
    metadata: &[(String, String)],
) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_2_0)
        // Level 1: faster than 3 at the same or fewer bytes on every bench grid.
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(1).expect("level 1 is valid"),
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
    let is = |name: &str, cols: &[Column]| cols.iter().any(|c| c.name == name);
    for f in schema.fields() {
        let c = ColumnPath::from(f.name().as_str());
        let name = f.name().as_str();
        if f.data_type() == &arrow_schema::DataType::Float64 {
            // Measured floats: a dictionary only costs.
            b = b.set_column_dictionary_enabled(c.clone(), false);
            if is(
                name,
                &[
                    sb::AMPLITUDE,
                    sb::PHASE_RAD,
                    sb::SENSOR_AMPLITUDE,
                    sb::SENSOR_PHASE_RAD,
                ],
            ) {
                // Random low bytes: ZSTD gains by entropy coding, not matches (-4 stops it).
                b = b.set_column_compression(
                    c,
                    Compression::ZSTD(ZstdLevel::try_new(-3).expect("level -3 is valid")),
                );
            }
        } else if super::labels::is_label(f) {
            // Statistics from the keys (the row group's encoder), not every row's string.
            b = b.set_column_statistics_enabled(c, EnabledStatistics::None);
        } else if name == columns::JOB_ID.name {
            // Ids only grow: deltas pack to a bit a row; pages end by size, not row count.
            b = b
                .set_column_dictionary_enabled(c.clone(), false)
                .set_column_data_page_row_count_limit(c.clone(), usize::MAX)
                .set_column_encoding(c, Encoding::DELTA_BINARY_PACKED);
        } else if is(
            name,
            &[
                sb::STAGE,
                sb::K,
                sb::Q,
                sb::L,
                sb::R,
                sb::SENSOR,
                sb::SHARED,
            ],
        ) {
            // Small orders: plain values compress as well as a dictionary, without hashing.
            b = b
                .set_column_dictionary_enabled(c.clone(), false)
                .set_column_encoding(c, Encoding::PLAIN);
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

/// A part being written: row groups encoded here from raw batches ([`PartWriter::write`]) or
/// elsewhere ([`PartWriter::append`]), in the order they come.
pub(crate) struct PartWriter {
    tmp: PathBuf,
    dest: PathBuf,
    writer: Option<SerializedFileWriter<BufWriter<File>>>,
    /// Encodes raw batches with the part's own properties.
    encoder: TableEncoder,
    /// The row group raw batches are filling.
    open: Option<OpenGroup>,
    row_group_rows: usize,
    rows: u64,
}

impl PartWriter {
    /// Starts `DIR/NAME.parquet` (written as `DIR/.NAME.tmp`); raw batches are cut into row
    /// groups of `row_group_rows` rows.
    pub fn create(
        dir: &Path,
        name: &str,
        schema: &SchemaRef,
        props: WriterProperties,
        row_group_rows: usize,
    ) -> Result<Self, StoreError> {
        let tmp = dir.join(format!(".{name}.tmp"));
        let dest = dir.join(format!("{name}.parquet"));
        let file =
            File::create(&tmp).map_err(|e| StoreError::new(&tmp, format!("cannot create: {e}")))?;
        // The Arrow writer puts the Arrow schema into the footer metadata; its file writer and
        // column-writer factory then take row groups encoded anywhere.
        let labels = label_columns(schema, &props);
        let (writer, factory) = ArrowWriter::try_new(
            BufWriter::with_capacity(1 << 20, file),
            schema.clone(),
            Some(props),
        )
        .and_then(|w| w.into_serialized_writer())
        .map_err(|e| StoreError::new(&tmp, e))?;
        Ok(PartWriter {
            tmp,
            dest,
            writer: Some(writer),
            encoder: TableEncoder::from_factory(schema, factory, labels),
            open: None,
            row_group_rows: row_group_rows.max(1),
            rows: 0,
        })
    }

    /// Appends a batch, encoded here into row groups of `row_group_rows` rows.
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), StoreError> {
        let mut at = 0;
        while at < batch.num_rows() {
            if self.open.is_none() {
                self.open = Some(self.encoder.start().map_err(|e| self.named(e))?);
            }
            let open = self.open.as_mut().expect("opened above");
            let n = (self.row_group_rows - open.rows()).min(batch.num_rows() - at);
            open.write(&batch.slice(at, n))
                .map_err(|e| StoreError::new(&self.tmp, format!("{}: {}", e.path, e.message)))?;
            at += n;
            self.rows += n as u64;
            if open.rows() >= self.row_group_rows {
                self.flush_open()?;
            }
        }
        Ok(())
    }

    /// Appends a row group encoded elsewhere (after the rows written before it).
    pub fn append(&mut self, group: EncodedGroup) -> Result<(), StoreError> {
        self.flush_open()?;
        self.rows += group.rows as u64;
        self.append_group(group)
    }

    fn named(&self, e: StoreError) -> StoreError {
        StoreError::new(&self.tmp, format!("{}: {}", e.path, e.message))
    }

    /// Closes the row group raw batches were filling, if any.
    fn flush_open(&mut self) -> Result<(), StoreError> {
        match self.open.take() {
            Some(open) => {
                let group = open.finish().map_err(|e| self.named(e))?;
                self.append_group(group)
            }
            None => Ok(()),
        }
    }

    fn append_group(&mut self, group: EncodedGroup) -> Result<(), StoreError> {
        if group.rows == 0 {
            return Ok(());
        }
        let w = self.writer.as_mut().expect("part is open");
        let tmp = &self.tmp;
        let mut rg = w.next_row_group().map_err(|e| StoreError::new(tmp, e))?;
        for c in group.chunks {
            c.append_to(&mut rg).map_err(|e| StoreError::new(tmp, e))?;
        }
        rg.close().map_err(|e| StoreError::new(tmp, e))?;
        Ok(())
    }

    /// Rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Finishes, fsyncs and renames the part into place; returns its path.
    #[cfg(test)]
    pub fn commit(self) -> Result<PathBuf, StoreError> {
        self.finish()?.durable()
    }

    /// Writes the footer and flushes the file: the part is complete but still `.tmp`, to be
    /// made durable and renamed into place by [`FinishedPart::durable`] (on another thread,
    /// so that the thread that finished it does not wait on the disk).
    pub fn finish(mut self) -> Result<FinishedPart, StoreError> {
        self.flush_open()?;
        let w = self.writer.take().expect("part is open");
        let buf = w.into_inner().map_err(|e| StoreError::new(&self.tmp, e))?;
        let file = buf
            .into_inner()
            .map_err(|e| StoreError::new(&self.tmp, format!("cannot write: {}", e.error())))?;
        Ok(FinishedPart {
            file: Some(file),
            tmp: std::mem::take(&mut self.tmp),
            dest: std::mem::take(&mut self.dest),
        })
    }
}

/// A part whose bytes are all written ([`PartWriter::finish`]), not yet durable nor in place.
/// Dropped without [`FinishedPart::durable`], its `.tmp` file is removed.
#[derive(Debug)]
pub(crate) struct FinishedPart {
    file: Option<File>,
    tmp: PathBuf,
    dest: PathBuf,
}

impl FinishedPart {
    /// Fsyncs the part and renames it into place; returns its path. (The caller fsyncs the
    /// directory.)
    pub fn durable(mut self) -> Result<PathBuf, StoreError> {
        let file = self.file.take().expect("not yet made durable");
        let synced = file
            .sync_all()
            .map_err(|e| StoreError::new(&self.tmp, format!("cannot sync: {e}")));
        drop(file);
        if let Err(e) = synced {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(e);
        }
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| {
            let _ = std::fs::remove_file(&self.tmp);
            StoreError::new(&self.dest, format!("cannot rename into place: {e}"))
        })?;
        Ok(self.dest.clone())
    }
}

impl Drop for FinishedPart {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            // Never made durable (an earlier commit failed, or the run stopped).
            let _ = std::fs::remove_file(&self.tmp);
        }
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

/// Bytes that `batch` takes in a part of its own, with the parts' writer properties, less the
/// bytes of the same part without rows (headers, footer, schema): what its rows add to a
/// dataset. `plan` calibrates its size estimate on it with rows of jobs run for real.
pub fn encoded_row_bytes(batch: &RecordBatch) -> Result<u64, StoreError> {
    let encode = |b: &RecordBatch| -> Result<u64, StoreError> {
        let props = writer_properties(&b.schema(), b.num_rows().max(1), &[]);
        let mut buf = Vec::new();
        let mut w = ArrowWriter::try_new(&mut buf, b.schema(), Some(props))
            .map_err(|e| StoreError::new(Path::new("(memory)"), e))?;
        w.write(b)
            .and_then(|_| w.close().map(|_| ()))
            .map_err(|e| StoreError::new(Path::new("(memory)"), e))?;
        Ok(buf.len() as u64)
    };
    Ok(encode(batch)?.saturating_sub(encode(&batch.slice(0, 0))?))
}
