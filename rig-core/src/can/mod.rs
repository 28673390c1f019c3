//! The CAN bus as rigd and sim-rig see it: one async interface ([`Bus`]) over SocketCAN and an
//! in-process [`VirtualBus`]; frames and error frames with receive timestamps; bus statistics.
//!
//! - `frame`: the classic CAN data frame and its worst-case wire length.
//! - [`error_frame`]: SocketCAN error frames, decoded and described.
//! - [`event`]: what a receive returns ([`Received`], [`BusEvent`]).
//! - [`filter`]: receive filters on identifiers.
//! - [`log`]: bus logs as text (candump `-L`, Vector ASC) read into frames with their times.
//! - [`raw`]: the Linux `struct can_frame` byte layout.
//! - [`stats`]: counters and the bus load over a window.
//! - `bus`: the [`Bus`] interface and its halves; `error`: [`BusError`].
//! - `socketcan`: the SocketCAN backend; [`virtual_bus`]: the in-process bus with fault injection.

mod bus;
mod error;
pub mod error_frame;
pub mod event;
pub mod filter;
mod frame;
pub mod log;
pub mod raw;
mod socketcan;
pub mod stats;
pub mod virtual_bus;

pub use bus::{Bus, BusReceiver, BusSender, VIRTUAL_BUS_NAME};
pub use error::BusError;
pub use error_frame::{ErrorClass, ErrorFrame, ErrorSeverity};
pub use event::{BusEvent, Received};
pub use filter::{FilterError, IdFilter};
pub use frame::{CanFrame, FrameError, MAX_EXTENDED_ID, MAX_STANDARD_ID, frame_bits_worst_case};
pub use socketcan::SocketCanOptions;
pub use stats::{BusStats, LoadMeter, PeriodicFrame, offered_load};
pub use virtual_bus::{
    FaultError, Faults, NodeOptions, NodeStats, VirtualBus, VirtualBusConfig, VirtualBusError,
    VirtualBusStats,
};
