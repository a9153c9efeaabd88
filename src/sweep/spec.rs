//! Sweep specs: the TOML file of docs/reference/spec.md, parsed, checked and normalised.
//!
//! ```toml
//! name = "ring-teeth-vs-spacing"
//! base = "feki2017-case1"          # preset, or a gearbox TOML path (relative to the spec)
//! models = ["phenomenological"]
//! design = "grid"                  # grid | zip | random | lhs | sobol
//! samples = 1000                   # random / lhs / sobol only
//! seed = 7
//!
//! [gearbox]                        # optional: fixed overrides of the base for every job
//! assembly = "warn"
//!
//! [[axis]]
//! param = "stage1.ring_teeth"
//! values = [150, 151, 152, 153]
//!
//! [[axis]]
//! param = "stage1.ring_mesh_stiffness"
//! range = { from = 1.0e8, to = 5.0e8, steps = 5, scale = "log" }
//!
//! [output]
//! harmonics = 3
//! sidebands = 6
//! intermod = 3
//! faults = 6                       # fault orders r = -6..6 of a stage with a sun or planet fault
//! keep_cancelled = false           # also write lines the planet phasing cancels
//! signals = { rate = 20000.0, seconds = 0.5 }   # optional: each job's time signals
//! ```
//!
//! Checks made before anything runs (each error names the file, the field and the value):
//! unknown keys; unknown parameter paths (with the nearest valid ones); value types; each
//! axis value's own domain (teeth 3..10000, positive stiffness, angles in [0, 360), ...);
//! ranges (`steps` needed by grid and zip, positive bounds for `scale = "log"`, integer
//! parameters landing on integers); zip axes of equal length; `samples` for sampled designs.
//! Conditions that involve several parameters (ring larger than sun, one angle per planet,
//! assembly) are checked per job: such jobs are `infeasible`, with the reason.
//!
//! Sampled designs map a point `u` of the unit cube to each axis: a `values` axis takes
//! `values[floor(u len)]`; a `range` axis with `steps` takes one of its steps the same way;
//! a `range` axis without `steps` is continuous (uniform, or log-uniform with
//! `scale = "log"`; integer parameters uniform over the integers of `[from, to]`).

use super::axis::{check_axis, RawAxis};
pub use super::axis::{Axis, Levels};
pub use super::design::DesignKind;
use super::spec_error::{Ctx, SpecError, MAX_JOBS};
use super::tolerance::check_tolerances;
pub use super::tolerance::{Spread, Tolerance, Tolerances};
use crate::gearbox::{self, overrides, Gearbox, Source};
use crate::spectrum::OutputRange;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

pub use crate::models::ModelKind;

/// What a sweep writes and how its parts are cut.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OutputSpec {
    /// Which lines (harmonics, sidebands, intermodulation orders).
    #[serde(skip)]
    pub range: OutputRange,
    /// Also write lines whose phasing factor is zero to rounding.
    pub keep_cancelled: bool,
    /// A part file is committed once it holds this many sideband rows...
    pub part_rows: u64,
    /// ... or has been open this long (seconds, `[output] commit_every_s`, default 10;
    /// `part_seconds` is its older name), whichever comes first: a kill loses at most about
    /// this much finished work. Part boundaries then depend on timing, the rows do not.
    pub commit_every_s: f64,
    /// Rows per Parquet row group.
    pub row_group_rows: u64,
    /// Each job's time signals in a `signals` table (`[output] signals`), if asked for.
    pub signals: Option<SignalSpec>,
}

/// `[output] signals = { rate = HZ, seconds = S, noise_snr_db = X, seed = N }`: every ok
/// job writes its sensor signal and tachometer channel per model to the `signals` table
/// ([`crate::store::signals`], [`crate::signal`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SignalSpec {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// Length, seconds.
    pub seconds: f64,
    /// Samples per signal, `round(rate seconds)`.
    pub samples: usize,
    /// White Gaussian noise at this SNR, dB (none if not given).
    pub noise_snr_db: Option<f64>,
    /// Seed of the noise (default 0).
    pub seed: u64,
    /// `dtype = "float32"`: the `sensor` and `tach` lists are Float32 (half the bytes; the
    /// values are the float64 ones rounded). Default float64. Part of the spec hash only when
    /// set, so that specs without it keep theirs.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub float32: bool,
}

