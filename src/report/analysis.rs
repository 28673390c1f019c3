//! From the loaded recordings, the plan and the journal to the [`Report`]: report order, the
//! per-variant summaries and best runs, the comparisons against the baseline with their
//! significance, the frequency responses and road inputs, the traceability, the runs that are
//! missing or failed, and the cross-check of the journal's figures. Pure: no I/O.
//!
//! The baseline is the variant named `original` if there is one, otherwise the plan's first
//! variant: the paper's improvement rate is (original - optimized) / original.

use std::collections::{BTreeMap, BTreeSet};

use rig_core::metrics::{BestRunCriterion, RunMetrics, compare_variants, summarize_variant};

use super::drift;
use super::folder::InputFile;
use super::journal::Journal;
use super::load::{Loaded, LoadedFile};
use super::model::{
    Comparison, Disagreement, FailedRun, Group, JournalCheck, MetricTest, Report, RunId, UsedRun,
};
use super::paper::is_road;
use super::plan::Plan;
use super::provenance::traceability;
use super::response::{input_band_hz, response, road_input};
use super::significance::welch;

/// How the best run of a group is chosen.
pub const BEST_RUN: BestRunCriterion = BestRunCriterion::DEFAULT;

/// The baseline's name when a campaign has it.
pub const BASELINE_NAME: &str = "original";

/// Everything the analysis works from.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    /// The campaign folder's name, used when the plan has none.
    pub folder_name: String,
    /// The plan's outline, or why it could not be read; `None` when there is no plan file.
    pub plan: Option<Result<Plan, String>>,
    /// What the report takes from the journal; `None` when there is no journal file.
    pub journal: Option<Journal>,
    /// Every file under `runs/`, loaded, in folder order.
    pub loaded: Vec<LoadedFile>,
    /// Notes from reading the folder.
    pub notes: Vec<String>,
    /// The sha256 of `plan.toml`, when it was read.
    pub plan_sha256: Option<String>,
    /// The files under `inputs/`, hashed.
    pub inputs: Vec<InputFile>,
}

