//! A command's failure ([`CliError`]: exit code and one line) and the library errors mapped
//! onto it.

use super::exit;
use crate::plot::PlotError;

/// A failure of a command: the exit code and one line for stderr.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct CliError {
    /// Exit code ([`exit`]).
    pub code: i32,
    /// The message, one line.
    pub message: String,
}

impl CliError {
    /// Bad usage or bad input: exit code 2.
    pub fn usage(message: impl Into<String>) -> Self {
        CliError {
            code: exit::USAGE,
            message: message.into(),
        }
    }

    /// A run stopped by a signal (exit code 130): the message is printed as it is, not
    /// as an error.
    pub fn interrupted(code: i32, message: impl Into<String>) -> Self {
        CliError {
            code,
            message: message.into(),
        }
    }

    /// Whether this is a run stopped by a signal ([`CliError::interrupted`]).
    pub fn is_interrupt(&self) -> bool {
        self.code > 128
    }

    /// The run failed: exit code 1.
    pub fn failure(message: impl Into<String>) -> Self {
        CliError {
            code: exit::FAILURE,
            message: message.into(),
        }
    }
}

impl From<crate::gearbox::GearboxError> for CliError {
    /// The library's error with the flag named where the value came from `--set`. A missing
    /// or unreadable gearbox file is bad input too (exit 2).
    fn from(e: crate::gearbox::GearboxError) -> Self {
        use crate::gearbox::{GearboxError, ParamError};
        let message = match e {
            GearboxError::Invalid {
                origin,
                error,
                from_set: true,
            } => format!("{origin} (--set): {error}"),
            GearboxError::Override {
                origin,
                error: error @ (ParamError::NoStage { .. } | ParamError::WrongType { .. }),
                from_set: true,
            } => format!("{origin}: --set {error}"),
            e => e.to_string(),
        };
        CliError::usage(message)
    }
}

/// A figure's error as a command's: a bad `--out` or `--size` is bad usage (exit 2), a failed
/// write a failure (exit 1).
pub(crate) fn plot_error(e: PlotError) -> CliError {
    match e {
        e @ (PlotError::Extension { .. }
        | PlotError::NotAFile { .. }
        | PlotError::NoDirectory { .. }) => CliError::usage(format!("--out {e}")),
        e @ PlotError::Size { .. } => CliError::usage(format!("--size {e}")),
        PlotError::Empty(m) => CliError::usage(m),
        w @ PlotError::Write { .. } => CliError::failure(w.to_string()),
    }
}
