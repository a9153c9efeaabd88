//! The two tables of the dataset (engine.md, contract) and their column buffers.
//!
//! `sidebands`: `job_id uint64, model dict<string>, stage uint8, group dict<string>,
//! k int32, q int32, l int32, r int32, freq_hz float64, amplitude float64, phase_rad float64,
//! phasing float64`. `l` is the other stage's mesh order: for stage 1 the stage-2 harmonic
//! modulating it; for stage 2 (lumped rows only) the stage-1 order its ring forces carry
//! ([`crate::spectrum::LineList::lumped`]). `r` is the order of the stage's tooth-fault
//! frequency (0 for fault-free lines; [`crate::gearbox::fault`]); it is new in format
//! version 2, and readers take a version-1 part without it as `r = 0`.
//!
//! `jobs`: `job_id uint64, status dict<string>, error string (null when ok), warnings string,
//! elapsed_s float64`, one column per swept parameter (path with `.` -> `_`: int64, float64,
//! string or `list<float64>`, the kind the parameter registry gives), then per stage of the base gearbox `stageS_group dict<string>,
//! stageS_planets int64, stageS_ring_teeth int64, stageS_carrier_hz float64,
//! stageS_mesh_hz float64, stageS_fault string` (the tooth fault in effect: `none`, `sun`,
//! `ring`, `planetN`; null where the design could not be built), and for sweeps with the
//! lumped model `lumped_steps uint64, lumped_dof uint64, lumped_capacitance_fallbacks uint64,
//! lumped_method string, lumped_harmonics_k uint64, lumped_harmonics_l uint64,
//! lumped_iterations uint64, lumped_residual float64` (the last four null for Newmark). A swept parameter whose column name
//! is one of these is written once.
//!
//! Sweeps with `[tolerances]` add, after the swept parameters, a column per toleranced
//! parameter that no axis sweeps (its drawn value; a swept one holds the drawn value in its
//! own column), `design_point uint64` and `replicate uint64`, and per stage
//! `stageS_nominal_group dict<string>` (the group without the errors) after `stageS_group`.
//!
//! Dictionary columns are `Dictionary(Int32, Utf8)` over fixed value lists, so they load as
//! pandas `category` and polars `Categorical`.

use crate::group::Group;
use crate::models::ModelKind;
use crate::param::{ParamKind, ParamValue};
use crate::spectrum::Line;
use arrow_array::builder::{Float64Builder, ListBuilder};
use arrow_array::types::Int32Type;
use arrow_array::{
    ArrayRef, DictionaryArray, Float64Array, Int32Array, Int64Array, RecordBatch, StringArray,
    UInt64Array, UInt8Array,
};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// Values of the `model` column ([`ModelKind::ALL`] order).
pub const MODELS: [&str; 2] = [ModelKind::ALL[0].as_str(), ModelKind::ALL[1].as_str()];
/// Values of the `group` columns.
pub const GROUPS: [&str; 4] = ["A", "B", "C", "D"];
/// Values of the `status` column.
pub const STATUSES: [&str; 3] = ["ok", "failed", "infeasible"];

pub(crate) fn dict_type() -> DataType {
    DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
}

pub(crate) fn dict(keys: Int32Array, values: &[&str]) -> Result<ArrayRef, ArrowError> {
    let values: ArrayRef = Arc::new(StringArray::from(values.to_vec()));
    Ok(Arc::new(DictionaryArray::<Int32Type>::try_new(
        keys, values,
    )?))
}

/// The group's key in [`GROUPS`].
pub(crate) fn group_key(g: Group) -> i32 {
    match g {
        Group::A => 0,
        Group::B => 1,
        Group::C => 2,
        Group::D => 3,
    }
}

