//! The two tables of the dataset (docs/dataset.md) and the `jobs` column buffers (the
//! `sidebands` buffers are in [`super::sidebands`]).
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

use super::columns::{self, Column};
use crate::choice::Choice;
use crate::group::Group;
use crate::models::ModelKind;
use crate::param::{ParamKind, ParamValue};

use arrow_array::builder::{Float64Builder, ListBuilder};
use arrow_array::types::Int32Type;
use arrow_array::{
    ArrayRef, DictionaryArray, Float64Array, Int32Array, Int64Array, RecordBatch, StringArray,
    UInt64Array,
};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};
use std::sync::Arc;

/// Values of the `model` column (every model, in key order).
pub const MODELS: &[&str] = ModelKind::NAMES;
/// Values of the `group` columns.
pub const GROUPS: &[&str] = Group::NAMES;
/// Values of the `status` column.
pub const STATUSES: &[&str] = Status::NAMES;

pub(crate) fn dict(keys: Int32Array, values: &[&str]) -> Result<ArrayRef, ArrowError> {
    let values: ArrayRef = Arc::new(StringArray::from(values.to_vec()));
    Ok(Arc::new(DictionaryArray::<Int32Type>::try_new(
        keys, values,
    )?))
}

/// The group's key in [`GROUPS`].
pub(crate) fn group_key(g: Group) -> i32 {
    g.index() as i32
}

crate::choice! {
    /// The job status (the `status` column's value).
    pub enum Status {
        /// Every model ran.
        Ok = "ok",
        /// A model failed (numerical error, panic): `error` says where.
        Failed = "failed",
        /// The design cannot be built: `error` says why.
        Infeasible = "infeasible",
    }
}

impl Status {
    /// Key in [`STATUSES`].
    pub(crate) fn key(self) -> i32 {
        self.index() as i32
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
            None => FaultMember::None.as_str().into(),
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
pub(crate) fn param_type(kind: ParamKind) -> DataType {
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
pub(crate) fn param_column<'a>(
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
        use super::columns::jobs;
        let mut fields: Vec<Field> = jobs::HEAD.iter().map(Column::field).collect();
        let stage_cols: Vec<String> = (1..=stages)
            .flat_map(|s| jobs::STAGE.iter().map(move |c| c.for_stage(s)))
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
            fields.extend(jobs::TOLERANCES.iter().map(Column::field));
        }
        for s in 1..=stages {
            for c in jobs::STAGE {
                if c != jobs::STAGE_NOMINAL_GROUP || tolerances {
                    fields.push(c.stage_field(s));
                }
            }
        }
        if lumped {
            fields.extend(jobs::LUMPED.iter().map(Column::field));
        }
        let stage_fixed = (1..=stages)
            .map(|s| {
                let swept = |c: Column| params.iter().any(|(n, _)| *n == c.for_stage(s));
                [swept(jobs::STAGE_PLANETS), swept(jobs::STAGE_RING_TEETH)]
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
                STATUSES,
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
            let swept_int = |r: &JobRow, c: Column| {
                self.params
                    .iter()
                    .position(|(n, _)| *n == c.for_stage(s + 1))
                    .and_then(|a| r.params[a].as_int())
            };
            cols.push(dict(
                rows.iter()
                    .map(|r| st(r).map(|x| group_key(x.group)))
                    .collect(),
                GROUPS,
            )?);
            if self.tolerances {
                cols.push(dict(
                    rows.iter()
                        .map(|r| r.nominal_groups.get(s).copied().flatten().map(group_key))
                        .collect(),
                    GROUPS,
                )?);
            }
            cols.push(Arc::new(Int64Array::from_iter(rows.iter().map(|r| {
                if self.stage_fixed[s][0] {
                    swept_int(r, columns::jobs::STAGE_PLANETS)
                } else {
                    st(r).map(|x| x.planets)
                }
            }))));
            cols.push(Arc::new(Int64Array::from_iter(rows.iter().map(|r| {
                if self.stage_fixed[s][1] {
                    swept_int(r, columns::jobs::STAGE_RING_TEETH)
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
        for m in ModelKind::all() {
            assert_eq!(MODELS[m.key() as usize], m.as_str());
        }
        assert_eq!(MODELS.len(), ModelKind::all().count());
        for s in [Status::Ok, Status::Failed, Status::Infeasible] {
            assert_eq!(STATUSES[s.key() as usize], s.as_str());
        }
        for g in [Group::A, Group::B, Group::C, Group::D] {
            assert_eq!(GROUPS[group_key(g) as usize], g.as_str());
        }
    }
}
