//! Reading a run recording back: metadata, attachments and the messages of the topics asked for
//! ([`Topics`]: all of them by default) typed back into their structs. A complete file is checked against its summary; a `.partial` or cut-off file gives
//! every message of its complete chunks and says where and why it stopped, instead of failing.
//!
//! Each chunk's CRC is checked before any of its messages is taken, so a chunk cut short or
//! damaged contributes nothing: what is read is exactly what was written.
//!
//! Messages are decoded as the file's recording format wrote them (its `recording` record's
//! `format_version`, written before any message): format 3 with today's types, formats 1 and 2
//! through [`super::legacy`]. A format newer than this code's is refused, not guessed at.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::legacy;
use super::messages::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanFrameMsg, DiagnosticsMsg, EventMsg,
    OilTemperatureMsg, RecordMessage, SensorSample, Topic,
};
use super::metadata::{
    FORMAT_VERSION, MetadataError, MetadataRecord, RECORDING, RECORDING_END, RecordingEnd,
    RunMetadata,
};
use super::writer::AttachmentFile;

/// A message with its MCAP `log_time` (ns since the Unix epoch).
#[derive(Debug, Clone, PartialEq)]
pub struct Stamped<M> {
    /// The message's MCAP `log_time`, ns since the Unix epoch.
    pub log_time_ns: u64,
    /// The message.
    pub msg: M,
}

/// Lets code that reads messages take them stamped (from a recording) or bare (as a run
/// acquires them), e.g. `series::samples_series`.
impl<M> std::borrow::Borrow<M> for Stamped<M> {
    fn borrow(&self) -> &M {
        &self.msg
    }
}

/// Which topics a read decodes. Messages on the others are counted, not decoded (a complete file is
/// still checked against its summary): the report, which needs only `/sensors`, skips decoding the
/// ~55 k raw frames of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topics(u8);

impl Topics {
    /// Every topic.
    pub const ALL: Topics = Topics((1 << Topic::ALL.len()) - 1);

    /// Just these topics.
    pub fn only(topics: &[Topic]) -> Self {
        Topics(topics.iter().fold(0, |bits, t| bits | 1 << t.index()))
    }

    /// The read decodes `topic`.
    pub fn contains(self, topic: Topic) -> bool {
        self.0 & (1 << topic.index()) != 0
    }
}

impl Default for Topics {
    fn default() -> Self {
        Topics::ALL
    }
}

/// How far a file could be read.
#[derive(Debug, Clone, PartialEq)]
pub enum ReadEnd {
    /// The whole file, summary included, and the message counts match the summary's.
    Complete,
    /// The file stops early (a crash, a cut copy, a `.partial` still being written) or is damaged
    /// from some point on: everything before that point was read.
    Truncated {
        /// Messages read before the stop.
        messages_read: u64,
        /// `log_time` of the last message read.
        last_log_time_ns: Option<u64>,
        /// What the MCAP reader found, e.g. "MCAP file ended in the middle of a record".
        reason: String,
    },
}

/// `complete`, or `cut short after 28044 messages (last log time 1700000003999300000 ns): why`.
impl std::fmt::Display for ReadEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadEnd::Complete => f.write_str("complete"),
            ReadEnd::Truncated {
                messages_read,
                last_log_time_ns,
                reason,
            } => {
                write!(f, "cut short after {messages_read} messages")?;
                if let Some(t) = last_log_time_ns {
                    write!(f, " (last log time {t} ns)")?;
                }
                write!(f, ": {reason}")
            }
        }
    }
}

