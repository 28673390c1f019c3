//! Starting and resuming a campaign, up to the point where the runner takes over: the folder
//! created and the plan frozen into it (start), or the frozen plan and its inputs checked against
//! the journal, the journal read (its torn tail cut off), and what is on disk looked at (resume).
//! Both give a [`Session`]: the plan to run from (always the frozen copy), the journal to append
//! to, the campaign clock, and the [`Resumption`] to execute.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rig_core::config::ConfigError;

use super::clock::{CampaignClock, wall_now_ns};
use super::folder::{self, FolderError, JOURNAL_FILE, PLAN_FILE};
use super::hooks::CrashHooks;
use super::journal::{self, ClockKind, Entry, Event, JournalError, JournalWriter};
use super::plan_load::{Plan, load_plan};
use super::resume::{ResumeError, Resumption, resume, start_line};

impl Session {
    /// A control handle for this campaign, and the runner's end of it.
    pub fn control(&self) -> (super::control::CampaignControl, super::control::ControlLink) {
        super::control::channel(&self.plan.name, self.plan.runs().len() as u32)
    }
}

/// The `bench` a journal names for the simulated bench.
pub const SIMULATED_BENCH: &str = "simulated";

/// A campaign ready to run.
#[derive(Debug)]
pub struct Session {
    /// The campaign folder.
    pub dir: PathBuf,
    /// The plan, loaded from the folder's frozen `plan.toml`.
    pub plan: Arc<Plan>,
    /// The journal, open for appending and locked by this process.
    pub journal: JournalWriter,
    /// The campaign clock (a resumed virtual campaign continues from the journal's last `t`).
    pub clock: CampaignClock,
    /// What the runner is to do: runs kept, to redo, to make, and the rest owed.
    pub resumption: Resumption,
    /// [`SIMULATED_BENCH`] or the CAN interface, as journaled when the campaign started.
    pub bench: String,
    /// Whether this is a resume of an existing campaign.
    pub resumed: bool,
}

/// A campaign cannot be started or resumed.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The plan (or the frozen plan) does not load or check.
    #[error(transparent)]
    Plan(#[from] ConfigError),
    /// The campaign folder cannot be made, frozen into or read.
    #[error(transparent)]
    Folder(#[from] FolderError),
    /// The journal cannot be read, created, locked or appended to.
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// The disk where the campaign's recordings go cannot hold those still to make (with the
    /// rig config's reserve): the numbers.
    #[error("{0}")]
    Disk(String),
    /// The journal does not fit the plan.
    #[error("{}: {source}", journal.display())]
    Resume {
        /// The journal file.
        journal: PathBuf,
        /// What does not fit.
        source: ResumeError,
    },
    /// The folder lacks the frozen plan or the journal.
    #[error("{}: not a campaign folder: it has no {missing}", dir.display())]
    NotACampaign {
        /// The folder.
        dir: PathBuf,
        /// The missing file's name ([`PLAN_FILE`] or [`JOURNAL_FILE`]).
        missing: &'static str,
    },
    /// The frozen `plan.toml` no longer has the sha256 the journal's first line gives.
    #[error(
        "{}: the frozen plan was changed after the campaign started (sha256 {found}, the journal \
         says {journaled}); a campaign resumes only with the plan it started with",
        path.display()
    )]
    PlanChanged {
        /// The frozen plan file.
        path: PathBuf,
        /// The sha256 the journal gives (hex).
        journaled: String,
        /// The file's sha256 now (hex).
        found: String,
    },
    /// A copied input is missing or no longer has the sha256 the journal's first line gives.
    #[error(
        "{}: this input of the frozen plan {}; a campaign resumes only with the inputs it started with",
        path.display(),
        match found { Some(f) => format!("was changed (sha256 {f}, the journal says {journaled})"), None => "is missing".to_string() }
    )]
    InputChanged {
        /// The input file.
        path: PathBuf,
        /// The sha256 the journal gives (hex).
        journaled: String,
        /// The file's sha256 now (hex), or `None` if it is missing.
        found: Option<String>,
    },
}

/// Starts a campaign from the plan at `plan_path`: creates its folder under `out_root`,
/// freezes the plan and writes the journal's first line. `bench` is [`SIMULATED_BENCH`] or a
/// CAN interface; `None` is the rig config's interface.
pub fn start(
    plan_path: &Path,
    out_root: &Path,
    clock: ClockKind,
    bench: Option<&str>,
    hooks: CrashHooks,
) -> Result<Session, SessionError> {
    start_plan(load_plan(plan_path)?, out_root, clock, bench, hooks)
}

