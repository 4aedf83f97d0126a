//! An ensemble replay as an MCAP file for Foxglove: the per-instant spread over the members, and
//! each member's values, for the Plot panel.
//!
//! Channels (log time = publish time = the valid time in Unix ns, sequence = instant index):
//! `/ensemble/spread` (JSON: members replayed and held, and min / median / max of the maximum
//! tension in kgf, K_SF, θ(h_gnd) in degrees and the middle balloon's altitude in m — the layout
//! `tools/foxglove-ensemble-layout.json` draws each as a band of min and max lines about the
//! median) and `/ensemble/member` (JSON: one message per member and instant, the same quantities,
//! for a plot of one member with a path filter such as `/ensemble/member{member==3}`). A value
//! that does not exist (no member held; a single-balloon system's middle altitude; a member that
//! could not hold) is left out of the message, as in the replay log ([`super::replay`]).
//!
//! The log is an [`Observer`] of the ensemble replay ([`Ensemble`]), fed instant by instant
//! ([`EnsembleLog::write_instant`]: the spread and each member's values at one valid time);
//! [`EnsembleFile`] writes it to a temporary beside its target, committed whole after the run.

use super::json::to_json;
use super::pending::PendingFile;
use super::sink::{unix_ns, Channel, McapLogError, McapSink, Message, SinkBuilder};
use crate::mission::ensemble::{Ensemble, EnsembleInstant, EnsembleReplay, InstantSpread, MemberInstant, Spread};
use crate::observe::{Observer, ObserverError};
use crate::output::OutputError;
use crate::weather::time::utc_rfc3339;
use chrono::{DateTime, Utc};
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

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
    /// Days since the first valid time logged.
    pub elapsed_days: f64,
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

/// The ensemble MCAP log: each valid time's spread and member values mapped to their messages,
/// written by an `McapSink`.
pub struct EnsembleLog<W: Write + Seek + Send + 'static> {
    sink: McapSink<W>,
    spread: Channel,
    member: Channel,
    first: Option<DateTime<Utc>>,
}

impl<W: Write + Seek + Send + 'static> EnsembleLog<W> {
    /// Starts the file (header, the provenance `metadata`, schemas and channels) and its writer
    /// thread.
    pub fn new(writer: W, metadata: BTreeMap<String, String>) -> Result<Self, McapLogError> {
        let mut file = SinkBuilder::new(writer, metadata)?;
        let spread = file.json_channel::<EnsembleSpreadMessage>("/ensemble/spread", "stratotether.EnsembleSpread")?;
        let member = file.json_channel::<EnsembleMemberMessage>("/ensemble/member", "stratotether.EnsembleMember")?;
        Ok(Self { sink: file.start()?, spread, member, first: None })
    }

    /// Logs one valid time: its spread and each (member, values) there, in time order after the
    /// instants logged before.
    pub fn write_instant(
        &mut self,
        spread: &InstantSpread,
        members: impl IntoIterator<Item = (i64, Option<MemberInstant>)>,
    ) -> Result<(), McapLogError> {
        let ns = unix_ns(spread.time);
        let time = utc_rfc3339(spread.time);
        let first = *self.first.get_or_insert(spread.time);
        let message = EnsembleSpreadMessage {
            time: time.clone(),
            elapsed_days: (spread.time - first).as_seconds_f64() / 86_400.0,
            members: spread.members as u32,
            held: spread.held as u32,
            max_tension_kgf: spread.max_tension_kgf.map(Into::into),
            ksf: spread.ksf.map(Into::into),
            theta_ground_deg: spread.theta_ground_deg.map(Into::into),
            middle_altitude_m: spread.middle_altitude_m.map(Into::into),
        };
        let mut messages = vec![Message::next(self.spread, ns, to_json(&message)?)];
        for (member, values) in members {
            let message = EnsembleMemberMessage::new(time.clone(), member, values);
            messages.push(Message::next(self.member, ns, to_json(&message)?));
        }
        self.sink.send(messages)
    }

    /// Messages handed to the writer so far.
    pub fn messages(&self) -> u64 {
        self.sink.messages()
    }

    /// Writes the summary, indexes and footer and hands back the writer.
    pub fn finish(self) -> Result<W, McapLogError> {
        self.sink.finish()
    }
}

impl<W: Write + Seek + Send + 'static> Observer<Ensemble> for EnsembleLog<W> {
    fn record(&mut self, instant: &EnsembleInstant<'_>) -> Result<(), ObserverError> {
        Ok(self.write_instant(instant.spread, instant.members.iter().copied())?)
    }

    /// Lets the writer thread write every instant handed over, then the summary, indexes and
    /// footer, whether the replay completed, was stopped or failed; [`EnsembleLog::finish`]
    /// after this only hands back the writer.
    fn finish(&mut self, _summary: Option<&EnsembleReplay>) -> Result<(), ObserverError> {
        Ok(self.sink.close()?)
    }
}

/// The ensemble log at a path, open: a temporary beside the target ([`crate::output`]), fed as
/// the ensemble replay's observer and committed whole after it. Dropped uncommitted (the run
/// failed, or was stopped before its first instant), it leaves the previous file as it was.
pub struct EnsembleFile(PendingFile<EnsembleLog<BufWriter<File>>>);

impl EnsembleFile {
    /// Opens the log at `path` with the provenance `metadata`.
    pub fn create(path: &Path, metadata: BTreeMap<String, String>) -> Result<Self, OutputError> {
        Ok(Self(PendingFile::open_log(path, |w| EnsembleLog::new(w, metadata))?))
    }

    /// Finishes the file and renames it into place; the messages it holds.
    pub fn commit(self) -> Result<u64, OutputError> {
        let messages = self.0.sink.messages();
        let (writer, atomic) = self.0.finish_log(EnsembleLog::finish)?;
        atomic.commit_buffered(writer)?;
        Ok(messages)
    }
}

impl Observer<Ensemble> for EnsembleFile {
    fn record(&mut self, instant: &EnsembleInstant<'_>) -> Result<(), ObserverError> {
        let file = &mut self.0;
        Observer::record(&mut file.sink, instant).map_err(|e| OutputError::content(&file.path, &*e).into())
    }

    fn finish(&mut self, summary: Option<&EnsembleReplay>) -> Result<(), ObserverError> {
        let file = &mut self.0;
        Observer::finish(&mut file.sink, summary).map_err(|e| OutputError::content(&file.path, &*e).into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::json::viewer_schema;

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
