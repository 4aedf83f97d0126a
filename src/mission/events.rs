//! The operator's events: what a run flags, decided once from its records by the thresholds
//! (docs/model.md §5 outputs), and only formatted by the logs.
//!
//! The thresholds compare an instant's outputs with limits an operator sets: K_SF under
//! `ksf_warning` (default: the mission's design K_SF, so a system flown as designed is flagged
//! only when it eats into its margin), θ(h_gnd) under `theta_warning_deg` (default 10°, the
//! design method's ground angle at max K_SF), and a winch speed (pay-out or reel-in since the
//! previous instant, averaged over the interval) above `max_winch_rate_m_per_h` (default: none, no
//! winch events). Besides these, the model itself flags an instant that cannot hold the target
//! altitude, a largest tension at or above the tether's breaking force (K_SF ≤ 1: the tether
//! breaks), a balloon venting helium and a superpressure balloon over its rated overpressure
//! (burst risk). The same thresholds are written on `/mission/state` so that the viewer's plots can
//! draw them as reference lines. A scenario's `[events]` section is parsed and validated into
//! these by `scenario::events`.
//!
//! **One rule for every run (a replay's instants, a dynamic run's frames): an event marks a
//! change.** Each condition above is an episode: its start is logged at the first instant it holds
//! (with the value there), and its end at the first instant it no longer holds (with the extreme
//! reached in between, or what was vented), so a condition that lasts a week is two events, not
//! one per instant. An instant where a value does not exist (a failed instant has no K_SF; the
//! first has no winch rate) leaves that condition as it was. [`EventDetector`] carries the
//! episodes from one reading to the next; its [`Event`]s are the same whoever formats them.

use super::replay::InstantRecord;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::equilibrium::Failure;
use crate::physics::gas::GasState;
use std::fmt;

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

/// Which balloon an event is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Balloon {
    /// The top balloon.
    Top,
    /// The middle balloon.
    Middle,
}

impl Balloon {
    /// `top` or `middle`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Top => "top",
            Self::Middle => "middle",
        }
    }
}

/// How serious an event is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum EventLevel {
    /// A change worth knowing (an episode's end, venting).
    Info,
    /// A threshold crossed.
    Warning,
    /// The system cannot hold, or its tether breaks.
    Error,
}

impl EventLevel {
    /// `info`, `warning` or `error`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Info => "info",
            Self::Warning => "warning",
            Self::Error => "error",
        }
    }
}

/// One event: the start or the end of an episode of one condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The system cannot hold the target altitude (from this instant on).
    CannotHold {
        /// Why, as the solver says it.
        failure: Failure,
    },
    /// It holds again after instants where it could not.
    HoldsAgain {
        /// Readings in a row that could not hold.
        failed_readings: usize,
    },
    /// The largest tension reaches the tether's breaking force (K_SF ≤ 1).
    TetherBreaks {
        /// Largest tension, N.
        max_tension_n: f64,
        /// Breaking force, N.
        breaking_force_n: f64,
    },
    /// The largest tension is under the breaking force again.
    TetherHoldsAgain {
        /// Largest tension now, N.
        max_tension_n: f64,
        /// The highest it reached in the episode, N.
        highest_n: f64,
    },
    /// A superpressure balloon's overpressure exceeds its rating.
    BurstRisk {
        /// The balloon.
        balloon: Balloon,
        /// Overpressure of the gas over the air, Pa.
        superpressure_pa: f64,
        /// By how much it exceeds the rating, Pa.
        over_rating_pa: f64,
    },
    /// The overpressure is within the rating again.
    BurstRiskOver {
        /// The balloon.
        balloon: Balloon,
        /// Overpressure now, Pa.
        superpressure_pa: f64,
        /// The most it exceeded the rating by in the episode, Pa.
        highest_over_rating_pa: f64,
    },
    /// A zero-pressure balloon starts venting helium (its gas fills the envelope).
    VentingStarts {
        /// The balloon.
        balloon: Balloon,
        /// Helium vented at this reading, kg.
        vented_kg: f64,
        /// Where the balloon is, m.
        altitude_m: f64,
        /// Helium vented since the start of the run, kg.
        total_vented_kg: f64,
    },
    /// It vents no more.
    VentingStops {
        /// The balloon.
        balloon: Balloon,
        /// Helium vented in the episode, kg.
        vented_kg: f64,
        /// Helium vented since the start of the run, kg.
        total_vented_kg: f64,
    },
    /// K_SF goes under its warning.
    SafetyFactorLow {
        /// K_SF.
        ksf: f64,
        /// The warning.
        warning: f64,
        /// The design K_SF, if known.
        design: Option<f64>,
    },
    /// K_SF is at or above its warning again.
    SafetyFactorRecovers {
        /// K_SF now.
        ksf: f64,
        /// The warning.
        warning: f64,
        /// The lowest it reached in the episode.
        lowest: f64,
    },
    /// θ(h_gnd) goes under its warning.
    GroundAngleLow {
        /// θ(h_gnd), degrees.
        theta_deg: f64,
        /// The warning, degrees.
        warning_deg: f64,
    },
    /// θ(h_gnd) is at or above its warning again.
    GroundAngleRecovers {
        /// θ(h_gnd) now, degrees.
        theta_deg: f64,
        /// The warning, degrees.
        warning_deg: f64,
        /// The lowest it reached in the episode, degrees.
        lowest_deg: f64,
    },
    /// The winch pays out or reels in faster than its limit.
    WinchFast {
        /// Pay-out rate, m/h (negative: reeling in).
        rate_m_per_h: f64,
        /// The limit on |rate|, m/h.
        limit_m_per_h: f64,
    },
    /// The winch is within its limit again.
    WinchWithinLimit {
        /// Pay-out rate now, m/h.
        rate_m_per_h: f64,
        /// The limit on |rate|, m/h.
        limit_m_per_h: f64,
        /// The fastest |rate| in the episode, m/h.
        fastest_m_per_h: f64,
    },
}

