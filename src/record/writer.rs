//! Writing one run to MCAP, crash-safe: the file is `<final>.partial` while open, its chunks are
//! zstd-compressed and closed every second of log time (so a crash loses at most the last second),
//! and `finish` writes the summary, fsyncs and renames it to its final name.
//!
//! Every call here is synchronous file I/O (the chunk close each second compresses and, by
//! default, fsyncs). Do not call it from an async task: use [`super::RecorderHandle`], which runs
//! a recorder on its own thread behind a bounded queue.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;
use mcap::{Attachment, Compression, WriteOptions, Writer};

use super::messages::{
    ActuatorCommandMsg, ActuatorStatusMsg, CanFrameMsg, DiagnosticsMsg, EventMsg,
    OilTemperatureMsg, RecordMessage, SensorSample, Topic,
};
use super::metadata::{
    FORMAT_VERSION, MetadataError, RECORDING, RECORDING_END, RecordingEnd, RunMetadata,
};

/// A file attached to a recording: the rig config, the DBC, the suspension file as used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AttachmentFile {
    /// The attachment's name in the file (`rig.toml`, `rig.dbc`, `suspension.toml` for a run).
    pub name: String,
    /// e.g. `application/toml`, `text/plain`.
    pub media_type: String,
    /// The file's bytes as used.
    pub data: Vec<u8>,
}

/// How the recorder writes.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderOptions {
    /// Log time after which the open chunk is closed: what a crash can lose at most.
    pub chunk_interval_ns: u64,
    /// fsync after each chunk, so that the closed chunks survive a power loss, not only a crash.
    pub fsync_chunks: bool,
    /// zstd level; 0 is zstd's default (3).
    pub zstd_level: u32,
}

impl Default for RecorderOptions {
    fn default() -> Self {
        Self {
            chunk_interval_ns: 1_000_000_000,
            fsync_chunks: true,
            zstd_level: 0,
        }
    }
}

/// Why a recording could not be written. Each names the file.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// A finished recording is already at the final path.
    #[error("{path}: a finished recording is already there; refusing to overwrite it")]
    FinalExists {
        /// The final path.
        path: PathBuf,
    },
    /// A file operation failed.
    #[error("{path}: cannot {action}: {source}")]
    Io {
        /// The `.partial` file (its directory, for the directory's fsync).
        path: PathBuf,
        /// What was being done (`create the file`, `fsync the file`, `rename to its final name`,
        /// ...).
        action: &'static str,
        /// The operating system's error.
        source: io::Error,
    },
    /// The MCAP writer failed.
    #[error("{path}: MCAP writer failed to {action}: {source}")]
    Mcap {
        /// The `.partial` file.
        path: PathBuf,
        /// What it was doing (`write a message`, `close a chunk`, `write the summary`, ...).
        action: &'static str,
        /// The MCAP writer's error.
        source: mcap::McapError,
    },
    /// The run metadata cannot be written as MCAP metadata records.
    #[error("{path}: metadata: {source}")]
    Metadata {
        /// The `.partial` file.
        path: PathBuf,
        /// What is wrong with it.
        source: MetadataError,
    },
    /// A message could not be serialised as JSON.
    #[error("{path}: cannot serialise a {topic} message: {source}")]
    Json {
        /// The `.partial` file.
        path: PathBuf,
        /// The message's topic.
        topic: &'static str,
        /// serde_json's error.
        source: serde_json::Error,
    },
    /// The writer thread ended without sending its result back: it panicked.
    #[error("{path}: the recorder's writer thread stopped without a result (it panicked)")]
    WriterGone {
        /// The `.partial` file.
        path: PathBuf,
    },
}

/// The path a recording has while it is being written: the final name plus `.partial`.
pub fn partial_path(final_path: &Path) -> PathBuf {
    let mut name = final_path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// The file under the MCAP writer: buffered, and `flush` (which mcap calls when it closes a
/// chunk) pushes the buffer to the OS and, if asked, to the disk.
struct ChunkFile {
    inner: BufWriter<File>,
    fsync: bool,
}

impl Write for ChunkFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.inner.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.inner.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()?;
        if self.fsync {
            self.inner.get_ref().sync_data()?;
        }
        Ok(())
    }
}

impl Seek for ChunkFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.inner.seek(pos)
    }
    fn stream_position(&mut self) -> io::Result<u64> {
        self.inner.stream_position()
    }
}

/// One run's recording, open for writing.
pub struct RunRecorder {
    mcap: Writer<ChunkFile>,
    final_path: PathBuf,
    partial_path: PathBuf,
    channel_ids: [u16; Topic::ALL.len()],
    sequences: [u32; Topic::ALL.len()],
    counts: [u64; Topic::ALL.len()],
    /// Reused serialisation buffer: no allocation per message once it has grown.
    buf: Vec<u8>,
    chunk_interval_ns: u64,
    /// Log time at which the open chunk is closed; `None` when no chunk holds messages yet.
    chunk_deadline_ns: Option<u64>,
    t0_unix_ns: u64,
}

