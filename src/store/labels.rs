//! Chunk statistics of label columns (non-nullable, dictionary-encoded strings: `model`,
//! `group`, `status`) made from their keys' counts as a row group is encoded
//! ([`super::encode::OpenGroup`]), not by the column writer: it compares every row's string
//! with the running minimum and maximum (issue 14: 5% of a geometry sweep's time, for two
//! columns of a few distinct values), while counting keys costs next to nothing. The
//! statistics and the footer are the ones the column writer would write, byte for byte (a
//! test writes the same part both ways).

use arrow_array::types::Int32Type;
use arrow_array::{Array, ArrayRef, DictionaryArray, StringArray};
use arrow_schema::{DataType, Field, SchemaRef};
use parquet::data_type::ByteArray;
use parquet::file::metadata::ColumnChunkMetaData;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::file::statistics::{Statistics, ValueStatistics};
use parquet::schema::types::ColumnPath;
use std::sync::Arc;

/// Whether `field`'s chunk statistics are made by `OpenGroup` rather than by its column
/// writer: a non-nullable dictionary of strings (a label column) whose statistics `props`
/// leave off (`crate::store::part`'s properties do, for every label column).
pub(crate) fn label_statistics(field: &Field, props: &WriterProperties) -> bool {
    is_label(field)
        && props.statistics_enabled(&ColumnPath::from(field.name().as_str()))
            == EnabledStatistics::None
}

/// Per column of `schema`: whether its statistics are made by `OpenGroup`
/// ([`label_statistics`]).
pub(crate) fn label_columns(schema: &SchemaRef, props: &WriterProperties) -> Arc<[bool]> {
    schema
        .fields()
        .iter()
        .map(|f| label_statistics(f, props))
        .collect()
}

/// A non-nullable dictionary of strings with `Int32` keys.
pub(crate) fn is_label(field: &Field) -> bool {
    !field.is_nullable()
        && matches!(field.data_type(), DataType::Dictionary(k, v)
            if **k == DataType::Int32 && **v == DataType::Utf8)
}

/// Longest label whose statistics are made here: the column writer truncates longer minima
/// and maxima (to `statistics_truncate_length`, 64 bytes by default), which this does not.
const MAX_LABEL_BYTES: usize = 64;

/// The labels of a chunk's rows and how many rows hold each.
#[derive(Debug, Default)]
pub(crate) struct LabelStats {
    seen: Vec<(Vec<u8>, u64)>,
}

impl LabelStats {
    /// Counts the rows of a label column's batch.
    pub(crate) fn add(&mut self, column: &ArrayRef) -> Result<(), String> {
        let d = column
            .as_any()
            .downcast_ref::<DictionaryArray<Int32Type>>()
            .ok_or("a label column is not a dictionary with Int32 keys")?;
        let values = d
            .values()
            .as_any()
            .downcast_ref::<StringArray>()
            .ok_or("a label column's dictionary is not of strings")?;
        if d.null_count() > 0 || values.null_count() > 0 {
            return Err("a label column holds nulls".into());
        }
        let mut counts = vec![0u64; values.len()];
        let keys = d.keys().values();
        match keys.first() {
            // Most batches hold one label (one model); checking that is a vector loop.
            Some(&k) if keys.iter().all(|&x| x == k) => {
                *counts
                    .get_mut(k as usize)
                    .ok_or("a key outside the dictionary")? += keys.len() as u64;
            }
            _ => {
                for &k in keys.iter() {
                    *counts
                        .get_mut(k as usize)
                        .ok_or("a key outside the dictionary")? += 1;
                }
            }
        }
        for (i, &n) in counts.iter().enumerate().filter(|c| *c.1 > 0) {
            let v = values.value(i).as_bytes();
            if v.len() > MAX_LABEL_BYTES {
                return Err(format!("a label longer than {MAX_LABEL_BYTES} bytes"));
            }
            match self.seen.iter_mut().find(|(s, _)| s.as_slice() == v) {
                Some((_, c)) => *c += n,
                None => self.seen.push((v.to_vec(), n)),
            }
        }
        Ok(())
    }

