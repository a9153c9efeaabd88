//! A spec's errors: [`SpecError`] names the file, field and value, and the limits a spec is
//! checked against.

/// A spec error: file, field path, value and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {}{message}", field_part(field, value.as_deref()))]
pub struct SpecError {
    /// The spec file.
    pub file: String,
    /// Field path in the spec (`axis[1].range.steps`).
    pub field: String,
    /// The offending value, when there is one.
    pub value: Option<String>,
    /// What is wrong, with a hint.
    pub message: String,
}

/// `field = value: ` (or `field: `), nothing for an error of the whole file (`cannot read`).
fn field_part(field: &str, value: Option<&str>) -> String {
    match (field.is_empty(), value) {
        (true, _) => String::new(),
        (false, Some(v)) => format!("{field} = {v}: "),
        (false, None) => format!("{field}: "),
    }
}

/// Most jobs a plan may have.
pub(crate) const MAX_JOBS: u64 = 1 << 40;

/// Where spec errors come from: the spec file being read.
pub(super) struct Ctx<'a> {
    /// The spec file.
    pub(super) file: &'a str,
}

impl Ctx<'_> {
    /// An error at `field` of this file.
    pub(super) fn err(
        &self,
        field: impl Into<String>,
        value: Option<String>,
        message: impl Into<String>,
    ) -> SpecError {
        SpecError {
            file: self.file.to_string(),
            field: field.into(),
            value,
            message: message.into(),
        }
    }
}
