//! The `stratotether` command: parse, run, print the error chain once, and exit 0 (done),
//! 1 (a clean no-go: the system cannot hold, the design is infeasible) or 2 (bad input or I/O).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(outcome) => ExitCode::from(outcome as u8),
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(2)
        }
    }
}
