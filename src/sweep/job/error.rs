//! Why a job is not ok: [`JobError`], its kind and message, and the `jobs` row's status and
//! `error` text it makes.

use crate::store::schema::Status;
use crate::sweep::spec::ModelKind;

/// What went wrong in a job, by where it stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum JobErrorKind {
    /// The registry refused one of the job's parameter values (a type, a choice, a stage the
    /// gearbox lacks).
    Parameter,
    /// The gearbox with the job's parameters does not validate.
    InvalidDesign,
    /// The design point the manufacturing errors are drawn around does not validate.
    InvalidDesignPoint,
    /// A drawn manufacturing error could not be set on the design point.
    Draw,
    /// The design with its drawn manufacturing errors does not validate.
    InvalidDrawnDesign,
    /// The design validates but its planets cannot be assembled (assembly policy `require`).
    Unassemblable,
    /// A model found no answer (no convergence, an instability, a truncation limit).
    Model(ModelKind),
    /// A panic inside the job: a bug.
    Panic,
}

impl JobErrorKind {
    /// The row's status: `failed` for a model or a panic (the design was fine), `infeasible`
    /// when the design cannot be built.
    pub fn status(self) -> Status {
        match self {
            JobErrorKind::Model(_) | JobErrorKind::Panic => Status::Failed,
            _ => Status::Infeasible,
        }
    }

    /// What the `error` text says before the message.
    fn prefix(self) -> &'static str {
        match self {
            JobErrorKind::InvalidDesignPoint => "the design point is invalid: ",
            JobErrorKind::InvalidDrawnDesign => "with the drawn manufacturing errors: ",
            JobErrorKind::Panic => "internal error (panic): ",
            _ => "",
        }
    }
}

/// Why a job is not ok: its kind and the message of what reported it, numbers included. Its
/// text ([`std::fmt::Display`]) is the row's `error` column.
#[derive(Debug, Clone, PartialEq)]
pub struct JobError {
    /// Where the job stopped.
    pub kind: JobErrorKind,
    /// What reported it said (a validation error, the assembly problems joined by `; `, a
    /// model's error, a panic's message).
    pub message: String,
}

impl JobError {
    /// An error of kind `kind`.
    pub fn new(kind: JobErrorKind, message: impl Into<String>) -> Self {
        JobError {
            kind,
            message: message.into(),
        }
    }

    /// The row's status ([`JobErrorKind::status`]).
    pub fn status(&self) -> Status {
        self.kind.status()
    }
}

impl std::fmt::Display for JobError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}{}", self.kind.prefix(), self.message)
    }
}

impl std::error::Error for JobError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kind_makes_the_status_and_the_text() {
        let e = JobError::new(JobErrorKind::Panic, "boom");
        assert_eq!(
            (e.status(), e.to_string().as_str()),
            (Status::Failed, "internal error (panic): boom")
        );
        let e = JobError::new(
            JobErrorKind::InvalidDrawnDesign,
            "stage1.ring_teeth = 2: too few",
        );
        assert_eq!(e.status(), Status::Infeasible);
        assert_eq!(
            e.to_string(),
            "with the drawn manufacturing errors: stage1.ring_teeth = 2: too few"
        );
        let e = JobError::new(JobErrorKind::Model(ModelKind::Lumped), "no convergence");
        assert_eq!(
            (e.status(), e.to_string().as_str()),
            (Status::Failed, "no convergence")
        );
    }
}
