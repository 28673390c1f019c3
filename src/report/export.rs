//! `metrics.csv` and `metrics.json`, for other tools: every figure at full precision (Rust's
//! shortest round-trip form, so a value reads back exactly), nothing that changes between two
//! generations from the same folder (no timestamps, paths relative to the campaign folder, fixed
//! orders).

use std::collections::BTreeMap;

use rig_core::metrics::{BestRunCriterion, Metric, RunMetrics, RunParams, VariantSummary};
use serde::Serialize;

use super::analysis::BEST_RUN;
use super::model::{Comparison, Excluded, FailedRun, JournalCheck, Report, RunId};
use super::paper::{PaperTable, TABLE_6, TABLE_7};
use super::provenance::Traceability;
use super::response::{Response, RoadInput};
use super::verdict::verdict;

/// The identifying columns of `metrics.csv`, before the `Metric::ALL` names.
pub const CSV_ID_COLUMNS: [&str; 5] = ["variant", "excitation", "repeat", "file", "sha256"];

/// One row per run in the figures, in report order; an empty cell where a metric does not apply.
pub fn metrics_csv(report: &Report) -> String {
    let mut out = String::new();
    let header: Vec<&str> = CSV_ID_COLUMNS
        .iter()
        .copied()
        .chain(Metric::ALL.iter().map(|m| m.name()))
        .collect();
    out.push_str(&header.join(","));
    out.push('\n');
    for run in &report.runs {
        let mut cells = vec![
            csv_cell(&run.id.variant),
            csv_cell(&run.id.excitation),
            run.id.repeat.to_string(),
            csv_cell(&run.file),
            run.sha256.clone(),
        ];
        cells.extend(Metric::ALL.iter().map(|m| {
            m.value(&run.metrics)
                .map_or(String::new(), |v| v.to_string())
        }));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// RFC 4180 quoting where needed.
fn csv_cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[derive(Serialize)]
struct JsonReport<'a> {
    format: &'static str,
    campaign: &'a str,
    variants: &'a [String],
    excitations: &'a [String],
    baseline: Option<&'a str>,
    planned_runs: Option<usize>,
    best_run_criterion: BestRunCriterion,
    runs: Vec<JsonRun<'a>>,
    groups: Vec<JsonGroup<'a>>,
    comparisons: &'a [Comparison],
    excluded: &'a [Excluded],
    failed: &'a [FailedRun],
    missing: &'a [RunId],
    journal: &'a JournalCheck,
    warnings: &'a [String],
    paper: [JsonPaper; 2],
    /// The first page's verdict, as the documents write it.
    verdict: String,
    traceability: &'a Traceability,
    /// Sweeps and roads: the transmissibilities and their resonances.
    responses: &'a [Response],
    /// Roads: the input's PSD and its ISO 8608 fit.
    road_inputs: &'a [RoadInput],
}

#[derive(Serialize)]
struct JsonRun<'a> {
    variant: &'a str,
    excitation: &'a str,
    repeat: u32,
    file: &'a str,
    sha256: &'a str,
    excitation_kind: &'a str,
    /// By metric name; `null` where it does not apply.
    metrics: BTreeMap<&'static str, Option<f64>>,
    params: &'a RunParams,
    /// Every figure of the run, as `rig_core::metrics::RunMetrics` serializes.
    detail: &'a RunMetrics,
    /// The actuator's tracking error over the window, m; `null` without commands and status.
    tracking: Option<JsonTracking>,
}

#[derive(Serialize)]
struct JsonTracking {
    rms_m: f64,
    peak_m: f64,
    samples: usize,
}

#[derive(Serialize)]
struct JsonGroup<'a> {
    variant: &'a str,
    excitation: &'a str,
    /// Repeats in the figures.
    repeats: Vec<u32>,
    best_run: JsonBest<'a>,
    summary: &'a VariantSummary,
}

#[derive(Serialize)]
struct JsonBest<'a> {
    repeat: u32,
    file: &'a str,
}

#[derive(Serialize)]
struct JsonPaper {
    table: &'static str,
    source: &'static str,
    rows: Vec<JsonPaperRow>,
}

#[derive(Serialize)]
struct JsonPaperRow {
    metric: Metric,
    original: f64,
    optimized: f64,
    improvement_pct: f64,
}

fn paper(t: &PaperTable) -> JsonPaper {
    JsonPaper {
        table: t.name,
        source: t.source,
        rows: t
            .rows
            .iter()
            .map(|r| JsonPaperRow {
                metric: r.metric,
                original: r.original,
                optimized: r.optimized,
                improvement_pct: r.improvement_pct,
            })
            .collect(),
    }
}

/// The whole report as JSON (pretty-printed, one trailing newline).
pub fn metrics_json(report: &Report) -> Result<String, serde_json::Error> {
    let json = JsonReport {
        format: "rigd-report-1",
        campaign: &report.campaign,
        variants: &report.variants,
        excitations: &report.excitations,
        baseline: report.baseline.as_deref(),
        planned_runs: report.planned_runs,
        best_run_criterion: BEST_RUN,
        runs: report
            .runs
            .iter()
            .map(|r| JsonRun {
                variant: &r.id.variant,
                excitation: &r.id.excitation,
                repeat: r.id.repeat,
                file: &r.file,
                sha256: &r.sha256,
                excitation_kind: &r.excitation_kind,
                metrics: Metric::ALL
                    .iter()
                    .map(|m| (m.name(), m.value(&r.metrics)))
                    .collect(),
                params: &r.params,
                detail: &r.metrics,
                tracking: r.tracking.as_ref().map(|t| JsonTracking {
                    rms_m: t.rms_m,
                    peak_m: t.peak_m,
                    samples: t.error_m.len(),
                }),
            })
            .collect(),
        groups: report
            .groups
            .iter()
            .map(|g| JsonGroup {
                variant: &g.variant,
                excitation: &g.excitation,
                repeats: g.runs.iter().map(|&i| report.runs[i].id.repeat).collect(),
                best_run: JsonBest {
                    repeat: report.runs[g.best_run].id.repeat,
                    file: &report.runs[g.best_run].file,
                },
                summary: &g.summary,
            })
            .collect(),
        comparisons: &report.comparisons,
        excluded: &report.excluded,
        failed: &report.failed,
        missing: &report.missing,
        journal: &report.journal,
        warnings: &report.warnings,
        paper: [paper(&TABLE_7), paper(&TABLE_6)],
        verdict: verdict(report),
        traceability: &report.traceability,
        responses: &report.responses,
        road_inputs: &report.road_inputs,
    };
    let mut text = serde_json::to_string_pretty(&json)?;
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_cells_are_quoted_only_when_needed() {
        assert_eq!(csv_cell("runs/a/b/run-01.mcap"), "runs/a/b/run-01.mcap");
        assert_eq!(csv_cell("a,b"), "\"a,b\"");
        assert_eq!(csv_cell("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
