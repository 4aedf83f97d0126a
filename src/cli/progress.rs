//! Progress bars on stderr, hidden when stderr is not a terminal or with --quiet.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use stratotether::launch::observer::LaunchScreen;
use stratotether::launch::screen::ScreenedLaunch;
use stratotether::mission::replay::{Replay, ReplayInstant, ReplaySummary};
use stratotether::observe::{Observer, ObserverError, RunKind};
use stratotether::plan::simulate::{Motion, MotionFrame};

/// A bar over `total` items labelled `what`.
pub fn bar(total: u64, what: &str, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if quiet || !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    let style = ProgressStyle::with_template("{msg} [{bar:40}] {human_pos}/{human_len} eta {eta}")
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style.progress_chars("=> "));
    bar.set_message(what.to_string());
    bar
}

/// A replay, launch-screen or motion observer that advances a bar.
pub struct ProgressObserver(pub ProgressBar);

impl Observer<Replay> for ProgressObserver {
    fn record(&mut self, _: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        self.0.inc(1);
        Ok(())
    }

    fn finish(&mut self, _summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        self.0.finish_and_clear();
        Ok(())
    }
}

impl Observer<LaunchScreen> for ProgressObserver {
    fn record(&mut self, _launch: &ScreenedLaunch) -> Result<(), ObserverError> {
        self.0.inc(1);
        Ok(())
    }

    fn finish(&mut self, _launches: Option<&[ScreenedLaunch]>) -> Result<(), ObserverError> {
        self.0.finish_and_clear();
        Ok(())
    }
}

impl Observer<Motion> for ProgressObserver {
    fn record(&mut self, frame: &MotionFrame<'_>) -> Result<(), ObserverError> {
        self.0.set_position(frame.time_s() as u64);
        Ok(())
    }

    fn finish(&mut self, _result: Option<&<Motion as RunKind>::Summary<'_>>) -> Result<(), ObserverError> {
        self.0.finish_and_clear();
        Ok(())
    }
}
