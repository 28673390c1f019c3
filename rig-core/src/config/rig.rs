//! The rig config: what the bench is (CAN bus, nodes, rates, actuator limits, sensors with their
//! limit detectors, tire stiffness, protocol defaults), as typed structs with units in the key
//! names, and the checks that need nothing but the config itself. The checks against the DBC
//! are in `rig_load`.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::oil::OilTemperatureSensor;
use super::{Issue, Validate, join_path};
use crate::limits;

/// A rig config file (`rig-configs/*.toml`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RigConfig {
    /// Short name of the bench, used in recordings and reports.
    pub name: String,
    /// Free text about the bench; empty when the key is left out.
    #[serde(default)]
    pub description: String,
    /// The DBC file, relative to the config file.
    pub dbc: PathBuf,
    /// The CAN interface the bench's nodes are on.
    pub can: CanConfig,
    /// The CAN node ids of rigd, the actuator controller and the DAQ.
    pub nodes: NodeIds,
    /// Frame rates, heartbeat periods and the timeouts that derive from them.
    pub timing: Timing,
    /// The actuator's stroke, travel, speed limits and watchdogs.
    pub actuator: ActuatorLimits,
    /// The simulated tire: the coil spring between actuator and unsprung mass.
    pub tire: Tire,
    /// Checks run before a recording starts.
    pub preflight: Preflight,
    /// The test protocol's defaults: excitation length, repeats, rest.
    pub test_protocol: TestProtocol,
    /// The bench's sensors, one for each [`SensorRole`]; names, roles and (message, signal) pairs are
    /// unique.
    pub sensors: Vec<Sensor>,
    /// The strut's oil-temperature sensor, if the bench has one (`[oil_temperature]`; optional:
    /// absent, rigd neither expects its message nor checks the oil).
    #[serde(default)]
    pub oil_temperature: Option<OilTemperatureSensor>,
}

/// The CAN interface and its bit rate.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CanConfig {
    /// SocketCAN interface name.
    pub interface: String,
    /// Bus bit rate in bit/s, 1 to 1 000 000 (classic CAN); used to compute the bus load.
    pub bitrate_bps: u32,
}

/// CAN node ids (1 to 127); node `n` sends its heartbeat on `0x700 + n`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NodeIds {
    /// rigd's own node id.
    pub rigd: u8,
    /// The actuator controller's node id.
    pub actuator: u8,
    /// The DAQ node's node id.
    pub daq: u8,
}

/// Frame rates and periods of the bus traffic, and the timeouts derived from them.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Rate of `ActuatorCmd` (and of the actuator's `ActuatorStatus`).
    pub control_rate_hz: f64,
    /// Rate of the DAQ's sample frames.
    pub sample_rate_hz: f64,
    /// Every node's heartbeat period.
    pub heartbeat_period_ms: u32,
    /// A node whose heartbeat is older than this is missing.
    pub heartbeat_timeout_ms: u32,
    /// Period of the DAQ's status frame.
    pub daq_status_period_ms: u32,
    /// A sensor with no sample for this long is stale.
    pub sensor_timeout_ms: u32,
}

/// A closed interval `{ min = .., max = .. }` in the unit its key or its owner names.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// Lower bound, included; finite.
    pub min: f64,
    /// Upper bound, included; finite and greater than `min`.
    pub max: f64,
}

impl Range {
    /// Whether `v` is within the interval, both ends included.
    pub fn contains(&self, v: f64) -> bool {
        self.min <= v && v <= self.max
    }
}

impl Validate for Range {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        if !self.min.is_finite() {
            issues.push(Issue::new(
                join_path(path, "min"),
                "must be a finite number",
            ));
        } else if !self.max.is_finite() {
            issues.push(Issue::new(
                join_path(path, "max"),
                "must be a finite number",
            ));
        } else if self.min > self.max {
            issues.push(Issue::new(
                path,
                format!("min {} > max {}", self.min, self.max),
            ));
        } else if self.min == self.max {
            issues.push(Issue::new(
                path,
                format!("min = max = {}: the range is empty", self.min),
            ));
        }
    }
}

