//! Gearbox descriptions: the TOML/serde model, the paper's presets, overrides, validation into
//! a [`Design`], and the assembly check.
//!
//! A gearbox comes from a preset (`feki2017-case1`, `feki2017-case2`) or a TOML file whose
//! keys are the parameter paths of docs/reference/parameters.md; `--set PATH=VALUE` overrides
//! apply on top ([`overrides`]). Every parameter path has one entry in [`registry`], from which
//! `params`, validation, sweep axes, setters and column types are derived.
//! [`Gearbox::validate`] turns it into a [`Design`] with SI units and the kinematics of
//! docs/models/conventions.md: `fc = fs Zs / (Zs + Zr)`, `fp = Zr fc`, `fs2 = fc1`, and
//! the gear geometry of each stage ([`StageGeometry`]: radii, base helix angle and overlap
//! ratio from `module_mm`, `face_width_mm`, the reference helix angle `helix_deg` and the
//! transverse pressure angle `pressure_deg`).

mod assembly;
pub mod bodies;
mod design;
pub mod fault;
mod geometry;
mod invalid;
mod model;
pub mod overrides;
mod presets;
pub mod registry;
mod validate;
mod warnings;

pub use assembly::{centre_distance, MAX_MESH_SHIFT, MAX_TOOTH_DEFICIT};
pub(crate) use assembly::{mounting_problems, tip_overlap};
pub use design::{Design, Infeasible, MeshVibration, StageDesign};
pub use fault::{FaultDesign, FaultMember};
pub use geometry::StageGeometry;
pub use invalid::{InvalidField, MAX_PLANETS, MAX_SENSORS, MAX_STIFFNESS, MAX_TEETH};
pub use model::{
    AssemblyPolicy, Body, BodyName, BodySource, Coupling, DampingModel, Gearbox, IntermodPairing,
    LumpedMethod, LumpedSettings, PhenomenologicalSettings, SensorDirection, SensorPathKind,
    SensorSettings, Stage, Tolerances,
};
pub use overrides::Override;
pub use presets::{preset, PRESET_NAMES};
pub use registry::{Param, ParamError};
pub use validate::check_value;
pub(crate) use validate::{check_planets, check_spacing, check_teeth};
pub use warnings::{design_warnings, MAX_MESH_HZ};

use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// Where a gearbox comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A built-in preset by name.
    Preset(String),
    /// A gearbox TOML file.
    File(PathBuf),
}

impl Source {
    /// How the source is named in messages.
    pub fn describe(&self) -> String {
        match self {
            Source::Preset(n) => format!("preset {n}"),
            Source::File(p) => p.display().to_string(),
        }
    }
}

/// Why a gearbox could not be loaded. Every variant names where the problem is.
#[derive(Debug, thiserror::Error)]
pub enum GearboxError {
    /// No preset of that name.
    #[error("unknown preset '{0}'; presets: {presets}", presets = PRESET_NAMES.join(", "))]
    UnknownPreset(String),
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML, or a field has the wrong type or is unknown.
    #[error("{origin}: {message}")]
    Parse {
        /// File or preset, with line and column when known.
        origin: String,
        /// What is wrong, naming the field.
        message: String,
    },
    /// A field has a value that is not allowed.
    #[error("{origin}{}: {error}", if *from_set { " (override)" } else { "" })]
    Invalid {
        /// File or preset.
        origin: String,
        /// The field, value and reason.
        error: InvalidField,
        /// Whether the value came from an override rather than from the source.
        from_set: bool,
    },
    /// An override (or a key of a file that extends a preset) names no parameter, or has a
    /// value of the wrong type.
    #[error("{origin}: {error}")]
    Override {
        /// File or preset the override applies to.
        origin: String,
        /// What is wrong.
        error: ParamError,
        /// Whether it was an override given with the source (rather than a file's key).
        from_set: bool,
    },
}

/// Line and column (1-based) of a byte offset in a text.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

/// Reads a gearbox TOML file: a whole gearbox, or `extends = "PRESET"` and the keys that
/// change it (applied through the registry, with the planet-count rule).
pub fn read_file(path: &Path) -> Result<Gearbox, GearboxError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| GearboxError::Io {
        file: file.clone(),
        source,
    })?;
    let mut tree: Table = text.parse().map_err(|e: toml::de::Error| {
        let origin = match e.span() {
            Some(span) => {
                let (l, c) = line_col(&text, span.start);
                format!("{file}:{l}:{c}")
            }
            None => file.clone(),
        };
        GearboxError::Parse {
            origin,
            message: format!("invalid TOML: {}", e.message().trim()),
        }
    })?;
    let Some(ext) = tree.remove("extends") else {
        return from_tree(tree, &file);
    };
    let parse = |message: String| GearboxError::Parse {
        origin: file.clone(),
        message,
    };
    let name = ext
        .as_str()
        .ok_or_else(|| parse(format!("extends = {ext}: must be a preset name (a string)")))?;
    let mut gb = preset(name).ok_or_else(|| {
        parse(format!(
            "extends = \"{name}\": unknown preset; presets: {}",
            PRESET_NAMES.join(", ")
        ))
    })?;
    overrides::apply(&mut gb, &overrides::table_overrides(&tree)).map_err(|error| {
        GearboxError::Override {
            origin: file.clone(),
            error,
            from_set: false,
        }
    })?;
    Ok(gb)
}

