//! How figures are shown to a reader: each metric's label and unit, the order of the tables, and
//! the number formats. Shared by every document and the CLI's table, so a number reads the same
//! everywhere. The CSV and JSON exports do not use these formats: they keep every digit.

use rig_core::metrics::{ConfidenceInterval, Metric};

/// Every metric, in the order the tables show them: the paper's three (Table 7) first.
pub const REPORT_ORDER: [Metric; 16] = [
    Metric::BodyAccelerationRms,
    Metric::SuspensionDeflectionRms,
    Metric::TireDynamicLoadRms,
    Metric::TireDeflectionRms,
    Metric::WeightedAccelerationRms,
    Metric::VibrationDoseValue,
    Metric::MaximumTransientVibrationValue,
    Metric::CrestFactor,
    Metric::DynamicLoadCoefficient,
    Metric::BodyAccelerationPeak,
    Metric::SuspensionDeflectionPeak,
    Metric::TireDeflectionPeak,
    Metric::TireDynamicLoadPeak,
    Metric::SprungDisplacementPeak,
    Metric::Overshoot,
    Metric::SettlingTime,
];

/// The key metrics: the CLI's summary table and the per-repeat tables (the full set is in
/// `metrics.csv`).
pub const KEY_METRICS: [Metric; 9] = [
    Metric::BodyAccelerationRms,
    Metric::SuspensionDeflectionRms,
    Metric::TireDynamicLoadRms,
    Metric::WeightedAccelerationRms,
    Metric::VibrationDoseValue,
    Metric::DynamicLoadCoefficient,
    Metric::SprungDisplacementPeak,
    Metric::Overshoot,
    Metric::SettlingTime,
];

/// A reader's name for the metric.
pub fn label(metric: Metric) -> &'static str {
    match metric {
        Metric::BodyAccelerationRms => "RMS body acceleration",
        Metric::BodyAccelerationPeak => "Peak body acceleration",
        Metric::SuspensionDeflectionRms => "RMS suspension dynamic deflection",
        Metric::SuspensionDeflectionPeak => "Peak suspension dynamic deflection",
        Metric::TireDeflectionRms => "RMS tire dynamic deflection",
        Metric::TireDeflectionPeak => "Peak tire dynamic deflection",
        Metric::TireDynamicLoadRms => "RMS tire dynamic load",
        Metric::TireDynamicLoadPeak => "Peak tire dynamic load",
        Metric::DynamicLoadCoefficient => "Dynamic load coefficient (DLC)",
        Metric::WeightedAccelerationRms => "Wk-weighted RMS body acceleration",
        Metric::CrestFactor => "Crest factor (Wk-weighted)",
        Metric::VibrationDoseValue => "VDV (Wk-weighted)",
        Metric::MaximumTransientVibrationValue => "MTVV (Wk-weighted, 1 s)",
        Metric::SprungDisplacementPeak => "Step: peak sprung displacement",
        Metric::Overshoot => "Step: overshoot",
        Metric::SettlingTime => "Step: settling time (2 % band)",
    }
}

/// The metric's unit as a reader writes it; `-` for a ratio.
pub fn unit(metric: Metric) -> &'static str {
    match metric {
        Metric::BodyAccelerationRms
        | Metric::BodyAccelerationPeak
        | Metric::WeightedAccelerationRms
        | Metric::MaximumTransientVibrationValue => "m/s²",
        Metric::SuspensionDeflectionRms
        | Metric::SuspensionDeflectionPeak
        | Metric::TireDeflectionRms
        | Metric::TireDeflectionPeak
        | Metric::SprungDisplacementPeak => "m",
        Metric::TireDynamicLoadRms | Metric::TireDynamicLoadPeak => "N",
        Metric::VibrationDoseValue => "m/s^1.75",
        Metric::DynamicLoadCoefficient | Metric::CrestFactor => "-",
        Metric::Overshoot => "%",
        Metric::SettlingTime => "s",
    }
}

/// `label (unit)`, or the label alone for a ratio.
pub fn label_with_unit(metric: Metric) -> String {
    match unit(metric) {
        "-" => label(metric).to_string(),
        u => format!("{} ({u})", label(metric)),
    }
}

/// Significant digits of the tables.
pub const SIGNIFICANT_DIGITS: usize = 4;

/// A figure to [`SIGNIFICANT_DIGITS`] significant digits (all of its integer digits if it has
/// more), in scientific notation below 1e-4; `-` for none, `NaN`/`inf` as such.
pub fn number(x: f64) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let magnitude = x.abs().log10().floor() as i32;
    if magnitude < -4 {
        return format!("{:.*e}", SIGNIFICANT_DIGITS - 1, x);
    }
    let decimals = (SIGNIFICANT_DIGITS as i32 - 1 - magnitude).max(0) as usize;
    format!("{x:.decimals$}")
}

/// [`number`] of an optional figure, `-` for none.
pub fn maybe(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_string(), number)
}

/// `mean ± std`, or the mean alone for a single run.
pub fn mean_std(mean: f64, std_dev: Option<f64>) -> String {
    match std_dev {
        Some(s) => format!("{} ± {}", number(mean), number(s)),
        None => number(mean),
    }
}

/// `[low, high]`, `-` for none.
pub fn interval(ci: Option<&ConfidenceInterval>) -> String {
    ci.map_or_else(
        || "-".to_string(),
        |c| format!("[{}, {}]", number(c.low), number(c.high)),
    )
}

/// An improvement rate, signed, one decimal: `+16.5 %`; `-` for none.
pub fn percent(x: Option<f64>) -> String {
    match x {
        Some(p) if p.is_finite() => format!("{p:+.1} %"),
        Some(p) => format!("{p} %"),
        None => "-".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(number(0.81), "0.8100");
        assert_eq!(number(0.0191), "0.01910");
        assert_eq!(number(4245.06), "4245");
        assert_eq!(number(123456.7), "123457");
        assert_eq!(number(-16.549), "-16.55");
        assert_eq!(number(0.000012345), "1.234e-5");
        assert_eq!(number(0.0), "0");
        assert_eq!(maybe(None), "-");
        assert_eq!(percent(Some(16.4948)), "+16.5 %");
        assert_eq!(percent(Some(-3.04)), "-3.0 %");
        assert_eq!(mean_std(0.81, Some(0.0123)), "0.8100 ± 0.01230");
    }

    #[test]
    fn the_report_order_has_every_metric_once() {
        for m in Metric::ALL {
            assert_eq!(REPORT_ORDER.iter().filter(|&&o| o == m).count(), 1, "{m}");
        }
    }
}