/// A run recording, read into memory.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The file read.
    pub path: PathBuf,
    /// The run's metadata, parsed.
    pub metadata: RunMetadata,
    /// Every metadata record as written, by name.
    pub raw_metadata: BTreeMap<String, MetadataRecord>,
    /// Totals written by `finish`; `None` when the writer never finished.
    pub recording_end: Option<RecordingEnd>,
    /// The files attached to the recording (rig config, DBC, suspension file, ...), in file order.
    pub attachments: Vec<AttachmentFile>,
    /// `/can/frames`, in file order.
    pub frames: Vec<Stamped<CanFrameMsg>>,
    /// `/sensors`, in file order.
    pub sensors: Vec<Stamped<SensorSample>>,
    /// `/actuator/command`, in file order.
    pub commands: Vec<Stamped<ActuatorCommandMsg>>,
    /// `/actuator/status`, in file order.
    pub statuses: Vec<Stamped<ActuatorStatusMsg>>,
    /// `/events`, in file order.
    pub events: Vec<Stamped<EventMsg>>,
    /// `/diagnostics`, in file order.
    pub diagnostics: Vec<Stamped<DiagnosticsMsg>>,
    /// `/oil_temperature`, in file order; empty for a bench without the sensor and for files
    /// written before the channel existed.
    pub oil_temperatures: Vec<Stamped<OilTemperatureMsg>>,
    /// Message counts on topics this version does not know.
    pub other_topics: BTreeMap<String, u64>,
    /// Message counts on topics the read was not asked to decode (their vectors stay empty).
    pub not_decoded: BTreeMap<&'static str, u64>,
    /// How far the file could be read.
    pub end: ReadEnd,
}

/// Why a recording could not be read at all. Each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file cannot be read.
    #[error("{path}: cannot read the file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file does not start with the MCAP magic.
    #[error("{path}: not an MCAP file ({len} bytes, no MCAP magic at the start)")]
    NotMcap {
        /// The file.
        path: PathBuf,
        /// The file's length, bytes.
        len: usize,
    },
    /// The file stops before all its run metadata was written.
    #[error("{path}: the file stops before its run metadata, nothing to recover ({reason})")]
    NoMetadata {
        /// The file.
        path: PathBuf,
        /// Where and why the read stopped.
        reason: String,
    },
    /// A metadata record is missing or malformed (in a file that did not stop early).
    #[error("{path}: {source}")]
    Metadata {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        source: MetadataError,
    },
    /// A channel of ours is not JSON with a JSON Schema.
    #[error(
        "{path}: channel `{topic}` has schema encoding `{schema_encoding}` and message encoding \
         `{message_encoding}`, expected `jsonschema` and `json`"
    )]
    BadChannel {
        /// The file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// The schema's encoding as written.
        schema_encoding: String,
        /// The channel's message encoding as written.
        message_encoding: String,
    },
    /// The file's recording format is missing, malformed, or newer than this code reads.
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, e.g. "recording format 4 is newer than this rigd reads (1 to 3)".
        reason: String,
    },
    /// A message names a channel the file never defined.
    #[error(
        "{path}: message {sequence} refers to channel {channel_id}, which the file never defined"
    )]
    UnknownChannel {
        /// The file.
        path: PathBuf,
        /// The channel id the message gives.
        channel_id: u16,
        /// The message's MCAP sequence number.
        sequence: u32,
    },
    /// A message of ours does not decode as its type.
    #[error("{path}: {topic} message {index} (log time {log_time_ns} ns) is not valid: {reason}")]
    BadMessage {
        /// The file.
        path: PathBuf,
        /// The message's topic.
        topic: &'static str,
        /// The message's index on its topic, 0-based.
        index: u64,
        /// The message's `log_time`, ns since the Unix epoch.
        log_time_ns: u64,
        /// The decoder's message.
        reason: String,
    },
    /// A complete file's message count on a topic differs from its summary's.
    #[error("{path}: topic `{topic}` has {read} messages but the summary says {summary}")]
    CountMismatch {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// Messages read on it.
        read: u64,
        /// Messages the summary says it has.
        summary: u64,
    },
}

struct ChannelInfo {
    topic: String,
    known: Option<Topic>,
}

impl Recording {
    /// Reads the file at `path`: a finished `.mcap`, or a `.partial` a crash left.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, ReadError> {
        let path = path.as_ref();
        let max_bytes = rig_core::input_file::RECORDING_MAX_BYTES;
        let bytes =
            rig_core::input_file::read(path, max_bytes).map_err(|source| ReadError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Self::from_bytes(&bytes, path)
    }

    /// Reads a recording held in memory; `path` is only used in messages.
    pub fn from_bytes(bytes: &[u8], path: impl AsRef<Path>) -> Result<Self, ReadError> {
        Self::from_bytes_topics(bytes, path, Topics::ALL)
    }