impl Event {
    /// How serious it is: the model's failures are errors, a threshold crossed a warning, an
    /// episode's end and venting information.
    pub fn level(&self) -> EventLevel {
        match self {
            Self::CannotHold { .. } | Self::TetherBreaks { .. } => EventLevel::Error,
            Self::BurstRisk { .. }
            | Self::SafetyFactorLow { .. }
            | Self::GroundAngleLow { .. }
            | Self::WinchFast { .. } => EventLevel::Warning,
            _ => EventLevel::Info,
        }
    }

    /// A short machine-readable name of the condition and whether it starts or ends.
    pub fn code(&self) -> &'static str {
        match self {
            Self::CannotHold { .. } => "cannot_hold",
            Self::HoldsAgain { .. } => "holds_again",
            Self::TetherBreaks { .. } => "tether_breaks",
            Self::TetherHoldsAgain { .. } => "tether_holds_again",
            Self::BurstRisk { .. } => "burst_risk",
            Self::BurstRiskOver { .. } => "burst_risk_over",
            Self::VentingStarts { .. } => "venting_starts",
            Self::VentingStops { .. } => "venting_stops",
            Self::SafetyFactorLow { .. } => "ksf_low",
            Self::SafetyFactorRecovers { .. } => "ksf_recovers",
            Self::GroundAngleLow { .. } => "theta_low",
            Self::GroundAngleRecovers { .. } => "theta_recovers",
            Self::WinchFast { .. } => "winch_fast",
            Self::WinchWithinLimit { .. } => "winch_within_limit",
        }
    }
}

