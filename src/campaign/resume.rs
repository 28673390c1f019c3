//! Resume as a pure function: the planned runs, the journal and what is on disk go in; what to
//! keep, what to move aside, what to redo and how long to rest come out. The runner executes it
//! (a fresh campaign is the same thing with a journal of one line).
//!
//! The rules:
//! - A run is kept if the journal says it was done and its recording is there with the sha256
//!   journaled then. A done run whose file is missing, or whose checksum no longer matches, is
//!   redone (a mismatching file is moved aside as `.corrupt-<k>`), with a note.
//! - A run started but never finished (killed mid-run) is redone. Whatever it left (the
//!   `.partial`, or a finished file the journal never heard of: killed between the recorder's
//!   rename and the journal write) is moved aside as `run-NN.mcap.interrupted-<k>`, never deleted.
//! - A run that failed is redone, unless the campaign decided to skip it: skipped runs stay
//!   skipped. Retry counts start again in each process.
//! - The rest before the next run (if it is of the same variant as the last run made) ends at the
//!   journaled `until` of an interrupted rest, or `rest_s` after the last run ended; after a run
//!   that was interrupted, whose end is unknown, a whole `rest_s` from now. The runner clamps
//!   what is left to `0..=rest_s`. "Now" is the campaign clock: in virtual time a resumed campaign
//!   continues from the journal's last `t`, so an interrupted virtual rest is done again in full.
//! - A rest that waits for the oil (`rest_until_oil_c`) keeps its journaled `max_until` too: the
//!   resumed rest still ends when the oil reads below the limit, once `until` has passed, and the
//!   campaign still stops if the oil is hot at `max_until`. A rest not yet started gets its
//!   `max_until` when it starts, and so does the rest after one that stopped the campaign with the
//!   oil still hot (that rest is over: the technician was to look at the bench before resuming).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::journal::{Entry, Event, FailureAction, TornTail};
use super::schedule::PlannedRun;

/// What is on disk for one planned run.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunFiles {
    /// sha256 of the finished recording `run-NN.mcap`, if it exists.
    pub final_sha256: Option<String>,
    /// Whether `run-NN.mcap.partial` exists.
    pub partial: bool,
    /// Every file name in the run's folder, to pick free names for what is moved aside.
    pub taken: BTreeSet<String>,
}

/// A file to move out of a run's way (never deleted). Paths relative to the campaign folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MoveAside {
    /// The file, relative to the campaign folder.
    pub from: PathBuf,
    /// Its new name beside it, `<name>.<why>-<k>` (see [`aside_name`]).
    pub to: PathBuf,
    /// Why: `interrupted`, `corrupt`, `failed` or `stopped` (journaled, and the new name's suffix).
    pub why: String,
}

/// What the runner does next.
#[derive(Debug, Clone, PartialEq)]
pub struct Resumption {
    /// Said in the journal and to the technician, in this order.
    pub notes: Vec<String>,
    /// Files to move aside before anything else, in this order.
    pub moves: Vec<MoveAside>,
    /// Indices of runs done and verified: kept.
    pub completed: Vec<u32>,
    /// Runs the campaign decided to skip after they failed.
    pub skipped: Vec<u32>,
    /// Runs to make, in campaign order.
    pub pending: Vec<u32>,
    /// Variant of the last run made (started), if any: a next run of the same variant rests.
    pub last_variant: Option<usize>,
    /// End of the rest owed before a next run of `last_variant`, campaign clock.
    pub rest_until_ns: Option<u64>,
    /// The latest end of an interrupted rest that waits for the oil (its journaled
    /// `max_until`), campaign clock; `None` when no such rest was under way.
    pub rest_max_until_ns: Option<u64>,
    /// The last run made, when it completed with an oil reading at its end: its variant (index),
    /// that temperature (degC) and when (campaign clock, ns). A simulated bench resumed in
    /// another process starts its strut from it (the real strut kept its heat meanwhile).
    pub last_oil_end: Option<(usize, f64, u64)>,
    /// `t` of the journal's last line.
    pub last_t_ns: u64,
    /// The journal already says the campaign is done.
    pub was_done: bool,
}

/// The journal does not fit the plan.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ResumeError {
    /// The journal has no complete line.
    #[error("the journal is empty: the campaign folder was never started")]
    Empty,
    /// The first line is not `campaign_started`.
    #[error("journal line 1 is `{found}`, not `campaign_started`: not a campaign journal")]
    NoStart {
        /// The first line's event name.
        found: String,
    },
    /// A line names a run the plan does not have (the plan file changed since).
    #[error("journal line {line}: run `{run}` is not in the plan")]
    UnknownRun {
        /// The line's number, 1-based.
        line: usize,
        /// The run id the line names.
        run: String,
    },
    /// A line records a run to a file other than the plan's.
    #[error(
        "journal line {line}: run `{run}` was recorded to `{journaled}`, but the plan puts it in `{planned}`"
    )]
    FileMismatch {
        /// The line's number, 1-based.
        line: usize,
        /// The run's id.
        run: String,
        /// The recording path the journal gives, relative to the campaign folder.
        journaled: String,
        /// The recording path the plan gives, relative to the campaign folder.
        planned: String,
    },
}

