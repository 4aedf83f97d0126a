//! Lift-offs as an MCAP file, so that a chosen launch can be watched in Foxglove.
//!
//! Each screened profile's ascent is logged from its valid time on, at one second of log time per
//! 100 m that the top balloon has climbed since the first step (a 500 m step lasts 5 s, an ascent
//! to 30 km about 285 s; squeezed to 90 % of the time to the next profile where that is shorter,
//! so that consecutive ascents never overlap). To scrub through one ascent, log its profile alone
//! (`launch --from T --to T --mcap …`): the timeline then spans that ascent only. Channels:
//! `/tf` first at every step (world → site, and site → `ascent_view`, a frame at the middle of the
//! winch-to-top-balloon segment that a 3D panel can follow as the system rises), `/launch/ascent`
//! (JSON, one message at the start of each ascent: its whole tension against top-balloon altitude
//! as arrays for an X-Y plot, and its peak, class and day of the series for a plot of the whole
//! screen), `/launch/scene` (`foxglove.SceneUpdate`, the tether and the balloons as they rise),
//! `/launch/state` (JSON: the step's top altitude, tether length and tension against the
//! allowable) and `/launch/progress` (JSON: the ascent's tension up to this step, the steps
//! ahead "NaN", for the X-Y plot to mark where the ascent is). The log is an
//! [`Observer`] of the screen, which finishes the file itself; each ascent's messages go to the `McapSink` in
//! one batch.

use super::draw::{frame, tether_scene, SITE_FRAME};
use super::json::{json_of, to_json, JsonObject};
use super::sink::{encode, unix_ns, Channel, McapLogError, McapSink, Message, Sequence, SinkBuilder, Tf};
use crate::launch::liftoff::Ascent;
use crate::launch::observer::LaunchScreen;
use crate::launch::screen::ScreenedLaunch;
use crate::observe::{Observer, ObserverError};
use crate::output::Provenance;
use crate::physics::atmosphere::STANDARD_GRAVITY_M_S2 as G;
use crate::physics::equilibrium::TetherSystem;
use crate::weather::series::WindSeries;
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
    /// Steps of the whole ascent.
    pub steps: u64,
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
    /// Days of this profile since the first profile of the screen.
    pub elapsed_days: f64,
    /// The peak tension that decides the class (the dynamic one when screened dynamically), kgf;
    /// left out when no step held.
    pub peak_tension_kgf: Option<f64>,
    /// Allowable tension F_break/K_SF_design, kgf.
    pub allowable_kgf: f64,
    /// Log time the ascent's steps span, s.
    pub duration_s: f64,
}

/// The ascent up to one step (`/launch/progress`), for the X-Y plot of `/launch/ascent` to show
/// where the ascent is: one entry per step of the whole ascent, the steps ahead `"NaN"`. The
/// numbers are strings because the plot pairs this array with the ascent's altitudes by index and
/// the array must keep their length: Lichtblick reads a string as a number (`+value`), and `NaN`
/// leaves the steps ahead undrawn.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct LaunchProgressMessage {
    /// Valid time of the profile, RFC 3339 UTC.
    pub profile_time: String,
    /// Step number from 1.
    pub step: u64,
    /// Largest tension of each step so far, kgf, then `"NaN"` for the steps ahead.
    pub max_tension_so_far_kgf: Vec<String>,
}

/// The frame a 3D panel follows during the ascent.
pub const ASCENT_VIEW_FRAME: &str = "ascent_view";

/// The launch MCAP log: each ascent mapped to its messages, written by an `McapSink`.
pub struct LaunchLog<W: Write + Seek + Send + 'static> {
    sink: McapSink<W>,
    scene: Channel,
    state: Channel,
    ascent: Channel,
    progress: Channel,
    tf: Tf,
    system: TetherSystem,
    ground_altitude_m: f64,
    allowable_tension_n: f64,
    design_safety_factor: f64,
    /// The valid times of the series screened (from the observer's start hook), for the time to
    /// the next profile; empty when the log is written without it.
    times: Vec<DateTime<Utc>>,
    /// The first profile logged (the origin of `elapsed_days`).
    first: Option<DateTime<Utc>>,
}

