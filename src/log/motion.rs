//! The motion of a `simulate` run as an MCAP file for Foxglove, played in real time.
//!
//! Log time = publish time = the simulation time in ns from the release (t = 0 is the Unix epoch;
//! a viewer shows it as elapsed seconds), one frame every 1/`rate_hz` s of simulated time (10 Hz
//! by default: smooth in real time; 1.8 MB per simulated minute on 100 segments, positions to the
//! centimetre and tensions to 0.1 N on the profile and scene).
//! The topics are those of the replay ([`super::replay`]), so that the replay's Foxglove
//! layout shows a run: `/mission/state` (JSON [`MotionStateMessage`]: time, max tension, K_SF,
//! θ(h_gnd), top and middle altitude, tether lengths, winch rate, the balloons' gas state, and
//! the scenario's `[events]` thresholds for reference lines), `/tether/scene`
//! (`foxglove.SceneUpdate`: the tether nodes as a line strip coloured by tension on the replay's
//! scale, the balloons as spheres of their gas volume, the winch), `/tether/profile` (JSON arrays
//! of the nodes, for X-Y plots), `/tf` (world → site) and `/events` (`foxglove.Log`: the start,
//! then the [`crate::mission::events`] of the frames by the replay's rule — each start and end of
//! a condition: K_SF or θ(h_gnd) under its warning, the winch above its limit, a balloon over its
//! rated overpressure, the largest tension at the breaking force). Node tensions are the segments'
//! end tensions there (the mean of the two ends meeting at an inner node).

use super::draw::{balloon_entity, tension_color, tether_entity, winch_entity, BalloonDrawing};
use super::events::{EventListMessage, EventLog};
use super::json::to_json;
use super::sink::{encode, Channel, McapLogError, McapSink, Message, Sequence, SinkBuilder, Tf};
use super::state::TetherProfileMessage;
use crate::dynamics::field::WindField;
use crate::dynamics::liftoff::{Liftoff, LiftoffFrame, LiftoffWatch};
use crate::dynamics::run::Frame;
use crate::mission::events::{Balloon as EventBalloon, BalloonReading, EventDetector, EventThresholds, Reading};
use crate::observe::{Observer, ObserverError};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::balloon::{diameter_m, Balloon};
use crate::physics::equilibrium::TetherSystem;
use foxglove::messages::{Log, Point3, SceneUpdate};
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// A balloon's gas at one instant of the motion.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct MotionBalloonMessage {
    /// Altitude, m.
    pub altitude_m: f64,
    /// Helium aboard, kg.
    pub helium_kg: f64,
    /// Gas volume over the envelope's volume.
    pub fill_fraction: f64,
    /// Gas pressure over the air's, Pa (0 for a slack zero-pressure envelope).
    pub superpressure_pa: f64,
}

/// One frame of the motion (`/mission/state`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct MotionStateMessage {
    /// Simulation time, s.
    pub time_s: f64,
    /// Largest segment tension, kgf.
    pub max_tension_kgf: f64,
    /// Largest segment tension, N.
    pub max_tension_n: f64,
    /// Safety factor F_break / max tension.
    pub ksf: f64,
    /// K_SF the system was designed for.
    pub ksf_design: Option<f64>,
    /// K_SF under this is an event.
    pub ksf_warning: Option<f64>,
    /// θ(h_gnd) on the bottom segment, degrees.
    pub theta_ground_deg: f64,
    /// θ(h_gnd) under this is an event, degrees.
    pub theta_warning_deg: f64,
    /// Top balloon altitude, m.
    pub top_altitude_m: f64,
    /// Top balloon east of the winch, m.
    pub top_offset_east_m: f64,
    /// Top balloon north of the winch, m.
    pub top_offset_north_m: f64,
    /// Middle balloon altitude, m.
    pub middle_altitude_m: Option<f64>,
    /// Unstretched tether paid out, m.
    pub tether_length_m: f64,
    /// Stretched tether length, m.
    pub stretched_length_m: f64,
    /// Payout rate, m/h (negative: hauling in).
    pub payout_rate_m_per_h: f64,
    /// |payout rate|, m/h.
    pub winch_speed_m_per_h: f64,
    /// A winch speed above this is an event, m/h.
    pub max_winch_rate_m_per_h: Option<f64>,
    /// Tension at the winch east, north, up, N.
    pub ground_tension_east_n: f64,
    /// See `ground_tension_east_n`.
    pub ground_tension_north_n: f64,
    /// See `ground_tension_east_n`.
    pub ground_tension_up_n: f64,
    /// Fastest node, m/s.
    pub max_node_speed_m_s: f64,
    /// The top balloon's gas.
    pub top_balloon: MotionBalloonMessage,
    /// The middle balloon's gas.
    pub middle_balloon: Option<MotionBalloonMessage>,
}

