//! How figures are shown to a reader: each metric's label and display unit (mm for deflections
//! and displacements, kN for tire loads), the order of the tables, and the one number format.
//! Shared by every document, the plots and the CLI's table, so a number reads the same
//! everywhere. The CSV and JSON exports do not use these formats: they keep every digit, in SI.
//!
//! The number format ([`NumberFormat`]) is chosen per column of numbers: every number gets
//! [`SIGNIFICANT_DIGITS`] significant digits, and a column is either all fixed notation or, when
//! one of its numbers is too small or too large for fixed notation to stay readable, all
//! scientific notation, so a reader never compares `0.0012` with `3.4e-5` in one column.

use rig_core::metrics::Metric;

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

/// The paper's three metrics (its Tables 6 and 7): the run-order (drift) plots and the drift
/// warnings are of these.
pub const PAPER_METRICS: [Metric; 3] = [
    Metric::BodyAccelerationRms,
    Metric::SuspensionDeflectionRms,
    Metric::TireDynamicLoadRms,
];

/// The key metrics: the CLI's summary table, the per-repeat tables and the verdict (the full
/// set is in the comparison tables and `metrics.csv`).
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

/// A unit a reader reads a quantity in, and its factor from the SI value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Millimetres, from metres.
    Millimetre,
    /// Kilonewtons, from newtons.
    Kilonewton,
    /// m/s².
    MetrePerSecondSquared,
    /// m/s^1.75 (VDV).
    VdvUnit,
    /// Seconds.
    Second,
    /// Per cent.
    Percent,
    /// Hertz.
    Hertz,
    /// A ratio: no unit.
    Ratio,
}

impl Unit {
    /// The unit's symbol, `""` for a ratio.
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Millimetre => "mm",
            Unit::Kilonewton => "kN",
            Unit::MetrePerSecondSquared => "m/s²",
            Unit::VdvUnit => "m/s^1.75",
            Unit::Second => "s",
            Unit::Percent => "%",
            Unit::Hertz => "Hz",
            Unit::Ratio => "",
        }
    }

    /// The factor from the SI value to this unit (1000 for mm from m).
    pub fn per_si(self) -> f64 {
        match self {
            Unit::Millimetre => 1e3,
            Unit::Kilonewton => 1e-3,
            _ => 1.0,
        }
    }

    /// `si` in this unit.
    pub fn from_si(self, si: f64) -> f64 {
        si * self.per_si()
    }
}

/// The unit the report shows the metric in: deflections and displacements in mm (the paper's
/// 0.0191 m reads 19.1 mm), tire loads in kN.
pub fn unit(metric: Metric) -> Unit {
    match metric {
        Metric::BodyAccelerationRms
        | Metric::BodyAccelerationPeak
        | Metric::WeightedAccelerationRms
        | Metric::MaximumTransientVibrationValue => Unit::MetrePerSecondSquared,
        Metric::SuspensionDeflectionRms
        | Metric::SuspensionDeflectionPeak
        | Metric::TireDeflectionRms
        | Metric::TireDeflectionPeak
        | Metric::SprungDisplacementPeak => Unit::Millimetre,
        Metric::TireDynamicLoadRms | Metric::TireDynamicLoadPeak => Unit::Kilonewton,
        Metric::VibrationDoseValue => Unit::VdvUnit,
        Metric::DynamicLoadCoefficient | Metric::CrestFactor => Unit::Ratio,
        Metric::Overshoot => Unit::Percent,
        Metric::SettlingTime => Unit::Second,
    }
}

/// The metric's value of a run in its display unit.
pub fn shown(metric: Metric, si: f64) -> f64 {
    unit(metric).from_si(si)
}

/// `label (unit)`, or the label alone for a ratio.
pub fn label_with_unit(metric: Metric) -> String {
    with_unit(label(metric), unit(metric))
}

/// `text (unit)`, or the text alone for a ratio.
pub fn with_unit(text: &str, unit: Unit) -> String {
    match unit.symbol() {
        "" => text.to_string(),
        u => format!("{text} ({u})"),
    }
}

/// Significant digits of every number the report shows (improvement rates aside: one decimal of
/// a per cent).
pub const SIGNIFICANT_DIGITS: usize = 4;

/// Below this magnitude in its display unit a number is the round-off of a zero (no sensor or
/// figure of the report resolves a nanometre, a micronewton or 1e-9 %): it is written `0` and does
/// not decide its column's notation.
pub const ROUND_OFF: f64 = 1e-9;

/// Fixed notation holds numbers from this magnitude up (0.0001 with 4 digits: `0.0001000`).
const FIXED_MIN: f64 = 1e-4;
/// ...to below this one (999 999).
const FIXED_MAX: f64 = 1e6;

