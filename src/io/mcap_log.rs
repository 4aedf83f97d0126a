//! The replay as an MCAP file for Foxglove, and the MCAP pieces the launch log shares.
//!
//! Channels (log time = publish time = the profile's valid time in Unix ns, sequence = instant
//! index): `/mission/state` (JSON, every scalar and the event thresholds, for the Plot panel),
//! `/tether/scene` (`foxglove.SceneUpdate`: the tether as a line strip coloured by tension on the
//! scale of [`tension_color`], both balloons as spheres of their real size with a label giving
//! altitude and tension, the winch), `/tf` (`foxglove.FrameTransforms`: world → site),
//! `/tether/profile` and `/wind/profile` (JSON arrays), `/events` (`foxglove.Log`: a failed
//! instant as an error; K_SF, θ(h_gnd) and winch speed against the scenario's `[events]`
//! thresholds as warnings). A metadata record carries the provenance.
//!
//! The JSON Schemas are what Foxglove-family viewers parse (Lichtblick's and Foxglove Studio's
//! `parseJsonSchema`): every property has one `type` (no unions, no `null`, no `$ref`), and a
//! value that does not exist is left out of the message instead of being written as `null`.
//! Chunks are zstd-compressed and the summary and indexes are written, so Foxglove seeks at once.
//! The replay log writes and compresses on a thread of its own while the replay solves on (issue
//! #16); the file is readable once that thread has been joined — by the replay's finish hook, by
//! [`McapLog::finish`] or by a drop —, which the CLI also does on Ctrl-C. The JSON messages are
//! written straight into their buffers ([`MissionStateMessage::write_json`] and its siblings),
//! byte for byte what [`to_json`] gives.

use super::mission_state::{MissionStateMessage, TetherProfileMessage, WindProfileMessage};
use crate::mission::events::EventThresholds;
use crate::mission::replay::{InstantRecord, Replay, ReplayInstant, ReplaySummary};
use crate::observe::{Observer, ObserverError};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::balloon::diameter_m;
use crate::physics::equilibrium::{Solution, TetherSystem};
use crate::physics::wind::WindProfile;
use chrono::{DateTime, Utc};
use foxglove::messages::{
    log, scene_entity_deletion, Color, CubePrimitive, FrameTransform, FrameTransforms, KeyValuePair, LinePrimitive,
    Log, Point3, Pose, Quaternion, SceneEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, TextPrimitive,
    Timestamp, Vector3,
};
use foxglove::Encode;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;
use thiserror::Error;

/// The frame the scene is drawn in: ENU at the winch, z up from the ground.
pub const SITE_FRAME: &str = "site";
/// Its parent: ENU with z from mean sea level.
pub const WORLD_FRAME: &str = "world";

/// The `/tf` transform of `child` in `parent` at `ns`: a translation, m (ENU), no rotation.
pub fn frame(parent: &str, child: &str, translation_m: [f64; 3], ns: u64) -> FrameTransform {
    let [x, y, z] = translation_m;
    FrameTransform {
        timestamp: Some(timestamp(ns)),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: Some(Vector3 { x, y, z }),
        rotation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }),
    }
}

/// An MCAP file that cannot be written.
#[derive(Debug, Error)]
pub enum McapLogError {
    /// The MCAP writer's error.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    /// Encoding a message.
    #[error("encoding a message: {0}")]
    Encode(String),
    /// The writer thread stopped without an MCAP error of its own.
    #[error("the MCAP writer thread: {0}")]
    WriterThread(String),
}

/// A new MCAP writer with zstd chunks, summary and indexes, and one metadata record.
pub fn open_writer<W: Write + Seek>(
    writer: W,
    mut metadata: BTreeMap<String, String>,
) -> Result<Writer<W>, McapLogError> {
    let options = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(1)
        .profile("")
        .library(format!("stratotether {}", env!("CARGO_PKG_VERSION")));
    let mut writer = options.create(writer)?;
    metadata.insert("program".into(), format!("stratotether {}", env!("CARGO_PKG_VERSION")));
    writer.write_metadata(&Metadata { name: "stratotether".into(), metadata })?;
    Ok(writer)
}

