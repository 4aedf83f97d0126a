//! How a log shows its run's [`Event`]s: each as a `foxglove.Log` on `/events` (for the Log panel
//! during playback), and the list of every event so far on `/events/list` (JSON, for a Table panel),
//! so that the list is whole at any seek.
//!
//! A viewer's Log panel shows only the messages it has played through: after a seek it holds the
//! latest one. `/events/list` is written at the first instant (an empty list) and at every
//! instant with a new event, and a viewer shows the latest list at or before the time it is at
//! (Lichtblick reads the last message of each topic before a seek point): every event up to there,
//! oldest first. A long run keeps the newest [`EVENT_LIST_ROWS`] in the list, and `count` says
//! how many there were in all.
//!
//! The events are decided by [`crate::mission::events::EventDetector`]; this module only formats
//! them: "`TIME`: what happened", with the log's own time (an RFC 3339 valid time, or a
//! simulation time).

use super::draw::event_log;
use super::json::to_json;
use super::sink::{encode, Channel, McapLogError, Message};
use crate::mission::events::{Event, EventLevel};
use schemars::JsonSchema;
use serde::Serialize;
use std::collections::VecDeque;

/// Rows `/events/list` holds at most: the newest, so that a decade's list stays a few tens of kB.
pub const EVENT_LIST_ROWS: usize = 200;

/// One row of `/events/list`.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct EventRowMessage {
    /// When, in the log's time (RFC 3339 UTC, or `t = 12.3 s` of simulation time).
    pub time: String,
    /// `error`, `warning` or `info`.
    pub level: String,
    /// What happened.
    pub event: String,
}

/// `/events/list`: every event of the run so far (the newest [`EVENT_LIST_ROWS`]).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct EventListMessage {
    /// Events so far.
    pub count: u64,
    /// The events, oldest first.
    pub events: Vec<EventRowMessage>,
}

/// The two events channels of a log and the list so far.
#[derive(Debug)]
pub(crate) struct EventLog {
    log: Channel,
    list: Channel,
    rows: VecDeque<EventRowMessage>,
    count: u64,
    written: bool,
}

impl EventLog {
    /// The events of a log on its `log` (`foxglove.Log`) and `list` (JSON) channels.
    pub(crate) fn new(log: Channel, list: Channel) -> Self {
        Self { log, list, rows: VecDeque::new(), count: 0, written: false }
    }

    /// The messages of one instant at `ns` whose time reads `time`: a Log message per note (the
    /// log's own lines, such as a run's description) and per event, then the list if it changed
    /// (or was never written).
    pub(crate) fn messages(
        &mut self,
        time: &str,
        ns: u64,
        notes: &[String],
        events: &[Event],
    ) -> Result<Vec<Message>, McapLogError> {
        let lines = notes
            .iter()
            .map(|n| (EventLevel::Info, n.clone()))
            .chain(events.iter().map(|e| (e.level(), e.to_string())));
        let mut out = Vec::new();
        for (level, text) in lines {
            out.push(Message::next(self.log, ns, encode(&event_log(level, format!("{time}: {text}"), ns))?));
            self.rows.push_back(EventRowMessage { time: time.into(), level: level.name().into(), event: text });
            self.count += 1;
            if self.rows.len() > EVENT_LIST_ROWS {
                self.rows.pop_front();
            }
        }
        if !out.is_empty() || !self.written {
            let list = EventListMessage { count: self.count, events: self.rows.iter().cloned().collect() };
            out.push(Message::next(self.list, ns, to_json(&list)?));
            self.written = true;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::sink::SinkBuilder;
    use foxglove::messages::Log;
    use std::collections::BTreeMap;
    use std::io::Cursor;

    /// An event log on the channels of a file in memory.
    fn event_log() -> EventLog {
        let mut file = SinkBuilder::new(Cursor::new(Vec::new()), BTreeMap::new()).unwrap();
        let log = file.protobuf_channel::<Log>("/events").unwrap();
        let list = file.json_channel::<EventListMessage>("/events/list", "L").unwrap();
        EventLog::new(log, list)
    }

    #[test]
    fn the_list_holds_every_event_so_far_and_is_written_only_when_it_changes() {
        let mut events = event_log();
        let low = Event::GroundAngleLow { theta_deg: 21.34, warning_deg: 28.7 };
        let back = Event::GroundAngleRecovers { theta_deg: 30.0, warning_deg: 28.7, lowest_deg: 21.34 };
        let first = events.messages("T0", 0, &[], &[]).unwrap();
        assert_eq!(first.len(), 1, "an empty list at the start");
        assert!(events.messages("T1", 1, &[], &[]).unwrap().is_empty(), "nothing new, nothing written");
        let second = events.messages("T2", 2, &["a note".into()], &[low]).unwrap();
        assert_eq!(second.len(), 3, "two Log messages and the list");
        let third = events.messages("T3", 3, &[], &[back]).unwrap();
        let list: serde_json::Value = serde_json::from_slice(&third.last().unwrap().data).unwrap();
        assert_eq!(list["count"], 3);
        let rows = list["events"].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[0]["event"], "a note");
        assert_eq!(rows[1]["level"], "warning");
        assert_eq!(rows[1]["time"], "T2");
        assert_eq!(rows[1]["event"], "θ(h_gnd) 21.3° under the warning 28.7°");
        assert_eq!(rows[2]["level"], "info");
        let text = <Log as foxglove::Decode>::decode(&third[0].data[..]).unwrap().message;
        assert_eq!(text, "T3: θ(h_gnd) 30.0° at or above the warning 28.7° again (lowest 21.3°)");
    }

    #[test]
    fn a_long_run_keeps_the_newest_rows_and_counts_them_all() {
        let mut events = event_log();
        let mut last = vec![];
        for k in 0..EVENT_LIST_ROWS + 5 {
            last = events.messages(&format!("T{k}"), k as u64, &[format!("note {k}")], &[]).unwrap();
        }
        let list: serde_json::Value = serde_json::from_slice(&last.last().unwrap().data).unwrap();
        assert_eq!(list["count"], EVENT_LIST_ROWS as u64 + 5);
        let rows = list["events"].as_array().unwrap();
        assert_eq!(rows.len(), EVENT_LIST_ROWS);
        assert_eq!(rows[0]["event"], "note 5");
        assert_eq!(rows[EVENT_LIST_ROWS - 1]["event"], format!("note {}", EVENT_LIST_ROWS + 4));
    }
}
