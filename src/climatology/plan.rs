//! The climatology's settings and its plan: a scenario's mission, the launch screen's thresholds
//! and settings and the hold check's replay settings, built from a [`Scenario`] plus explicit
//! [`ClimatologySettings`] and validated once, before any profile is read. The plan's
//! fingerprint identifies every number that decides a result, so that a part file written under
//! another plan is recognised on restart.

use super::units::Site;
use crate::launch::screen::{ScreenError, ScreenSettings, Thresholds};
use crate::mission::flight::Mission;
use crate::mission::replay::{ReplayError, ReplaySettings};
use crate::physics::solar::GeoPosition;
use crate::plan::screen::{DynamicOverrides, ScreenOverrides, ScreenSetup};
use crate::plan::PlanError;
use crate::scenario::load::{Scenario, ScenarioError};
use crate::weather::series::SeriesError;
use thiserror::Error;

/// Default minimum length of a launch window counted in `days_with_window`, hours.
pub const DEFAULT_WINDOW_H: f64 = 6.0;
/// Default percentiles of K_SF and θ(h_gnd), per cent.
pub const DEFAULT_PERCENTILES: [f64; 3] = [5.0, 50.0, 95.0];
/// Default altitude step of the lift-off's coarse scan, m (the `launch` command's default).
pub const DEFAULT_STEP_M: f64 = 500.0;

/// What a climatology computes, besides the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimatologySettings {
    /// Shortest safe launch window a day must offer to count in `days_with_window`, hours
    /// (default 6).
    pub window_h: f64,
    /// Percentiles of K_SF and θ(h_gnd) over the held profiles, per cent, each in [0, 100]
    /// (default 5, 50, 95).
    pub percentiles: Vec<f64>,
    /// Class each profile by the dynamic lift-off instead of the quasi-static one (default
    /// false; about a hundred times the work).
    pub dynamic: bool,
    /// Altitude step of the quasi-static lift-off's coarse scan, m (default 500, as `launch`;
    /// the peak is then located between the steps).
    pub step_m: f64,
    /// K_SF_design of the allowable tension (default `None`: the scenario's
    /// `mission.design_safety_factor`).
    pub design_ksf: Option<f64>,
    /// Safe up to this factor on the allowable tension (default 1.0).
    pub safe_factor: f64,
    /// Marginal up to this factor on the allowable tension (default 1.2).
    pub marginal_factor: f64,
    /// Payout speed limit of the dynamic lift-off, m/s (default `None`: the scenario's
    /// `[launch] payout_rate_m_s`).
    pub payout_rate_m_s: Option<f64>,
    /// Longest tether segment of the dynamic lift-off, m (default 1,000).
    pub max_segment_m: f64,
}

impl Default for ClimatologySettings {
    fn default() -> Self {
        Self {
            window_h: DEFAULT_WINDOW_H,
            percentiles: DEFAULT_PERCENTILES.to_vec(),
            dynamic: false,
            step_m: DEFAULT_STEP_M,
            design_ksf: None,
            safe_factor: 1.0,
            marginal_factor: 1.2,
            payout_rate_m_s: None,
            max_segment_m: 1000.0,
        }
    }
}

/// Why a climatology cannot be planned or run.
#[derive(Debug, Error)]
pub enum ClimatologyError {
    /// The scenario lacks what the climatology needs.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A setting out of range: its name, value and what is expected.
    #[error("`{name}` = {value} is not valid: {expected}")]
    Setting {
        /// The setting, with its unit.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is expected.
        expected: &'static str,
    },
    /// The launch screen failed on a profile (bad settings, profile density without thermo…).
    #[error("site {site}, profile at {time}")]
    Screen {
        /// The site.
        site: String,
        /// The profile's valid time.
        time: String,
        /// The screen's error (boxed: it is the largest variant by far).
        source: Box<ScreenError>,
    },
    /// The hold check failed on a profile.
    #[error("site {site}, profile at {time}: hold check")]
    Hold {
        /// The site.
        site: String,
        /// The profile's valid time.
        time: String,
        /// The replay's error.
        source: ReplayError,
    },
    /// Profiles that make no series (not increasing in time).
    #[error("site {site}")]
    Series {
        /// The site.
        site: String,
        /// What is wrong.
        source: SeriesError,
    },
    /// Rows of two parts at the same time for the same site (overlapping units).
    #[error("site {site}: two results at {time} (parts that overlap in time)")]
    DuplicateTime {
        /// The site.
        site: String,
        /// The time.
        time: String,
    },
    /// The launch screen's settings (the launch screen plan's checks, option and value named).
    #[error(transparent)]
    Setup(Box<PlanError>),
    /// The wind input cannot be read (file, variable, key and value named).
    #[error("{0}")]
    Input(String),
    /// A part file or output file problem (path named).
    #[error("{0}")]
    Output(String),
}

