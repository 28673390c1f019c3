//! The campaign journal, `journal.jsonl`: what happened, in order, one JSON object per line.
//!
//! Each line is `{"t": "<RFC 3339 UTC>", "event": "<kind>", ...fields}`, written with one `write`
//! of the whole line (newline included) followed by `fsync`, so after a crash the file holds every
//! event that was reported as written, and at most one torn line at its end (power loss or a kill
//! inside the write). A last line without its newline is never trusted: [`parse`] sets it aside
//! as a [`TornTail`] and resume cuts it off (keeping its text in a note) before appending.
//! A bad line anywhere else is corruption the campaign did not cause, and an error naming it.
//!
//! `t` is the campaign clock (`super::clock`): wall-clock time on the real bench, virtual time
//! in virtual-time campaigns. Paths are relative to the campaign folder, so the folder can be
//! moved or archived.

use std::fs::{File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::hooks::CrashHooks;

/// One line of the journal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Campaign-clock time of the event, ns since the Unix epoch (RFC 3339 text in the file).
    #[serde(rename = "t", with = "rfc3339")]
    pub t_unix_ns: u64,
    /// What happened, with its fields (flattened into the line beside `t`).
    #[serde(flatten)]
    pub event: Event,
}

/// What happened. Runs are named by their id, `<variant>/<excitation>/run-NN`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// The first line: the folder was created and the plan frozen into it.
    CampaignStarted {
        /// The campaign's name, from the plan.
        campaign: String,
        /// sha256 of the frozen `plan.toml`: resume refuses a plan that changed since.
        plan_sha256: String,
        /// sha256 of each copied input (`inputs/...`), checked again on resume.
        inputs: std::collections::BTreeMap<String, String>,
        /// The plan file the campaign was started from, as given.
        source: String,
        /// Runs in the plan (variants x excitations x repeats).
        runs: u32,
        /// The clock `t` is on for the whole campaign; resume keeps it.
        clock: ClockKind,
        /// `simulated` or the CAN interface of the real bench.
        bench: String,
    },
    /// A later process took the campaign over (`rigd campaign resume`).
    CampaignResumed {
        /// The clock of this process (resume refuses one that differs from the start's).
        clock: ClockKind,
        /// `simulated` or the CAN interface of this process's bench.
        bench: String,
    },
    /// Something the technician should know, e.g. what resume found and did.
    Note {
        /// Free text for the technician.
        message: String,
    },
    /// A file that is not a completed run's recording was moved out of the way (never deleted).
    FileMovedAside {
        /// The file's old path, relative to the campaign folder.
        from: String,
        /// Where it is now, relative to the campaign folder (beside the old one, never overwriting).
        to: String,
        /// Why, also the suffix of its new name: `interrupted` (a run killed mid-way), `corrupt`
        /// (a done run whose sha256 no longer matches), `failed` or `stopped`.
        why: String,
    },
    /// The technician confirmed the variant is fitted: its runs may start.
    VariantConfirmed {
        /// The variant's name.
        variant: String,
        /// Who or what confirmed it.
        by: ConfirmedBy,
    },
    /// A rest between two runs; `until` is on the campaign clock.
    RestStarted {
        /// When the rest ends, ns since the Unix epoch on the campaign clock (RFC 3339 in the file).
        #[serde(with = "rfc3339")]
        until: u64,
        /// The plan's rest between runs, s; the rest itself can be shorter (a rest already partly
        /// taken before a resume): `until` says when it ends.
        rest_s: f64,
        /// The plan's `rest_until_oil_c`: the rest also lasts until the oil reads below it, and
        /// `until` is then its shortest end. Absent in plans without it (and in journals written
        /// before it existed), whose rests end at `until`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        until_oil_c: Option<f64>,
        /// With `until_oil_c`: the latest the rest may end (its start plus the plan's
        /// `rest_max_s`); past it with the oil still hot the campaign stops.
        #[serde(default, skip_serializing_if = "Option::is_none", with = "rfc3339_opt")]
        max_until: Option<u64>,
        /// With `until_oil_c`: the oil temperature when the rest started, degC (`None`: the
        /// sensor said it does not know).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        oil_c: Option<f64>,
    },
    /// A rest that waited for the oil ended: the oil read below the plan's `rest_until_oil_c`
    /// (journaled only for such rests: a plain rest ends at its `until`).
    RestEnded {
        /// How long the rest lasted, s (since its `rest_started`, this process's part of it).
        rested_s: f64,
        /// The reading that ended it, degC.
        oil_c: f64,
    },
    /// An attempt at a run started; its recording is being written to `file`.
    RunStarted {
        /// The run's id (`<variant>/<excitation>/run-NN`).
        run: String,
        /// 1 for the first attempt of this run in this process, counting retries.
        attempt: u32,
        /// The run's recording, relative to the campaign folder (`<file>.partial` while written).
        file: String,
        /// Seed of the simulated bench's sensor noise (derived from the plan's seed and the
        /// run's index, so a redone run sees the same noise).
        noise_seed: u64,
    },
    /// A run finished and its recording was closed into place: the run counts as completed.
    RunDone {
        /// The run's id.
        run: String,
        /// The run's recording, relative to the campaign folder.
        file: String,
        /// sha256 of the recording (hex): resume checks the file against it.
        sha256: String,
        /// The run's metrics as the run engine computed them from its samples, for the report
        /// to cross-check against the recording; `null` if it gave none.
        /// (Boxed: it is most of an event's size.)
        metrics: Option<Box<rig_core::metrics::RunMetrics>>,
        /// The run engine's summary (duration, frames, drops, trips), kept as JSON so that the
        /// journal stays readable whatever later versions add to it.
        summary: serde_json::Value,
        /// The oil temperature at the run's start (the DAQ's first valid reading, in the
        /// preflight), degC; absent when the DAQ gave none (and in older journals).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        oil_start_c: Option<f64>,
        /// The oil temperature at the run's end (the DAQ's last valid reading), degC; absent as
        /// `oil_start_c`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        oil_end_c: Option<f64>,
    },
    /// An attempt at a run failed.
    RunFailed {
        /// The run's id.
        run: String,
        /// Which attempt failed, counted as in `RunStarted`.
        attempt: u32,
        /// Why, as text for the technician.
        reason: String,
        /// Where the failed run's recording was moved, if it left one.
        file: Option<String>,
        /// What the campaign does about it.
        then: FailureAction,
    },
    /// The operator asked for something and the runner acted on it.
    Operator {
        /// What the operator asked.
        action: OperatorAction,
    },
    /// The campaign stopped because the operator asked; `immediate` if the current run was cut
    /// short (Ctrl-C twice, abort) rather than finished.
    StoppedByOperator {
        /// The current run was cut short rather than finished.
        immediate: bool,
    },
    /// The campaign stopped because a run failed and the plan says stop (or retries ran out).
    CampaignStopped {
        /// Why, as text for the technician.
        reason: String,
    },
    /// Every run of the plan is completed or skipped: the last line of a finished campaign.
    CampaignDone {
        /// Runs completed, over the whole campaign (earlier processes included).
        completed: u32,
        /// Runs skipped after failing (failure policy `skip`), over the whole campaign.
        skipped: u32,
    },
    /// The operator chose not to continue this unfinished campaign (`rigd abandon`): the daemon
    /// no longer offers it for resume, and it no longer holds new campaigns back. Nothing is
    /// deleted; `rigd campaign resume <folder>` can still continue it.
    CampaignAbandoned {
        /// Why, as the operator gave it.
        reason: String,
    },
}