/// A checked sweep spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// The spec file, as named by the user.
    pub file: PathBuf,
    /// The spec text as given.
    pub text: String,
    /// Sweep name (`name`, or the spec file's stem).
    pub name: String,
    /// The base as written (preset name or path).
    pub base: String,
    /// The base gearbox with the spec's `[gearbox]` overrides applied (checked: it validates).
    pub base_gearbox: Gearbox,
    /// [`Spec::base_gearbox`] as a TOML tree (part of the resolved spec and its hash).
    pub base_tree: Table,
    /// Models to run.
    pub models: Vec<ModelKind>,
    /// How axes combine.
    pub design: DesignKind,
    /// Sample count (sampled designs).
    pub samples: Option<u64>,
    /// Seed of sampled designs.
    pub seed: u64,
    /// The checked axes, in spec order.
    pub axes: Vec<Axis>,
    /// What is written, and how parts are cut.
    pub output: OutputSpec,
    /// Monte Carlo draws of manufacturing errors around every design point (`[tolerances]`).
    pub tolerances: Option<Tolerances>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    #[serde(default)]
    name: Option<String>,
    base: String,
    #[serde(default)]
    models: Option<Vec<String>>,
    #[serde(default)]
    design: Option<DesignKind>,
    #[serde(default)]
    samples: Option<i64>,
    #[serde(default)]
    seed: Option<i64>,
    #[serde(default)]
    gearbox: Option<Table>,
    #[serde(default)]
    axis: Vec<RawAxis>,
    #[serde(default)]
    output: RawOutput,
    #[serde(default)]
    tolerances: Option<Table>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RawOutput {
    harmonics: i64,
    sidebands: i64,
    intermod: i64,
    faults: i64,
    keep_cancelled: bool,
    part_rows: i64,
    #[serde(alias = "part_seconds")]
    commit_every_s: f64,
    row_group_rows: i64,
    signals: Option<RawSignals>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSignals {
    rate: f64,
    seconds: f64,
    #[serde(default)]
    noise_snr_db: Option<f64>,
    #[serde(default)]
    seed: Option<i64>,
    #[serde(default)]
    dtype: Option<String>,
}

impl Default for RawOutput {
    fn default() -> Self {
        RawOutput {
            harmonics: 3,
            sidebands: 6,
            intermod: 3,
            faults: i64::from(crate::spectrum::line::DEFAULT_FAULT_ORDERS),
            keep_cancelled: false,
            part_rows: 4_000_000,
            commit_every_s: DEFAULT_COMMIT_EVERY_S,
            row_group_rows: 1_000_000,
            signals: None,
        }
    }
}

/// Default of `[output] commit_every_s`: parts commit at least this often (seconds).
pub const DEFAULT_COMMIT_EVERY_S: f64 = 10.0;

/// Most signal samples one job of a sweep writes (both channels, every model): 64 MB.
pub const MAX_SWEEP_SIGNAL_VALUES: usize = 1 << 23;

impl Spec {
    /// Whether a job of the sweep may have a tooth fault: the base gearbox has one, or an
    /// axis or tolerance varies a fault parameter. Such sweeps size their buffers and row
    /// groups for the fault orders too ([`OutputRange::line_count_with_faults`]).
    pub fn may_have_faults(&self) -> bool {
        self.base_gearbox
            .stages()
            .any(|s| s.fault_member != crate::gearbox::FaultMember::None && s.fault_depth != 0.0)
            || self.axes.iter().any(|a| a.resolved().info().fault)
            || self
                .tolerances
                .as_ref()
                .is_some_and(|t| t.entries.iter().any(|e| e.resolved.info().fault))
    }

    /// Lines per job at most, for sizing chunks and row groups.
    pub fn lines_per_job(&self) -> usize {
        if self.may_have_faults() {
            self.output.range.line_count_with_faults(2)
        } else {
            self.output.range.line_count(2)
        }
    }

    /// What is suspicious about the spec without refusing it, one line each (`plan` and `run`
    /// print them on stderr): the base design's warnings ([`gearbox::design_warnings`]: a mesh
    /// frequency above 20 kHz, a preset's bodies on other gears) and every range axis whose
    /// endpoints are equal ([`Axis::warning`]).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Ok(d) = self.base_gearbox.validate() {
            out.extend(
                gearbox::design_warnings(&d)
                    .into_iter()
                    .map(|w| format!("base {}: {w}", self.base)),
            );
        }
        let others = self.axes.len() > 1;
        out.extend(self.axes.iter().filter_map(|a| a.warning(others)));
        out
    }

    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Spec, SpecError> {
        let file = path.display().to_string();
        let ctx = Ctx { file: &file };
        let text = std::fs::read_to_string(path)
            .map_err(|e| ctx.err("", None, format!("cannot read: {e}")))?;
        Spec::parse(path, &text)
    }

    /// Parses and checks spec text; `path` names it and anchors relative base paths.
    pub fn parse(path: &Path, text: &str) -> Result<Spec, SpecError> {
        let file = path.display().to_string();
        let ctx = Ctx { file: &file };
        let tree: Table = text.parse().map_err(|e: toml::de::Error| {
            let at = e
                .span()
                .map(|s| {
                    let (l, c) = gearbox::line_col(text, s.start);
                    format!("line {l}, column {c}")
                })
                .unwrap_or_default();
            ctx.err(at, None, format!("invalid TOML: {}", e.message().trim()))
        })?;
        // A gearbox file given where a sweep spec is expected: say what to do with it.
        // (A gearbox file's sections: the models' own are named by the models.)
        let gearbox_keys = [
            "stage1",
            "stage2",
            "extends",
            "input_speed_hz",
            "coupling",
            "classification",
            ModelKind::Lumped.as_str(),
            ModelKind::Phenomenological.as_str(),
        ];
        if !tree.contains_key("base") && gearbox_keys.iter().any(|k| tree.contains_key(*k)) {
            return Err(ctx.err(
                "",
                None,
                format!(
                    "this is a gearbox file; use it as `base` in a sweep spec (base = \"{}\")",
                    path.file_name()
                        .map_or(file.clone(), |n| n.to_string_lossy().into_owned())
                ),
            ));
        }
        let raw: RawSpec = serde_path_to_error::deserialize(Value::Table(tree)).map_err(|e| {
            let field = e.path().to_string();
            let msg = e.into_inner().message().trim().to_string();
            ctx.err(if field == "." { String::new() } else { field }, None, msg)
        })?;

        // Base gearbox.
        let base_gearbox = base_gearbox(&ctx, path, &raw.base, raw.gearbox)?;
        let base_tree = gearbox::to_tree(&base_gearbox);

        // Models.
        let models = match raw.models {
            None => vec![ModelKind::Phenomenological],
            Some(ms) => {
                if ms.is_empty() {
                    return Err(ctx.err(
                        "models",
                        Some("[]".into()),
                        "name at least one model: phenomenological",
                    ));
                }
                let mut out = Vec::new();
                for (i, m) in ms.iter().enumerate() {
                    let kind = ModelKind::from_name(m).ok_or_else(|| {
                        ctx.err(
                            format!("models[{i}]"),
                            Some(format!("\"{m}\"")),
                            format!("unknown model; models: {}", ModelKind::names()),
                        )
                    })?;
                    if out.contains(&kind) {
                        return Err(ctx.err(
                            format!("models[{i}]"),
                            Some(format!("\"{m}\"")),
                            "listed twice",
                        ));
                    }
                    out.push(kind);
                }
                out
            }
        };

        let design = raw.design.unwrap_or(DesignKind::Grid);
        let samples = match (design.sampled(), raw.samples) {
            (true, None) => {
                return Err(ctx.err(
                    "samples",
                    None,
                    format!("design \"{}\" needs samples = N", design.as_str()),
                ))
            }
            (true, Some(n)) if !(1..=MAX_JOBS as i64).contains(&n) => {
                return Err(ctx.err(
                    "samples",
                    Some(n.to_string()),
                    format!("must be from 1 to {MAX_JOBS}"),
                ))
            }
            (true, Some(n)) => Some(n as u64),
            (false, Some(n)) => {
                return Err(ctx.err(
                    "samples",
                    Some(n.to_string()),
                    format!(
                    "only random, lhs, sobol and saltelli designs take samples (design is \"{}\")",
                    design.as_str()
                ),
                ))
            }
            (false, None) => None,
        };
        let seed = match raw.seed {
            Some(s) if s < 0 => {
                return Err(ctx.err(
                    "seed",
                    Some(s.to_string()),
                    "must be a non-negative integer",
                ))
            }
            Some(s) => s as u64,
            None => 0,
        };

        // Axes.
        let mut axes: Vec<Axis> = Vec::new();
        for (i, a) in raw.axis.into_iter().enumerate() {
            let axis = check_axis(&ctx, i, a, design)?;
            if axes.iter().any(|b| b.param == axis.param) {
                return Err(ctx.err(
                    format!("axis[{i}].param"),
                    Some(format!("\"{}\"", axis.param)),
                    "this parameter already has an axis",
                ));
            }
            axes.push(axis);
        }
        match design {
            DesignKind::Zip => {
                if let Some(first) = axes.first() {
                    for (i, a) in axes.iter().enumerate() {
                        if a.len() != first.len() {
                            return Err(ctx.err(
                                format!("axis[{i}]"),
                                None,
                                format!(
                                    "zip needs axes of one length: axis[0] ({}) has {}, axis[{i}] ({}) has {}",
                                    first.param,
                                    first.len().unwrap_or(0),
                                    a.param,
                                    a.len().unwrap_or(0)
                                ),
                            ));
                        }
                    }
                }
            }
            DesignKind::Sobol if axes.len() > super::sampling::SOBOL_DIMENSIONS => {
                return Err(ctx.err(
                    "axis",
                    None,
                    format!(
                        "sobol supports at most {} axes ({} given); use lhs or random",
                        super::sampling::SOBOL_DIMENSIONS,
                        axes.len()
                    ),
                ))
            }
            DesignKind::Saltelli
                if axes.is_empty() || 2 * axes.len() > super::sampling::SOBOL_DIMENSIONS =>
            {
                return Err(ctx.err(
                    "axis",
                    None,
                    format!(
                        "saltelli needs 1 to {} axes ({} given)",
                        super::sampling::SOBOL_DIMENSIONS / 2,
                        axes.len()
                    ),
                ))
            }
            DesignKind::Saltelli => {
                let n = samples.unwrap_or(1);
                if n.checked_mul(axes.len() as u64 + 2)
                    .is_none_or(|c| c > MAX_JOBS)
                {
                    return Err(ctx.err(
                        "samples",
                        Some(n.to_string()),
                        format!("saltelli runs samples x (axes + 2) jobs: more than {MAX_JOBS}"),
                    ));
                }
            }
            _ => {}
        }
        if design == DesignKind::Grid {
            let mut count: u64 = 1;
            for a in &axes {
                count = count.saturating_mul(a.len().unwrap_or(1));
            }
            if count > MAX_JOBS {
                return Err(ctx.err(
                    "axis",
                    None,
                    format!("the grid has more than {MAX_JOBS} jobs"),
                ));
            }
        }

        // Output.
        let o = raw.output;
        let range = OutputRange::new(o.harmonics, o.sidebands, o.intermod)
            .and_then(|r| r.with_faults(o.faults))
            .map_err(|e| {
                ctx.err(
                    format!("output.{}", e.setting),
                    Some(e.value.to_string()),
                    format!("must be from {} to {}", e.lo, e.hi),
                )
            })?;
        if !(1000..=1_000_000_000).contains(&o.part_rows) {
            return Err(ctx.err(
                "output.part_rows",
                Some(o.part_rows.to_string()),
                "must be from 1000 to 1e9",
            ));
        }
        if !(1000..=100_000_000).contains(&o.row_group_rows) {
            return Err(ctx.err(
                "output.row_group_rows",
                Some(o.row_group_rows.to_string()),
                "must be from 1000 to 1e8",
            ));
        }
        if !(o.commit_every_s.is_finite() && o.commit_every_s > 0.0) {
            return Err(ctx.err(
                "output.commit_every_s",
                Some(o.commit_every_s.to_string()),
                "must be a number of seconds above 0",
            ));
        }
        let signals = match o.signals {
            None => None,
            Some(g) => {
                let samples = crate::signal::sample_count(g.rate, g.seconds).map_err(|e| {
                    let (field, value) = if !(g.rate.is_finite() && g.rate > 0.0) {
                        ("rate".to_string(), g.rate.to_string())
                    } else if !(g.seconds.is_finite() && g.seconds > 0.0) {
                        ("seconds".to_string(), g.seconds.to_string())
                    } else {
                        (
                            "rate x seconds".to_string(),
                            format!("{} x {}", g.rate, g.seconds),
                        )
                    };
                    ctx.err(format!("output.signals.{field}"), Some(value), e)
                })?;
                // Every in-flight chunk holds one job's signals at least (both channels,
                // every model): bounded, so that memory stays flat.
                let per_job = 2 * samples * models.len().max(1);
                if per_job > MAX_SWEEP_SIGNAL_VALUES {
                    return Err(ctx.err(
                        "output.signals",
                        Some(format!("{} Hz x {} s", g.rate, g.seconds)),
                        format!(
                            "{samples} samples a signal: at most {} per job (both channels, {} \
                             model(s)); shorten it, or write single signals with `gearsweep signal`",
                            MAX_SWEEP_SIGNAL_VALUES / (2 * models.len().max(1)),
                            models.len().max(1)
                        ),
                    ));
                }
                if let Some(x) = g.noise_snr_db.filter(|x| !x.is_finite()) {
                    return Err(ctx.err(
                        "output.signals.noise_snr_db",
                        Some(x.to_string()),
                        "must be a finite number of dB",
                    ));
                }
                if let Some(x) = g.seed.filter(|x| *x < 0) {
                    return Err(ctx.err(
                        "output.signals.seed",
                        Some(x.to_string()),
                        "must be a whole number from 0",
                    ));
                }
                let float32 = match g.dtype.as_deref() {
                    None | Some("float64") => false,
                    Some("float32") => true,
                    Some(other) => {
                        return Err(ctx.err(
                            "output.signals.dtype",
                            Some(format!("\"{other}\"")),
                            "must be \"float64\" (the default) or \"float32\"",
                        ))
                    }
                };
                Some(SignalSpec {
                    rate_hz: g.rate,
                    seconds: g.seconds,
                    samples,
                    noise_snr_db: g.noise_snr_db,
                    seed: g.seed.unwrap_or(0) as u64,
                    float32,
                })
            }
        };
        let tolerances = match raw.tolerances {
            None => None,
            Some(t) => Some(check_tolerances(&ctx, t, &base_gearbox)?),
        };
        if let Some(t) = &tolerances {
            let points = match design {
                DesignKind::Grid => axes
                    .iter()
                    .fold(1u64, |c, a| c.saturating_mul(a.len().unwrap_or(1))),
                DesignKind::Zip => axes.first().and_then(Axis::len).unwrap_or(1),
                DesignKind::Saltelli => samples.unwrap_or(1).saturating_mul(axes.len() as u64 + 2),
                _ => samples.unwrap_or(1),
            };
            if points
                .checked_mul(t.replicates)
                .is_none_or(|c| c > MAX_JOBS)
            {
                return Err(ctx.err(
                    "tolerances.replicates",
                    Some(t.replicates.to_string()),
                    format!("design points x replicates is more than {MAX_JOBS} jobs"),
                ));
            }
        }
        let output = OutputSpec {
            range,
            keep_cancelled: o.keep_cancelled,
            part_rows: o.part_rows as u64,
            commit_every_s: o.commit_every_s,
            row_group_rows: o.row_group_rows as u64,
            signals,
        };
        Ok(Spec {
            file: path.to_path_buf(),
            text: text.to_string(),
            name: raw.name.unwrap_or_else(|| {
                path.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            }),
            base: raw.base,
            base_gearbox,
            base_tree,
            models,
            design,
            samples,
            seed,
            axes,
            output,
            tolerances,
        })
    }

    /// The resolved spec as JSON: everything that decides the jobs and their results.
    pub fn resolved_json(&self) -> serde_json::Value {
        let mut v = serde_json::json!({
            "name": self.name,
            "base": self.base,
            "base_gearbox": serde_json::to_value(&self.base_tree).unwrap_or_default(),
            "models": self.models,
            "design": self.design,
            "samples": self.samples,
            "seed": self.seed,
            "axes": self.axes,
            "output": {
                "harmonics": self.output.range.harmonics,
                "sidebands": self.output.range.sidebands,
                "intermod": self.output.range.intermod,
                "faults": self.output.range.faults,
                "keep_cancelled": self.output.keep_cancelled,
            },
            "gearsweep_version": env!("CARGO_PKG_VERSION"),
            "format_version": crate::store::FORMAT_VERSION,
        });
        // Only when given, so that the hash of a spec without tolerances is unchanged.
        if let (Some(t), Some(obj)) = (&self.tolerances, v.as_object_mut()) {
            obj.insert(
                "tolerances".into(),
                serde_json::to_value(t).unwrap_or_default(),
            );
        }
        // Likewise the signals: a spec without them keeps its hash.
        if let (Some(g), Some(out)) = (
            &self.output.signals,
            v.get_mut("output").and_then(|o| o.as_object_mut()),
        ) {
            out.insert(
                "signals".into(),
                serde_json::to_value(g).unwrap_or_default(),
            );
        }
        v
    }

    /// A stable hash of [`Spec::resolved_json`] (FNV-1a 64, hex): a resumed or sharded run
    /// must have the same.
    pub fn hash(&self) -> String {
        let text = self.resolved_json().to_string();
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in text.as_bytes() {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{h:016x}")
    }
}