/// A validated climatology: everything a unit's evaluation needs, shared by every unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ClimatologyPlan {
    /// The settings it was built with.
    pub settings: ClimatologySettings,
    /// The scenario's name.
    pub scenario_name: String,
    /// The mission flown (its site and winch altitude are replaced per site, see
    /// [`ClimatologyPlan::mission_at`]).
    pub mission: Mission,
    /// K_SF_design of the allowable tension.
    pub design_ksf: f64,
    /// The launch classes' thresholds.
    pub thresholds: Thresholds,
    /// The launch screen's settings (quasi-static or dynamic, and the wind limits).
    pub screen: ScreenSettings,
    /// The hold check's settings: a replay of one instant without leak.
    pub hold: ReplaySettings,
}

impl ClimatologyPlan {
    /// The plan of `scenario` under `settings`, validated.
    ///
    /// # Example
    /// A month of the bundled synthetic series at the scenario's site, as one unit, aggregated
    /// (what `stratotether climatology` does per site × year, and a Dask worker per task):
    /// ```
    /// use stratotether::climatology::aggregate::merge;
    /// use stratotether::climatology::evaluate::evaluate_unit;
    /// use stratotether::climatology::plan::{ClimatologyPlan, ClimatologySettings};
    /// use stratotether::climatology::source::scenario_site;
    /// use stratotether::io::wind_file::read_wind_series;
    /// use stratotether::scenario::load::Scenario;
    ///
    /// let scenario = Scenario::load("scenarios/t1.toml".as_ref())?;
    /// let settings = ClimatologySettings::default();
    /// let plan = ClimatologyPlan::new(&scenario, settings.clone())?;
    /// let site = scenario_site(&scenario).expect("the scenario names its site");
    /// let (series, _) = read_wind_series("scenarios/wind/siziwangqi-2019-07-synthetic.csv".as_ref(), None)?;
    /// let unit = evaluate_unit(&plan, &site, series.into_instants())?;
    /// let aggregate = merge(vec![unit], &settings)?;
    /// // July, four valid times a day: one row per hour of day, 31 profiles each.
    /// assert_eq!(aggregate.rows.len(), 4);
    /// assert!(aggregate.rows.iter().all(|r| r.month == 7 && r.profiles == 31));
    /// assert!(aggregate.rows.iter().all(|r| (0.0..=1.0).contains(&r.safe_launch_fraction)));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(scenario: &Scenario, settings: ClimatologySettings) -> Result<Self, ClimatologyError> {
        let mission = scenario.mission()?;
        if !(settings.window_h.is_finite() && settings.window_h > 0.0) {
            return Err(setting("window_h (h)", settings.window_h, "a positive number of hours"));
        }
        if settings.percentiles.is_empty() {
            return Err(setting("percentiles (%)", f64::NAN, "at least one percentile"));
        }
        for &p in &settings.percentiles {
            if !(0.0..=100.0).contains(&p) {
                return Err(setting("percentiles (%)", p, "a percentile between 0 and 100"));
            }
        }
        let (design_ksf, thresholds, screen) = screen_setup(scenario, &settings)?;
        let hold = ReplaySettings {
            leakage: false,
            density: scenario.density,
            // The profile's nodes are not needed; the equilibrium is the same without them.
            solver: crate::physics::equilibrium::SolverSettings { record_profile: false, ..scenario.solver },
            batch_size: 1,
        };
        Ok(Self { settings, scenario_name: scenario.name.clone(), mission, design_ksf, thresholds, screen, hold })
    }

    /// The mission at `site`: its winch at the site's ground altitude and the sun reckoned there.
    pub fn mission_at(&self, site: &Site) -> Mission {
        Mission {
            ground_altitude_m: site.ground_altitude_m,
            site: Some(GeoPosition { latitude_deg: site.latitude_deg, longitude_deg: site.longitude_deg }),
            ..self.mission
        }
    }

    /// A fingerprint of every number that decides a result (the validated mission, thresholds,
    /// screen and hold settings, the statistics' settings, the engine's version), 16 hex digits.
    /// Equal plans give equal fingerprints on every run of the same build.
    pub fn fingerprint(&self) -> String {
        let text = format!(
            "stratotether {} climatology v{}: {:?} {:?} {:?} {:?} {:?} {}",
            env!("CARGO_PKG_VERSION"),
            super::units::PART_FORMAT_VERSION,
            self.mission,
            self.thresholds,
            self.screen,
            self.hold,
            self.settings,
            self.design_ksf
        );
        format!("{:016x}", fnv1a64(text.as_bytes()))
    }
}

