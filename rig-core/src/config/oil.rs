//! The rig config's optional `[oil_temperature]` table: the strut's oil-temperature sensor, which
//! the DAQ sends in its own low-rate message (`DaqOilTemperature`), apart from the four 1 kHz
//! sensors. Its plausible range, its limit detectors (the usual tiers) and how long it may be
//! silent, in degC and ms. A config without the table describes a bench without the sensor: rigd
//! then neither expects the message nor checks the oil.

use serde::{Deserialize, Serialize};

use super::rig::{Detector, Range, validate_detectors};
use super::{Issue, Validate, join_path};
use crate::limits;

/// The channel name the oil sensor's trips and recording carry.
pub const OIL_TEMPERATURE_CHANNEL: &str = "oil_temperature";

/// The oil-temperature sensor (`[oil_temperature]`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OilTemperatureSensor {
    /// Free text about the sensor; empty when the key is left out.
    #[serde(default)]
    pub description: String,
    /// The DAQ sends `DaqOilTemperature` this often (the DBC's `GenMsgCycleTime`).
    pub period_ms: u32,
    /// No `DaqOilTemperature` for this long and the over-temperature check is blind: a warning;
    /// more than `period_ms`.
    pub timeout_ms: u32,
    /// A reading outside this range, degC, is a broken sensor, not the oil's temperature.
    pub plausible_range_c: Range,
    /// Limit detectors on the temperature, thresholds in degC inside `plausible_range_c`; names
    /// unique.
    #[serde(default)]
    pub detectors: Vec<Detector>,
}

impl Validate for OilTemperatureSensor {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        let field = |key: &str| join_path(path, key);
        let period_ok =
            limits::OIL_PERIOD_MS.check(issues, field("period_ms"), f64::from(self.period_ms));
        if limits::OIL_TIMEOUT_MS.check(issues, field("timeout_ms"), f64::from(self.timeout_ms))
            && period_ok
            && self.timeout_ms <= self.period_ms
        {
            issues.push(Issue::new(
                field("timeout_ms"),
                format!(
                    "{} ms must exceed period_ms ({} ms)",
                    self.timeout_ms, self.period_ms
                ),
            ));
        }
        let range_path = field("plausible_range_c");
        let before = issues.len();
        self.plausible_range_c.validate(&range_path, issues);
        let mut range_ok = issues.len() == before;
        for (key, v) in [
            ("min", self.plausible_range_c.min),
            ("max", self.plausible_range_c.max),
        ] {
            range_ok &= !v.is_finite()
                || limits::OIL_SENSOR_C.check(issues, join_path(&range_path, key), v);
        }
        let range = range_ok.then_some(self.plausible_range_c);
        validate_detectors(&self.detectors, range, "degC", path, issues);
    }
}