/// The JSON of the [`LaunchProgressMessage`] of step `k` (from 0) of an ascent whose steps' max
/// tensions read `shown_kgf`, written straight into its buffer (the month's screen writes 7,192 of
/// them, 58 entries each): byte for byte [`to_json`] of the message (tested).
fn progress_json(profile_time: &str, k: usize, shown_kgf: &[String]) -> Vec<u8> {
    json_of(64 + 8 * shown_kgf.len(), |out| {
        let mut o = JsonObject::new(out);
        o.string("profile_time", profile_time);
        o.integer("step", k as u64 + 1);
        let so_far = shown_kgf.iter().enumerate().map(|(j, t)| if j <= k { t.as_str() } else { "NaN" });
        o.strings("max_tension_so_far_kgf", so_far);
        o.end();
    })
}

/// Log time per metre the top balloon climbs, s.
const LOG_S_PER_M: f64 = 0.01;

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
        let progress = file.json_channel::<LaunchProgressMessage>("/launch/progress", "stratotether.LaunchProgress")?;
        let allowable_tension_n = system.tether.breaking_force_n / design_safety_factor;
        Ok(Self {
            sink: file.start()?,
            scene,
            state,
            ascent,
            progress,
            tf,
            system,
            ground_altitude_m,
            allowable_tension_n,
            design_safety_factor,
            times: Vec::new(),
            first: None,
        })
    }

    /// The log times of `ascent`'s steps from `time`, ns: one second per 100 m climbed, squeezed
    /// into 90 % of the time to the next profile of the series, and at least 1 ms apart.
    fn step_times_ns(&self, time: DateTime<Utc>, ascent: &Ascent) -> Vec<u64> {
        let start = unix_ns(time);
        let first = ascent.steps.first().map_or(0.0, |s| s.top_altitude_m);
        let climb = ascent.steps.last().map_or(0.0, |s| s.top_altitude_m) - first;
        let next = self.times.iter().find(|t| **t > time).map(|t| (*t - time).as_seconds_f64());
        let s_per_m = match next {
            Some(gap_s) if climb * LOG_S_PER_M > 0.9 * gap_s => 0.9 * gap_s / climb,
            _ => LOG_S_PER_M,
        };
        let mut last = None;
        ascent
            .steps
            .iter()
            .map(|s| {
                let ns = start + ((s.top_altitude_m - first).max(0.0) * s_per_m * 1e9).round() as u64;
                let ns = last.map_or(ns, |l: u64| ns.max(l + 1_000_000));
                last = Some(ns);
                ns
            })
            .collect()
    }

    /// Logs the steps of `launch`'s ascent (kept with their solutions) from its valid time.
    pub fn write_ascent(&mut self, launch: &ScreenedLaunch) -> Result<(), McapLogError> {
        let (time, ascent, class) = (launch.time, &launch.ascent, launch.class);
        let first = *self.first.get_or_insert(time);
        let times = self.step_times_ns(time, ascent);
        let start = unix_ns(time);
        let allowable_kgf = self.allowable_tension_n / G;
        let tensions_kgf: Vec<f64> = ascent.steps.iter().map(|s| s.max_tension_n / G).collect();
        // Formatted once: every step's progress message repeats the steps before it.
        let shown_kgf: Vec<String> = tensions_kgf.iter().map(|t| format!("{t:.1}")).collect();
        let profile_time = utc_rfc3339(time);
        let whole = LaunchAscentMessage {
            profile_time: utc_rfc3339(time),
            class: class.name().into(),
            top_altitude_m: ascent.steps.iter().map(|s| s.top_altitude_m).collect(),
            max_tension_kgf: tensions_kgf.clone(),
            allowable_tension_kgf: vec![allowable_kgf; ascent.steps.len()],
            tether_length_m: ascent.steps.iter().map(|s| s.tether_length_m).collect(),
            elapsed_days: (time - first).as_seconds_f64() / 86_400.0,
            peak_tension_kgf: launch.max_tension_n().map(|t| t / G),
            allowable_kgf,
            duration_s: times.last().map_or(0.0, |t| (t - start) as f64 / 1e9),
        };
        let mut messages = Vec::with_capacity(1 + 4 * ascent.steps.len());
        for (k, (step, &ns)) in ascent.steps.iter().zip(&times).enumerate() {
            // The middle of the winch-to-top segment (the top's drift is known only when solved).
            let (east, north) = step.solution.as_ref().map_or((0.0, 0.0), |s| (s.top_offset_m.x, s.top_offset_m.y));
            let up = step.top_altitude_m - self.ground_altitude_m;
            let view = frame(SITE_FRAME, ASCENT_VIEW_FRAME, [0.5 * east, 0.5 * north, 0.5 * up], ns);
            messages.push(self.tf.message(Sequence::Next, ns, vec![view])?);
            if k == 0 {
                messages.push(Message::next(self.ascent, ns, to_json(&whole)?));
            }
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
                allowable_tension_kgf: allowable_kgf,
                middle_attached: step.middle_attached,
                class: class.name().into(),
                steps: ascent.steps.len() as u64,
            };
            messages.push(Message::next(self.state, ns, to_json(&message)?));
            messages.push(Message::next(self.progress, ns, progress_json(&profile_time, k, &shown_kgf)));
        }
        if ascent.steps.is_empty() {
            messages.push(self.tf.message(Sequence::Next, start, vec![])?);
            messages.push(Message::next(self.ascent, start, to_json(&whole)?));
        }
        // The last step's frames once more just before the next profile: a viewer that preloads
        // `/tf` interpolates between two transforms, and would otherwise move the camera through
        // the hours between this ascent's top and the next one's first step.
        let next = self.times.iter().find(|t| **t > time).map(|t| unix_ns(*t));
        if let (Some(next), Some(&last)) = (next, times.last()) {
            if next > last + 1_000_000 {
                let hold = next - 1_000_000;
                let (east, north, up) = ascent.steps.last().map_or((0.0, 0.0, 0.0), |step| {
                    let (e, n) = step.solution.as_ref().map_or((0.0, 0.0), |s| (s.top_offset_m.x, s.top_offset_m.y));
                    (e, n, step.top_altitude_m - self.ground_altitude_m)
                });
                let view = frame(SITE_FRAME, ASCENT_VIEW_FRAME, [0.5 * east, 0.5 * north, 0.5 * up], hold);
                messages.push(self.tf.message(Sequence::Next, hold, vec![view])?);
            }
        }
        self.sink.send(messages)
    }

    /// Writes the summary, indexes and footer (unless the screen's finish hook did) and hands back
    /// the writer; the file is complete after this.
    pub fn finish(self) -> Result<W, McapLogError> {
        self.sink.finish()
    }
}

