//! The report's first paragraph: for each excitation, which variant is better on each headline
//! metric, by how much, whether that is more than the repeat-to-repeat spread (Welch's t-test,
//! see [`super::significance`]), and, for a road comparing the paper's two designs, whether the
//! paper's claimed improvements (Table 7) were reproduced, with the numbers.
//!
//! A claim counts as reproduced when our difference of the means is significant, has the claim's
//! sign, and the claimed rate lies inside the 95 % interval of our rate. The rate's interval is
//! Welch's interval of the difference over the baseline mean (to first order: the baseline mean's
//! own uncertainty is left out). Our rates are of the means over every repeat; the paper's are of
//! its best runs (its Table 7 says "the best effect among the 20 tests").

use rig_core::metrics::Metric;

use super::model::{Comparison, Report};
use super::paper::{OPTIMIZED, ORIGINAL, TABLE_7, is_road};
use super::present::{NumberFormat, label, p_value, percent, quantity, unit};
use super::significance::WelchTest;

/// The metrics the verdict speaks of, where a comparison has them: the paper's three, ride
/// comfort by ISO 2631, and a step's overshoot and settling.
pub const VERDICT_METRICS: [Metric; 6] = [
    Metric::BodyAccelerationRms,
    Metric::SuspensionDeflectionRms,
    Metric::TireDynamicLoadRms,
    Metric::WeightedAccelerationRms,
    Metric::Overshoot,
    Metric::SettlingTime,
];

/// What became of one of the paper's claims.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClaimOutcome {
    /// Significant, the claim's sign, the claimed rate inside our interval.
    Reproduced,
    /// Significant and the claim's sign, but the claimed rate outside our interval.
    SameDirection,
    /// Not significant.
    NoDifference,
    /// Significant the other way.
    Opposite,
    /// No test (a single run, or no spread).
    Untested,
}

/// The outcome of a claimed improvement rate `claimed_pct` against our test of baseline minus
/// variant, relative to the baseline mean `baseline_mean`; with our rate's interval, %.
pub fn claim_outcome(
    claimed_pct: f64,
    test: Option<&WelchTest>,
    baseline_mean: f64,
) -> (ClaimOutcome, Option<(f64, f64)>) {
    let Some(w) = test else {
        return (ClaimOutcome::Untested, None);
    };
    let interval = (
        100.0 * w.ci95.0 / baseline_mean,
        100.0 * w.ci95.1 / baseline_mean,
    );
    let outcome = if !w.significant() {
        ClaimOutcome::NoDifference
    } else if (w.difference > 0.0) != (claimed_pct > 0.0) {
        ClaimOutcome::Opposite
    } else if interval.0 <= claimed_pct && claimed_pct <= interval.1 {
        ClaimOutcome::Reproduced
    } else {
        ClaimOutcome::SameDirection
    };
    (outcome, Some(interval))
}

/// Whether the paper's claims apply to a comparison: a road, and the baseline and variant are the
/// paper's original and optimized designs (by their recorded design variables, or by name when
/// the recordings carry none).
pub fn paper_applies(report: &Report, c: &Comparison) -> bool {
    let kind = report.excitation_kind(&c.excitation).unwrap_or("");
    let params = |variant: &str| {
        report
            .group(&c.excitation, variant)
            .map(|g| &report.runs[g.runs[0]].metadata.variant.parameters)
    };
    is_road(kind)
        && params(&c.baseline).is_some_and(|p| ORIGINAL.matches(&c.baseline, p).is_some())
        && params(&c.variant).is_some_and(|p| OPTIMIZED.matches(&c.variant, p).is_some())
}

/// The verdict paragraph.
pub fn verdict(report: &Report) -> String {
    let mut sentences = Vec::new();
    if report.comparisons.is_empty() {
        sentences.push(match report.variants.len() {
            0 => "No run is in the figures: there is nothing to compare.".to_string(),
            1 => format!(
                "One variant ({}): nothing to compare it with; its figures are below.",
                report.variants[0]
            ),
            _ => "No excitation has runs of two variants: nothing to compare.".to_string(),
        });
    }
    for c in &report.comparisons {
        sentences.push(comparison_sentence(report, c));
        if paper_applies(report, c) {
            sentences.push(paper_sentence(c));
        }
    }
    sentences.join(" ")
}

