//! The errors of opening, sending on and receiving from a bus, each saying what happened and what
//! to do about it.

use std::io;

/// Why a bus could not be opened, or a send or receive failed.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    /// The kernel has no CAN address family (`EAFNOSUPPORT` on open).
    #[error(
        "SocketCAN is not available in this kernel (opening {iface:?}: {source}); \
         use `--bus virtual` or `--sim` for the in-process virtual bus, \
         or run the SocketCAN tests in a VM with tests/vcan/run-in-vm.sh"
    )]
    SocketCanUnavailable {
        /// The interface that was being opened.
        iface: String,
        /// The OS error of the open.
        source: io::Error,
    },

    /// The kernel has CAN but not the raw CAN protocol (`EPROTONOSUPPORT` on open).
    #[error(
        "the kernel has CAN but not the CAN_RAW protocol (opening {iface:?}: {source}); \
         load it with `modprobe can-raw`"
    )]
    CanRawUnavailable {
        /// The interface that was being opened.
        iface: String,
        /// The OS error of the open.
        source: io::Error,
    },

    /// No interface of that name, or it is not a CAN device (`ENODEV` on open, on a kernel with
    /// CAN).
    #[error(
        "{iface:?} is not a CAN interface on this machine (no such interface, or not a CAN device); \
         see `ip -details link show`; for a virtual one: \
         `modprobe vcan && ip link add dev {iface} type vcan && ip link set up {iface}`"
    )]
    InterfaceNotFound {
        /// The name that was looked up.
        iface: String,
    },

    /// The name cannot be a Linux interface name; caught before any system call.
    #[error("CAN interface name {iface:?} is invalid: {why}")]
    BadInterfaceName {
        /// The name as given.
        iface: String,
        /// Which rule it breaks (empty, longer than 15 bytes, `.`/`..`, `/`, `:` or whitespace).
        why: &'static str,
    },

    /// The interface is down (`ENETDOWN`); the bus must be reopened once it is up
    /// ([`BusError::needs_reopen`]).
    #[error(
        "CAN interface {iface} is down ({op}: {source}); bring it up \
         (`ip link set up {iface}`) and open the bus again"
    )]
    InterfaceDown {
        /// The open bus's interface.
        iface: String,
        /// The operation that failed (`send`, `receive`).
        op: &'static str,
        /// The OS error.
        source: io::Error,
    },

    /// The interface was unregistered under the open socket (`ENODEV` or `ENXIO`); the bus must
    /// be reopened once it exists again ([`BusError::needs_reopen`]).
    #[error(
        "CAN interface {iface} was removed ({op}: {source}); recreate it and open the bus again"
    )]
    InterfaceGone {
        /// The open bus's interface.
        iface: String,
        /// The operation that failed (`send`, `receive`).
        op: &'static str,
        /// The OS error.
        source: io::Error,
    },

    /// The interface's transmit queue is full (`ENOBUFS`): the frame was dropped, not queued.
    #[error(
        "the transmit queue of {iface} is full (ENOBUFS): the bus is saturated, has no other node \
         acknowledging, or the controller is bus-off; the frame was not sent"
    )]
    TxQueueFull {
        /// The open bus's interface.
        iface: String,
    },

    /// Any other OS error of an open, send or receive.
    #[error("{op} on CAN interface {iface} failed: {source}")]
    Io {
        /// The interface.
        iface: String,
        /// The operation that failed (`open`, `send`, `receive`, a socket option).
        op: &'static str,
        /// The OS error.
        source: io::Error,
    },

    /// A SocketCAN bus was opened outside a tokio runtime, which its async socket needs.
    #[error(
        "opening {iface:?} needs a running tokio runtime (call it inside `#[tokio::main]` or a \
         runtime's `block_on`)"
    )]
    NoRuntime {
        /// The interface that was being opened.
        iface: String,
    },

    /// [`VIRTUAL_BUS_NAME`](super::VIRTUAL_BUS_NAME) was passed to `Bus::open`: the in-process
    /// bus has no name to open by.
    #[error(
        "\"virtual\" is the in-process bus and cannot be opened by name: connect the node to a \
         VirtualBus (`VirtualBus::connect`)"
    )]
    VirtualByName,
}

impl BusError {
    /// True when the interface went away under an open bus: the caller should stop, wait for the
    /// interface, and open the bus again.
    pub fn needs_reopen(&self) -> bool {
        matches!(
            self,
            BusError::InterfaceDown { .. } | BusError::InterfaceGone { .. }
        )
    }
}