/// The schema of the `sidebands` table.
pub fn sidebands_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        Field::new("job_id", DataType::UInt64, false),
        Field::new("model", dict_type(), false),
        Field::new("stage", DataType::UInt8, false),
        Field::new("group", dict_type(), false),
        Field::new("k", DataType::Int32, false),
        Field::new("q", DataType::Int32, false),
        Field::new("l", DataType::Int32, false),
        Field::new("r", DataType::Int32, false),
        Field::new("freq_hz", DataType::Float64, false),
        Field::new("amplitude", DataType::Float64, false),
        Field::new("phase_rad", DataType::Float64, false),
        Field::new("phasing", DataType::Float64, false),
    ]))
}

/// Column buffers of `sidebands` rows: the job id and model of each row beside its line.
///
/// Buffers made with [`SidebandColumns::deferring`] hold the rows of jobs that wrote one
/// known block ([`DeferredBlock`]) as one job id per job, until something else is written or
/// the rows are read: a unit of jobs that all wrote a block whose encoded columns are kept
/// encodes its `job_id` column only ([`SidebandColumns::deferred_jobs`]), and copying the
/// other eleven columns of every job first (or even its job id into every row) would be most
/// of its work.
#[derive(Debug, Default, Clone)]
pub struct SidebandColumns {
    job_id: Vec<u64>,
    model: Vec<i32>,
    lines: LineBlock,
    /// While set, the rows are one copy of this block per job id listed, in order (the
    /// other columns are empty).
    deferred: Option<(DeferredBlock, Vec<u64>)>,
}

/// A line block that [`SidebandColumns`] may hold by reference: the block a workspace
/// numbered `generation`, written by one model.
#[derive(Debug, Clone)]
pub struct DeferredBlock {
    /// The block's lines.
    pub block: Arc<LineBlock>,
    /// Its number in the workspace that computed it.
    pub generation: u64,
    /// The model that wrote it.
    pub model: ModelKind,
}

impl SidebandColumns {
    /// The highest line frequency of the rows from `from` on (0 without any), Hz.
    pub fn max_freq_hz(&self, from: usize) -> f64 {
        let max = |f: &[f64]| f.iter().fold(0.0, |m: f64, f| m.max(f.abs()));
        match &self.deferred {
            Some((d, ids)) if from < self.len() => {
                // The rows from `from` on: the tail of one copy, then whole copies.
                let n = d.block.len();
                let whole = from.div_ceil(n) < ids.len();
                if whole {
                    max(&d.block.freq_hz)
                } else {
                    max(&d.block.freq_hz[from % n..])
                }
            }
            _ => max(&self.lines.freq_hz[from.min(self.lines.freq_hz.len())..]),
        }
    }

    /// Empty buffers that hold the rows of jobs writing `of` as their job ids only (room for
    /// `jobs` of them), until another row is written or the rows are read.
    pub fn deferring(jobs: usize, of: DeferredBlock) -> Self {
        SidebandColumns {
            deferred: Some((of, Vec::with_capacity(jobs))),
            ..Default::default()
        }
    }

    /// Whether every row held is a deferred copy of the block (true when empty).
    pub fn all_deferred(&self) -> bool {
        self.deferred.is_some()
    }

    /// Writes the deferred rows out in full (they stop being deferred).
    fn materialize(&mut self) {
        if let Some((d, ids)) = self.deferred.take() {
            let n = d.block.len();
            let rows = n * ids.len();
            self.job_id.reserve(rows);
            self.model.reserve(rows);
            self.lines.reserve(rows);
            for &id in &ids {
                self.job_id.extend(std::iter::repeat_n(id, n));
                self.lines.extend(&d.block);
            }
            self.model
                .extend(std::iter::repeat_n(d.model.index(), rows));
        }
    }

    /// For [`SidebandColumns::all_deferred`] buffers: the job of each block copy, in order,
    /// and the block's rows (each job id fills that many rows of the `job_id` column).
    pub fn deferred_jobs(&self) -> Option<(&[u64], usize)> {
        self.deferred
            .as_ref()
            .map(|(d, ids)| (ids.as_slice(), d.block.len()))
    }

