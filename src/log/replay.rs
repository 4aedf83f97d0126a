//! The replay as an MCAP file for Foxglove: what each instant's record becomes on which channel.
//!
//! Channels (log time = publish time = the profile's valid time in Unix ns, sequence = instant
//! index): `/mission/state` (JSON, every scalar and the event thresholds, for the Plot panel),
//! `/tether/scene` (`foxglove.SceneUpdate`: the tether as a line strip coloured by tension on the
//! scale of [`super::draw::tension_color`], both balloons as spheres of their real size with a
//! label giving altitude and tension, the winch), `/tf` (`foxglove.FrameTransforms`: world →
//! site), `/tether/profile` and `/wind/profile` (JSON arrays), `/events` (`foxglove.Log`: the
//! [`Event`]s of [`crate::mission::events`], each the start or the end of a condition — a failure
//! or a broken tether as an error, K_SF, θ(h_gnd), winch speed and burst risk against the
//! scenario's `[events]` thresholds as warnings, their ends and venting as information — as
//! "`2019-07-18T00:00:00Z`: what happened"). The metadata record carries the provenance.
//!
//! The instants of a replay window are encoded in parallel (rayon) on the replay's thread and
//! handed in order to the [`McapSink`], whose thread writes them while the next window is solved.

use super::draw::tether_scene;
use super::events::{EventListMessage, EventLog};
use super::json::{json_numbers_capacity, json_of};
use super::sink::{encode_into, unix_ns, Channel, McapLogError, McapSink, Message, Sequence, SinkBuilder, Tf};
use super::state::{MissionStateMessage, TetherProfileMessage, WindProfileMessage};
use crate::mission::events::{EventDetector, EventThresholds, Reading};
use crate::mission::replay::{InstantRecord, Replay, ReplayInstant, ReplaySummary};
use crate::observe::{Observer, ObserverError};
use crate::output::Provenance;
use crate::physics::equilibrium::TetherSystem;
use crate::physics::wind::WindProfile;
use crate::weather::time::utc_rfc3339;
use foxglove::messages::{Log, SceneUpdate};
use std::io::{Seek, Write};

/// What the replay log records about where it came from, and what it flags.
#[derive(Debug, Clone, PartialEq)]
pub struct McapInfo {
    /// Where the numbers come from (the metadata record).
    pub provenance: Provenance,
    /// The system (for balloon sizes and the tension colour scale).
    pub system: TetherSystem,
    /// Winch altitude, m (the site frame's origin).
    pub ground_altitude_m: f64,
    /// K_SF the system was designed for (the tension colour scale's allowable, a plot's reference).
    pub design_safety_factor: Option<f64>,
    /// What is logged on `/events` (the scenario's `[events]`).
    pub events: EventThresholds,
}

struct Channels {
    state: Channel,
    scene: Channel,
    tf: Tf,
    profile: Channel,
    wind: Channel,
}

/// The MCAP observer of a replay: each instant mapped to its messages, written by an
/// [`McapSink`]. The file is complete once the replay's finish hook (or [`McapLog::finish`]) has
/// closed the sink, after a completed, stopped or failed run alike; dropping the log closes it too.
pub struct McapLog<W: Write + Seek + Send + 'static> {
    encoder: InstantEncoder,
    detector: EventDetector,
    events: EventLog,
    sink: McapSink<W>,
}

/// What turns one instant into its messages: everything but the sink, so that the instants of a
/// batch are encoded in parallel before the sink takes them in order.
struct InstantEncoder {
    channels: Channels,
    info: McapInfo,
    profile_every: usize,
}

