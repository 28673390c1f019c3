//! Finding the unfinished campaign in the state directory, for `GET /status` (offered for resume)
//! and for `POST /campaigns` (refused over it): every folder under `<state-dir>/campaigns/` with a
//! journal is inspected (`rigd::campaign::inspect`, which changes nothing), and the most recently
//! written unfinished one is chosen, a resumable one before one that cannot be resumed.
//!
//! A campaign whose journal says it is finished (done, or abandoned by the operator) is not
//! inspected: the journal alone decides, and its recordings are not read. The daemon's start thus
//! costs a journal read per finished campaign, not a checksum of every recording it ever made
//! (a finished campaign's recordings are checked where they are used: `rigd campaign status`,
//! `rigd report`, a resume). A done campaign whose recording was damaged afterwards is therefore
//! not offered for resume; `rigd campaign resume <folder>` redoes that run if asked.
//!
//! Inspecting an unfinished one reads and checksums its inputs and recordings, and the status is
//! asked for every couple of seconds: each folder's findings are kept until its journal or frozen
//! plan changes on disk, except a finding that comes from the operating system failing (no
//! descriptor or memory left, an I/O error) rather than from the folder's content: that one is
//! looked at again on the next scan, so that a passing shortage never makes a campaign
//! unresumable until the daemon restarts. Whether another process holds a journal's lock is
//! looked at every time, since a killed process releases it without writing anything.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::SystemTime;

use crate::campaign::folder::{JOURNAL_FILE, PLAN_FILE};
use crate::campaign::journal::{self, held_elsewhere};
use crate::campaign::launch::state_of;
use crate::campaign::resume::says_done;
use crate::campaign::session::is_abandoned;
use crate::campaign::{Inspection, SessionError, inspect};

use super::super::api::Interrupted;

/// What a campaign folder says, as far as resuming goes.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// The campaign's id: its folder's name.
    pub id: String,
    /// The campaign folder.
    pub dir: PathBuf,
    /// `None`: every run is made; nothing to resume.
    pub unfinished: Option<Unfinished>,
}

/// A campaign with runs left to make (or whose folder cannot be read).
#[derive(Debug, Clone, PartialEq)]
pub struct Unfinished {
    /// Runs completed (kept by a resume).
    pub completed_runs: u32,
    /// Runs in the plan.
    pub total_runs: u32,
    /// What a resume would do.
    pub detail: String,
    /// Why it cannot be resumed here, if it cannot (read without the journal lock's state).
    pub blocked: Option<String>,
}

/// Decides whether an inspected campaign can be resumed by this daemon: `Some(why not)`.
pub type Veto<'a> = &'a (dyn Fn(&Inspection) -> Option<String> + Sync);

/// How a folder is inspected: [`inspect`], or in a test one that fails as the system can.
pub type Inspect = Box<dyn Fn(&Path) -> Result<Inspection, SessionError> + Send + Sync>;

/// What [`examine`] found, and whether it may be kept until the folder changes.
#[derive(Debug, Clone, PartialEq)]
pub struct Examined {
    /// The finding.
    pub finding: Finding,
    /// `false` when it comes from the operating system failing, not from the folder (see the
    /// module docs): it is not kept.
    pub lasting: bool,
}

/// Looks at `dir` (see the module docs) with `inspect` ([`inspect`] but in a test); `veto` adds
/// this daemon's own conditions (its bench, its rig config).
pub fn examine(
    dir: &Path,
    veto: Veto<'_>,
    inspect: &(dyn Fn(&Path) -> Result<Inspection, SessionError> + Sync),
) -> Examined {
    let id = super::folder_name(dir);
    let settled = |unfinished| Examined {
        finding: Finding {
            id: id.clone(),
            dir: dir.to_path_buf(),
            unfinished,
        },
        lasting: true,
    };
    // The journal alone says a campaign is finished; an unreadable one is left to `inspect`,
    // which says why.
    if let Ok(parsed) = journal::read(&dir.join(JOURNAL_FILE))
        && (says_done(&parsed.entries) || is_abandoned(&parsed.entries))
    {
        return settled(None);
    }
    let unfinished = match inspect(dir) {
        Err(e) => {
            let lasting = !from_the_system(&e);
            return Examined {
                lasting,
                ..settled(Some(Unfinished {
                    completed_runs: 0,
                    total_runs: 0,
                    detail: String::new(),
                    blocked: Some(format!("it cannot be read: {e}")),
                }))
            };
        }
        // Done, or abandoned by the operator: nothing to offer.
        Ok(i) if i.resumption.pending.is_empty() || i.abandoned => None,
        Ok(mut i) => Some(Unfinished {
            completed_runs: i.resumption.completed.len() as u32,
            total_runs: i.plan.runs().len() as u32,
            // The journal's lock is looked at on every scan, not kept with the findings.
            detail: {
                i.running_elsewhere = false;
                describe(&i)
            },
            blocked: veto(&i),
        }),
    };
    settled(unfinished)
}

