//! Row groups encoded anywhere: column writers that turn record batches into finished Parquet
//! column chunks (encoded, compressed, with statistics) outside the part writer.
//!
//! A sweep's workers encode their own row groups in parallel ([`TableEncoder::start`], then
//! [`OpenGroup::write`] per batch, then [`OpenGroup::finish`]); the single writer only
//! appends the finished bytes to the part and writes the footers
//! (`PartWriter::append`). The writer encodes raw batches with the same code
//! (`PartWriter::write`), so a part's bytes do not depend on who encoded them.
//!
//! Label columns get their chunk statistics from their keys' counts while a row group is
//! encoded ([`super::labels`]).

use super::error::StoreError;
use super::labels::{label_columns, LabelStats};
use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use bytes::Bytes;
use parquet::arrow::arrow_writer::{
    compute_leaves, ArrowColumnChunk, ArrowColumnWriter, ArrowRowGroupWriterFactory,
};
use parquet::arrow::{ArrowSchemaConverter, ArrowWriter};
use parquet::column::writer::ColumnCloseResult;
use parquet::file::properties::{WriterProperties, WriterPropertiesPtr};
use parquet::file::writer::{SerializedFileWriter, SerializedRowGroupWriter};
use parquet::schema::types::SchemaDescPtr;
use std::sync::Arc;

fn err(what: &str, e: impl std::fmt::Display) -> StoreError {
    StoreError {
        path: format!("({what})"),
        message: e.to_string(),
    }
}

/// Makes the column writers of one table's row groups.
#[derive(Debug, Clone)]
pub struct TableEncoder {
    schema: SchemaRef,
    factory: Arc<ArrowRowGroupWriterFactory>,
    /// Per column: whether its statistics are made here ([`super::labels::label_statistics`]).
    labels: Arc<[bool]>,
    /// The Parquet schema and the properties, for [`EncodedGroup::into_spliced`] (`None` for
    /// a part's own encoder, which only encodes).
    splice: Option<(SchemaDescPtr, WriterPropertiesPtr)>,
}

impl TableEncoder {
    /// The encoder of a table with these writer properties (the parts' own).
    pub fn new(schema: &SchemaRef, props: WriterProperties) -> Result<Self, StoreError> {
        let what = "encoder";
        let parquet_schema = ArrowSchemaConverter::new()
            .with_coerce_types(props.coerce_types())
            .convert(schema)
            .map_err(|e| err(what, e))?;
        let props = Arc::new(props);
        let w = ArrowWriter::try_new(std::io::sink(), schema.clone(), Some((*props).clone()))
            .map_err(|e| err(what, e))?;
        let (_, factory) = w.into_serialized_writer().map_err(|e| err(what, e))?;
        let mut enc = TableEncoder::from_factory(schema, factory, label_columns(schema, &props));
        enc.splice = Some((Arc::new(parquet_schema), props));
        Ok(enc)
    }

    /// The encoder around a part's own factory (`labels`: [`label_columns`] of its
    /// properties).
    pub(crate) fn from_factory(
        schema: &SchemaRef,
        factory: ArrowRowGroupWriterFactory,
        labels: Arc<[bool]>,
    ) -> Self {
        TableEncoder {
            schema: schema.clone(),
            factory: Arc::new(factory),
            labels,
            splice: None,
        }
    }

    /// The table's schema.
    pub fn schema(&self) -> &SchemaRef {
        &self.schema
    }

    /// A new, empty row group.
    pub fn start(&self) -> Result<OpenGroup, StoreError> {
        Ok(OpenGroup {
            schema: self.schema.clone(),
            writers: self
                .factory
                .create_column_writers(0)
                .map_err(|e| err("row group", e))?,
            labels: self
                .labels
                .iter()
                .map(|&own| own.then(LabelStats::default))
                .collect(),
            rows: 0,
        })
    }
}

/// A row group being encoded.
#[derive(Debug)]
pub struct OpenGroup {
    schema: SchemaRef,
    writers: Vec<ArrowColumnWriter>,
    /// Per column: the rows of each label written, for columns whose statistics are made
    /// here.
    labels: Vec<Option<LabelStats>>,
    rows: usize,
}

