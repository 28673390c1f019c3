//! The campaign report: from a campaign folder's recordings to `report/report.md`, a
//! self-contained `report/report.html`, `report/metrics.csv`, `report/metrics.json` and
//! `report/plots/*.svg`.
//!
//! Every figure is recomputed from the MCAP recordings (`rig_core::metrics` over the `/sensors`
//! channel, with the window, static reference, k_t, static load and step time from the run
//! metadata; the tracking error from `/actuator/command` and `/actuator/status`). The journal
//! supplies the failed runs and the traceability (bench, clock, dates, the inputs' sha256) and is
//! cross-checked; the plan only supplies the order and the planned runs. A recording that is missing, cut short or unusable is
//! listed with the reason; it never stops the report. Generating twice from the same folder gives
//! byte-identical files.
//!
//! - [`folder`]: the folder layout; the one place that lists the disk.
//! - [`load`]: each recording to its metrics (reads files, on a few threads).
//! - [`journal`], [`plan`]: what the report reads from `journal.jsonl` and `plan.toml`.
//! - [`analysis`]: summaries, best runs, comparisons, cross-checks -> [`model::Report`], with
//!   [`significance`] (Welch's t-test), [`drift`] (a drift over the repeats larger than the
//!   difference between the variants is warned of), [`response`] (transmissibility and road input, on the
//!   pure [`spectra`]), [`tracking`] (the actuator's tracking error) and [`provenance`] (the
//!   traceability block). [`two_dof`]: the linear quarter car in closed form, the reference the
//!   resonances are checked against.
//! - [`content`]: the document (tables, notes), [`verdict`]: its first paragraph; [`figures`]: its
//!   plots; [`markdown`], [`html`], [`text`] render it.
//! - [`plots`]: SVG charts; [`export`]: CSV and JSON; [`present`]: labels, units, the number
//!   format; [`paper`]: the paper's Tables 6 and 7 and the designs they compare.

pub mod analysis;
pub mod content;
pub mod doc;
pub mod drift;
pub mod export;
pub mod figures;
pub mod folder;
pub mod html;
pub mod journal;
pub mod load;
pub mod markdown;
pub mod model;
pub mod paper;
pub mod plan;
pub mod plots;
pub mod present;
pub mod provenance;
pub mod response;
pub mod significance;
pub mod spectra;
pub mod text;
pub mod tracking;
pub mod two_dof;
pub mod verdict;

use std::path::{Path, PathBuf};

pub use model::Report;
pub use plots::PlotError;

/// How to generate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportOptions {
    /// Threads reading recordings; the default is the machine's available parallelism.
    pub threads: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

/// What was written, and what a caller should tell the operator; `rigd report --json` prints it
/// (docs/cli-json.md).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReportSummary {
    /// The report folder, `<campaign>/report/`.
    pub report_dir: PathBuf,
    /// `report/report.html`, self-contained.
    pub html: PathBuf,
    /// `report/report.md`.
    pub markdown: PathBuf,
    /// `report/metrics.csv`.
    pub csv: PathBuf,
    /// `report/metrics.json`.
    pub json: PathBuf,
    /// The plots written, `report/plots/*.svg`, in document order.
    pub plots: Vec<PathBuf>,
    /// Runs in the figures.
    pub runs_used: usize,
    /// Runs the plan asks for, when the plan could be read.
    pub runs_planned: Option<usize>,
    /// Recordings found but not used, failed attempts in the journal, planned runs missing.
    pub recordings_excluded: usize,
    /// Of those, the recordings left out because they are damaged or unusable.
    pub recordings_damaged: usize,
    /// Failed attempts the journal records.
    pub failed_attempts: usize,
    /// Planned runs with no recording in the figures.
    pub runs_missing: usize,
    /// Everything else the operator should know (also in the report itself).
    pub warnings: Vec<String>,
    /// Per excitation, the comparison of the key metrics as a plain-text table.
    pub comparison_text: String,
}

