//! Signals at the command line: SIGINT, SIGTERM and SIGHUP either stop a command gracefully (it
//! finishes its files with what it has) or end it, leaving every output as it was (the library's
//! temporary files removed, [`stratotether::output`]).

pub use stratotether::output::{AtomicFile, OutputPlan};

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use stratotether::output::remove_temporaries;

/// Set when a command stops gracefully on a signal (the replay); otherwise a signal exits.
static GRACEFUL: AtomicBool = AtomicBool::new(false);
/// Set by the first SIGINT/SIGTERM/SIGHUP.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// Treats SIGINT, SIGTERM and SIGHUP alike: a command that stops gracefully (see
/// [`stop_gracefully`]) is asked to stop at the next instant and still finishes its files; any
/// other command (or a second signal) removes its temporary files, leaves the old outputs as they
/// were and exits with status 130.
pub fn install_signal_handler() {
    let _ = ctrlc::set_handler(|| {
        if GRACEFUL.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
            return;
        }
        remove_temporaries();
        // A full or closed stderr must not turn the exit into a panic.
        let _ = writeln!(std::io::stderr(), "interrupted: no output was changed");
        std::process::exit(130);
    });
}

/// From now on a signal sets [`STOP`] instead of ending the process; returns the flag.
pub fn stop_gracefully() -> &'static AtomicBool {
    GRACEFUL.store(true, Ordering::SeqCst);
    &STOP
}