/// The typed gearbox of a source (not validated).
pub fn source_gearbox(source: &Source) -> Result<Gearbox, GearboxError> {
    match source {
        Source::Preset(n) => preset(n).ok_or_else(|| GearboxError::UnknownPreset(n.clone())),
        Source::File(p) => read_file(p),
    }
}

/// Types a gearbox tree; errors name the field path. A tree that lacks several required
/// fields is refused with all of them in one line (serde stops at the first), and the
/// command that prints a complete file to start from.
pub fn from_tree(tree: Table, origin: &str) -> Result<Gearbox, GearboxError> {
    serde_path_to_error::deserialize::<_, Gearbox>(Value::Table(tree.clone())).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.message().trim().to_string();
        let missing = missing_fields(&tree);
        let message = if missing.len() > 1 {
            format!(
                "missing {} required fields: {} (`gearsweep params --toml` prints a complete \
                 gearbox file to start from, or begin with `extends = \"{}\"`)",
                missing.len(),
                missing.join(", "),
                TEMPLATE_PRESET
            )
        } else if path == "." || path.is_empty() {
            msg
        } else {
            format!("{path}: {msg}")
        };
        GearboxError::Parse {
            origin: origin.to_string(),
            message,
        }
    })
}

/// The preset whose tree fills the fields a gearbox file lacks while they are being listed.
const TEMPLATE_PRESET: &str = "feki2017-case1";

/// Every required field a gearbox tree lacks, as dotted paths in serde's order: each one
/// serde reports is filled from a complete preset's tree and the tree typed again, until it
/// types or fails for another reason (a missing table counts as one field).
fn missing_fields(tree: &Table) -> Vec<String> {
    let Some(full) = preset(TEMPLATE_PRESET) else {
        return Vec::new();
    };
    let template = to_tree(&full);
    let mut t = tree.clone();
    let mut missing = Vec::new();
    // Bounded by the number of fields of a gearbox (a few hundred at most).
    for _ in 0..1000 {
        let Err(e) = serde_path_to_error::deserialize::<_, Gearbox>(Value::Table(t.clone())) else {
            break;
        };
        let path = e.path().to_string();
        let msg = e.into_inner().message().to_string();
        let Some(field) = msg
            .strip_prefix("missing field `")
            .and_then(|m| m.split('`').next())
        else {
            break;
        };
        let parent: Vec<&str> = if path == "." || path.is_empty() {
            Vec::new()
        } else {
            path.split('.').collect()
        };
        let Some(value) = table_at(&template, &parent)
            .and_then(|p| p.get(field))
            .cloned()
        else {
            break;
        };
        let Some(at) = table_at_mut(&mut t, &parent) else {
            break;
        };
        if at.insert(field.to_string(), value).is_some() {
            break;
        }
        missing.push(
            parent
                .iter()
                .copied()
                .chain(std::iter::once(field))
                .collect::<Vec<_>>()
                .join("."),
        );
    }
    missing
}

fn table_at<'a>(t: &'a Table, path: &[&str]) -> Option<&'a Table> {
    path.iter()
        .try_fold(t, |t, key| t.get(*key).and_then(Value::as_table))
}

fn table_at_mut<'a>(t: &'a mut Table, path: &[&str]) -> Option<&'a mut Table> {
    path.iter()
        .try_fold(t, |t, key| t.get_mut(*key).and_then(Value::as_table_mut))
}

/// A gearbox as a TOML tree (what a gearbox file of it would hold).
pub fn to_tree(gb: &Gearbox) -> Table {
    match Value::try_from(gb) {
        Ok(Value::Table(t)) => t,
        _ => unreachable!("a gearbox serialises to a table"),
    }
}

/// Loads a gearbox from a source with overrides, validated. Errors say whether the bad value
/// came from the source or from an override.
pub fn load(source: &Source, sets: &[Override]) -> Result<Design, GearboxError> {
    let mut gb = source_gearbox(source)?;
    let origin = source.describe();
    overrides::apply(&mut gb, sets).map_err(|error| GearboxError::Override {
        origin: origin.clone(),
        error,
        from_set: true,
    })?;
    gb.validate().map_err(|error| GearboxError::Invalid {
        from_set: sets.iter().any(|s| s.path == error.field),
        origin,
        error,
    })
}
