//! What the report takes from `journal.jsonl`: what the campaign ran on (bench, clock, the inputs
//! it froze and their sha256, when it started and last wrote), which runs it says it completed
//! (file, sha256, the metrics it computed at the time) and which failed and why. The report's figures come
//! from the recordings; the journal's are only cross-checked against them.
//!
//! The journal is read with its one schema, [`crate::campaign::journal`] (the types the campaign
//! writes it with); this module only picks the events above out of it. A
//! journal that does not parse is a note, not a failure: the report then lists no failed runs and
//! cross-checks nothing. A torn last line (a write cut short by a kill) is a note too.

use std::collections::BTreeMap;
use std::path::Path;

use rig_core::metrics::Metric;

use super::folder::normalize_path;
use super::model::RunId;
use crate::campaign::journal::{self as campaign_journal, ClockKind, Event};

/// A `run_done` line.
#[derive(Debug, Clone, PartialEq)]
pub struct DoneEntry {
    /// The line's number in `journal.jsonl`, 1-based.
    pub line: usize,
    /// Normalised (see [`normalize_path`]).
    pub file: String,
    /// The recording's sha256 the journal gives, lowercase hex.
    pub sha256: Option<String>,
    /// The metrics the journal gives, by metric; `None` values are metrics it gives as `null`.
    /// Empty when the line carries none.
    pub metrics: Vec<(Metric, Option<f64>)>,
}

/// A `run_failed` line.
#[derive(Debug, Clone, PartialEq)]
pub struct FailedEntry {
    /// The line's number in `journal.jsonl`, 1-based.
    pub line: usize,
    /// `None` only for a run id that is not `<variant>/<excitation>/run-NN` (a journal edited by
    /// hand).
    pub run: Option<RunId>,
    /// Where the failed run's recording was moved (normalised), if it left one.
    pub file: Option<String>,
    /// Why it failed, as journaled.
    pub reason: String,
}

/// The `campaign_started` line: what the campaign ran on and the inputs it froze.
#[derive(Debug, Clone, PartialEq)]
pub struct Started {
    /// The line's number, 1-based.
    pub line: usize,
    /// `simulated` or the real bench's CAN interface.
    pub bench: String,
    /// The campaign clock: wall-clock or virtual time.
    pub clock: ClockKind,
    /// sha256 of the frozen `plan.toml`.
    pub plan_sha256: String,
    /// Path relative to the campaign folder (`inputs/...`) to its sha256 when it was copied.
    pub inputs: BTreeMap<String, String>,
    /// The plan file the campaign was started from, as given.
    pub source: String,
}

/// A `campaign_resumed` line.
#[derive(Debug, Clone, PartialEq)]
pub struct Resumed {
    /// The line's number, 1-based.
    pub line: usize,
    /// The bench the resuming process ran on.
    pub bench: String,
    /// Its clock.
    pub clock: ClockKind,
}

/// The journal's runs, as the report needs them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Journal {
    /// The first line, when it is a `campaign_started`.
    pub started: Option<Started>,
    /// Every `campaign_resumed`, in order.
    pub resumed: Vec<Resumed>,
    /// The first and the last line's time, ns since the Unix epoch on the campaign clock.
    pub span_unix_ns: Option<(u64, u64)>,
    /// The `run_done` lines, in journal order.
    pub done: Vec<DoneEntry>,
    /// The `run_failed` lines, in journal order.
    pub failed: Vec<FailedEntry>,
    /// What could not be read, with the reason.
    pub notes: Vec<String>,
}

