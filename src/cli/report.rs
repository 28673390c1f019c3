//! `rigd report <campaign-dir>`: (re)generates the campaign's report from its recordings and
//! prints where it is and the comparison of the key metrics.

use std::path::PathBuf;

use crate::report::{self, ReportError, ReportSummary};

/// Arguments of `rigd report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// The campaign folder (`campaigns/<name>`: plan.toml, journal.jsonl, runs/).
    #[arg(value_name = "CAMPAIGN_DIR")]
    pub campaign_dir: PathBuf,
}

/// Runs `rigd report`: generates the campaign's report into its `report/` folder.
pub fn run(args: &ReportArgs) -> Result<ReportSummary, ReportError> {
    report::generate(&args.campaign_dir)
}

/// What `rigd report` prints on success: where the report is, the counts, the warnings and the
/// comparison tables.
pub fn describe(summary: &ReportSummary) -> String {
    let mut out = format!("report: {}\n", summary.html.display());
    out.push_str(&format!(
        "        {} (and metrics.csv, metrics.json, {} plot(s))\n",
        summary.markdown.display(),
        summary.plots.len()
    ));
    let planned = summary
        .runs_planned
        .map_or(String::new(), |n| format!(" of {n} planned"));
    out.push_str(&format!(
        "runs in the figures: {}{planned}; recordings not used: {}; failed attempts: {}; planned \
         runs missing: {}\n",
        summary.runs_used,
        summary.recordings_excluded,
        summary.failed_attempts,
        summary.runs_missing
    ));
    for w in &summary.warnings {
        out.push_str(&format!("warning: {w}\n"));
    }
    if !summary.comparison_text.is_empty() {
        out.push('\n');
        out.push_str(&summary.comparison_text);
    }
    out
}
