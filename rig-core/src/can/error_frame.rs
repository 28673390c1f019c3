//! CAN error frames as SocketCAN reports them: the error class bits of the identifier and the eight
//! detail bytes, decoded into plain data with a readable description.
//!
//! The layout is the kernel's `include/uapi/linux/can/error.h`; the virtual bus injects the same
//! frames, so a consumer handles both backends with one code path.

use std::fmt;

/// Error class bits: the identifier of a SocketCAN error frame, without `CAN_ERR_FLAG`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct ErrorClass(u32);

impl ErrorClass {
    /// The frame was not sent in time (`CAN_ERR_TX_TIMEOUT`).
    pub const TX_TIMEOUT: Self = Self(0x0001);
    /// Arbitration was lost; data\[0\] has the bit number (`CAN_ERR_LOSTARB`).
    pub const LOST_ARBITRATION: Self = Self(0x0002);
    /// Controller problem; data\[1\] says which (`CAN_ERR_CRTL`).
    pub const CONTROLLER: Self = Self(0x0004);
    /// Protocol violation; data\[2\] is the kind, data\[3\] the location (`CAN_ERR_PROT`).
    pub const PROTOCOL: Self = Self(0x0008);
    /// Transceiver status; data\[4\] (`CAN_ERR_TRX`).
    pub const TRANSCEIVER: Self = Self(0x0010);
    /// No acknowledge on transmission: no other node is on the bus (`CAN_ERR_ACK`).
    pub const ACK_MISSING: Self = Self(0x0020);
    /// The controller went bus-off (`CAN_ERR_BUSOFF`).
    pub const BUS_OFF: Self = Self(0x0040);
    /// Bus error; may flood the receiver (`CAN_ERR_BUSERROR`).
    pub const BUS_ERROR: Self = Self(0x0080);
    /// The controller restarted after bus-off (`CAN_ERR_RESTARTED`).
    pub const RESTARTED: Self = Self(0x0100);
    /// data\[6\] and data\[7\] carry the TX and RX error counters (`CAN_ERR_CNT`).
    pub const ERROR_COUNTERS: Self = Self(0x0200);

    /// Every class bit the kernel defines.
    pub const ALL: Self = Self(0x03FF);

    const NAMES: [(Self, &'static str); 10] = [
        (Self::TX_TIMEOUT, "tx timeout"),
        (Self::LOST_ARBITRATION, "lost arbitration"),
        (Self::CONTROLLER, "controller problem"),
        (Self::PROTOCOL, "protocol violation"),
        (Self::TRANSCEIVER, "transceiver problem"),
        (Self::ACK_MISSING, "ack missing"),
        (Self::BUS_OFF, "bus-off"),
        (Self::BUS_ERROR, "bus error"),
        (Self::RESTARTED, "controller restarted"),
        (Self::ERROR_COUNTERS, "error counters"),
    ];

    /// The class from raw bits; bits the kernel does not define are kept and shown as unknown.
    pub const fn from_bits(bits: u32) -> Self {
        Self(bits & 0x1FFF_FFFF)
    }

    /// The raw class bits, as in the frame's identifier without `CAN_ERR_FLAG`.
    pub const fn bits(self) -> u32 {
        self.0
    }

    /// True when every bit of `other` is set here; false for an empty `other`.
    pub const fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }

    /// The bits of both.
    pub const fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }

    /// True when no class bit is set.
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl std::ops::BitOr for ErrorClass {
    type Output = Self;
    fn bitor(self, rhs: Self) -> Self {
        self.union(rhs)
    }
}

impl fmt::Debug for ErrorClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ErrorClass({:#x}: {self})", self.0)
    }
}

impl fmt::Display for ErrorClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut sep = "";
        for (class, name) in Self::NAMES {
            if self.contains(class) {
                write!(f, "{sep}{name}")?;
                sep = ", ";
            }
        }
        let unknown = self.0 & !Self::ALL.0;
        if unknown != 0 {
            write!(f, "{sep}unknown class bits {unknown:#x}")?;
        } else if self.0 == 0 {
            f.write_str("no class")?;
        }
        Ok(())
    }
}

/// Controller status bits, data\[1\] of a `CONTROLLER` error frame.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, Debug)]
pub struct ControllerStatus(pub u8);