impl OpenGroup {
    /// Encodes a batch of the table's rows into the group.
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), StoreError> {
        let mut writers = self.writers.iter_mut();
        for ((field, column), labels) in self
            .schema
            .fields()
            .iter()
            .zip(batch.columns())
            .zip(&mut self.labels)
        {
            if let Some(l) = labels {
                l.add(column).map_err(|e| err(field.name(), e))?;
            }
            for leaf in compute_leaves(field, column).map_err(|e| err(field.name(), e))? {
                let w = writers
                    .next()
                    .ok_or_else(|| err(field.name(), "more leaves than column writers"))?;
                w.write(&leaf).map_err(|e| err(field.name(), e))?;
            }
        }
        self.rows += batch.num_rows();
        Ok(())
    }

    /// Encodes the first column's values only, given as an array (the others are left
    /// empty: for [`OpenGroup::finish_first`]).
    pub fn write_first_array(&mut self, column: &arrow_array::ArrayRef) -> Result<(), StoreError> {
        let field = &self.schema.fields()[0];
        let mut leaves = compute_leaves(field, column).map_err(|e| err(field.name(), e))?;
        if leaves.len() != 1 {
            return Err(err(field.name(), "the first column is not a single leaf"));
        }
        let leaf = leaves.pop().expect("one leaf");
        self.writers[0]
            .write(&leaf)
            .map_err(|e| err(field.name(), e))?;
        self.rows += column.len();
        Ok(())
    }

    /// Rows encoded so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Closes the columns: the finished row group.
    pub fn finish(self) -> Result<EncodedGroup, StoreError> {
        let chunks = self
            .writers
            .into_iter()
            .zip(self.labels)
            .zip(self.schema.fields().iter())
            .map(|((w, labels), field)| {
                let mut c = w.close().map_err(|e| err("row group", e))?;
                if let Some(l) = labels {
                    let close = c.close_mut();
                    close.metadata = l
                        .set_on(close.metadata.clone())
                        .map_err(|e| err(field.name(), e))?;
                }
                Ok(EncodedColumn::Fresh(c))
            })
            .collect::<Result<_, StoreError>>()?;
        Ok(EncodedGroup {
            chunks,
            rows: self.rows,
        })
    }

    /// Closes the first column only (written by [`OpenGroup::write_first_array`]).
    pub fn finish_first(mut self) -> Result<EncodedColumn, StoreError> {
        let w = self.writers.swap_remove(0);
        w.close()
            .map(EncodedColumn::Fresh)
            .map_err(|e| err("row group", e))
    }
}

/// One finished column chunk of a row group.
#[derive(Debug)]
pub enum EncodedColumn {
    /// As the column writer left it (appended once).
    Fresh(ArrowColumnChunk),
    /// Its bytes (dictionary page first) and its close result with offsets from 0 in them: it
    /// can be appended any number of times ([`EncodedGroup::into_spliced`]).
    Spliced {
        /// The chunk's pages, headers included.
        bytes: Bytes,
        /// Its metadata, statistics and page index, offsets relative to `bytes`.
        close: ColumnCloseResult,
    },
}

impl EncodedColumn {
    /// Rows in the chunk.
    pub fn rows(&self) -> u64 {
        match self {
            EncodedColumn::Fresh(c) => c.close().rows_written,
            EncodedColumn::Spliced { close, .. } => close.rows_written,
        }
    }

    /// A copy of a spliced chunk (its bytes shared); `None` for a fresh one.
    pub fn share(&self) -> Option<EncodedColumn> {
        match self {
            EncodedColumn::Fresh(_) => None,
            EncodedColumn::Spliced { bytes, close } => Some(EncodedColumn::Spliced {
                bytes: bytes.clone(),
                close: close.clone(),
            }),
        }
    }

    /// Appends the chunk to a part's row group.
    pub(crate) fn append_to<W: std::io::Write + Send>(
        self,
        rg: &mut SerializedRowGroupWriter<'_, W>,
    ) -> parquet::errors::Result<()> {
        match self {
            EncodedColumn::Fresh(c) => c.append_to_row_group(rg),
            EncodedColumn::Spliced { bytes, close } => rg.append_column(&bytes, close),
        }
    }
}

/// A finished row group: its column chunks, ready to append to a part.
#[derive(Debug)]
pub struct EncodedGroup {
    pub(crate) chunks: Vec<EncodedColumn>,
    pub(crate) rows: usize,
}

impl EncodedGroup {
    /// A group of finished columns (one per leaf of the table, in order, all of `rows` rows).
    pub fn from_columns(chunks: Vec<EncodedColumn>, rows: usize) -> Self {
        EncodedGroup { chunks, rows }
    }

    /// Rows in the group.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The columns.
    pub fn columns(&self) -> &[EncodedColumn] {
        &self.chunks
    }