impl RunRecorder {
    /// Creates `<final_path>.partial` (replacing one a crashed attempt left) and writes the
    /// channels and metadata. Refuses if `final_path` already exists.
    pub fn create(final_path: impl AsRef<Path>, meta: &RunMetadata) -> Result<Self, WriteError> {
        Self::create_with(final_path, meta, &RecorderOptions::default())
    }

    /// [`RunRecorder::create`] with `options` instead of the defaults.
    pub fn create_with(
        final_path: impl AsRef<Path>,
        meta: &RunMetadata,
        options: &RecorderOptions,
    ) -> Result<Self, WriteError> {
        let final_path = final_path.as_ref().to_path_buf();
        let partial = partial_path(&final_path);
        if final_path.exists() {
            return Err(WriteError::FinalExists { path: final_path });
        }
        let records = meta.to_records().map_err(|source| WriteError::Metadata {
            path: partial.clone(),
            source,
        })?;
        let mcap_err = |action| {
            let path = partial.clone();
            move |source| WriteError::Mcap {
                path,
                action,
                source,
            }
        };
        let file = File::create(&partial).map_err(|source| WriteError::Io {
            path: partial.clone(),
            action: "create the file",
            source,
        })?;
        let sink = ChunkFile {
            inner: BufWriter::with_capacity(256 * 1024, file),
            fsync: options.fsync_chunks,
        };
        let mut mcap = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(options.zstd_level)
            // One thread: the bench machine's cores belong to the control loop. Chunks close on
            // time, so the size bound only guards against a burst.
            .compression_threads(0)
            .chunk_size(Some(64 * 1024 * 1024))
            .profile("")
            .library(concat!("rigd ", env!("CARGO_PKG_VERSION")))
            .create(sink)
            .map_err(mcap_err("start the file"))?;

        let mut channel_ids = [0u16; Topic::ALL.len()];
        for topic in Topic::ALL {
            let schema = mcap
                .add_schema(
                    topic.schema_name(),
                    "jsonschema",
                    topic.json_schema().as_bytes(),
                )
                .map_err(mcap_err("add a schema"))?;
            channel_ids[topic.index()] = mcap
                .add_channel(schema, topic.name(), "json", &BTreeMap::new())
                .map_err(mcap_err("add a channel"))?;
        }
        let recording = [
            ("format_version".to_string(), FORMAT_VERSION.to_string()),
            (
                "chunk_interval_ns".to_string(),
                options.chunk_interval_ns.to_string(),
            ),
        ]
        .into();
        for (name, metadata) in [(RECORDING, recording)].into_iter().chain(records) {
            mcap.write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata,
            })
            .map_err(mcap_err("write metadata"))?;
        }
        let mut recorder = Self {
            mcap,
            final_path,
            partial_path: partial,
            channel_ids,
            sequences: [0; Topic::ALL.len()],
            counts: [0; Topic::ALL.len()],
            buf: Vec::with_capacity(1024),
            chunk_interval_ns: options.chunk_interval_ns.max(1),
            chunk_deadline_ns: None,
            t0_unix_ns: meta.run.t0_unix_ns,
        };
        // The header, channels and metadata reach the disk before the first message.
        recorder.flush()?;
        Ok(recorder)
    }

    /// Attaches a file (the rig config, the DBC, the suspension file as used). Call right after
    /// `create`: attachments close the open chunk, and one written early survives a crash.
    pub fn attach(&mut self, file: &AttachmentFile) -> Result<(), WriteError> {
        self.mcap
            .attach(&Attachment {
                log_time: self.t0_unix_ns,
                create_time: self.t0_unix_ns,
                name: file.name.clone(),
                media_type: file.media_type.clone(),
                data: std::borrow::Cow::Borrowed(&file.data),
            })
            .map_err(|source| self.mcap_error("write an attachment", source))?;
        self.chunk_deadline_ns = None;
        Ok(())
    }

    /// Writes a metadata record beside the run's own (the `import` record of `rigd import`).
    /// Call right after `create`, as for attachments.
    pub fn write_metadata(
        &mut self,
        name: &str,
        record: super::metadata::MetadataRecord,
    ) -> Result<(), WriteError> {
        self.mcap
            .write_metadata(&mcap::records::Metadata {
                name: name.to_string(),
                metadata: record,
            })
            .map_err(|source| self.mcap_error("write metadata", source))
    }

    /// Writes one message on its channel. `log_time_ns` is ns since the Unix epoch. A message at
    /// or past the open chunk's deadline closes that chunk first.
    pub fn write<M: RecordMessage>(&mut self, log_time_ns: u64, msg: &M) -> Result<(), WriteError> {
        match self.chunk_deadline_ns {
            Some(deadline) if log_time_ns >= deadline => {
                self.flush()?;
                self.chunk_deadline_ns = Some(log_time_ns.saturating_add(self.chunk_interval_ns));
            }
            None => {
                self.chunk_deadline_ns = Some(log_time_ns.saturating_add(self.chunk_interval_ns))
            }
            Some(_) => {}
        }
        let topic = M::TOPIC.index();
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, &msg.to_json(log_time_ns)).map_err(|source| {
            WriteError::Json {
                path: self.partial_path.clone(),
                topic: M::TOPIC.name(),
                source,
            }
        })?;
        let header = MessageHeader {
            channel_id: self.channel_ids[topic],
            sequence: self.sequences[topic],
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        if let Err(source) = self.mcap.write_to_known_channel(&header, &self.buf) {
            return Err(self.mcap_error("write a message", source));
        }
        self.sequences[topic] = self.sequences[topic].wrapping_add(1);
        self.counts[topic] += 1;
        Ok(())
    }

    /// Writes a `/can/frames` message logged at `log_time_ns` (ns since the Unix epoch).
    pub fn write_frame(&mut self, log_time_ns: u64, msg: &CanFrameMsg) -> Result<(), WriteError> {
        self.write(log_time_ns, msg)
    }

    /// Writes a `/sensors` message logged at `log_time_ns` (ns since the Unix epoch).
    pub fn write_sensor(&mut self, log_time_ns: u64, msg: &SensorSample) -> Result<(), WriteError> {
        self.write(log_time_ns, msg)
    }

    /// Writes an `/actuator/command` message logged at `log_time_ns` (ns since the Unix epoch).
    pub fn write_command(
        &mut self,
        log_time_ns: u64,
        msg: &ActuatorCommandMsg,
    ) -> Result<(), WriteError> {
        self.write(log_time_ns, msg)
    }

    /// Writes an `/actuator/status` message logged at `log_time_ns` (ns since the Unix epoch).
    pub fn write_status(
        &mut self,
        log_time_ns: u64,
        msg: &ActuatorStatusMsg,
    ) -> Result<(), WriteError> {
        self.write(log_time_ns, msg)
    }

    /// Writes an `/oil_temperature` message logged at `log_time_ns` (ns since the Unix epoch).
    pub fn write_oil_temperature(
        &mut self,
        log_time_ns: u64,
        msg: &OilTemperatureMsg,
    ) -> Result<(), WriteError> {
        self.write(log_time_ns, msg)
    }

    /// Writes an `/events` message logged at `log_time_ns` (ns since the Unix epoch).
    pub fn write_event(&mut self, log_time_ns: u64, msg: &EventMsg) -> Result<(), WriteError> {
        self.write(log_time_ns, msg)
    }

    /// Writes a `/diagnostics` message logged at `log_time_ns` (ns since the Unix epoch).
    pub fn write_diagnostics(
        &mut self,
        log_time_ns: u64,
        msg: &DiagnosticsMsg,
    ) -> Result<(), WriteError> {
        self.write(log_time_ns, msg)
    }

    /// Closes the open chunk and pushes it to the OS (and to the disk with `fsync_chunks`).
    pub fn flush(&mut self) -> Result<(), WriteError> {
        self.mcap
            .flush()
            .map_err(|source| self.mcap_error("close a chunk", source))
    }

    /// Messages written so far on a topic.
    pub fn count(&self, topic: Topic) -> u64 {
        self.counts[topic.index()]
    }

    /// Where the file is while it is written.
    pub fn partial_path(&self) -> &Path {
        &self.partial_path
    }

    /// Writes the summary, fsyncs, and renames `.partial` to the final name, which it returns.
    pub fn finish(self) -> Result<PathBuf, WriteError> {
        self.finish_with_drops(0)
    }

    /// `finish`, recording how many messages were dropped before they reached the recorder.
    pub(crate) fn finish_with_drops(
        mut self,
        dropped_messages: u64,
    ) -> Result<PathBuf, WriteError> {
        let end = RecordingEnd {
            messages: Topic::ALL
                .into_iter()
                .map(|t| (t.name().to_string(), self.counts[t.index()]))
                .collect(),
            dropped_messages,
        };
        self.mcap
            .write_metadata(&mcap::records::Metadata {
                name: RECORDING_END.to_string(),
                metadata: end.to_record(),
            })
            .map_err(|source| self.mcap_error("write metadata", source))?;
        self.mcap
            .finish()
            .map_err(|source| self.mcap_error("write the summary", source))?;
        let io_err = |path: &Path, action| {
            let path = path.to_path_buf();
            move |source| WriteError::Io {
                path,
                action,
                source,
            }
        };
        let Self {
            mcap,
            final_path,
            partial_path,
            ..
        } = self;
        let file = mcap
            .into_inner()
            .inner
            .into_inner()
            .map_err(|e| io_err(&partial_path, "flush the file")(e.into_error()))?;
        file.sync_all()
            .map_err(io_err(&partial_path, "fsync the file"))?;
        drop(file);
        if final_path.exists() {
            return Err(WriteError::FinalExists { path: final_path });
        }
        std::fs::rename(&partial_path, &final_path)
            .map_err(io_err(&partial_path, "rename to its final name"))?;
        // The rename is durable only once the directory is synced.
        let dir = final_path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(io_err(dir, "fsync the directory"))?;
        Ok(final_path)
    }

    fn mcap_error(&self, action: &'static str, source: mcap::McapError) -> WriteError {
        WriteError::Mcap {
            path: self.partial_path.clone(),
            action,
            source,
        }
    }
}
