//! The SocketCAN backend: a CAN_RAW socket on a Linux CAN interface (`can0`, `vcan0`), driven by
//! tokio, with kernel receive timestamps, error frames, id filters and the kernel's drop counter.
//!
//! The socket is opened and configured with the `socketcan` crate; frames are read with our own
//! `recvmsg(2)` so that one call returns the frame, its `SO_TIMESTAMPNS` timestamp and its
//! `SO_RXQ_OVFL` drop counter together (the crate parses only the timestamp). Frame bytes are
//! decoded by [`crate::can::raw`], errnos mapped by [`errno`].

mod errno;

use std::io::{self, IoSliceMut};
use std::os::fd::AsRawFd;
use std::sync::Arc;
use std::time::{Duration, SystemTime};

use ::socketcan::{CanFilter, Socket, SocketOptions};
use nix::sys::socket::{ControlMessageOwned, MsgFlags, recvmsg, send, setsockopt, sockopt};
use nix::sys::time::TimeSpec;
use tokio::io::Interest;
use tokio::io::unix::AsyncFd;
use tokio::time::Instant;

use super::error::BusError;
use super::event::{BusEvent, Received};
use super::filter::IdFilter;
use super::frame::CanFrame;
use super::raw::{self, CAN_MTU, RawFrameError};
use super::stats::{BusStats, DEFAULT_BITRATE_BPS, DEFAULT_LOAD_WINDOW, StatsCell};
use errno::AfCanProbe;

/// How a SocketCAN bus is opened.
#[derive(Debug, Clone, PartialEq)]
pub struct SocketCanOptions {
    /// The interface's bitrate, for the bus-load figure (the bitrate itself is set on the interface
    /// by `ip link`, see `deploy/`).
    pub bitrate_bps: u32,
    /// Receive only data frames passing these filters (empty: all). Applied by the kernel.
    pub filters: Vec<IdFilter>,
    /// Receive the controller's error frames (`CAN_RAW_ERR_FILTER`, every class). On by default.
    pub error_frames: bool,
    /// Socket receive buffer (`SO_RCVBUF`; the kernel doubles it and applies its minimum). `None`
    /// keeps the system default.
    pub receive_buffer_bytes: Option<usize>,
    /// Window of the bus-load figure.
    pub load_window: Duration,
}

impl Default for SocketCanOptions {
    fn default() -> Self {
        Self {
            bitrate_bps: DEFAULT_BITRATE_BPS,
            filters: Vec::new(),
            error_frames: true,
            receive_buffer_bytes: None,
            load_window: DEFAULT_LOAD_WINDOW,
        }
    }
}

struct Shared {
    iface: String,
    fd: AsyncFd<::socketcan::CanSocket>,
    stats: StatsCell,
}

/// The sending half of a SocketCAN connection; clones share the socket.
#[derive(Clone)]
pub(crate) struct SocketCanSender {
    shared: Arc<Shared>,
}

/// The receiving half of a SocketCAN connection.
pub(crate) struct SocketCanReceiver {
    shared: Arc<Shared>,
    cmsg: Vec<u8>,
}