    /// Every column as [`EncodedColumn::Spliced`]: the fresh chunks are appended to a row
    /// group of a file in memory (with `enc`'s schema and properties, so exactly the bytes a
    /// part would get), and each chunk's bytes are cut out of it with its close result
    /// rebased to them (the dictionary page first, as the splice lays it out). Appending a
    /// spliced chunk to a part writes the same bytes and metadata as appending the fresh one.
    pub fn into_spliced(self, enc: &TableEncoder) -> Result<EncodedGroup, StoreError> {
        let what = "splice";
        let Some((schema, props)) = &enc.splice else {
            return Err(err(what, "this encoder cannot splice"));
        };
        let mut w = SerializedFileWriter::new(Vec::new(), schema.root_schema_ptr(), props.clone())
            .map_err(|e| err(what, e))?;
        let mut rg = w.next_row_group().map_err(|e| err(what, e))?;
        let mut closes = Vec::with_capacity(self.chunks.len());
        for c in self.chunks {
            closes.push(match &c {
                EncodedColumn::Fresh(f) => Some(f.close().clone()),
                EncodedColumn::Spliced { .. } => None,
            });
            c.append_to(&mut rg).map_err(|e| err(what, e))?;
        }
        let meta = rg.close().map_err(|e| err(what, e))?;
        w.flush().map_err(|e| err(what, e))?;
        let buf = w.inner();
        let mut chunks = Vec::with_capacity(closes.len());
        for (i, close) in closes.into_iter().enumerate() {
            let m = meta.column(i);
            let start = m.dictionary_page_offset().unwrap_or(m.data_page_offset());
            let len = m.compressed_size();
            let (Ok(a), Ok(b)) = (usize::try_from(start), usize::try_from(start + len)) else {
                return Err(err(what, "negative offsets"));
            };
            if b > buf.len() {
                return Err(err(what, "a column chunk ends past the bytes written"));
            }
            let bytes = Bytes::copy_from_slice(&buf[a..b]);
            let dict_len = m
                .dictionary_page_offset()
                .map_or(0, |d| (m.data_page_offset() - d) as usize);
            let close = match close {
                Some(c) => c
                    .update_dictionary_location(dict_len)
                    .map_err(|e| err(what, e))?,
                None => return Err(err(what, "a chunk was spliced twice")),
            };
            chunks.push(EncodedColumn::Spliced { bytes, close });
        }
        Ok(EncodedGroup {
            chunks,
            rows: self.rows,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::group::Group;
    use crate::models::ModelKind;
    use crate::spectrum::Line;
    use crate::store::part::{writer_properties, PartWriter};
    use crate::store::sidebands::{sidebands_schema, SidebandColumns};

    /// An empty directory of this test process.
    fn fresh_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("gearsweep-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn batch(first_job: u64, jobs: u64) -> RecordBatch {
        let mut sb = SidebandColumns::default();
        for id in first_job..first_job + jobs {
            for k in 1..=3 {
                for q in -4..=4 {
                    let x = (id * 31 + k as u64 * 7) as f64 + q as f64 * 0.37;
                    let line = Line {
                        stage: 1,
                        k,
                        q,
                        l: 0,
                        r: 0,
                        freq_hz: 100.0 * k as f64 + q as f64,
                        amplitude: x.sin().abs(),
                        phase_rad: x.cos(),
                        phasing: 1.0,
                        ..Default::default()
                    }
                    .alone();
                    sb.push(id, ModelKind::Phenomenological, Group::D, &line);
                }
            }
        }
        sb.take_batch(&sidebands_schema()).unwrap()
    }

    /// A part's bytes do not depend on who encoded its row groups: batches encoded by the
    /// part writer and row groups encoded elsewhere and appended give the same file.
    #[test]
    fn appended_row_groups_give_the_same_file_as_batches_written_by_the_part() {
        let dir = fresh_dir("encode");
        let schema = sidebands_schema();
        let props = || writer_properties(&schema, 270, &[("k".into(), "v".into())]);
        // Three chunks of 10 jobs (270 rows each): one row group per chunk either way.
        let chunks: Vec<RecordBatch> = (0..3).map(|c| batch(c * 10, 10)).collect();
        let mut raw = PartWriter::create(&dir, "raw", &schema, props(), 270).unwrap();
        for c in &chunks {
            raw.write(c).unwrap();
        }
        let raw = raw.commit().unwrap();
        let enc = TableEncoder::new(&schema, props()).unwrap();
        let mut app = PartWriter::create(&dir, "app", &schema, props(), 270).unwrap();
        for c in &chunks {
            let mut g = enc.start().unwrap();
            g.write(c).unwrap();
            assert_eq!(g.rows(), 270);
            app.append(g.finish().unwrap()).unwrap();
        }
        assert_eq!(app.rows(), 810);
        let app = app.commit().unwrap();
        let (a, b) = (std::fs::read(&raw).unwrap(), std::fs::read(&app).unwrap());
        assert!(a.len() > 1000);
        assert!(a == b, "{} bytes against {}", a.len(), b.len());
        // And the file holds the rows, in three row groups.
        let r =
            parquet::file::reader::SerializedFileReader::new(std::fs::File::open(&app).unwrap())
                .unwrap();
        use parquet::file::reader::FileReader;
        assert_eq!(r.metadata().num_row_groups(), 3);
        assert_eq!(r.metadata().file_metadata().num_rows(), 810);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A spliced group appends the same bytes as the fresh one, and its shared copy can be
    /// appended again (with a fresh `job_id` column): the file reads back every row, the
    /// dictionary columns (`model`, `group`) included.
    #[test]
    fn spliced_chunks_append_the_same_bytes_and_can_be_appended_again() {
        use arrow_array::cast::AsArray;
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let dir = fresh_dir("splice");
        let schema = sidebands_schema();
        let props = || writer_properties(&schema, 1000, &[("k".into(), "v".into())]);
        let enc = TableEncoder::new(&schema, props()).unwrap();
        let b = batch(0, 10);
        let group = |b: &RecordBatch| {
            let mut g = enc.start().unwrap();
            g.write(b).unwrap();
            g.finish().unwrap()
        };
        let mut fresh = PartWriter::create(&dir, "fresh", &schema, props(), 1000).unwrap();
        fresh.append(group(&b)).unwrap();
        let fresh = fresh.commit().unwrap();
        let spliced = group(&b).into_spliced(&enc).unwrap();
        assert!(spliced
            .columns()
            .iter()
            .all(|c| matches!(c, EncodedColumn::Spliced { .. }) && c.rows() == 270));
        // The same rows under other job ids: the first column fresh, the others shared.
        let shared = |g: &EncodedGroup, first: u64| {
            let mut ids = enc.start().unwrap();
            ids.write_first_array(batch(first, 10).column(0)).unwrap();
            let mut cols = vec![ids.finish_first().unwrap()];
            cols.extend(g.columns()[1..].iter().filter_map(|c| c.share()));
            EncodedGroup::from_columns(cols, 270)
        };
        let again = shared(&spliced, 100);
        let mut w = PartWriter::create(&dir, "spliced", &schema, props(), 1000).unwrap();
        w.append(spliced).unwrap();
        let one = std::fs::read(w.commit().unwrap()).unwrap();
        assert!(
            one == std::fs::read(&fresh).unwrap(),
            "splicing changed the bytes"
        );
        // Appended twice: 540 rows, the second 270 with ids 100.. and otherwise the same.
        let spliced = group(&b).into_spliced(&enc).unwrap();
        let mut w = PartWriter::create(&dir, "twice", &schema, props(), 1000).unwrap();
        let second = shared(&spliced, 100);
        w.append(spliced).unwrap();
        w.append(second).unwrap();
        w.append(again).unwrap();
        let path = w.commit().unwrap();
        let got: Vec<RecordBatch> =
            ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&path).unwrap())
                .unwrap()
                .with_batch_size(270)
                .build()
                .unwrap()
                .map(|b| b.unwrap())
                .collect();
        assert_eq!(
            got.iter().map(|b| b.num_rows()).collect::<Vec<_>>(),
            [270; 3]
        );
        // The copies hold the first batch's lines under the other batch's job ids.
        let want = batch(0, 10);
        let other = batch(100, 10);
        for (part, ids) in [(0, &want), (1, &other), (2, &other)] {
            let got = &got[part];
            for c in 0..want.num_columns() {
                let w = if c == 0 { ids } else { &want };
                let (g, w) = (got.column(c), w.column(c));
                if schema.field(c).name() == "model" || schema.field(c).name() == "group" {
                    // Dictionary columns: compare the values they stand for.
                    let (g, w) = (g.as_any_dictionary(), w.as_any_dictionary());
                    let (gk, wk) = (g.normalized_keys(), w.normalized_keys());
                    for i in 0..270 {
                        assert_eq!(
                            g.values().slice(gk[i], 1).to_data(),
                            w.values().slice(wk[i], 1).to_data()
                        );
                    }
                } else {
                    assert_eq!(g.to_data(), w.to_data(), "column {c} of copy {part}");
                }
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Batches written to a part are cut into row groups of exactly `row_group_rows` rows
    /// (the last one shorter), whatever the batch sizes.
    #[test]
    fn batches_are_cut_into_row_groups_of_the_given_size() {
        use parquet::file::reader::FileReader;
        let dir = fresh_dir("cut");
        let schema = sidebands_schema();
        let props = writer_properties(&schema, 300, &[]);
        let mut w = PartWriter::create(&dir, "cut", &schema, props, 300).unwrap();
        for (first, jobs) in [(0, 7), (7, 13), (20, 10)] {
            w.write(&batch(first, jobs)).unwrap(); // 189, 351 and 270 rows
        }
        let path = w.commit().unwrap();
        let r =
            parquet::file::reader::SerializedFileReader::new(std::fs::File::open(&path).unwrap())
                .unwrap();
        let sizes: Vec<i64> = r
            .metadata()
            .row_groups()
            .iter()
            .map(|g| g.num_rows())
            .collect();
        assert_eq!(sizes, vec![300, 300, 210]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
