//! The command line: raw arguments (`args`) are turned into library calls; errors map to
//! the exit codes of engine.md ([`exit`]).

mod analysis;
pub(crate) mod args;
mod classify;
mod diff;
pub mod exit;
mod modes;
mod params;
mod plan;
mod plot;
mod run;
mod signal;
mod spectrum;
mod status;

use args::{Cli, Command};
use clap::Parser;
use std::io::Write;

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

/// Writes to stdout; a closed pipe (`| head`) ends the output quietly.
pub(crate) fn emit(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::failure(format!("cannot write to stdout: {e}"))),
    }
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Classify(a) => classify::run(&a),
        Command::Spectrum(a) => spectrum::run(&a),
        Command::Params => params::run(),
        Command::Run(a) => run::run(&a),
        Command::Plan(a) => plan::run(&a),
        Command::Modes(a) => modes::run(&a),
        Command::Plot(a) => plot::run(&a),
        Command::Status(a) => status::run(&a),
        Command::Diff(a) => diff::run(&a),
        Command::Sensitivity(a) => analysis::sensitivity(&a),
        Command::Summary(a) => analysis::summary(&a),
        Command::Signal(a) => signal::run(&a),
    }
}

/// Runs the program with the process arguments; returns the exit code.
pub fn main() -> i32 {
    std::panic::set_hook(Box::new(|info| {
        if crate::panics::in_job() {
            // The job's `failed` row carries the message.
            return;
        }
        let msg = crate::panics::message(info.payload());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("gearsweep: internal error: {msg}{at} (please report)");
    }));
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            if !e.use_stderr() {
                // --help, --version
                let _ = e.print();
                return exit::SUCCESS;
            }
            // One line: clap's message without its usage block and hints.
            let text = e.render().to_string();
            let line = text
                .lines()
                .map(str::trim)
                .filter(|l| {
                    !l.is_empty()
                        && !l.starts_with("Usage:")
                        && !l.starts_with("For more information")
                })
                .collect::<Vec<_>>()
                .join(" ");
            eprintln!("gearsweep: {line} (see gearsweep --help)");
            return exit::USAGE;
        }
    };
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => exit::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("gearsweep: error: {}", e.message);
            e.code
        }
        Err(_) => exit::FAILURE,
    }
}