/// The JSON Schema of `T` as the viewers read it: inlined (no `$ref`), and every optional value
/// typed by what it is when present (`["number", "null"]` → `"number"`; it is not `required`),
/// since absent values are left out of the messages ([`to_json`]).
pub fn viewer_schema<T: JsonSchema>() -> serde_json::Value {
    // The deserialize contract: an `Option` field is not `required` (it may be left out).
    let settings = schemars::generate::SchemaSettings::draft2020_12().with(|s| s.inline_subschemas = true);
    let mut schema = serde_json::Value::from(settings.into_generator().into_root_schema_for::<T>());
    drop_null_types(&mut schema);
    schema
}

/// Rewrites `type: [T, "null"]` as `type: T` and `anyOf: [S, {type: null}]` as `S`, everywhere.
fn drop_null_types(schema: &mut serde_json::Value) {
    use serde_json::Value;
    let Value::Object(map) = schema else {
        if let Value::Array(items) = schema {
            items.iter_mut().for_each(drop_null_types);
        }
        return;
    };
    if let Some(Value::Array(types)) = map.get("type") {
        let kept: Vec<Value> = types.iter().filter(|t| t.as_str() != Some("null")).cloned().collect();
        let single = if kept.len() == 1 { kept[0].clone() } else { Value::Array(kept) };
        map.insert("type".into(), single);
    }
    let is_null = |v: &Value| v.get("type").and_then(Value::as_str) == Some("null");
    for key in ["anyOf", "oneOf"] {
        if let Some(Value::Array(alternatives)) = map.get(key) {
            let kept: Vec<Value> = alternatives.iter().filter(|a| !is_null(a)).cloned().collect();
            if kept.len() == 1 && kept.len() < alternatives.len() {
                map.remove(key);
                if let Value::Object(only) = &kept[0] {
                    for (k, v) in only {
                        map.entry(k.clone()).or_insert_with(|| v.clone());
                    }
                }
            }
        }
    }
    map.values_mut().for_each(drop_null_types);
}

/// `value` without its `null` members, at any depth (array items stay where they are).
fn strip_nulls(value: &mut serde_json::Value) {
    use serde_json::Value;
    match value {
        Value::Object(map) => {
            map.retain(|_, v| !v.is_null());
            map.values_mut().for_each(strip_nulls);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_nulls),
        _ => {}
    }
}

/// A JSON channel on `topic` whose schema is [`viewer_schema`] of `T`.
pub fn json_channel<T: JsonSchema, W: Write + Seek>(
    writer: &mut Writer<W>,
    topic: &str,
    schema_name: &str,
) -> Result<u16, McapLogError> {
    let schema = serde_json::to_vec(&viewer_schema::<T>()).map_err(|e| McapLogError::Encode(e.to_string()))?;
    let id = writer.add_schema(schema_name, "jsonschema", &schema)?;
    Ok(writer.add_channel(id, topic, "json", &BTreeMap::new())?)
}

/// A protobuf channel on `topic` for the Foxglove message `T`.
pub fn protobuf_channel<T: Encode, W: Write + Seek>(writer: &mut Writer<W>, topic: &str) -> Result<u16, McapLogError> {
    let schema = T::get_schema().ok_or_else(|| McapLogError::Encode(format!("no schema for {topic}")))?;
    let id = writer.add_schema(&schema.name, &schema.encoding, &schema.data)?;
    Ok(writer.add_channel(id, topic, "protobuf", &BTreeMap::new())?)
}

/// Writes one message with log time = publish time = `ns`.
pub fn write_message<W: Write + Seek>(
    writer: &mut Writer<W>,
    channel: u16,
    sequence: u32,
    ns: u64,
    data: &[u8],
) -> Result<(), McapLogError> {
    let header = MessageHeader { channel_id: channel, sequence, log_time: ns, publish_time: ns };
    Ok(writer.write_to_known_channel(&header, data)?)
}

