//! `[launch]`: how a lift-off is flown and when a launch director holds it — the winch's payout
//! limits for `launch --dynamic` and the surface and low-level wind limits of the launch screen
//! (docs/model.md §8).
//!
//! Defaults: payout at 5 m/s (a convention, not a free balloon's ascent rate — T1's top balloon
//! would climb at 21–29 m/s untethered; the payout optimiser finds the rate for a given day, see
//! [`crate::dynamics::liftoff::DEFAULT_PAYOUT_RATE_M_S`]), accelerating at 0.1 m/s² (50 s to full
//! speed, the dynamic model's winch default); the wind interpolated in time between the series'
//! profiles; no payout schedule; no turbulence. The wind limits are off by default, so the screen's
//! classes stay those of the tension alone (the paper's); launch crews hold the surface wind to
//! 2.5–4 m/s by balloon size (CNES, Canadian Space Agency) and `max_surface_wind_m_s = 4` with
//! `max_low_level_wind_m_s` over `low_level_height_m` (default 300 m) states such a rule.

use super::load::ScenarioError;
use crate::dynamics::liftoff::{DynamicLiftoffSettings, DEFAULT_PAYOUT_ACCELERATION_M_S2, DEFAULT_PAYOUT_RATE_M_S};
use crate::dynamics::schedule::PayoutSchedule;
use crate::dynamics::turbulence::TurbulenceSettings;
use crate::dynamics::winch::Winch;
use crate::launch::screen::{LaunchCriteria, DEFAULT_LOW_LEVEL_HEIGHT_M};
use serde::Deserialize;
use std::path::Path;

/// `[launch]` as written in the scenario file (every key optional).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchSection {
    /// Winch payout speed limit, m/s (default 5).
    #[serde(default)]
    pub payout_rate_m_s: Option<f64>,
    /// Winch payout acceleration limit, m/s² (default 0.1).
    #[serde(default)]
    pub payout_acceleration_m_s2: Option<f64>,
    /// Largest wind at the winch for a launch, m/s (default: no limit).
    #[serde(default)]
    pub max_surface_wind_m_s: Option<f64>,
    /// Top of the low-level band above the winch, m (default 300).
    #[serde(default)]
    pub low_level_height_m: Option<f64>,
    /// Largest wind anywhere in the low-level band, m/s (default: no limit).
    #[serde(default)]
    pub max_low_level_wind_m_s: Option<f64>,
    /// Payout rate by top-balloon altitude, `ALTITUDE_M:RATE_M_S,…` (default: none, the rate limit
    /// throughout); every rate within `payout_rate_m_s`.
    #[serde(default)]
    pub payout_schedule: Option<String>,
    /// Hold the launch profile for the whole dynamic lift-off instead of the wind interpolated in
    /// time toward the series' next profiles (default false).
    #[serde(default)]
    pub steady_wind: Option<bool>,
    /// Turbulence of the dynamic lift-off: `light`, `moderate` or `severe` (MIL-F-8785C's 10⁻²,
    /// 10⁻³, 10⁻⁵), or a probability of exceedance (default: none).
    #[serde(default)]
    pub turbulence: Option<TurbulenceKey>,
    /// Seeds flown through turbulence (default 20).
    #[serde(default)]
    pub turbulence_seeds: Option<u64>,
    /// Percentile of the seeds' peaks that classes a launch (default 95).
    #[serde(default)]
    pub turbulence_percentile: Option<f64>,
}

/// `turbulence = "moderate"` or `turbulence = 1e-3`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum TurbulenceKey {
    /// A severity's name.
    Name(String),
    /// A probability of exceedance.
    Probability(f64),
}

/// The validated `[launch]` section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaunchConfig {
    /// The winch's payout limits.
    pub winch: Winch,
    /// The wind limits of the launch screen.
    pub criteria: LaunchCriteria,
    /// The payout schedule (checked against the winch's limit).
    pub schedule: Option<PayoutSchedule>,
    /// Hold the launch profile for the whole dynamic lift-off.
    pub steady_wind: bool,
    /// Turbulence of the dynamic lift-off.
    pub turbulence: Option<TurbulenceSettings>,
}

impl Default for LaunchConfig {
    fn default() -> Self {
        Self {
            winch: Winch {
                max_rate_m_s: DEFAULT_PAYOUT_RATE_M_S,
                max_acceleration_m_s2: DEFAULT_PAYOUT_ACCELERATION_M_S2,
            },
            criteria: LaunchCriteria::default(),
            schedule: None,
            steady_wind: false,
            turbulence: None,
        }
    }
}

