//! One definition per column of the dataset's tables (`jobs`, `sidebands`, `signals`): name,
//! Arrow type, nullability, unit and a one-line doc. The schemas, the writers, the readers,
//! `docs/dataset.md` (its tables are [`markdown`] of these, checked by a test) and the
//! Parquet field metadata (`unit`) all take them from here, so a column is named once.
//!
//! Columns repeated per stage are templates whose name holds `S` (`stageS_group`):
//! [`Column::for_stage`] names stage `s`'s. The `jobs` table also has one column per swept
//! parameter and per toleranced parameter, named after the parameter (the registry owns
//! those names and kinds).

use crate::models::ModelKind;
use arrow_schema::{DataType, Field};
use std::collections::HashMap;
use std::sync::Arc;

/// The Arrow type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    /// `uint64`.
    UInt64,
    /// `uint8`.
    UInt8,
    /// `uint16`.
    UInt16,
    /// `int32`.
    Int32,
    /// `int64`.
    Int64,
    /// `float64`.
    Float64,
    /// `string`.
    Utf8,
    /// `dictionary<int32, string>` over a fixed list of values (pandas `category`, polars
    /// `Categorical`).
    Label,
    /// `list<float64>`.
    FloatList,
}

impl ColumnType {
    /// The Arrow data type.
    pub fn data_type(self) -> DataType {
        match self {
            ColumnType::UInt64 => DataType::UInt64,
            ColumnType::UInt8 => DataType::UInt8,
            ColumnType::UInt16 => DataType::UInt16,
            ColumnType::Int32 => DataType::Int32,
            ColumnType::Int64 => DataType::Int64,
            ColumnType::Float64 => DataType::Float64,
            ColumnType::Utf8 => DataType::Utf8,
            ColumnType::Label => {
                DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
            }
            ColumnType::FloatList => {
                DataType::List(Arc::new(Field::new("item", DataType::Float64, true)))
            }
        }
    }

    /// How `docs/dataset.md` writes the type.
    pub fn doc_name(self) -> &'static str {
        match self {
            ColumnType::UInt64 => "uint64",
            ColumnType::UInt8 => "uint8",
            ColumnType::UInt16 => "uint16",
            ColumnType::Int32 => "int32",
            ColumnType::Int64 => "int64",
            ColumnType::Float64 => "float64",
            ColumnType::Utf8 => "string",
            ColumnType::Label => "dictionary<int32, string>",
            ColumnType::FloatList => "list<float64>",
        }
    }
}

/// One column of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// Its name (a template with `S` for the stage where [`Column::per_stage`]).
    pub name: &'static str,
    /// Its type.
    pub ty: ColumnType,
    /// Whether it may hold nulls.
    pub nullable: bool,
    /// Its unit (empty: none), written to the Parquet field metadata as `unit`.
    pub unit: &'static str,
    /// Per model, where the unit depends on the row's model (the `amplitude`): written to
    /// the field metadata as `unit.MODEL` ([`model_unit_key`]) next to `unit`, which then
    /// names them all (`1 (phenomenological); N (lumped)`). Empty for other columns.
    pub model_units: &'static [(ModelKind, &'static str)],
    /// What it holds, one line.
    pub doc: &'static str,
}

/// The Parquet (Arrow) field metadata key of a column's unit.
pub const UNIT_KEY: &str = "unit";

/// The field metadata key of a column's unit for the rows of model `m`: `unit.lumped`.
pub fn model_unit_key(m: ModelKind) -> String {
    format!("{UNIT_KEY}.{}", m.as_str())
}

/// The amplitude's name with model `m`'s unit, as tables and axes show it: `amplitude, N`,
/// or `amplitude (dimensionless, relative)` for the unit `1`.
pub fn amplitude_label(m: ModelKind) -> String {
    match amplitude_unit(m).0 {
        "1" => format!("{} (dimensionless, relative)", sidebands::AMPLITUDE.name),
        u => format!("{}, {u}", sidebands::AMPLITUDE.name),
    }
}

/// The `amplitude` column's unit per model ([`amplitude_unit`]).
const AMPLITUDE_UNITS: &[(ModelKind, &str)] =
    &[(ModelKind::Phenomenological, "1"), (ModelKind::Lumped, "N")];