    /// Empty buffers with room for `rows` rows.
    pub fn with_capacity(rows: usize) -> Self {
        SidebandColumns {
            job_id: Vec::with_capacity(rows),
            model: Vec::with_capacity(rows),
            lines: LineBlock::with_capacity(rows),
            deferred: None,
        }
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        match &self.deferred {
            Some((d, ids)) => d.block.len() * ids.len(),
            None => self.job_id.len(),
        }
    }

    /// Whether no row is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends one line of a model.
    pub fn push(&mut self, job_id: u64, model: ModelKind, group: Group, line: &Line) {
        self.materialize();
        self.job_id.push(job_id);
        self.model.push(model.index());
        self.lines.push(group, line);
    }

    /// Appends one job's copy of a block of lines (column by column: the block of a geometry
    /// is reused by every job that shares it).
    pub fn extend_block(&mut self, job_id: u64, model: ModelKind, block: &LineBlock) {
        self.materialize();
        let n = block.len();
        self.job_id.extend(std::iter::repeat_n(job_id, n));
        self.model.extend(std::iter::repeat_n(model.index(), n));
        self.lines.extend(block);
    }

    /// Appends one job's copy of the block numbered `generation` ([`DeferredBlock`]): as its
    /// job ids only if the buffers defer that block and hold nothing else.
    pub fn extend_numbered(
        &mut self,
        job_id: u64,
        model: ModelKind,
        block: &LineBlock,
        generation: u64,
    ) {
        if let Some((d, ids)) = &mut self.deferred {
            if d.generation == generation && d.model == model {
                ids.push(job_id);
                return;
            }
        }
        self.extend_block(job_id, model, block);
    }

    /// Drops rows beyond `len` (a job that failed half-way).
    pub fn truncate(&mut self, len: usize) {
        self.materialize();
        self.job_id.truncate(len);
        self.model.truncate(len);
        self.lines.truncate(len);
    }

    /// Moves the rows into a record batch.
    pub fn take_batch(&mut self, schema: &SchemaRef) -> Result<RecordBatch, ArrowError> {
        self.materialize();
        let SidebandColumns {
            job_id,
            model,
            lines: l,
            deferred: _,
        } = std::mem::take(self);
        RecordBatch::try_new(
            schema.clone(),
            vec![
                Arc::new(UInt64Array::from(job_id)),
                dict(Int32Array::from(model), &MODELS)?,
                Arc::new(UInt8Array::from(l.stage)),
                dict(Int32Array::from(l.group), &GROUPS)?,
                Arc::new(Int32Array::from(l.k)),
                Arc::new(Int32Array::from(l.q)),
                Arc::new(Int32Array::from(l.l)),
                Arc::new(Int32Array::from(l.r)),
                Arc::new(Float64Array::from(l.freq_hz)),
                Arc::new(Float64Array::from(l.amplitude)),
                Arc::new(Float64Array::from(l.phase_rad)),
                Arc::new(Float64Array::from(l.phasing)),
            ],
        )
    }
}

/// Lines of the `sidebands` table in column form, without the job id and model: the line
/// columns of [`SidebandColumns`], and a job's lines kept for reuse
/// ([`SidebandColumns::extend_block`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LineBlock {
    stage: Vec<u8>,
    group: Vec<i32>,
    k: Vec<i32>,
    q: Vec<i32>,
    l: Vec<i32>,
    r: Vec<i32>,
    freq_hz: Vec<f64>,
    amplitude: Vec<f64>,
    phase_rad: Vec<f64>,
    phasing: Vec<f64>,
}

impl LineBlock {
    /// Empty columns with room for `rows` lines.
    pub fn with_capacity(rows: usize) -> Self {
        LineBlock {
            stage: Vec::with_capacity(rows),
            group: Vec::with_capacity(rows),
            k: Vec::with_capacity(rows),
            q: Vec::with_capacity(rows),
            l: Vec::with_capacity(rows),
            r: Vec::with_capacity(rows),
            freq_hz: Vec::with_capacity(rows),
            amplitude: Vec::with_capacity(rows),
            phase_rad: Vec::with_capacity(rows),
            phasing: Vec::with_capacity(rows),
        }
    }

