//! What a bus receive hands back: a data frame or an error frame, with its receive timestamps.

use std::time::SystemTime;

use tokio::time::Instant;

use super::error_frame::ErrorFrame;
use super::frame::CanFrame;

/// One thing seen on the bus.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BusEvent {
    /// A data frame.
    Frame(CanFrame),
    /// An error frame the controller reported (or the virtual bus injected).
    Error(ErrorFrame),
}

impl BusEvent {
    /// The data frame, if this is one.
    pub fn frame(&self) -> Option<&CanFrame> {
        match self {
            BusEvent::Frame(f) => Some(f),
            BusEvent::Error(_) => None,
        }
    }

    /// The error frame, if this is one.
    pub fn error(&self) -> Option<&ErrorFrame> {
        match self {
            BusEvent::Frame(_) => None,
            BusEvent::Error(e) => Some(e),
        }
    }
}

/// A received event and when it arrived.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Received {
    /// What arrived.
    pub event: BusEvent,
    /// Monotonic `tokio::time` instant of arrival, for control and jitter figures. On the virtual
    /// bus it is the (virtual) time the frame reached this node, so it follows `tokio::time::pause()`;
    /// on SocketCAN it is the moment the read returned.
    pub rx: Instant,
    /// The kernel's receive timestamp (`SO_TIMESTAMPNS`, wall clock) on SocketCAN; `None` on the
    /// virtual bus. Wall clock can step, so use it for recording, `rx` for control.
    pub kernel_time: Option<SystemTime>,
}