impl Event {
    /// The `event` tag the line is written with (`run_done`); `tests/campaign_journal.rs` checks
    /// it against the serialisation of every event.
    pub fn name(&self) -> &'static str {
        match self {
            Event::CampaignStarted { .. } => "campaign_started",
            Event::CampaignResumed { .. } => "campaign_resumed",
            Event::Note { .. } => "note",
            Event::FileMovedAside { .. } => "file_moved_aside",
            Event::VariantConfirmed { .. } => "variant_confirmed",
            Event::RestStarted { .. } => "rest_started",
            Event::RestEnded { .. } => "rest_ended",
            Event::RunStarted { .. } => "run_started",
            Event::RunDone { .. } => "run_done",
            Event::RunFailed { .. } => "run_failed",
            Event::Operator { .. } => "operator",
            Event::StoppedByOperator { .. } => "stopped_by_operator",
            Event::CampaignStopped { .. } => "campaign_stopped",
            Event::CampaignDone { .. } => "campaign_done",
            Event::CampaignAbandoned { .. } => "campaign_abandoned",
        }
    }

    /// The run the event concerns, for the events of one run.
    pub fn run(&self) -> Option<&str> {
        match self {
            Event::RunStarted { run, .. }
            | Event::RunDone { run, .. }
            | Event::RunFailed { run, .. } => Some(run),
            _ => None,
        }
    }
}

