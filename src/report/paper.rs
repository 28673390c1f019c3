//! The paper's published figures (Yang et al., section 4), shown beside ours for reference only:
//! they are the paper's numbers, from its bench and its simulation, not ours.
//!
//! - Table 7, bench test, ISO 8608 class D road, the best of 20 runs: original and optimized
//!   hydro-pneumatic suspension. (Its air-suspension column is a different vehicle and is left out.)
//! - Table 6, simulation (MATLAB, 1000 points per curve), class D road. Its third row is the tire
//!   deflection, not the tire load.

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