impl ControllerStatus {
    /// RX buffer overflow: received frames were lost (`CAN_ERR_CRTL_RX_OVERFLOW`).
    pub const RX_OVERFLOW: u8 = 0x01;
    /// TX buffer overflow: frames to send were lost (`CAN_ERR_CRTL_TX_OVERFLOW`).
    pub const TX_OVERFLOW: u8 = 0x02;
    /// The RX error counter reached the warning level, 96 (`CAN_ERR_CRTL_RX_WARNING`).
    pub const RX_WARNING: u8 = 0x04;
    /// The TX error counter reached the warning level, 96 (`CAN_ERR_CRTL_TX_WARNING`).
    pub const TX_WARNING: u8 = 0x08;
    /// The RX error counter reached 128: the controller is error-passive (`CAN_ERR_CRTL_RX_PASSIVE`).
    pub const RX_PASSIVE: u8 = 0x10;
    /// The TX error counter reached 128: the controller is error-passive (`CAN_ERR_CRTL_TX_PASSIVE`).
    pub const TX_PASSIVE: u8 = 0x20;
    /// Back to error-active after a warning or passive state.
    pub const ACTIVE: u8 = 0x40;

    const NAMES: [(u8, &'static str); 7] = [
        (Self::RX_OVERFLOW, "rx buffer overflow"),
        (Self::TX_OVERFLOW, "tx buffer overflow"),
        (Self::RX_WARNING, "rx error warning"),
        (Self::TX_WARNING, "tx error warning"),
        (Self::RX_PASSIVE, "rx error-passive"),
        (Self::TX_PASSIVE, "tx error-passive"),
        (Self::ACTIVE, "back to error-active"),
    ];

    /// True when the bit `bit` (one of the constants above) is set.
    pub fn has(self, bit: u8) -> bool {
        self.0 & bit != 0
    }
}

impl fmt::Display for ControllerStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_bit_names(f, self.0, &Self::NAMES, "unspecified")
    }
}

/// Protocol violation, data\[2\] (kind bits) and data\[3\] (where in the frame) of a `PROTOCOL` error.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, Debug)]
pub struct ProtocolViolation {
    /// Kind bits, data\[2\]: the `BIT`..`TX` constants below, or'ed.
    pub kind: u8,
    /// Where in the frame it happened, data\[3\] (`CAN_ERR_PROT_LOC_*`, e.g. 0x08 for the CRC
    /// sequence).
    pub location: u8,
}

impl ProtocolViolation {
    /// Single bit error (`CAN_ERR_PROT_BIT`).
    pub const BIT: u8 = 0x01;
    /// Frame format error (`CAN_ERR_PROT_FORM`).
    pub const FORM: u8 = 0x02;
    /// Bit stuffing error (`CAN_ERR_PROT_STUFF`).
    pub const STUFF: u8 = 0x04;
    /// Unable to send a dominant bit (`CAN_ERR_PROT_BIT0`).
    pub const BIT0: u8 = 0x08;
    /// Unable to send a recessive bit (`CAN_ERR_PROT_BIT1`).
    pub const BIT1: u8 = 0x10;
    /// Bus overload (`CAN_ERR_PROT_OVERLOAD`).
    pub const OVERLOAD: u8 = 0x20;
    /// Active error announcement (`CAN_ERR_PROT_ACTIVE`).
    pub const ACTIVE: u8 = 0x40;
    /// The error occurred while transmitting (`CAN_ERR_PROT_TX`).
    pub const TX: u8 = 0x80;

    const KIND_NAMES: [(u8, &'static str); 8] = [
        (Self::BIT, "single bit error"),
        (Self::FORM, "frame format error"),
        (Self::STUFF, "bit stuffing error"),
        (Self::BIT0, "unable to send dominant bit"),
        (Self::BIT1, "unable to send recessive bit"),
        (Self::OVERLOAD, "bus overload"),
        (Self::ACTIVE, "active error announcement"),
        (Self::TX, "error on transmission"),
    ];

    /// Where in the frame the violation was seen (`CAN_ERR_PROT_LOC_*`).
    pub fn location_name(&self) -> &'static str {
        match self.location {
            0x00 => "unspecified location",
            0x03 => "start of frame",
            0x02 => "id bits 28-21",
            0x06 => "id bits 20-18",
            0x04 => "substitute RTR",
            0x05 => "identifier extension",
            0x07 => "id bits 17-13",
            0x0F => "id bits 12-5",
            0x0E => "id bits 4-0",
            0x0C => "RTR bit",
            0x0D => "reserved bit 1",
            0x09 => "reserved bit 0",
            0x0B => "data length code",
            0x0A => "data field",
            0x08 => "CRC sequence",
            0x18 => "CRC delimiter",
            0x19 => "ACK slot",
            0x1B => "ACK delimiter",
            0x1A => "end of frame",
            0x12 => "intermission",
            _ => "unknown location",
        }
    }
}

