//! Lift-offs as an MCAP file, so that a chosen launch can be watched in Foxglove.
//!
//! Each screened profile's ascent is logged from its valid time on, one step per second of log
//! time (so consecutive profiles, hours apart, never overlap): `/launch/scene`
//! (`foxglove.SceneUpdate`, the tether and the slack balloons as they rise), `/launch/state`
//! (JSON: the step's top altitude, tether length and tension against the allowable),
//! `/launch/ascent` (JSON, one message at the start of each ascent: its whole tension against
//! top-balloon altitude as arrays, for an X-Y plot of the current ascent), and `/tf`: world → site,
//! and site → `ascent_view`, a frame at the middle of the winch-to-top-balloon segment that a 3D
//! panel can follow as the system rises. The log is a [`LaunchObserver`] of the screen, which
//! finishes the file itself; each ascent's messages go to the [`McapSink`] in one batch.

use super::draw::{frame, tether_scene, SITE_FRAME};
use super::json::to_json;
use super::sink::{encode, unix_ns, Channel, McapLogError, McapSink, Message, Provenance, Sequence, SinkBuilder, Tf};
use crate::launch::liftoff::Ascent;
use crate::launch::observer::LaunchObserver;
use crate::launch::screen::{LaunchClass, ScreenedLaunch};
use crate::mission::replay::ObserverError;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::equilibrium::TetherSystem;
use crate::weather::time::utc_rfc3339;
use chrono::{DateTime, Utc};
use foxglove::messages::SceneUpdate;
use schemars::JsonSchema;
use serde::Serialize;
use std::io::{Seek, Write};

/// One step of one lift-off (`/launch/state`).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct LaunchStepMessage {
    /// Valid time of the profile, RFC 3339 UTC.
    pub profile_time: String,
    /// Step number from 1.
    pub step: u64,
    /// Top balloon altitude, m.
    pub top_altitude_m: f64,
    /// Tether paid out, m.
    pub tether_length_m: f64,
    /// Largest tension, kgf.
    pub max_tension_kgf: f64,
    /// Allowable tension F_break/K_SF_design, kgf.
    pub allowable_tension_kgf: f64,
    /// Whether the middle balloon is on the tether.
    pub middle_attached: bool,
    /// The class of the whole ascent.
    pub class: String,
}

/// One whole lift-off (`/launch/ascent`), logged at its start.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct LaunchAscentMessage {
    /// Valid time of the profile, RFC 3339 UTC.
    pub profile_time: String,
    /// The class of the ascent.
    pub class: String,
    /// Top balloon altitude of each step, m.
    pub top_altitude_m: Vec<f64>,
    /// Largest tension of each step, kgf.
    pub max_tension_kgf: Vec<f64>,
    /// Allowable tension F_break/K_SF_design at each step (a constant, for a reference line), kgf.
    pub allowable_tension_kgf: Vec<f64>,
    /// Tether paid out at each step, m.
    pub tether_length_m: Vec<f64>,
}

/// The frame a 3D panel follows during the ascent.
pub const ASCENT_VIEW_FRAME: &str = "ascent_view";

/// The launch MCAP log: each ascent mapped to its messages, written by an [`McapSink`].
pub struct LaunchLog<W: Write + Seek + Send + 'static> {
    sink: McapSink<W>,
    scene: Channel,
    state: Channel,
    ascent: Channel,
    tf: Tf,
    system: TetherSystem,
    ground_altitude_m: f64,
    allowable_tension_n: f64,
    design_safety_factor: f64,
}