impl LaunchConfig {
    /// Validates `section` (absent: the defaults) of the scenario at `path`.
    pub fn from_section(section: Option<&LaunchSection>, path: &Path) -> Result<Self, ScenarioError> {
        let s = section.cloned().unwrap_or_default();
        let positive = |key: &str, value: Option<f64>| -> Result<Option<f64>, ScenarioError> {
            match value {
                Some(v) if !(v.is_finite() && v > 0.0) => Err(ScenarioError::Invalid {
                    path: path.to_path_buf(),
                    key: format!("launch.{key}"),
                    value: v,
                    expected: "must be a finite number > 0".into(),
                }),
                v => Ok(v),
            }
        };
        let d = Self::default();
        let winch = Winch {
            max_rate_m_s: positive("payout_rate_m_s", s.payout_rate_m_s)?.unwrap_or(d.winch.max_rate_m_s),
            max_acceleration_m_s2: positive("payout_acceleration_m_s2", s.payout_acceleration_m_s2)?
                .unwrap_or(d.winch.max_acceleration_m_s2),
        };
        let message = |key: &str, text: String| ScenarioError::Syntax {
            path: path.to_path_buf(),
            message: format!("`launch.{key}`: {text}"),
        };
        let schedule = match &s.payout_schedule {
            None => None,
            Some(text) => {
                let schedule: PayoutSchedule = text.parse().map_err(|e| message("payout_schedule", format!("{e}")))?;
                schedule.check_within(&winch).map_err(|e| message("payout_schedule", format!("{e}")))?;
                Some(schedule)
            }
        };
        let turbulence = match &s.turbulence {
            None => None,
            Some(key) => {
                let base = match key {
                    TurbulenceKey::Name(name) => TurbulenceSettings::severity(name).ok_or_else(|| {
                        message("turbulence", format!("`{name}` is not light, moderate, severe or a probability"))
                    })?,
                    TurbulenceKey::Probability(p) => {
                        TurbulenceSettings { probability_of_exceedance: *p, ..TurbulenceSettings::default() }
                    }
                };
                let t = TurbulenceSettings {
                    seeds: s.turbulence_seeds.map_or(base.seeds, |n| usize::try_from(n).unwrap_or(usize::MAX)),
                    percentile: s.turbulence_percentile.unwrap_or(base.percentile),
                    ..base
                };
                t.validate().map_err(|e| message("turbulence", format!("{e}")))?;
                Some(t)
            }
        };
        Ok(Self {
            winch,
            criteria: LaunchCriteria {
                max_surface_wind_m_s: positive("max_surface_wind_m_s", s.max_surface_wind_m_s)?,
                low_level_height_m: positive("low_level_height_m", s.low_level_height_m)?
                    .unwrap_or(DEFAULT_LOW_LEVEL_HEIGHT_M),
                max_low_level_wind_m_s: positive("max_low_level_wind_m_s", s.max_low_level_wind_m_s)?,
            },
            schedule,
            steady_wind: s.steady_wind.unwrap_or(false),
            turbulence,
        })
    }

    /// The dynamic lift-off's settings this section gives (the winch, the schedule, the wind in
    /// time, the turbulence), the others at their defaults.
    pub fn dynamic_settings(&self) -> DynamicLiftoffSettings {
        DynamicLiftoffSettings {
            winch: self.winch,
            schedule: self.schedule,
            steady_wind: self.steady_wind,
            turbulence: self.turbulence,
            ..DynamicLiftoffSettings::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_bad_values_name_the_key() {
        let p = Path::new("s.toml");
        assert_eq!(LaunchConfig::from_section(None, p).unwrap(), LaunchConfig::default());
        let bad = LaunchSection { payout_rate_m_s: Some(-2.0), ..Default::default() };
        let e = LaunchConfig::from_section(Some(&bad), p).unwrap_err().to_string();
        assert!(e.contains("launch.payout_rate_m_s") && e.contains("-2"), "{e}");
        let nan = LaunchSection { max_surface_wind_m_s: Some(f64::NAN), ..Default::default() };
        let e = LaunchConfig::from_section(Some(&nan), p).unwrap_err().to_string();
        assert!(e.contains("launch.max_surface_wind_m_s"), "{e}");
        let set =
            LaunchSection { max_surface_wind_m_s: Some(4.0), low_level_height_m: Some(500.0), ..Default::default() };
        let c = LaunchConfig::from_section(Some(&set), p).unwrap().criteria;
        assert_eq!((c.max_surface_wind_m_s, c.low_level_height_m, c.max_low_level_wind_m_s), (Some(4.0), 500.0, None));
    }

    #[test]
    fn schedule_steady_wind_and_turbulence_keys() {
        let p = Path::new("s.toml");
        let text = r#"
            payout_rate_m_s = 6.0
            payout_schedule = "8000:3,15000:6,30000:5"
            steady_wind = true
            turbulence = "severe"
            turbulence_seeds = 8
        "#;
        let section: LaunchSection = toml::from_str(text).unwrap();
        let c = LaunchConfig::from_section(Some(&section), p).unwrap();
        assert_eq!(c.schedule.unwrap().to_string(), "8000:3,15000:6,30000:5");
        assert!(c.steady_wind);
        let t = c.turbulence.unwrap();
        assert_eq!((t.probability_of_exceedance, t.seeds, t.percentile), (1e-5, 8, 95.0));
        let d = c.dynamic_settings();
        assert_eq!((d.schedule, d.steady_wind, d.turbulence, d.winch), (c.schedule, true, c.turbulence, c.winch));
        let bad = |text: &str| {
            let section: LaunchSection = toml::from_str(text).unwrap();
            LaunchConfig::from_section(Some(&section), p).unwrap_err().to_string()
        };
        let e = bad(r#"payout_schedule = "8000:3,15000:x""#);
        assert!(e.contains("launch.payout_schedule") && e.contains("piece 2 `15000:x`"), "{e}");
        let e = bad(r#"payout_schedule = "8000:3,30000:9""#);
        assert!(e.contains("launch.payout_schedule") && e.contains("above the winch's limit of 5 m/s"), "{e}");
        assert!(bad(r#"turbulence = "stormy""#).contains("launch.turbulence"));
        assert!(bad("turbulence = 0.5").contains("probability_of_exceedance"));
        assert!(bad("turbulence = 1e-3\nturbulence_seeds = 0").contains("seeds"));
        let p2: LaunchSection = toml::from_str("turbulence = 1e-2").unwrap();
        let t = LaunchConfig::from_section(Some(&p2), p).unwrap().turbulence.unwrap();
        assert_eq!(t.probability_of_exceedance, 1e-2);
    }
}
