//! The sweep engine: specs, the lazy plan, jobs, and the parallel executor.
//!
//! `spec.toml -> Spec -> Plan (job index -> parameters) -> executor (rayon pool) -> units of
//! rows, written in order by whichever worker finds the writer free -> Parquet dataset`
//! ([`crate::store`]).

pub mod axis;
mod commit;
pub mod design;
pub mod estimate;
pub mod executor;
pub mod interrupt;
pub mod job;
pub mod plan;
pub mod progress;
pub(crate) mod sampling;
pub mod spec;
pub mod spec_error;
pub mod tolerance;

pub use design::DesignKind;
pub use executor::{run, RunError, RunOptions, Summary};
pub use plan::{Plan, Shard};
pub use spec::Spec;
pub use spec_error::SpecError;
pub use tolerance::{Spread, Tolerance, Tolerances};