/// Which clock `t` is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockKind {
    /// Wall-clock time (the real bench, or `--sim --realtime`).
    Wall,
    /// Virtual time of a simulated campaign: starts at the wall clock when the campaign starts
    /// and advances with tokio's paused clock; a resumed virtual campaign continues from the
    /// journal's last `t`.
    Virtual,
}

/// Who confirmed that a variant is fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConfirmedBy {
    /// The technician, at the prompt or through the control API.
    Operator,
    /// `--yes` on the simulated bench.
    YesFlag,
    /// The plan's `confirm = false` on the simulated bench.
    Plan,
}

/// The campaign's decision after a failed run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureAction {
    /// Run it again (policy `retry`, retries left).
    Retry,
    /// Leave it and go on with the next run (policy `skip`).
    Skip,
    /// Stop the campaign (policy `stop`, retries spent, bad input or a stop request).
    Stop,
}

/// An operator request, as journaled when the runner acts on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OperatorAction {
    /// Pause at the end of the current run.
    Pause,
    /// Resume after a pause.
    Resume,
    /// Finish the current run, then stop (Ctrl-C once).
    Stop,
    /// Stop the current run safely now (Ctrl-C twice).
    Abort,
}

/// `t` and `until` as RFC 3339 text.
mod rfc3339 {
    use super::super::utc;
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(t: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&utc::rfc3339_ns(*t))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        let text = String::deserialize(d)?;
        utc::parse_rfc3339_ns(&text).ok_or_else(|| {
            D::Error::custom(format!(
                "`{text}` is not a UTC time of the form 2026-01-31T12:00:00.000000000Z"
            ))
        })
    }
}

/// An optional `until` as RFC 3339 text.
mod rfc3339_opt {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(t: &Option<u64>, s: S) -> Result<S::Ok, S::Error> {
        match t {
            Some(t) => super::rfc3339::serialize(t, s),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
        #[derive(Deserialize)]
        struct Wrapped(#[serde(with = "super::rfc3339")] u64);
        Ok(Option::<Wrapped>::deserialize(d)?.map(|Wrapped(t)| t))
    }
}

/// Reading or writing the journal failed. Each names the file.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// A file operation on the journal failed.
    #[error("{path}: cannot {action}: {source}")]
    Io {
        /// The journal file.
        path: PathBuf,
        /// What was being done (`append to the journal`).
        action: &'static str,
        /// The operating system's error.
        source: io::Error,
    },
    /// Another process holds the journal's lock: it runs the campaign now.
    #[error(
        "{path}: another rigd process holds this campaign's journal: a campaign runs in one process at a time"
    )]
    Locked {
        /// The journal file.
        path: PathBuf,
    },
    /// A complete line that is not a journal entry (or is empty).
    #[error("{path}:{line}: not a journal entry: {message}")]
    Corrupt {
        /// The journal file.
        path: PathBuf,
        /// The line's number, 1-based.
        line: usize,
        /// What is wrong with it (serde's message).
        message: String,
    },
}

/// The journal as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Parsed {
    /// Every complete line, in order.
    pub entries: Vec<Entry>,
    /// A last line without its newline: a write that did not complete.
    pub torn: Option<TornTail>,
}

/// The incomplete end of a journal.
#[derive(Debug, Clone, PartialEq)]
pub struct TornTail {
    /// Length of the journal's complete lines: where the torn line starts.
    pub offset: u64,
    /// The torn line's bytes, as they are (kept for the note resume writes).
    pub bytes: Vec<u8>,
}

/// Parses journal text; `path` names it in errors. Empty lines are refused like any other
/// bad line (the writer never writes one).
pub fn parse(bytes: &[u8], path: &Path) -> Result<Parsed, JournalError> {
    let complete_len = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let torn = (complete_len < bytes.len()).then(|| TornTail {
        offset: complete_len as u64,
        bytes: bytes[complete_len..].to_vec(),
    });
    let mut entries = Vec::new();
    if complete_len > 0 {
        // Without the final newline, so that every piece of the split is a line.
        let body = &bytes[..complete_len - 1];
        for (i, line) in body.split(|&b| b == b'\n').enumerate() {
            let line_no = i + 1;
            if line.is_empty() {
                return Err(corrupt(path, line_no, "empty line".to_string()));
            }
            let entry: Entry =
                serde_json::from_slice(line).map_err(|e| corrupt(path, line_no, e.to_string()))?;
            entries.push(entry);
        }
    }
    Ok(Parsed { entries, torn })
}