/// [`start`] with the plan already loaded (the daemon loads it from the text a client sent).
pub fn start_plan(
    source: Plan,
    out_root: &Path,
    clock: ClockKind,
    bench: Option<&str>,
    hooks: CrashHooks,
) -> Result<Session, SessionError> {
    let bench = bench.map_or_else(|| source.rig.can.interface.clone(), str::to_string);
    let all = 0..source.runs().len() as u32;
    check_disk(&source, out_root, all)?;
    let now_ns = wall_now_ns();
    let dir = folder::create_folder(out_root, &source.name, now_ns)?;
    let frozen = folder::freeze(&source, &dir)?;
    // From here on the campaign runs from the frozen copy, as a resume would.
    let plan = Arc::new(load_plan(&dir.join(PLAN_FILE))?);
    let clock = match clock {
        ClockKind::Wall => CampaignClock::wall(),
        ClockKind::Virtual => CampaignClock::virtual_from(now_ns),
    };
    let mut journal = JournalWriter::create(&dir.join(JOURNAL_FILE), hooks)?;
    let runs = plan.runs();
    let first = Entry {
        t_unix_ns: clock.now_ns(),
        event: Event::CampaignStarted {
            campaign: plan.name.clone(),
            plan_sha256: frozen.plan_sha256,
            inputs: frozen.inputs,
            source: source.path.display().to_string(),
            runs: runs.len() as u32,
            clock: clock.kind(),
            bench: bench.clone(),
        },
    };
    journal.append(&first)?;
    let resumption = resume(
        &runs,
        &[first],
        None,
        &BTreeMap::new(),
        plan.rest_s,
        clock.now_ns(),
    )
    .map_err(|source| SessionError::Resume {
        journal: dir.join(JOURNAL_FILE),
        source,
    })?;
    Ok(Session {
        dir,
        plan,
        journal,
        clock,
        resumption,
        bench,
        resumed: false,
    })
}

/// What a campaign folder holds, read and checked, without changing anything: for `status`,
/// and the first half of [`resume_session`].
#[derive(Debug)]
pub struct Inspection {
    /// The campaign folder.
    pub dir: PathBuf,
    /// The frozen plan, loaded.
    pub plan: Arc<Plan>,
    /// The journal, read (its torn tail, if any, set aside).
    pub parsed: journal::Parsed,
    /// The clock the campaign started on.
    pub clock: ClockKind,
    /// [`SIMULATED_BENCH`] or the CAN interface, as journaled when the campaign started.
    pub bench: String,
    /// What a resume would do now.
    pub resumption: Resumption,
    /// Another process runs this campaign now (it holds the journal's lock).
    pub running_elsewhere: bool,
    /// Abandoned by the operator since it was last started or resumed.
    pub abandoned: bool,
}

/// Whether the journal's last start, resume or abandon is an abandon.
pub fn is_abandoned(entries: &[Entry]) -> bool {
    journal::last_verdict(entries, |e| match e {
        Event::CampaignAbandoned { .. } => Some(true),
        Event::CampaignStarted { .. } | Event::CampaignResumed { .. } => Some(false),
        _ => None,
    })
}

/// Journals that the operator abandons the unfinished campaign in `dir` (see
/// [`Event::CampaignAbandoned`]). Refused while another process runs it (the journal's lock).
pub fn abandon(dir: &Path, reason: &str, hooks: CrashHooks) -> Result<(), SessionError> {
    let inspection = inspect(dir)?;
    let mut journal = reopen_journal(dir, &inspection, hooks)?;
    // On the campaign's clock, never before its last line (a virtual clock may be ahead).
    let t_unix_ns = match inspection.clock {
        ClockKind::Wall => wall_now_ns().max(inspection.resumption.last_t_ns),
        ClockKind::Virtual => inspection.resumption.last_t_ns,
    };
    journal.append(&Entry {
        t_unix_ns,
        event: Event::CampaignAbandoned {
            reason: reason.to_string(),
        },
    })?;
    Ok(())
}