impl fmt::Display for ProtocolViolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_bit_names(f, self.kind, &Self::KIND_NAMES, "unspecified")?;
        write!(f, " at {}", self.location_name())
    }
}

/// Transceiver status, data\[4\] of a `TRANSCEIVER` error frame.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, Debug)]
pub struct TransceiverStatus(pub u8);

impl fmt::Display for TransceiverStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // The low nibble describes CAN-H, the high nibble CAN-L (`CAN_ERR_TRX_*`).
        let wire = |nibble: u8| match nibble {
            0x0 => None,
            0x4 => Some("no wire"),
            0x5 => Some("short to battery"),
            0x6 => Some("short to VCC"),
            0x7 => Some("short to ground"),
            0x8 => Some("short to CAN-H"),
            _ => Some("unknown fault"),
        };
        match (wire(self.0 & 0x0F), wire(self.0 >> 4)) {
            (None, None) => f.write_str("unspecified"),
            (Some(h), None) => write!(f, "CAN-H {h}"),
            (None, Some(l)) => write!(f, "CAN-L {l}"),
            (Some(h), Some(l)) => write!(f, "CAN-H {h}, CAN-L {l}"),
        }
    }
}

/// How much an error frame matters to a run.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
pub enum ErrorSeverity {
    /// Informational: recovery, warnings, lost arbitration.
    Info,
    /// The bus works but frames may be lost or late: error-passive, protocol errors, overflows,
    /// missing acknowledge.
    Degraded,
    /// The controller is off the bus: nothing is sent or received.
    BusOff,
}

/// A SocketCAN error frame: the class bits and the eight detail bytes.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct ErrorFrame {
    class: ErrorClass,
    data: [u8; 8],
}

impl ErrorFrame {
    /// An error frame from its class bits (the identifier without `CAN_ERR_FLAG`) and data.
    pub fn new(class: ErrorClass, data: [u8; 8]) -> Self {
        Self { class, data }
    }

    /// The controller went bus-off.
    pub fn bus_off() -> Self {
        Self::new(ErrorClass::BUS_OFF, [0; 8])
    }

    /// No node acknowledged a transmission.
    pub fn ack_missing() -> Self {
        Self::new(ErrorClass::ACK_MISSING, [0; 8])
    }

    /// The controller restarted after bus-off.
    pub fn restarted() -> Self {
        Self::new(ErrorClass::RESTARTED, [0; 8])
    }

    /// A controller problem with the given `ControllerStatus` bits.
    pub fn controller(status: u8) -> Self {
        let mut data = [0; 8];
        data[1] = status;
        Self::new(ErrorClass::CONTROLLER, data)
    }

    /// The controller became error-passive, with its TX and RX error counters.
    pub fn error_passive(tx_errors: u8, rx_errors: u8) -> Self {
        let mut data = [0; 8];
        data[1] = ControllerStatus::TX_PASSIVE | ControllerStatus::RX_PASSIVE;
        data[6] = tx_errors;
        data[7] = rx_errors;
        Self::new(ErrorClass::CONTROLLER | ErrorClass::ERROR_COUNTERS, data)
    }

    /// A protocol violation of the given kind bits at the given location code.
    pub fn protocol(kind: u8, location: u8) -> Self {
        let mut data = [0; 8];
        data[2] = kind;
        data[3] = location;
        Self::new(ErrorClass::PROTOCOL, data)
    }

    /// The error class bits.
    pub fn class(&self) -> ErrorClass {
        self.class
    }

    /// The eight detail bytes, as the kernel sent them.
    pub fn data(&self) -> &[u8; 8] {
        &self.data
    }

    /// True when the controller went bus-off: nothing is sent or received until it restarts.
    pub fn is_bus_off(&self) -> bool {
        self.class.contains(ErrorClass::BUS_OFF)
    }

    /// True when a transmission had no acknowledge: no other node is on the bus.
    pub fn is_ack_missing(&self) -> bool {
        self.class.contains(ErrorClass::ACK_MISSING)
    }

    /// True when the controller reports error-passive on transmit or receive.
    pub fn is_error_passive(&self) -> bool {
        self.controller_status().is_some_and(|s| {
            s.has(ControllerStatus::TX_PASSIVE) || s.has(ControllerStatus::RX_PASSIVE)
        })
    }