/// Fixed or scientific notation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Notation {
    /// `0.8100`, `4245`.
    Fixed,
    /// `8.100e-1`.
    Scientific,
}

/// How the numbers of one column (or one sentence) are written: the one number format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NumberFormat {
    /// Fixed or scientific, for the whole column.
    pub notation: Notation,
    /// Significant digits of each number.
    pub significant: usize,
}

impl NumberFormat {
    /// The format of a column holding `values`: fixed notation when every finite value above
    /// [`ROUND_OFF`] is within 1e-4 <= |x| < 1e6, scientific otherwise; [`SIGNIFICANT_DIGITS`]
    /// digits.
    pub fn for_column(values: impl IntoIterator<Item = f64>) -> Self {
        Self::for_column_with(values, SIGNIFICANT_DIGITS)
    }

    /// [`NumberFormat::for_column`] with `significant` digits (at least 1).
    pub fn for_column_with(values: impl IntoIterator<Item = f64>, significant: usize) -> Self {
        let fixed = values
            .into_iter()
            .filter(|x| x.is_finite() && x.abs() >= ROUND_OFF)
            .all(|x| (FIXED_MIN..FIXED_MAX).contains(&x.abs()));
        Self {
            notation: if fixed {
                Notation::Fixed
            } else {
                Notation::Scientific
            },
            significant: significant.max(1),
        }
    }

    /// `x` in this format: `0` for zero (and its round-off, below [`ROUND_OFF`]), `NaN`, `inf`,
    /// `-inf` as such. Fixed notation keeps every integer digit of a number with more (`123457`).
    pub fn format(&self, x: f64) -> String {
        if x.is_nan() {
            return "NaN".to_string();
        }
        if x.is_infinite() {
            return if x > 0.0 { "inf" } else { "-inf" }.to_string();
        }
        if x.abs() < ROUND_OFF {
            return "0".to_string();
        }
        let digits = self.significant;
        match self.notation {
            Notation::Scientific => format!("{:.*e}", digits - 1, x),
            Notation::Fixed => {
                let decimals = |magnitude: i32| (digits as i32 - 1 - magnitude).max(0) as usize;
                let magnitude = x.abs().log10().floor() as i32;
                let text = format!("{x:.*}", decimals(magnitude));
                // Rounding can carry into the next decade (9.99996 -> 10.000): one decimal less.
                let rounded: f64 = text.parse().unwrap_or(x);
                if rounded.abs() >= 10f64.powi(magnitude + 1) {
                    format!("{x:.*}", decimals(magnitude + 1))
                } else {
                    text
                }
            }
        }
    }

    /// [`NumberFormat::format`] of an optional value, `-` for none.
    pub fn maybe(&self, x: Option<f64>) -> String {
        x.map_or_else(|| "-".to_string(), |v| self.format(v))
    }
}

/// One cell of a table before formatting.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number, formatted with the rest of its column.
    Number(f64),
    /// No value: `-`.
    Missing,
    /// Text as it is (a label, an improvement rate, a file name).
    Text(String),
}

impl Cell {
    /// A number, or `-` for none.
    pub fn maybe(x: Option<f64>) -> Self {
        x.map_or(Cell::Missing, Cell::Number)
    }
}

/// The rows' cells as text: each column's numbers in that column's [`NumberFormat`].
pub fn format_rows(rows: &[Vec<Cell>]) -> Vec<Vec<String>> {
    let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
    let formats: Vec<NumberFormat> = (0..columns)
        .map(|c| {
            NumberFormat::for_column(rows.iter().filter_map(|r| match r.get(c) {
                Some(Cell::Number(x)) => Some(*x),
                _ => None,
            }))
        })
        .collect();
    rows.iter()
        .map(|r| {
            r.iter()
                .zip(&formats)
                .map(|(cell, f)| match cell {
                    Cell::Number(x) => f.format(*x),
                    Cell::Missing => "-".to_string(),
                    Cell::Text(t) => t.clone(),
                })
                .collect()
        })
        .collect()
}

/// One number on its own (in a sentence): its own one-value column.
pub fn number(x: f64) -> String {
    NumberFormat::for_column([x]).format(x)
}

/// A value in a unit for a sentence: `19.10 mm`.
pub fn quantity(si: f64, unit: Unit) -> String {
    let v = unit.from_si(si);
    match unit.symbol() {
        "" => number(v),
        "%" => format!("{} %", number(v)),
        u => format!("{} {u}", number(v)),
    }
}

/// Significant digits of a number as printed in a paper's table, from its shortest round-trip
/// form (`0.0191` -> 3, `4245.06` -> 6), so that it is shown to the digits it was printed with.
pub fn printed_digits(x: f64) -> usize {
    let text = format!("{}", x.abs());
    let digits: String = text.chars().filter(char::is_ascii_digit).collect();
    let significant = digits.trim_start_matches('0');
    // An integer's trailing zeros (`4200`) are taken as significant: the paper prints none.
    significant.len().max(1)
}

