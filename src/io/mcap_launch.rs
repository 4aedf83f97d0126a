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
//! finishes the file itself.

use super::mcap_log::{
    encode, frame, json_channel, open_writer, protobuf_channel, tether_scene, to_json, unix_ns, write_message,
    McapLogError, Provenance, SITE_FRAME, WORLD_FRAME,
};
use crate::launch::liftoff::Ascent;
use crate::launch::observer::LaunchScreen;
use crate::launch::screen::{LaunchClass, ScreenedLaunch};
use crate::observe::{Observer, ObserverError};
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::equilibrium::TetherSystem;
use chrono::{DateTime, SecondsFormat, Utc};
use foxglove::messages::{FrameTransforms, SceneUpdate};
use mcap::Writer;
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

/// The launch MCAP writer.
pub struct LaunchLog<W: Write + Seek> {
    writer: Writer<W>,
    scene: u16,
    state: u16,
    ascent: u16,
    tf: u16,
    system: TetherSystem,
    ground_altitude_m: f64,
    allowable_tension_n: f64,
    design_safety_factor: f64,
    sequence: u32,
    ascents: u32,
}

impl<W: Write + Seek> LaunchLog<W> {
    /// Starts the file, with `provenance` as its metadata record.
    pub fn new(
        writer: W,
        provenance: Provenance,
        system: TetherSystem,
        ground_altitude_m: f64,
        design_safety_factor: f64,
    ) -> Result<Self, McapLogError> {
        let mut writer = open_writer(writer, provenance.metadata())?;
        let scene = protobuf_channel::<SceneUpdate, W>(&mut writer, "/launch/scene")?;
        let state = json_channel::<LaunchStepMessage, W>(&mut writer, "/launch/state", "stratotether.LaunchStep")?;
        let ascent =
            json_channel::<LaunchAscentMessage, W>(&mut writer, "/launch/ascent", "stratotether.LaunchAscent")?;
        let tf = protobuf_channel::<FrameTransforms, W>(&mut writer, "/tf")?;
        let allowable_tension_n = system.tether.breaking_force_n / design_safety_factor;
        Ok(Self {
            writer,
            scene,
            state,
            ascent,
            tf,
            system,
            ground_altitude_m,
            allowable_tension_n,
            design_safety_factor,
            sequence: 0,
            ascents: 0,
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
            profile_time: time.to_rfc3339_opts(SecondsFormat::AutoSi, true),
            class: class.name().into(),
            top_altitude_m: ascent.steps.iter().map(|s| s.top_altitude_m).collect(),
            max_tension_kgf: ascent.steps.iter().map(|s| s.max_tension_n / G).collect(),
            allowable_tension_kgf: vec![allowable_kgf; ascent.steps.len()],
            tether_length_m: ascent.steps.iter().map(|s| s.tether_length_m).collect(),
        };
        write_message(&mut self.writer, self.ascent, self.ascents, start, &to_json(&whole)?)?;
        self.ascents += 1;
        for (k, step) in ascent.steps.iter().enumerate() {
            let ns = start + k as u64 * 1_000_000_000;
            let sequence = self.sequence;
            self.sequence += 1;
            let scene = tether_scene(
                step.solution.as_ref(),
                &self.system,
                self.ground_altitude_m,
                Some(self.design_safety_factor),
                ns,
                "",
            );
            write_message(&mut self.writer, self.scene, sequence, ns, &encode(&scene)?)?;
            let message = LaunchStepMessage {
                profile_time: time.to_rfc3339_opts(SecondsFormat::AutoSi, true),
                step: k as u64 + 1,
                top_altitude_m: step.top_altitude_m,
                tether_length_m: step.tether_length_m,
                max_tension_kgf: step.max_tension_n / G,
                allowable_tension_kgf: self.allowable_tension_n / G,
                middle_attached: step.middle_attached,
                class: class.name().into(),
            };
            write_message(&mut self.writer, self.state, sequence, ns, &to_json(&message)?)?;
            // The middle of the winch-to-top segment (the top's drift is known only when solved).
            let (east, north) = step.solution.as_ref().map_or((0.0, 0.0), |s| (s.top_offset_m.x, s.top_offset_m.y));
            let up = step.top_altitude_m - self.ground_altitude_m;
            let tf = FrameTransforms {
                transforms: vec![
                    frame(WORLD_FRAME, SITE_FRAME, [0.0, 0.0, self.ground_altitude_m], ns),
                    frame(SITE_FRAME, ASCENT_VIEW_FRAME, [0.5 * east, 0.5 * north, 0.5 * up], ns),
                ],
            };
            write_message(&mut self.writer, self.tf, sequence, ns, &encode(&tf)?)?;
        }
        Ok(())
    }

    /// Writes the summary, indexes and footer (unless the screen's finish hook did) and hands back
    /// the writer; the file is complete after this.
    pub fn finish(mut self) -> Result<W, McapLogError> {
        self.writer.finish()?;
        Ok(self.writer.into_inner())
    }
}

impl<W: Write + Seek> Observer<LaunchScreen> for LaunchLog<W> {
    /// The scene draws every step's tether.
    fn wants_detail(&self) -> bool {
        true
    }

    fn record(&mut self, launch: &ScreenedLaunch) -> Result<(), ObserverError> {
        Ok(self.write_ascent(launch.time, &launch.ascent, launch.class)?)
    }

    /// Writes the summary, indexes and footer, whether the screen completed or failed: every
    /// delivered ascent stays readable. [`LaunchLog::finish`] after this only hands back the writer.
    fn finish(&mut self, _launches: Option<&[ScreenedLaunch]>) -> Result<(), ObserverError> {
        self.writer.finish()?;
        Ok(())
    }
}