/// What the motion log needs besides the frames.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionInfo {
    /// Provenance (scenario, wind) for the metadata record.
    pub metadata: BTreeMap<String, String>,
    /// The system (breaking force, balloons).
    pub system: TetherSystem,
    /// Winch altitude, m (the site frame's origin).
    pub ground_altitude_m: f64,
    /// K_SF the system was designed for (the colour scale's allowable F_break/K_SF).
    pub design_safety_factor: Option<f64>,
    /// The scenario's `[events]`.
    pub events: EventThresholds,
    /// Frames per second of simulated time.
    pub rate_hz: f64,
    /// One line on the run, logged on `/events` at t = 0.
    pub description: String,
}

struct Channels {
    state: Channel,
    scene: Channel,
    profile: Channel,
    tf: Tf,
}

/// The motion MCAP log: each frame due mapped to its messages, written by an `McapSink`.
pub struct MotionLog<W: Write + Seek + Send + 'static> {
    sink: McapSink<W>,
    channels: Channels,
    info: MotionInfo,
    next_s: f64,
    frames: u64,
    detector: EventDetector,
    events: EventLog,
}

/// A dynamic lift-off logged as it flies ([`MotionLog::watch`]: a frame every 1/rate s).
impl<W: Write + Seek + Send + 'static> Observer<Liftoff> for MotionLog<W> {
    fn record(&mut self, record: &LiftoffFrame<'_>) -> Result<(), ObserverError> {
        Ok(self.write_frame(record.frame, record.wind)?)
    }
}

fn balloon_message(balloon: &Balloon, altitude_m: f64, wind: &dyn WindField) -> MotionBalloonMessage {
    let gas = balloon.gas_state(&wind.air(altitude_m));
    MotionBalloonMessage {
        altitude_m,
        helium_kg: balloon.helium_mass_kg,
        fill_fraction: gas.fill_fraction,
        superpressure_pa: gas.superpressure_pa,
    }
}

/// `value` rounded to a multiple of `step` (the profile and scene carry centimetres and tenths of
/// a newton: a third of the file's size, far below what a viewer shows).
fn round_to(value: f64, step: f64) -> f64 {
    // Divided by the reciprocal: the nearest double to the decimal, printed short in JSON.
    let per_unit = (1.0 / step).round();
    (value * per_unit).round() / per_unit
}

/// Node tensions, N: the segments' end tensions at each node (the mean of the two at an inner one).
fn node_tensions_n(frame: &Frame<'_>) -> Vec<f64> {
    let s = frame.segments;
    let n = s.len();
    let upper = |i: usize| s[i].upper_end_tension_n().norm();
    let lower = |i: usize| s[i].lower_end_tension_n().norm();
    (0..=n)
        .map(|i| match i {
            0 => upper(0),
            i if i == n => lower(n - 1),
            i => 0.5 * (lower(i - 1) + upper(i)),
        })
        .collect()
}

