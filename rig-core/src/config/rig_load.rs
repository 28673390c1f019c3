//! [`Rig`]: a rig config loaded together with its DBC, and the checks between the two (sensor
//! signals exist with the right unit and range, every node has its heartbeat message, the
//! actuator's travel fits the setpoint signal, the worst-case bus load is within
//! [`MAX_BUS_LOAD`]). A missing or broken DBC is an issue at `dbc`.

use std::path::{Path, PathBuf};

use super::bus_load::{MAX_BUS_LOAD, bus_load};
use super::load::{ConfigError, locate_issues, parse_toml, read_config};
use super::rig::RigConfig;
use super::{Issue, Validate, join_path};
use crate::protocol::Protocol;

/// A validated rig config and the wire protocol it names.
#[derive(Debug, Clone)]
pub struct Rig {
    /// The rig config, validated on its own and against the DBC.
    pub config: RigConfig,
    /// The wire protocol loaded from the DBC the config names.
    pub protocol: Protocol,
    /// Where the config and its DBC were read from.
    pub config_path: PathBuf,
    /// The DBC's path: the config's `dbc` joined to the config file's directory.
    pub dbc_path: PathBuf,
}

impl Rig {
    /// Loads a rig config file and the DBC it names (relative to the config file), and checks
    /// both; every problem is reported, placed in the config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = read_config(path)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_str(&path.display().to_string(), &text, dir).map(|mut rig| {
            rig.config_path = path.to_path_buf();
            rig
        })
    }

    /// [`Rig::load`] on text: `file` names it in problems, `dir` is where the DBC path starts.
    pub fn from_str(file: &str, text: &str, dir: &Path) -> Result<Self, ConfigError> {
        let config: RigConfig = parse_toml(file, text)?;
        let mut issues = Vec::new();
        config.validate("", &mut issues);
        let dbc_path = dir.join(&config.dbc);
        let protocol = match Protocol::load(&dbc_path) {
            Ok(p) => {
                check_against_protocol(&config, &p, &mut issues);
                Some(p)
            }
            Err(e) => {
                issues.push(Issue::new("dbc", e.to_string()));
                None
            }
        };
        match protocol {
            Some(protocol) if issues.is_empty() => Ok(Rig {
                config,
                protocol,
                config_path: PathBuf::from(file),
                dbc_path,
            }),
            _ => Err(locate_issues(file, text, &issues)),
        }
    }
}

/// The config's references into the DBC, and the bus load the two imply.
pub fn check_against_protocol(config: &RigConfig, protocol: &Protocol, issues: &mut Vec<Issue>) {
    // Every command that loads a rig config refuses an overloaded bus, not only `rigd check`.
    let load = bus_load(config, protocol);
    if !load.is_acceptable() {
        issues.push(Issue::new(
            "timing",
            format!(
                "the rates load the bus to {:.1} % in the worst case ({:.2} kbit/s of {} kbit/s), \
                 above the {:.0} % limit: lower the rates or raise can.bitrate_bps",
                100.0 * load.fraction(),
                load.total_bits_per_s / 1000.0,
                f64::from(load.bitrate_bps) / 1000.0,
                100.0 * MAX_BUS_LOAD
            ),
        ));
    }
    let heartbeats = protocol.heartbeat_nodes();
    for (key, id) in [
        ("rigd", config.nodes.rigd),
        ("actuator", config.nodes.actuator),
        ("daq", config.nodes.daq),
    ] {
        if !heartbeats.contains(&id) {
            issues.push(Issue::new(
                join_path("nodes", key),
                format!(
                    "node {id} has no heartbeat message (id {:#x}) in {}",
                    0x700 + u32::from(id),
                    protocol.file()
                ),
            ));
        }
    }

    let (lo, hi) = protocol.setpoint_range_mm();
    let travel = config.actuator.travel_mm;
    if travel.min < lo || travel.max > hi {
        issues.push(Issue::new(
            "actuator.travel_mm",
            format!(
                "{} to {} mm is beyond ActuatorCmd.PositionSetpoint's range {lo} to {hi} mm",
                travel.min, travel.max
            ),
        ));
    }

    for (i, s) in config.sensors.iter().enumerate() {
        let path = format!("sensors[{i}]");
        if !protocol.daq_frames().iter().any(|f| f.message == s.message) {
            let frames: Vec<&str> = protocol
                .daq_frames()
                .iter()
                .map(|f| f.message.as_str())
                .collect();
            issues.push(Issue::new(
                join_path(&path, "message"),
                format!(
                    "{} is not a DAQ sample message of the DBC ({})",
                    s.message,
                    frames.join(", ")
                ),
            ));
            continue;
        }
        let Some(channel) = protocol.daq_channel(&s.message, &s.signal) else {
            let signals: Vec<&str> = protocol
                .daq_channels()
                .iter()
                .filter(|c| c.message == s.message)
                .map(|c| c.signal.as_str())
                .collect();
            issues.push(Issue::new(
                join_path(&path, "signal"),
                format!(
                    "{} carries no sensor signal {} ({})",
                    s.message,
                    s.signal,
                    signals.join(", ")
                ),
            ));
            continue;
        };
        let c = &protocol.daq_channels()[channel];
        if c.unit != s.unit {
            issues.push(Issue::new(
                join_path(&path, "unit"),
                format!(
                    "\"{}\" differs from the DBC's \"{}\" for {}.{}",
                    s.unit, c.unit, c.message, c.signal
                ),
            ));
        }
        let r = s.plausible_range;
        let (lo, hi) = c.range;
        if r.min < lo || r.max > hi {
            issues.push(Issue::new(
                join_path(&path, "plausible_range"),
                format!(
                    "{} to {} is beyond what {}.{} can carry ({lo} to {hi})",
                    r.min, r.max, c.message, c.signal
                ),
            ));
        }
    }

    if let Some(oil) = &config.oil_temperature {
        match protocol.oil_temperature_range_c() {
            None => issues.push(Issue::new(
                "oil_temperature",
                format!(
                    "the bench has an oil-temperature sensor, but {} has no DaqOilTemperature \
                     message (leave the table out for a bench without one)",
                    protocol.file()
                ),
            )),
            Some((lo, hi)) => {
                let r = oil.plausible_range_c;
                if r.min < lo || r.max > hi {
                    issues.push(Issue::new(
                        "oil_temperature.plausible_range_c",
                        format!(
                            "{} to {} degC is beyond what DaqOilTemperature.OilTemperature can \
                             carry ({lo} to {hi} degC)",
                            r.min, r.max
                        ),
                    ));
                }
            }
        }
    }
}