    /// `meta` with the statistics the column writer would have given these rows: minimum
    /// and maximum in byte order, no nulls, exact, no deprecated fields (strings sort
    /// unsigned), and the bytes of every row's string.
    pub(crate) fn set_on(&self, meta: ColumnChunkMetaData) -> Result<ColumnChunkMetaData, String> {
        let min = self.seen.iter().map(|(v, _)| v).min();
        let max = self.seen.iter().map(|(v, _)| v).max();
        let bytes: u64 = self.seen.iter().map(|(v, n)| v.len() as u64 * n).sum();
        let stats = ValueStatistics::<ByteArray>::new(
            min.map(|v| ByteArray::from(v.clone())),
            max.map(|v| ByteArray::from(v.clone())),
            None,
            Some(0),
            false,
        )
        .with_backwards_compatible_min_max(false);
        meta.into_builder()
            .set_statistics(Statistics::ByteArray(stats))
            .set_unencoded_byte_array_data_bytes((!self.seen.is_empty()).then_some(bytes as i64))
            .build()
            .map_err(|e| e.to_string())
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
    use arrow_array::RecordBatch;

    /// Sideband rows of `jobs` jobs from `first`: a lumped job every seventh, the group
    /// changing every fifth job, five lines a job on two stages.
    fn mixed(first: u64, jobs: u64) -> RecordBatch {
        let mut sb = SidebandColumns::default();
        for id in first..first + jobs {
            let model = if id % 7 == 3 {
                ModelKind::Lumped
            } else {
                ModelKind::Phenomenological
            };
            let group = [Group::A, Group::B, Group::C, Group::D][(id / 5 % 4) as usize];
            for k in 1..=5 {
                let line = Line {
                    stage: 1 + (k % 2) as u8,
                    k,
                    q: 0,
                    l: 0,
                    r: 0,
                    freq_hz: 10.0 * k as f64,
                    amplitude: 1.0 / k as f64,
                    phase_rad: 0.1,
                    phasing: 1.0,
                    ..Default::default()
                }
                .alone();
                sb.push(id, model, group, &line);
            }
        }
        sb.take_batch(&sidebands_schema()).unwrap()
    }

    /// Label statistics made from the keys are the column writer's, byte for byte: the same
    /// rows written with the parts' properties and with the label columns' statistics left
    /// to the column writer give the same file, for batches of one label and of several,
    /// row groups cut inside a batch, and a label whose dictionary holds values no row uses.
    #[test]
    fn label_statistics_from_keys_give_the_column_writers_bytes() {
        use crate::store::schema::{dict, MODELS};
        use arrow_array::{Float64Array, Int32Array, UInt64Array};
        use arrow_schema::Schema;
        let dir = std::env::temp_dir().join(format!("gearsweep-labels-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let schema = sidebands_schema();
        // One model throughout (jobs 0..3), then several, then one group only.
        let batches = [mixed(0, 3), mixed(3, 40), mixed(50, 4)];
        // A small table with a label whose dictionary holds unused values, and a float.
        let small = Arc::new(Schema::new(vec![
            Field::new("job_id", DataType::UInt64, false),
            crate::store::columns::MODEL.field(),
            Field::new("x", DataType::Float64, false),
        ]));
        let keys: Vec<i32> = (0..500).map(|i| i32::from(i % 9 == 0)).collect();
        let small_batch = RecordBatch::try_new(
            small.clone(),
            vec![
                Arc::new(UInt64Array::from_iter_values(0..500)),
                dict(Int32Array::from(keys), MODELS).unwrap(),
                Arc::new(Float64Array::from_iter_values((0..500).map(f64::from))),
            ],
        )
        .unwrap();
        let cases: Vec<(SchemaRef, Vec<RecordBatch>)> =
            vec![(schema, batches.to_vec()), (small, vec![small_batch])];
        for (n, (schema, batches)) in cases.into_iter().enumerate() {
            let ours = writer_properties(&schema, 150, &[]);
            assert!(schema
                .fields()
                .iter()
                .filter(|f| f.name() == "model")
                .all(|f| label_statistics(f, &ours)));
            let mut theirs = ours.clone().into_builder();
            for f in schema.fields().iter().filter(|f| is_label(f)) {
                theirs = theirs.set_column_statistics_enabled(
                    ColumnPath::from(f.name().as_str()),
                    EnabledStatistics::Chunk,
                );
            }
            let mut files = Vec::new();
            for (name, props) in [("ours", ours), ("theirs", theirs.build())] {
                let mut w =
                    PartWriter::create(&dir, &format!("{name}{n}"), &schema, props, 150).unwrap();
                for b in &batches {
                    w.write(b).unwrap();
                }
                files.push(std::fs::read(w.commit().unwrap()).unwrap());
            }
            assert!(files[0].len() > 1000);
            assert!(files[0] == files[1], "table {n}: the files differ");
            // The statistics are really there (the test compares something).
            let r = parquet::file::reader::SerializedFileReader::new(bytes::Bytes::from(
                files[0].clone(),
            ))
            .unwrap();
            use parquet::file::reader::FileReader;
            let m = r.metadata().row_group(0);
            let i = (0..m.num_columns())
                .find(|&i| m.column(i).column_path().string() == "model")
                .unwrap();
            let st = m.column(i).statistics().expect("statistics");
            for v in [st.min_bytes_opt(), st.max_bytes_opt()] {
                assert!(MODELS.iter().any(|m| Some(m.as_bytes()) == v), "{v:?}");
            }
            assert!(m.column(i).unencoded_byte_array_data_bytes().unwrap() > 0);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
