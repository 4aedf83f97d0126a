//! The one MCAP sink every log writes through: the file's header and provenance metadata, its
//! schemas and channels, the sequence numbers, the `/tf` channel, a writer thread, and the finish.
//!
//! What to log is kept apart from where it goes (rerun's `LogSink`): each kind of run (replay,
//! launch, motion, ensemble) has a mapper in this folder that turns its records into
//! [`Message`]s, and hands them to an [`McapSink`] in time order. The sink writes them on a thread
//! of its own (`mcap-writer`: the MCAP writer and its zstd level-1 compression, on zstd's own
//! workers), so that the run goes on while the last messages are compressed; at most one batch
//! waits for it, so memory stays bounded. The file is complete once that thread has been joined
//! — by [`McapSink::close`] (a run's finish hook, also after a stop or an error: every message
//! handed over stays readable), by [`McapSink::finish`], or by a drop. Chunks are zstd-compressed
//! and the summary and indexes are written, so the viewers seek at once.
//!
//! Log time = publish time for every message. A message's sequence number is either its own (an
//! instant's index) or the next of its channel, counted by the sink from 0.

use super::draw::{frame, SITE_FRAME, WORLD_FRAME};
use chrono::{DateTime, Utc};
use foxglove::messages::{FrameTransform, FrameTransforms, Timestamp};
use foxglove::Encode;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use schemars::JsonSchema;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;
use thiserror::Error;

/// An MCAP file that cannot be written.
#[derive(Debug, Error)]
pub enum McapLogError {
    /// The MCAP writer's error.
    #[error("MCAP")]
    Mcap(#[from] mcap::McapError),
    /// Encoding a message.
    #[error("encoding a message: {0}")]
    Encode(String),
    /// The writer thread stopped without an MCAP error of its own.
    #[error("the MCAP writer thread: {0}")]
    WriterThread(String),
    /// A motion log's frame rate that is not a positive number.
    #[error("frame rate {rate_hz} Hz must be > 0")]
    FrameRate {
        /// The rate asked for, Hz.
        rate_hz: f64,
    },
}

impl From<serde_json::Error> for McapLogError {
    fn from(e: serde_json::Error) -> Self {
        Self::Encode(e.to_string())
    }
}

/// A channel of the file (its MCAP id).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel(u16);

/// A message's sequence number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sequence {
    /// Its own (an instant's index).
    Given(u32),
    /// The next of its channel, counted by the sink from 0.
    Next,
}

/// One message for the sink: its channel, sequence, log time (Unix ns; also the publish time) and
/// encoded data.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// The channel.
    pub channel: Channel,
    /// Its sequence number.
    pub sequence: Sequence,
    /// Log time = publish time, ns since the Unix epoch.
    pub log_time_ns: u64,
    /// The encoded message.
    pub data: Vec<u8>,
}

impl Message {
    /// A message numbered by its channel.
    pub fn next(channel: Channel, log_time_ns: u64, data: Vec<u8>) -> Self {
        Self { channel, sequence: Sequence::Next, log_time_ns, data }
    }

    /// A message with its own sequence number.
    pub fn given(channel: Channel, sequence: u32, log_time_ns: u64, data: Vec<u8>) -> Self {
        Self { channel, sequence: Sequence::Given(sequence), log_time_ns, data }
    }
}

/// The `/tf` channel and the site it places: `world` (ENU, z from mean sea level) → `site`
/// (ENU at the winch, z up from the ground), the frame every scene is drawn in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tf {
    channel: Channel,
    ground_altitude_m: f64,
}

impl Tf {
    /// The `/tf` message at `ns`: world → site, then `more` transforms.
    pub fn message(&self, sequence: Sequence, ns: u64, more: Vec<FrameTransform>) -> Result<Message, McapLogError> {
        let mut transforms = vec![frame(WORLD_FRAME, SITE_FRAME, [0.0, 0.0, self.ground_altitude_m], ns)];
        transforms.extend(more);
        let data = encode(&FrameTransforms { transforms })?;
        Ok(Message { channel: self.channel, sequence, log_time_ns: ns, data })
    }
}

/// A new file being set up: header and metadata written, channels being added. [`Self::start`]
/// hands it to its writer thread.
pub struct SinkBuilder<W: Write + Seek> {
    writer: Writer<W>,
}

