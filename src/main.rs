//! The `stratotether` command: parse, run, print the error chain once, and exit 0 (done),
//! 1 (a clean no-go: the system cannot hold, the design is infeasible) or 2 (bad input or I/O).
//!
//! A closed stdout (`stratotether solve … | head`) ends the program quietly with status 0, as
//! ripgrep does; any other write error on stdout (`> /dev/full`) is an error, status 2.

mod cli;

use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

/// Whether `error` was caused by writing to a closed pipe.
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .any(|cause| cause.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe))
}

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    cli::install_signal_handler();
    let result = cli::run(args).and_then(|outcome| {
        std::io::stdout().flush().map_err(|e| anyhow::Error::from(e).context("cannot write to stdout"))?;
        Ok(outcome)
    });
    match result {
        Ok(outcome) => ExitCode::from(outcome as u8),
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            if let Some(hint) = cli::hint(&error) {
                eprintln!("hint: {hint}");
            }
            ExitCode::from(2)
        }
    }
}