/// Open `iface` and configure the socket. Must run inside a tokio runtime with I/O enabled.
pub(crate) fn open(
    iface: &str,
    options: &SocketCanOptions,
) -> Result<(SocketCanSender, SocketCanReceiver), BusError> {
    errno::check_interface_name(iface)?;
    if tokio::runtime::Handle::try_current().is_err() {
        return Err(BusError::NoRuntime {
            iface: iface.to_string(),
        });
    }
    let sock = ::socketcan::CanSocket::open(iface)
        .map_err(|e| errno::open_error(iface, e, probe_af_can))?;
    let setup = |op: &'static str, r: io::Result<()>| {
        r.map_err(|source| BusError::Io {
            iface: iface.to_string(),
            op,
            source,
        })
    };
    setup("set non-blocking", sock.set_nonblocking(true))?;
    if !options.filters.is_empty() {
        let filters: Vec<CanFilter> = options
            .filters
            .iter()
            .map(|f| {
                let (id, mask) = f.to_kernel();
                CanFilter::new(id, mask)
            })
            .collect();
        setup(
            "set id filters (CAN_RAW_FILTER)",
            sock.set_filters(&filters),
        )?;
    }
    if options.error_frames {
        setup(
            "enable error frames (CAN_RAW_ERR_FILTER)",
            sock.set_error_filter_accept_all(),
        )?;
    } else {
        setup(
            "disable error frames (CAN_RAW_ERR_FILTER)",
            sock.set_error_filter_drop_all(),
        )?;
    }
    setup(
        "enable receive timestamps (SO_TIMESTAMPNS)",
        sock.set_recv_timestamp(true),
    )?;
    if let Err(e) = setsockopt(&sock, sockopt::RxqOvfl, &1) {
        // Old kernels lack it; frames still flow, only the drop counter stays at zero.
        tracing::warn!(iface, error = %e, "SO_RXQ_OVFL unavailable: kernel receive drops will not be counted");
    }
    if let Some(bytes) = options.receive_buffer_bytes {
        setup(
            "set receive buffer (SO_RCVBUF)",
            setsockopt(&sock, sockopt::RcvBuf, &bytes).map_err(io::Error::from),
        )?;
    }
    // SAFETY: `CanSocket` owns its file descriptor (a `socket2::Socket`, closed only when the
    // `CanSocket` is dropped, which the `AsyncFd` does first thing on its own drop), and its
    // `as_raw_fd` always returns that same descriptor.
    let fd = unsafe { AsyncFd::register(sock) }.map_err(|e| BusError::Io {
        iface: iface.to_string(),
        op: "register with the tokio reactor",
        source: e.into_parts().1,
    })?;
    let shared = Arc::new(Shared {
        iface: iface.to_string(),
        fd,
        stats: StatsCell::new(Instant::now(), options.load_window, options.bitrate_bps),
    });
    Ok((
        SocketCanSender {
            shared: Arc::clone(&shared),
        },
        SocketCanReceiver {
            shared,
            cmsg: nix::cmsg_space!(TimeSpec, u32),
        },
    ))
}

/// Is AF_CAN/CAN_RAW there at all? Opening interface index 0 (any interface) needs no interface.
fn probe_af_can() -> AfCanProbe {
    match ::socketcan::CanSocket::open_iface(0) {
        Ok(_) => AfCanProbe::Available,
        Err(e) => AfCanProbe::Failed(e.raw_os_error()),
    }
}

impl SocketCanSender {
    pub(crate) fn name(&self) -> &str {
        &self.shared.iface
    }

    pub(crate) fn stats(&self) -> BusStats {
        self.shared.stats.snapshot(Instant::now())
    }

    /// Write one frame; waits only while the socket's send buffer is full.
    pub(crate) async fn send(&self, frame: &CanFrame) -> Result<(), BusError> {
        let bytes = raw::encode_frame(frame);
        let written = self
            .shared
            .fd
            .async_io(Interest::WRITABLE, |sock| {
                send(sock.as_raw_fd(), &bytes, MsgFlags::empty()).map_err(io::Error::from)
            })
            .await;
        match written {
            Ok(n) if n == CAN_MTU => {
                self.shared.stats.sent(Instant::now(), frame);
                Ok(())
            }
            Ok(n) => {
                self.shared.stats.send_failed();
                Err(BusError::Io {
                    iface: self.shared.iface.clone(),
                    op: "send",
                    source: io::Error::new(
                        io::ErrorKind::WriteZero,
                        format!("the kernel took {n} of {CAN_MTU} bytes of the frame"),
                    ),
                })
            }
            Err(e) => {
                self.shared.stats.send_failed();
                Err(errno::io_error(&self.shared.iface, "send", e))
            }
        }
    }
}

/// One `recvmsg` result: the frame bytes, their true length, and the ancillary data.
struct RawReceive {
    len: usize,
    bytes: [u8; CAN_MTU],
    kernel_time: Option<SystemTime>,
    drops_total: Option<u32>,
}

fn recv_raw(fd: i32, cmsg: &mut [u8]) -> io::Result<RawReceive> {
    let mut bytes = [0u8; CAN_MTU];
    let mut iov = [IoSliceMut::new(&mut bytes)];
    // MSG_TRUNC: the returned length is the packet's, so an oversized one is seen, not cut.
    let msg = recvmsg::<()>(fd, &mut iov, Some(cmsg), MsgFlags::MSG_TRUNC)?;
    let len = msg.bytes;
    let mut kernel_time = None;
    let mut drops_total = None;
    for c in msg.cmsgs()? {
        match c {
            ControlMessageOwned::ScmTimestampns(ts) => kernel_time = Some(timespec_to_system(ts)),
            ControlMessageOwned::RxqOvfl(n) => drops_total = Some(n),
            _ => {}
        }
    }
    Ok(RawReceive {
        len,
        bytes,
        kernel_time,
        drops_total,
    })
}

