//! The paper's published figures (Yang et al., section 4), shown beside ours for reference only:
//! they are the paper's numbers, from its bench and its simulation, not ours.
//!
//! - Table 7, bench test, ISO 8608 class D road, the best of 20 runs: original and optimized
//!   hydro-pneumatic suspension. (Its air-suspension column is a different vehicle and is left out.)
//! - Table 6, simulation (MATLAB, 1000 points per curve), class D road. Its third row is the tire
//!   deflection, not the tire load.
//!
//! Both compare the original design (Table 2) with the optimized one (Table 5) on a class D road:
//! the report sets them beside a comparison only when its variants are those designs
//! ([`PaperDesign::matches`]) and its excitation is a road ([`is_road`]).

use rig_core::metrics::Metric;

/// One row of a paper table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// The metric the row reports.
    pub metric: Metric,
    /// The original suspension's value, in the metric's unit.
    pub original: f64,
    /// The optimized suspension's value, in the metric's unit.
    pub optimized: f64,
    /// As printed, %.
    pub improvement_pct: f64,
}

/// A table of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTable {
    /// The table's name in the paper (`Table 7`).
    pub name: &'static str,
    /// Where its numbers come from (bench or simulation, road, runs).
    pub source: &'static str,
    /// Its rows, in the paper's order.
    pub rows: &'static [PaperRow],
}

impl PaperTable {
    /// The row of `metric`, if the table has one.
    pub fn row(&self, metric: Metric) -> Option<&PaperRow> {
        self.rows.iter().find(|r| r.metric == metric)
    }
}

/// The paper's Table 7: bench test, class D road, best of 20 runs.
pub const TABLE_7: PaperTable = PaperTable {
    name: "Table 7",
    source: "bench test, class D road, best of 20 runs",
    rows: &[
        PaperRow {
            metric: Metric::BodyAccelerationRms,
            original: 0.97,
            optimized: 0.81,
            improvement_pct: 16.5,
        },
        PaperRow {
            metric: Metric::SuspensionDeflectionRms,
            original: 0.0191,
            optimized: 0.0172,
            improvement_pct: 9.9,
        },
        PaperRow {
            metric: Metric::TireDynamicLoadRms,
            original: 4245.06,
            optimized: 4207.64,
            improvement_pct: 0.9,
        },
    ],
};

/// The paper's Table 6: simulation, class D road.
pub const TABLE_6: PaperTable = PaperTable {
    name: "Table 6",
    source: "simulation, class D road",
    rows: &[
        PaperRow {
            metric: Metric::BodyAccelerationRms,
            original: 0.72,
            optimized: 0.59,
            improvement_pct: 18.1,
        },
        PaperRow {
            metric: Metric::SuspensionDeflectionRms,
            original: 0.023,
            optimized: 0.019,
            improvement_pct: 17.4,
        },
        PaperRow {
            metric: Metric::TireDeflectionRms,
            original: 0.0062,
            optimized: 0.0061,
            improvement_pct: 1.6,
        },
    ],
};

/// A design the paper compares: its five design variables (Table 2 original, Table 5 optimized
/// "model selection" column), by the recordings' metadata keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperDesign {
    /// The design's name in the paper's tables.
    pub name: &'static str,
    /// `(metadata key, value)` of each design variable.
    pub variables: [(&'static str, f64); 5],
}

/// Table 2: the original oil circuit.
pub const ORIGINAL: PaperDesign = PaperDesign {
    name: "original",
    variables: [
        ("strut.piston_diameter_mm", 63.0),
        ("strut.rod_diameter_mm", 35.0),
        ("orifices.thick_diameter_mm", 4.0),
        ("orifices.slender_diameter_mm", 4.0),
        ("gas.charge_volume_l", 2.5),
    ],
};

/// Table 5, model selection: the optimized circuit that was built.
pub const OPTIMIZED: PaperDesign = PaperDesign {
    name: "optimized",
    variables: [
        ("strut.piston_diameter_mm", 80.0),
        ("strut.rod_diameter_mm", 40.0),
        ("orifices.thick_diameter_mm", 6.0),
        ("orifices.slender_diameter_mm", 4.5),
        ("gas.charge_volume_l", 3.0),
    ],
};

/// How a variant was matched to a paper design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignMatch {
    /// Its recorded design variables are the design's.
    Parameters,
    /// Its recordings carry no design variables; its name is the design's.
    Name,
}

impl PaperDesign {
    /// Whether a variant named `name` whose recordings carry `parameters` is this design.
    pub fn matches(
        &self,
        name: &str,
        parameters: &std::collections::BTreeMap<String, String>,
    ) -> Option<DesignMatch> {
        let recorded: Vec<Option<f64>> = self
            .variables
            .iter()
            .map(|(key, _)| parameters.get(*key).and_then(|v| v.parse().ok()))
            .collect();
        if recorded.iter().all(Option::is_none) {
            return (name == self.name).then_some(DesignMatch::Name);
        }
        let same = self
            .variables
            .iter()
            .zip(&recorded)
            .all(|((_, want), got)| got.is_some_and(|g| (g - want).abs() <= 1e-9 * want.abs()));
        same.then_some(DesignMatch::Parameters)
    }
}

/// Whether an excitation kind is a road profile, the input of the paper's Tables 6 and 7.
pub fn is_road(kind: &str) -> bool {
    let kind = kind.to_ascii_lowercase();
    kind.contains("road") || kind.contains("8608")
}

#[cfg(test)]
mod tests {
    use super::*;
    use rig_core::metrics::improvement_rate_pct;

    #[test]
    fn designs_match_by_their_recorded_variables_or_else_by_name() {
        let mut params: std::collections::BTreeMap<String, String> = OPTIMIZED
            .variables
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        assert_eq!(
            OPTIMIZED.matches("mine", &params),
            Some(DesignMatch::Parameters)
        );
        assert_eq!(ORIGINAL.matches("original", &params), None);
        params.insert("orifices.thick_diameter_mm".into(), "5.5".into());
        assert_eq!(OPTIMIZED.matches("optimized", &params), None);
        let none = Default::default();
        assert_eq!(
            OPTIMIZED.matches("optimized", &none),
            Some(DesignMatch::Name)
        );
        assert_eq!(OPTIMIZED.matches("own-design", &none), None);
    }

    #[test]
    fn the_printed_rates_follow_from_the_printed_values() {
        for table in [TABLE_6, TABLE_7] {
            for row in table.rows {
                let rate = improvement_rate_pct(row.original, row.optimized).unwrap();
                assert!(
                    (rate - row.improvement_pct).abs() < 0.06,
                    "{} {}: {rate} vs {}",
                    table.name,
                    row.metric,
                    row.improvement_pct
                );
            }
        }
    }
}