fn corrupt(path: &Path, line: usize, message: String) -> JournalError {
    JournalError::Corrupt {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// Reads and parses the journal file.
pub fn read(path: &Path) -> Result<Parsed, JournalError> {
    let max_bytes = rig_core::input_file::JOURNAL_MAX_BYTES;
    let bytes = rig_core::input_file::read(path, max_bytes)
        .map_err(|source| io_error(path, "read the journal", source))?;
    parse(&bytes, path)
}

/// What the last entry `verdict` has a say on says (`verdict` gives `Some` for the events that
/// decide, `None` for the others); `false` when none does.
pub fn last_verdict(entries: &[Entry], verdict: impl Fn(&Event) -> Option<bool>) -> bool {
    entries
        .iter()
        .rev()
        .find_map(|e| verdict(&e.event))
        .unwrap_or(false)
}

fn io_error(path: &Path, action: &'static str, source: io::Error) -> JournalError {
    JournalError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// Appends entries, each durable when [`JournalWriter::append`] returns.
#[derive(Debug)]
pub struct JournalWriter {
    file: File,
    path: PathBuf,
    hooks: CrashHooks,
    appended: u32,
}

impl JournalWriter {
    /// Creates a new journal (refusing to replace one) and makes its directory entry durable.
    pub fn create(path: &Path, hooks: CrashHooks) -> Result<Self, JournalError> {
        let file = OpenOptions::new()
            .append(true)
            .create_new(true)
            .open(path)
            .map_err(|e| io_error(path, "create the journal", e))?;
        sync_parent(path).map_err(|e| io_error(path, "sync the journal's directory", e))?;
        Self::new(file, path, hooks)
    }

    /// Opens an existing journal for appending, first cutting it to `complete_len` bytes (the
    /// end of its last complete line, see [`TornTail`]).
    pub fn reopen(path: &Path, complete_len: u64, hooks: CrashHooks) -> Result<Self, JournalError> {
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| io_error(path, "open the journal", e))?;
        // Lock before cutting anything: the holder may be appending right now.
        lock(&file, path)?;
        let len = file
            .metadata()
            .map_err(|e| io_error(path, "read the journal's length", e))?
            .len();
        if len != complete_len {
            file.set_len(complete_len)
                .and_then(|()| file.sync_all())
                .map_err(|e| io_error(path, "cut the torn line off the journal", e))?;
        }
        Self::new(file, path, hooks)
    }

    fn new(file: File, path: &Path, hooks: CrashHooks) -> Result<Self, JournalError> {
        lock(&file, path)?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
            hooks,
            appended: 0,
        })
    }

    /// Appends one entry: one write of the whole line, then fsync.
    pub fn append(&mut self, entry: &Entry) -> Result<(), JournalError> {
        let mut line = serde_json::to_vec(entry)
            .map_err(|e| io_error(&self.path, "serialise a journal entry", io::Error::other(e)))?;
        line.push(b'\n');
        self.appended += 1;
        if self.hooks.tears(self.appended) {
            // Test hook: a write cut short by a kill.
            let half = &line[..line.len() / 2];
            let _ = self
                .file
                .write_all(half)
                .and_then(|()| self.file.sync_data());
            self.hooks.freeze("torn journal write");
        }
        self.file
            .write_all(&line)
            .and_then(|()| self.file.sync_data())
            .map_err(|e| io_error(&self.path, "append to the journal", e))?;
        self.hooks.after_append(self.appended);
        Ok(())
    }

    /// Lines appended by this writer.
    pub fn appended(&self) -> u32 {
        self.appended
    }
}

/// Takes the advisory lock that keeps two processes from running one campaign (released by the
/// kernel when the process ends, however it ends). Taking it again on the same handle is a no-op.
fn lock(file: &File, path: &Path) -> Result<(), JournalError> {
    match file.try_lock() {
        Ok(()) => Ok(()),
        Err(std::fs::TryLockError::WouldBlock) => Err(JournalError::Locked {
            path: path.to_path_buf(),
        }),
        Err(std::fs::TryLockError::Error(e)) => Err(io_error(path, "lock the journal", e)),
    }
}

/// Whether another process runs the campaign of this journal now (holds its lock).
pub fn held_elsewhere(path: &Path) -> bool {
    File::open(path)
        .is_ok_and(|f| matches!(f.try_lock_shared(), Err(std::fs::TryLockError::WouldBlock)))
}

/// fsync of a file's directory, so that a newly created or renamed entry survives a power loss.
pub fn sync_parent(path: &Path) -> io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    File::open(dir)?.sync_all()
}