fn setting(name: &'static str, value: f64, expected: &'static str) -> ClimatologyError {
    ClimatologyError::Setting { name, value, expected }
}

/// FNV-1a, 64 bits: a stable hash for identities (not for security).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The launch screen's thresholds and settings: the launch screen plan's own
/// ([`ScreenSetup`]), so a climatology classes a profile as `launch` does. The dynamic lift-off
/// holds each profile for its whole ascent (`steady_wind`): the climatology evaluates each
/// profile on its own, which is what lets it stream, resume and spread over workers.
fn screen_setup(
    scenario: &Scenario,
    settings: &ClimatologySettings,
) -> Result<(f64, Thresholds, ScreenSettings), ClimatologyError> {
    let overrides = ScreenOverrides {
        step_m: settings.step_m,
        design_ksf: settings.design_ksf,
        safe_factor: settings.safe_factor,
        marginal_factor: settings.marginal_factor,
        dynamic: settings.dynamic.then(|| DynamicOverrides {
            payout_rate_m_s: settings.payout_rate_m_s,
            max_segment_m: settings.max_segment_m,
            steady_wind: true,
            ..DynamicOverrides::default()
        }),
        ..ScreenOverrides::default()
    };
    let setup = ScreenSetup::new(scenario, &overrides).map_err(|e| ClimatologyError::Setup(Box::new(e)))?;
    Ok((setup.design_ksf, setup.thresholds, setup.settings))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t1() -> Scenario {
        Scenario::load(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/t1.toml").as_ref()).unwrap()
    }

    #[test]
    fn the_plan_takes_the_scenario_and_checks_the_settings() {
        let plan = ClimatologyPlan::new(&t1(), ClimatologySettings::default()).unwrap();
        assert_eq!(plan.design_ksf, 3.1);
        let allowable = plan.mission.system.tether.breaking_force_n / 3.1;
        assert!((plan.thresholds.allowable_tension_n - allowable).abs() < 1e-9);
        assert!(plan.screen.dynamic.is_none());
        assert!(!plan.hold.leakage);
        let bad = |s: ClimatologySettings| ClimatologyPlan::new(&t1(), s).unwrap_err().to_string();
        assert!(bad(ClimatologySettings { window_h: 0.0, ..Default::default() }).contains("window_h"));
        assert!(bad(ClimatologySettings { percentiles: vec![101.0], ..Default::default() }).contains("101"));
        assert!(bad(ClimatologySettings { marginal_factor: 0.5, ..Default::default() }).contains("--marginal-factor"));
    }

    #[test]
    fn the_fingerprint_follows_every_setting() {
        let a = ClimatologyPlan::new(&t1(), ClimatologySettings::default()).unwrap();
        let b = ClimatologyPlan::new(&t1(), ClimatologySettings::default()).unwrap();
        assert_eq!(a.fingerprint(), b.fingerprint());
        assert_eq!(a.fingerprint().len(), 16);
        let c = ClimatologyPlan::new(&t1(), ClimatologySettings { window_h: 5.0, ..Default::default() }).unwrap();
        assert_ne!(a.fingerprint(), c.fingerprint());
        let d = ClimatologyPlan::new(&t1(), ClimatologySettings { design_ksf: Some(3.0), ..Default::default() });
        assert_ne!(a.fingerprint(), d.unwrap().fingerprint());
    }
}
