//! An ensemble replay as an MCAP file for Foxglove (issue #12, deliverable 5): the per-instant
//! spread over the members, and each member's values, for the Plot panel.
//!
//! Channels (log time = publish time = the valid time in Unix ns, sequence = instant index):
//! `/ensemble/spread` (JSON: members replayed and held, and min / median / max of the maximum
//! tension in kgf, K_SF, θ(h_gnd) in degrees and the middle balloon's altitude in m — the layout
//! `tools/foxglove-ensemble-layout.json` draws each as a band of min and max lines about the
//! median) and `/ensemble/member` (JSON: one message per member and instant, the same quantities,
//! for a plot of one member with a path filter such as `/ensemble/member{member==3}`). A value
//! that does not exist (no member held; a single-balloon system's middle altitude; a member that
//! could not hold) is left out of the message, as in the replay log (`super::mcap_log`).

use super::mcap_log::{json_channel, open_writer, to_json, unix_ns, write_message, McapLogError};
use crate::mission::ensemble::{EnsembleReplay, MemberInstant, Spread};
use chrono::SecondsFormat;
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// Minimum, median and maximum over the members that held.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
pub struct SpreadMessage {
    /// Smallest.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// Largest.
    pub max: f64,
}

impl From<Spread> for SpreadMessage {
    fn from(s: Spread) -> Self {
        Self { min: s.min, median: s.median, max: s.max }
    }
}

/// `/ensemble/spread`: the spread at one valid time.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct EnsembleSpreadMessage {
    /// Valid time, RFC 3339 UTC.
    pub time: String,
    /// Members replayed.
    pub members: u32,
    /// Members that held the target altitude.
    pub held: u32,
    /// Maximum tension, kgf.
    pub max_tension_kgf: Option<SpreadMessage>,
    /// K_SF.
    pub ksf: Option<SpreadMessage>,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: Option<SpreadMessage>,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<SpreadMessage>,
}

/// `/ensemble/member`: one member at one valid time.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct EnsembleMemberMessage {
    /// Valid time, RFC 3339 UTC.
    pub time: String,
    /// Ensemble member number.
    pub member: i64,
    /// Whether this member held the target altitude here.
    pub held: bool,
    /// Maximum tension, kgf.
    pub max_tension_kgf: Option<f64>,
    /// K_SF.
    pub ksf: Option<f64>,
    /// θ(h_gnd), degrees.
    pub theta_ground_deg: Option<f64>,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<f64>,
}

impl EnsembleMemberMessage {
    fn new(time: String, member: i64, values: Option<MemberInstant>) -> Self {
        Self {
            time,
            member,
            held: values.is_some(),
            max_tension_kgf: values.map(|v| v.max_tension_kgf),
            ksf: values.map(|v| v.ksf),
            theta_ground_deg: values.map(|v| v.theta_ground_deg),
            middle_altitude_m: values.and_then(|v| v.middle_altitude_m),
        }
    }
}

/// Writes `ensemble` as a finished MCAP file into `writer` with the provenance `metadata`, and
/// returns the writer and the number of messages.
pub fn write_ensemble_mcap<W: Write + Seek>(
    writer: W,
    metadata: BTreeMap<String, String>,
    ensemble: &EnsembleReplay,
) -> Result<(W, u64), McapLogError> {
    let mut mcap = open_writer(writer, metadata)?;
    let spread_channel =
        json_channel::<EnsembleSpreadMessage, W>(&mut mcap, "/ensemble/spread", "stratotether.EnsembleSpread")?;
    let member_channel =
        json_channel::<EnsembleMemberMessage, W>(&mut mcap, "/ensemble/member", "stratotether.EnsembleMember")?;
    let mut messages = 0;
    let mut member_sequence = 0u32;
    for (k, s) in ensemble.spread.iter().enumerate() {
        let ns = unix_ns(s.time);
        let time = s.time.to_rfc3339_opts(SecondsFormat::AutoSi, true);
        let spread = EnsembleSpreadMessage {
            time: time.clone(),
            members: s.members as u32,
            held: s.held as u32,
            max_tension_kgf: s.max_tension_kgf.map(Into::into),
            ksf: s.ksf.map(Into::into),
            theta_ground_deg: s.theta_ground_deg.map(Into::into),
            middle_altitude_m: s.middle_altitude_m.map(Into::into),
        };
        write_message(&mut mcap, spread_channel, k as u32, ns, &to_json(&spread)?)?;
        messages += 1;
        for (member, values) in ensemble.members.iter().zip(&ensemble.values) {
            let message = EnsembleMemberMessage::new(time.clone(), *member, values[k]);
            write_message(&mut mcap, member_channel, member_sequence, ns, &to_json(&message)?)?;
            member_sequence += 1;
            messages += 1;
        }
    }
    mcap.finish()?;
    Ok((mcap.into_inner(), messages))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::mcap_log::viewer_schema;

    #[test]
    fn schemas_have_single_types() {
        for schema in [viewer_schema::<EnsembleSpreadMessage>(), viewer_schema::<EnsembleMemberMessage>()] {
            let text = schema.to_string();
            assert!(!text.contains("null") && !text.contains("$ref") && !text.contains("anyOf"), "{text}");
        }
    }

    #[test]
    fn a_member_that_could_not_hold_leaves_its_values_out() {
        let json = to_json(&EnsembleMemberMessage::new("2019-07-01T00:00:00Z".into(), 2, None)).unwrap();
        assert_eq!(String::from_utf8(json).unwrap(), r#"{"time":"2019-07-01T00:00:00Z","member":2,"held":false}"#);
    }
}
