//! Ensemble replays: the same fixed system replayed over every member
//! of an ensemble wind file (ERA5 EDA's `number` dimension), and the per-instant spread.
//!
//! Each member is replayed with [`crate::mission::replay::replay`] unchanged (§5.3, helium state
//! carried through time per member), so a member's records are exactly those of a one-member
//! replay. At each valid time the spread over the members that *held* the target altitude there is
//! the minimum, median and maximum of the maximum tension (kgf), K_SF, θ(h_gnd) (°) and the middle
//! balloon's altitude (m); a member that cannot hold at an instant is counted out, not averaged in.
//! The median of an even count is the mean of the two middle values. Assumption: the members
//! share their valid times (ERA5 ensembles do); a member with other times is an error.
//!
//! The ensemble replay is a kind of run ([`Ensemble`]): its observers (the ensemble MCAP log) start
//! with the members, see each valid time's spread and member values in time order once every
//! member's replay is done (the spread needs them all), and finish with the whole replay.

use crate::mission::flight::Mission;
use crate::mission::replay::{replay, Replay, ReplayError, ReplayInstant, ReplaySettings, ReplaySummary};
use crate::observe::{Observer, ObserverError, RunKind};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2;
use crate::weather::series::WindSeries;
use chrono::{DateTime, Utc};
use std::sync::atomic::AtomicBool;
use thiserror::Error;

/// Why an ensemble replay failed.
#[derive(Debug, Error)]
pub enum EnsembleError {
    /// No member given.
    #[error("an ensemble replay needs at least one member")]
    NoMembers,
    /// A member's valid times differ from the first member's.
    #[error("ensemble member {member} has {instants} instants starting {start}, the first member {first_instants} starting {first_start}: the members must share their valid times")]
    TimesDiffer {
        /// The member.
        member: i64,
        /// Its instant count.
        instants: usize,
        /// Its first valid time.
        start: DateTime<Utc>,
        /// The first member's instant count.
        first_instants: usize,
        /// The first member's first valid time.
        first_start: DateTime<Utc>,
    },
    /// A member's replay failed.
    #[error("ensemble member {member}")]
    Replay {
        /// The member.
        member: i64,
        /// The replay's error.
        source: ReplayError,
    },
    /// An observer failed (disk full, closed pipe…); the instants before it were delivered.
    #[error("after {delivered} instants of the spread")]
    Observer {
        /// Instants delivered before the failure.
        delivered: usize,
        /// The observer's error.
        #[source]
        error: ObserverError,
    },
}

/// The ensemble replay as a kind of run ([`crate::observe`]): observers start with the members,
/// see one [`EnsembleInstant`] per valid time every member reached, in time order, after the
/// members' replays, and finish with the [`EnsembleReplay`].
#[derive(Debug, Clone, Copy)]
pub struct Ensemble;

/// One valid time of an ensemble replay as observers see it.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleInstant<'a> {
    /// The spread over the members that held there.
    pub spread: &'a InstantSpread,
    /// Each member, in the order given, with its values there (None: it could not hold).
    pub members: Vec<(i64, Option<MemberInstant>)>,
}

impl RunKind for Ensemble {
    type Start<'a> = [i64];
    type Record<'a> = EnsembleInstant<'a>;
    type Summary<'a> = EnsembleReplay;
}

/// Minimum, median and maximum of a quantity over the members that held.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    /// Smallest.
    pub min: f64,
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Largest.
    pub max: f64,
}

impl Spread {
    /// The spread of `values`; `None` if there are none.
    pub fn of(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Some(Self { min: v[0], median, max: v[n - 1] })
    }
}

/// One member's values at one instant (None: it could not hold there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemberInstant {
    /// Maximum tension, kgf.
    pub max_tension_kgf: f64,
    /// K_SF.
    pub ksf: f64,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: f64,
    /// Middle balloon altitude, m (None for a single-balloon system).
    pub middle_altitude_m: Option<f64>,
}

/// The spread over the members at one valid time.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct InstantSpread {
    /// Valid time.
    pub time: DateTime<Utc>,
    /// Members replayed.
    pub members: usize,
    /// Members that held the target altitude at this instant.
    pub held: usize,
    /// Maximum tension, kgf.
    pub max_tension_kgf: Option<Spread>,
    /// K_SF.
    pub ksf: Option<Spread>,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: Option<Spread>,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<Spread>,
}

/// Every member's replay and the per-instant spread.
#[derive(Debug, Clone)]
pub struct EnsembleReplay {
    /// The members, in the order given.
    pub members: Vec<i64>,
    /// Each member's replay summary.
    pub summaries: Vec<ReplaySummary>,
    /// Per member, per instant: its values, None where it could not hold.
    pub values: Vec<Vec<Option<MemberInstant>>>,
    /// The spread at each instant.
    pub spread: Vec<InstantSpread>,
    /// Whether a stop ended a member's replay early (the spread covers the instants every member reached).
    pub interrupted: bool,
}