/// An improvement rate, signed, one decimal: `+16.5 %`; `-` for none.
pub fn percent(x: Option<f64>) -> String {
    match x {
        Some(p) if p.is_finite() => format!("{p:+.1} %"),
        Some(p) => format!("{p} %"),
        None => "-".to_string(),
    }
}

/// A p-value for a sentence: `p = 0.032`, or `p < 1e-15` below what a double resolves next to 1.
pub fn p_value(p: f64) -> String {
    if p < 1e-15 {
        "p < 1e-15".to_string()
    } else if p < 1e-3 {
        format!("p = {p:.1e}")
    } else {
        format!("p = {p:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn column(values: &[f64]) -> Vec<String> {
        let f = NumberFormat::for_column(values.iter().copied());
        values.iter().map(|&v| f.format(v)).collect()
    }

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(number(0.81), "0.8100");
        assert_eq!(number(0.0191), "0.01910");
        assert_eq!(number(4245.06), "4245");
        assert_eq!(number(123456.7), "123457");
        assert_eq!(number(-16.549), "-16.55");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
        // On its own a tiny number is scientific.
        assert_eq!(number(0.000012345), "1.234e-5");
        assert_eq!(number(2.5e6), "2.500e6");
        // Rounding into the next decade keeps four digits.
        assert_eq!(number(9.99996), "10.00");
        assert_eq!(number(0.099999), "0.1000");
        assert_eq!(number(999.96), "1000");
        assert_eq!(percent(Some(16.4948)), "+16.5 %");
        assert_eq!(percent(Some(-3.04)), "-3.0 %");
        assert_eq!(percent(None), "-");
    }

    #[test]
    fn a_column_is_all_fixed_or_all_scientific() {
        assert_eq!(
            column(&[0.5882, 3.679, 1715.0, 0.0]),
            ["0.5882", "3.679", "1715", "0"]
        );
        // One value out of the fixed range turns the whole column scientific.
        assert_eq!(
            column(&[0.5882, 2.197e-5, 1715.0]),
            ["5.882e-1", "2.197e-5", "1.715e3"]
        );
        for col in [column(&[1e-9, 1.0, 2.0]), column(&[0.2, 0.3])] {
            let scientific = col.iter().filter(|c| c.contains('e')).count();
            assert!(scientific == 0 || scientific == col.len(), "{col:?}");
        }
        // Non-finite values and round-off do not decide the notation.
        assert_eq!(column(&[f64::NAN, 0.25]), ["NaN", "0.2500"]);
        assert_eq!(column(&[2.4e-13, -8.5e-15, 0.25]), ["0", "0", "0.2500"]);
        let f = NumberFormat::for_column_with([19.1], 3);
        assert_eq!(f.format(0.0191 * 1e3), "19.1");
        assert_eq!(f.maybe(None), "-");
    }

    #[test]
    fn table_rows_are_formatted_column_by_column() {
        let rows = vec![
            vec![Cell::Text("a".into()), Cell::Number(0.5), Cell::Number(1.0)],
            vec![Cell::Text("b".into()), Cell::Missing, Cell::Number(2e-6)],
        ];
        assert_eq!(
            format_rows(&rows),
            [["a", "0.5000", "1.000e0"], ["b", "-", "2.000e-6"]]
        );
    }

    #[test]
    fn display_units_and_printed_digits() {
        assert_eq!(
            label_with_unit(Metric::SuspensionDeflectionRms),
            "RMS suspension dynamic deflection (mm)"
        );
        assert_eq!(
            label_with_unit(Metric::TireDynamicLoadRms),
            "RMS tire dynamic load (kN)"
        );
        assert_eq!(
            label_with_unit(Metric::CrestFactor),
            "Crest factor (Wk-weighted)"
        );
        assert_eq!(quantity(0.0191, Unit::Millimetre), "19.10 mm");
        assert_eq!(quantity(4245.06, Unit::Kilonewton), "4.245 kN");
        assert_eq!(printed_digits(0.0191), 3);
        assert_eq!(printed_digits(4245.06), 6);
        assert_eq!(printed_digits(0.97), 2);
        assert_eq!(printed_digits(16.5), 3);
        assert_eq!(p_value(0.0321), "p = 0.032");
        assert_eq!(p_value(2.5e-7), "p = 2.5e-7");
        assert_eq!(p_value(0.0), "p < 1e-15");
    }

    #[test]
    fn the_report_order_has_every_metric_once() {
        for m in Metric::ALL {
            assert_eq!(REPORT_ORDER.iter().filter(|&&o| o == m).count(), 1, "{m}");
        }
    }
}