/// Reads the journal's bytes; `campaign_dir` is used to make absolute paths relative.
pub fn parse(bytes: &[u8], campaign_dir: &Path) -> Journal {
    let mut journal = Journal::default();
    let parsed = match campaign_journal::parse(bytes, Path::new("journal.jsonl")) {
        Ok(parsed) => parsed,
        Err(e) => {
            journal.notes.push(format!(
                "{e}: the journal is not read (failed runs are not listed, no figure is \
                 cross-checked)"
            ));
            return journal;
        }
    };
    if let Some(torn) = &parsed.torn {
        journal.notes.push(format!(
            "journal.jsonl line {}: not JSON (the last line, cut short: a write interrupted by a \
             kill), skipped: {} bytes without a newline",
            parsed.entries.len() + 1,
            torn.bytes.len()
        ));
    }
    if let (Some(first), Some(last)) = (parsed.entries.first(), parsed.entries.last()) {
        journal.span_unix_ns = Some((first.t_unix_ns, last.t_unix_ns));
    }
    // The campaign journal refuses empty lines, so entry i is line i + 1.
    for (i, entry) in parsed.entries.into_iter().enumerate() {
        let line = i + 1;
        match entry.event {
            Event::CampaignStarted {
                plan_sha256,
                inputs,
                source,
                clock,
                bench,
                ..
            } if line == 1 => {
                journal.started = Some(Started {
                    line,
                    bench,
                    clock,
                    plan_sha256: plan_sha256.to_ascii_lowercase(),
                    inputs,
                    source,
                })
            }
            Event::CampaignResumed { clock, bench } => {
                journal.resumed.push(Resumed { line, bench, clock })
            }
            Event::RunDone {
                file,
                sha256,
                metrics,
                ..
            } => journal.done.push(DoneEntry {
                line,
                file: normalize_path(&file, campaign_dir),
                sha256: Some(sha256.to_ascii_lowercase()),
                metrics: metrics.map_or_else(Vec::new, |m| {
                    Metric::ALL.iter().map(|&k| (k, k.value(&m))).collect()
                }),
            }),
            Event::RunFailed {
                run, reason, file, ..
            } => journal.failed.push(FailedEntry {
                line,
                run: RunId::parse(&run),
                file: file.map(|f| normalize_path(&f, campaign_dir)),
                reason,
            }),
            _ => {}
        }
    }
    journal
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::journal::{Entry, FailureAction};

    fn line(event: Event, t: u64) -> String {
        let mut text = serde_json::to_string(&Entry {
            t_unix_ns: t,
            event,
        })
        .unwrap();
        text.push('\n');
        text
    }

    /// (The metrics themselves, journaled and cross-checked, are exercised by the campaign tests:
    /// `tests/campaign_sim.rs` asserts every figure agrees to the bit.)
    #[test]
    fn done_and_failed_lines_are_read_and_a_torn_last_line_is_noted() {
        let mut text = line(
            Event::RunDone {
                run: "a/road/run-01".into(),
                file: "/c/runs/a/road/run-01.mcap".into(),
                sha256: "AB".into(),
                metrics: None,
                summary: serde_json::Value::Null,
                oil_start_c: None,
                oil_end_c: None,
            },
            1,
        );
        // A run that failed before it left a recording keeps its id.
        text += &line(
            Event::RunFailed {
                run: "b/step/run-03".into(),
                attempt: 1,
                reason: "trip: tire-overload".into(),
                file: None,
                then: FailureAction::Skip,
            },
            2,
        );
        text += r#"{"t": "2026-01-01T00:00:00Z", "event": "run_do"#;
        let j = parse(text.as_bytes(), Path::new("/c"));
        assert_eq!(j.done.len(), 1);
        assert_eq!(j.done[0].file, "runs/a/road/run-01.mcap");
        assert_eq!(j.done[0].sha256.as_deref(), Some("ab"));
        assert!(j.done[0].metrics.is_empty());
        assert_eq!(j.failed.len(), 1);
        assert_eq!(j.failed[0].line, 2);
        let run = j.failed[0].run.as_ref().unwrap();
        assert_eq!((run.variant.as_str(), run.repeat), ("b", 3));
        assert_eq!(j.failed[0].reason, "trip: tire-overload");
        assert_eq!(j.notes.len(), 1);
        assert!(j.notes[0].contains("line 3"), "{}", j.notes[0]);
        assert!(j.notes[0].contains("cut short"), "{}", j.notes[0]);
    }

    #[test]
    fn a_journal_that_does_not_parse_is_a_note_naming_the_line() {
        let j = parse(
            b"{\"event\": \"run_done\", \"file\": \"x\"}\n",
            Path::new("/c"),
        );
        assert!(j.done.is_empty() && j.failed.is_empty());
        assert!(j.notes[0].contains("journal.jsonl:1"), "{}", j.notes[0]);
    }
}