impl<W: Write + Seek + Send + 'static> SinkBuilder<W> {
    /// Starts a file with zstd chunks, summary and indexes, and one metadata record: `metadata`
    /// and the program.
    pub fn new(writer: W, mut metadata: BTreeMap<String, String>) -> Result<Self, McapLogError> {
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(1)
            .profile("")
            .library(format!("stratotether {}", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(writer)?;
        metadata.insert("program".into(), format!("stratotether {}", env!("CARGO_PKG_VERSION")));
        writer.write_metadata(&Metadata { name: "stratotether".into(), metadata })?;
        Ok(Self { writer })
    }

    /// A JSON channel on `topic` whose schema is [`super::json::viewer_schema`] of `T`.
    pub fn json_channel<T: JsonSchema>(&mut self, topic: &str, schema_name: &str) -> Result<Channel, McapLogError> {
        let schema =
            serde_json::to_vec(&super::json::viewer_schema::<T>()).map_err(|e| McapLogError::Encode(e.to_string()))?;
        let id = self.writer.add_schema(schema_name, "jsonschema", &schema)?;
        Ok(Channel(self.writer.add_channel(id, topic, "json", &BTreeMap::new())?))
    }

    /// A protobuf channel on `topic` for the Foxglove message `T`.
    pub fn protobuf_channel<T: Encode>(&mut self, topic: &str) -> Result<Channel, McapLogError> {
        let schema = T::get_schema().ok_or_else(|| McapLogError::Encode(format!("no schema for {topic}")))?;
        let id = self.writer.add_schema(&schema.name, &schema.encoding, &schema.data)?;
        Ok(Channel(self.writer.add_channel(id, topic, "protobuf", &BTreeMap::new())?))
    }

    /// The `/tf` channel, for a site whose winch is at `ground_altitude_m` above mean sea level.
    pub fn tf(&mut self, ground_altitude_m: f64) -> Result<Tf, McapLogError> {
        Ok(Tf { channel: self.protobuf_channel::<FrameTransforms>("/tf")?, ground_altitude_m })
    }

    /// Hands the file to its writer thread.
    pub fn start(self) -> Result<McapSink<W>, McapLogError> {
        // One batch may wait while the writer writes the one before: memory stays bounded.
        let (batches, receive) = sync_channel::<Vec<Outgoing>>(1);
        let writer = self.writer;
        let thread = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || write_batches(writer, receive))
            .map_err(mcap::McapError::Io)?;
        Ok(McapSink { thread: Thread::Running { batches, thread }, next: Vec::new(), messages: 0 })
    }
}

/// The MCAP sink: takes messages in time order, numbers them and writes them on its thread.
pub struct McapSink<W: Write + Seek + Send + 'static> {
    thread: Thread<W>,
    /// The next sequence number of each channel (by its id).
    next: Vec<u32>,
    messages: u64,
}

/// Where the writer is.
enum Thread<W: Write + Seek> {
    /// On its thread, taking batches of messages in order.
    Running { batches: SyncSender<Vec<Outgoing>>, thread: JoinHandle<Result<Writer<W>, McapLogError>> },
    /// Back from its thread with the file complete.
    Finished(Box<Writer<W>>),
    /// Its thread failed (the error was reported once), or the writer was handed back.
    Gone,
}

/// One numbered message for the writer thread.
struct Outgoing {
    channel: u16,
    sequence: u32,
    ns: u64,
    data: Vec<u8>,
}

impl<W: Write + Seek + Send + 'static> McapSink<W> {
    /// Hands `messages` (in the order they are to be written) to the writer thread, numbering
    /// those without a sequence of their own; if the thread has stopped, joins it and returns
    /// its error.
    pub fn send(&mut self, messages: Vec<Message>) -> Result<(), McapLogError> {
        let mut batch = Vec::with_capacity(messages.len());
        for m in messages {
            let channel = m.channel.0;
            let sequence = match m.sequence {
                Sequence::Given(s) => s,
                Sequence::Next => {
                    let k = usize::from(channel);
                    if self.next.len() <= k {
                        self.next.resize(k + 1, 0);
                    }
                    self.next[k] += 1;
                    self.next[k] - 1
                }
            };
            batch.push(Outgoing { channel, sequence, ns: m.log_time_ns, data: m.data });
        }
        let count = batch.len() as u64;
        let Thread::Running { batches, .. } = &self.thread else {
            return Err(McapLogError::WriterThread("the log was already finished".into()));
        };
        if batches.send(batch).is_err() {
            // The thread ended early: only an error ends it before the sender is dropped.
            return self.close().and(Err(McapLogError::WriterThread("it ended early".into())));
        }
        self.messages += count;
        Ok(())
    }

    /// Messages handed over so far; once [`Self::close`] has returned without an error, every
    /// one of them is in the file.
    pub fn messages(&self) -> u64 {
        self.messages
    }

    /// Closes the writer thread's queue and waits for it to write every batch, the summary, the
    /// indexes and the footer; the first call returns its error, if any, later calls nothing.
    pub fn close(&mut self) -> Result<(), McapLogError> {
        if !matches!(self.thread, Thread::Running { .. }) {
            return Ok(());
        }
        let Thread::Running { batches, thread } = std::mem::replace(&mut self.thread, Thread::Gone) else {
            return Ok(());
        };
        drop(batches);
        let writer = thread.join().map_err(|_| McapLogError::WriterThread("it panicked".into()))??;
        self.thread = Thread::Finished(Box::new(writer));
        Ok(())
    }

    /// Completes the file (unless [`Self::close`] did) and hands back the writer.
    pub fn finish(mut self) -> Result<W, McapLogError> {
        self.close()?;
        match std::mem::replace(&mut self.thread, Thread::Gone) {
            Thread::Finished(writer) => Ok((*writer).into_inner()),
            _ => Err(McapLogError::WriterThread("it failed before (the error was reported then)".into())),
        }
    }
}

