//! The one bus interface rigd and sim-rig are written against: [`Bus`], and the [`BusSender`] /
//! [`BusReceiver`] halves it splits into, over the SocketCAN and virtual backends.
//!
//! An enum over the two backends rather than a trait object: no boxed futures, and the backend is
//! chosen once, at open.

use super::error::BusError;
use super::event::Received;
use super::frame::CanFrame;
use super::socketcan::{self, SocketCanOptions, SocketCanReceiver, SocketCanSender};
use super::stats::BusStats;
use super::virtual_bus::{VirtualReceiver, VirtualSender};

/// The bus name that selects the in-process virtual bus (`--bus virtual`).
pub const VIRTUAL_BUS_NAME: &str = "virtual";

/// A connection to a CAN bus: one node's view of it.
///
/// Use it directly from one task, or [`Bus::split`] it to send from one task and receive in
/// another (the run engine sends setpoints from its control task while an acquisition task
/// receives sensor frames).
pub struct Bus {
    tx: BusSender,
    rx: BusReceiver,
}

/// The sending half. Clones send on the same connection.
#[derive(Clone)]
pub struct BusSender {
    inner: SenderInner,
}

#[derive(Clone)]
enum SenderInner {
    SocketCan(SocketCanSender),
    Virtual(VirtualSender),
}

/// The receiving half.
pub struct BusReceiver {
    inner: ReceiverInner,
}

enum ReceiverInner {
    SocketCan(SocketCanReceiver),
    Virtual(VirtualReceiver),
}

impl std::fmt::Debug for Bus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.tx.fmt(f)
    }
}

impl std::fmt::Debug for BusSender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let backend = match &self.inner {
            SenderInner::SocketCan(_) => "socketcan",
            SenderInner::Virtual(_) => "virtual",
        };
        write!(f, "Bus({backend}: {})", self.name())
    }
}

impl std::fmt::Debug for BusReceiver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let backend = match &self.inner {
            ReceiverInner::SocketCan(_) => "socketcan",
            ReceiverInner::Virtual(_) => "virtual",
        };
        write!(f, "BusReceiver({backend}: {})", self.name())
    }
}

impl Bus {
    /// Open SocketCAN interface `name` (`"can0"`, `"vcan0"`). `"virtual"` is refused with
    /// [`BusError::VirtualByName`]: the caller connects to its `VirtualBus` instead. Must run inside
    /// a tokio runtime with I/O enabled.
    pub fn open(name: &str, options: &SocketCanOptions) -> Result<Bus, BusError> {
        if name == VIRTUAL_BUS_NAME {
            return Err(BusError::VirtualByName);
        }
        let (tx, rx) = socketcan::open(name, options)?;
        Ok(Bus {
            tx: BusSender {
                inner: SenderInner::SocketCan(tx),
            },
            rx: BusReceiver {
                inner: ReceiverInner::SocketCan(rx),
            },
        })
    }

    pub(crate) fn from_virtual(tx: VirtualSender, rx: VirtualReceiver) -> Bus {
        Bus {
            tx: BusSender {
                inner: SenderInner::Virtual(tx),
            },
            rx: BusReceiver {
                inner: ReceiverInner::Virtual(rx),
            },
        }
    }

    /// The interface name (SocketCAN) or node name (virtual).
    pub fn name(&self) -> &str {
        self.tx.name()
    }

    /// Send one data frame. See [`BusSender::send`].
    pub async fn send(&self, frame: &CanFrame) -> Result<(), BusError> {
        self.tx.send(frame).await
    }

    /// The next frame or error frame. See [`BusReceiver::recv`].
    pub async fn recv(&mut self) -> Result<Received, BusError> {
        self.rx.recv().await
    }

    /// The next frame if one has arrived, without waiting.
    pub fn try_recv(&mut self) -> Result<Option<Received>, BusError> {
        self.rx.try_recv()
    }

    /// This connection's counters and the bus load.
    pub fn stats(&self) -> BusStats {
        self.tx.stats()
    }

    /// Another handle on the sending half, keeping this `Bus` whole.
    pub fn sender(&self) -> BusSender {
        self.tx.clone()
    }

    /// The two halves, to use from two tasks.
    pub fn split(self) -> (BusSender, BusReceiver) {
        (self.tx, self.rx)
    }
}

impl BusSender {
    /// The interface name (SocketCAN) or node name (virtual).
    pub fn name(&self) -> &str {
        match &self.inner {
            SenderInner::SocketCan(s) => s.name(),
            SenderInner::Virtual(s) => s.name(),
        }
    }

    /// Send one data frame. Returns when the frame is handed to the kernel (SocketCAN) or put on
    /// the bus (virtual); it waits only while the transmit queue is full. A failure is counted in
    /// `tx_errors` and returned: [`BusError::needs_reopen`] says whether the bus must be reopened.
    pub async fn send(&self, frame: &CanFrame) -> Result<(), BusError> {
        match &self.inner {
            SenderInner::SocketCan(s) => s.send(frame).await,
            SenderInner::Virtual(s) => s.send(frame).await,
        }
    }

    /// This connection's counters and the bus load.
    pub fn stats(&self) -> BusStats {
        match &self.inner {
            SenderInner::SocketCan(s) => s.stats(),
            SenderInner::Virtual(s) => s.stats(),
        }
    }
}

impl BusReceiver {
    /// The interface name (SocketCAN) or node name (virtual).
    pub fn name(&self) -> &str {
        match &self.inner {
            ReceiverInner::SocketCan(r) => r.name(),
            ReceiverInner::Virtual(r) => r.name(),
        }
    }

    /// The next data frame or error frame, waiting for it. Cancel-safe, so it can sit in a
    /// `tokio::select!` with a timer. On SocketCAN an error means the socket is unusable; when
    /// [`BusError::needs_reopen`] is true, wait for the interface and [`Bus::open`] again.
    pub async fn recv(&mut self) -> Result<Received, BusError> {
        match &mut self.inner {
            ReceiverInner::SocketCan(r) => r.recv().await,
            ReceiverInner::Virtual(r) => r.recv().await,
        }
    }

    /// The next frame if one has arrived, without waiting.
    pub fn try_recv(&mut self) -> Result<Option<Received>, BusError> {
        match &mut self.inner {
            ReceiverInner::SocketCan(r) => r.try_recv(),
            ReceiverInner::Virtual(r) => r.try_recv(),
        }
    }

    /// This connection's counters and the bus load.
    pub fn stats(&self) -> BusStats {
        match &self.inner {
            ReceiverInner::SocketCan(r) => r.stats(),
            ReceiverInner::Virtual(r) => r.stats(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_can_move_to_other_tasks() {
        fn send_sync<T: Send + Sync>() {}
        fn send<T: Send>() {}
        send_sync::<BusSender>();
        send::<BusReceiver>();
        send::<Bus>();
    }

    #[test]
    fn debug_names_backend_and_node() {
        let vbus = crate::can::VirtualBus::new(Default::default());
        let bus = vbus.connect("rigd").unwrap();
        assert_eq!(format!("{bus:?}"), "Bus(virtual: rigd)");
    }

    #[tokio::test]
    async fn virtual_by_name_is_refused_with_directions() {
        let err = Bus::open("virtual", &SocketCanOptions::default())
            .err()
            .unwrap();
        assert!(matches!(err, BusError::VirtualByName));
        assert!(err.to_string().contains("VirtualBus::connect"));
    }
}
