//! The errors of opening, sending on and receiving from a bus, each saying what happened and what
//! to do about it.

use std::io;

/// Why a bus could not be opened, or a send or receive failed.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    #[error(
        "SocketCAN is not available in this kernel (opening {iface:?}: {source}); \
         use `--bus virtual` or `--sim` for the in-process virtual bus, \
         or run the SocketCAN tests in a VM with tests/vcan/run-in-vm.sh"
    )]
    SocketCanUnavailable { iface: String, source: io::Error },

    #[error(
        "the kernel has CAN but not the CAN_RAW protocol (opening {iface:?}: {source}); \
         load it with `modprobe can-raw`"
    )]
    CanRawUnavailable { iface: String, source: io::Error },

    #[error(
        "{iface:?} is not a CAN interface on this machine (no such interface, or not a CAN device); \
         see `ip -details link show`; for a virtual one: \
         `modprobe vcan && ip link add dev {iface} type vcan && ip link set up {iface}`"
    )]
    InterfaceNotFound { iface: String },

    #[error("CAN interface name {iface:?} is invalid: {why}")]
    BadInterfaceName { iface: String, why: &'static str },

    #[error(
        "CAN interface {iface} is down ({op}: {source}); bring it up \
         (`ip link set up {iface}`) and open the bus again"
    )]
    InterfaceDown {
        iface: String,
        op: &'static str,
        source: io::Error,
    },

    #[error(
        "CAN interface {iface} was removed ({op}: {source}); recreate it and open the bus again"
    )]
    InterfaceGone {
        iface: String,
        op: &'static str,
        source: io::Error,
    },

    #[error(
        "the transmit queue of {iface} is full (ENOBUFS): the bus is saturated, has no other node \
         acknowledging, or the controller is bus-off; the frame was not sent"
    )]
    TxQueueFull { iface: String },

    #[error("{op} on CAN interface {iface} failed: {source}")]
    Io {
        iface: String,
        op: &'static str,
        source: io::Error,
    },

    #[error(
        "opening {iface:?} needs a running tokio runtime (call it inside `#[tokio::main]` or a \
         runtime's `block_on`)"
    )]
    NoRuntime { iface: String },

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
