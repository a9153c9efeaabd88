//! The optional `signals` table: each ok job's time signals, one row per job, model and sensor
//! (every sensor's row of a model follows the one before: sensor 0, 1, ...), for
//! sweeps with `[output] signals = { rate, seconds, noise_snr_db, seed }`
//! ([`crate::sweep::spec::SignalSpec`], [`crate::signal`]).
//!
//! `job_id uint64, model dict<string>, sensor_index uint8` (the sensor of
//! `sensor.angles_deg`, 0 with one sensor) `, rate_hz float64, samples uint64, noise_snr_db float64`
//! (null without noise), the swept parameters' columns (the names and types of the `jobs`
//! table's axis columns, e.g. `input_speed_hz float64`, `stage1_ring_teeth int64`; one whose
//! name is a column of this table, `stageS_fault_depth`, is that column), per stage of the base gearbox `stageS_group dict<string>,
//! stageS_fault string` (`none`, `sun`, `ring`, `planetN`, as in `jobs`) `,
//! stageS_fault_depth float64` (0 without a fault), then `sensor list<float64>` and
//! `tach list<float64>` (`samples` values each, at `t_n = n / rate_hz`). The labels repeat
//! the job's `jobs` row so that a machine-learning loader needs this table only:
//! `pl.read_parquet("DIR/signals/*.parquet")`, then `np.stack(df["sensor"])`.
//!
//! Parts are written beside the other two tables' (`DIR/signals/part-*.parquet`, the same
//! names) and committed first: signals, sidebands, then jobs, the commit record. A model
//! without a signal for a job (the lumped model of a design with a tooth fault, which
//! harmonic balance does not carry yet) writes no row for it; a failed or infeasible job
//! writes none. Adding the table does not change the format version: readers of the other
//! two tables are unaffected.

use super::columns::{self, Column};
use super::schema::{dict, group_key, StageRow, GROUPS, MODELS};
use crate::models::ModelKind;
use crate::param::{ParamKind, ParamValue};
use arrow_array::builder::{Float64Builder, ListBuilder};
use arrow_array::{
    ArrayRef, Float64Array, Int32Array, RecordBatch, StringArray, UInt64Array, UInt8Array,
};
use arrow_schema::{ArrowError, Field, Schema, SchemaRef};
use std::sync::Arc;

/// Whether a swept parameter's column is written to the `signals` table: not when the table
/// has a column of that name already (a swept `stageS.fault_depth`).
fn param_written(name: &str, stages: usize) -> bool {
    use columns::signals::{HEAD, STAGE, TAIL};
    !(HEAD.iter().chain(&TAIL).any(|c| c.name == name)
        || (1..=stages).any(|s| STAGE.iter().any(|c| c.for_stage(s) == name)))
}

/// The schema of the `signals` table for a base gearbox of `stages` stages and the swept
/// parameters `params` (column name and kind, in axis order, as the `jobs` layout has them).
///
/// With `float32`, the `sensor` and `tach` lists hold Float32 values (`signals.dtype`).
pub fn signals_schema(stages: usize, params: &[(String, ParamKind)], float32: bool) -> SchemaRef {
    use columns::signals::{HEAD, STAGE, TAIL};
    let mut fields: Vec<Field> = HEAD.iter().map(Column::field).collect();
    for (name, kind) in params {
        if param_written(name, stages) {
            fields.push(Field::new(name, super::schema::param_type(*kind), true));
        }
    }
    for s in 1..=stages {
        fields.extend(STAGE.iter().map(|c| c.stage_field(s)));
    }
    fields.extend(TAIL.iter().map(|c| {
        let f = c.field();
        if float32 {
            let item = Field::new("item", arrow_schema::DataType::Float32, true);
            Field::new(
                f.name(),
                arrow_schema::DataType::List(Arc::new(item)),
                f.is_nullable(),
            )
            .with_metadata(f.metadata().clone())
        } else {
            f
        }
    }));
    Arc::new(Schema::new(fields))
}

/// One signal row's labels of a stage.
#[derive(Debug, Clone)]
pub struct StageLabel {
    /// The stage's `jobs` columns (group, fault member).
    pub row: StageRow,
    /// The fault's depth (0 without one).
    pub depth: f64,
}

/// Column buffers of `signals` rows.
#[derive(Debug, Default, Clone)]
pub struct SignalColumns {
    job_id: Vec<u64>,
    model: Vec<i32>,
    sensor_index: Vec<u8>,
    rate_hz: Vec<f64>,
    samples: Vec<u64>,
    noise: Vec<Option<f64>>,
    params: Vec<Vec<ParamValue>>,
    stages: Vec<Vec<Option<StageLabel>>>,
    sensor: Vec<Vec<f64>>,
    tach: Vec<Vec<f64>>,
}