/// The unit of a line's amplitude in model `m`'s rows, and what the amplitude is:
/// phenomenological `1` (dimensionless: the load-share weighted relative mesh-stiffness
/// fluctuation through the transmission window, relative to the mean mesh stiffness), lumped
/// `N` (the dynamic ring-mesh forces of the stage's planets through the transmission window).
/// The `amplitude` column's [`Column::model_units`] are these units.
pub fn amplitude_unit(m: ModelKind) -> (&'static str, &'static str) {
    let unit = AMPLITUDE_UNITS
        .iter()
        .find(|(k, _)| *k == m)
        .map_or("", |(_, u)| u);
    match m {
        ModelKind::Phenomenological => (
            unit,
            "dimensionless, relative: the load-share weighted relative mesh-stiffness fluctuation seen through the transmission window",
        ),
        ModelKind::Lumped => (
            unit,
            "newtons: the dynamic ring-mesh forces of the stage's planets seen through the transmission window",
        ),
    }
}

impl Column {
    const fn new(
        name: &'static str,
        ty: ColumnType,
        nullable: bool,
        unit: &'static str,
        doc: &'static str,
    ) -> Column {
        Column {
            name,
            ty,
            nullable,
            unit,
            model_units: &[],
            doc,
        }
    }

    /// The column with units per model ([`Column::model_units`]).
    const fn with_model_units(self, model_units: &'static [(ModelKind, &'static str)]) -> Column {
        Column {
            model_units,
            ..self
        }
    }

    /// Whether the name is a per-stage template (`stageS_...`).
    pub fn per_stage(&self) -> bool {
        self.name.starts_with("stageS_")
    }

    /// The name of stage `s`'s column of a per-stage template (the name itself otherwise).
    pub fn for_stage(&self, s: usize) -> String {
        match self.name.strip_prefix("stageS_") {
            Some(rest) => format!("stage{s}_{rest}"),
            None => self.name.to_string(),
        }
    }

    /// The Arrow field, named `name`, with the unit in its metadata.
    pub fn field_named(&self, name: impl Into<String>) -> Field {
        let f = Field::new(name, self.ty.data_type(), self.nullable);
        if self.unit.is_empty() {
            return f;
        }
        let mut meta = HashMap::from([(UNIT_KEY.to_string(), self.unit.to_string())]);
        for (m, u) in self.model_units {
            meta.insert(model_unit_key(*m), u.to_string());
        }
        f.with_metadata(meta)
    }

    /// The Arrow field of a column that is not per stage.
    pub fn field(&self) -> Field {
        self.field_named(self.name)
    }

    /// The Arrow field of stage `s`'s column.
    pub fn stage_field(&self, s: usize) -> Field {
        self.field_named(self.for_stage(s))
    }
}

use ColumnType::{Float64, FloatList, Int32, Int64, Label, UInt16, UInt64, UInt8, Utf8};

/// `job_id`: in all three tables.
pub const JOB_ID: Column = Column::new("job_id", UInt64, false, "", "the job's index in the plan");
/// `model`: in `sidebands` and `signals`.
pub const MODEL: Column = Column::new(
    "model",
    Label,
    false,
    "",
    "the model that computed the row: phenomenological or lumped",
);

/// The `sidebands` table: one row per line of a job and model.
pub mod sidebands {
    use super::*;

    /// `job_id`.
    pub const JOB_ID: Column = super::JOB_ID;
    /// `model`.
    pub const MODEL: Column = super::MODEL;
    /// `stage`.
    pub const STAGE: Column = Column::new(
        "stage",
        UInt8,
        false,
        "",
        "the stage whose mesh the line belongs to, 1 or 2",
    );
    /// `group`.
    pub const GROUP: Column = Column::new(
        "group",
        Label,
        false,
        "",
        "the stage's planetary group: A, B, C or D",
    );
    /// `k`.
    pub const K: Column = Column::new("k", Int32, false, "", "mesh harmonic of the stage");
    /// `q`.
    pub const Q: Column = Column::new("q", Int32, false, "", "carrier sideband order");
    /// `l`.
    pub const L: Column = Column::new(
        "l",
        Int32,
        false,
        "",
        "mesh order of the other stage (stage 1: the stage-2 modulation; stage 2, lumped: the stage-1 order its forces carry)",
    );
    /// `r`.
    pub const R: Column = Column::new(
        "r",
        Int32,
        false,
        "",
        "order of the stage's tooth-fault frequency (0: fault-free; absent in format-1 parts, read as 0)",
    );
    /// `freq_hz`.
    pub const FREQ_HZ: Column = Column::new(
        "freq_hz",
        Float64,
        false,
        "Hz",
        "frequency in the inertial frame",
    );
    /// `amplitude`.
    pub const AMPLITUDE: Column = Column::new(
        "amplitude",
        Float64,
        false,
        "1 (phenomenological); N (lumped)",
        "single-sided amplitude at the sensor, in the row's model's unit (field metadata `unit.phenomenological` = `1`: dimensionless, relative to the mean mesh stiffness; `unit.lumped` = `N`: ring-mesh force)",
    )
    .with_model_units(super::AMPLITUDE_UNITS);
    /// `phase_rad`.
    pub const PHASE_RAD: Column = Column::new(
        "phase_rad",
        Float64,
        false,
        "rad",
        "phase of A cos(2 pi f t + phi), t = 0 when planet 1 is at the sensor angle",
    );
    /// `phasing`.
    pub const PHASING: Column = Column::new(
        "phasing",
        Float64,
        false,
        "",
        "planet phasing factor |sum W_i e^(-j phase_i)| / sum W_i, 0 to 1",
    );