impl<W: Write + Seek + Send + 'static> McapLog<W> {
    /// Starts the file (header, metadata, schemas and channels) and its writer thread.
    pub fn new(writer: W, info: McapInfo) -> Result<Self, McapLogError> {
        let mut file = SinkBuilder::new(writer, info.provenance.metadata())?;
        let channels = Channels {
            state: file.json_channel::<MissionStateMessage>("/mission/state", "stratotether.MissionState")?,
            profile: file.json_channel::<TetherProfileMessage>("/tether/profile", "stratotether.TetherProfile")?,
            wind: file.json_channel::<WindProfileMessage>("/wind/profile", "stratotether.WindProfile")?,
            scene: file.protobuf_channel::<SceneUpdate>("/tether/scene")?,
            tf: file.tf(info.ground_altitude_m)?,
        };
        let log = file.protobuf_channel::<Log>("/events")?;
        let list = file.json_channel::<EventListMessage>("/events/list", "stratotether.EventList")?;
        let detector = EventDetector::new(info.events, info.design_safety_factor);
        let encoder = InstantEncoder { channels, info, profile_every: 1 };
        Ok(Self { encoder, detector, events: EventLog::new(log, list), sink: file.start()? })
    }

    /// Logs the profiles (`/tether/scene`, `/tether/profile`, `/wind/profile`) only at every
    /// `n`th instant (index 0, n, 2n, …) and at every instant that cannot hold; `/mission/state`,
    /// `/tf` and `/events` stay at every instant. `n` = 1 (the default) logs every profile.
    pub fn with_profile_every(mut self, n: usize) -> Self {
        self.encoder.profile_every = n.max(1);
        self
    }

    /// Writes every channel's message for one instant (after every instant handed over before).
    pub fn write_instant(&mut self, record: &InstantRecord, wind: &WindProfile) -> Result<(), McapLogError> {
        let mut messages = self.encoder.encode(record, wind)?;
        messages.extend(self.events_of(record)?);
        self.sink.send(messages)
    }

    /// The events of `record` (decided in time order) as the `/events` and `/events/list`
    /// messages.
    fn events_of(&mut self, record: &InstantRecord) -> Result<Vec<Message>, McapLogError> {
        let events = self.detector.events(&Reading::of_instant(record));
        self.events.messages(&utc_rfc3339(record.time), unix_ns(record.time), &[], &events)
    }

    /// Messages handed to the writer so far; once the replay's finish hook has run without an
    /// error, every one of them is in the file.
    pub fn messages(&self) -> u64 {
        self.sink.messages()
    }

    /// Completes the file (unless the replay's finish hook did) and hands back the writer.
    pub fn finish(self) -> Result<W, McapLogError> {
        self.sink.finish()
    }
}

impl InstantEncoder {
    /// The messages of one instant, in the order they are written.
    /// The messages of one instant but its events, in the order they are written: `/tf` first,
    /// so that a viewer knows the site frame before the scene drawn in it.
    fn encode(&self, record: &InstantRecord, wind: &WindProfile) -> Result<Vec<Message>, McapLogError> {
        let ns = unix_ns(record.time);
        let (info, channels) = (&self.info, &self.channels);
        let sequence = record.index as u32;
        let mut out = Vec::with_capacity(6);
        out.push(channels.tf.message(Sequence::Given(sequence), ns, vec![])?);
        let state = MissionStateMessage::new(record, info.design_safety_factor, &info.events);
        out.push(Message::given(channels.state, sequence, ns, json_of(2048, |o| state.write_json(o))));
        let with_profile = record.index.is_multiple_of(self.profile_every) || record.failure().is_some();
        if with_profile {
            let text = record.failure().map_or(String::new(), |f| format!("cannot hold: {f}"));
            let (system, ground, ksf) = (&info.system, info.ground_altitude_m, info.design_safety_factor);
            let scene = tether_scene(record.solution(), system, ground, ksf, ns, &text);
            // About 80 bytes a tether node (a point and a colour of doubles) and 1 kB besides.
            let nodes = record.solution().map_or(0, |s| s.nodes.len());
            let data = encode_into(Vec::with_capacity(1024 + 80 * nodes), &scene)?;
            out.push(Message::given(channels.scene, sequence, ns, data));
        }
        if with_profile {
            let profile = TetherProfileMessage::new(record);
            let capacity = 256 + 6 * json_numbers_capacity(profile.arc_length_m.len());
            out.push(Message::given(channels.profile, sequence, ns, json_of(capacity, |o| profile.write_json(o))));
            let wind = WindProfileMessage::new(record, wind);
            let capacity = 256 + 7 * json_numbers_capacity(wind.altitude_m.len());
            out.push(Message::given(channels.wind, sequence, ns, json_of(capacity, |o| wind.write_json(o))));
        }
        Ok(out)
    }
}

impl<W: Write + Seek + Send + 'static> Observer<Replay> for McapLog<W> {
    fn record(&mut self, ReplayInstant { record, wind }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        Ok(self.write_instant(record, wind)?)
    }

    /// Decides the batch's events in time order, encodes its instants in parallel (rayon) and
    /// hands them to the sink, whose thread writes them (zstd compressing the chunks on its own
    /// workers) while the replay goes on to the next batch.
    fn records(&mut self, records: &[ReplayInstant<'_>]) -> Result<(), ObserverError> {
        use crate::numerics::parallel::*;
        let events = records.iter().map(|i| self.events_of(&i.record)).collect::<Result<Vec<_>, _>>()?;
        let encoder = &self.encoder;
        let encoded =
            records.par_iter().map(|i| encoder.encode(&i.record, i.wind)).collect::<Result<Vec<_>, McapLogError>>()?;
        Ok(self.sink.send(encoded.into_iter().zip(events).flat_map(|(m, e)| m.into_iter().chain(e)).collect())?)
    }

    /// Lets the writer thread write every batch handed over, then the summary, indexes and
    /// footer, and joins it, whether the replay completed, was stopped or failed: every delivered
    /// instant stays readable. [`McapLog::finish`] after this only hands back the writer.
    fn finish(&mut self, _summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        Ok(self.sink.close()?)
    }
}
