//! The program: parses the arguments, runs the command, maps its outcome to an exit code.

use super::args::{Cli, Command};
use super::error::CliError;
use super::{
    analysis, classify, diff, exit, modes, params, plan, plot, run, signal, spectrum, status,
};
use clap::Parser;

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Classify(a) => classify::run(&a),
        Command::Spectrum(a) => spectrum::run(&a),
        Command::Params(a) => params::run(&a),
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
        Ok(Err(e)) if e.is_interrupt() => {
            eprintln!("gearsweep: {}", e.message);
            e.code
        }
        Ok(Err(e)) => {
            eprintln!("gearsweep: error: {}", e.message);
            e.code
        }
        Err(_) => exit::FAILURE,
    }
}