/// Serialises `value` as JSON for a JSON channel, leaving out every `null` member (the schema
/// of [`viewer_schema`] does not allow `null`).
pub fn to_json(value: &impl Serialize) -> Result<Vec<u8>, McapLogError> {
    let encode = |e: serde_json::Error| McapLogError::Encode(e.to_string());
    let mut value = serde_json::to_value(value).map_err(encode)?;
    strip_nulls(&mut value);
    serde_json::to_vec(&value).map_err(encode)
}

/// The bytes `write` appends to a buffer of `capacity` (a JSON message of
/// [`super::mission_state`]; a good guess spares the copies of a growing buffer).
fn json_of(capacity: usize, write: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut out = Vec::with_capacity(capacity);
    write(&mut out);
    out
}

/// Bytes a JSON array of `n` numbers takes, as a buffer's first guess: most of ours print 17 or
/// 18 characters and a comma.
fn json_numbers_capacity(n: usize) -> usize {
    20 * n
}

/// Encodes a Foxglove message as protobuf.
pub fn encode(message: &impl Encode) -> Result<Vec<u8>, McapLogError> {
    encode_into(Vec::new(), message)
}

/// Encodes a Foxglove message as protobuf into `buffer` (given a capacity by its caller: asking
/// the message its length would walk it twice).
fn encode_into(mut buffer: Vec<u8>, message: &impl Encode) -> Result<Vec<u8>, McapLogError> {
    message.encode(&mut buffer).map_err(|e| McapLogError::Encode(e.to_string()))?;
    Ok(buffer)
}

/// A Foxglove timestamp of `ns` since the Unix epoch.
pub fn timestamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// Unix nanoseconds of `time` (0 before 1970).
pub fn unix_ns(time: DateTime<Utc>) -> u64 {
    time.timestamp_nanos_opt().map_or(0, |n| n.max(0) as u64)
}

pub(crate) fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// The tether's colour scale: (fraction of the allowable tension F_break/K_SF_design, r, g, b),
/// linear between stops, clamped outside: blue up to 50 %, green at 75 %, yellow at 90 %, red at
/// and above 100 % (the README states the same).
pub const TENSION_COLOUR_STOPS: [(f64, f64, f64, f64); 4] =
    [(0.5, 0.1, 0.3, 1.0), (0.75, 0.1, 0.85, 0.2), (0.9, 1.0, 0.9, 0.1), (1.0, 1.0, 0.1, 0.1)];

/// The colour of a tether node at `fraction` of the allowable tension, on [`TENSION_COLOUR_STOPS`].
pub fn tension_color(fraction: f64) -> Color {
    let stops = &TENSION_COLOUR_STOPS;
    let (first, last) = (stops[0], stops[stops.len() - 1]);
    if fraction.is_nan() || fraction <= first.0 {
        return color(first.1, first.2, first.3, 1.0);
    }
    if fraction >= last.0 {
        return color(last.1, last.2, last.3, 1.0);
    }
    let k = stops.windows(2).position(|w| fraction < w[1].0).unwrap_or(stops.len() - 2);
    let (a, b) = (stops[k], stops[k + 1]);
    let t = (fraction - a.0) / (b.0 - a.0);
    color(a.1 + t * (b.1 - a.1), a.2 + t * (b.2 - a.2), a.3 + t * (b.3 - a.3), 1.0)
}

/// A scale-invariant label `text` at `(x, y, z)` in the site frame.
pub(crate) fn label(text: String, x: f64, y: f64, z: f64) -> TextPrimitive {
    TextPrimitive {
        pose: Some(pose(x, y, z)),
        billboard: true,
        font_size: 14.0,
        scale_invariant: true,
        color: Some(color(1.0, 1.0, 0.85, 1.0)),
        text,
    }
}

pub(crate) fn pose(x: f64, y: f64, z: f64) -> Pose {
    Pose { position: Some(Vector3 { x, y, z }), orientation: Some(Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }) }
}

pub(crate) fn entity(id: &str, ns: u64) -> SceneEntity {
    SceneEntity { timestamp: Some(timestamp(ns)), frame_id: SITE_FRAME.into(), id: id.into(), ..Default::default() }
}