    /// Room for `rows` more lines.
    pub fn reserve(&mut self, rows: usize) {
        self.stage.reserve(rows);
        self.group.reserve(rows);
        self.k.reserve(rows);
        self.q.reserve(rows);
        self.l.reserve(rows);
        self.r.reserve(rows);
        self.freq_hz.reserve(rows);
        self.amplitude.reserve(rows);
        self.phase_rad.reserve(rows);
        self.phasing.reserve(rows);
    }

    /// Empties the block (keeping its buffers).
    pub fn clear(&mut self) {
        self.truncate(0);
    }

    /// Drops lines beyond `len`.
    pub fn truncate(&mut self, len: usize) {
        self.stage.truncate(len);
        self.group.truncate(len);
        self.k.truncate(len);
        self.q.truncate(len);
        self.l.truncate(len);
        self.r.truncate(len);
        self.freq_hz.truncate(len);
        self.amplitude.truncate(len);
        self.phase_rad.truncate(len);
        self.phasing.truncate(len);
    }

    /// Appends a line of a stage whose group is `group`.
    pub fn push(&mut self, group: Group, line: &Line) {
        self.stage.push(line.stage);
        self.group.push(group_key(group));
        self.k.push(line.k);
        self.q.push(line.q);
        self.l.push(line.l);
        self.r.push(line.r);
        self.freq_hz.push(line.freq_hz);
        self.amplitude.push(line.amplitude);
        self.phase_rad.push(line.phase_rad);
        self.phasing.push(line.phasing);
    }

    /// Appends every line of `other`.
    pub fn extend(&mut self, other: &LineBlock) {
        self.stage.extend_from_slice(&other.stage);
        self.group.extend_from_slice(&other.group);
        self.k.extend_from_slice(&other.k);
        self.q.extend_from_slice(&other.q);
        self.l.extend_from_slice(&other.l);
        self.r.extend_from_slice(&other.r);
        self.freq_hz.extend_from_slice(&other.freq_hz);
        self.amplitude.extend_from_slice(&other.amplitude);
        self.phase_rad.extend_from_slice(&other.phase_rad);
        self.phasing.extend_from_slice(&other.phasing);
    }

    /// Lines held.
    pub fn len(&self) -> usize {
        self.stage.len()
    }

    /// Whether no line is held.
    pub fn is_empty(&self) -> bool {
        self.stage.is_empty()
    }
}

/// The job status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// Every model ran.
    Ok,
    /// A model failed (numerical error, panic): `error` says where.
    Failed,
    /// The design cannot be built: `error` says why.
    Infeasible,
}

impl Status {
    /// Key in [`STATUSES`].
    pub(crate) fn key(self) -> i32 {
        match self {
            Status::Ok => 0,
            Status::Failed => 1,
            Status::Infeasible => 2,
        }
    }

    /// Name in the `status` column.
    pub fn as_str(self) -> &'static str {
        STATUSES[self.key() as usize]
    }
}

/// What a `jobs` row says about one stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageRow {
    /// The stage's A/B/C/D group.
    pub group: Group,
    /// Planet count `N`.
    pub planets: i64,
    /// Ring teeth `Zr`.
    pub ring_teeth: i64,
    /// Carrier frequency, Hz.
    pub carrier_hz: f64,
    /// Mesh frequency, Hz.
    pub mesh_hz: f64,
    /// The stage's tooth fault in effect: its member and (planet faults) 0-based planet;
    /// `None` without one (a fault of depth 0 is none).
    pub fault: Option<(crate::gearbox::FaultMember, usize)>,
}

impl StageRow {
    /// The `stageS_fault` label: `none`, `sun`, `ring`, or `planetN` (1-based).
    pub fn fault_label(&self) -> String {
        use crate::gearbox::FaultMember;
        match self.fault {
            None => "none".into(),
            Some((FaultMember::Planet, p)) => format!("planet{}", p + 1),
            Some((m, _)) => m.as_str().into(),
        }
    }
}