impl fmt::Display for Event {
    /// The event in words, with its numbers rounded for reading (no time: the log adds its own).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let way = |rate: f64| if rate > 0.0 { "paying out" } else { "reeling in" };
        match self {
            Self::CannotHold { failure } => write!(f, "cannot hold: {failure}"),
            Self::HoldsAgain { failed_readings } => {
                let s = if *failed_readings == 1 { "" } else { "s" };
                write!(f, "holds the target altitude again, after {failed_readings} instant{s} that could not")
            }
            Self::TetherBreaks { max_tension_n, breaking_force_n } => write!(
                f,
                "the largest tension {:.0} kgf reaches the breaking force {:.0} kgf (K_SF {:.3}): the tether breaks",
                max_tension_n / G,
                breaking_force_n / G,
                breaking_force_n / max_tension_n
            ),
            Self::TetherHoldsAgain { max_tension_n, highest_n } => write!(
                f,
                "the largest tension {:.0} kgf is under the breaking force again (highest {:.0} kgf)",
                max_tension_n / G,
                highest_n / G
            ),
            Self::BurstRisk { balloon, superpressure_pa, over_rating_pa } => write!(
                f,
                "{} balloon overpressure {superpressure_pa:.0} Pa above its rating by {over_rating_pa:.0} Pa (burst risk)",
                balloon.name()
            ),
            Self::BurstRiskOver { balloon, superpressure_pa, highest_over_rating_pa } => write!(
                f,
                "{} balloon overpressure {superpressure_pa:.0} Pa within its rating again (at most {highest_over_rating_pa:.0} Pa above it)",
                balloon.name()
            ),
            Self::VentingStarts { balloon, vented_kg, altitude_m, total_vented_kg } => write!(
                f,
                "{} balloon venting: {vented_kg:.3} kg of helium at {altitude_m:.0} m ({total_vented_kg:.3} kg in all)",
                balloon.name()
            ),
            Self::VentingStops { balloon, vented_kg, total_vented_kg } => write!(
                f,
                "{} balloon stops venting: {vented_kg:.3} kg vented ({total_vented_kg:.3} kg in all)",
                balloon.name()
            ),
            Self::SafetyFactorLow { ksf, warning, design } => {
                let design = design.map_or(String::new(), |d| format!(", design {d}"));
                write!(f, "K_SF {ksf:.3} under the warning {warning}{design}")
            }
            Self::SafetyFactorRecovers { ksf, warning, lowest } => {
                write!(f, "K_SF {ksf:.3} at or above the warning {warning} again (lowest {lowest:.3})")
            }
            Self::GroundAngleLow { theta_deg, warning_deg } => {
                write!(f, "θ(h_gnd) {theta_deg:.1}° under the warning {warning_deg}°")
            }
            Self::GroundAngleRecovers { theta_deg, warning_deg, lowest_deg } => {
                write!(f, "θ(h_gnd) {theta_deg:.1}° at or above the warning {warning_deg}° again (lowest {lowest_deg:.1}°)")
            }
            Self::WinchFast { rate_m_per_h, limit_m_per_h } => write!(
                f,
                "winch {} at {:.0} m/h, above the limit {limit_m_per_h} m/h",
                way(*rate_m_per_h),
                rate_m_per_h.abs()
            ),
            Self::WinchWithinLimit { rate_m_per_h, limit_m_per_h, fastest_m_per_h } => write!(
                f,
                "winch at {:.0} m/h, within the limit {limit_m_per_h} m/h again (fastest {fastest_m_per_h:.0} m/h)",
                rate_m_per_h.abs()
            ),
        }
    }
}

/// One balloon's gas at a reading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalloonReading {
    /// Which balloon.
    pub balloon: Balloon,
    /// Where it is, m (`None`: unknown, the middle balloon of an instant that cannot hold).
    pub altitude_m: Option<f64>,
    /// Helium vented at this reading, kg.
    pub vented_now_kg: f64,
    /// Helium vented since the start of the run, kg.
    pub vented_kg: f64,
    /// Its gas state (`None` where its altitude is unknown).
    pub gas: Option<GasState>,
}

/// What the events are decided from: one instant's values, wherever they come from (a replay
/// instant, a frame of a dynamic run).
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// Why the system cannot hold here (`None`: it holds).
    pub failure: Option<Failure>,
    /// Largest tension, N (`None` when it cannot hold).
    pub max_tension_n: Option<f64>,
    /// The tether's breaking force, N.
    pub breaking_force_n: f64,
    /// θ(h_gnd), degrees (`None` when it cannot hold).
    pub theta_ground_deg: Option<f64>,
    /// Pay-out rate, m/h (negative: reeling in; `None` when unknown).
    pub payout_rate_m_per_h: Option<f64>,
    /// The balloons' gas.
    pub balloons: Vec<BalloonReading>,
}

