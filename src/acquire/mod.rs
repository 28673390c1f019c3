//! Acquisition: the DAQ's sample frames turned into sensor samples in SI units on the DAQ's own
//! time base (`t0 + n / f_s`, never the bus arrival time), with counter gaps counted and stale
//! channels detected. Plain data and pure methods: the run loop feeds frames in, nothing here
//! touches the bus.
//!
//! - [`channels`]: which DAQ signal carries which bench sensor, and its unit's factor to SI.
//! - [`assembler`]: frames of one sample counter joined into one `rig_core::sample::SensorSample`
//!   (delivered as [`Acquired`], with how its frames arrived), the counter
//!   unwrapped, gaps and partial samples counted.
//! - [`stale`]: when each channel last had a valid value, and which are stale now.

pub mod assembler;
pub mod channels;
pub mod stale;

pub use assembler::{AcquireStats, Acquired, Assembler, Emitted};
pub use channels::{AcquireError, ChannelMap, ChannelSlot};
pub use stale::StaleTracker;
