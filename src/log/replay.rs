//! The replay as an MCAP file for Foxglove: what each instant's record becomes on which channel.
//!
//! Channels (log time = publish time = the profile's valid time in Unix ns, sequence = instant
//! index): `/mission/state` (JSON, every scalar and the event thresholds, for the Plot panel),
//! `/tether/scene` (`foxglove.SceneUpdate`: the tether as a line strip coloured by tension on the
//! scale of `super::draw::tension_color`, both balloons as spheres of their real size with a
//! label giving altitude and tension, the winch), `/tf` (`foxglove.FrameTransforms`: world →
//! site), `/tether/profile` and `/wind/profile` (JSON arrays), `/events` (`foxglove.Log`: the
//! [`Event`](crate::mission::events::Event)s of [`crate::mission::events`], each the start or the end of a condition — a failure
//! or a broken tether as an error, K_SF, θ(h_gnd), winch speed and burst risk against the
//! scenario's `[events]` thresholds as warnings, their ends and venting as information — as
//! "`2019-07-18T00:00:00Z`: what happened"). The metadata record carries the provenance.
//!
//! The instants of a replay window are encoded in parallel (rayon) on the replay's thread and
//! handed in order to the `McapSink`, whose thread writes them while the next window is solved.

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
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::{Arc, Mutex};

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
/// `McapSink`. The file is complete once the replay's finish hook (or [`McapLog::finish`]) has
/// closed the sink, after a completed, stopped or failed run alike; dropping the log closes it too.
///
/// Alone it logs every channel at every instant. [`McapLog::profile_log`] splits off the heavy
/// profile channels as an observer of their own, so that the driver decides which instants they
/// show (`--profile-every N`: `ObserverMode::Every(N)` in an [`crate::observe::Observers`], which
/// also shows it every instant that cannot hold).
pub struct McapLog<W: Write + Seek + Send + 'static> {
    encoder: Arc<InstantEncoder>,
    detector: EventDetector,
    events: EventLog,
    sink: McapSink<W>,
    /// The profile messages a split-off [`ProfileLog`] encoded, by instant index, not yet written.
    split: Option<Arc<Mutex<Pending>>>,
}

/// Profile messages by instant index.
type Pending = BTreeMap<usize, Vec<Message>>;

/// The profile channels of a replay's MCAP log (`/tether/scene`, `/tether/profile`,
/// `/wind/profile`) as an observer of their own ([`McapLog::profile_log`]): it encodes the profiles of
/// the instants it is shown, and the log writes them in place among each instant's messages —
/// the file holds the same messages, in the same order, as a log that was shown those profiles
/// itself. Add it to the composite before the log.
pub struct ProfileLog {
    encoder: Arc<InstantEncoder>,
    pending: Arc<Mutex<Pending>>,
}

