//! Between two variants: the improvement rate of each metric, as in the paper's Tables 6 and 7.
//!
//! improvement = (original - optimized) / original, in %. Every metric is "lower is better", so a
//! positive rate means the optimized variant is better: body acceleration 0.97 -> 0.81 m/s^2 is
//! +16.5 % (Table 7).

use serde::{Deserialize, Serialize};

use super::error::{MetricsError, Result};
use super::repeats::VariantSummary;
use super::run::Metric;

/// (original - optimized) / original in %, positive when `optimized` is lower. `original` must be
/// positive (the metrics are magnitudes) and both finite.
pub fn improvement_rate_pct(original: f64, optimized: f64) -> Result<f64> {
    if !(original.is_finite() && original > 0.0) {
        return Err(MetricsError::InvalidParameter {
            what: "original value of an improvement rate",
            value: original,
            reason: "must be positive and finite (the rate is relative to it)",
        });
    }
    if !optimized.is_finite() {
        return Err(MetricsError::InvalidParameter {
            what: "optimized value of an improvement rate",
            value: optimized,
            reason: "must be finite",
        });
    }
    Ok(100.0 * (original - optimized) / original)
}

/// One metric, two variants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricComparison {
    /// The metric compared.
    pub metric: Metric,
    /// The original variant's mean over its repeats, in the metric's unit.
    pub original_mean: f64,
    /// The optimized variant's mean over its repeats, in the metric's unit.
    pub optimized_mean: f64,
    /// Improvement of the mean over the repeats, %; `None` where the original mean is 0 (e.g. no
    /// overshoot at all), where a rate is undefined.
    pub mean_improvement_pct: Option<f64>,
    /// The metric's value in the original variant's best run, if that run has one.
    pub original_best: Option<f64>,
    /// The metric's value in the optimized variant's best run, if that run has one.
    pub optimized_best: Option<f64>,
    /// Improvement of the best runs' values, % (the paper's way); `None` where either is missing
    /// or the original is 0.
    pub best_improvement_pct: Option<f64>,
}

/// Every metric both summaries have, in [`Metric::ALL`] order.
pub fn compare_variants(
    original: &VariantSummary,
    optimized: &VariantSummary,
) -> Vec<MetricComparison> {
    Metric::ALL
        .iter()
        .filter_map(|&metric| {
            let (a, b) = (original.metric(metric)?, optimized.metric(metric)?);
            let best = match (a.best_run_value, b.best_run_value) {
                (Some(x), Some(y)) => improvement_rate_pct(x, y).ok(),
                _ => None,
            };
            Some(MetricComparison {
                metric,
                original_mean: a.stats.mean,
                optimized_mean: b.stats.mean,
                mean_improvement_pct: improvement_rate_pct(a.stats.mean, b.stats.mean).ok(),
                original_best: a.best_run_value,
                optimized_best: b.best_run_value,
                best_improvement_pct: best,
            })
        })
        .collect()
}