/// The report's model from what was read: the runs in report order, the groups and their
/// summaries, the comparisons against the baseline, the runs missing or failed, the journal
/// cross-check and the warnings.
pub fn analyse(inputs: Inputs) -> Report {
    let mut warnings = inputs.notes;
    let plan = match inputs.plan {
        Some(Ok(plan)) => Some(plan),
        Some(Err(why)) => {
            warnings.push(format!("plan.toml: {why}; planned runs are not checked"));
            None
        }
        None => {
            warnings.push("no plan.toml: planned runs are not checked".to_string());
            None
        }
    };

    let mut used = Vec::new();
    let mut excluded = Vec::new();
    for file in inputs.loaded {
        warnings.extend(file.warnings);
        match file.outcome {
            Loaded::Used(run) => used.push(*run),
            Loaded::Excluded(e) => excluded.push(e),
            Loaded::Ignored(note) => warnings.push(note),
        }
    }

    // Report order: the plan's names first, then any others by name.
    let mut seen_variants = BTreeSet::new();
    let mut seen_excitations = BTreeSet::new();
    let ids = used
        .iter()
        .map(|r| &r.id)
        .chain(excluded.iter().filter_map(|e| e.run.as_ref()))
        .chain(
            inputs
                .journal
                .iter()
                .flat_map(|j| j.failed.iter().filter_map(|f| f.run.as_ref())),
        );
    for id in ids {
        seen_variants.insert(id.variant.clone());
        seen_excitations.insert(id.excitation.clone());
    }
    let order = |planned: &[String], seen: BTreeSet<String>| -> Vec<String> {
        let mut names: Vec<String> = planned.to_vec();
        names.extend(seen.into_iter().filter(|n| !planned.contains(n)));
        names
    };
    let mut variants = order(
        plan.as_ref().map_or(&[][..], |p| &p.variants),
        seen_variants,
    );
    // Without a plan's order, the baseline leads (first column, first colour).
    if plan.as_ref().is_none_or(|p| p.variants.is_empty())
        && let Some(i) = variants.iter().position(|v| v == BASELINE_NAME)
    {
        let base = variants.remove(i);
        variants.insert(0, base);
    }
    let excitations = order(
        plan.as_ref().map_or(&[][..], |p| &p.excitations),
        seen_excitations,
    );
    let position = |names: &[String], name: &str| names.iter().position(|n| n == name);
    used.sort_by(|a, b| {
        let key = |r: &UsedRun| {
            (
                position(&excitations, &r.id.excitation),
                position(&variants, &r.id.variant),
                r.id.repeat,
            )
        };
        key(a).cmp(&key(b)).then_with(|| a.file.cmp(&b.file))
    });
    for pair in used.windows(2) {
        if pair[0].id == pair[1].id {
            warnings.push(format!(
                "{} and {} are both {}; both are in the figures",
                pair[0].file, pair[1].file, pair[0].id
            ));
        }
    }

    let mut groups = Vec::new();
    for excitation in &excitations {
        for variant in &variants {
            let runs: Vec<usize> = (0..used.len())
                .filter(|&i| &used[i].id.excitation == excitation && &used[i].id.variant == variant)
                .collect();
            if runs.is_empty() {
                continue;
            }
            let metrics: Vec<RunMetrics> = runs.iter().map(|&i| used[i].metrics).collect();
            match summarize_variant(&metrics, BEST_RUN) {
                Ok(summary) => groups.push(Group {
                    variant: variant.clone(),
                    excitation: excitation.clone(),
                    best_run: runs[summary.best_run_index],
                    runs,
                    summary,
                }),
                Err(e) => warnings.push(format!(
                    "{variant} under {excitation}: no summary over its {} run(s): {e}",
                    runs.len()
                )),
            }
        }
    }

    let baseline = variants
        .iter()
        .find(|v| v.as_str() == BASELINE_NAME && groups.iter().any(|g| &g.variant == *v))
        .or_else(|| {
            variants
                .iter()
                .find(|v| groups.iter().any(|g| &g.variant == *v))
        })
        .cloned();
    let mut comparisons = Vec::new();
    if let Some(base) = &baseline {
        for excitation in &excitations {
            let find = |v: &str| {
                groups
                    .iter()
                    .find(|g| &g.excitation == excitation && g.variant == v)
            };
            let Some(base_group) = find(base) else {
                continue;
            };
            for variant in variants.iter().filter(|v| *v != base) {
                if let Some(group) = find(variant) {
                    let metrics = compare_variants(&base_group.summary, &group.summary);
                    let tests = metrics
                        .iter()
                        .filter_map(|m| {
                            let a = base_group.summary.metric(m.metric)?;
                            let b = group.summary.metric(m.metric)?;
                            let result = welch(&a.stats, &b.stats);
                            Some(MetricTest {
                                metric: m.metric,
                                not_tested: result.as_ref().err().map(ToString::to_string),
                                welch: result.ok(),
                            })
                        })
                        .collect();
                    comparisons.push(Comparison {
                        excitation: excitation.clone(),
                        baseline: base.clone(),
                        variant: variant.clone(),
                        metrics,
                        tests,
                    });
                }
            }
        }
    }

    let used_ids: BTreeSet<&RunId> = used.iter().map(|r| &r.id).collect();
    let failed: Vec<FailedRun> = inputs
        .journal
        .iter()
        .flat_map(|j| &j.failed)
        .map(|f| FailedRun {
            run: f.run.clone(),
            file: f.file.clone(),
            reason: f.reason.clone(),
            journal_line: f.line,
            redone: f.run.as_ref().is_some_and(|id| used_ids.contains(id)),
        })
        .collect();

    let mut planned_runs = None;
    let mut missing = Vec::new();
    if let Some(plan) = &plan {
        match plan.repeats {
            Some(repeats) if !plan.variants.is_empty() && !plan.excitations.is_empty() => {
                planned_runs =
                    Some(plan.variants.len() * plan.excitations.len() * repeats as usize);
                for variant in &plan.variants {
                    for excitation in &plan.excitations {
                        for repeat in 1..=repeats {
                            let id = RunId {
                                variant: variant.clone(),
                                excitation: excitation.clone(),
                                repeat,
                            };
                            if !used_ids.contains(&id) {
                                missing.push(id);
                            }
                        }
                    }
                }
            }
            _ => warnings.push(
                "plan.toml: no repeats, variants or excitations found; planned runs are not checked"
                    .to_string(),
            ),
        }
    }

    let journal = match &inputs.journal {
        None => {
            warnings.push(
                "no journal.jsonl: failed runs are not listed and no figures are cross-checked"
                    .to_string(),
            );
            JournalCheck::default()
        }
        Some(j) => {
            warnings.extend(j.notes.iter().cloned());
            cross_check(j, &used, &mut warnings)
        }
    };

    let mut responses = Vec::new();
    let mut road_inputs = Vec::new();
    for g in &groups {
        let first = &used[g.runs[0]];
        if let Some(band) = input_band_hz(first)
            && let Some(r) = response(&g.excitation, &g.variant, &used, &g.runs, band)
        {
            responses.push(r);
        }
        if is_road(&first.excitation_kind)
            && let Some(r) = road_input(&g.excitation, &g.variant, &used, &g.runs, g.best_run)
        {
            road_inputs.push(r);
        }
    }
    warnings.extend(drift::warnings(&used, &groups, &comparisons));
    let traceability = traceability(
        &inputs.folder_name,
        inputs.journal.as_ref(),
        inputs.plan_sha256.as_deref(),
        &inputs.inputs,
        &used,
    );
    for c in traceability.mismatched() {
        warnings.push(match (&c.sha256, &c.journaled, &c.unreadable) {
            (Some(now), Some(then), _) => format!(
                "{}: sha256 {now} differs from the {then} the journal recorded when the campaign \
                 froze it: the input changed since",
                c.file
            ),
            (_, _, Some(why)) => format!("{}: the journal records it, but {why}", c.file),
            _ => continue,
        });
    }

    Report {
        campaign: plan.and_then(|p| p.name).unwrap_or(inputs.folder_name),
        variants,
        excitations,
        baseline,
        planned_runs,
        runs: used,
        groups,
        comparisons,
        excluded,
        failed,
        missing,
        journal,
        warnings,
        responses,
        road_inputs,
        traceability,
    }
}