/// The winch: a grey 100 m cube on the ground at the site's origin.
pub(crate) fn winch_entity(ns: u64) -> SceneEntity {
    let mut winch = entity("winch", ns);
    winch.cubes.push(CubePrimitive {
        pose: Some(pose(0.0, 0.0, 50.0)),
        size: Some(Vector3 { x: 100.0, y: 100.0, z: 100.0 }),
        color: Some(color(0.35, 0.35, 0.35, 1.0)),
    });
    winch
}

/// An `/events` message at `ns`.
pub(crate) fn event_log(level: log::Level, message: String, ns: u64) -> Log {
    Log {
        timestamp: Some(timestamp(ns)),
        level: level as i32,
        message,
        name: "stratotether".into(),
        file: String::new(),
        line: 0,
    }
}

/// The scene of one equilibrium in the site frame: the tether as a line strip coloured by tension
/// (as a fraction of F_break/K_SF_design, or of its own maximum), the balloons as spheres of their
/// gas volume's diameter and height (slack balloons are smaller), the winch. Without a solution:
/// `failure_text`, and deletions of the tether and balloons.
pub fn tether_scene(
    solution: Option<&Solution>,
    system: &TetherSystem,
    ground_altitude_m: f64,
    design_safety_factor: Option<f64>,
    ns: u64,
    failure_text: &str,
) -> SceneUpdate {
    let winch = winch_entity(ns);
    let delete = |id: &str| SceneEntityDeletion {
        timestamp: Some(timestamp(ns)),
        r#type: scene_entity_deletion::Type::MatchingId as i32,
        id: id.into(),
    };
    let Some(solution) = solution else {
        let mut status = entity("status", ns);
        status.texts.push(TextPrimitive {
            pose: Some(pose(0.0, 0.0, 2_000.0)),
            billboard: true,
            font_size: 18.0,
            scale_invariant: true,
            color: Some(color(1.0, 0.2, 0.2, 1.0)),
            text: failure_text.to_string(),
        });
        let deletions = ["tether", "top_balloon", "middle_balloon"].iter().map(|id| delete(id)).collect();
        return SceneUpdate { deletions, entities: vec![winch, status] };
    };
    let allowed_n = design_safety_factor.map_or(solution.max_tension_n, |k| solution.breaking_force_n / k);
    let mut tether = entity("tether", ns);
    tether.lines.push(LinePrimitive {
        r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
        pose: Some(pose(0.0, 0.0, 0.0)),
        thickness: 3.0,
        scale_invariant: true,
        points: solution
            .nodes
            .iter()
            .map(|n| Point3 { x: n.position_enu_m.x, y: n.position_enu_m.y, z: n.position_enu_m.z - ground_altitude_m })
            .collect(),
        color: None,
        colors: solution.nodes.iter().map(|n| tension_color(n.tension_n.norm() / allowed_n)).collect(),
        indices: vec![],
    });
    tether
        .metadata
        .push(KeyValuePair { key: "max_tension_kgf".into(), value: format!("{:.1}", solution.max_tension_n / G) });
    tether.metadata.push(KeyValuePair {
        key: "colour_scale".into(),
        value: format!(
            "fraction of the allowable {:.0} kgf: blue <= 50 %, green 75 %, yellow 90 %, red >= 100 %",
            allowed_n / G
        ),
    });
    // Tension where the tether meets a balloon: at the node nearest to its altitude.
    let tension_at_kgf = |altitude_m: f64| {
        let nearest = solution
            .nodes
            .iter()
            .min_by(|a, b| (a.position_enu_m.z - altitude_m).abs().total_cmp(&(b.position_enu_m.z - altitude_m).abs()));
        nearest.map_or(0.0, |n| n.tension_n.norm() / G)
    };
    let balloon = |id: &str, name: &str, gas_volume_m3: f64, x: f64, y: f64, altitude_m: f64| {
        let d = diameter_m(gas_volume_m3);
        let z = altitude_m - ground_altitude_m;
        let mut e = entity(id, ns);
        e.spheres.push(SpherePrimitive {
            pose: Some(pose(x, y, z + 0.3 * d)),
            size: Some(Vector3 { x: d, y: d, z: 0.6 * d }),
            color: Some(color(0.95, 0.95, 0.9, 0.9)),
        });
        let text = format!("{name} {:.0} m, {:.0} kgf", altitude_m, tension_at_kgf(altitude_m));
        e.texts.push(label(text, x, y, z + d));
        e
    };
    let top = &solution.top_offset_m;
    let top_balloon =
        balloon("top_balloon", "top", solution.top_load.gas_volume_m3, top.x, top.y, solution.top_altitude_m);
    let mut entities = vec![winch, top_balloon];
    let mut deletions = vec![delete("status")];
    match (&solution.middle, system.middle.is_some()) {
        (Some(m), _) => {
            let (x, y) = (m.offset_m.x, m.offset_m.y);
            entities.push(balloon("middle_balloon", "middle", m.load.gas_volume_m3, x, y, m.altitude_m));
        }
        (None, true) => deletions.push(delete("middle_balloon")),
        (None, false) => {}
    }
    entities.push(tether);
    SceneUpdate { deletions, entities }
}