    /// `sensor`.
    pub const SENSOR: Column = Column::new(
        "sensor",
        UInt8,
        false,
        "",
        "the sensor's index in sensor.angles_deg (0 with one sensor; absent before format 3, read as 0)",
    );
    /// `sensor_amplitude`.
    pub const SENSOR_AMPLITUDE: Column = Column::new(
        "sensor_amplitude",
        Float64,
        false,
        "1 (phenomenological); N (lumped)",
        "what the sensor reads at the row's frequency: the complex sum of every term of the job's model there, both stages and every label (absent before format 3, read as amplitude)",
    )
    .with_model_units(super::AMPLITUDE_UNITS);
    /// `sensor_phase_rad`.
    pub const SENSOR_PHASE_RAD: Column = Column::new(
        "sensor_phase_rad",
        Float64,
        false,
        "rad",
        "phase of that sum (absent before format 3, read as phase_rad)",
    );
    /// `shared`.
    pub const SHARED: Column = Column::new(
        "shared",
        UInt16,
        false,
        "",
        "how many rows of the job, model and sensor are at the row's frequency (1: the line is alone; absent before format 3, read as 1)",
    );

    /// Every column, in schema order.
    pub const ALL: [Column; 16] = [
        JOB_ID,
        MODEL,
        STAGE,
        GROUP,
        K,
        Q,
        L,
        R,
        FREQ_HZ,
        AMPLITUDE,
        PHASE_RAD,
        PHASING,
        SENSOR,
        SENSOR_AMPLITUDE,
        SENSOR_PHASE_RAD,
        SHARED,
    ];
    /// The columns that describe a line (every column but `group`), in schema order.
    pub const LINE: [Column; 15] = [
        JOB_ID,
        MODEL,
        STAGE,
        K,
        Q,
        L,
        R,
        FREQ_HZ,
        AMPLITUDE,
        PHASE_RAD,
        PHASING,
        SENSOR,
        SENSOR_AMPLITUDE,
        SENSOR_PHASE_RAD,
        SHARED,
    ];
    /// Columns a part of an older format may lack, with what they read as: `r` (new in
    /// format version 2: an older part's lines are fault-free), the sensor columns (new in
    /// format 3: an older part has one sensor and reads each row as its own).
    pub const OPTIONAL: [(Column, Fallback); 5] = [
        (R, Fallback::Zero),
        (SENSOR, Fallback::Zero),
        (SENSOR_AMPLITUDE, Fallback::Copy(AMPLITUDE)),
        (SENSOR_PHASE_RAD, Fallback::Copy(PHASE_RAD)),
        (SHARED, Fallback::One),
    ];

    /// What a missing optional column reads as (`None`: the column is not optional).
    pub fn fallback(name: &str) -> Option<Fallback> {
        OPTIONAL
            .iter()
            .find(|(c, _)| c.name == name)
            .map(|&(_, f)| f)
    }

    /// What a column of [`OPTIONAL`] reads as in a part that lacks it.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub enum Fallback {
        /// Zeros.
        Zero,
        /// Ones.
        One,
        /// The values of another column of the part.
        Copy(Column),
    }
}

/// The `jobs` table: one row per job. Between `elapsed_s` and the per-stage columns come one
/// column per swept parameter, and with tolerances one per toleranced parameter without an
/// axis, then [`jobs::DESIGN_POINT`] and [`jobs::REPLICATE`].
pub mod jobs {
    use super::*;