impl<W: Write + Seek + Send + 'static> Drop for McapSink<W> {
    /// Joins the writer thread, which completes the file: no thread outlives the sink.
    fn drop(&mut self) {
        let _ = self.close();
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
            let header =
                MessageHeader { channel_id: m.channel, sequence: m.sequence, log_time: m.ns, publish_time: m.ns };
            writer.write_to_known_channel(&header, &m.data)?;
        }
    }
    writer.flush()?;
    writer.finish()?;
    Ok(writer)
}

/// Encodes a Foxglove message as protobuf.
pub fn encode(message: &impl Encode) -> Result<Vec<u8>, McapLogError> {
    encode_into(Vec::new(), message)
}

/// Encodes a Foxglove message as protobuf into `buffer` (given a capacity by its caller: asking
/// the message its length would walk it twice).
pub(crate) fn encode_into(mut buffer: Vec<u8>, message: &impl Encode) -> Result<Vec<u8>, McapLogError> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::Log;
    use std::io::Cursor;

    #[test]
    fn the_sink_numbers_each_channel_keeps_given_numbers_and_writes_a_readable_file() {
        let metadata = BTreeMap::from([("scenario".to_string(), "t".to_string())]);
        let mut file = SinkBuilder::new(Cursor::new(Vec::new()), metadata).unwrap();
        let state = file.json_channel::<Sample>("/state", "S").unwrap();
        let tf = file.tf(1_000.0).unwrap();
        let events = file.protobuf_channel::<Log>("/events").unwrap();
        let mut sink = file.start().unwrap();
        for k in 0..3u32 {
            let ns = 1_000 + u64::from(k);
            let mut batch = vec![Message::given(state, 10 + k, ns, b"{}".to_vec())];
            batch.push(tf.message(Sequence::Next, ns, vec![]).unwrap());
            batch.extend((0..k).map(|_| Message::next(events, ns, Vec::new())));
            sink.send(batch).unwrap();
        }
        assert_eq!(sink.messages(), 3 + 3 + 3);
        sink.close().unwrap();
        assert!(sink.send(vec![]).is_err(), "a closed sink takes nothing more");
        let bytes = sink.finish().unwrap().into_inner();
        let mut seen: BTreeMap<String, Vec<(u32, u64)>> = BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            seen.entry(m.channel.topic.clone()).or_default().push((m.sequence, m.log_time));
            assert_eq!(m.log_time, m.publish_time);
        }
        assert_eq!(seen["/state"], [(10, 1_000), (11, 1_001), (12, 1_002)]);
        assert_eq!(seen["/tf"], [(0, 1_000), (1, 1_001), (2, 1_002)]);
        assert_eq!(seen["/events"], [(0, 1_001), (1, 1_002), (2, 1_002)]);
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert!(summary.chunk_indexes.iter().all(|c| c.compression == "zstd"));
        let tf_data = mcap::MessageStream::new(&bytes).unwrap().map(Result::unwrap).find(|m| m.channel.topic == "/tf");
        let transforms = <FrameTransforms as foxglove::Decode>::decode(&tf_data.unwrap().data[..]).unwrap();
        let site = &transforms.transforms[0];
        assert_eq!((site.parent_frame_id.as_str(), site.child_frame_id.as_str()), ("world", "site"));
        assert_eq!(site.translation.unwrap().z, 1_000.0);
    }

    /// A JSON message type for the test's channel.
    #[derive(serde::Serialize, JsonSchema)]
    struct Sample {
        a: f64,
    }

    /// A file that takes `room` bytes, then fails as a full disk does.
    struct Full {
        room: usize,
        at: u64,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if buf.len() > self.room {
                return Err(std::io::Error::other("no space left"));
            }
            self.room -= buf.len();
            self.at += buf.len() as u64;
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Full {
        fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
            match pos {
                std::io::SeekFrom::Current(0) => Ok(self.at),
                _ => Err(std::io::Error::other("not seekable")),
            }
        }
    }

    #[test]
    fn a_full_disk_under_the_writer_thread_is_an_error_not_a_hang() {
        let mut file = SinkBuilder::new(Full { room: 50_000, at: 0 }, BTreeMap::new()).unwrap();
        let channel = file.json_channel::<Sample>("/state", "S").unwrap();
        let mut sink = file.start().unwrap();
        // Incompressible data, so that the chunks fill the disk.
        let mut x = 1u64;
        let mut noise = || {
            (0..100_000)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    x as u8
                })
                .collect::<Vec<u8>>()
        };
        let failed = (0..100).find_map(|k| sink.send(vec![Message::next(channel, k, noise())]).err());
        let error = failed.or_else(|| sink.close().err()).expect("the full disk is reported");
        assert!(matches!(error, McapLogError::Mcap(_)), "{error}");
    }
}