fn comparison_sentence(report: &Report, c: &Comparison) -> String {
    let n = |v: &str| report.group(&c.excitation, v).map_or(0, |g| g.runs.len());
    let kind = report.excitation_kind(&c.excitation).unwrap_or("unknown");
    let mut clauses = Vec::new();
    let mut beyond = Vec::new();
    let mut untested = Vec::new();
    for metric in VERDICT_METRICS {
        let (Some(m), Some(t)) = (
            c.metrics.iter().find(|m| m.metric == metric),
            c.tests.iter().find(|t| t.metric == metric),
        ) else {
            continue;
        };
        let u = unit(metric);
        let f = NumberFormat::for_column([u.from_si(m.optimized_mean), u.from_si(m.original_mean)]);
        let values = format!(
            "{} against {}{}",
            f.format(u.from_si(m.optimized_mean)),
            f.format(u.from_si(m.original_mean)),
            match u.symbol() {
                "" => String::new(),
                "%" => " %".to_string(),
                s => format!(" {s}"),
            }
        );
        let better = if m.optimized_mean < m.original_mean {
            &c.variant
        } else {
            &c.baseline
        };
        let by = match m.mean_improvement_pct {
            Some(p) => format!("{:.1} %", p.abs()),
            None => quantity((m.original_mean - m.optimized_mean).abs(), u),
        };
        let mut clause = if m.optimized_mean == m.original_mean {
            format!("{} {values}, the same", label(metric))
        } else {
            format!("{} {values}: {better} better by {by}", label(metric))
        };
        match &t.welch {
            Some(w) if w.significant() => beyond.push(w.p_value),
            Some(w) => clause.push_str(&format!(
                " (within the repeat-to-repeat spread: Welch's t = {:.2}, {})",
                w.t.abs(),
                p_value(w.p_value)
            )),
            None => untested.push(label(metric)),
        }
        clauses.push(clause);
    }
    let mut sentence = format!(
        "{} ({kind}), means of {} ({} repeats) against {} ({}): {}.",
        c.excitation,
        c.variant,
        n(&c.variant),
        c.baseline,
        n(&c.baseline),
        if clauses.is_empty() {
            "no metric both have".to_string()
        } else {
            clauses.join("; ")
        }
    );
    if !beyond.is_empty() {
        let largest = beyond.iter().copied().fold(0.0, f64::max);
        let which = if beyond.len() == clauses.len() {
            format!("Each of these {} differences is", beyond.len())
        } else {
            format!("The other {} are each", beyond.len())
        };
        let p = if largest < 1e-15 {
            "p < 1e-15 for each".to_string()
        } else {
            format!("{} at most", p_value(largest))
        };
        sentence.push_str(&format!(
            " {which} larger than the repeat-to-repeat spread (Welch's t-test, {p})."
        ));
    }
    if !untested.is_empty() {
        sentence.push_str(&format!(
            " Not tested (a single run or no spread): {}.",
            untested.join(", ")
        ));
    }
    sentence
}

fn paper_sentence(c: &Comparison) -> String {
    let mut claimed = Vec::new();
    let mut ours = Vec::new();
    let mut outcomes = Vec::new();
    let mut reproduced = 0;
    for row in TABLE_7.rows {
        let (Some(m), Some(t)) = (
            c.metrics.iter().find(|m| m.metric == row.metric),
            c.tests.iter().find(|t| t.metric == row.metric),
        ) else {
            continue;
        };
        let (outcome, interval) =
            claim_outcome(row.improvement_pct, t.welch.as_ref(), m.original_mean);
        if outcome == ClaimOutcome::Reproduced {
            reproduced += 1;
        }
        claimed.push(format!(
            "{} {}",
            percent(Some(row.improvement_pct)),
            short_label(row.metric)
        ));
        ours.push(match (m.mean_improvement_pct, interval) {
            (Some(rate), Some((lo, hi))) => format!("{rate:+.2} % ({lo:+.2} to {hi:+.2})"),
            (rate, _) => percent(rate),
        });
        let smaller = m.mean_improvement_pct.unwrap_or(0.0).abs() < row.improvement_pct.abs();
        outcomes.push(format!(
            "{} {}",
            short_label(row.metric),
            match outcome {
                ClaimOutcome::Reproduced => "reproduced",
                ClaimOutcome::SameDirection if smaller => "the same direction, smaller",
                ClaimOutcome::SameDirection => "the same direction, larger",
                ClaimOutcome::NoDifference => "no difference beyond the spread",
                ClaimOutcome::Opposite => "the opposite",
                ClaimOutcome::Untested => "not tested (no spread)",
            }
        ));
    }
    format!(
        "The paper's Table 7 (its bench, class D road, best of 20 runs) claims the optimized \
         design improves on the original by {}; ours, of the means with their 95 % intervals: \
         {}. {reproduced} of {} reproduced ({}).",
        claimed.join(", "),
        ours.join(", "),
        outcomes.len(),
        outcomes.join("; ")
    )
}

/// A metric's name inside a sentence about the paper's three.
fn short_label(metric: Metric) -> &'static str {
    match metric {
        Metric::BodyAccelerationRms => "body acceleration",
        Metric::SuspensionDeflectionRms => "suspension deflection",
        Metric::TireDynamicLoadRms => "tire load",
        Metric::TireDeflectionRms => "tire deflection",
        _ => label(metric),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test(difference: f64, half: f64, p: f64) -> WelchTest {
        WelchTest {
            difference,
            standard_error: half / 2.0,
            t: difference / (half / 2.0),
            degrees_of_freedom: 30.0,
            p_value: p,
            ci95: (difference - half, difference + half),
        }
    }

    #[test]
    fn claims_are_judged_on_sign_significance_and_interval() {
        // Baseline mean 1.0: a difference of 0.16 +/- 0.01 is 16 % [15, 17] %.
        let w = test(0.16, 0.01, 1e-9);
        assert_eq!(
            claim_outcome(16.5, Some(&w), 1.0).0,
            ClaimOutcome::Reproduced
        );
        let (o, interval) = claim_outcome(9.9, Some(&w), 1.0);
        assert_eq!(o, ClaimOutcome::SameDirection);
        let (lo, hi) = interval.unwrap();
        assert!((lo - 15.0).abs() < 1e-9 && (hi - 17.0).abs() < 1e-9);
        assert_eq!(claim_outcome(-5.0, Some(&w), 1.0).0, ClaimOutcome::Opposite);
        let weak = test(0.16, 0.2, 0.3);
        assert_eq!(
            claim_outcome(16.5, Some(&weak), 1.0).0,
            ClaimOutcome::NoDifference
        );
        assert_eq!(
            claim_outcome(16.5, None, 1.0),
            (ClaimOutcome::Untested, None)
        );
    }
}
