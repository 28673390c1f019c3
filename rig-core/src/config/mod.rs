//! Config files: TOML to typed structs, and validation that reports every problem with the file,
//! line, column and field it concerns.
//!
//! Every config type (rig config, campaign plan, suspension file, excitation spec) implements
//! [`Validate`]: it pushes one [`Issue`] per problem, naming the field by its path from the file's
//! root (`sensors[2].range_mm`). The loader maps that path back to a line and column.
//!
//! - [`load_toml`] / [`from_toml_str`]: any `Deserialize + Validate` type from TOML, every problem
//!   reported as `file:line:column: field: message` in a [`ConfigError`] (see `load` for how to
//!   add a config type).
//! - [`RigConfig`]: the bench description; [`Rig::load`] loads it with its DBC and checks both.
//! - [`bus_load`]: the worst-case CAN load a rig config implies.
//! - [`cycle_time_mismatches`]: where the DBC's `GenMsgCycleTime`/`GenMsgSendType` disagree with
//!   the config's rates.
//! - [`suspension`]: a suspension variant's parameter file (`rig-configs/suspensions/*.toml`),
//!   read by rigd (to describe and record the variant) and by sim-rig's model (to emulate it).

mod bus_load;
mod cycle_times;
mod load;
mod oil;
mod rig;
mod rig_load;
mod spans;
pub mod suspension;

pub use bus_load::{BusLoad, MAX_BUS_LOAD, MessageLoad, bus_load, message_rate_hz};
pub use cycle_times::{CYCLIC, cycle_time_mismatches};
pub use load::{
    ConfigError, Problem, from_toml_str, load_toml, locate_issues, parse_toml, read_config,
};
pub use oil::{OIL_TEMPERATURE_CHANNEL, OilTemperatureSensor};
pub use rig::{
    Action, ActuatorLimits, CanConfig, Detector, NodeIds, Preflight, Range, RigConfig, Sensor,
    SensorRole, TestProtocol, Timing, Tire,
};
pub use rig_load::{Rig, check_against_protocol};
pub use suspension::SuspensionParams;

/// One problem found while validating a config value.
#[derive(Debug, Clone, PartialEq)]
pub struct Issue {
    /// Path of the offending field from the root of the file: `table.key`, `array[index].key`.
    pub field: String,
    /// What is wrong, in words a technician understands, e.g. `min 5 > max -5`.
    pub message: String,
}

impl Issue {
    /// An issue at the field path `field` (see [`join_path`]) saying `message`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// A config value that can check itself beyond what its types already guarantee.
pub trait Validate {
    /// Pushes one issue per problem found; `path` is this value's own field path (empty at the root),
    /// to be prefixed to the fields it reports (see [`join_path`]).
    fn validate(&self, path: &str, issues: &mut Vec<Issue>);
}

pub use spans::path_key;

/// `join_path("sensors[2]", "range_mm")` is `sensors[2].range_mm`; an empty parent gives the child.
/// A key that is not bare TOML goes through [`path_key`] first: `join_path("excitations",
/// &path_key("step-0.05m"))`.
pub fn join_path(parent: &str, child: &str) -> String {
    if parent.is_empty() {
        child.to_string()
    } else {
        format!("{parent}.{child}")
    }
}
