//! The command line: clap definitions, one file per subcommand, and the output helpers.

mod args;
mod climatology;
mod common;
mod compare;
mod design;
mod ensemble;
mod hints;
mod launch;
mod liftoff;
pub(crate) mod output;
mod outputs;
mod overrides;
mod progress;
mod replay;
mod report;
mod simulate;
mod solve;
mod sweep;
mod wind;

pub use args::Cli;
pub use hints::hint;
pub use outputs::install_signal_handler;

use args::Command;

/// How a command ended, as the process exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Done: every case held or was designed.
    Done = 0,
    /// A clean no-go: the system cannot hold the altitude, or no design meets the inputs.
    NoGo = 1,
    /// Stopped by Ctrl-C; what was finished is written.
    Interrupted = 130,
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<Outcome> {
    let global = cli.global;
    match cli.command {
        Command::Solve(args) => solve::run(&args, &global),
        Command::Design(args) => design::run(&args, &global),
        Command::Compare(args) => compare::run(&args, &global),
        Command::Wind(command) => wind::run(&command, &global),
        Command::Replay(args) => {
            let output = overrides::replay_outputs(&args)?;
            match args.members {
                Some(_) => ensemble::replay_members(&args, &output, &global),
                None => replay::run(&args, &output, &global),
            }
        }
        Command::Launch(args) => {
            overrides::launch_outputs(&args)?;
            match args.members {
                Some(_) => ensemble::launch_members(&args, &global),
                None => launch::run(&args, &global),
            }
        }
        Command::Sweep(args) => sweep::run(&args, &global),
        Command::Table4(args) => sweep::table4(&args, &global),
        Command::Report(args) => report::run(&args, &global),
        Command::Simulate(args) => simulate::run(&args, &global),
        Command::Climatology(args) => climatology::run(&args, &global),
    }
}