/// The servo actuator's limits, which every excitation is checked against before any motion.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorLimits {
    /// Full mechanical stroke of the actuator in mm; `travel_mm` must span no more than this.
    pub stroke_mm: f64,
    /// Positions the actuator may be commanded to, 0 at mid-stroke.
    pub travel_mm: Range,
    /// Position in mm the actuator starts from and ramps back to after a run; within `travel_mm`.
    pub home_position_mm: f64,
    /// Largest actuator velocity in m/s an excitation may demand; the ramp velocity may not exceed it.
    pub max_velocity_mps: f64,
    /// Largest actuator acceleration in m/s^2 an excitation may demand.
    pub max_acceleration_mps2: f64,
    /// Speed of the ramps to the start position and back home.
    pub ramp_velocity_mps: f64,
    /// Largest allowed |setpoint - measured position| while moving.
    pub following_error_limit_mm: f64,
    /// The actuator faults when no valid command arrives for this long.
    pub command_watchdog_ms: u32,
    /// Time the actuator has to report Enabled once rigd asks it to; the run's enable phase lasts
    /// this long. Optional: the bench's servo drive enables within 200 ms.
    #[serde(default = "default_enable_timeout_ms")]
    pub enable_timeout_ms: u32,
}

/// [`ActuatorLimits::enable_timeout_ms`] when a config does not set it.
pub const DEFAULT_ENABLE_TIMEOUT_MS: u32 = 200;

fn default_enable_timeout_ms() -> u32 {
    DEFAULT_ENABLE_TIMEOUT_MS
}

/// The simulated tire of the bench.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Tire {
    /// Stiffness k_t of the coil spring simulating the tire: tire load = k_t * tire deflection.
    pub stiffness_n_per_m: f64,
}

/// Checks made before a recording starts.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Preflight {
    /// Free disk space needed for a recording to start.
    pub min_free_disk_mb: u64,
}

/// Defaults of the test protocol (a campaign plan may override them).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TestProtocol {
    /// Default length of one run's excitation in s; positive.
    pub excitation_s: f64,
    /// Default number of repeats of each run; at least 1.
    pub repeats: u32,
    /// Default rest between two runs in s; 0 or more.
    pub rest_s: f64,
}

/// What a sensor measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorRole {
    /// Sensor 1: bench frame to mass block, x_s.
    SprungDisplacement,
    /// Sensor 2: accelerometer on the mass block.
    BodyAcceleration,
    /// Sensor 3: across the hydraulic cylinder, x_s - x_u.
    SuspensionDeflection,
    /// Sensor 4: across the simulated tire spring, x_u - w.
    TireDeflection,
}

impl SensorRole {
    /// Every role, in the order of the per-sensor arrays (see [`SensorRole::index`]).
    pub const ALL: [SensorRole; 4] = [
        SensorRole::SprungDisplacement,
        SensorRole::BodyAcceleration,
        SensorRole::SuspensionDeflection,
        SensorRole::TireDeflection,
    ];

    /// Position in [`SensorRole::ALL`], the order of every per-sensor array
    /// ([`crate::sample::PerSensor`]).
    pub const fn index(self) -> usize {
        match self {
            SensorRole::SprungDisplacement => 0,
            SensorRole::BodyAcceleration => 1,
            SensorRole::SuspensionDeflection => 2,
            SensorRole::TireDeflection => 3,
        }
    }

    /// The quantity's one name with its SI unit, as a JSON field, CSV column and series name
    /// (`body_acceleration_mps2`).
    pub fn key(self) -> &'static str {
        match self {
            SensorRole::SprungDisplacement => "sprung_displacement_m",
            SensorRole::BodyAcceleration => "body_acceleration_mps2",
            SensorRole::SuspensionDeflection => "suspension_deflection_m",
            SensorRole::TireDeflection => "tire_deflection_m",
        }
    }

    /// The name used in config files.
    pub fn as_str(self) -> &'static str {
        match self {
            SensorRole::SprungDisplacement => "sprung-displacement",
            SensorRole::BodyAcceleration => "body-acceleration",
            SensorRole::SuspensionDeflection => "suspension-deflection",
            SensorRole::TireDeflection => "tire-deflection",
        }
    }
}