impl<W: Write + Seek + Send + 'static> LaunchLog<W> {
    /// Starts the file, with `provenance` as its metadata record.
    pub fn new(
        writer: W,
        provenance: Provenance,
        system: TetherSystem,
        ground_altitude_m: f64,
        design_safety_factor: f64,
    ) -> Result<Self, McapLogError> {
        let mut file = SinkBuilder::new(writer, provenance.metadata())?;
        let scene = file.protobuf_channel::<SceneUpdate>("/launch/scene")?;
        let state = file.json_channel::<LaunchStepMessage>("/launch/state", "stratotether.LaunchStep")?;
        let ascent = file.json_channel::<LaunchAscentMessage>("/launch/ascent", "stratotether.LaunchAscent")?;
        let tf = file.tf(ground_altitude_m)?;
        let allowable_tension_n = system.tether.breaking_force_n / design_safety_factor;
        Ok(Self {
            sink: file.start()?,
            scene,
            state,
            ascent,
            tf,
            system,
            ground_altitude_m,
            allowable_tension_n,
            design_safety_factor,
        })
    }

    /// Logs the steps of `ascent` (kept with their solutions) through the profile of `time`.
    pub fn write_ascent(
        &mut self,
        time: DateTime<Utc>,
        ascent: &Ascent,
        class: LaunchClass,
    ) -> Result<(), McapLogError> {
        let start = unix_ns(time);
        let allowable_kgf = self.allowable_tension_n / G;
        let whole = LaunchAscentMessage {
            profile_time: utc_rfc3339(time),
            class: class.name().into(),
            top_altitude_m: ascent.steps.iter().map(|s| s.top_altitude_m).collect(),
            max_tension_kgf: ascent.steps.iter().map(|s| s.max_tension_n / G).collect(),
            allowable_tension_kgf: vec![allowable_kgf; ascent.steps.len()],
            tether_length_m: ascent.steps.iter().map(|s| s.tether_length_m).collect(),
        };
        let mut messages = vec![Message::next(self.ascent, start, to_json(&whole)?)];
        for (k, step) in ascent.steps.iter().enumerate() {
            let ns = start + k as u64 * 1_000_000_000;
            let scene = tether_scene(
                step.solution.as_ref(),
                &self.system,
                self.ground_altitude_m,
                Some(self.design_safety_factor),
                ns,
                "",
            );
            messages.push(Message::next(self.scene, ns, encode(&scene)?));
            let message = LaunchStepMessage {
                profile_time: utc_rfc3339(time),
                step: k as u64 + 1,
                top_altitude_m: step.top_altitude_m,
                tether_length_m: step.tether_length_m,
                max_tension_kgf: step.max_tension_n / G,
                allowable_tension_kgf: self.allowable_tension_n / G,
                middle_attached: step.middle_attached,
                class: class.name().into(),
            };
            messages.push(Message::next(self.state, ns, to_json(&message)?));
            // The middle of the winch-to-top segment (the top's drift is known only when solved).
            let (east, north) = step.solution.as_ref().map_or((0.0, 0.0), |s| (s.top_offset_m.x, s.top_offset_m.y));
            let up = step.top_altitude_m - self.ground_altitude_m;
            let view = frame(SITE_FRAME, ASCENT_VIEW_FRAME, [0.5 * east, 0.5 * north, 0.5 * up], ns);
            messages.push(self.tf.message(Sequence::Next, ns, vec![view])?);
        }
        self.sink.send(messages)
    }

    /// Writes the summary, indexes and footer (unless the screen's finish hook did) and hands back
    /// the writer; the file is complete after this.
    pub fn finish(self) -> Result<W, McapLogError> {
        self.sink.finish()
    }
}

impl<W: Write + Seek + Send + 'static> LaunchObserver for LaunchLog<W> {
    /// The scene draws every step's tether.
    fn wants_solutions(&self) -> bool {
        true
    }

    fn record(&mut self, launch: &ScreenedLaunch) -> Result<(), ObserverError> {
        Ok(self.write_ascent(launch.time, &launch.ascent, launch.class)?)
    }

    /// Writes the summary, indexes and footer, whether the screen completed or failed: every
    /// delivered ascent stays readable. [`LaunchLog::finish`] after this only hands back the writer.
    fn finish(&mut self, _launches: Option<&[ScreenedLaunch]>) -> Result<(), ObserverError> {
        Ok(self.sink.close()?)
    }
}
