//! Ensemble launch screens: per profile, how many members of an
//! ensemble wind file class its quasi-static lift-off safe, marginal or dangerous.
//!
//! Each member is screened with [`crate::launch::screen::screen_launches`] unchanged; the members
//! must share their valid times (as for the ensemble replay, [`crate::mission::ensemble`]).

use crate::mission::ensemble::EnsembleError;
use chrono::{DateTime, Utc};

/// One profile's launch classes over the members.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LaunchFraction {
    /// Valid time.
    pub time: DateTime<Utc>,
    /// Members screened.
    pub members: usize,
    /// Members that class this profile safe.
    pub safe: usize,
    /// Members that class it marginal.
    pub marginal: usize,
    /// Members that class it dangerous (or whose ascent fails).
    pub dangerous: usize,
    /// safe / members.
    pub safe_fraction: f64,
}

/// Each profile's fraction of members that class it safe, from every member's launch screen
/// ([`crate::launch::screen::screen_launches`] per member, same valid times).
pub fn launch_fractions(
    members: &[(i64, Vec<crate::launch::screen::ScreenedLaunch>)],
) -> Result<Vec<LaunchFraction>, EnsembleError> {
    use crate::launch::screen::LaunchClass;
    let (_, first) = members.first().ok_or(EnsembleError::NoMembers)?;
    for (member, screened) in members {
        if screened.len() != first.len() || screened.iter().zip(first).any(|(a, b)| a.time != b.time) {
            return Err(EnsembleError::TimesDiffer {
                member: *member,
                instants: screened.len(),
                start: screened.first().map_or(DateTime::<Utc>::MIN_UTC, |l| l.time),
                first_instants: first.len(),
                first_start: first.first().map_or(DateTime::<Utc>::MIN_UTC, |l| l.time),
            });
        }
    }
    Ok((0..first.len())
        .map(|k| {
            let count = |c: LaunchClass| members.iter().filter(|(_, s)| s[k].class == c).count();
            let safe = count(LaunchClass::Safe);
            LaunchFraction {
                time: first[k].time,
                members: members.len(),
                safe,
                marginal: count(LaunchClass::Marginal),
                dangerous: count(LaunchClass::Dangerous),
                safe_fraction: safe as f64 / members.len() as f64,
            }
        })
        .collect())
}