struct Values(Vec<(DateTime<Utc>, Option<MemberInstant>)>);

impl Observer<Replay> for Values {
    fn record(&mut self, ReplayInstant { record, .. }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        let v = record.solution().map(|s| MemberInstant {
            max_tension_kgf: s.max_tension_n / STANDARD_GRAVITY_M_S2,
            ksf: s.safety_factor(),
            theta_ground_deg: s.ground_angle_deg(),
            middle_altitude_m: s.middle.as_ref().map(|m| m.altitude_m),
        });
        self.0.push((record.time, v));
        Ok(())
    }
}

/// Replays `mission` over each member's series, computes the per-instant spread and delivers it
/// to `observer` (whose `finish` runs whether the replay succeeded or failed).
pub fn replay_ensemble(
    mission: &Mission,
    members: &[(i64, WindSeries)],
    settings: &ReplaySettings,
    observer: &mut dyn Observer<Ensemble>,
    stop: &AtomicBool,
) -> Result<EnsembleReplay, EnsembleError> {
    let result = deliver(mission, members, settings, observer, stop);
    let finished = observer.finish(result.as_ref().ok());
    let ensemble = result?;
    finished.map_err(|error| EnsembleError::Observer { delivered: ensemble.spread.len(), error })?;
    Ok(ensemble)
}

fn deliver(
    mission: &Mission,
    members: &[(i64, WindSeries)],
    settings: &ReplaySettings,
    observer: &mut dyn Observer<Ensemble>,
    stop: &AtomicBool,
) -> Result<EnsembleReplay, EnsembleError> {
    let ids: Vec<i64> = members.iter().map(|(m, _)| *m).collect();
    observer.start(&ids).map_err(|error| EnsembleError::Observer { delivered: 0, error })?;
    let (_, first) = members.first().ok_or(EnsembleError::NoMembers)?;
    let times: Vec<DateTime<Utc>> = first.instants().iter().map(|i| i.time).collect();
    let mut out = EnsembleReplay {
        members: Vec::new(),
        summaries: Vec::new(),
        values: Vec::new(),
        spread: Vec::new(),
        interrupted: false,
    };
    for (member, series) in members {
        let same = series.len() == times.len() && series.instants().iter().zip(&times).all(|(i, t)| i.time == *t);
        if !same {
            return Err(EnsembleError::TimesDiffer {
                member: *member,
                instants: series.len(),
                start: series.start(),
                first_instants: first.len(),
                first_start: first.start(),
            });
        }
        let mut values = Values(Vec::with_capacity(times.len()));
        let summary = replay(mission, series, settings, &mut values, stop)
            .map_err(|source| EnsembleError::Replay { member: *member, source })?;
        out.interrupted |= summary.interrupted;
        out.members.push(*member);
        out.summaries.push(summary);
        out.values.push(values.0.into_iter().map(|(_, v)| v).collect());
    }
    let reached = out.values.iter().map(Vec::len).min().unwrap_or(0);
    out.spread = (0..reached)
        .map(|k| {
            let held: Vec<MemberInstant> = out.values.iter().filter_map(|v| v[k]).collect();
            let of = |f: fn(&MemberInstant) -> Option<f64>| Spread::of(&held.iter().filter_map(f).collect::<Vec<_>>());
            InstantSpread {
                time: times[k],
                members: out.members.len(),
                held: held.len(),
                max_tension_kgf: of(|m| Some(m.max_tension_kgf)),
                ksf: of(|m| Some(m.ksf)),
                theta_ground_deg: of(|m| Some(m.theta_ground_deg)),
                middle_altitude_m: of(|m| m.middle_altitude_m),
            }
        })
        .collect();
    for (k, spread) in out.spread.iter().enumerate() {
        let members = out.members.iter().zip(&out.values).map(|(m, v)| (*m, v[k])).collect();
        observer
            .record(&EnsembleInstant { spread, members })
            .map_err(|error| EnsembleError::Observer { delivered: k, error })?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::Spread;

    #[test]
    fn spread_median_odd_and_even() {
        assert_eq!(Spread::of(&[3.0, 1.0, 2.0]), Some(Spread { min: 1.0, median: 2.0, max: 3.0 }));
        assert_eq!(Spread::of(&[4.0, 1.0, 2.0, 3.0]), Some(Spread { min: 1.0, median: 2.5, max: 4.0 }));
        assert_eq!(Spread::of(&[]), None);
    }
}
