//! One job: parameters -> gearbox -> design -> every model's lines.
//!
//! A job never fails the sweep: a design that cannot be built (invalid combination of
//! parameters, assembly under `require`) is `infeasible` with the reason; a model error or a
//! panic is `failed` with the message; either way the job is a row, whose status and `error`
//! text its [`JobError`] gives.
//!
//! [`run`] builds the design ([`design`]: the parameters set, validated, the tolerances drawn),
//! runs each model through its runner (`phenomenological`, `lumped`: each keeps what the next
//! job of the worker may reuse), adds the time signals (`signals`) and counts why jobs failed
//! ([`Reasons`], by kind). A worker keeps its runners and buffers in its [`Workspace`].

mod context;
mod design;
mod error;
mod lumped;
mod phenomenological;
mod reasons;
mod run;
mod signals;
mod workspace;

pub use context::{tolerance_axes, JobContext, INJECT_PANIC_ENV};
pub use design::{build, design, Built};
pub use error::{JobError, JobErrorKind};
pub use reasons::{ReasonCount, Reasons};
pub use run::run;
pub use workspace::Workspace;