/// Compares each used run with the journal's last `run_done` for its file.
fn cross_check(journal: &Journal, used: &[UsedRun], warnings: &mut Vec<String>) -> JournalCheck {
    let mut last_done = BTreeMap::new();
    for entry in &journal.done {
        last_done.insert(entry.file.as_str(), entry);
    }
    let mut check = JournalCheck {
        present: true,
        ..JournalCheck::default()
    };
    let mut not_in_journal = Vec::new();
    for run in used {
        let Some(entry) = last_done.get(run.file.as_str()) else {
            not_in_journal.push(run.file.as_str());
            continue;
        };
        if let Some(sha) = &entry.sha256
            && *sha != run.sha256
        {
            warnings.push(format!(
                "{}: sha256 {} differs from the journal's {sha} (line {}): the file changed after \
                 the run",
                run.file, run.sha256, entry.line
            ));
        }
        if entry.metrics.is_empty() {
            continue;
        }
        check.runs_compared += 1;
        for &(metric, journal_value) in &entry.metrics {
            let recomputed = metric.value(&run.metrics);
            if !agree(journal_value, recomputed) {
                check.disagreements.push(Disagreement {
                    file: run.file.clone(),
                    metric: metric.name().to_string(),
                    journal: journal_value,
                    recomputed,
                });
            }
        }
    }
    warn_each_or_count(
        warnings,
        &not_in_journal,
        "in the figures, but the journal has no run_done for it",
        "runs in the figures have no run_done in the journal",
    );
    let used_files: BTreeSet<&str> = used.iter().map(|r| r.file.as_str()).collect();
    let done_not_used: Vec<&str> = last_done
        .keys()
        .copied()
        .filter(|f| !used_files.contains(f))
        .collect();
    warn_each_or_count(
        warnings,
        &done_not_used,
        "the journal says done, but it is not in the figures (see the runs not used)",
        "runs the journal says done are not in the figures (see the runs not used)",
    );
    if !check.disagreements.is_empty() {
        let runs: BTreeSet<&str> = check
            .disagreements
            .iter()
            .map(|d| d.file.as_str())
            .collect();
        warnings.push(format!(
            "{} figure(s) of {} run(s) differ from the journal's; the report gives the recordings' \
             (see the journal cross-check)",
            check.disagreements.len(),
            runs.len()
        ));
    }
    check
}

/// One warning per file when there are a few; one with the count and the first few otherwise
/// (a journal of another shape would give one line per run).
fn warn_each_or_count(warnings: &mut Vec<String>, files: &[&str], each: &str, many: &str) {
    const LISTED: usize = 5;
    if files.len() <= LISTED {
        warnings.extend(files.iter().map(|f| format!("{f}: {each}")));
    } else {
        warnings.push(format!(
            "{} {many} (the first: {})",
            files.len(),
            files[..LISTED].join(", ")
        ));
    }
}

/// A journal figure and a recomputed one agree when they are the same number: the run engine
/// journals what `series::run_metrics_of` gives for the samples it recorded, and the journal's
/// JSON keeps every bit, so any difference means the recording is not what the run saw.
/// `journal` is `None` for a figure the journal does not carry (a journal of an older rigd):
/// nothing to check.
fn agree(journal: Option<f64>, recomputed: Option<f64>) -> bool {
    match (journal, recomputed) {
        (None, _) => true,
        (Some(x), Some(y)) => x == y,
        (Some(_), None) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn journal_figures_agree_only_when_they_are_the_same_number() {
        assert!(agree(Some(0.81), Some(0.81)));
        assert!(!agree(Some(1.0), Some(1.0 + f64::EPSILON)));
        assert!(!agree(Some(1.0), Some(1.0 + 1e-4)));
        assert!(agree(None, None));
        // A figure the journal does not carry is not compared; one the recording lacks is a mismatch.
        assert!(agree(None, Some(0.0)));
        assert!(!agree(Some(0.0), None));
        assert!(agree(Some(0.0), Some(0.0)));
    }
}
