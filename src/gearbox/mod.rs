//! Gearbox descriptions: the TOML/serde model, the paper's presets, overrides, validation into
//! a [`Design`], and the assembly check.
//!
//! A gearbox comes from a preset (`feki2017-case1`, `feki2017-case2`) or a TOML file whose
//! keys are the parameter paths of engine.md; `--set PATH=VALUE` overrides apply on top
//! ([`overrides`]). [`Gearbox::validate`] turns it into a [`Design`] with SI units and the
//! kinematics of physics.md section 1: `fc = fs Zs / (Zs + Zr)`, `fp = Zr fc`, `fs2 = fc1`.

mod assembly;
mod design;
mod model;
pub mod overrides;
mod presets;
pub mod set;
mod validate;

pub use design::{Design, Infeasible, MeshVibration, StageDesign};
pub use model::{
    AssemblyPolicy, Body, Coupling, Gearbox, IntermodPairing, LumpedSettings,
    PhenomenologicalSettings, Stage, Tolerances,
};
pub use overrides::Override;
pub use presets::{preset, PRESET_NAMES};
pub use validate::{
    check_planets, check_spacing, check_teeth, check_value, fmt_value, InvalidField, MAX_PLANETS,
    MAX_STIFFNESS, MAX_TEETH,
};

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
    #[error("{origin}: {error}")]
    Invalid {
        /// File, preset or `--set`.
        origin: String,
        /// The field, value and reason.
        error: InvalidField,
    },
}

/// Line and column (1-based) of a byte offset in a text.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

/// Reads a gearbox TOML file into its tree (with `extends` resolved).
pub fn read_tree(path: &Path) -> Result<Table, GearboxError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| GearboxError::Io {
        file: file.clone(),
        source,
    })?;
    let tree: Table = text.parse().map_err(|e: toml::de::Error| {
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
    overrides::resolve_extends(tree).map_err(|message| GearboxError::Parse {
        origin: file,
        message,
    })
}

/// The tree of a source.
pub fn source_tree(source: &Source) -> Result<Table, GearboxError> {
    match source {
        Source::Preset(n) => {
            overrides::preset_tree(n).ok_or_else(|| GearboxError::UnknownPreset(n.clone()))
        }
        Source::File(p) => read_tree(p),
    }
}

/// Types a gearbox tree; errors name the field path.
pub fn from_tree(tree: Table, origin: &str) -> Result<Gearbox, GearboxError> {
    serde_path_to_error::deserialize::<_, Gearbox>(Value::Table(tree)).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.message().trim().to_string();
        GearboxError::Parse {
            origin: origin.to_string(),
            message: if path == "." || path.is_empty() {
                msg
            } else {
                format!("{path}: {msg}")
            },
        }
    })
}

/// Loads a gearbox from a source with overrides, validated. Errors say whether the bad value
/// came from the source or from `--set`.
pub fn load(source: &Source, sets: &[Override]) -> Result<Design, GearboxError> {
    let mut tree = source_tree(source)?;
    let origin = source.describe();
    overrides::apply(&mut tree, sets).map_err(|message| GearboxError::Parse {
        origin: origin.clone(),
        message,
    })?;
    let gb = from_tree(tree, &origin)?;
    gb.validate().map_err(|error| GearboxError::Invalid {
        origin: if sets.iter().any(|s| s.path == error.field) {
            format!("{origin} (--set)")
        } else {
            origin
        },
        error,
    })
}