/// What a tripped limit detector does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Action {
    /// Record and show the trip; the run goes on.
    Indicate,
    /// End the run with a controlled ramp home.
    StopRun,
    /// Emergency stop of the actuator.
    EStop,
}

/// A bench sensor and where the DAQ puts it on the bus.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// Unique name, used in recordings (`sprung_displacement`).
    pub name: String,
    /// The quantity the sensor measures; each role is given to exactly one sensor.
    pub role: SensorRole,
    /// Free text about the sensor; empty when the key is left out.
    #[serde(default)]
    pub description: String,
    /// DBC message and signal carrying the value.
    pub message: String,
    /// DBC signal in `message` carrying the value.
    pub signal: String,
    /// Unit of the value, of `plausible_range` and of the detector thresholds; must be the DBC
    /// signal's unit.
    pub unit: String,
    /// Values outside this range mean a broken or misplaced sensor: preflight refuses to start.
    pub plausible_range: Range,
    /// Limit detectors watching the value; names unique within the sensor.
    #[serde(default)]
    pub detectors: Vec<Detector>,
}

/// A limit detector on a sensor: trips when the value goes above `above` or below `below`
/// (in the sensor's unit), and then takes `action`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Detector {
    /// Unique name within the sensor, reported when the detector trips.
    pub name: String,
    /// Threshold in the sensor's unit: trips when the value goes above it; inside `plausible_range`.
    pub above: Option<f64>,
    /// Threshold in the sensor's unit: trips when the value goes below it; less than `above`.
    pub below: Option<f64>,
    /// What a trip does.
    pub action: Action,
}

fn positive(issues: &mut Vec<Issue>, path: &str, key: &str, v: f64) {
    if !(v.is_finite() && v > 0.0) {
        issues.push(Issue::new(
            join_path(path, key),
            format!("must be positive, is {v}"),
        ));
    }
}

impl Validate for RigConfig {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        if self.name.trim().is_empty() {
            issues.push(Issue::new(join_path(path, "name"), "must not be empty"));
        }
        if self.dbc.as_os_str().is_empty() {
            issues.push(Issue::new(join_path(path, "dbc"), "must name the DBC file"));
        }
        self.can.validate(&join_path(path, "can"), issues);
        self.nodes.validate(&join_path(path, "nodes"), issues);
        self.timing.validate(&join_path(path, "timing"), issues);
        self.actuator.validate(&join_path(path, "actuator"), issues);
        self.check_watchdog(path, issues);
        positive(
            issues,
            &join_path(path, "tire"),
            "stiffness_n_per_m",
            self.tire.stiffness_n_per_m,
        );
        limits::MIN_FREE_DISK_MB.check(
            issues,
            join_path(path, "preflight.min_free_disk_mb"),
            self.preflight.min_free_disk_mb as f64,
        );
        self.test_protocol
            .validate(&join_path(path, "test_protocol"), issues);
        self.validate_sensors(path, issues);
        if let Some(oil) = &self.oil_temperature {
            oil.validate(&join_path(path, "oil_temperature"), issues);
        }
    }
}

impl RigConfig {
    /// The actuator's watchdog must outlast a control period, or it trips between two commands;
    /// the enable window likewise, or no status can come back in it.
    fn check_watchdog(&self, path: &str, issues: &mut Vec<Issue>) {
        let rate = self.timing.control_rate_hz;
        if limits::CONTROL_RATE_HZ.contains(rate) {
            let period_ms = 1000.0 / rate;
            // The enable window must hold a command out and a status back, with a period to spare.
            for (key, ms) in [
                ("command_watchdog_ms", self.actuator.command_watchdog_ms),
                ("enable_timeout_ms", self.actuator.enable_timeout_ms),
            ] {
                if f64::from(ms) <= 2.0 * period_ms {
                    issues.push(Issue::new(
                        join_path(path, &format!("actuator.{key}")),
                        format!(
                            "{ms} ms must exceed two control periods ({} ms at {rate} Hz)",
                            2.0 * period_ms
                        ),
                    ));
                }
            }
        }
    }