impl<W: Write + Seek + Send + 'static> MotionLog<W> {
    /// Starts the file (header, metadata, schemas and channels) and its writer thread.
    pub fn new(writer: W, info: MotionInfo) -> Result<Self, McapLogError> {
        if !(info.rate_hz.is_finite() && info.rate_hz > 0.0) {
            return Err(McapLogError::FrameRate { rate_hz: info.rate_hz });
        }
        let mut file = SinkBuilder::new(writer, info.metadata.clone())?;
        let channels = Channels {
            state: file.json_channel::<MotionStateMessage>("/mission/state", "stratotether.MotionState")?,
            profile: file.json_channel::<TetherProfileMessage>("/tether/profile", "stratotether.TetherProfile")?,
            scene: file.protobuf_channel::<SceneUpdate>("/tether/scene")?,
            tf: file.tf(info.ground_altitude_m)?,
        };
        let log = file.protobuf_channel::<Log>("/events")?;
        let list = file.json_channel::<EventListMessage>("/events/list", "stratotether.EventList")?;
        let detector = EventDetector::new(info.events, info.design_safety_factor);
        let events = EventLog::new(log, list);
        Ok(Self { sink: file.start()?, channels, info, next_s: 0.0, frames: 0, detector, events })
    }

    /// The log as a lift-off's observer, shown a frame at its rate.
    pub fn watch(&mut self) -> LiftoffWatch<'_> {
        let interval_s = 1.0 / self.info.rate_hz;
        LiftoffWatch::new(self, interval_s)
    }

    /// Writes `frame` if a frame is due (one every 1/rate s of simulation time); `wind` gives the
    /// air for the balloons' gas state.
    pub fn write_frame(&mut self, frame: &Frame<'_>, wind: &dyn WindField) -> Result<(), McapLogError> {
        let t = frame.snapshot.time_s;
        let interval = 1.0 / self.info.rate_hz;
        // One frame per 1/rate mark: the first step within half an interval of it.
        if t < self.next_s - 0.5 * interval {
            return Ok(());
        }
        self.next_s = (t / interval).round() * interval + interval;
        let ns = (t.max(0.0) * 1e9).round() as u64;
        self.frames += 1;
        let c = &self.channels;
        let state = self.state(frame, wind);
        let tensions = node_tensions_n(frame);
        let scene = self.scene(frame, &tensions, wind, ns);
        // `/tf` first, so that a viewer knows the site frame before the scene drawn in it.
        let mut messages = vec![
            c.tf.message(Sequence::Next, ns, vec![])?,
            Message::next(c.state, ns, to_json(&state)?),
            Message::next(c.scene, ns, encode(&scene)?),
            Message::next(c.profile, ns, to_json(&self.profile(frame, &tensions))?),
        ];
        let notes = if self.frames == 1 { vec![self.info.description.clone()] } else { vec![] };
        let events = self.detector.events(&self.reading(frame, wind));
        let time = if self.frames == 1 { "t = 0 s".to_string() } else { format!("t = {t:.1} s") };
        messages.extend(self.events.messages(&time, ns, &notes, &events)?);
        self.sink.send(messages)
    }

    fn state(&self, frame: &Frame<'_>, wind: &dyn WindField) -> MotionStateMessage {
        let s = &frame.snapshot;
        let system = &self.info.system;
        let events = &self.info.events;
        let middle = system.middle.as_ref().zip(s.middle_position_m);
        MotionStateMessage {
            time_s: s.time_s,
            max_tension_kgf: s.max_tension_n / G,
            max_tension_n: s.max_tension_n,
            ksf: system.tether.breaking_force_n / s.max_tension_n,
            ksf_design: self.info.design_safety_factor,
            ksf_warning: events.ksf_warning,
            theta_ground_deg: s.ground_angle_deg(),
            theta_warning_deg: events.theta_warning_deg,
            top_altitude_m: s.top_position_m.z,
            top_offset_east_m: s.top_position_m.x,
            top_offset_north_m: s.top_position_m.y,
            middle_altitude_m: s.middle_position_m.map(|m| m.z),
            tether_length_m: s.tether_length_m,
            stretched_length_m: s.stretched_length_m,
            payout_rate_m_per_h: s.winch_rate_m_s * 3600.0,
            winch_speed_m_per_h: s.winch_rate_m_s.abs() * 3600.0,
            max_winch_rate_m_per_h: events.max_winch_rate_m_per_h,
            ground_tension_east_n: s.ground_tension_n.x,
            ground_tension_north_n: s.ground_tension_n.y,
            ground_tension_up_n: s.ground_tension_n.z,
            max_node_speed_m_s: s.max_node_speed_m_s,
            top_balloon: balloon_message(&system.top, s.top_position_m.z, wind),
            middle_balloon: middle.map(|(m, r)| balloon_message(&m.balloon, r.z, wind)),
        }
    }

    fn profile(&self, frame: &Frame<'_>, tensions_n: &[f64]) -> TetherProfileMessage {
        let r = &frame.state.positions_m;
        let length = frame.state.winch.length_m;
        TetherProfileMessage {
            time: format!("t+{:.3}s", frame.snapshot.time_s),
            arc_length_m: (0..r.len()).map(|i| round_to(frame.system.node_arc_length_m(i, length), 0.01)).collect(),
            altitude_m: r.iter().map(|p| round_to(p.z, 0.01)).collect(),
            east_m: r.iter().map(|p| round_to(p.x, 0.01)).collect(),
            north_m: r.iter().map(|p| round_to(p.y, 0.01)).collect(),
            tension_n: tensions_n.iter().map(|t| round_to(*t, 0.1)).collect(),
            tension_kgf: tensions_n.iter().map(|t| round_to(t / G, 0.01)).collect(),
        }
    }

    fn scene(&self, frame: &Frame<'_>, tensions_n: &[f64], wind: &dyn WindField, ns: u64) -> SceneUpdate {
        let info = &self.info;
        let ground = info.ground_altitude_m;
        let max = frame.snapshot.max_tension_n;
        let allowed_n = info.design_safety_factor.map_or(max, |k| info.system.tether.breaking_force_n / k);
        let winch = winch_entity(ns);
        let r = &frame.state.positions_m;
        let points = r
            .iter()
            .map(|p| Point3 { x: round_to(p.x, 0.01), y: round_to(p.y, 0.01), z: round_to(p.z - ground, 0.01) })
            .collect();
        let tether = tether_entity(points, tensions_n.iter().map(|t| tension_color(t / allowed_n)).collect(), ns);
        let balloon = |id: &str, name: &str, b: &Balloon, node: usize| {
            let p = r[node];
            let drawing = BalloonDrawing {
                id,
                name,
                diameter_m: diameter_m(b.gas_volume_m3(&wind.air(p.z))),
                east_m: p.x,
                north_m: p.y,
                altitude_m: p.z,
                tension_kgf: tensions_n[node] / G,
            };
            balloon_entity(&drawing, ground, ns)
        };
        let mut entities = vec![winch, balloon("top_balloon", "top", &info.system.top, 0)];
        if let (Some(m), Some(body)) = (&info.system.middle, &frame.system.middle) {
            entities.push(balloon("middle_balloon", "middle", &m.balloon, body.node));
        }
        entities.push(tether);
        SceneUpdate { deletions: vec![], entities }
    }

    /// What the events are decided from: the frame's tension, angle and winch, and each
    /// balloon's gas where it is (a dynamic run vents no helium).
    fn reading(&self, frame: &Frame<'_>, wind: &dyn WindField) -> Reading {
        let s = &frame.snapshot;
        let system = &self.info.system;
        let gas = |balloon: EventBalloon, b: &Balloon, altitude_m: f64| BalloonReading {
            balloon,
            altitude_m: Some(altitude_m),
            vented_now_kg: 0.0,
            vented_kg: 0.0,
            gas: Some(b.gas_state(&wind.air(altitude_m))),
        };
        let mut balloons = vec![gas(EventBalloon::Top, &system.top, s.top_position_m.z)];
        if let (Some(m), Some(r)) = (&system.middle, s.middle_position_m) {
            balloons.push(gas(EventBalloon::Middle, &m.balloon, r.z));
        }
        Reading {
            failure: None,
            max_tension_n: Some(s.max_tension_n),
            breaking_force_n: system.tether.breaking_force_n,
            theta_ground_deg: Some(s.ground_angle_deg()),
            payout_rate_m_per_h: Some(s.winch_rate_m_s * 3600.0),
            balloons,
        }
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