fn base_gearbox(
    ctx: &Ctx<'_>,
    spec_path: &Path,
    base: &str,
    fixed: Option<Table>,
) -> Result<Gearbox, SpecError> {
    let source = if gearbox::preset(base).is_some() {
        Source::Preset(base.to_string())
    } else {
        let p = spec_path.parent().unwrap_or(Path::new(".")).join(base);
        if !p.is_file() {
            return Err(ctx.err(
                "base",
                Some(format!("\"{base}\"")),
                format!(
                    "neither a preset ({}) nor a gearbox file ({} not found)",
                    gearbox::PRESET_NAMES.join(", "),
                    p.display()
                ),
            ));
        }
        Source::File(p)
    };
    let mut gb = gearbox::source_gearbox(&source)
        .map_err(|e| ctx.err("base", Some(format!("\"{base}\"")), e.to_string()))?;
    if let Some(fixed) = fixed {
        let sets = overrides::table_overrides(&fixed);
        for o in &sets {
            gearbox::registry::resolve(&o.path)
                .map_err(|m| ctx.err(format!("gearbox.{}", o.path), None, m.to_string()))?;
        }
        overrides::apply(&mut gb, &sets).map_err(|e| {
            let field = match &e {
                gearbox::ParamError::WrongType { path, .. }
                | gearbox::ParamError::BadChoice { path, .. }
                | gearbox::ParamError::NoStage { path }
                | gearbox::ParamError::Unknown { path, .. } => format!("gearbox.{path}"),
            };
            ctx.err(field, None, e.to_string())
        })?;
    }
    gb.validate().map_err(|e| {
        ctx.err(
            "base",
            Some(format!("\"{base}\"")),
            format!("the base gearbox is invalid: {e}"),
        )
    })?;
    Ok(gb)
}