impl Reading {
    /// The reading of a replay instant.
    pub fn of_instant(record: &InstantRecord) -> Self {
        let s = record.solution();
        let gas = |balloon: Balloon, g: &super::replay::BalloonGas| BalloonReading {
            balloon,
            altitude_m: g.altitude_m,
            vented_now_kg: g.vented_now_kg,
            vented_kg: g.vented_kg,
            gas: g.state,
        };
        let mut balloons = vec![gas(Balloon::Top, &record.top_gas)];
        balloons.extend(record.middle_gas.as_ref().map(|g| gas(Balloon::Middle, g)));
        Self {
            failure: record.failure().copied(),
            max_tension_n: s.map(|s| s.max_tension_n),
            breaking_force_n: s.map_or(f64::INFINITY, |s| s.breaking_force_n),
            theta_ground_deg: s.map(|s| s.ground_angle_deg()),
            payout_rate_m_per_h: record.payout_rate_m_per_h,
            balloons,
        }
    }
}

/// Decides the events of a run, reading after reading in time order (the one rule of the module
/// notes: an event marks the start or the end of a condition).
#[derive(Debug, Clone, PartialEq)]
pub struct EventDetector {
    thresholds: EventThresholds,
    design_ksf: Option<f64>,
    /// Each condition's episode under way, as the extreme so far (lowest K_SF or θ, highest
    /// tension, overpressure or rate, helium vented), or for a failure the readings that failed.
    failing: Option<usize>,
    breaking: Option<f64>,
    ksf_low: Option<f64>,
    theta_low: Option<f64>,
    winch_fast: Option<f64>,
    /// Per balloon (top, middle): over its rating, venting.
    over_rating: [Option<f64>; 2],
    venting: [Option<f64>; 2],
}

/// Carries one condition from reading to reading: `now` is `None` where the value is unknown
/// (the condition stays as it was), else whether the condition holds and the value to keep the
/// extreme of (`keep` picks the extreme of two). Returns the event that starts or ends it.
fn step(
    episode: &mut Option<f64>,
    now: Option<(bool, f64)>,
    keep: fn(f64, f64) -> f64,
    start: impl FnOnce(f64) -> Event,
    end: impl FnOnce(f64, f64) -> Event,
) -> Option<Event> {
    let (holds, value) = now?;
    match (*episode, holds) {
        (None, true) => {
            *episode = Some(value);
            Some(start(value))
        }
        (Some(extreme), true) => {
            *episode = Some(keep(extreme, value));
            None
        }
        (Some(extreme), false) => {
            *episode = None;
            Some(end(value, extreme))
        }
        (None, false) => None,
    }
}

impl EventDetector {
    /// A detector of a run flagged by `thresholds`, whose system was designed for `design_ksf`.
    pub fn new(thresholds: EventThresholds, design_ksf: Option<f64>) -> Self {
        Self {
            thresholds,
            design_ksf,
            failing: None,
            breaking: None,
            ksf_low: None,
            theta_low: None,
            winch_fast: None,
            over_rating: [None; 2],
            venting: [None; 2],
        }
    }

