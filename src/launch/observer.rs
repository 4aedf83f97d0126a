//! The launch screen with sinks: [`crate::observe::Observer`]s with start / record / finish hooks,
//! as the replay's, so that an MCAP log, a CSV file or a progress bar
//! receives each screened instant in time order and finishes itself.
//!
//! The profiles are screened in parallel batches ([`super::screen::screen_instant`] per profile,
//! rayon) and delivered in the series' order after each batch. An observer that draws the ascents
//! asks for every step's tether solution ([`Observer::wants_detail`]); they are then kept
//! for the batch being delivered only, so memory stays bounded by the batch, not the series.

use super::liftoff::LiftoffSettings;
use super::screen::{screen_batch, ScreenError, ScreenSettings, ScreenedLaunch, Thresholds};
use crate::mission::flight::Mission;
use crate::observe::{Observer, RunKind};
use crate::physics::environment::DensitySource;
use crate::weather::series::WindSeries;

/// The launch screen as a kind of run ([`crate::observe`]): observers start with the series,
/// see every [`ScreenedLaunch`] in time order, and finish with all of them. An observer that
/// draws the ascents asks for every step's tether solution with
/// [`Observer::wants_detail`].
#[derive(Debug, Clone, Copy)]
pub struct LaunchScreen;

impl RunKind for LaunchScreen {
    type Start<'a> = WindSeries;
    type Record<'a> = ScreenedLaunch;
    type Summary<'a> = [ScreenedLaunch];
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
    observer: &mut dyn Observer<LaunchScreen>,
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    let result = deliver(mission, series, density, settings, thresholds, observer);
    let finished = observer.finish(result.as_ref().ok().map(Vec::as_slice));
    let launches = result?;
    finished.map_err(ScreenError::Observer)?;
    Ok(launches)
}

fn deliver(
    mission: &Mission,
    series: &WindSeries,
    density: DensitySource,
    settings: &ScreenSettings,
    thresholds: &Thresholds,
    observer: &mut dyn Observer<LaunchScreen>,
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    super::liftoff::check_liftoff_profiles(series.instants())?;
    observer.start(series).map_err(ScreenError::Observer)?;
    let asked = settings.liftoff.keep_solutions;
    let keep_for_observers = !asked && observer.wants_detail();
    let settings = ScreenSettings {
        liftoff: LiftoffSettings { keep_solutions: asked || keep_for_observers, ..settings.liftoff },
        ..*settings
    };
    // A few profiles per thread per batch while tether solutions are kept for the observers (they
    // bound the memory), more otherwise: each batch ends with threads idle while the last profile
    // finishes, and the progress still moves every batch (16 per thread: four batches for the
    // bundled month on two threads, instead of sixteen).
    let per_thread = if keep_for_observers { 4 } else { 16 };
    let batch = per_thread * crate::numerics::parallel::current_num_threads().max(1);
    let mut launches = Vec::with_capacity(series.len());
    for start in (0..series.len()).step_by(batch) {
        let range = start..(start + batch).min(series.len());
        let mut screened = screen_batch(mission, series.instants(), range, density, &settings, thresholds, &|| {})?;
        observer.records(&screened).map_err(ScreenError::Observer)?;
        for launch in &mut screened {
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