    fn validate_sensors(&self, path: &str, issues: &mut Vec<Issue>) {
        let list = join_path(path, "sensors");
        for (i, s) in self.sensors.iter().enumerate() {
            let p = format!("{list}[{i}]");
            s.validate(&p, issues);
            if self.sensors[..i].iter().any(|o| o.name == s.name) {
                issues.push(Issue::new(
                    join_path(&p, "name"),
                    format!("sensor name {} is used twice", s.name),
                ));
            }
            if self.sensors[..i].iter().any(|o| o.role == s.role) {
                issues.push(Issue::new(
                    join_path(&p, "role"),
                    format!(
                        "role {} is already given to another sensor",
                        s.role.as_str()
                    ),
                ));
            }
            if self.sensors[..i]
                .iter()
                .any(|o| o.message == s.message && o.signal == s.signal)
            {
                issues.push(Issue::new(
                    join_path(&p, "signal"),
                    format!(
                        "{}.{} is already read by another sensor",
                        s.message, s.signal
                    ),
                ));
            }
        }
        for role in SensorRole::ALL {
            if !self.sensors.iter().any(|s| s.role == role) {
                issues.push(Issue::new(
                    &list,
                    format!("no sensor has role {}", role.as_str()),
                ));
            }
        }
    }
}

impl Validate for CanConfig {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        // Linux interface names are at most 15 bytes (IFNAMSIZ - 1).
        if self.interface.is_empty() || self.interface.len() > 15 {
            issues.push(Issue::new(
                join_path(path, "interface"),
                format!(
                    "\"{}\" is not a network interface name (1 to 15 characters)",
                    self.interface
                ),
            ));
        }
        limits::BITRATE_BPS.check(
            issues,
            join_path(path, "bitrate_bps"),
            f64::from(self.bitrate_bps),
        );
    }
}

impl Validate for NodeIds {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        let ids = [
            ("rigd", self.rigd),
            ("actuator", self.actuator),
            ("daq", self.daq),
        ];
        for (i, (key, id)) in ids.iter().enumerate() {
            if !(1..=127).contains(id) {
                issues.push(Issue::new(
                    join_path(path, key),
                    format!("node id {id} is outside 1 to 127"),
                ));
            }
            if let Some((other, _)) = ids[..i].iter().find(|(_, o)| o == id) {
                issues.push(Issue::new(
                    join_path(path, key),
                    format!("node id {id} is also used by nodes.{other}"),
                ));
            }
        }
    }
}

impl Validate for Timing {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        let field = |key: &str| join_path(path, key);
        limits::CONTROL_RATE_HZ.check(issues, field("control_rate_hz"), self.control_rate_hz);
        let sample_rate_ok =
            limits::SAMPLE_RATE_HZ.check(issues, field("sample_rate_hz"), self.sample_rate_hz);
        for (key, ms) in [
            ("heartbeat_period_ms", self.heartbeat_period_ms),
            ("daq_status_period_ms", self.daq_status_period_ms),
        ] {
            limits::STATUS_PERIOD_MS.check(issues, field(key), f64::from(ms));
        }
        let timeout_ms = self.heartbeat_timeout_ms;
        let timeout_field = field("heartbeat_timeout_ms");
        if limits::HEARTBEAT_TIMEOUT_MS.check(issues, timeout_field.clone(), f64::from(timeout_ms))
            && timeout_ms <= self.heartbeat_period_ms
        {
            issues.push(Issue::new(
                timeout_field,
                format!(
                    "{timeout_ms} ms must exceed heartbeat_period_ms ({} ms)",
                    self.heartbeat_period_ms
                ),
            ));
        }
        let sensor_ms = f64::from(self.sensor_timeout_ms);
        let sensor_field = field("sensor_timeout_ms");
        if limits::SENSOR_TIMEOUT_MS.check(issues, sensor_field.clone(), sensor_ms)
            && sample_rate_ok
        {
            let period_ms = 1000.0 / self.sample_rate_hz;
            if sensor_ms <= period_ms {
                issues.push(Issue::new(
                    sensor_field,
                    format!(
                        "{} ms must exceed the sample period ({period_ms} ms)",
                        self.sensor_timeout_ms
                    ),
                ));
            }
        }
    }
}

