//! Launch-window screening: the lift-off of every profile of a wind series, each classified by
//! its peak tension against the allowable tension F_break/K_SF_design (docs/model.md §8): safe (at or
//! below it), marginal (at most `marginal_factor` × it, 1.2 by default), dangerous (above, or the
//! ascent fails). Runs of consecutive safe instants are the launch windows. Profiles are screened
//! in parallel (rayon); results keep the series' time order.

use super::liftoff::{lift_off, Ascent, LiftoffError, LiftoffSettings};
use crate::mission::flight::Mission;
use crate::physics::environment::{DensitySource, Environment, EnvironmentError};
use crate::weather::series::WindSeries;
use chrono::{DateTime, Utc};
use rayon::prelude::*;
use serde::Serialize;
use thiserror::Error;

/// The classification thresholds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thresholds {
    /// Allowable tension, N: F_break / K_SF_design.
    pub allowable_tension_n: f64,
    /// Safe up to `safe_factor` × allowable (default 1.0).
    pub safe_factor: f64,
    /// Marginal up to `marginal_factor` × allowable (default 1.2).
    pub marginal_factor: f64,
}

/// The class of one launch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LaunchClass {
    /// Peak tension at or below the safe limit.
    Safe,
    /// Above it, at most the marginal limit.
    Marginal,
    /// Above the marginal limit, or the ascent fails.
    Dangerous,
}

impl LaunchClass {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Safe => "safe",
            Self::Marginal => "marginal",
            Self::Dangerous => "dangerous",
        }
    }
}

impl Thresholds {
    /// The class of `ascent`.
    pub fn classify(&self, ascent: &Ascent) -> LaunchClass {
        let peak = ascent.peak().map_or(0.0, |p| p.max_tension_n);
        if ascent.failure.is_some() || peak > self.marginal_factor * self.allowable_tension_n {
            LaunchClass::Dangerous
        } else if peak > self.safe_factor * self.allowable_tension_n {
            LaunchClass::Marginal
        } else {
            LaunchClass::Safe
        }
    }
}

/// One screened instant.
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenedLaunch {
    /// Valid time of the profile.
    pub time: DateTime<Utc>,
    /// The ascent.
    pub ascent: Ascent,
    /// Its class.
    pub class: LaunchClass,
}

/// A run of consecutive safe instants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaunchWindow {
    /// First safe instant.
    pub start: DateTime<Utc>,
    /// Last safe instant.
    pub end: DateTime<Utc>,
    /// Number of instants.
    pub instants: usize,
}

/// Why a screen could not run.
#[derive(Debug, Error)]
pub enum ScreenError {
    /// Bad lift-off settings or system.
    #[error(transparent)]
    Liftoff(#[from] LiftoffError),
    /// Profile density without profile temperature and pressure.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
}

/// Screens every profile of `series`; `progress` is called once per finished profile.
pub fn screen_launches(
    mission: &Mission,
    series: &WindSeries,
    density: DensitySource,
    settings: &LiftoffSettings,
    thresholds: &Thresholds,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<ScreenedLaunch>, ScreenError> {
    series
        .instants()
        .par_iter()
        .map(|instant| {
            let environment = Environment::new(&instant.profile, density)?;
            let ascent = lift_off(mission, &environment, settings)?;
            progress();
            Ok(ScreenedLaunch { time: instant.time, class: thresholds.classify(&ascent), ascent })
        })
        .collect()
}

/// The runs of consecutive safe instants, longest first (ties: earliest first).
pub fn launch_windows(launches: &[ScreenedLaunch]) -> Vec<LaunchWindow> {
    let mut windows: Vec<LaunchWindow> = Vec::new();
    let mut open: Option<LaunchWindow> = None;
    for launch in launches {
        match (launch.class, open.as_mut()) {
            (LaunchClass::Safe, Some(w)) => {
                w.end = launch.time;
                w.instants += 1;
            }
            (LaunchClass::Safe, None) => {
                open = Some(LaunchWindow { start: launch.time, end: launch.time, instants: 1 })
            }
            (_, _) => windows.extend(open.take()),
        }
    }
    windows.extend(open);
    windows.sort_by(|a, b| b.instants.cmp(&a.instants).then(a.start.cmp(&b.start)));
    windows
}