/// Where a log's numbers come from: the metadata record of every MCAP file (replay and launch).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Provenance {
    /// Scenario name.
    pub scenario_name: String,
    /// Scenario file.
    pub scenario_path: String,
    /// Scenario file contents.
    pub scenario_toml: String,
    /// Wind file.
    pub wind_path: String,
    /// SHA-256 of the wind file, hex.
    pub wind_sha256: String,
    /// Notices shown to users (synthetic or reconstructed data).
    pub notices: Vec<String>,
}

impl Provenance {
    /// The provenance as MCAP metadata ([`open_writer`] adds the program).
    pub fn metadata(&self) -> BTreeMap<String, String> {
        BTreeMap::from([
            ("scenario".into(), self.scenario_name.clone()),
            ("scenario_path".into(), self.scenario_path.clone()),
            ("scenario_toml".into(), self.scenario_toml.clone()),
            ("wind_path".into(), self.wind_path.clone()),
            ("wind_sha256".into(), self.wind_sha256.clone()),
            ("notices".into(), self.notices.join("; ")),
        ])
    }
}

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
    state: u16,
    scene: u16,
    tf: u16,
    profile: u16,
    wind: u16,
    events: u16,
}

/// The MCAP observer of a replay. The MCAP writer and its zstd compression run on a thread of
/// their own (issue #16), so that the next window is solved while the last one is written: the
/// replay's thread encodes a window's instants in parallel (rayon) and hands the messages over in
/// order; at most one window waits for the writer. The file is complete once the replay's finish
/// hook (or [`McapLog::finish`]) has joined the thread, after a completed, stopped or failed run
/// alike; dropping the log joins it too.
pub struct McapLog<W: Write + Seek + Send + 'static> {
    encoder: InstantEncoder,
    event_sequence: u32,
    messages: u64,
    sink: Sink<W>,
}

/// Where the writer is.
enum Sink<W: Write + Seek> {
    /// On its thread, taking batches of messages in order.
    Running { batches: SyncSender<Vec<Outgoing>>, thread: JoinHandle<Result<Writer<W>, McapLogError>> },
    /// Back from its thread with the file complete.
    Finished(Box<Writer<W>>),
    /// Its thread failed (the error was reported once), or the writer was handed back.
    Gone,
}

/// One message for the writer thread.
struct Outgoing {
    channel: u16,
    sequence: u32,
    ns: u64,
    data: Vec<u8>,
}

/// What turns one instant into its messages: everything but the writer, so that the instants of
/// a batch are encoded in parallel before the writer (and zstd's own worker threads) take them
/// in order.
struct InstantEncoder {
    channels: Channels,
    info: McapInfo,
    profile_every: usize,
}

/// One instant's messages: (channel, sequence, bytes); `None` for an event, numbered as handed
/// to the writer.
type Encoded = Vec<(u16, Option<u32>, Vec<u8>)>;

