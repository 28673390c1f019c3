//! What the report takes from `journal.jsonl`: which runs the campaign says it completed (file,
//! sha256, the metrics it computed at the time) and which failed and why. The report's figures come
//! from the recordings; the journal's are only cross-checked against them.
//!
//! One JSON object per line with an `event` field. Read here:
//! - `run_done`: `file` (relative to the campaign folder or absolute), `sha256`, and the metrics as
//!   `metrics` (or `summary.metrics`): either a serialized `RunMetrics` or a flat object keyed by
//!   `Metric` names;
//! - `run_failed`: `reason`, and `file` and/or `variant`, `excitation`, `repeat` (top level or in a
//!   `run` object).
//!
//! Other events are skipped. A line that is not JSON is noted and skipped (the last one may be a
//! write cut short by a kill); nothing here fails.

use std::path::Path;

use rig_core::metrics::{Metric, RunMetrics};
use serde_json::Value;

use super::folder::{normalize_path, run_id_from_path};
use super::model::RunId;

/// A `run_done` line.
#[derive(Debug, Clone, PartialEq)]
pub struct DoneEntry {
    pub line: usize,
    /// Normalised (see [`normalize_path`]).
    pub file: String,
    pub sha256: Option<String>,
    /// The metrics the journal gives, by metric; `None` values are metrics it gives as `null`.
    /// Empty when the line carries none.
    pub metrics: Vec<(Metric, Option<f64>)>,
}

/// A `run_failed` line.
#[derive(Debug, Clone, PartialEq)]
pub struct FailedEntry {
    pub line: usize,
    pub run: Option<RunId>,
    pub file: Option<String>,
    pub reason: String,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Journal {
    pub done: Vec<DoneEntry>,
    pub failed: Vec<FailedEntry>,
    /// Lines that could not be read, with the reason.
    pub notes: Vec<String>,
}

/// Parses the journal's text; `campaign_dir` is used to make absolute paths relative.
pub fn parse(text: &str, campaign_dir: &Path) -> Journal {
    let mut journal = Journal::default();
    let lines: Vec<&str> = text.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        let line_no = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let value: Value = match serde_json::from_str(line) {
            Ok(v) => v,
            Err(e) => {
                let torn = if line_no == lines.len() && !text.ends_with('\n') {
                    " (the last line, cut short: a write interrupted by a kill)"
                } else {
                    ""
                };
                journal.notes.push(format!(
                    "journal.jsonl line {line_no}: not JSON{torn}, skipped: {e}"
                ));
                continue;
            }
        };
        match value.get("event").and_then(Value::as_str) {
            Some("run_done") => match done_entry(&value, line_no, campaign_dir) {
                Ok(entry) => journal.done.push(entry),
                Err(why) => journal.notes.push(format!(
                    "journal.jsonl line {line_no}: run_done {why}, skipped"
                )),
            },
            Some("run_failed") => journal
                .failed
                .push(failed_entry(&value, line_no, campaign_dir)),
            _ => {}
        }
    }
    journal
}

fn done_entry(value: &Value, line: usize, campaign_dir: &Path) -> Result<DoneEntry, String> {
    let file = value
        .get("file")
        .and_then(Value::as_str)
        .ok_or("has no `file`")?;
    let metrics = value
        .get("metrics")
        .or_else(|| value.get("summary").and_then(|s| s.get("metrics")))
        .map(metrics_of)
        .transpose()?
        .unwrap_or_default();
    Ok(DoneEntry {
        line,
        file: normalize_path(file, campaign_dir),
        sha256: value
            .get("sha256")
            .and_then(Value::as_str)
            .map(str::to_ascii_lowercase),
        metrics,
    })
}