impl<W: Write + Seek + Send + 'static> Observer<LaunchScreen> for LaunchLog<W> {
    /// The scene draws every step's tether.
    fn wants_detail(&self) -> bool {
        true
    }

    /// Keeps the series' valid times: each ascent's log time ends before the next profile's.
    fn start(&mut self, series: &WindSeries) -> Result<(), ObserverError> {
        self.times = series.instants().iter().map(|i| i.time).collect();
        self.first = self.times.first().copied();
        Ok(())
    }

    fn record(&mut self, launch: &ScreenedLaunch) -> Result<(), ObserverError> {
        Ok(self.write_ascent(launch)?)
    }

    /// Writes the summary, indexes and footer, whether the screen completed or failed: every
    /// delivered ascent stays readable. [`LaunchLog::finish`] after this only hands back the writer.
    fn finish(&mut self, _launches: Option<&[ScreenedLaunch]>) -> Result<(), ObserverError> {
        Ok(self.sink.close()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_progress_json_is_the_messages_and_marks_the_step() {
        let shown: Vec<String> = ["4918.2", "4920.0", "5\"1"].iter().map(|s| s.to_string()).collect();
        for k in 0..3 {
            let message = LaunchProgressMessage {
                profile_time: "2019-07-10T00:00:00Z".into(),
                step: k as u64 + 1,
                max_tension_so_far_kgf: (0..3).map(|j| if j <= k { shown[j].clone() } else { "NaN".into() }).collect(),
            };
            assert_eq!(progress_json("2019-07-10T00:00:00Z", k, &shown), to_json(&message).unwrap());
        }
        let json = String::from_utf8(progress_json("T", 0, &shown)).unwrap();
        assert_eq!(json, r#"{"profile_time":"T","step":1,"max_tension_so_far_kgf":["4918.2","NaN","NaN"]}"#);
    }
}