/// What a `jobs` row says about the lumped model's run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedRow {
    /// The method (`harmonic-balance` or `newmark`).
    pub method: &'static str,
    /// Harmonic balance: stage-1 mesh orders kept (`|k| <= K1`).
    pub harmonics_k: Option<u64>,
    /// Harmonic balance: stage-2 mesh orders kept (`|l| <= L2`).
    pub harmonics_l: Option<u64>,
    /// Harmonic balance: GMRES iterations.
    pub iterations: Option<u64>,
    /// Harmonic balance: final relative residual.
    pub residual: Option<f64>,
    /// Newmark steps taken (transient and record).
    pub steps: u64,
    /// Degrees of freedom of the model (`2 x (18 + 6 N)` for two stages of `N` planets).
    pub dof: u64,
    /// Steps whose capacitance fixed point did not converge and were solved by LU instead
    /// (the fast path's fallback; a large count means strongly varying mesh stiffness).
    pub capacitance_fallbacks: u64,
}

/// One `jobs` row.
#[derive(Debug, Clone, PartialEq)]
pub struct JobRow {
    /// Job id (its index in the plan).
    pub job_id: u64,
    /// Whether the job ran, failed or could not be built.
    pub status: Status,
    /// Failure or infeasibility reason.
    pub error: Option<String>,
    /// Warnings (assembly problems under `assembly = "warn"`).
    pub warnings: Option<String>,
    /// Time spent on the job, s.
    pub elapsed_s: f64,
    /// Swept parameter values, in axis order (a toleranced axis: the drawn value).
    pub params: Vec<ParamValue>,
    /// Drawn values of the toleranced parameters without an axis, in tolerance order (None
    /// where the job's design point could not be built).
    pub drawn: Vec<Option<ParamValue>>,
    /// Tolerances: the job's design point.
    pub design_point: Option<u64>,
    /// Tolerances: the job's replicate of its design point.
    pub replicate: Option<u64>,
    /// Tolerances: per stage, the group of the design point without its errors.
    pub nominal_groups: Vec<Option<Group>>,
    /// Per stage of the base (None where the design could not be built).
    pub stages: Vec<Option<StageRow>>,
    /// What the lumped model's integrator did (jobs that ran the lumped model only).
    pub lumped: Option<LumpedRow>,
}

impl JobRow {
    /// Appends a warning to the row's `warnings` (joined by `; `).
    pub fn add_warning(&mut self, w: String) {
        self.warnings = Some(match self.warnings.take() {
            Some(old) => format!("{old}; {w}"),
            None => w,
        });
    }
}

/// The column type of a parameter kind.
fn param_type(kind: ParamKind) -> DataType {
    match kind {
        ParamKind::Integer => DataType::Int64,
        ParamKind::Float => DataType::Float64,
        ParamKind::String => DataType::Utf8,
        ParamKind::FloatList => {
            DataType::List(Arc::new(Field::new("item", DataType::Float64, true)))
        }
    }
}

/// A parameter column of `kind` (`None`: null).
fn param_column<'a>(
    kind: ParamKind,
    vals: impl Iterator<Item = Option<&'a ParamValue>>,
) -> ArrayRef {
    match kind {
        ParamKind::Integer => Arc::new(Int64Array::from_iter(
            vals.map(|v| v.and_then(ParamValue::as_int)),
        )),
        ParamKind::Float => Arc::new(Float64Array::from_iter(
            vals.map(|v| v.and_then(ParamValue::as_f64)),
        )),
        ParamKind::String => Arc::new(StringArray::from_iter(
            vals.map(|v| v.and_then(ParamValue::as_text)),
        )),
        ParamKind::FloatList => {
            let mut b = ListBuilder::new(Float64Builder::new());
            for v in vals {
                match v.and_then(ParamValue::as_list) {
                    Some(xs) => {
                        b.values().append_slice(xs);
                        b.append(true);
                    }
                    None => b.append(false),
                }
            }
            Arc::new(b.finish())
        }
    }
}