/// Why no report could be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The folder is not a campaign folder (no such directory, or none of plan, journal and runs).
    #[error("{path}: not a campaign folder: {reason}")]
    NotACampaign {
        /// The folder given.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// A file operation failed.
    #[error("{path}: cannot {action}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done (`list the folder`, `write the file`, ...).
        action: &'static str,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// `metrics.json` could not be serialised.
    #[error("cannot serialise metrics.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Generates the report of the campaign in `campaign_dir` into `campaign_dir/report/`.
pub fn generate(campaign_dir: &Path) -> Result<ReportSummary, ReportError> {
    generate_with(campaign_dir, &ReportOptions::default())
}

/// [`generate`] with `options` (e.g. the number of threads reading recordings).
pub fn generate_with(
    campaign_dir: &Path,
    options: &ReportOptions,
) -> Result<ReportSummary, ReportError> {
    let not_campaign = |reason: &str| ReportError::NotACampaign {
        path: campaign_dir.to_path_buf(),
        reason: reason.to_string(),
    };
    if !campaign_dir.is_dir() {
        return Err(not_campaign("no such directory"));
    }
    let absolute = std::fs::canonicalize(campaign_dir).map_err(|source| ReportError::Io {
        path: campaign_dir.to_path_buf(),
        action: "resolve the path",
        source,
    })?;
    let listing = folder::scan(campaign_dir).map_err(|(path, source)| ReportError::Io {
        path,
        action: "list the folder",
        source,
    })?;
    if listing.plan.is_none()
        && listing.journal.is_none()
        && !campaign_dir.join(folder::RUNS_DIR).is_dir()
    {
        return Err(not_campaign(
            "it has no plan.toml, no journal.jsonl and no runs/ folder",
        ));
    }

    let loaded = load::load_all(&listing.files, options.threads);
    let report = analysis::analyse(analysis::Inputs {
        folder_name: absolute.file_name().map_or_else(
            || "campaign".to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        plan: listing.plan.as_deref().map(plan::parse),
        journal: listing
            .journal
            .as_deref()
            .map(|text| journal::parse(text.as_bytes(), &absolute)),
        loaded,
        notes: listing.notes,
        plan_sha256: listing.plan_sha256,
        inputs: listing.inputs,
    });
    let document = content::build(&report);

    let report_dir = campaign_dir.join(folder::REPORT_DIR);
    let plots_dir = report_dir.join(folder::PLOTS_DIR);
    create_dir(&plots_dir)?;
    let mut plots = Vec::new();
    for figure in document.figures() {
        let path = plots_dir.join(&figure.file);
        write_file(&path, figure.svg.as_bytes())?;
        plots.push(path);
    }
    remove_stale_plots(&plots_dir, &plots)?;

    let title = content::title(&report);
    let summary = ReportSummary {
        html: report_dir.join("report.html"),
        markdown: report_dir.join("report.md"),
        csv: report_dir.join("metrics.csv"),
        json: report_dir.join("metrics.json"),
        report_dir,
        plots,
        runs_used: report.runs.len(),
        runs_planned: report.planned_runs,
        recordings_excluded: report.excluded.len(),
        recordings_damaged: report.excluded.iter().filter(|e| e.damaged).count(),
        failed_attempts: report.failed.len(),
        runs_missing: report.missing.len(),
        warnings: report.warnings.clone(),
        comparison_text: text::comparison_tables(&report),
    };
    write_file(&summary.csv, export::metrics_csv(&report).as_bytes())?;
    write_file(&summary.json, export::metrics_json(&report)?.as_bytes())?;
    write_file(&summary.markdown, markdown::render(&document).as_bytes())?;
    write_file(&summary.html, html::render(&title, &document).as_bytes())?;
    Ok(summary)
}

fn create_dir(path: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        action: "create the folder",
        source,
    })
}

/// Writes through a temporary file and a rename, so a reader never sees half a file.
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|source| ReportError::Io {
        path: tmp.clone(),
        action: "write the file",
        source,
    })?;
    std::fs::rename(&tmp, path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        action: "rename the written file into place",
        source,
    })
}

/// Removes `.svg` files in `plots/` that this generation did not write (a plot of a variant or
/// excitation the folder no longer has), so the folder matches the report.
fn remove_stale_plots(plots_dir: &Path, written: &[PathBuf]) -> Result<(), ReportError> {
    let io = |source| ReportError::Io {
        path: plots_dir.to_path_buf(),
        action: "list the plots folder",
        source,
    };
    for entry in std::fs::read_dir(plots_dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.extension().is_some_and(|e| e == "svg") && !written.contains(&path) {
            std::fs::remove_file(&path).map_err(|source| ReportError::Io {
                path: path.clone(),
                action: "remove a stale plot",
                source,
            })?;
        }
    }
    Ok(())
}
