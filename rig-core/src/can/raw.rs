//! The Linux `struct can_frame` (16 bytes, `CAN_MTU`) as bytes: encode a data or error frame for
//! `write(2)`, decode what `recvmsg(2)` returned into a [`BusEvent`].
//!
//! Pure functions over byte arrays, so the SocketCAN backend's frame handling is tested on machines
//! without SocketCAN. Layout (`include/uapi/linux/can.h`): `can_id` u32 in host byte order with the
//! EFF/RTR/ERR flags in bits 31..29, `len` u8, three pad/reserved bytes, `data[8]`.

use super::error_frame::{ErrorClass, ErrorFrame};
use super::event::BusEvent;
use super::frame::CanFrame;

/// Size of `struct can_frame`: what one read from a classic CAN_RAW socket returns.
pub const CAN_MTU: usize = 16;

/// Extended frame format flag in `can_id`.
pub const CAN_EFF_FLAG: u32 = 0x8000_0000;
/// Remote transmission request flag in `can_id`.
pub const CAN_RTR_FLAG: u32 = 0x4000_0000;
/// Error frame flag in `can_id`.
pub const CAN_ERR_FLAG: u32 = 0x2000_0000;
/// Identifier bits of a standard frame.
pub const CAN_SFF_MASK: u32 = 0x0000_07FF;
/// Identifier bits of an extended frame.
pub const CAN_EFF_MASK: u32 = 0x1FFF_FFFF;
/// Error class bits of an error frame's `can_id`.
pub const CAN_ERR_MASK: u32 = 0x1FFF_FFFF;

/// Why received bytes are not a frame this bus can hand on.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RawFrameError {
    /// The read returned a size other than `CAN_MTU` (a CAN FD frame is 72 bytes).
    #[error(
        "received {len} bytes where a classic CAN frame is {CAN_MTU} (CAN FD frame on a classic socket?)"
    )]
    WrongSize {
        /// Bytes received.
        len: usize,
    },
    /// A remote (RTR) frame, which the rig protocol does not use: skipped and counted.
    #[error(
        "received a remote (RTR) frame for id {id:#x}; the rig protocol uses none, so it is skipped"
    )]
    Remote {
        /// Its identifier, without flags.
        id: u32,
        /// True for a 29-bit identifier.
        extended: bool,
    },
    /// The frame's length byte is over 8.
    #[error("received a frame with length {len} over the classic CAN maximum of 8")]
    BadLength {
        /// The length byte as received.
        len: u8,
    },
}

/// The 16 bytes of `struct can_frame` for a data frame.
pub fn encode_frame(frame: &CanFrame) -> [u8; CAN_MTU] {
    let can_id = if frame.is_extended() {
        frame.id() | CAN_EFF_FLAG
    } else {
        frame.id()
    };
    let mut data = [0u8; 8];
    data[..frame.len()].copy_from_slice(frame.data());
    layout(can_id, frame.len() as u8, &data)
}

/// The 16 bytes of `struct can_frame` for an error frame (`CAN_ERR_FLAG`, length `CAN_ERR_DLC` = 8).
///
/// Only a virtual interface (vcan) passes such a frame on to other sockets; the integration test uses
/// it to exercise the error-frame path without faulty hardware.
pub fn encode_error_frame(err: &ErrorFrame) -> [u8; CAN_MTU] {
    layout(CAN_ERR_FLAG | err.class().bits(), 8, err.data())
}

fn layout(can_id: u32, len: u8, data: &[u8; 8]) -> [u8; CAN_MTU] {
    let mut raw = [0u8; CAN_MTU];
    raw[..4].copy_from_slice(&can_id.to_ne_bytes());
    raw[4] = len;
    raw[8..].copy_from_slice(data);
    raw
}

