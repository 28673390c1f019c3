//! `rigd report <campaign-dir>`: (re)generates the campaign's report from its recordings and
//! prints where it is and the comparison of the key metrics (with `--json`: [`ReportSummary`]).

use std::path::PathBuf;
use std::process::ExitCode;

use crate::cli::exit;

use crate::report::{self, ReportError, ReportSummary};

/// Arguments of `rigd report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// The campaign folder (`campaigns/<name>`: plan.toml, journal.jsonl, runs/).
    #[arg(value_name = "CAMPAIGN_DIR")]
    pub campaign_dir: PathBuf,
    /// Print what was written as one JSON object on stdout (schema: docs/cli-json.md,
    /// `ReportSummary`) instead of the text.
    #[arg(long)]
    pub json: bool,
}

/// `rigd report` as a command: generates the report, prints [`describe`]'s text, says on stderr
/// what was left out, and gives the exit code.
pub fn main(args: &ReportArgs) -> ExitCode {
    match run(args) {
        Ok(summary) => {
            let text = if args.json {
                crate::cli::json::document(&summary)
            } else {
                describe(&summary)
            };
            let _ = std::io::Write::write_all(&mut rig_core::stdout::stdout(), text.as_bytes());
            if summary.recordings_damaged > 0 {
                eprintln!(
                    "rigd report: {} recording(s) damaged or unusable, left out of the figures \
                     (the report lists them): {}",
                    summary.recordings_damaged,
                    summary.html.display()
                );
            }
            ExitCode::from(exit::of_report(&summary))
        }
        Err(e) => {
            eprintln!("rigd report: {e}");
            ExitCode::from(exit::of_report_error(&e))
        }
    }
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