    /// Reads a recording held in memory, decoding only the messages of `topics`.
    pub fn from_bytes_topics(
        bytes: &[u8],
        path: impl AsRef<Path>,
        topics: Topics,
    ) -> Result<Self, ReadError> {
        let path = path.as_ref().to_path_buf();
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(ReadError::NotMcap {
                path,
                len: bytes.len(),
            });
        }
        let mut scan = Scan::new(path, topics);
        let stop_reason = scan_records(bytes, |record| scan.visit(record))?;
        scan.finish(stop_reason)
    }

    /// True when the whole file was read and matches its summary.
    pub fn is_complete(&self) -> bool {
        self.end == ReadEnd::Complete
    }

    /// The attachment with this name.
    pub fn attachment(&self, name: &str) -> Option<&AttachmentFile> {
        self.attachments.iter().find(|a| a.name == name)
    }

    /// Messages read on a topic.
    pub fn count(&self, topic: Topic) -> usize {
        match topic {
            Topic::CanFrames => self.frames.len(),
            Topic::Sensors => self.sensors.len(),
            Topic::ActuatorCommand => self.commands.len(),
            Topic::ActuatorStatus => self.statuses.len(),
            Topic::Events => self.events.len(),
            Topic::Diagnostics => self.diagnostics.len(),
            Topic::OilTemperature => self.oil_temperatures.len(),
        }
    }
}

/// What has been read so far, record by record.
struct Scan {
    path: PathBuf,
    schema_encodings: HashMap<u16, String>,
    channels: HashMap<u16, ChannelInfo>,
    raw_metadata: BTreeMap<String, MetadataRecord>,
    attachments: Vec<AttachmentFile>,
    statistics: Option<mcap::records::Statistics>,
    footer_seen: bool,
    messages_read: u64,
    last_log_time_ns: Option<u64>,
    /// The `recording` record's `format_version`, once read.
    format: Option<u32>,
    messages: Messages,
}

impl Scan {
    fn new(path: PathBuf, topics: Topics) -> Self {
        Self {
            path,
            schema_encodings: HashMap::new(),
            channels: HashMap::new(),
            raw_metadata: BTreeMap::new(),
            attachments: Vec::new(),
            statistics: None,
            footer_seen: false,
            messages_read: 0,
            last_log_time_ns: None,
            format: None,
            messages: Messages {
                topics,
                ..Messages::default()
            },
        }
    }

    fn visit(&mut self, record: Record<'_>) -> Result<(), ReadError> {
        match record {
            Record::Schema { header, .. } => {
                self.schema_encodings.insert(header.id, header.encoding);
            }
            Record::Channel(ch) => {
                let known = Topic::from_name(&ch.topic);
                if known.is_some() {
                    let schema_encoding = self
                        .schema_encodings
                        .get(&ch.schema_id)
                        .cloned()
                        .unwrap_or_default();
                    if schema_encoding != "jsonschema" || ch.message_encoding != "json" {
                        return Err(ReadError::BadChannel {
                            path: self.path.clone(),
                            topic: ch.topic,
                            schema_encoding,
                            message_encoding: ch.message_encoding,
                        });
                    }
                }
                let info = ChannelInfo {
                    topic: ch.topic,
                    known,
                };
                self.channels.insert(ch.id, info);
            }
            Record::Message { header, data } => {
                let Some(channel) = self.channels.get(&header.channel_id) else {
                    return Err(ReadError::UnknownChannel {
                        path: self.path.clone(),
                        channel_id: header.channel_id,
                        sequence: header.sequence,
                    });
                };
                match channel.known {
                    Some(topic) => {
                        let Some(format) = self.format else {
                            return Err(ReadError::Format {
                                path: self.path.clone(),
                                reason: format!(
                                    "message {} on {} comes before the `{RECORDING}` record that \
                                     gives the recording format",
                                    header.sequence, channel.topic
                                ),
                            });
                        };
                        self.messages
                            .push(topic, format, header.log_time, &data)
                            .map_err(|(index, reason)| ReadError::BadMessage {
                                path: self.path.clone(),
                                topic: topic.name(),
                                index,
                                log_time_ns: header.log_time,
                                reason,
                            })?
                    }
                    None => {
                        *self
                            .messages
                            .other
                            .entry(channel.topic.clone())
                            .or_default() += 1
                    }
                }
                self.messages_read += 1;
                self.last_log_time_ns = Some(header.log_time);
            }
            Record::Metadata(m) => {
                if m.name == RECORDING {
                    self.format =
                        Some(
                            format_version(&m.metadata).map_err(|reason| ReadError::Format {
                                path: self.path.clone(),
                                reason,
                            })?,
                        );
                }
                self.raw_metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, data, .. } => self.attachments.push(AttachmentFile {
                name: header.name,
                media_type: header.media_type,
                data: data.into_owned(),
            }),
            Record::Statistics(s) => self.statistics = Some(s),
            Record::Footer(_) => self.footer_seen = true,
            _ => {}
        }
        Ok(())
    }