impl<W: Write + Seek + Send + 'static> McapLog<W> {
    /// Starts the file (header, metadata, schemas and channels) and its writer thread.
    pub fn new(writer: W, info: McapInfo) -> Result<Self, McapLogError> {
        let mut writer = open_writer(writer, info.provenance.metadata())?;
        let channels = Channels {
            state: json_channel::<MissionStateMessage, W>(&mut writer, "/mission/state", "stratotether.MissionState")?,
            profile: json_channel::<TetherProfileMessage, W>(
                &mut writer,
                "/tether/profile",
                "stratotether.TetherProfile",
            )?,
            wind: json_channel::<WindProfileMessage, W>(&mut writer, "/wind/profile", "stratotether.WindProfile")?,
            scene: protobuf_channel::<SceneUpdate, W>(&mut writer, "/tether/scene")?,
            tf: protobuf_channel::<FrameTransforms, W>(&mut writer, "/tf")?,
            events: protobuf_channel::<Log, W>(&mut writer, "/events")?,
        };
        // One batch may wait while the writer writes the one before: memory stays bounded.
        let (batches, receive) = sync_channel::<Vec<Outgoing>>(1);
        let thread = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || write_batches(writer, receive))
            .map_err(mcap::McapError::Io)?;
        let encoder = InstantEncoder { channels, info, profile_every: 1 };
        Ok(Self { encoder, event_sequence: 0, messages: 0, sink: Sink::Running { batches, thread } })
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
        let encoded = self.encoder.encode(record, wind)?;
        self.hand_over(vec![(unix_ns(record.time), encoded)])
    }

    /// Numbers the events of encoded instants (in time order) and hands their messages to the
    /// writer thread; if it has stopped, joins it and returns its error.
    fn hand_over(&mut self, instants: Vec<(u64, Encoded)>) -> Result<(), McapLogError> {
        let mut batch = Vec::with_capacity(instants.iter().map(|(_, e)| e.len()).sum());
        for (ns, encoded) in instants {
            for (channel, sequence, data) in encoded {
                let sequence = sequence.unwrap_or_else(|| {
                    self.event_sequence += 1;
                    self.event_sequence - 1
                });
                batch.push(Outgoing { channel, sequence, ns, data });
            }
        }
        let count = batch.len() as u64;
        let Sink::Running { batches, .. } = &self.sink else {
            return Err(McapLogError::WriterThread("the log was already finished".into()));
        };
        if batches.send(batch).is_err() {
            // The thread ended early: only an error ends it before the sender is dropped.
            return self.join().and(Err(McapLogError::WriterThread("it ended early".into())));
        }
        self.messages += count;
        Ok(())
    }

    /// Closes the writer thread's queue and waits for it to write every batch, the summary, the
    /// indexes and the footer; the first call returns its error, if any.
    fn join(&mut self) -> Result<(), McapLogError> {
        if !matches!(self.sink, Sink::Running { .. }) {
            return Ok(());
        }
        let Sink::Running { batches, thread } = std::mem::replace(&mut self.sink, Sink::Gone) else {
            return Ok(());
        };
        drop(batches);
        let writer = thread.join().map_err(|_| McapLogError::WriterThread("it panicked".into()))??;
        self.sink = Sink::Finished(Box::new(writer));
        Ok(())
    }
}

/// The writer thread: writes the batches in order until the queue is closed, then completes the
/// file; an error ends it at once (the next hand-over sees the queue gone and joins it).
fn write_batches<W: Write + Seek>(
    mut writer: Writer<W>,
    batches: Receiver<Vec<Outgoing>>,
) -> Result<Writer<W>, McapLogError> {
    for batch in batches {
        for m in batch {
            write_message(&mut writer, m.channel, m.sequence, m.ns, &m.data)?;
        }
    }
    writer.flush()?;
    writer.finish()?;
    Ok(writer)
}