impl Validate for ActuatorLimits {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        positive(issues, path, "stroke_mm", self.stroke_mm);
        let travel = join_path(path, "travel_mm");
        let before = issues.len();
        self.travel_mm.validate(&travel, issues);
        if issues.len() == before {
            let span = self.travel_mm.max - self.travel_mm.min;
            if span > self.stroke_mm {
                issues.push(Issue::new(
                    &travel,
                    format!(
                        "spans {span} mm, more than the {} mm stroke",
                        self.stroke_mm
                    ),
                ));
            }
            if !self.travel_mm.contains(self.home_position_mm) {
                issues.push(Issue::new(
                    join_path(path, "home_position_mm"),
                    format!(
                        "{} is outside travel_mm {} to {}",
                        self.home_position_mm, self.travel_mm.min, self.travel_mm.max
                    ),
                ));
            }
        }
        let field = |key: &str| join_path(path, key);
        let velocity_ok = limits::MAX_VELOCITY_MPS.check(
            issues,
            field("max_velocity_mps"),
            self.max_velocity_mps,
        );
        limits::MAX_ACCELERATION_MPS2.check(
            issues,
            field("max_acceleration_mps2"),
            self.max_acceleration_mps2,
        );
        let ramp_ok = limits::RAMP_VELOCITY_MPS.check(
            issues,
            field("ramp_velocity_mps"),
            self.ramp_velocity_mps,
        );
        if velocity_ok && ramp_ok && self.ramp_velocity_mps > self.max_velocity_mps {
            issues.push(Issue::new(
                join_path(path, "ramp_velocity_mps"),
                format!(
                    "{} m/s is above max_velocity_mps ({} m/s)",
                    self.ramp_velocity_mps, self.max_velocity_mps
                ),
            ));
        }
        positive(
            issues,
            path,
            "following_error_limit_mm",
            self.following_error_limit_mm,
        );
        limits::COMMAND_WATCHDOG_MS.check(
            issues,
            field("command_watchdog_ms"),
            f64::from(self.command_watchdog_ms),
        );
        limits::ENABLE_TIMEOUT_MS.check(
            issues,
            field("enable_timeout_ms"),
            f64::from(self.enable_timeout_ms),
        );
    }
}

impl Validate for TestProtocol {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        let field = |key: &str| join_path(path, key);
        limits::EXCITATION_S.check(issues, field("excitation_s"), self.excitation_s);
        limits::REPEATS.check(issues, field("repeats"), f64::from(self.repeats));
        limits::REST_S.check(issues, field("rest_s"), self.rest_s);
    }
}

impl Validate for Sensor {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        for (key, v) in [
            ("name", &self.name),
            ("message", &self.message),
            ("signal", &self.signal),
        ] {
            if v.trim().is_empty() {
                issues.push(Issue::new(join_path(path, key), "must not be empty"));
            }
        }
        if crate::units::sensor_unit(self.role, &self.unit).is_none() {
            issues.push(Issue::new(
                join_path(path, "unit"),
                format!(
                    "`{}` is not a unit a {} sensor reports in ({})",
                    self.unit,
                    self.role.as_str(),
                    crate::units::known_units(self.role)
                ),
            ));
        }
        let range_path = join_path(path, "plausible_range");
        let before = issues.len();
        self.plausible_range.validate(&range_path, issues);
        let range = (issues.len() == before).then_some(self.plausible_range);
        validate_detectors(&self.detectors, range, &self.unit, path, issues);
    }
}

