//! sim-rig: the emulated suspension bench.
//!
//! The model of the paper's hydro-pneumatic quarter car lives in `model` and depends on nothing but
//! numerics; the emulated actuator controller and DAQ nodes put it on a CAN bus.

#![deny(missing_docs)]

pub mod bench;
pub mod cli;
pub mod model;
pub mod optimize;