    /// `job_id`.
    pub const JOB_ID: Column = super::JOB_ID;
    /// `status`.
    pub const STATUS: Column = Column::new("status", Label, false, "", "ok, failed or infeasible");
    /// `error`.
    pub const ERROR: Column = Column::new(
        "error",
        Utf8,
        true,
        "",
        "why the job failed or is infeasible (null when ok)",
    );
    /// `warnings`.
    pub const WARNINGS: Column = Column::new(
        "warnings",
        Utf8,
        true,
        "",
        "warnings, joined by '; ' (assembly problems under assembly = \"warn\")",
    );
    /// `elapsed_s`.
    pub const ELAPSED_S: Column =
        Column::new("elapsed_s", Float64, false, "s", "time spent on the job");
    /// `design_point` (sweeps with tolerances).
    pub const DESIGN_POINT: Column = Column::new(
        "design_point",
        UInt64,
        true,
        "",
        "tolerances: the job's design point",
    );
    /// `replicate` (sweeps with tolerances).
    pub const REPLICATE: Column = Column::new(
        "replicate",
        UInt64,
        true,
        "",
        "tolerances: the job's replicate of its design point",
    );
    /// `stageS_group`.
    pub const STAGE_GROUP: Column = Column::new(
        "stageS_group",
        Label,
        true,
        "",
        "the stage's planetary group: A, B, C or D (null where the design could not be built)",
    );
    /// `stageS_nominal_group` (sweeps with tolerances).
    pub const STAGE_NOMINAL_GROUP: Column = Column::new(
        "stageS_nominal_group",
        Label,
        true,
        "",
        "tolerances: the group of the design point without its errors",
    );
    /// `stageS_planets`.
    pub const STAGE_PLANETS: Column =
        Column::new("stageS_planets", Int64, true, "", "planet count N");
    /// `stageS_ring_teeth`.
    pub const STAGE_RING_TEETH: Column =
        Column::new("stageS_ring_teeth", Int64, true, "", "ring teeth Zr");
    /// `stageS_carrier_hz`.
    pub const STAGE_CARRIER_HZ: Column = Column::new(
        "stageS_carrier_hz",
        Float64,
        true,
        "Hz",
        "carrier frequency fc",
    );
    /// `stageS_mesh_hz`.
    pub const STAGE_MESH_HZ: Column = Column::new(
        "stageS_mesh_hz",
        Float64,
        true,
        "Hz",
        "mesh frequency fm = Zr fc",
    );
    /// `stageS_fault`.
    pub const STAGE_FAULT: Column = Column::new(
        "stageS_fault",
        Utf8,
        true,
        "",
        "the tooth fault in effect: none, sun, ring or planetN",
    );
    /// `lumped_steps`.
    pub const LUMPED_STEPS: Column = Column::new(
        "lumped_steps",
        UInt64,
        true,
        "",
        "lumped: Newmark steps taken (transient and record)",
    );
    /// `lumped_dof`.
    pub const LUMPED_DOF: Column = Column::new(
        "lumped_dof",
        UInt64,
        true,
        "",
        "lumped: degrees of freedom, 2 x (18 + 6N) for two stages of N planets",
    );
    /// `lumped_capacitance_fallbacks`.
    pub const LUMPED_CAPACITANCE_FALLBACKS: Column = Column::new(
        "lumped_capacitance_fallbacks",
        UInt64,
        true,
        "",
        "lumped: Newmark steps solved by LU after the fast path did not converge",
    );
    /// `lumped_method`.
    pub const LUMPED_METHOD: Column = Column::new(
        "lumped_method",
        Utf8,
        true,
        "",
        "lumped: the method that ran: harmonic-balance or newmark",
    );
    /// `lumped_harmonics_k`.
    pub const LUMPED_HARMONICS_K: Column = Column::new(
        "lumped_harmonics_k",
        UInt64,
        true,
        "",
        "harmonic balance: stage-1 mesh orders kept, |k| <= K1 (null for Newmark)",
    );
    /// `lumped_harmonics_l`.
    pub const LUMPED_HARMONICS_L: Column = Column::new(
        "lumped_harmonics_l",
        UInt64,
        true,
        "",
        "harmonic balance: stage-2 mesh orders kept, |l| <= L2 (null for Newmark)",
    );
    /// `lumped_iterations`.
    pub const LUMPED_ITERATIONS: Column = Column::new(
        "lumped_iterations",
        UInt64,
        true,
        "",
        "harmonic balance: GMRES iterations (null for Newmark)",
    );
    /// `lumped_residual`.
    pub const LUMPED_RESIDUAL: Column = Column::new(
        "lumped_residual",
        Float64,
        true,
        "",
        "harmonic balance: final relative residual (null for Newmark)",
    );