/// Reads a campaign folder and works out what resuming it would do (no file is changed).
pub fn inspect(dir: &Path) -> Result<Inspection, SessionError> {
    let (plan_path, journal_path) = (dir.join(PLAN_FILE), dir.join(JOURNAL_FILE));
    for (path, missing) in [(&plan_path, PLAN_FILE), (&journal_path, JOURNAL_FILE)] {
        if !path.is_file() {
            return Err(SessionError::NotACampaign {
                dir: dir.to_path_buf(),
                missing,
            });
        }
    }
    let parsed = journal::read(&journal_path)?;
    let resume_error = |source| SessionError::Resume {
        journal: journal_path.clone(),
        source,
    };
    let Event::CampaignStarted {
        plan_sha256,
        inputs,
        clock,
        bench,
        ..
    } = &start_line(&parsed.entries).map_err(resume_error)?.event
    else {
        unreachable!("start_line returns a campaign_started line");
    };
    let found = folder::sha256_file(&plan_path)?;
    if &found != plan_sha256 {
        return Err(SessionError::PlanChanged {
            path: plan_path,
            journaled: plan_sha256.clone(),
            found,
        });
    }
    for (rel, journaled) in inputs {
        let path = dir.join(rel);
        let found = path
            .is_file()
            .then(|| folder::sha256_file(&path))
            .transpose()?;
        if found.as_ref() != Some(journaled) {
            return Err(SessionError::InputChanged {
                path,
                journaled: journaled.clone(),
                found,
            });
        }
    }
    let (clock, bench) = (*clock, bench.clone());
    let plan = Arc::new(load_plan(&plan_path)?);
    let runs = plan.runs();
    let mut files = BTreeMap::new();
    for run in &runs {
        files.insert(run.index, folder::run_files(dir, run)?);
    }
    let last_t = parsed.entries.last().map_or(0, |e| e.t_unix_ns);
    let now_ns = match clock {
        ClockKind::Wall => wall_now_ns(),
        ClockKind::Virtual => last_t,
    };
    let resumption = resume(
        &runs,
        &parsed.entries,
        parsed.torn.as_ref(),
        &files,
        plan.rest_s,
        now_ns,
    )
    .map_err(resume_error)?;
    let abandoned = is_abandoned(&parsed.entries);
    Ok(Inspection {
        dir: dir.to_path_buf(),
        plan,
        parsed,
        clock,
        bench,
        resumption,
        running_elsewhere: journal::held_elsewhere(&journal_path),
        abandoned,
    })
}

/// Takes a stopped or killed campaign over: checks it, cuts a torn journal line off and
/// journals the resume. The runner then journals what resume found and does.
pub fn resume_session(dir: &Path, hooks: CrashHooks) -> Result<Session, SessionError> {
    let inspection = inspect(dir)?;
    let pending = inspection.resumption.pending.iter().copied();
    check_disk(&inspection.plan, dir, pending)?;
    let mut journal = reopen_journal(dir, &inspection, hooks)?;
    let clock = match inspection.clock {
        ClockKind::Wall => CampaignClock::wall(),
        ClockKind::Virtual => CampaignClock::virtual_from(inspection.resumption.last_t_ns),
    };
    journal.append(&Entry {
        t_unix_ns: clock.now_ns(),
        event: Event::CampaignResumed {
            clock: clock.kind(),
            bench: inspection.bench.clone(),
        },
    })?;
    Ok(Session {
        dir: inspection.dir,
        plan: inspection.plan,
        journal,
        clock,
        resumption: inspection.resumption,
        bench: inspection.bench,
        resumed: true,
    })
}

/// Whether the disk holding `dir` has room for the recordings of `runs` of `plan`, with the rig
/// config's reserve left free; checked before a campaign starts or resumes, as before each run.
fn check_disk(
    plan: &Plan,
    dir: &Path,
    runs: impl ExactSizeIterator<Item = u32>,
) -> Result<(), SessionError> {
    let what = format!("the campaign's {} recordings still to make", runs.len());
    let bytes = plan.recording_bytes(runs);
    let reserve_mb = plan.rig.preflight.min_free_disk_mb;
    crate::run::budget::check_disk(dir, bytes, reserve_mb, &what).map_err(SessionError::Disk)
}

/// The journal of an inspected campaign, opened for appending after its last whole line (a torn
/// last line is cut off), with its lock taken.
fn reopen_journal(
    dir: &Path,
    inspection: &Inspection,
    hooks: CrashHooks,
) -> Result<JournalWriter, SessionError> {
    let complete_len = inspection
        .parsed
        .torn
        .as_ref()
        .map_or_else(|| journal_len(dir), |t| Ok(t.offset))?;
    Ok(JournalWriter::reopen(
        &dir.join(JOURNAL_FILE),
        complete_len,
        hooks,
    )?)
}

fn journal_len(dir: &Path) -> Result<u64, SessionError> {
    let path = dir.join(JOURNAL_FILE);
    std::fs::metadata(&path).map(|m| m.len()).map_err(|source| {
        SessionError::Journal(JournalError::Io {
            path,
            action: "read the journal's length",
            source,
        })
    })
}