/// The metrics of a `run_done` line: a `RunMetrics` as serialized, or a flat object of names.
fn metrics_of(value: &Value) -> Result<Vec<(Metric, Option<f64>)>, String> {
    if let Ok(run) = serde_json::from_value::<RunMetrics>(value.clone()) {
        return Ok(Metric::ALL.iter().map(|&m| (m, m.value(&run))).collect());
    }
    let object = value
        .as_object()
        .ok_or("has `metrics` that is not an object")?;
    let mut out = Vec::new();
    for metric in Metric::ALL {
        match object.get(metric.name()) {
            None => {}
            Some(Value::Null) => out.push((metric, None)),
            Some(v) => match v.as_f64() {
                Some(x) => out.push((metric, Some(x))),
                None => {
                    return Err(format!(
                        "has metric `{}` = {v}, not a number",
                        metric.name()
                    ));
                }
            },
        }
    }
    Ok(out)
}

fn failed_entry(value: &Value, line: usize, campaign_dir: &Path) -> FailedEntry {
    let file = value
        .get("file")
        .and_then(Value::as_str)
        .map(|f| normalize_path(f, campaign_dir));
    let text = |v: &Value, key: &str| v.get(key).and_then(Value::as_str).map(str::to_string);
    let named = |v: &Value| -> Option<RunId> {
        Some(RunId {
            variant: text(v, "variant")?,
            excitation: text(v, "excitation")?,
            repeat: v
                .get("repeat")
                .or_else(|| v.get("repeat_index"))?
                .as_u64()?
                .try_into()
                .ok()?,
        })
    };
    let run = named(value)
        .or_else(|| value.get("run").and_then(named))
        .or_else(|| file.as_deref().and_then(run_id_from_path));
    let reason = match value.get("reason") {
        Some(Value::String(s)) => s.clone(),
        Some(other) => other.to_string(),
        None => "no reason given".to_string(),
    };
    FailedEntry {
        line,
        run,
        file,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn done_and_failed_lines_are_read_and_a_torn_last_line_is_noted() {
        let text = concat!(
            r#"{"t": 1, "event": "campaign_started"}"#,
            "\n",
            r#"{"t": 2, "event": "run_done", "file": "/c/runs/a/road/run-01.mcap", "sha256": "AB", "metrics": {"body_acceleration_rms_mps2": 0.5, "step_overshoot_pct": null}}"#,
            "\n",
            r#"{"t": 3, "event": "run_failed", "file": "runs/a/road/run-02.mcap", "reason": "trip: tire-overload"}"#,
            "\n",
            r#"{"t": 4, "event": "run_failed", "run": {"variant": "b", "excitation": "step", "repeat": 3}, "reason": {"code": 7}}"#,
            "\n",
            r#"{"t": 5, "event": "run_do"#,
        );
        let j = parse(text, Path::new("/c"));
        assert_eq!(j.done.len(), 1);
        assert_eq!(j.done[0].file, "runs/a/road/run-01.mcap");
        assert_eq!(j.done[0].sha256.as_deref(), Some("ab"));
        assert_eq!(
            j.done[0].metrics,
            vec![
                (Metric::BodyAccelerationRms, Some(0.5)),
                (Metric::Overshoot, None)
            ]
        );
        assert_eq!(j.failed.len(), 2);
        assert_eq!(j.failed[0].run.as_ref().unwrap().repeat, 2);
        assert_eq!(j.failed[0].reason, "trip: tire-overload");
        assert_eq!(j.failed[1].run.as_ref().unwrap().variant, "b");
        assert_eq!(j.failed[1].reason, r#"{"code":7}"#);
        assert_eq!(j.notes.len(), 1);
        assert!(j.notes[0].contains("line 5"), "{}", j.notes[0]);
        assert!(j.notes[0].contains("cut short"), "{}", j.notes[0]);
    }

    #[test]
    fn bad_metrics_are_a_note_not_a_failure() {
        let j = parse(
            r#"{"event": "run_done", "file": "x", "metrics": {"wk_crest_factor": "high"}}"#,
            Path::new("/c"),
        );
        assert!(j.done.is_empty());
        assert!(j.notes[0].contains("wk_crest_factor"), "{}", j.notes[0]);
    }
}