impl InstantEncoder {
    /// The messages of one instant, in the order they are written.
    fn encode(&self, record: &InstantRecord, wind: &WindProfile) -> Result<Encoded, McapLogError> {
        let ns = unix_ns(record.time);
        let (info, channels) = (&self.info, &self.channels);
        let sequence = Some(record.index as u32);
        let mut out: Encoded = Vec::with_capacity(6);
        let state = MissionStateMessage::new(record, info.design_safety_factor, &info.events);
        out.push((channels.state, sequence, json_of(2048, |o| state.write_json(o))));
        let with_profile = record.index.is_multiple_of(self.profile_every) || record.failure().is_some();
        if with_profile {
            let text = record.failure().map_or(String::new(), |f| format!("cannot hold: {f}"));
            let (system, ground, ksf) = (&info.system, info.ground_altitude_m, info.design_safety_factor);
            let scene = tether_scene(record.solution(), system, ground, ksf, ns, &text);
            // About 80 bytes a tether node (a point and a colour of doubles) and 1 kB besides.
            let nodes = record.solution().map_or(0, |s| s.nodes.len());
            out.push((channels.scene, sequence, encode_into(Vec::with_capacity(1024 + 80 * nodes), &scene)?));
        }
        let tf = FrameTransforms {
            transforms: vec![frame(WORLD_FRAME, SITE_FRAME, [0.0, 0.0, info.ground_altitude_m], ns)],
        };
        out.push((channels.tf, sequence, encode(&tf)?));
        if with_profile {
            let profile = TetherProfileMessage::new(record);
            let capacity = 256 + 6 * json_numbers_capacity(profile.arc_length_m.len());
            out.push((channels.profile, sequence, json_of(capacity, |o| profile.write_json(o))));
            let wind = WindProfileMessage::new(record, wind);
            let capacity = 256 + 7 * json_numbers_capacity(wind.altitude_m.len());
            out.push((channels.wind, sequence, json_of(capacity, |o| wind.write_json(o))));
        }
        for (level, message) in self.events(record) {
            out.push((channels.events, None, encode(&event_log(level, message, ns))?));
        }
        Ok(out)
    }

    fn events(&self, record: &InstantRecord) -> Vec<(log::Level, String)> {
        let time = record.time.to_rfc3339();
        let mut events = Vec::new();
        if let Some(f) = record.failure() {
            events.push((log::Level::Error, format!("{time}: cannot hold: {f}")));
        }
        for (name, gas) in [("top", Some(&record.top_gas)), ("middle", record.middle_gas.as_ref())] {
            let Some(gas) = gas else { continue };
            if let Some(state) = gas.state.filter(|s| s.is_over_rating()) {
                let message = format!(
                    "{time}: {name} balloon overpressure {:.0} Pa above its rating by {:.0} Pa (burst risk)",
                    state.superpressure_pa,
                    -state.superpressure_margin_pa.unwrap_or(0.0)
                );
                events.push((log::Level::Warning, message));
            }
            if gas.vented_now_kg > 0.0 {
                let message = format!(
                    "{time}: {name} balloon vented {:.3} kg of helium at {:.0} m ({:.3} kg in all)",
                    gas.vented_now_kg,
                    gas.altitude_m.unwrap_or(f64::NAN),
                    gas.vented_kg
                );
                events.push((log::Level::Info, message));
            }
        }
        let limits = &self.info.events;
        if let Some(s) = record.solution() {
            if let Some(warning) = limits.ksf_warning {
                if s.safety_factor() < warning {
                    let design = self.info.design_safety_factor.map_or(String::new(), |d| format!(", design {d}"));
                    let message = format!("{time}: K_SF {:.3} under the warning {warning}{design}", s.safety_factor());
                    events.push((log::Level::Warning, message));
                }
            }
            if s.ground_angle_deg() < limits.theta_warning_deg {
                let message = format!(
                    "{time}: θ(h_gnd) {:.1}° under the warning {}°",
                    s.ground_angle_deg(),
                    limits.theta_warning_deg
                );
                events.push((log::Level::Warning, message));
            }
        }
        if let (Some(rate), Some(limit)) = (record.payout_rate_m_per_h, limits.max_winch_rate_m_per_h) {
            if rate.abs() > limit {
                let way = if rate > 0.0 { "paying out" } else { "reeling in" };
                let message = format!("{time}: winch {way} at {:.0} m/h, above the limit {limit} m/h", rate.abs());
                events.push((log::Level::Warning, message));
            }
        }
        events
    }
}