/// What turns one instant into its messages: everything but the sink, so that the instants of a
/// batch are encoded in parallel before the sink takes them in order.
struct InstantEncoder {
    channels: Channels,
    info: McapInfo,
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
        let encoder = Arc::new(InstantEncoder { channels, info });
        Ok(Self { encoder, detector, events: EventLog::new(log, list), sink: file.start()?, split: None })
    }

    /// The profile channels as their own observer: from now on this log writes only the
    /// profiles that observer encoded (`/mission/state`, `/tf` and `/events` stay at every
    /// instant).
    pub fn profile_log(&mut self) -> ProfileLog {
        let pending = self.split.get_or_insert_with(Arc::default).clone();
        ProfileLog { encoder: self.encoder.clone(), pending }
    }

    /// Writes every channel's message for one instant (after every instant handed over before).
    pub fn write_instant(&mut self, record: &InstantRecord, wind: &WindProfile) -> Result<(), McapLogError> {
        let profiles = self.take_profiles(std::slice::from_ref(&record.index))?.pop().flatten();
        let mut messages = self.encoder.encode(record, wind, profiles)?;
        messages.extend(self.events_of(record)?);
        self.sink.send(messages)
    }

    /// The split-off profiles of the instants `indices` (`None` each when not split: encoded
    /// here); profiles of earlier instants still pending are written first.
    fn take_profiles(&mut self, indices: &[usize]) -> Result<Vec<Option<Vec<Message>>>, McapLogError> {
        let Some(split) = &self.split else { return Ok(vec![None; indices.len()]) };
        let mut pending = split.lock().map_err(|_| McapLogError::WriterThread("a profile encoder panicked".into()))?;
        let first = indices.first().copied().unwrap_or(usize::MAX);
        let late = pending.split_off(&first);
        let early = std::mem::replace(&mut *pending, late);
        let taken = indices.iter().map(|i| Some(pending.remove(i).unwrap_or_default())).collect();
        drop(pending);
        if !early.is_empty() {
            self.sink.send(early.into_values().flatten().collect())?;
        }
        Ok(taken)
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
    /// The messages of one instant but its events, in the order they are written: `/tf` first,
    /// so that a viewer knows the site frame before the scene drawn in it; then the state, and the
    /// `profiles` given (split off), or else the instant's own.
    fn encode(
        &self,
        record: &InstantRecord,
        wind: &WindProfile,
        profiles: Option<Vec<Message>>,
    ) -> Result<Vec<Message>, McapLogError> {
        let ns = unix_ns(record.time);
        let (info, channels) = (&self.info, &self.channels);
        let sequence = record.index as u32;
        let mut out = Vec::with_capacity(6);
        out.push(channels.tf.message(Sequence::Given(sequence), ns, vec![])?);
        let state = MissionStateMessage::new(record, info.design_safety_factor, &info.events);
        out.push(Message::given(channels.state, sequence, ns, json_of(2048, |o| state.write_json(o))));
        match profiles {
            Some(profiles) => out.extend(profiles),
            None => out.extend(self.profiles(record, wind)?),
        }
        Ok(out)
    }

    /// The profile messages of one instant: the scene, the tether and the wind profiles.
    fn profiles(&self, record: &InstantRecord, wind: &WindProfile) -> Result<Vec<Message>, McapLogError> {
        let ns = unix_ns(record.time);
        let (info, channels) = (&self.info, &self.channels);
        let sequence = record.index as u32;
        let text = record.failure().map_or(String::new(), |f| format!("cannot hold: {f}"));
        let (system, ground, ksf) = (&info.system, info.ground_altitude_m, info.design_safety_factor);
        let scene = tether_scene(record.solution(), system, ground, ksf, ns, &text);
        // About 80 bytes a tether node (a point and a colour of doubles) and 1 kB besides.
        let nodes = record.solution().map_or(0, |s| s.nodes.len());
        let data = encode_into(Vec::with_capacity(1024 + 80 * nodes), &scene)?;
        let profile = TetherProfileMessage::new(record);
        let profile_capacity = 256 + 6 * json_numbers_capacity(profile.arc_length_m.len());
        let wind = WindProfileMessage::new(record, wind);
        let wind_capacity = 256 + 7 * json_numbers_capacity(wind.altitude_m.len());
        Ok(vec![
            Message::given(channels.scene, sequence, ns, data),
            Message::given(channels.profile, sequence, ns, json_of(profile_capacity, |o| profile.write_json(o))),
            Message::given(channels.wind, sequence, ns, json_of(wind_capacity, |o| wind.write_json(o))),
        ])
    }
}

impl Observer<Replay> for ProfileLog {
    fn record(&mut self, ReplayInstant { record, wind }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        let messages = self.encoder.profiles(record, wind)?;
        self.pending.lock().map_err(|_| "the replay log panicked")?.insert(record.index, messages);
        Ok(())
    }

    /// Encodes the batch's profiles in parallel (rayon).
    fn records(&mut self, records: &[ReplayInstant<'_>]) -> Result<(), ObserverError> {
        use crate::numerics::parallel::*;
        let encoder = &self.encoder;
        let encoded = records
            .par_iter()
            .map(|i| encoder.profiles(&i.record, i.wind).map(|m| (i.record.index, m)))
            .collect::<Result<Vec<_>, McapLogError>>()?;
        self.pending.lock().map_err(|_| "the replay log panicked")?.extend(encoded);
        Ok(())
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
        let indices: Vec<usize> = records.iter().map(|i| i.record.index).collect();
        let profiles = self.take_profiles(&indices)?;
        let encoder = &self.encoder;
        let encoded = records
            .par_iter()
            .zip(profiles)
            .map(|(i, profiles)| encoder.encode(&i.record, i.wind, profiles))
            .collect::<Result<Vec<_>, McapLogError>>()?;
        Ok(self.sink.send(encoded.into_iter().zip(events).flat_map(|(m, e)| m.into_iter().chain(e)).collect())?)
    }

    /// Lets the writer thread write every batch handed over, then the summary, indexes and
    /// footer, and joins it, whether the replay completed, was stopped or failed: every delivered
    /// instant stays readable. [`McapLog::finish`] after this only hands back the writer.
    fn finish(&mut self, _summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        // Profiles encoded after the last instant this log saw (a composite that showed them to
        // their observer after this one) are not lost.
        self.take_profiles(&[])?;
        Ok(self.sink.close()?)
    }
}
