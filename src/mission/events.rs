//! The operator's events: what a replay flags on its `/events` channel (docs/model.md §5 outputs).
//!
//! A failed instant is always an error event. The warnings compare the instant's outputs with
//! thresholds an operator sets: K_SF under `ksf_warning` (default: the mission's design K_SF, so
//! a system flown as designed is flagged only when it eats into its margin), θ(h_gnd) under
//! `theta_warning_deg` (default 10°, the design method's ground angle at max K_SF), and a winch
//! speed (pay-out or reel-in since the previous instant, averaged over the interval) above
//! `max_winch_rate_m_per_h` (default: none, no winch events). The same thresholds are written on
//! `/mission/state` so that the viewer's plots can draw them as reference lines. A scenario's
//! `[events]` section is parsed and validated into these by `scenario::events`.

/// Default θ(h_gnd) warning, degrees.
pub const DEFAULT_THETA_WARNING_DEG: f64 = 10.0;

/// The validated thresholds of the operator's events.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventThresholds {
    /// Warn when K_SF is under this (none: no K_SF events).
    pub ksf_warning: Option<f64>,
    /// Warn when θ(h_gnd) is under this, degrees.
    pub theta_warning_deg: f64,
    /// Warn when |winch rate| is above this, m/h (none: no winch events).
    pub max_winch_rate_m_per_h: Option<f64>,
}

impl Default for EventThresholds {
    fn default() -> Self {
        Self { ksf_warning: None, theta_warning_deg: DEFAULT_THETA_WARNING_DEG, max_winch_rate_m_per_h: None }
    }
}
