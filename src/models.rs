//! The models a sweep can run, and their names: one list for specs, the CLI, the `model`
//! column of the sidebands table and figures.

use serde::Serialize;

/// A model of the gearbox's vibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// The analytic phenomenological model (paper section 3).
    Phenomenological,
    /// The lumped-parameter model (paper section 2: Newmark integration, sensor transfer).
    Lumped,
}

impl ModelKind {
    /// Every model, in the order of the `model` column's dictionary.
    pub const ALL: [ModelKind; 2] = [ModelKind::Phenomenological, ModelKind::Lumped];

    /// The name used in specs, on the command line and in the `model` column.
    pub const fn as_str(self) -> &'static str {
        match self {
            ModelKind::Phenomenological => "phenomenological",
            ModelKind::Lumped => "lumped",
        }
    }

    /// The model of a name.
    pub fn from_name(name: &str) -> Option<ModelKind> {
        ModelKind::ALL.into_iter().find(|m| m.as_str() == name)
    }

    /// The model's key in the `model` column's dictionary ([`ModelKind::ALL`] order).
    pub const fn index(self) -> i32 {
        match self {
            ModelKind::Phenomenological => 0,
            ModelKind::Lumped => 1,
        }
    }

    /// The names of every model, joined for messages ("phenomenological, lumped").
    pub fn names() -> String {
        ModelKind::ALL.map(ModelKind::as_str).join(", ")
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_keys_round_trip() {
        for (i, m) in ModelKind::ALL.into_iter().enumerate() {
            assert_eq!(m.index() as usize, i);
            assert_eq!(ModelKind::from_name(m.as_str()), Some(m));
        }
        assert_eq!(ModelKind::from_name("Lumped"), None);
    }
}
