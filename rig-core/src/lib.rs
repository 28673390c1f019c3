//! rig-core: what the rigd daemon and the emulated bench (sim-rig) share.
//!
//! - [`config`]: the rig config and campaign plans, TOML to typed structs, validated with file:line:column errors.
//! - [`can`]: the CAN bus, one async interface over SocketCAN and an in-process virtual bus.
//! - [`protocol`]: the wire protocol, loaded from the DBC file; encode and decode of every message.
//! - [`excitation`]: the actuator's displacement signals, pure functions of time.
//! - [`sample`]: one sample of the four bench sensors, indexed by the sensor's role, and its JSON form.
//! - [`json_float`]: how a float that may be non-finite is written to and read from a recording's JSON.
//! - [`limits`]: the bound of every duration, rate and count, one table (`docs/limits.md`).
//! - [`input_file`]: reading a file a user named: regular files only, size-limited, never blocking.
//! - [`stdout`]: a command's standard output, where a closed pipe ends the output quietly.
//! - [`units`]: the units a sensor may report in, and their factors to and from SI.
//! - [`digest`]: sha256 as hex, the one digest written into the project's files.
//! - [`metrics`]: RMS, peaks, step figures and statistics over repeats, pure functions over sample series.
//!
//! Nothing here knows about the daemon or the suspension model.

#![deny(missing_docs)]

pub mod can;
pub mod config;
pub mod digest;
pub mod excitation;
pub mod input_file;
pub mod json_float;
pub mod limits;
pub mod metrics;
pub mod protocol;
pub mod sample;
pub mod stdout;
pub mod units;