    /// The controller status, when this is a controller-problem frame.
    pub fn controller_status(&self) -> Option<ControllerStatus> {
        self.class
            .contains(ErrorClass::CONTROLLER)
            .then(|| ControllerStatus(self.data[1]))
    }

    /// The protocol violation, when this is a protocol-error frame.
    pub fn protocol_violation(&self) -> Option<ProtocolViolation> {
        self.class
            .contains(ErrorClass::PROTOCOL)
            .then(|| ProtocolViolation {
                kind: self.data[2],
                location: self.data[3],
            })
    }

    /// The transceiver status, when this is a transceiver-problem frame.
    pub fn transceiver_status(&self) -> Option<TransceiverStatus> {
        self.class
            .contains(ErrorClass::TRANSCEIVER)
            .then(|| TransceiverStatus(self.data[4]))
    }

    /// The bit position where arbitration was lost (0 when unspecified).
    pub fn lost_arbitration_bit(&self) -> Option<u8> {
        self.class
            .contains(ErrorClass::LOST_ARBITRATION)
            .then_some(self.data[0])
    }

    /// The controller's (TX, RX) error counters, when the frame carries them.
    pub fn error_counters(&self) -> Option<(u8, u8)> {
        self.class
            .contains(ErrorClass::ERROR_COUNTERS)
            .then_some((self.data[6], self.data[7]))
    }

    /// How much this error matters: bus-off is worst, then anything that loses or delays frames.
    pub fn severity(&self) -> ErrorSeverity {
        if self.is_bus_off() {
            return ErrorSeverity::BusOff;
        }
        let controller_degraded = self.controller_status().is_some_and(|s| {
            s.has(ControllerStatus::RX_OVERFLOW)
                || s.has(ControllerStatus::TX_OVERFLOW)
                || s.has(ControllerStatus::RX_PASSIVE)
                || s.has(ControllerStatus::TX_PASSIVE)
        });
        let degraded = ErrorClass::TX_TIMEOUT
            | ErrorClass::PROTOCOL
            | ErrorClass::TRANSCEIVER
            | ErrorClass::ACK_MISSING
            | ErrorClass::BUS_ERROR;
        if controller_degraded || self.class.bits() & degraded.bits() != 0 {
            ErrorSeverity::Degraded
        } else {
            ErrorSeverity::Info
        }
    }
}

impl fmt::Debug for ErrorFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "ErrorFrame({self}; class {:#x}, data ",
            self.class.bits()
        )?;
        for b in self.data {
            write!(f, "{b:02X}")?;
        }
        f.write_str(")")
    }
}

/// A one-line description, e.g. `CAN error: controller problem (rx error-passive, tx error-passive),
/// error counters (tx 128, rx 96)`.
impl fmt::Display for ErrorFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("CAN error: ")?;
        let mut sep = "";
        for (class, name) in ErrorClass::NAMES {
            if !self.class.contains(class) {
                continue;
            }
            write!(f, "{sep}{name}")?;
            sep = ", ";
            if class == ErrorClass::LOST_ARBITRATION && self.data[0] != 0 {
                write!(f, " (at bit {})", self.data[0])?;
            } else if class == ErrorClass::CONTROLLER {
                write!(f, " ({})", ControllerStatus(self.data[1]))?;
            } else if class == ErrorClass::PROTOCOL {
                let v = ProtocolViolation {
                    kind: self.data[2],
                    location: self.data[3],
                };
                write!(f, " ({v})")?;
            } else if class == ErrorClass::TRANSCEIVER {
                write!(f, " ({})", TransceiverStatus(self.data[4]))?;
            } else if class == ErrorClass::ERROR_COUNTERS {
                write!(f, " (tx {}, rx {})", self.data[6], self.data[7])?;
            }
        }
        let unknown = self.class.bits() & !ErrorClass::ALL.bits();
        if unknown != 0 {
            write!(f, "{sep}unknown class bits {unknown:#x}")?;
        } else if self.class.is_empty() {
            f.write_str("no error class set")?;
        }
        Ok(())
    }
}

