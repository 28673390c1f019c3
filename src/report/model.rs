//! The report as plain data: every run that entered the figures, the per-variant summaries, the
//! comparisons, and every run that did not enter them with the reason. Built by
//! [`super::analysis`], rendered by the documents, the exports and the plots; nothing here does
//! I/O.

use rig_core::metrics::{MetricComparison, RunMetrics, RunParams, RunSeries, VariantSummary};
use serde::Serialize;

/// Which run: the campaign's variant and excitation names (its folder names) and the repeat.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct RunId {
    pub variant: String,
    pub excitation: String,
    /// 1-based.
    pub repeat: u32,
}

impl RunId {
    /// Reads what [`Display`](std::fmt::Display) writes, `<variant>/<excitation>/run-NN` (the
    /// campaign journal's run ids).
    pub fn parse(id: &str) -> Option<Self> {
        let mut parts = id.split('/');
        let (variant, excitation, run) = (parts.next()?, parts.next()?, parts.next()?);
        let digits = run.strip_prefix("run-")?;
        if parts.next().is_some()
            || variant.is_empty()
            || excitation.is_empty()
            || digits.is_empty()
            || !digits.bytes().all(|b| b.is_ascii_digit())
        {
            return None;
        }
        Some(Self {
            variant: variant.to_string(),
            excitation: excitation.to_string(),
            repeat: digits.parse().ok()?,
        })
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}/{}/run-{:02}",
            self.variant, self.excitation, self.repeat
        )
    }
}

/// A recording whose metrics entered the report.
#[derive(Debug, Clone, PartialEq)]
pub struct UsedRun {
    pub id: RunId,
    /// Relative to the campaign folder.
    pub file: String,
    /// Of the file's bytes, lowercase hex.
    pub sha256: String,
    /// The excitation's `kind` from the metadata (`step`, `road`, ...).
    pub excitation_kind: String,
    /// What the metrics were computed with (window, static reference, k_t), from the metadata.
    pub params: RunParams,
    pub metrics: RunMetrics,
    /// The sensor series the metrics were computed from (for the plots).
    pub series: RunSeries,
}

/// A recording found under `runs/` that did not enter the figures.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Excluded {
    pub file: String,
    /// From the path (or the metadata), when either says.
    pub run: Option<RunId>,
    pub reason: String,
}

/// A run the journal says failed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FailedRun {
    pub run: Option<RunId>,
    pub file: Option<String>,
    pub reason: String,
    /// Line in `journal.jsonl`.
    pub journal_line: usize,
    /// A later attempt of the same run entered the figures.
    pub redone: bool,
}

/// One variant under one excitation.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub variant: String,
    pub excitation: String,
    /// Indices into [`Report::runs`], by repeat.
    pub runs: Vec<usize>,
    pub summary: VariantSummary,
    /// Index into [`Report::runs`] of the best run.
    pub best_run: usize,
}

/// One variant against the baseline under one excitation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub excitation: String,
    pub baseline: String,
    pub variant: String,
    pub metrics: Vec<MetricComparison>,
}

/// A figure the journal wrote at the end of a run that the recording does not give again.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Disagreement {
    pub file: String,
    pub metric: String,
    pub journal: Option<f64>,
    pub recomputed: Option<f64>,
}

/// The cross-check of the recordings against the journal.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct JournalCheck {
    /// Whether there was a journal at all.
    pub present: bool,
    /// Used runs whose journal entry carried metrics that were compared.
    pub runs_compared: usize,
    pub disagreements: Vec<Disagreement>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub campaign: String,
    /// Report order: the plan's, then any others by name.
    pub variants: Vec<String>,
    pub excitations: Vec<String>,
    /// The variant the others are compared against.
    pub baseline: Option<String>,
    /// Runs the plan asks for, when the plan could be read.
    pub planned_runs: Option<usize>,
    /// In report order: by excitation, variant, repeat.
    pub runs: Vec<UsedRun>,
    /// By excitation, then variant.
    pub groups: Vec<Group>,
    pub comparisons: Vec<Comparison>,
    pub excluded: Vec<Excluded>,
    pub failed: Vec<FailedRun>,
    /// Planned runs with no recording in the figures.
    pub missing: Vec<RunId>,
    pub journal: JournalCheck,
    /// Everything else the reader should know (disagreements, odd files, unreadable plan).
    pub warnings: Vec<String>,
}

impl Report {
    /// The group of a variant under an excitation.
    pub fn group(&self, excitation: &str, variant: &str) -> Option<&Group> {
        self.groups
            .iter()
            .find(|g| g.excitation == excitation && g.variant == variant)
    }

    /// The groups of one excitation, in variant order.
    pub fn groups_of<'a>(&'a self, excitation: &'a str) -> impl Iterator<Item = &'a Group> + 'a {
        self.groups
            .iter()
            .filter(move |g| g.excitation == excitation)
    }

    /// The excitation kind of an excitation's runs (the first run's), e.g. `road`.
    pub fn excitation_kind(&self, excitation: &str) -> Option<&str> {
        self.runs
            .iter()
            .find(|r| r.id.excitation == excitation)
            .map(|r| r.excitation_kind.as_str())
    }
}