    /// The recording, given why the scan stopped early (if it did).
    fn finish(self, mut stop_reason: Option<String>) -> Result<Recording, ReadError> {
        let path = self.path;
        if stop_reason.is_none() && !self.footer_seen {
            stop_reason = Some("the file ends without its footer".to_string());
        }
        let metadata = match RunMetadata::from_records(&self.raw_metadata) {
            Ok(m) => m,
            Err(MetadataError::MissingRecord { .. }) if stop_reason.is_some() => {
                return Err(ReadError::NoMetadata {
                    path,
                    reason: stop_reason.unwrap_or_default(),
                });
            }
            Err(source) => return Err(ReadError::Metadata { path, source }),
        };
        let recording_end = self
            .raw_metadata
            .get(RECORDING_END)
            .map(RecordingEnd::from_record)
            .transpose()
            .map_err(|source| ReadError::Metadata {
                path: path.clone(),
                source,
            })?;
        let end = match stop_reason {
            Some(reason) => ReadEnd::Truncated {
                messages_read: self.messages_read,
                last_log_time_ns: self.last_log_time_ns,
                reason,
            },
            None => {
                let counts = self.statistics.map(|s| s.channel_message_counts);
                for (id, &summary) in counts.iter().flatten() {
                    let Some(channel) = self.channels.get(id) else {
                        continue;
                    };
                    let read = self.messages.count(channel);
                    if read != summary {
                        return Err(ReadError::CountMismatch {
                            path,
                            topic: channel.topic.clone(),
                            read,
                            summary,
                        });
                    }
                }
                ReadEnd::Complete
            }
        };
        let m = self.messages;
        Ok(Recording {
            path,
            metadata,
            raw_metadata: self.raw_metadata,
            recording_end,
            attachments: self.attachments,
            frames: m.frames,
            sensors: m.sensors,
            commands: m.commands,
            statuses: m.statuses,
            events: m.events,
            diagnostics: m.diagnostics,
            oil_temperatures: m.oil_temperatures,
            other_topics: m.other,
            not_decoded: m.not_decoded,
            end,
        })
    }
}

/// The recording format a `recording` record gives, if this code reads it.
fn format_version(record: &MetadataRecord) -> Result<u32, String> {
    let text = record
        .get("format_version")
        .ok_or_else(|| format!("the `{RECORDING}` record has no format_version"))?;
    match text.parse::<u32>() {
        Ok(v @ 1..=FORMAT_VERSION) => Ok(v),
        Ok(v) if v > FORMAT_VERSION => Err(format!(
            "recording format {v} is newer than this rigd reads (1 to {FORMAT_VERSION})"
        )),
        _ => Err(format!(
            "recording format_version `{text}` is not a format (1 to {FORMAT_VERSION})"
        )),
    }
}

/// Feeds every record of `bytes` to `visit`, in file order, the records of each chunk only once
/// its CRC has been checked. Returns why the file stopped being readable, if it did; an error of
/// `visit` ends the scan and is returned as it is.
fn scan_records(
    bytes: &[u8],
    mut visit: impl FnMut(Record<'_>) -> Result<(), ReadError>,
) -> Result<Option<String>, ReadError> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_prevalidate_chunk_crcs(true)
            .with_validate_data_section_crc(true),
    );
    let mut rest = bytes;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(want)) => {
                let n = want.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            Ok(LinearReadEvent::Record { data, opcode }) => {
                match mcap::parse_record(opcode, data) {
                    Ok(record) => visit(record)?,
                    Err(e) => return Ok(Some(e.to_string())),
                }
            }
            Err(e) => return Ok(Some(e.to_string())),
        }
    }
    Ok(None)
}

/// The typed messages as they are read.
#[derive(Default)]
struct Messages {
    topics: Topics,
    not_decoded: BTreeMap<&'static str, u64>,
    frames: Vec<Stamped<CanFrameMsg>>,
    sensors: Vec<Stamped<SensorSample>>,
    commands: Vec<Stamped<ActuatorCommandMsg>>,
    statuses: Vec<Stamped<ActuatorStatusMsg>>,
    events: Vec<Stamped<EventMsg>>,
    diagnostics: Vec<Stamped<DiagnosticsMsg>>,
    oil_temperatures: Vec<Stamped<OilTemperatureMsg>>,
    other: BTreeMap<String, u64>,
}