fn write_bit_names(
    f: &mut fmt::Formatter<'_>,
    bits: u8,
    names: &[(u8, &str)],
    none: &str,
) -> fmt::Result {
    if bits == 0 {
        return f.write_str(none);
    }
    let mut sep = "";
    let mut known = 0u8;
    for &(bit, name) in names {
        if bits & bit != 0 {
            write!(f, "{sep}{name}")?;
            sep = ", ";
            known |= bit;
        }
    }
    let unknown = bits & !known;
    if unknown != 0 {
        write!(f, "{sep}unknown bits {unknown:#04x}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bus_off_is_the_worst_severity() {
        let e = ErrorFrame::bus_off();
        assert!(e.is_bus_off());
        assert_eq!(e.severity(), ErrorSeverity::BusOff);
        assert_eq!(e.to_string(), "CAN error: bus-off");
    }

    #[test]
    fn error_passive_decodes_status_and_counters() {
        let e = ErrorFrame::error_passive(128, 96);
        assert!(e.is_error_passive());
        assert_eq!(e.error_counters(), Some((128, 96)));
        assert_eq!(e.severity(), ErrorSeverity::Degraded);
        assert_eq!(
            e.to_string(),
            "CAN error: controller problem (rx error-passive, tx error-passive), \
             error counters (tx 128, rx 96)"
        );
    }

    #[test]
    fn protocol_violation_names_kind_and_location() {
        let e = ErrorFrame::protocol(ProtocolViolation::STUFF | ProtocolViolation::TX, 0x0A);
        let v = e.protocol_violation().unwrap();
        assert_eq!(v.location_name(), "data field");
        assert_eq!(
            e.to_string(),
            "CAN error: protocol violation (bit stuffing error, error on transmission at data field)"
        );
    }

    #[test]
    fn ack_missing_and_lost_arbitration() {
        assert!(ErrorFrame::ack_missing().is_ack_missing());
        assert_eq!(
            ErrorFrame::ack_missing().severity(),
            ErrorSeverity::Degraded
        );
        let mut data = [0; 8];
        data[0] = 7;
        let e = ErrorFrame::new(ErrorClass::LOST_ARBITRATION, data);
        assert_eq!(e.lost_arbitration_bit(), Some(7));
        assert_eq!(e.severity(), ErrorSeverity::Info);
        assert_eq!(e.to_string(), "CAN error: lost arbitration (at bit 7)");
    }

    #[test]
    fn transceiver_nibbles_are_decoded() {
        let mut data = [0; 8];
        data[4] = 0x70; // CAN_ERR_TRX_CANL_SHORT_TO_GND
        let e = ErrorFrame::new(ErrorClass::TRANSCEIVER, data);
        assert_eq!(
            e.to_string(),
            "CAN error: transceiver problem (CAN-L short to ground)"
        );
        data[4] = 0x04; // CAN_ERR_TRX_CANH_NO_WIRE
        let e = ErrorFrame::new(ErrorClass::TRANSCEIVER, data);
        assert_eq!(e.transceiver_status().unwrap().to_string(), "CAN-H no wire");
    }

    #[test]
    fn unknown_bits_are_shown_not_hidden() {
        let e = ErrorFrame::new(ErrorClass::from_bits(0x1000 | 0x40), [0; 8]);
        assert_eq!(
            e.to_string(),
            "CAN error: bus-off, unknown class bits 0x1000"
        );
        let e = ErrorFrame::controller(0x80);
        assert_eq!(
            e.to_string(),
            "CAN error: controller problem (unknown bits 0x80)"
        );
        let e = ErrorFrame::new(ErrorClass::default(), [0; 8]);
        assert_eq!(e.to_string(), "CAN error: no error class set");
    }

    #[test]
    fn class_bits_match_linux_error_h() {
        // Values from include/uapi/linux/can/error.h.
        assert_eq!(ErrorClass::TX_TIMEOUT.bits(), 0x001);
        assert_eq!(ErrorClass::LOST_ARBITRATION.bits(), 0x002);
        assert_eq!(ErrorClass::CONTROLLER.bits(), 0x004);
        assert_eq!(ErrorClass::PROTOCOL.bits(), 0x008);
        assert_eq!(ErrorClass::TRANSCEIVER.bits(), 0x010);
        assert_eq!(ErrorClass::ACK_MISSING.bits(), 0x020);
        assert_eq!(ErrorClass::BUS_OFF.bits(), 0x040);
        assert_eq!(ErrorClass::BUS_ERROR.bits(), 0x080);
        assert_eq!(ErrorClass::RESTARTED.bits(), 0x100);
        assert_eq!(ErrorClass::ERROR_COUNTERS.bits(), 0x200);
    }
}
