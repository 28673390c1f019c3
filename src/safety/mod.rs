//! Safety: the preflight checks that must pass before any motion, and the run-time monitor that
//! turns samples, actuator status, timeouts and bus errors into latched [`Trip`]s with a tiered
//! [`Action`] (indicate, stop-run, e-stop). Plain structs fed by the run loop; nothing here
//! touches the bus or decides how to stop: the run loop does what the worst trip's action says.
//!
//! - [`trip`]: what a trip is and records.
//! - [`limits`]: the config's limit detectors per channel, latched.
//! - [`monitor`]: every run-time check (detectors, plausibility, validity, frozen sensors, sensor
//!   timeout, sample loss, actuator fault and status, following error, heartbeats, bus errors).
//! - [`oil`]: the oil-temperature detectors and the warning when that check goes blind.
//! - [`preflight`](mod@preflight): the checks before enabling the actuator.
//! - [`disk`]: free space where the recording goes.

pub mod disk;
pub mod limits;
pub mod monitor;
pub mod oil;
pub mod preflight;
pub mod trip;

pub use limits::LimitDetectors;
pub use monitor::{MonitorSettings, SafetyMonitor};
pub use oil::OilMonitor;
pub use preflight::{PreflightProblem, PreflightView, preflight};
pub use rig_core::config::Action;
pub use trip::{Trip, TripKind, worst_action};