impl SignalColumns {
    /// Rows held.
    pub fn len(&self) -> usize {
        self.job_id.len()
    }

    /// Whether no row is held.
    pub fn is_empty(&self) -> bool {
        self.job_id.is_empty()
    }

    /// Samples held, both channels.
    pub fn samples(&self) -> usize {
        self.sensor.iter().chain(&self.tach).map(Vec::len).sum()
    }

    /// Appends a row (of sensor `sensor_index`).
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        job_id: u64,
        model: ModelKind,
        sensor_index: u8,
        rate_hz: f64,
        noise_snr_db: Option<f64>,
        params: Vec<ParamValue>,
        stages: Vec<Option<StageLabel>>,
        sensor: Vec<f64>,
        tach: Vec<f64>,
    ) {
        self.params.push(params);
        self.job_id.push(job_id);
        self.model.push(model.key());
        self.sensor_index.push(sensor_index);
        self.rate_hz.push(rate_hz);
        self.samples.push(sensor.len() as u64);
        self.noise.push(noise_snr_db);
        self.stages.push(stages);
        self.sensor.push(sensor);
        self.tach.push(tach);
    }

    /// Drops the rows from `len` on (a job that failed after writing some).
    pub fn truncate(&mut self, len: usize) {
        self.job_id.truncate(len);
        self.model.truncate(len);
        self.sensor_index.truncate(len);
        self.rate_hz.truncate(len);
        self.samples.truncate(len);
        self.noise.truncate(len);
        self.params.truncate(len);
        self.stages.truncate(len);
        self.sensor.truncate(len);
        self.tach.truncate(len);
    }

    /// The rows as a batch of `schema` ([`signals_schema`] of the same swept `params`),
    /// leaving the buffers empty.
    pub fn take_batch(
        &mut self,
        schema: &SchemaRef,
        params: &[(String, ParamKind)],
    ) -> Result<RecordBatch, ArrowError> {
        let c = std::mem::take(self);
        let stages = (1..)
            .take_while(|&s| {
                let name = columns::signals::STAGE_GROUP.for_stage(s);
                schema.field_with_name(&name).is_ok()
            })
            .count();
        let written: Vec<usize> = (0..params.len())
            .filter(|&a| param_written(&params[a].0, stages))
            .collect();
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from(c.job_id)),
            dict(Int32Array::from(c.model), MODELS)?,
            Arc::new(UInt8Array::from(c.sensor_index)),
            Arc::new(Float64Array::from(c.rate_hz)),
            Arc::new(UInt64Array::from(c.samples)),
            Arc::new(Float64Array::from(c.noise)),
        ];
        for a in written {
            cols.push(super::schema::param_column(
                params[a].1,
                c.params.iter().map(|p| p.get(a)),
            ));
        }
        for s in 0..stages {
            let at = |r: &Vec<Option<StageLabel>>| r.get(s).cloned().flatten();
            let labels: Vec<Option<StageLabel>> = c.stages.iter().map(at).collect();
            cols.push(dict(
                Int32Array::from(
                    labels
                        .iter()
                        .map(|l| l.as_ref().map(|l| group_key(l.row.group)))
                        .collect::<Vec<_>>(),
                ),
                GROUPS,
            )?);
            cols.push(Arc::new(StringArray::from(
                labels
                    .iter()
                    .map(|l| l.as_ref().map(|l| l.row.fault_label()))
                    .collect::<Vec<_>>(),
            )));
            cols.push(Arc::new(Float64Array::from(
                labels
                    .iter()
                    .map(|l| l.as_ref().map(|l| l.depth))
                    .collect::<Vec<_>>(),
            )));
        }
        let float32 = schema
            .field_with_name(columns::signals::SENSOR.name)
            .map(|f| matches!(f.data_type(), arrow_schema::DataType::List(i) if i.data_type() == &arrow_schema::DataType::Float32))
            .unwrap_or(false);
        for channel in [c.sensor, c.tach] {
            let total = channel.iter().map(Vec::len).sum();
            if float32 {
                let mut b = ListBuilder::with_capacity(
                    arrow_array::builder::Float32Builder::with_capacity(total),
                    channel.len(),
                );
                for v in &channel {
                    for x in v {
                        b.values().append_value(*x as f32);
                    }
                    b.append(true);
                }
                cols.push(Arc::new(b.finish()));
                continue;
            }
            let mut b =
                ListBuilder::with_capacity(Float64Builder::with_capacity(total), channel.len());
            for v in &channel {
                b.values().append_slice(v);
                b.append(true);
            }
            cols.push(Arc::new(b.finish()));
        }
        RecordBatch::try_new(schema.clone(), cols)
    }
}