impl Messages {
    /// Decodes one message of a file of recording format `format` (or counts it, on a topic not
    /// asked for); on failure, its index on the topic and why.
    fn push(
        &mut self,
        topic: Topic,
        format: u32,
        log_time_ns: u64,
        data: &[u8],
    ) -> Result<(), (u64, String)> {
        if !self.topics.contains(topic) {
            *self.not_decoded.entry(topic.name()).or_default() += 1;
            return Ok(());
        }
        match topic {
            Topic::CanFrames => {
                let index = self.frames.len() as u64;
                let msg = if format < legacy::FOXGLOVE_FORMAT {
                    legacy::frame(data)
                } else {
                    decode::<CanFrameMsg>(data)
                }
                .map_err(|e| (index, e))?;
                if msg.dlc as usize != msg.data.len() {
                    return Err((
                        index,
                        format!("dlc {} but {} data bytes", msg.dlc, msg.data.len()),
                    ));
                }
                self.frames.push(Stamped { log_time_ns, msg });
            }
            Topic::Sensors => push_decoded(&mut self.sensors, log_time_ns, data)?,
            Topic::ActuatorCommand => push_decoded(&mut self.commands, log_time_ns, data)?,
            Topic::ActuatorStatus => push_decoded(&mut self.statuses, log_time_ns, data)?,
            Topic::Events if format < legacy::FOXGLOVE_FORMAT => {
                let msg = legacy::event(data).map_err(|e| (self.events.len() as u64, e))?;
                self.events.push(Stamped { log_time_ns, msg });
            }
            Topic::Events => push_decoded(&mut self.events, log_time_ns, data)?,
            Topic::Diagnostics => push_decoded(&mut self.diagnostics, log_time_ns, data)?,
            Topic::OilTemperature => push_decoded(&mut self.oil_temperatures, log_time_ns, data)?,
        }
        Ok(())
    }

    fn count(&self, channel: &ChannelInfo) -> u64 {
        if let Some(topic) = channel.known.filter(|&t| !self.topics.contains(t)) {
            return self.not_decoded.get(topic.name()).copied().unwrap_or(0);
        }
        let n = match channel.known {
            Some(Topic::CanFrames) => self.frames.len(),
            Some(Topic::Sensors) => self.sensors.len(),
            Some(Topic::ActuatorCommand) => self.commands.len(),
            Some(Topic::ActuatorStatus) => self.statuses.len(),
            Some(Topic::Events) => self.events.len(),
            Some(Topic::Diagnostics) => self.diagnostics.len(),
            Some(Topic::OilTemperature) => self.oil_temperatures.len(),
            None => return self.other.get(&channel.topic).copied().unwrap_or(0),
        };
        n as u64
    }
}

/// A message of format 3, through its JSON form.
fn decode<M: RecordMessage>(data: &[u8]) -> Result<M, String> {
    let json: M::Json = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    M::from_json(json)
}

fn push_decoded<M: RecordMessage>(
    into: &mut Vec<Stamped<M>>,
    log_time_ns: u64,
    data: &[u8],
) -> Result<(), (u64, String)> {
    let msg = decode(data).map_err(|e| (into.len() as u64, e))?;
    into.push(Stamped { log_time_ns, msg });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_format_version_is_read_and_a_newer_one_refused() {
        let record =
            |v: &str| MetadataRecord::from([("format_version".to_string(), v.to_string())]);
        assert_eq!(format_version(&record("2")), Ok(2));
        assert_eq!(format_version(&record("3")), Ok(3));
        assert_eq!(
            format_version(&record("4")).unwrap_err(),
            "recording format 4 is newer than this rigd reads (1 to 3)"
        );
        assert!(
            format_version(&record("0"))
                .unwrap_err()
                .contains("`0` is not a format")
        );
        assert!(
            format_version(&record("x"))
                .unwrap_err()
                .contains("`x` is not a format")
        );
        assert!(
            format_version(&MetadataRecord::new())
                .unwrap_err()
                .contains("no format_version")
        );
    }
}