/// A sensor's `detectors` (at `path.detectors`): names unique, each one valid, and its thresholds
/// inside `range` (when the range itself is valid), in `unit`.
pub(super) fn validate_detectors(
    detectors: &[Detector],
    range: Option<Range>,
    unit: &str,
    path: &str,
    issues: &mut Vec<Issue>,
) {
    for (i, d) in detectors.iter().enumerate() {
        let p = format!("{}[{i}]", join_path(path, "detectors"));
        if detectors[..i].iter().any(|o| o.name == d.name) {
            issues.push(Issue::new(
                join_path(&p, "name"),
                format!("detector name {} is used twice", d.name),
            ));
        }
        d.validate(&p, issues);
        let Some(r) = range else {
            continue;
        };
        for (key, t) in [("above", d.above), ("below", d.below)] {
            if let Some(t) = t.filter(|t| t.is_finite() && !r.contains(*t)) {
                issues.push(Issue::new(
                    join_path(&p, key),
                    format!(
                        "threshold {t} {unit} is outside the plausible range {} to {}",
                        r.min, r.max
                    ),
                ));
            }
        }
    }
}

impl Validate for Detector {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        if self.name.trim().is_empty() {
            issues.push(Issue::new(join_path(path, "name"), "must not be empty"));
        }
        match (self.above, self.below) {
            (None, None) => {
                issues.push(Issue::new(path, "needs a threshold: above, below or both"))
            }
            (above, below) => {
                for (key, t) in [("above", above), ("below", below)] {
                    if t.is_some_and(|t| !t.is_finite()) {
                        issues.push(Issue::new(join_path(path, key), "must be a finite number"));
                    }
                }
                if let (Some(a), Some(b)) = (above, below)
                    && b >= a
                {
                    issues.push(Issue::new(
                        path,
                        format!("below {b} >= above {a}: it would always trip"),
                    ));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::from_toml_str;

    const BENCH: &str = include_str!("../../../rig-configs/3wpg-3000.toml");

    /// The bench config with its `enable_timeout_ms` line replaced by `line` ("" drops it).
    fn with_enable_line(line: &str) -> Result<RigConfig, String> {
        let text: String = BENCH
            .lines()
            .map(|l| {
                if l.starts_with("enable_timeout_ms") {
                    line.to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        assert_ne!(text, BENCH, "the bench config sets enable_timeout_ms");
        from_toml_str::<RigConfig>("bench.toml", &text).map_err(|e| e.to_string())
    }

    #[test]
    fn the_enable_timeout_defaults_to_200_ms() {
        let rig = with_enable_line("").unwrap();
        assert_eq!(rig.actuator.enable_timeout_ms, 200);
        assert_eq!(
            with_enable_line("enable_timeout_ms = 2000")
                .unwrap()
                .actuator
                .enable_timeout_ms,
            2000
        );
    }

    #[test]
    fn an_enable_timeout_out_of_range_is_named() {
        // At 1 kHz two control periods are 2 ms.
        let e = with_enable_line("enable_timeout_ms = 2").unwrap_err();
        assert!(
            e.contains(
                "actuator.enable_timeout_ms: 2 ms must exceed two control periods (2 ms at 1000 Hz)"
            ),
            "{e}"
        );
        let e = with_enable_line("enable_timeout_ms = 0").unwrap_err();
        assert!(
            e.contains("actuator.enable_timeout_ms: 0 ms: must be 1 to 60000 ms"),
            "{e}"
        );
        let e = with_enable_line("enable_timeout_ms = 200000").unwrap_err();
        assert!(
            e.contains("actuator.enable_timeout_ms: 200000 ms: must be 1 to 60000 ms"),
            "{e}"
        );
    }
}
