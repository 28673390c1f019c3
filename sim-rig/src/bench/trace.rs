//! The bench's input trace: every frame the bench received, with the tick that handled it and the
//! arrival time it used, so that a real-time run can be replayed offline ([`super::replay`]) and its
//! output compared, frame by frame, with what was on the bus.
//!
//! Why the bench writes it rather than a bus log being enough: which tick handles a command depends
//! on when the bench's thread read its socket, and a bus log cannot tell that. A command logged on
//! the bus just before sample `n` may have reached the bench's socket after tick `n` read it (the
//! kernel delivers one frame to each socket in turn, and a vCPU or a thread can be preempted in
//! between), so a replay from bus timestamps alone would be right only most of the time. The trace
//! records the bench's own view, and the test checks it against the bus: the commands in the trace
//! must be the commands on the bus, in order, byte for byte.
//!
//! The file is JSON Lines, one [`TraceRecord`] per line: a `start` line (what the replay needs to
//! build the same bench), one `frame` line per received frame, and an `end` line with the number of
//! ticks the bench ran. The same types write and read it.

use std::fs::File;
use std::io::{self, BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use rig_core::can::CanFrame;
use serde::{Deserialize, Serialize};

use crate::model::Form;

/// The trace format's version, in its `start` line.
pub const TRACE_FORMAT: u32 = 1;

/// The largest trace file [`Trace::read`] accepts: a day of a 1 kHz bench receiving two frames per
/// tick (rigd's command and heartbeat) is about 17 GB, so this is for test runs (hours at most),
/// which is what a replay is for.
pub const MAX_TRACE_BYTES: u64 = 1 << 30;

/// One line of a trace file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "record", rename_all = "snake_case", deny_unknown_fields)]
pub enum TraceRecord {
    /// The first line: how the bench was built.
    Start(TraceStart),
    /// A frame the bench received.
    Frame(TracedFrame),
    /// The last line.
    End {
        /// Ticks the bench completed (0 to `ticks - 1`).
        ticks: u64,
    },
}

/// How the traced bench was built: a replay builds the same one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraceStart {
    /// [`TRACE_FORMAT`].
    pub format: u32,
    /// sim-rig's version that wrote it.
    pub sim_rig_version: String,
    /// The rig config and suspension files, as named on the command line (for the reader).
    pub rig_config: PathBuf,
    /// The suspension file, as named on the command line.
    pub suspension: PathBuf,
    /// sha256 of their bytes: a replay refuses other files.
    pub rig_config_sha256: String,
    /// sha256 of the suspension file's bytes, hex.
    pub suspension_sha256: String,
    /// The tick rate, Hz (the rig config's sample rate).
    pub sample_rate_hz: f64,
    /// Which equations the bench's model integrated.
    pub form: Form,
    /// Seed of the sensor noise and frame-loss draws.
    pub noise_seed: u64,
    /// The fault flags, as `sim-rig run` took them (`freeze=body-acceleration@4`).
    pub faults: Vec<String>,
}

/// A frame the bench received and handled in tick `tick`, as arriving at `t_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TracedFrame {
    /// The tick that handled the frame, counted from 0 at the bench's start.
    pub tick: u64,
    /// The arrival time the bench used, s on its clock (the receive time, at most the tick's time).
    pub t_s: f64,
    /// candump's compact form, `100#00C35001A2`.
    #[serde(with = "candump_compact")]
    pub frame: CanFrame,
}

