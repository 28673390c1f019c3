//! Drift against the difference it could be taken for (issue 18): for each comparison, each of the
//! paper's three metrics and each of the two variants, whether the metric drifted over the variant's repeats by
//! more than the two variants' means differ. A bench whose oil heats from run to run drifts; when
//! that drift is the larger, the comparison may say more about the bench than about the designs,
//! and the report warns.
//!
//! The drift is the least-squares slope against the repeat index times the span of the repeats
//! (first to last), counted only when the slope is significant (its t-test, p < 0.05): a slope
//! of sensor noise alone is not drift. Where the recordings read the oil, [`against_oil`] gives
//! the same line against the oil temperature at each run's start (per kelvin), which the
//! run-order figures quote and plot. Pure: the report's runs, groups and comparisons in.

use rig_core::metrics::Metric;

use super::model::{Comparison, Group, UsedRun};
use super::present::{NumberFormat, PAPER_METRICS, label, p_value, shown, unit};
use super::significance::{Trend, trend};

/// A slope with a two-sided p-value below this is drift; above it, noise.
const SIGNIFICANT_P: f64 = 0.05;

/// The drift of one variant's metric over its repeats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drift {
    /// The least-squares line through (repeat, value), SI units per repeat.
    pub trend: Trend,
    /// `|slope|` times the span of the repeats: how far the line moves from the first to the
    /// last repeat, SI units.
    pub over_repeats: f64,
}

/// The drift of `metric` over `group`'s repeats, when it is significant.
pub fn drift(runs: &[UsedRun], group: &Group, metric: Metric) -> Option<Drift> {
    let points: Vec<(f64, f64)> = group
        .runs
        .iter()
        .filter_map(|&i| {
            let r = &runs[i];
            metric
                .value(&r.metrics)
                .map(|v| (f64::from(r.id.repeat), v))
        })
        .collect();
    let t = trend(&points)?;
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.0), hi.max(p.0))
        });
    (t.p_value < SIGNIFICANT_P).then(|| Drift {
        trend: t,
        over_repeats: t.slope.abs() * (hi - lo),
    })
}

/// The least-squares line of `metric` against the oil temperature at each run's start, over
/// `group`'s repeats (SI units per kelvin); `None` with fewer than 3 runs that read the oil, or
/// all at one temperature.
pub fn against_oil(runs: &[UsedRun], group: &Group, metric: Metric) -> Option<Trend> {
    let points: Vec<(f64, f64)> = group
        .runs
        .iter()
        .filter_map(|&i| {
            let r = &runs[i];
            Some((r.oil_start_c?, metric.value(&r.metrics)?))
        })
        .collect();
    trend(&points)
}

/// One warning per comparison, paper metric and variant whose significant drift over its repeats
/// is larger than the difference of the two variants' means.
pub fn warnings(runs: &[UsedRun], groups: &[Group], comparisons: &[Comparison]) -> Vec<String> {
    let mut out = Vec::new();
    for c in comparisons {
        let group = |variant: &str| {
            groups
                .iter()
                .find(|g| g.variant == variant && g.excitation == c.excitation)
        };
        for m in c
            .metrics
            .iter()
            .filter(|m| PAPER_METRICS.contains(&m.metric))
        {
            let difference = (m.optimized_mean - m.original_mean).abs();
            for variant in [&c.baseline, &c.variant] {
                let Some(g) = group(variant) else { continue };
                let Some(d) = drift(runs, g, m.metric) else {
                    continue;
                };
                if d.over_repeats <= difference {
                    continue;
                }
                let f = NumberFormat::for_column([
                    shown(m.metric, d.over_repeats),
                    shown(m.metric, difference),
                ]);
                let symbol = unit(m.metric).symbol();
                out.push(format!(
                    "{}: {} drifted over {variant}'s {} repeats by {} {symbol} (first to last, \
                     {}), more than the {} {symbol} between {} and {}: the comparison may show \
                     the bench's drift (the oil's temperature?) more than the designs' difference",
                    c.excitation,
                    label(m.metric),
                    g.runs.len(),
                    f.format(shown(m.metric, d.over_repeats)),
                    p_value(d.trend.p_value),
                    f.format(shown(m.metric, difference)),
                    c.baseline,
                    c.variant,
                ));
            }
        }
    }
    out
}
