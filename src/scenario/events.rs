//! `[events]`: the scenario's keys for the operator's event thresholds
//! ([`crate::mission::events::EventThresholds`], where their meaning and defaults are described),
//! validated with errors naming the file, the key and the value. Every key is optional; an absent
//! K_SF warning defaults to the mission's design K_SF.

use super::load::ScenarioError;
use crate::mission::events::{EventThresholds, DEFAULT_THETA_WARNING_DEG};
use serde::Deserialize;
use std::path::Path;

/// `[events]` as written in the scenario file (every key optional).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventsSection {
    /// Warn when K_SF is under this (default: `mission.design_safety_factor`).
    #[serde(default)]
    pub ksf_warning: Option<f64>,
    /// Warn when θ(h_gnd) is under this, degrees (default 10).
    #[serde(default)]
    pub theta_warning_deg: Option<f64>,
    /// Warn when the winch pays out or reels in faster than this, m/h (default: no limit).
    #[serde(default)]
    pub max_winch_rate_m_per_h: Option<f64>,
}

/// Validates `section` (absent: the defaults) of the scenario at `path`, with the mission's
/// design K_SF as the default K_SF warning.
pub fn event_thresholds(
    section: Option<&EventsSection>,
    design_safety_factor: Option<f64>,
    path: &Path,
) -> Result<EventThresholds, ScenarioError> {
    let invalid = |key: &str, value: f64, expected: &str| ScenarioError::Invalid {
        path: path.to_path_buf(),
        key: format!("events.{key}"),
        value,
        expected: expected.into(),
    };
    let section = section.cloned().unwrap_or_default();
    let ksf_warning = match section.ksf_warning {
        Some(k) if !(k.is_finite() && k > 0.0) => return Err(invalid("ksf_warning", k, "must be a finite number > 0")),
        Some(k) => Some(k),
        None => design_safety_factor,
    };
    let theta_warning_deg = section.theta_warning_deg.unwrap_or(DEFAULT_THETA_WARNING_DEG);
    if !(0.0..=90.0).contains(&theta_warning_deg) {
        return Err(invalid("theta_warning_deg", theta_warning_deg, "must be within [0, 90]"));
    }
    if let Some(r) = section.max_winch_rate_m_per_h {
        if !(r.is_finite() && r > 0.0) {
            return Err(invalid("max_winch_rate_m_per_h", r, "must be a finite number > 0"));
        }
    }
    Ok(EventThresholds { ksf_warning, theta_warning_deg, max_winch_rate_m_per_h: section.max_winch_rate_m_per_h })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_design_and_bad_values_name_the_key() {
        let p = Path::new("s.toml");
        let d = event_thresholds(None, Some(3.1), p).unwrap();
        assert_eq!(d, EventThresholds { ksf_warning: Some(3.1), ..EventThresholds::default() });
        let s = EventsSection {
            ksf_warning: Some(3.2),
            theta_warning_deg: Some(28.7),
            max_winch_rate_m_per_h: Some(500.0),
        };
        let t = event_thresholds(Some(&s), Some(3.1), p).unwrap();
        assert_eq!((t.ksf_warning, t.theta_warning_deg, t.max_winch_rate_m_per_h), (Some(3.2), 28.7, Some(500.0)));
        let bad = EventsSection { theta_warning_deg: Some(95.0), ..EventsSection::default() };
        let e = event_thresholds(Some(&bad), None, p).unwrap_err().to_string();
        assert!(e.contains("`events.theta_warning_deg` = 95"), "{e}");
        let bad = EventsSection { max_winch_rate_m_per_h: Some(-1.0), ..EventsSection::default() };
        assert!(event_thresholds(Some(&bad), None, p).is_err());
    }
}