mod candump_compact {
    use rig_core::can::CanFrame;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(frame: &CanFrame, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(frame)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<CanFrame, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// Writes a trace while the bench runs. Buffered: a write error is kept and reported once, at
/// [`TraceWriter::finish`]; the bench goes on without its trace (a trace is for testing, the bench
/// is what the run needs).
#[derive(Debug)]
pub struct TraceWriter {
    path: PathBuf,
    out: Option<BufWriter<File>>,
    error: Option<String>,
}

impl TraceWriter {
    /// Creates the file (it must not exist) and writes the `start` line.
    pub fn create(path: &Path, start: TraceStart) -> io::Result<Self> {
        let file = File::options().write(true).create_new(true).open(path)?;
        let mut writer = Self {
            path: path.to_path_buf(),
            out: Some(BufWriter::new(file)),
            error: None,
        };
        writer.write(&TraceRecord::Start(start));
        match writer.error.take() {
            Some(e) => Err(io::Error::other(e)),
            None => Ok(writer),
        }
    }

    /// One received frame.
    pub fn frame(&mut self, tick: u64, t_s: f64, frame: &CanFrame) {
        self.write(&TraceRecord::Frame(TracedFrame {
            tick,
            t_s,
            frame: *frame,
        }));
    }

    /// Writes the `end` line and flushes; the first write error if there was one.
    pub fn finish(mut self, ticks: u64) -> Result<(), String> {
        self.write(&TraceRecord::End { ticks });
        if let Some(mut out) = self.out.take()
            && let Err(e) = out.flush()
        {
            self.fail(e);
        }
        self.error.map_or(Ok(()), Err)
    }

    fn write(&mut self, record: &TraceRecord) {
        let Some(out) = self.out.as_mut() else {
            return;
        };
        let result = serde_json::to_writer(&mut *out, record)
            .map_err(io::Error::from)
            .and_then(|()| out.write_all(b"\n"));
        if let Err(e) = result {
            self.fail(e);
        }
    }

    fn fail(&mut self, e: io::Error) {
        tracing::error!(path = %self.path.display(), error = %e, "the bench's trace cannot be written; going on without it");
        self.error = Some(format!("{}: {e}", self.path.display()));
        self.out = None;
    }
}

/// A whole trace, read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// The `start` line: how the bench was built.
    pub start: TraceStart,
    /// In the order received; ticks never go back.
    pub frames: Vec<TracedFrame>,
    /// From the `end` line.
    pub ticks: u64,
}

/// Why a trace file cannot be read; names the file and, where it applies, the line.
#[derive(Debug, thiserror::Error)]
pub enum TraceError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The trace file.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
    /// A line is not a trace record, or out of place (no `start` first, a tick going back, a line
    /// after `end`...).
    #[error("{path}:{line}: {reason}")]
    Line {
        /// The trace file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        reason: String,
    },
    /// The file has no `end` line.
    #[error("{path}: ends without its `end` line: the bench that wrote it did not stop cleanly")]
    NoEnd {
        /// The trace file.
        path: PathBuf,
    },
}

