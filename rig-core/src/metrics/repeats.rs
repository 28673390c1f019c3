//! One variant under one excitation, over its repeats: per-metric statistics and the best run.
//!
//! The best run. The paper reports "the group with the best effect among the 20 tests" without
//! saying how it was chosen. The default here, [`BestRunCriterion::DEFAULT`], is the run with the
//! lowest RMS body acceleration: ride comfort is the paper's first-priority objective (section
//! 4.2), and it reproduces "best of 20" literally. The best of 20 is an extreme order statistic
//! and flatters every variant; report it next to the mean and its confidence interval, and compare
//! variants on the means. [`BestRunCriterion::ClosestToMedian`] picks a representative run
//! instead (for plots of "a typical run").

use serde::{Deserialize, Serialize};

use super::error::{MetricsError, Result};
use super::run::{Metric, RunMetrics};
use super::stats::{RepeatStats, repeat_stats};

/// How the best run is chosen. Ties go to the earlier run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BestRunCriterion {
    /// The run with the lowest value of the metric.
    Lowest(Metric),
    /// The run whose value of the metric is closest to the median over the runs.
    ClosestToMedian(Metric),
}

impl BestRunCriterion {
    /// Lowest RMS body acceleration.
    pub const DEFAULT: BestRunCriterion = BestRunCriterion::Lowest(Metric::BodyAccelerationRms);

    fn metric(self) -> Metric {
        match self {
            BestRunCriterion::Lowest(m) | BestRunCriterion::ClosestToMedian(m) => m,
        }
    }
}

/// The index of the best run by `criterion`. Runs without a value for the metric are not
/// candidates; a non-finite value is an error naming the run.
pub fn best_run(runs: &[RunMetrics], criterion: BestRunCriterion) -> Result<usize> {
    let metric = criterion.metric();
    let mut candidates = Vec::with_capacity(runs.len());
    for (run_index, run) in runs.iter().enumerate() {
        if let Some(value) = metric.value(run) {
            if !value.is_finite() {
                return Err(MetricsError::NonFiniteRunMetric {
                    run_index,
                    metric: metric.name(),
                    value,
                });
            }
            candidates.push((run_index, value));
        }
    }
    if candidates.is_empty() {
        return Err(MetricsError::NoRankableRun {
            metric: metric.name(),
        });
    }
    let target = match criterion {
        BestRunCriterion::Lowest(_) => f64::NEG_INFINITY,
        BestRunCriterion::ClosestToMedian(_) => {
            let mut sorted: Vec<f64> = candidates.iter().map(|&(_, v)| v).collect();
            sorted.sort_by(f64::total_cmp);
            let mid = sorted.len() / 2;
            if sorted.len() % 2 == 1 {
                sorted[mid]
            } else {
                0.5 * (sorted[mid - 1] + sorted[mid])
            }
        }
    };
    let distance = |v: f64| {
        if target == f64::NEG_INFINITY {
            v
        } else {
            (v - target).abs()
        }
    };
    // `min_by` keeps the first of equal elements, so ties go to the earlier run.
    let (index, _) = candidates
        .iter()
        .copied()
        .min_by(|a, b| distance(a.1).total_cmp(&distance(b.1)))
        .expect("candidates is not empty");
    Ok(index)
}

/// One metric over the repeats.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricSummary {
    /// The metric summarised.
    pub metric: Metric,
    /// Over the runs that have a value for the metric.
    pub stats: RepeatStats,
    /// Runs without a value (e.g. a step that did not settle within the record).
    pub missing: usize,
    /// The metric's value in the best run, if that run has one.
    pub best_run_value: Option<f64>,
}

/// One variant under one excitation, over its repeats.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantSummary {
    /// Number of runs summarised.
    pub runs: usize,
    /// How the best run was chosen.
    pub best_run_criterion: BestRunCriterion,
    /// Index into the runs given to [`summarize_variant`].
    pub best_run_index: usize,
    /// Every metric of [`Metric::ALL`] that at least one run has, in that order.
    pub metrics: Vec<MetricSummary>,
}

impl VariantSummary {
    /// The summary of one metric, if any run had it.
    pub fn metric(&self, metric: Metric) -> Option<&MetricSummary> {
        self.metrics.iter().find(|s| s.metric == metric)
    }
}

/// Statistics of every metric over the repeats of one variant and excitation, and its best run.
pub fn summarize_variant(
    runs: &[RunMetrics],
    criterion: BestRunCriterion,
) -> Result<VariantSummary> {
    if runs.is_empty() {
        return Err(MetricsError::Empty {
            what: "runs of the variant",
        });
    }
    let best_run_index = best_run(runs, criterion)?;
    let mut metrics = Vec::new();
    for metric in Metric::ALL {
        let values: Vec<f64> = runs.iter().filter_map(|r| metric.value(r)).collect();
        if values.is_empty() {
            continue;
        }
        let stats = repeat_stats(&values).map_err(|e| match e {
            // Name the run, not the position among the runs that have the metric.
            MetricsError::NonFinite { value, .. } => MetricsError::NonFiniteRunMetric {
                run_index: runs
                    .iter()
                    .position(|r| metric.value(r).is_some_and(|v| !v.is_finite()))
                    .unwrap_or(0),
                metric: metric.name(),
                value,
            },
            other => other,
        })?;
        metrics.push(MetricSummary {
            metric,
            stats,
            missing: runs.len() - values.len(),
            best_run_value: metric.value(&runs[best_run_index]),
        });
    }
    Ok(VariantSummary {
        runs: runs.len(),
        best_run_criterion: criterion,
        best_run_index,
        metrics,
    })
}