impl<W: Write + Seek + Send + 'static> McapLog<W> {
    /// Messages handed to the writer so far; once the replay's finish hook has run without an
    /// error, every one of them is in the file.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Completes the file (unless the replay's finish hook did) and hands back the writer.
    pub fn finish(mut self) -> Result<W, McapLogError> {
        self.join()?;
        match std::mem::replace(&mut self.sink, Sink::Gone) {
            Sink::Finished(writer) => Ok((*writer).into_inner()),
            _ => Err(McapLogError::WriterThread("it failed before (the error was reported then)".into())),
        }
    }
}

impl<W: Write + Seek + Send + 'static> Drop for McapLog<W> {
    /// Joins the writer thread, which completes the file: no thread outlives the log.
    fn drop(&mut self) {
        let _ = self.join();
    }
}

impl<W: Write + Seek + Send + 'static> Observer<Replay> for McapLog<W> {
    fn record(&mut self, ReplayInstant { record, wind }: &ReplayInstant<'_>) -> Result<(), ObserverError> {
        Ok(self.write_instant(record, wind)?)
    }

    /// Encodes the batch's instants in parallel (rayon) and hands them to the writer thread,
    /// which writes them (zstd compressing the chunks on its own workers) while the replay goes
    /// on to the next batch.
    fn records(&mut self, records: &[ReplayInstant<'_>]) -> Result<(), ObserverError> {
        use crate::numerics::parallel::*;
        let encoder = &self.encoder;
        let encoded = records
            .par_iter()
            .map(|ReplayInstant { record, wind }| Ok((unix_ns(record.time), encoder.encode(record, wind)?)))
            .collect::<Result<Vec<_>, McapLogError>>()?;
        Ok(self.hand_over(encoded)?)
    }

    /// Lets the writer thread write every batch handed over, then the summary, indexes and
    /// footer, and joins it, whether the replay completed, was stopped or failed: every delivered
    /// instant stays readable. [`McapLog::finish`] after this only hands back the writer.
    fn finish(&mut self, _summary: Option<&ReplaySummary>) -> Result<(), ObserverError> {
        Ok(self.join()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tension_colour_scale_has_the_stated_stops() {
        let rgb = |f: f64| {
            let c = tension_color(f);
            (c.r, c.g, c.b)
        };
        assert_eq!(rgb(0.2), (0.1, 0.3, 1.0), "blue up to 50 %");
        assert_eq!(rgb(f64::NAN), (0.1, 0.3, 1.0));
        assert_eq!(rgb(0.75), (0.1, 0.85, 0.2), "green at 75 %");
        assert_eq!(rgb(0.9), (1.0, 0.9, 0.1), "yellow at 90 %");
        assert_eq!(rgb(1.0), (1.0, 0.1, 0.1), "red at 100 %");
        assert_eq!(rgb(1.4), (1.0, 0.1, 0.1));
        let (r, g, b) = rgb(0.95);
        assert!((r - 1.0).abs() < 1e-12 && (g - 0.5).abs() < 1e-12 && (b - 0.1).abs() < 1e-12);
    }

    #[test]
    fn viewer_schemas_have_single_types_and_json_leaves_absent_values_out() {
        #[derive(Serialize, JsonSchema)]
        struct T {
            a: Option<f64>,
            b: Option<Vec<f64>>,
            c: String,
        }
        let schema = viewer_schema::<T>();
        assert_eq!(schema["properties"]["a"]["type"], "number");
        assert_eq!(schema["properties"]["b"]["type"], "array");
        assert!(!schema.to_string().contains("null"), "{schema}");
        let json = to_json(&T { a: None, b: None, c: "x".into() }).unwrap();
        assert_eq!(std::str::from_utf8(&json).unwrap(), r#"{"c":"x"}"#);
    }
}
