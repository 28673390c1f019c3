//! The report as plain data: every run that entered the figures, the per-variant summaries, the
//! comparisons and their significance, the frequency responses, the traceability, and every run
//! that did not enter them with the reason. Built by
//! [`super::analysis`], rendered by the documents, the exports and the plots; nothing here does
//! I/O.

use std::ops::Range;

use rig_core::metrics::{
    Metric, MetricComparison, RunMetrics, RunParams, RunSeries, VariantSummary,
};
use serde::Serialize;

use super::provenance::Traceability;
use super::response::{Response, RoadInput};
use super::significance::WelchTest;
use super::tracking::Tracking;
use crate::record::RunMetadata;

/// Which run: the campaign's variant and excitation names (its folder names) and the repeat.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct RunId {
    /// The variant's name.
    pub variant: String,
    /// The excitation's name in the plan.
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
    /// Which run.
    pub id: RunId,
    /// Relative to the campaign folder.
    pub file: String,
    /// Of the file's bytes, lowercase hex.
    pub sha256: String,
    /// The excitation's `kind` from the metadata (`step`, `road`, ...).
    pub excitation_kind: String,
    /// What the metrics were computed with (window, static reference, k_t), from the metadata.
    pub params: RunParams,
    /// The metrics recomputed from the recording's `/sensors`.
    pub metrics: RunMetrics,
    /// The sensor series the metrics were computed from (for the plots).
    pub series: RunSeries,
    /// The actuator's tracking error over the window, when the recording has its commands and
    /// status reports.
    pub tracking: Option<Tracking>,
    /// What the recording says about its run (rig, variant and its constants, excitation and its
    /// parameters, software).
    pub metadata: RunMetadata,
    /// The strut's oil temperature at the run's start: the recording's first valid
    /// `/oil_temperature` reading (in the preflight), degC; `None` for a bench without the sensor
    /// or with it flagged invalid.
    pub oil_start_c: Option<f64>,
}

impl UsedRun {
    /// The series' indices of the run's excitation window (as `run_metrics` took them).
    pub fn window_range(&self) -> Range<usize> {
        let s = &self.series;
        let start = ((self.params.window.start_s - s.t0_s) * s.sample_rate_hz - 1e-6)
            .ceil()
            .max(0.0) as usize;
        let len = s.body_acceleration_mps2.len();
        start.min(len)..(start + self.metrics.samples).min(len)
    }
}

/// A recording found under `runs/` that did not enter the figures.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Excluded {
    /// The recording, relative to the campaign folder.
    pub file: String,
    /// From the path (or the metadata), when either says.
    pub run: Option<RunId>,
    /// Why it was left out (cut short, unreadable, not in the plan, a later attempt used, ...).
    pub reason: String,
    /// Left out because it is damaged or unusable (unreadable, cut short under its final name,
    /// no metrics), not because the campaign set it aside (an interrupted attempt, a `.partial`):
    /// `rigd report` then exits 2.
    #[serde(skip)]
    pub damaged: bool,
}

/// A run the journal says failed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FailedRun {
    /// Which run, when the journal line names one that parses.
    pub run: Option<RunId>,
    /// Where the failed run's recording was moved, relative to the campaign folder, if it left one.
    pub file: Option<String>,
    /// Why it failed, as journaled.
    pub reason: String,
    /// Line in `journal.jsonl`.
    pub journal_line: usize,
    /// A later attempt of the same run entered the figures.
    pub redone: bool,
}

/// One variant under one excitation.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The variant's name.
    pub variant: String,
    /// The excitation's name.
    pub excitation: String,
    /// Indices into [`Report::runs`], by repeat.
    pub runs: Vec<usize>,
    /// The metrics over its repeats: means, spreads, the best run.
    pub summary: VariantSummary,
    /// Index into [`Report::runs`] of the best run.
    pub best_run: usize,
}

/// One variant against the baseline under one excitation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The excitation's name.
    pub excitation: String,
    /// The baseline variant's name (`original` if there is one, else the plan's first variant).
    pub baseline: String,
    /// The variant compared.
    pub variant: String,
    /// Each metric both have, in `Metric::ALL` order.
    pub metrics: Vec<MetricComparison>,
    /// Per metric of `metrics`, Welch's test of the baseline's repeats against the variant's.
    pub tests: Vec<MetricTest>,
}

/// Whether one metric's difference between two variants is larger than the repeats' spread.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricTest {
    /// The metric.
    pub metric: Metric,
    /// Welch's t-test of baseline against variant, when both have a spread.
    pub welch: Option<WelchTest>,
    /// Why there is no test, when there is none.
    pub not_tested: Option<String>,
}

/// A figure the journal wrote at the end of a run that the recording does not give again.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Disagreement {
    /// The recording, relative to the campaign folder.
    pub file: String,
    /// The metric's name (`body_acceleration_rms_mps2`, ...).
    pub metric: String,
    /// The value the journal's `run_done` line gives, if any.
    pub journal: Option<f64>,
    /// The value recomputed from the recording, if any.
    pub recomputed: Option<f64>,
}

/// The cross-check of the recordings against the journal.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct JournalCheck {
    /// Whether there was a journal at all.
    pub present: bool,
    /// Used runs whose journal entry carried metrics that were compared.
    pub runs_compared: usize,
    /// The metrics that do not agree, run by run.
    pub disagreements: Vec<Disagreement>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The campaign's name: the plan's, else the folder's name.
    pub campaign: String,
    /// Report order: the plan's, then any others by name.
    pub variants: Vec<String>,
    /// Report order, as for `variants`.
    pub excitations: Vec<String>,
    /// The variant the others are compared against.
    pub baseline: Option<String>,
    /// Runs the plan asks for, when the plan could be read.
    pub planned_runs: Option<usize>,
    /// In report order: by excitation, variant, repeat.
    pub runs: Vec<UsedRun>,
    /// By excitation, then variant.
    pub groups: Vec<Group>,
    /// Each variant against the baseline, by excitation, then variant; empty without a baseline.
    pub comparisons: Vec<Comparison>,
    /// Recordings found that are not in the figures, with why.
    pub excluded: Vec<Excluded>,
    /// Failed attempts the journal records, in journal order.
    pub failed: Vec<FailedRun>,
    /// Planned runs with no recording in the figures.
    pub missing: Vec<RunId>,
    /// The cross-check of the recordings against the journal.
    pub journal: JournalCheck,
    /// Everything else the reader should know (disagreements, odd files, unreadable plan).
    pub warnings: Vec<String>,
    /// For sweeps and roads, each variant's transmissibility, by excitation, then variant.
    pub responses: Vec<Response>,
    /// For roads, each variant's input PSD and its ISO 8608 fit, by excitation, then variant.
    pub road_inputs: Vec<RoadInput>,
    /// Bench, clock, dates, software and the inputs' sha256.
    pub traceability: Traceability,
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

    /// The response of a variant under an excitation, if it has one.
    pub fn response(&self, excitation: &str, variant: &str) -> Option<&Response> {
        self.responses
            .iter()
            .find(|r| r.excitation == excitation && r.variant == variant)
    }

    /// The excitation kind of an excitation's runs (the first run's), e.g. `road`.
    pub fn excitation_kind(&self, excitation: &str) -> Option<&str> {
        self.runs
            .iter()
            .find(|r| r.id.excitation == excitation)
            .map(|r| r.excitation_kind.as_str())
    }
}
