//! The launch screen with sinks: observers with start / record / finish hooks, as the replay's
//! ([`crate::mission::replay::ReplayObserver`]), so that an MCAP log, a CSV file or a progress bar
//! receives each screened instant in time order and finishes itself.
//!
//! The profiles are screened in parallel batches ([`super::screen::screen_instant`] per profile,
//! rayon) and delivered in the series' order after each batch. An observer that draws the ascents
//! asks for every step's tether solution ([`LaunchObserver::wants_solutions`]); they are then kept
//! for the batch being delivered only, so memory stays bounded by the batch, not the series.

use super::liftoff::LiftoffSettings;
use super::screen::{screen_batch, ScreenError, ScreenSettings, ScreenedLaunch, Thresholds};
use crate::mission::flight::Mission;
use crate::mission::replay::ObserverError;
use crate::physics::environment::DensitySource;
use crate::weather::series::WindSeries;

/// A sink of the launch screen.
pub trait LaunchObserver {
    /// Before the first record, with the series about to be screened.
    fn start(&mut self, series: &WindSeries) -> Result<(), ObserverError> {
        let _ = series;
        Ok(())
    }

    /// Whether [`LaunchObserver::record`] needs every ascent step's tether solution
    /// (`Ascent::steps[k].solution`); default no.
    fn wants_solutions(&self) -> bool {
        false
    }

    /// One more screened instant, in time order.
    fn record(&mut self, launch: &ScreenedLaunch) -> Result<(), ObserverError>;

    /// After the last record: every screened instant, or `None` when the screen failed (the
    /// instants before the failing batch were delivered).
    fn finish(&mut self, launches: Option<&[ScreenedLaunch]>) -> Result<(), ObserverError> {
        let _ = launches;
        Ok(())
    }
}

/// Screens every profile of `series` under `settings` and delivers each instant to every
/// observer in time order; returns the screened instants (with tether solutions only if
/// `settings.liftoff.keep_solutions` asked for them). Every
/// observer's `finish` runs whether the screen succeeded or failed.
pub fn screen_launches_observed(
    mission: &Mission,
    series: &WindSeries,
    density: DensitySource,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
    observers: &mut [&mut dyn LaunchObserver],
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    let result = deliver(mission, series, density, settings, thresholds, observers);
    let mut finished = Ok(());
    for observer in observers.iter_mut() {
        let done = observer.finish(result.as_ref().ok().map(Vec::as_slice));
        if finished.is_ok() {
            finished = done.map_err(ScreenError::Observer);
        }
    }
    let launches = result?;
    finished?;
    Ok(launches)
}

fn deliver(
    mission: &Mission,
    series: &WindSeries,
    density: DensitySource,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
    observers: &mut [&mut dyn LaunchObserver],
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    for observer in observers.iter_mut() {
        observer.start(series).map_err(ScreenError::Observer)?;
    }
    let asked = settings.liftoff.keep_solutions;
    let keep_for_observers = !asked && observers.iter().any(|o| o.wants_solutions());
    let settings = ScreenSettings {
        liftoff: LiftoffSettings { keep_solutions: asked || keep_for_observers, ..settings.liftoff },
        ..*settings
    };
    // A few profiles per thread per batch while tether solutions are kept for the observers (they
    // bound the memory), more otherwise: each batch ends with threads idle while the last profile
    // finishes, and the progress still moves every batch (16 per thread: four batches for the
    // bundled month on two threads, instead of sixteen).
    let per_thread = if keep_for_observers { 4 } else { 16 };
    let batch = per_thread * rayon::current_num_threads().max(1);
    let mut launches = Vec::with_capacity(series.len());
    for start in (0..series.len()).step_by(batch) {
        let range = start..(start + batch).min(series.len());
        let mut screened = screen_batch(mission, series.instants(), range, density, &settings, thresholds, &|| {})?;
        for launch in &mut screened {
            for observer in observers.iter_mut() {
                observer.record(launch).map_err(ScreenError::Observer)?;
            }
            if keep_for_observers {
                launch
                    .ascent
                    .steps
                    .iter_mut()
                    .chain(launch.ascent.located_peak.as_mut())
                    .for_each(|s| s.solution = None);
            }
        }
        launches.extend(screened);
    }
    Ok(launches)
}
