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
