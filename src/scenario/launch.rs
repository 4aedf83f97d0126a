//! `[launch]`: how a lift-off is flown and when a launch director holds it — the winch's payout
//! limits for `launch --dynamic` and the surface and low-level wind limits of the launch screen
//! (docs/model.md §8).
//!
//! Defaults: payout at 5 m/s, the ascent rate of a free zero-pressure scientific balloon (so the
//! top balloon climbs about as fast as it would untethered), accelerating at 0.1 m/s² (50 s to full
//! speed, the dynamic model's winch default). The wind limits are off by default, so the screen's
//! classes stay those of the tension alone (the paper's); launch crews hold the surface wind to
//! 2.5–4 m/s by balloon size (CNES, Canadian Space Agency) and `max_surface_wind_m_s = 4` with
//! `max_low_level_wind_m_s` over `low_level_height_m` (default 300 m) states such a rule.

use super::load::ScenarioError;
use crate::dynamics::liftoff::{DEFAULT_PAYOUT_ACCELERATION_M_S2, DEFAULT_PAYOUT_RATE_M_S};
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
}

/// The validated `[launch]` section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaunchConfig {
    /// The winch's payout limits.
    pub winch: Winch,
    /// The wind limits of the launch screen.
    pub criteria: LaunchCriteria,
}

impl Default for LaunchConfig {
    fn default() -> Self {
        Self {
            winch: Winch {
                max_rate_m_s: DEFAULT_PAYOUT_RATE_M_S,
                max_acceleration_m_s2: DEFAULT_PAYOUT_ACCELERATION_M_S2,
            },
            criteria: LaunchCriteria::default(),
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
        Ok(Self {
            winch: Winch {
                max_rate_m_s: positive("payout_rate_m_s", s.payout_rate_m_s)?.unwrap_or(d.winch.max_rate_m_s),
                max_acceleration_m_s2: positive("payout_acceleration_m_s2", s.payout_acceleration_m_s2)?
                    .unwrap_or(d.winch.max_acceleration_m_s2),
            },
            criteria: LaunchCriteria {
                max_surface_wind_m_s: positive("max_surface_wind_m_s", s.max_surface_wind_m_s)?,
                low_level_height_m: positive("low_level_height_m", s.low_level_height_m)?
                    .unwrap_or(DEFAULT_LOW_LEVEL_HEIGHT_M),
                max_low_level_wind_m_s: positive("max_low_level_wind_m_s", s.max_low_level_wind_m_s)?,
            },
        })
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
}
