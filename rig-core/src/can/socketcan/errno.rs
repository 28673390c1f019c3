//! From what the kernel said (an errno) to a [`BusError`] that says what is wrong and what to do.
//!
//! Pure functions, so the mapping is tested on a machine without SocketCAN.

use std::io;

use nix::libc;

use crate::can::error::BusError;

/// What probing for `AF_CAN` (opening a raw CAN socket on no interface in particular) gave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AfCanProbe {
    Available,
    /// The errno of the failed probe.
    Failed(Option<i32>),
}

/// Linux's rule for interface names (`dev_valid_name`): 1 to 15 bytes, not `.` or `..`, no `/`,
/// `:` or whitespace.
pub(crate) fn check_interface_name(iface: &str) -> Result<(), BusError> {
    let why = if iface.is_empty() {
        Some("it is empty")
    } else if iface.len() > 15 {
        Some("it is longer than 15 bytes (IFNAMSIZ)")
    } else if iface == "." || iface == ".." {
        Some("`.` and `..` are not interface names")
    } else if iface
        .chars()
        .any(|c| c == '/' || c == ':' || c.is_whitespace())
    {
        Some("it contains `/`, `:` or whitespace")
    } else {
        None
    };
    match why {
        Some(why) => Err(BusError::BadInterfaceName {
            iface: iface.to_string(),
            why,
        }),
        None => Ok(()),
    }
}

/// The error of a failed open. `probe` is only called for ENODEV, which the kernel returns both
/// for a missing interface and (since the name lookup comes first) on a kernel without CAN.
pub(crate) fn open_error(
    iface: &str,
    source: io::Error,
    probe: impl FnOnce() -> AfCanProbe,
) -> BusError {
    let iface = iface.to_string();
    match source.raw_os_error() {
        Some(libc::EAFNOSUPPORT) => BusError::SocketCanUnavailable { iface, source },
        Some(libc::EPROTONOSUPPORT) => BusError::CanRawUnavailable { iface, source },
        Some(libc::ENODEV) => match probe() {
            AfCanProbe::Failed(Some(libc::EAFNOSUPPORT)) => {
                BusError::SocketCanUnavailable { iface, source }
            }
            AfCanProbe::Failed(Some(libc::EPROTONOSUPPORT)) => {
                BusError::CanRawUnavailable { iface, source }
            }
            _ => BusError::InterfaceNotFound { iface },
        },
        _ => BusError::Io {
            iface,
            op: "open",
            source,
        },
    }
}

/// The error of a failed send or receive on an open socket.
pub(crate) fn io_error(iface: &str, op: &'static str, source: io::Error) -> BusError {
    let iface = iface.to_string();
    match source.raw_os_error() {
        Some(libc::ENETDOWN) => BusError::InterfaceDown { iface, op, source },
        // The kernel unbinds a socket whose interface is unregistered and reports ENODEV.
        Some(libc::ENODEV) | Some(libc::ENXIO) => BusError::InterfaceGone { iface, op, source },
        Some(libc::ENOBUFS) => BusError::TxQueueFull { iface },
        _ => BusError::Io { iface, op, source },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn os(errno: i32) -> io::Error {
        io::Error::from_raw_os_error(errno)
    }

    #[test]
    fn no_af_can_names_the_alternatives() {
        let e = open_error("vcan0", os(libc::ENODEV), || {
            AfCanProbe::Failed(Some(libc::EAFNOSUPPORT))
        });
        assert!(matches!(e, BusError::SocketCanUnavailable { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains("not available in this kernel"), "{msg}");
        assert!(msg.contains("--bus virtual"), "{msg}");
        assert!(msg.contains("tests/vcan/run-in-vm.sh"), "{msg}");

        let e = open_error("vcan0", os(libc::EAFNOSUPPORT), || {
            panic!("no probe needed")
        });
        assert!(matches!(e, BusError::SocketCanUnavailable { .. }));
    }

    #[test]
    fn missing_interface_says_how_to_create_vcan() {
        let e = open_error("vcan0", os(libc::ENODEV), || AfCanProbe::Available);
        let msg = e.to_string();
        assert!(matches!(e, BusError::InterfaceNotFound { .. }));
        assert!(msg.contains("ip link add dev vcan0 type vcan"), "{msg}");
        assert!(msg.contains("modprobe vcan"), "{msg}");
    }

    #[test]
    fn missing_can_raw_module() {
        let e = open_error("can0", os(libc::ENODEV), || {
            AfCanProbe::Failed(Some(libc::EPROTONOSUPPORT))
        });
        assert!(matches!(e, BusError::CanRawUnavailable { .. }));
        assert!(e.to_string().contains("modprobe can-raw"));
    }

    #[test]
    fn other_open_errors_keep_the_errno() {
        let e = open_error("can0", os(libc::EPERM), || AfCanProbe::Available);
        let msg = e.to_string();
        assert!(matches!(e, BusError::Io { op: "open", .. }));
        assert!(msg.contains("can0") && msg.contains("os error 1"), "{msg}");
    }

    #[test]
    fn io_errors_map_to_actions() {
        let down = io_error("vcan0", "receive", os(libc::ENETDOWN));
        assert!(down.needs_reopen());
        assert!(down.to_string().contains("ip link set up vcan0"), "{down}");
        assert!(io_error("vcan0", "receive", os(libc::ENODEV)).needs_reopen());
        let full = io_error("can0", "send", os(libc::ENOBUFS));
        assert!(matches!(full, BusError::TxQueueFull { .. }));
        assert!(!full.needs_reopen());
        assert!(matches!(
            io_error("can0", "send", os(libc::EIO)),
            BusError::Io { op: "send", .. }
        ));
    }

    #[test]
    fn interface_names_follow_linux_rules() {
        assert!(check_interface_name("vcan0").is_ok());
        assert!(check_interface_name("can-rig_1").is_ok());
        for bad in ["", ".", "..", "a/b", "can 0", "can0:1", "sixteen_chars_xx"] {
            let e = check_interface_name(bad).unwrap_err();
            assert!(matches!(e, BusError::BadInterfaceName { .. }), "{bad:?}");
        }
    }
}