/// Where the journal left a run.
#[derive(Debug, Clone, PartialEq)]
enum State {
    NotStarted,
    Started,
    Done { sha256: String },
    Failed { then: FailureAction },
}

/// Name for `file_name` moved aside for `why`: `<file_name>.<why>-<k>`, the smallest `k >= 1`
/// not taken; the name is then taken.
pub fn aside_name(file_name: &str, why: &str, taken: &mut BTreeSet<String>) -> String {
    let name = (1u32..)
        .map(|k| format!("{file_name}.{why}-{k}"))
        .find(|n| !taken.contains(n))
        .expect("an unbounded range has a free name");
    taken.insert(name.clone());
    name
}

/// Moves that clear the way for a new attempt at `run`: its `.partial` and any finished file,
/// as `why`.
pub fn clear_way(run: &PlannedRun, files: &mut RunFiles, why: &str) -> Vec<MoveAside> {
    let dir = run.file.parent().unwrap_or(Path::new(""));
    let name = file_name(&run.file);
    let mut moves = Vec::new();
    if files.final_sha256.take().is_some() {
        let to = aside_name(&name, why, &mut files.taken);
        moves.push(MoveAside {
            from: run.file.clone(),
            to: dir.join(to),
            why: why.to_string(),
        });
    }
    if std::mem::take(&mut files.partial) {
        let to = aside_name(&name, why, &mut files.taken);
        moves.push(MoveAside {
            from: dir.join(format!("{name}.partial")),
            to: dir.join(to),
            why: why.to_string(),
        });
    }
    moves
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The event's run id, if it concerns one run.
fn run_of(event: &Event) -> Option<&str> {
    match event {
        Event::RunStarted { run, .. }
        | Event::RunDone { run, .. }
        | Event::RunFailed { run, .. } => Some(run),
        _ => None,
    }
}

/// Whether the journal says the campaign is done: its last `campaign_done` line comes after its
/// last `run_started` (a campaign resumed after it was done, to redo a run whose recording was
/// damaged, is not done until it says so again). Read from the journal alone: no recording is
/// looked at.
pub fn says_done(entries: &[Entry]) -> bool {
    super::journal::last_verdict(entries, |e| match e {
        Event::CampaignDone { .. } => Some(true),
        Event::RunStarted { .. } => Some(false),
        _ => None,
    })
}

/// The journal's first line, which must say the campaign started.
pub fn start_line(entries: &[Entry]) -> Result<&Entry, ResumeError> {
    let first = entries.first().ok_or(ResumeError::Empty)?;
    match first.event {
        Event::CampaignStarted { .. } => Ok(first),
        _ => Err(ResumeError::NoStart {
            found: event_name(&first.event),
        }),
    }
}

/// Works out what to do. `files` has an entry per run index (a missing entry is "nothing on
/// disk"); `now_ns` is the campaign clock now.
pub fn resume(
    runs: &[PlannedRun],
    entries: &[Entry],
    torn: Option<&TornTail>,
    files: &BTreeMap<u32, RunFiles>,
    rest_s: f64,
    now_ns: u64,
) -> Result<Resumption, ResumeError> {
    start_line(entries)?;
    let by_id: BTreeMap<&str, &PlannedRun> = runs.iter().map(|r| (r.id.as_str(), r)).collect();
    let mut states: Vec<State> = vec![State::NotStarted; runs.len()];
    let mut last_run_event: Option<(usize, &Entry)> = None;
    let mut rest_after_last_run: Option<u64> = None;
    let mut rest_max_after_last_run: Option<u64> = None;
    for (i, entry) in entries.iter().enumerate() {
        let line = i + 1;
        if let Some(id) = run_of(&entry.event) {
            let run = by_id.get(id).ok_or_else(|| ResumeError::UnknownRun {
                line,
                run: id.to_string(),
            })?;
            let state = &mut states[run.index as usize];
            match &entry.event {
                Event::RunStarted { .. } => *state = State::Started,
                Event::RunDone { file, sha256, .. } => {
                    if Path::new(file) != run.file {
                        return Err(ResumeError::FileMismatch {
                            line,
                            run: id.to_string(),
                            journaled: file.clone(),
                            planned: run.file.display().to_string(),
                        });
                    }
                    *state = State::Done {
                        sha256: sha256.clone(),
                    };
                }
                Event::RunFailed { then, .. } => *state = State::Failed { then: *then },
                _ => {}
            }
            last_run_event = Some((run.index as usize, entry));
            rest_after_last_run = None;
            rest_max_after_last_run = None;
        }
        if let Event::RestStarted {
            until, max_until, ..
        } = &entry.event
        {
            rest_after_last_run = Some(*until);
            // A rest started again (after a resume) keeps the first one's latest end.
            rest_max_after_last_run = rest_max_after_last_run.or(*max_until);
        }
        // A rest that ended the campaign (the oil still hot at its latest end) is over, not
        // interrupted: resumed, the next rest waits its own `rest_max_s` (the bench was looked at).
        if let Event::CampaignStopped { .. } = &entry.event {
            rest_max_after_last_run = None;
        }
    }
    let was_done = says_done(entries);

    let mut out = Resumption {
        notes: Vec::new(),
        moves: Vec::new(),
        completed: Vec::new(),
        skipped: Vec::new(),
        pending: Vec::new(),
        last_variant: last_run_event.map(|(i, _)| runs[i].variant),
        rest_until_ns: None,
        rest_max_until_ns: None,
        last_oil_end: last_run_event.and_then(|(i, entry)| match entry.event {
            Event::RunDone {
                oil_end_c: Some(c), ..
            } => Some((runs[i].variant, c, entry.t_unix_ns)),
            _ => None,
        }),
        last_t_ns: entries.last().map_or(0, |e| e.t_unix_ns),
        was_done,
    };
    if let Some(torn) = torn {
        out.notes.push(format!(
            "the journal's last line was cut short (killed while writing it) and is ignored: {:?}",
            String::from_utf8_lossy(&torn.bytes)
        ));
    }
    for (run, state) in runs.iter().zip(&states) {
        let mut disk = files.get(&run.index).cloned().unwrap_or_default();
        match state {
            State::Done { sha256 } => match disk.final_sha256.clone().as_deref() {
                Some(found) if found == sha256 => {
                    out.completed.push(run.index);
                    if disk.partial {
                        disk.final_sha256 = None;
                        let moves = clear_way(run, &mut disk, "interrupted");
                        out.notes.push(format!(
                            "{}: done and verified; a stray `.partial` beside it moved aside as {}",
                            run.id,
                            moves[0].to.display()
                        ));
                        out.moves.extend(moves);
                    }
                    continue;
                }
                Some(found) => {
                    let moves = clear_way(run, &mut disk, "corrupt");
                    out.notes.push(format!(
                        "{}: its recording's sha256 is {found}, not the {sha256} journaled when it was \
                         done: moved aside as {}; the run is redone",
                        run.id,
                        moves[0].to.display()
                    ));
                    out.moves.extend(moves);
                }
                None => {
                    out.notes.push(format!(
                        "{}: journaled as done but its recording {} is missing; the run is redone",
                        run.id,
                        run.file.display()
                    ));
                    out.moves.extend(clear_way(run, &mut disk, "interrupted"));
                }
            },
            State::Failed {
                then: FailureAction::Skip,
            } => {
                out.skipped.push(run.index);
                out.moves.extend(clear_way(run, &mut disk, "interrupted"));
                continue;
            }
            State::Started => {
                let moves = clear_way(run, &mut disk, "interrupted");
                let left = if moves.is_empty() {
                    "it left no recording".to_string()
                } else {
                    let names: Vec<String> =
                        moves.iter().map(|m| m.to.display().to_string()).collect();
                    format!("what it left is moved aside as {}", names.join(", "))
                };
                out.notes.push(format!(
                    "{}: interrupted mid-run; {left}; the run is redone",
                    run.id
                ));
                out.moves.extend(moves);
            }
            State::Failed { .. } | State::NotStarted => {
                let moves = clear_way(run, &mut disk, "interrupted");
                for m in &moves {
                    out.notes.push(format!(
                        "{}: found {} with no journaled run behind it: moved aside as {}",
                        run.id,
                        m.from.display(),
                        m.to.display()
                    ));
                }
                out.moves.extend(moves);
            }
        }
        out.pending.push(run.index);
    }
    if !out.skipped.is_empty() {
        out.notes.push(format!(
            "{} run(s) skipped after failing stay skipped: {}",
            out.skipped.len(),
            out.skipped
                .iter()
                .map(|&i| runs[i as usize].id.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    out.rest_until_ns = match (last_run_event, rest_after_last_run) {
        (Some(_), Some(until)) => Some(until),
        (Some((_, entry)), None) => match entry.event {
            Event::RunStarted { .. } => Some(now_ns.saturating_add(secs_to_ns(rest_s))),
            _ => Some(entry.t_unix_ns.saturating_add(secs_to_ns(rest_s))),
        },
        (None, _) => None,
    };
    out.rest_max_until_ns = last_run_event.and(rest_max_after_last_run);
    Ok(out)
}

/// Seconds to nanoseconds, saturating (rests are validated to at most an hour).
pub fn secs_to_ns(s: f64) -> u64 {
    (s * 1e9).round().clamp(0.0, u64::MAX as f64) as u64
}

fn event_name(event: &Event) -> String {
    serde_json::to_value(event)
        .ok()
        .and_then(|v| v.get("event").and_then(|e| e.as_str()).map(str::to_string))
        .unwrap_or_default()
}