fn timespec_to_system(ts: TimeSpec) -> SystemTime {
    let secs = ts.tv_sec().max(0) as u64;
    let nanos = ts.tv_nsec().clamp(0, 999_999_999) as u32;
    SystemTime::UNIX_EPOCH + Duration::new(secs, nanos)
}

impl SocketCanReceiver {
    pub(crate) fn name(&self) -> &str {
        &self.shared.iface
    }

    pub(crate) fn stats(&self) -> BusStats {
        self.shared.stats.snapshot(Instant::now())
    }

    /// The next frame or error frame, waiting for it. Cancel-safe. An error means the socket is
    /// unusable (see [`BusError::needs_reopen`]); remote and malformed frames are counted in
    /// `unsupported_rx` and skipped.
    pub(crate) async fn recv(&mut self) -> Result<Received, BusError> {
        loop {
            let shared = &self.shared;
            let cmsg = &mut self.cmsg;
            let raw = shared
                .fd
                .async_io(Interest::READABLE | Interest::ERROR, |sock| {
                    recv_raw(sock.as_raw_fd(), cmsg.as_mut_slice())
                })
                .await
                .map_err(|e| errno::io_error(&shared.iface, "receive", e))?;
            if let Some(received) = self.accept(raw) {
                return Ok(received);
            }
        }
    }

    /// The next frame if one is queued, without waiting.
    pub(crate) fn try_recv(&mut self) -> Result<Option<Received>, BusError> {
        loop {
            let raw = match recv_raw(self.shared.fd.as_raw_fd(), &mut self.cmsg) {
                Ok(raw) => raw,
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => return Ok(None),
                Err(e) => return Err(errno::io_error(&self.shared.iface, "receive", e)),
            };
            if let Some(received) = self.accept(raw) {
                return Ok(Some(received));
            }
        }
    }

    /// Count and decode one received packet; `None` for one that is skipped.
    fn accept(&self, raw: RawReceive) -> Option<Received> {
        let stats = &self.shared.stats;
        if let Some(total) = raw.drops_total {
            stats.kernel_drops(u64::from(total));
        }
        let decoded = if raw.len == CAN_MTU {
            raw::decode(&raw.bytes)
        } else {
            Err(RawFrameError::WrongSize { len: raw.len })
        };
        let rx = Instant::now();
        match decoded {
            Ok(event) => {
                match &event {
                    BusEvent::Frame(f) => stats.received(rx, f),
                    BusEvent::Error(_) => stats.error_received(),
                }
                Some(Received {
                    event,
                    rx,
                    kernel_time: raw.kernel_time,
                })
            }
            Err(e) => {
                stats.unsupported_received();
                tracing::debug!(iface = %self.shared.iface, error = %e, "skipped a received frame");
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timespec_conversion_clamps_instead_of_panicking() {
        let t = timespec_to_system(TimeSpec::new(1_700_000_000, 250_000_000));
        assert_eq!(
            t,
            SystemTime::UNIX_EPOCH + Duration::new(1_700_000_000, 250_000_000)
        );
        assert_eq!(
            timespec_to_system(TimeSpec::new(-5, -1)),
            SystemTime::UNIX_EPOCH
        );
    }

    #[tokio::test]
    async fn opening_says_what_is_missing() {
        // Here (no AF_CAN) the error names the alternatives; on a kernel with CAN the interface
        // does not exist. Either way it says what to do, never a bare errno.
        let err = match open("rigdnosuch0", &SocketCanOptions::default()) {
            Ok(_) => panic!("an interface named rigdnosuch0 should not exist"),
            Err(e) => e,
        };
        let msg = err.to_string();
        match err {
            BusError::SocketCanUnavailable { .. } => {
                assert!(
                    msg.contains("--bus virtual") && msg.contains("run-in-vm.sh"),
                    "{msg}"
                )
            }
            BusError::InterfaceNotFound { .. } => {
                assert!(msg.contains("type vcan"), "{msg}")
            }
            other => panic!("unexpected error {other:?}"),
        }
    }

    #[test]
    fn opening_outside_a_runtime_is_an_error() {
        let err = open("vcan0", &SocketCanOptions::default()).err().unwrap();
        assert!(matches!(err, BusError::NoRuntime { .. }), "{err:?}");
    }

    #[tokio::test]
    async fn bad_names_are_refused_before_any_syscall() {
        let err = open("no/slash", &SocketCanOptions::default())
            .err()
            .unwrap();
        assert!(matches!(err, BusError::BadInterfaceName { .. }), "{err:?}");
    }
}
