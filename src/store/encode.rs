//! Row groups encoded anywhere: column writers that turn record batches into finished Parquet
//! column chunks (encoded, compressed, with statistics) off the writer thread.
//!
//! A sweep's workers encode their own row groups in parallel ([`TableEncoder::start`], then
//! [`OpenGroup::write`] per batch, then [`OpenGroup::finish`]); the single writer only
//! appends the finished bytes to the part and writes the footers
//! ([`super::part::PartWriter::append`]). The writer encodes raw batches with the same code
//! ([`super::part::PartWriter::write`]), so a part's bytes do not depend on who encoded them.

use super::part::StoreError;
use arrow_array::RecordBatch;
use arrow_schema::SchemaRef;
use parquet::arrow::arrow_writer::{
    compute_leaves, ArrowColumnChunk, ArrowColumnWriter, ArrowRowGroupWriterFactory,
};
use parquet::arrow::ArrowWriter;
use parquet::file::properties::WriterProperties;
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
}

impl TableEncoder {
    /// The encoder of a table with these writer properties (the parts' own).
    pub fn new(schema: &SchemaRef, props: WriterProperties) -> Result<Self, StoreError> {
        let what = "encoder";
        let w = ArrowWriter::try_new(std::io::sink(), schema.clone(), Some(props))
            .map_err(|e| err(what, e))?;
        let (_, factory) = w.into_serialized_writer().map_err(|e| err(what, e))?;
        Ok(TableEncoder::from_factory(schema, factory))
    }

    /// The encoder around a part's own factory.
    pub(crate) fn from_factory(schema: &SchemaRef, factory: ArrowRowGroupWriterFactory) -> Self {
        TableEncoder {
            schema: schema.clone(),
            factory: Arc::new(factory),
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
            rows: 0,
        })
    }
}

/// A row group being encoded.
#[derive(Debug)]
pub struct OpenGroup {
    schema: SchemaRef,
    writers: Vec<ArrowColumnWriter>,
    rows: usize,
}

impl OpenGroup {
    /// Encodes a batch of the table's rows into the group.
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), StoreError> {
        let mut writers = self.writers.iter_mut();
        for (field, column) in self.schema.fields().iter().zip(batch.columns()) {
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

    /// Rows encoded so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Closes the columns: the finished row group.
    pub fn finish(self) -> Result<EncodedGroup, StoreError> {
        let chunks = self
            .writers
            .into_iter()
            .map(|w| w.close().map_err(|e| err("row group", e)))
            .collect::<Result<_, _>>()?;
        Ok(EncodedGroup {
            chunks,
            rows: self.rows,
        })
    }
}

/// A finished row group: its column chunks, ready to append to a part.
#[derive(Debug)]
pub struct EncodedGroup {
    pub(crate) chunks: Vec<ArrowColumnChunk>,
    pub(crate) rows: usize,
}

impl EncodedGroup {
    /// Rows in the group.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::group::Group;
    use crate::models::ModelKind;
    use crate::spectrum::Line;
    use crate::store::part::{writer_properties, PartWriter};
    use crate::store::schema::{sidebands_schema, SidebandColumns};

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
                    };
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
