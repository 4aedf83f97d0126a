//! The `stratotether` command: parse, run, print the error chain once, and exit 0 (done),
//! 1 (a clean no-go: the system cannot hold, the design is infeasible) or 2 (bad input or I/O).
//!
//! A closed stdout (`stratotether solve … | head`) ends the program quietly with status 0, as
//! ripgrep does; any other write error on stdout (`> /dev/full`) is an error, status 2, and so is a
//! full stderr (`2>/dev/full`): no write to either ever panics.

mod cli;

use clap::Parser;
use std::io::Write;
use std::process::ExitCode;

/// Whether `error` was caused by writing to a closed pipe on stdout (not an output file's FIFO).
fn is_broken_pipe(error: &anyhow::Error) -> bool {
    let on_stdout = error.downcast_ref::<cli::output::StdoutError>().is_some();
    on_stdout
        && error.chain().any(|cause| {
            cause.downcast_ref::<std::io::Error>().is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
        })
}

fn main() -> ExitCode {
    let args = match cli::Cli::try_parse() {
        Ok(args) => args,
        // `--help`, `--version` and usage errors, printed by clap; a failed print is an error too.
        Err(error) => {
            let code = if error.use_stderr() { 2 } else { 0 };
            return match error.print() {
                Ok(()) => ExitCode::from(code),
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::from(code),
                Err(_) => ExitCode::from(2),
            };
        }
    };
    cli::install_signal_handler();
    let result = cli::run(args).and_then(|outcome| {
        std::io::stdout().flush().map_err(|e| anyhow::Error::from(e).context(cli::output::StdoutError))?;
        Ok(outcome)
    });
    match result {
        Ok(outcome) => ExitCode::from(outcome as u8),
        Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
        Err(error) => {
            // Written without `eprintln!`, which panics on a full stderr: the status says it all.
            let mut stderr = std::io::stderr().lock();
            let _ = writeln!(stderr, "error: {error:#}");
            if let Some(hint) = cli::hint(&error) {
                let _ = writeln!(stderr, "hint: {hint}");
            }
            ExitCode::from(2)
        }
    }
}