/// The layout of the `jobs` table of one sweep.
#[derive(Debug, Clone)]
pub struct JobsLayout {
    /// Swept parameters: column name and kind.
    pub params: Vec<(String, ParamKind)>,
    /// Stages of the base gearbox.
    pub stages: usize,
    /// Whether the sweep runs the lumped model (adds `lumped_steps`, `lumped_dof`).
    pub lumped: bool,
    /// Tolerances: the columns of the toleranced parameters without an axis.
    pub drawn: Vec<(String, ParamKind)>,
    /// Whether the sweep has tolerances (adds `design_point`, `replicate` and the stages'
    /// `nominal_group`).
    pub tolerances: bool,
    schema: SchemaRef,
    /// Per swept parameter: whether its column is written (false when a stage column has
    /// the same name).
    param_written: Vec<bool>,
    /// Per stage column set: which of `planets`, `ring_teeth` come from a swept column.
    stage_fixed: Vec<[bool; 2]>,
}

impl JobsLayout {
    /// The layout for swept parameters `params` and a base of `stages` stages.
    pub fn new(params: Vec<(String, ParamKind)>, stages: usize, lumped: bool) -> Self {
        Self::with_tolerances(params, stages, lumped, Vec::new(), false)
    }

    /// [`JobsLayout::new`] for a sweep with tolerances: `drawn` are the columns of the
    /// toleranced parameters that no axis sweeps.
    pub fn with_tolerances(
        params: Vec<(String, ParamKind)>,
        stages: usize,
        lumped: bool,
        drawn: Vec<(String, ParamKind)>,
        tolerances: bool,
    ) -> Self {
        let mut fields = vec![
            Field::new("job_id", DataType::UInt64, false),
            Field::new("status", dict_type(), false),
            Field::new("error", DataType::Utf8, true),
            Field::new("warnings", DataType::Utf8, true),
            Field::new("elapsed_s", DataType::Float64, false),
        ];
        let stage_cols: Vec<String> = (1..=stages)
            .flat_map(|s| {
                [
                    "group",
                    "planets",
                    "ring_teeth",
                    "carrier_hz",
                    "mesh_hz",
                    "fault",
                ]
                .map(|c| format!("stage{s}_{c}"))
            })
            .collect();
        let mut param_written = Vec::new();
        for (name, kind) in &params {
            let clash = stage_cols.contains(name);
            param_written.push(!clash);
            if !clash {
                fields.push(Field::new(name, param_type(*kind), true));
            }
        }
        for (name, kind) in &drawn {
            fields.push(Field::new(name, param_type(*kind), true));
        }
        if tolerances {
            fields.push(Field::new("design_point", DataType::UInt64, true));
            fields.push(Field::new("replicate", DataType::UInt64, true));
        }
        for s in 1..=stages {
            fields.push(Field::new(format!("stage{s}_group"), dict_type(), true));
            if tolerances {
                fields.push(Field::new(
                    format!("stage{s}_nominal_group"),
                    dict_type(),
                    true,
                ));
            }
            fields.push(Field::new(
                format!("stage{s}_planets"),
                DataType::Int64,
                true,
            ));
            fields.push(Field::new(
                format!("stage{s}_ring_teeth"),
                DataType::Int64,
                true,
            ));
            fields.push(Field::new(
                format!("stage{s}_carrier_hz"),
                DataType::Float64,
                true,
            ));
            fields.push(Field::new(
                format!("stage{s}_mesh_hz"),
                DataType::Float64,
                true,
            ));
            fields.push(Field::new(format!("stage{s}_fault"), DataType::Utf8, true));
        }
        if lumped {
            fields.push(Field::new("lumped_steps", DataType::UInt64, true));
            fields.push(Field::new("lumped_dof", DataType::UInt64, true));
            fields.push(Field::new(
                "lumped_capacitance_fallbacks",
                DataType::UInt64,
                true,
            ));
            fields.push(Field::new("lumped_method", DataType::Utf8, true));
            fields.push(Field::new("lumped_harmonics_k", DataType::UInt64, true));
            fields.push(Field::new("lumped_harmonics_l", DataType::UInt64, true));
            fields.push(Field::new("lumped_iterations", DataType::UInt64, true));
            fields.push(Field::new("lumped_residual", DataType::Float64, true));
        }
        let stage_fixed = (1..=stages)
            .map(|s| {
                let swept = |c: &str| params.iter().any(|(n, _)| n == &format!("stage{s}_{c}"));
                [swept("planets"), swept("ring_teeth")]
            })
            .collect();
        JobsLayout {
            params,
            stages,
            lumped,
            drawn,
            tolerances,
            schema: Arc::new(Schema::new(fields)),
            param_written,
            stage_fixed,
        }
    }

