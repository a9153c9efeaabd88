//! The command line: raw arguments (`args`) are turned into library calls; errors map to
//! the exit codes of docs/reference/cli.md ([`exit`]).

mod analysis;
pub(crate) mod args;
mod classify;
mod diff;
mod entry;
mod error;
pub mod exit;
mod modes;
mod output;
mod params;
mod plan;
mod plot;
mod run;
mod signal;
mod spectrum;
mod status;

pub use entry::main;
pub(crate) use error::CliError;
pub(crate) use output::emit;
