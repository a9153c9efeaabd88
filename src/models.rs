//! The models a sweep can run, and their names: one list for specs, the CLI, the `model`
//! column of the sidebands table and figures.

use crate::choice::Choice;

crate::choice! {
    /// A model of the gearbox's vibration.
    pub enum ModelKind {
        /// The analytic phenomenological model (paper section 3).
        Phenomenological = "phenomenological",
        /// The lumped-parameter model (paper section 2: Newmark integration, sensor
        /// transfer).
        Lumped = "lumped",
    }
}

impl ModelKind {
    /// The model's key in the `model` column's dictionary (its position in
    /// [`Choice::NAMES`]).
    pub fn key(self) -> i32 {
        self.index() as i32
    }

    /// The names of every model, joined for messages ("phenomenological, lumped").
    pub fn names() -> String {
        Self::NAMES.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_keys_round_trip() {
        for (i, m) in ModelKind::all().enumerate() {
            assert_eq!(m.key() as usize, i);
            assert_eq!(ModelKind::from_name(m.as_str()), Some(m));
        }
        assert_eq!(ModelKind::from_name("Lumped"), None);
    }
}