    /// The events of the next reading: failure, tether break, each balloon's overpressure and
    /// venting, K_SF, θ(h_gnd), winch, in that order.
    pub fn events(&mut self, r: &Reading) -> Vec<Event> {
        let mut out = Vec::new();
        match (&r.failure, self.failing) {
            (Some(failure), None) => {
                self.failing = Some(1);
                out.push(Event::CannotHold { failure: *failure });
            }
            (Some(_), Some(n)) => self.failing = Some(n + 1),
            (None, Some(n)) => {
                self.failing = None;
                out.push(Event::HoldsAgain { failed_readings: n });
            }
            (None, None) => {}
        }
        let breaking = r.breaking_force_n;
        out.extend(step(
            &mut self.breaking,
            r.max_tension_n.map(|t| (t >= breaking, t)),
            f64::max,
            |t| Event::TetherBreaks { max_tension_n: t, breaking_force_n: breaking },
            |t, e| Event::TetherHoldsAgain { max_tension_n: t, highest_n: e },
        ));
        for b in &r.balloons {
            let k = b.balloon as usize;
            let over = b.gas.map(|g| (g.is_over_rating(), -g.superpressure_margin_pa.unwrap_or(0.0)));
            let superpressure_pa = b.gas.map_or(0.0, |g| g.superpressure_pa);
            out.extend(step(
                &mut self.over_rating[k],
                over,
                f64::max,
                |over_rating_pa| Event::BurstRisk { balloon: b.balloon, superpressure_pa, over_rating_pa },
                |_, e| Event::BurstRiskOver { balloon: b.balloon, superpressure_pa, highest_over_rating_pa: e },
            ));
            out.extend(step(
                &mut self.venting[k],
                Some((b.vented_now_kg > 0.0, b.vented_now_kg)),
                |sum, now| sum + now,
                |vented_kg| Event::VentingStarts {
                    balloon: b.balloon,
                    vented_kg,
                    altitude_m: b.altitude_m.unwrap_or(f64::NAN),
                    total_vented_kg: b.vented_kg,
                },
                |_, e| Event::VentingStops { balloon: b.balloon, vented_kg: e, total_vented_kg: b.vented_kg },
            ));
        }
        let ksf = r.max_tension_n.map(|t| breaking / t);
        if let Some(warning) = self.thresholds.ksf_warning {
            let design = self.design_ksf;
            out.extend(step(
                &mut self.ksf_low,
                ksf.map(|k| (k < warning, k)),
                f64::min,
                |ksf| Event::SafetyFactorLow { ksf, warning, design },
                |ksf, e| Event::SafetyFactorRecovers { ksf, warning, lowest: e },
            ));
        }
        let warning_deg = self.thresholds.theta_warning_deg;
        out.extend(step(
            &mut self.theta_low,
            r.theta_ground_deg.map(|t| (t < warning_deg, t)),
            f64::min,
            |theta_deg| Event::GroundAngleLow { theta_deg, warning_deg },
            |theta_deg, e| Event::GroundAngleRecovers { theta_deg, warning_deg, lowest_deg: e },
        ));
        if let (Some(limit), Some(rate)) = (self.thresholds.max_winch_rate_m_per_h, r.payout_rate_m_per_h) {
            out.extend(step(
                &mut self.winch_fast,
                Some((rate.abs() > limit, rate.abs())),
                f64::max,
                |_| Event::WinchFast { rate_m_per_h: rate, limit_m_per_h: limit },
                |_, e| Event::WinchWithinLimit { rate_m_per_h: rate, limit_m_per_h: limit, fastest_m_per_h: e },
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::equilibrium::FailureReason;

    /// A reading that holds with `ksf` (breaking force 96 kN), `theta_deg` and a winch `rate`.
    fn held(ksf: f64, theta_deg: f64, rate: Option<f64>) -> Reading {
        Reading {
            failure: None,
            max_tension_n: Some(96e3 / ksf),
            breaking_force_n: 96e3,
            theta_ground_deg: Some(theta_deg),
            payout_rate_m_per_h: rate,
            balloons: vec![],
        }
    }

    fn failed() -> Reading {
        let failure = Failure { reason: FailureReason::TetherHorizontal, altitude_m: 2_000.0, arc_length_m: 30e3 };
        Reading {
            failure: Some(failure),
            max_tension_n: None,
            theta_ground_deg: None,
            payout_rate_m_per_h: None,
            ..held(3.0, 40.0, None)
        }
    }

    fn codes(detector: &mut EventDetector, readings: &[Reading]) -> Vec<Vec<&'static str>> {
        readings.iter().map(|r| detector.events(r).iter().map(Event::code).collect()).collect()
    }

    #[test]
    fn an_event_marks_the_start_and_the_end_of_each_condition_not_every_instant() {
        let thresholds =
            EventThresholds { ksf_warning: Some(3.15), theta_warning_deg: 20.0, max_winch_rate_m_per_h: Some(500.0) };
        let mut d = EventDetector::new(thresholds, Some(3.1));
        let readings = [
            held(3.1, 40.0, None),         // K_SF under 3.15 from the first instant on
            held(3.0, 15.0, Some(600.0)),  // still under; θ under 20°; the winch above 500 m/h
            failed(),                      // no K_SF, θ or rate: those stay as they were
            held(3.2, 15.0, None),         // holds again; K_SF back; θ still low; rate unknown
            held(3.2, 25.0, Some(-700.0)), // θ back; winch still fast (reeling in)
            held(3.2, 25.0, Some(100.0)),  // winch within its limit
        ];
        assert_eq!(
            codes(&mut d, &readings),
            [
                vec!["ksf_low"],
                vec!["theta_low", "winch_fast"],
                vec!["cannot_hold"],
                vec!["holds_again", "ksf_recovers"],
                vec!["theta_recovers"],
                vec!["winch_within_limit"],
            ]
        );
        // The ends carry the extremes of their episode.
        let mut d = EventDetector::new(thresholds, Some(3.1));
        for r in &readings[..3] {
            d.events(r);
        }
        let ends = d.events(&readings[3]);
        assert_eq!(ends[0], Event::HoldsAgain { failed_readings: 1 });
        assert_eq!(ends[1], Event::SafetyFactorRecovers { ksf: 3.2, warning: 3.15, lowest: 3.0 });
        assert_eq!(ends[1].to_string(), "K_SF 3.200 at or above the warning 3.15 again (lowest 3.000)");
        assert_eq!(ends[0].level(), EventLevel::Info);
        d.events(&readings[4]);
        let winch = d.events(&readings[5]);
        assert_eq!(
            winch,
            [Event::WinchWithinLimit { rate_m_per_h: 100.0, limit_m_per_h: 500.0, fastest_m_per_h: 700.0 }]
        );
    }

    #[test]
    fn without_thresholds_only_the_models_own_conditions_are_events() {
        let mut d = EventDetector::new(EventThresholds { theta_warning_deg: 0.0, ..Default::default() }, None);
        // K_SF 0.9: the largest tension is over the breaking force, an error; no K_SF warning set.
        let events = d.events(&held(0.9, 30.0, Some(5_000.0)));
        assert_eq!(events.len(), 1);
        assert_eq!(events[0].code(), "tether_breaks");
        assert_eq!(events[0].level(), EventLevel::Error);
        assert!(events[0].to_string().contains("the tether breaks"), "{}", events[0]);
        let events = d.events(&held(1.5, 30.0, Some(5_000.0)));
        assert_eq!(events, [Event::TetherHoldsAgain { max_tension_n: 96e3 / 1.5, highest_n: 96e3 / 0.9 }]);
    }

    #[test]
    fn a_balloons_venting_and_overpressure_are_episodes_of_their_own() {
        let gas = |margin_pa: f64| GasState {
            gas_temperature_k: 230.0,
            air_temperature_k: 220.0,
            capacity_kg: 100.0,
            helium_held_kg: 100.0,
            excess_kg: 0.0,
            volume_m3: 1e4,
            fill_fraction: 1.0,
            superpressure_pa: 180.0 - margin_pa,
            superpressure_margin_pa: Some(margin_pa),
        };
        let with = |vented_now_kg: f64, vented_kg: f64, margin_pa: f64| Reading {
            balloons: vec![
                BalloonReading { balloon: Balloon::Top, altitude_m: Some(30e3), vented_now_kg, vented_kg, gas: None },
                BalloonReading {
                    balloon: Balloon::Middle,
                    altitude_m: Some(20e3),
                    vented_now_kg: 0.0,
                    vented_kg: 0.0,
                    gas: Some(gas(margin_pa)),
                },
            ],
            ..held(3.3, 40.0, None)
        };
        let mut d = EventDetector::new(EventThresholds::default(), None);
        let readings = [with(0.5, 0.5, 20.0), with(0.25, 0.75, -30.0), with(0.0, 0.75, -60.0), with(0.0, 0.75, 10.0)];
        assert_eq!(
            codes(&mut d, &readings),
            [vec!["venting_starts"], vec!["burst_risk"], vec!["venting_stops"], vec!["burst_risk_over"]]
        );
        let mut d = EventDetector::new(EventThresholds::default(), None);
        let all: Vec<Event> = readings.iter().flat_map(|r| d.events(r)).collect();
        assert_eq!(all[2], Event::VentingStops { balloon: Balloon::Top, vented_kg: 0.75, total_vented_kg: 0.75 });
        assert_eq!(
            all[3],
            Event::BurstRiskOver { balloon: Balloon::Middle, superpressure_pa: 170.0, highest_over_rating_pa: 60.0 }
        );
        assert_eq!(all[1].to_string(), "middle balloon overpressure 210 Pa above its rating by 30 Pa (burst risk)");
    }
}