    /// The schema.
    pub fn schema(&self) -> &SchemaRef {
        &self.schema
    }

    /// Builds a record batch of rows.
    pub fn batch(&self, rows: &[JobRow]) -> Result<RecordBatch, ArrowError> {
        let mut cols: Vec<ArrayRef> = vec![
            Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.job_id))),
            dict(
                rows.iter().map(|r| Some(r.status.key())).collect(),
                &STATUSES,
            )?,
            Arc::new(StringArray::from_iter(
                rows.iter().map(|r| r.error.as_deref()),
            )),
            Arc::new(StringArray::from_iter(
                rows.iter().map(|r| r.warnings.as_deref()),
            )),
            Arc::new(Float64Array::from_iter_values(
                rows.iter().map(|r| r.elapsed_s),
            )),
        ];
        for (a, (_, kind)) in self.params.iter().enumerate() {
            if self.param_written[a] {
                cols.push(param_column(*kind, rows.iter().map(|r| Some(&r.params[a]))));
            }
        }
        for (e, (_, kind)) in self.drawn.iter().enumerate() {
            cols.push(param_column(
                *kind,
                rows.iter().map(|r| r.drawn.get(e).and_then(Option::as_ref)),
            ));
        }
        if self.tolerances {
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter().map(|r| r.design_point),
            )));
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter().map(|r| r.replicate),
            )));
        }
        for s in 0..self.stages {
            let st = |r: &JobRow| r.stages.get(s).copied().flatten();
            let swept_int = |r: &JobRow, name: &str| {
                self.params
                    .iter()
                    .position(|(n, _)| n == &format!("stage{}_{name}", s + 1))
                    .and_then(|a| r.params[a].as_int())
            };
            cols.push(dict(
                rows.iter()
                    .map(|r| st(r).map(|x| group_key(x.group)))
                    .collect(),
                &GROUPS,
            )?);
            if self.tolerances {
                cols.push(dict(
                    rows.iter()
                        .map(|r| r.nominal_groups.get(s).copied().flatten().map(group_key))
                        .collect(),
                    &GROUPS,
                )?);
            }
            cols.push(Arc::new(Int64Array::from_iter(rows.iter().map(|r| {
                if self.stage_fixed[s][0] {
                    swept_int(r, "planets")
                } else {
                    st(r).map(|x| x.planets)
                }
            }))));
            cols.push(Arc::new(Int64Array::from_iter(rows.iter().map(|r| {
                if self.stage_fixed[s][1] {
                    swept_int(r, "ring_teeth")
                } else {
                    st(r).map(|x| x.ring_teeth)
                }
            }))));
            cols.push(Arc::new(Float64Array::from_iter(
                rows.iter().map(|r| st(r).map(|x| x.carrier_hz)),
            )));
            cols.push(Arc::new(Float64Array::from_iter(
                rows.iter().map(|r| st(r).map(|x| x.mesh_hz)),
            )));
            cols.push(Arc::new(StringArray::from_iter(
                rows.iter().map(|r| st(r).map(|x| x.fault_label())),
            )));
        }
        if self.lumped {
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter().map(|r| r.lumped.map(|x| x.steps)),
            )));
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter().map(|r| r.lumped.map(|x| x.dof)),
            )));
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter()
                    .map(|r| r.lumped.map(|x| x.capacitance_fallbacks)),
            )));
            cols.push(Arc::new(StringArray::from_iter(
                rows.iter().map(|r| r.lumped.map(|x| x.method)),
            )));
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter().map(|r| r.lumped.and_then(|x| x.harmonics_k)),
            )));
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter().map(|r| r.lumped.and_then(|x| x.harmonics_l)),
            )));
            cols.push(Arc::new(UInt64Array::from_iter(
                rows.iter().map(|r| r.lumped.and_then(|x| x.iterations)),
            )));
            cols.push(Arc::new(Float64Array::from_iter(
                rows.iter().map(|r| r.lumped.and_then(|x| x.residual)),
            )));
        }
        RecordBatch::try_new(self.schema.clone(), cols)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_column_dictionary_follows_the_model_keys() {
        for m in ModelKind::ALL {
            assert_eq!(MODELS[m.index() as usize], m.as_str());
        }
        assert_eq!(MODELS.len(), ModelKind::ALL.len());
    }

    fn block(lines: i32, f0: f64) -> LineBlock {
        let mut b = LineBlock::default();
        for k in 0..lines {
            let l = Line {
                stage: 1 + (k % 2) as u8,
                k,
                q: -k,
                l: 2 * k,
                r: k % 3,
                freq_hz: f0 + ((3 * k) % 5) as f64,
                amplitude: 0.5 * k as f64,
                phase_rad: 0.1 * k as f64,
                phasing: 1.0,
            };
            b.push(if k % 2 == 0 { Group::A } else { Group::C }, &l);
        }
        b
    }

    /// Deferred rows read back as the rows written in full, whatever comes after them.
    #[test]
    fn deferred_rows_equal_the_rows_written_in_full() {
        let schema = sidebands_schema();
        let (kept, other) = (block(5, 10.0), block(3, 900.0));
        let of = DeferredBlock {
            block: Arc::new(kept.clone()),
            generation: 7,
            model: ModelKind::Phenomenological,
        };
        let ph = ModelKind::Phenomenological;
        // Writes: three jobs of the kept block, then (optionally) one of another block, a
        // single line, and a truncation back to the other block's end.
        for tail in 0..4 {
            let mut lazy = SidebandColumns::deferring(4, of.clone());
            let mut full = SidebandColumns::default();
            for id in [3, 4, 5] {
                lazy.extend_numbered(id, ph, &kept, 7);
                full.extend_block(id, ph, &kept);
            }
            assert_eq!(lazy.len(), 15);
            assert!(lazy.all_deferred());
            assert_eq!(lazy.deferred_jobs(), Some((&[3u64, 4, 5][..], 5)));
            for from in 0..=16 {
                assert_eq!(
                    lazy.max_freq_hz(from),
                    full.max_freq_hz(from),
                    "from {from}"
                );
            }
            if tail >= 1 {
                // Another generation of the same model: written in full.
                lazy.extend_numbered(6, ph, &other, 8);
                full.extend_block(6, ph, &other);
                assert!(!lazy.all_deferred());
            }
            if tail >= 2 {
                let line = Line {
                    stage: 2,
                    k: 1,
                    q: 0,
                    l: 0,
                    r: 0,
                    freq_hz: 5.0,
                    amplitude: 1.0,
                    phase_rad: 0.0,
                    phasing: 1.0,
                };
                lazy.push(7, ModelKind::Lumped, Group::B, &line);
                full.push(7, ModelKind::Lumped, Group::B, &line);
            }
            if tail >= 3 {
                lazy.truncate(16);
                full.truncate(16);
            }
            assert_eq!(lazy.len(), full.len());
            assert_eq!(lazy.max_freq_hz(2), full.max_freq_hz(2));
            let (a, b) = (lazy.take_batch(&schema), full.take_batch(&schema));
            assert_eq!(a.unwrap(), b.unwrap(), "tail {tail}");
        }
        // A deferred block's own generation, but another model: written in full.
        let mut lazy = SidebandColumns::deferring(1, of);
        lazy.extend_numbered(1, ModelKind::Lumped, &kept, 7);
        assert!(!lazy.all_deferred());
        assert_eq!(lazy.len(), 5);
    }
}
