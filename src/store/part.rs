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
pub use super::error::StoreError;
use std::path::{Path, PathBuf};

/// Writer properties of every part: Parquet 2, ZSTD level 1, chunk statistics, footer
/// metadata; per column (measured with scripts/bench/sweep.sh, issue 14): dictionaries for
/// strings only, `job_id` delta-encoded, orders and floats plain, amplitudes and phases at
/// ZSTD level -3; label columns' statistics made from their keys (`super::labels`, the same
/// statistics).
pub(crate) fn writer_properties(
    schema: &SchemaRef,
    row_group_rows: usize,
    metadata: &[(String, String)],
) -> WriterProperties {
    let mut b = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_2_0)
        .set_compression(Compression::ZSTD(
            // Level 1 (measured with scripts/bench/sweep.sh, best of 3): 19% faster than 3 on
            // the stiffness grid with half the bytes (13.3 against 25.7 MB), 8% faster on the
            // geometry grid at the same size (611 MB), 13% faster on the wide range at 1.03x.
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
    for f in schema.fields() {
        let c = ColumnPath::from(f.name().as_str());
        let name = f.name().as_str();
        if f.data_type() == &arrow_schema::DataType::Float64 {
            // Measured floats: plain (a dictionary only costs; byte-stream-split made the
            // geometry sweep's sidebands 1.56x larger).
            b = b.set_column_dictionary_enabled(c.clone(), false);
            if matches!(name, "amplitude" | "phase_rad") {
                // The lines' amplitudes and phases: new in every job of a geometry sweep, and
                // their low bytes random, so ZSTD gains by entropy-coding bytes, not by
                // matches. ZSTD's fast level -3 there (measured on the geometry grid, 60 000
                // jobs, best of 6-8 interleaved runs, issue 14): 5-13% less CPU for 1.048x
                // the bytes; 1.007x on the stiffness grid, 1.06x on the wide range. Level -4
                // stops entropy-coding: 1.58x the bytes. The other float columns repeat
                // (frequencies, phasing factors) and stay at level 1: at -3 they made the
                // stiffness grid's parts 5x larger.
                b = b.set_column_compression(
                    c,
                    Compression::ZSTD(ZstdLevel::try_new(-3).expect("level -3 is valid")),
                );
            }
        } else if super::labels::is_label(f) {
            // Labels: their chunk statistics are made from their keys by the row group's
            // encoder (`super::labels`), the same statistics without comparing every row's
            // string.
            b = b.set_column_statistics_enabled(c, EnabledStatistics::None);
        } else if name == "job_id" {
            // Ids only grow: deltas of 0 and 1 pack to a bit or less per row.
            // Its pages end by size only (1 MiB), not after 20 000 rows: repeated ids pack a
            // unit's 262 144 rows into a few kilobytes, and each page is compressed on its
            // own (a ZSTD frame, its tables reset) with a header and statistics. The other
            // columns keep the 20 000-row pages: a page's values are buffered until it ends,
            // and 1 MiB pages of twelve columns would not stay in a core's cache.
            b = b
                .set_column_dictionary_enabled(c.clone(), false)
                .set_column_data_page_row_count_limit(c.clone(), usize::MAX)
                .set_column_encoding(c, Encoding::DELTA_BINARY_PACKED);
        } else if matches!(name, "stage" | "k" | "q" | "l" | "r") {
            // Small orders: plain values that ZSTD compresses as well as a dictionary would
            // (1.2x the dictionary's bytes for the stiffness sweep, the same for the geometry
            // sweep), without hashing every value. Measured again on the geometry grid (issue
            // 14): a dictionary 12% slower, DELTA_BINARY_PACKED 8% slower for 1% fewer bytes.
            // `r` (0 but for fault orders) too: its dictionary hashing was 2% of the geometry
            // grid's time, for 60 kB of its 610 MB.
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