/// A received `struct can_frame` as a data frame or an error frame.
pub fn decode(raw: &[u8]) -> Result<BusEvent, RawFrameError> {
    if raw.len() != CAN_MTU {
        return Err(RawFrameError::WrongSize { len: raw.len() });
    }
    let can_id = u32::from_ne_bytes([raw[0], raw[1], raw[2], raw[3]]);
    let len = raw[4];
    let mut data = [0u8; 8];
    data.copy_from_slice(&raw[8..16]);

    if can_id & CAN_ERR_FLAG != 0 {
        // Error frames always carry 8 detail bytes, whatever their len says.
        let class = ErrorClass::from_bits(can_id & CAN_ERR_MASK);
        return Ok(BusEvent::Error(ErrorFrame::new(class, data)));
    }
    let extended = can_id & CAN_EFF_FLAG != 0;
    let id = can_id & if extended { CAN_EFF_MASK } else { CAN_SFF_MASK };
    if can_id & CAN_RTR_FLAG != 0 {
        return Err(RawFrameError::Remote { id, extended });
    }
    if len > 8 {
        return Err(RawFrameError::BadLength { len });
    }
    let frame = CanFrame::new(id, extended, &data[..len as usize])
        .expect("id masked to its format's width and length checked above");
    Ok(BusEvent::Frame(frame))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_frames_round_trip() {
        for frame in [
            CanFrame::new_standard(0x123, &[1, 2, 3]).unwrap(),
            CanFrame::new_standard(0x7FF, &[]).unwrap(),
            CanFrame::new_extended(0x1ABC_DEF0, &[0xFF; 8]).unwrap(),
        ] {
            let raw = encode_frame(&frame);
            assert_eq!(decode(&raw), Ok(BusEvent::Frame(frame)));
        }
    }

    #[test]
    fn layout_matches_struct_can_frame() {
        let frame = CanFrame::new_extended(0x0102_0304, &[0xAA, 0xBB]).unwrap();
        let raw = encode_frame(&frame);
        let id = u32::from_ne_bytes(raw[..4].try_into().unwrap());
        assert_eq!(id, 0x8102_0304, "EFF flag set on the 29-bit id");
        assert_eq!(raw[4], 2, "len");
        assert_eq!(&raw[5..8], &[0, 0, 0], "pad, res0, len8_dlc");
        assert_eq!(&raw[8..], &[0xAA, 0xBB, 0, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn error_frames_round_trip_with_class_and_data() {
        let err = ErrorFrame::error_passive(130, 12);
        let raw = encode_error_frame(&err);
        let id = u32::from_ne_bytes(raw[..4].try_into().unwrap());
        assert_eq!(id, CAN_ERR_FLAG | 0x004 | 0x200);
        assert_eq!(raw[4], 8);
        assert_eq!(decode(&raw), Ok(BusEvent::Error(err)));
    }

    #[test]
    fn kernel_bus_off_frame_decodes() {
        // What a controller driver sends on bus-off: can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF.
        let mut raw = [0u8; 16];
        raw[..4].copy_from_slice(&(CAN_ERR_FLAG | 0x40).to_ne_bytes());
        raw[4] = 8;
        match decode(&raw).unwrap() {
            BusEvent::Error(e) => assert!(e.is_bus_off()),
            other => panic!("expected an error frame, got {other:?}"),
        }
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        assert_eq!(
            decode(&[0u8; 72]),
            Err(RawFrameError::WrongSize { len: 72 })
        );
        let mut raw = [0u8; 16];
        raw[..4].copy_from_slice(&(CAN_RTR_FLAG | 0x55).to_ne_bytes());
        assert_eq!(
            decode(&raw),
            Err(RawFrameError::Remote {
                id: 0x55,
                extended: false
            })
        );
        let mut raw = [0u8; 16];
        raw[4] = 9;
        assert_eq!(decode(&raw), Err(RawFrameError::BadLength { len: 9 }));
    }

    #[test]
    fn standard_id_ignores_stray_high_bits() {
        // The kernel never sets bits 11..28 on a standard frame, but a decoder must not trust that.
        let mut raw = [0u8; 16];
        raw[..4].copy_from_slice(&0x0000_F123u32.to_ne_bytes());
        match decode(&raw).unwrap() {
            BusEvent::Frame(f) => assert_eq!(f.id(), 0x123),
            other => panic!("{other:?}"),
        }
    }
}
