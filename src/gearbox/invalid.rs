//! What a gearbox value may not be: the error that names the field and value
//! ([`InvalidField`]), how values are written in it, and the limits past which a value is
//! taken for a typing mistake. Shared by the registry (per-parameter rules) and the
//! validator (cross-field rules).

/// A gearbox value that is not allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {reason}")]
pub struct InvalidField {
    /// Parameter path, e.g. `stage1.ring_teeth`.
    pub field: String,
    /// The offending value as written.
    pub value: String,
    /// What is wrong, with a hint where one helps.
    pub reason: String,
}

/// Formats a float the way a user would write it.
pub(crate) fn fmt_value(x: f64) -> String {
    if x.is_finite() && x != 0.0 && (x.abs() >= 1e6 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl InvalidField {
    /// The same error with its field under `prefix` (`ring_teeth` -> `stage1.ring_teeth`).
    pub(crate) fn prefixed(self, prefix: &str) -> Self {
        InvalidField {
            field: format!("{prefix}.{}", self.field),
            ..self
        }
    }
}

/// Most teeth a gear may have before the value is taken for a typing mistake.
pub const MAX_TEETH: i64 = 10_000;
/// Most planets a stage may have.
pub const MAX_PLANETS: i64 = 100;

/// Most sensors a design can have (`sensor.angles_deg`).
pub const MAX_SENSORS: usize = 64;
/// Largest stiffness accepted, N/m.
pub const MAX_STIFFNESS: f64 = 1e14;