impl Trace {
    /// Reads and checks a trace file: a regular file of at most [`MAX_TRACE_BYTES`], a `start`
    /// line of this format first, frames whose ticks never go back and lie before the `end`
    /// line's count, and nothing after that line.
    pub fn read(path: &Path) -> Result<Self, TraceError> {
        let io = |source| TraceError::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = rig_core::input_file::open(path, MAX_TRACE_BYTES).map_err(io)?;
        let reader = BufReader::new(file.take(MAX_TRACE_BYTES + 1));
        let mut start = None;
        let mut frames: Vec<TracedFrame> = Vec::new();
        let mut ticks = None;
        for (index, line) in reader.lines().enumerate() {
            let line_no = index + 1;
            let bad = |reason: String| TraceError::Line {
                path: path.to_path_buf(),
                line: line_no,
                reason,
            };
            let line = line.map_err(io)?;
            if ticks.is_some() {
                return Err(bad("a line after the `end` line".to_string()));
            }
            let record: TraceRecord =
                serde_json::from_str(&line).map_err(|e| bad(e.to_string()))?;
            match (record, &start) {
                (TraceRecord::Start(s), None) => {
                    if s.format != TRACE_FORMAT {
                        return Err(bad(format!(
                            "format {}: this sim-rig reads format {TRACE_FORMAT}",
                            s.format
                        )));
                    }
                    start = Some(s);
                }
                (_, None) => return Err(bad("the first line must be the `start` line".into())),
                (TraceRecord::Start(_), Some(_)) => {
                    return Err(bad("a second `start` line".to_string()));
                }
                (TraceRecord::Frame(f), Some(_)) => {
                    if let Some(prev) = frames.last()
                        && f.tick < prev.tick
                    {
                        return Err(bad(format!(
                            "tick {} after tick {}: ticks never go back",
                            f.tick, prev.tick
                        )));
                    }
                    if !f.t_s.is_finite() {
                        return Err(bad(format!("t_s {} is not a time", f.t_s)));
                    }
                    frames.push(f);
                }
                (TraceRecord::End { ticks: n }, Some(_)) => {
                    if let Some(last) = frames.last()
                        && last.tick >= n
                    {
                        return Err(bad(format!(
                            "{n} ticks, but a frame was handled in tick {}",
                            last.tick
                        )));
                    }
                    ticks = Some(n);
                }
            }
        }
        match (start, ticks) {
            (Some(start), Some(ticks)) => Ok(Self {
                start,
                frames,
                ticks,
            }),
            _ => Err(TraceError::NoEnd {
                path: path.to_path_buf(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start() -> TraceStart {
        TraceStart {
            format: TRACE_FORMAT,
            sim_rig_version: "test".into(),
            rig_config: "rig.toml".into(),
            suspension: "s.toml".into(),
            rig_config_sha256: "00".into(),
            suspension_sha256: "11".into(),
            sample_rate_hz: 250.0,
            form: Form::Physical,
            noise_seed: 7,
            faults: vec!["freeze=body-acceleration@4".into()],
        }
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sim-rig-trace-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("trace.jsonl")
    }

    #[test]
    fn a_trace_reads_back_as_written() {
        let path = scratch("roundtrip");
        let mut w = TraceWriter::create(&path, start()).unwrap();
        let f = CanFrame::new_standard(0x100, &[0, 0xC3, 0x50, 0x01, 0xA2]).unwrap();
        w.frame(0, 0.0, &f);
        w.frame(3, 0.011_000_000_000_000_001, &f);
        w.finish(4).unwrap();
        let t = Trace::read(&path).unwrap();
        assert_eq!(t.start, start());
        assert_eq!(t.ticks, 4);
        assert_eq!(t.frames.len(), 2);
        assert_eq!(
            t.frames[1].t_s, 0.011_000_000_000_000_001,
            "f64 round trip is exact"
        );
        assert_eq!(t.frames[1].frame, f);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(r#""frame":"100#00C35001A2""#), "{text}");
    }

    #[test]
    fn bad_traces_name_the_line() {
        let path = scratch("bad");
        let start_line = serde_json::to_string(&TraceRecord::Start(start())).unwrap();
        let cases = [
            (format!("{start_line}\n"), "without its `end` line"),
            (
                format!(
                    "{start_line}\n{{\"record\":\"frame\",\"tick\":5,\"t_s\":0.0,\"frame\":\"100#00\"}}\n\
                     {{\"record\":\"end\",\"ticks\":5}}\n"
                ),
                ":3: 5 ticks, but a frame was handled in tick 5",
            ),
            (
                format!(
                    "{start_line}\n{{\"record\":\"frame\",\"tick\":1,\"t_s\":0.0,\"frame\":\"1#00\"}}\n"
                ),
                ":2: ",
            ),
            (
                "{\"record\":\"end\",\"ticks\":1}\n".to_string(),
                ":1: the first line must be the `start` line",
            ),
            (
                format!("{start_line}\n{{\"record\":\"end\",\"ticks\":1,\"extra\":1}}\n"),
                ":2: unknown field",
            ),
        ];
        for (text, want) in cases {
            std::fs::write(&path, text).unwrap();
            let e = Trace::read(&path).unwrap_err().to_string();
            assert!(e.contains(want), "{e:?} should contain {want:?}");
        }
        let dir = path.parent().unwrap();
        let e = Trace::read(dir).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
    }
}