    /// The columns before the parameters, in schema order.
    pub const HEAD: [Column; 5] = [JOB_ID, STATUS, ERROR, WARNINGS, ELAPSED_S];
    /// The columns of sweeps with tolerances after the parameters.
    pub const TOLERANCES: [Column; 2] = [DESIGN_POINT, REPLICATE];
    /// The per-stage columns, in schema order (the nominal group only with tolerances).
    pub const STAGE: [Column; 7] = [
        STAGE_GROUP,
        STAGE_NOMINAL_GROUP,
        STAGE_PLANETS,
        STAGE_RING_TEETH,
        STAGE_CARRIER_HZ,
        STAGE_MESH_HZ,
        STAGE_FAULT,
    ];
    /// The columns of sweeps with the lumped model, in schema order.
    pub const LUMPED: [Column; 8] = [
        LUMPED_STEPS,
        LUMPED_DOF,
        LUMPED_CAPACITANCE_FALLBACKS,
        LUMPED_METHOD,
        LUMPED_HARMONICS_K,
        LUMPED_HARMONICS_L,
        LUMPED_ITERATIONS,
        LUMPED_RESIDUAL,
    ];
}

/// The optional `signals` table: one row per ok job, model and sensor of sweeps with
/// `[output] signals`.
pub mod signals {
    use super::*;

    /// `job_id`.
    pub const JOB_ID: Column = super::JOB_ID;
    /// `model`.
    pub const MODEL: Column = super::MODEL;
    /// `sensor_index` (the signal column is `sensor`).
    pub const SENSOR_INDEX: Column = Column::new(
        "sensor_index",
        UInt8,
        false,
        "",
        "the sensor's index in sensor.angles_deg (0 with one sensor); one row per sensor",
    );
    /// `rate_hz`.
    pub const RATE_HZ: Column = Column::new("rate_hz", Float64, false, "Hz", "sampling rate");
    /// `samples`.
    pub const SAMPLES: Column = Column::new(
        "samples",
        UInt64,
        false,
        "",
        "samples per signal, at t_n = n / rate_hz",
    );
    /// `noise_snr_db`.
    pub const NOISE_SNR_DB: Column = Column::new(
        "noise_snr_db",
        Float64,
        true,
        "dB",
        "signal-to-noise ratio of the added white noise (null without noise)",
    );
    /// `stageS_group`.
    pub const STAGE_GROUP: Column = super::jobs::STAGE_GROUP;
    /// `stageS_fault`.
    pub const STAGE_FAULT: Column = super::jobs::STAGE_FAULT;
    /// `stageS_fault_depth`.
    pub const STAGE_FAULT_DEPTH: Column = Column::new(
        "stageS_fault_depth",
        Float64,
        true,
        "",
        "the fault's depth (0 without a fault)",
    );
    /// `sensor`.
    pub const SENSOR: Column = Column::new(
        "sensor",
        FloatList,
        false,
        "",
        "the sensor signal, samples values (phenomenological: relative; lumped: N); list<float32> with signals.dtype = \"float32\"",
    );
    /// `tach`.
    pub const TACH: Column = Column::new(
        "tach",
        FloatList,
        false,
        "",
        "the tachometer signal (one pulse per input revolution), samples values; list<float32> with signals.dtype = \"float32\"",
    );

    /// The columns before the per-stage ones, in schema order.
    pub const HEAD: [Column; 6] = [JOB_ID, MODEL, SENSOR_INDEX, RATE_HZ, SAMPLES, NOISE_SNR_DB];
    /// The per-stage columns, in schema order.
    pub const STAGE: [Column; 3] = [STAGE_GROUP, STAGE_FAULT, STAGE_FAULT_DEPTH];
    /// The columns after the per-stage ones.
    pub const TAIL: [Column; 2] = [SENSOR, TACH];
}

/// The names of `columns`, in order.
pub const fn names<const N: usize>(columns: &[Column; N]) -> [&'static str; N] {
    let mut out = [""; N];
    let mut i = 0;
    while i < N {
        out[i] = columns[i].name;
        i += 1;
    }
    out
}

/// A Markdown table of `columns`: name, type, nullable, unit, meaning.
pub fn markdown(columns: &[Column]) -> String {
    let mut s =
        String::from("| column | type | nullable | unit | meaning |\n|---|---|---|---|---|\n");
    for c in columns {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            c.name,
            c.ty.doc_name(),
            if c.nullable { "yes" } else { "no" },
            c.unit,
            c.doc.replace('|', "\\|")
        ));
    }
    s
}