/// Whether `e` comes from the operating system failing (a descriptor, memory, the disk) rather
/// than from what the folder holds: an I/O error anywhere in its chain, other than the refusals of
/// `rig_core::input_file` (not a regular file, too large: `InvalidInput`; not UTF-8:
/// `InvalidData`), which are about the file.
fn from_the_system(e: &SessionError) -> bool {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(s) = source {
        if let Some(io) = s.downcast_ref::<std::io::Error>() {
            use std::io::ErrorKind::{InvalidData, InvalidInput};
            return !matches!(io.kind(), InvalidInput | InvalidData);
        }
        source = s.source();
    }
    false
}

/// `stopped by the operator: 2 of 4 runs done, 0 skipped, 2 to make; next optimized/step/run-01`.
pub fn describe(i: &Inspection) -> String {
    let r = &i.resumption;
    let runs = i.plan.runs();
    let mut text = format!(
        "{}: {} of {} runs done, {} skipped, {} to make",
        state_of(i),
        r.completed.len(),
        runs.len(),
        r.skipped.len(),
        r.pending.len()
    );
    if let Some(run) = r.pending.first().and_then(|&k| runs.get(k as usize)) {
        text.push_str(&format!("; next {}", run.id));
    }
    if !r.moves.is_empty() {
        text.push_str(&format!(
            "; {} file(s) of an interrupted run are moved aside first",
            r.moves.len()
        ));
    }
    text
}

/// When a folder was last changed, as far as its findings go.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Stamp {
    journal_len: u64,
    journal_modified: Option<SystemTime>,
    plan_modified: Option<SystemTime>,
}

fn stamp(dir: &Path) -> Option<Stamp> {
    let journal = std::fs::metadata(dir.join(JOURNAL_FILE)).ok()?;
    Some(Stamp {
        journal_len: journal.len(),
        journal_modified: journal.modified().ok(),
        plan_modified: std::fs::metadata(dir.join(PLAN_FILE))
            .and_then(|m| m.modified())
            .ok(),
    })
}

/// How candidates are ranked, the largest winning: resumable first, then the journal written
/// last, then the folder name.
type Rank = (bool, Option<SystemTime>, String);

/// The findings of every campaign folder, kept until the folder changes.
pub struct Scanner {
    seen: Mutex<BTreeMap<PathBuf, (Stamp, Finding)>>,
    inspect: Inspect,
}

impl Default for Scanner {
    fn default() -> Self {
        Self::with_inspect(Box::new(inspect))
    }
}

impl std::fmt::Debug for Scanner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scanner").finish_non_exhaustive()
    }
}

impl Scanner {
    /// A scanner that inspects folders with `inspect` (a test's stand-in for [`inspect`]).
    pub fn with_inspect(inspect: Inspect) -> Self {
        Self {
            seen: Mutex::default(),
            inspect,
        }
    }

    /// The unfinished campaign to offer under `root`, if any (see the module docs).
    pub fn find(&self, root: &Path, veto: Veto<'_>) -> Result<Option<Interrupted>, String> {
        let entries = match std::fs::read_dir(root) {
            Ok(e) => e,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(format!("{}: cannot list: {e}", root.display())),
        };
        let mut seen = self.seen.lock().unwrap_or_else(|p| p.into_inner());
        let mut kept = BTreeMap::new();
        let mut best: Option<(Rank, Interrupted)> = None;
        for entry in entries.flatten() {
            let dir = entry.path();
            let Some(stamp) = stamp(&dir) else { continue };
            let (finding, lasting) = match seen.remove(&dir) {
                Some((s, f)) if s == stamp => (f, true),
                _ => {
                    let e = examine(&dir, veto, self.inspect.as_ref());
                    (e.finding, e.lasting)
                }
            };
            if let Some(u) = &finding.unfinished {
                let blocked = if held_elsewhere(&dir.join(JOURNAL_FILE)) {
                    Some("another rigd process runs it now (it holds its journal's lock)".into())
                } else {
                    u.blocked.clone()
                };
                let interrupted = Interrupted {
                    id: finding.id.clone(),
                    dir: dir.clone(),
                    resumable: blocked.is_none(),
                    completed_runs: u.completed_runs,
                    total_runs: u.total_runs,
                    detail: match blocked {
                        None => u.detail.clone(),
                        Some(why) if u.detail.is_empty() => format!("cannot be resumed: {why}"),
                        Some(why) => format!("{}; cannot be resumed: {why}", u.detail),
                    },
                };
                let key = (
                    interrupted.resumable,
                    stamp.journal_modified,
                    finding.id.clone(),
                );
                if best.as_ref().is_none_or(|(k, _)| key > *k) {
                    best = Some((key, interrupted));
                }
            }
            if lasting {
                kept.insert(dir, (stamp, finding));
            }
        }
        *seen = kept;
        Ok(best.map(|(_, i)| i))
    }
}
