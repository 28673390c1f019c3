//! The classic CAN 2.0 data frame: identifier, flags and up to 8 data bytes, and its length on the wire.

use std::fmt;

/// Largest standard (11-bit) identifier.
pub const MAX_STANDARD_ID: u32 = 0x7FF;
/// Largest extended (29-bit) identifier.
pub const MAX_EXTENDED_ID: u32 = 0x1FFF_FFFF;

/// The largest identifier of a format and its width in bits: 29 extended, 11 standard.
pub(crate) fn id_limit(extended: bool) -> (u32, u8) {
    if extended {
        (MAX_EXTENDED_ID, 29)
    } else {
        (MAX_STANDARD_ID, 11)
    }
}

/// Why a frame could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// The identifier has bits above the format's width.
    #[error("CAN id {id:#x} does not fit in {bits} bits")]
    IdOutOfRange {
        /// The identifier as given.
        id: u32,
        /// The format's width: 11 (standard) or 29 (extended).
        bits: u8,
    },
    /// More than 8 data bytes.
    #[error("CAN data length {len} is over the classic CAN maximum of 8 bytes")]
    TooLong {
        /// The number of bytes given.
        len: usize,
    },
    /// A string that is not a frame in candump's compact form.
    #[error("{text:?} is not a frame in candump's compact form (123#DEADBEEF): {reason}")]
    NotCandump {
        /// The string as given.
        text: String,
        /// What is wrong with it.
        reason: &'static str,
    },
}

/// A classic CAN data frame (no CAN FD). Plain data: copy it freely.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct CanFrame {
    id: u32,
    extended: bool,
    len: u8,
    data: [u8; 8],
}

impl CanFrame {
    /// A frame with an 11-bit identifier.
    pub fn new_standard(id: u32, data: &[u8]) -> Result<Self, FrameError> {
        Self::new(id, false, data)
    }

    /// A frame with a 29-bit identifier.
    pub fn new_extended(id: u32, data: &[u8]) -> Result<Self, FrameError> {
        Self::new(id, true, data)
    }

    /// A frame with the given identifier format.
    pub fn new(id: u32, extended: bool, data: &[u8]) -> Result<Self, FrameError> {
        let (max, bits) = id_limit(extended);
        if id > max {
            return Err(FrameError::IdOutOfRange { id, bits });
        }
        if data.len() > 8 {
            return Err(FrameError::TooLong { len: data.len() });
        }
        let mut buf = [0u8; 8];
        buf[..data.len()].copy_from_slice(data);
        Ok(Self {
            id,
            extended,
            len: data.len() as u8,
            data: buf,
        })
    }

    /// The identifier, without format flags.
    pub fn id(&self) -> u32 {
        self.id
    }

    /// True for a 29-bit identifier.
    pub fn is_extended(&self) -> bool {
        self.extended
    }

    /// The data bytes (0 to 8 of them).
    pub fn data(&self) -> &[u8] {
        &self.data[..self.len as usize]
    }

    /// The data length code (0 to 8).
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// True when the frame carries no data bytes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Bits this frame occupies on the wire, worst-case stuffing included.
    pub fn wire_bits(&self) -> u32 {
        frame_bits_worst_case(self.len(), self.extended)
    }
}

impl fmt::Debug for CanFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// candump's compact form: `123#DEADBEEF` (standard ids as 3 hex digits, extended as 8).
impl fmt::Display for CanFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.extended {
            write!(f, "{:08X}#", self.id)?;
        } else {
            write!(f, "{:03X}#", self.id)?;
        }
        for b in self.data() {
            write!(f, "{b:02X}")?;
        }
        Ok(())
    }
}

/// Parses candump's compact form, as [`Display`](fmt::Display) writes it: a 3-digit identifier is
/// a standard one, an 8-digit one extended; data as pairs of hex digits. Remote, error and CAN FD
/// frames (`R`, the error flag, `##`) are refused: a `CanFrame` is none of them.
impl std::str::FromStr for CanFrame {
    type Err = FrameError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = |reason| FrameError::NotCandump {
            text: text.chars().take(40).collect(),
            reason,
        };
        let (id, data) = text.split_once('#').ok_or_else(|| bad("no '#'"))?;
        let extended = match id.len() {
            3 => false,
            8 => true,
            _ => {
                return Err(bad(
                    "the identifier must be 3 (standard) or 8 (extended) hex digits",
                ));
            }
        };
        if !id.bytes().all(|b| b.is_ascii_hexdigit())
            || !data.bytes().all(|b| b.is_ascii_hexdigit())
        {
            return Err(bad("only hex digits may stand around the '#'"));
        }
        if data.len() % 2 != 0 {
            return Err(bad("the data must be whole bytes (pairs of hex digits)"));
        }
        let id = u32::from_str_radix(id, 16).map_err(|_| bad("the identifier is not hex"))?;
        let mut bytes = [0u8; 8];
        let len = data.len() / 2;
        if len > 8 {
            return Err(FrameError::TooLong { len });
        }
        for (i, byte) in bytes.iter_mut().take(len).enumerate() {
            *byte = u8::from_str_radix(&data[2 * i..2 * i + 2], 16)
                .map_err(|_| bad("the data is not hex"))?;
        }
        Self::new(id, extended, &bytes[..len])
    }
}

/// Worst-case length in bits of a classic CAN data frame with `data_len` bytes, including stuff
/// bits and the 3-bit interframe space.
///
/// The stuffed region runs from start-of-frame to the end of the CRC: 34 + 8n bits for a standard
/// frame, 54 + 8n for an extended one. A stuff bit can follow every 4 bits after the first 5, so
/// the worst case adds floor((g - 1) / 4) bits (the bound of Davis et al., "Controller Area Network
/// schedulability analysis: refuted, revisited and revised", 2007). The unstuffed tail is CRC
/// delimiter, ACK slot and delimiter, 7-bit end of frame and 3-bit interframe space: 13 bits.
pub fn frame_bits_worst_case(data_len: usize, extended: bool) -> u32 {
    let n = data_len.min(8) as u32;
    let stuffed = if extended { 54 } else { 34 } + 8 * n;
    stuffed + (stuffed - 1) / 4 + 13
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_case_bits_match_the_published_figures() {
        // Davis et al. 2007: 135 bits for an 8-byte standard frame, 160 for an 8-byte extended one.
        assert_eq!(frame_bits_worst_case(8, false), 135);
        assert_eq!(frame_bits_worst_case(8, true), 160);
        // A 0-byte standard frame: 34 + 8 stuff + 13 = 55.
        assert_eq!(frame_bits_worst_case(0, false), 55);
    }

    #[test]
    fn ids_out_of_range_are_refused() {
        assert!(CanFrame::new_standard(0x800, &[]).is_err());
        assert!(CanFrame::new_extended(0x2000_0000, &[]).is_err());
        assert!(CanFrame::new_standard(0x7FF, &[0; 8]).is_ok());
        assert!(CanFrame::new_standard(0x1, &[0; 9]).is_err());
    }

    #[test]
    fn display_is_candump_compact() {
        let f = CanFrame::new_standard(0x123, &[0xDE, 0xAD]).unwrap();
        assert_eq!(f.to_string(), "123#DEAD");
        let e = CanFrame::new_extended(0x1ABCDE, &[]).unwrap();
        assert_eq!(e.to_string(), "001ABCDE#");
    }

    #[test]
    fn candump_compact_form_parses_back() {
        for f in [
            CanFrame::new_standard(0x123, &[0xDE, 0xAD]).unwrap(),
            CanFrame::new_standard(0x7FF, &[0; 8]).unwrap(),
            CanFrame::new_extended(0x1ABCDE, &[]).unwrap(),
        ] {
            assert_eq!(f.to_string().parse::<CanFrame>(), Ok(f));
        }
        for bad in [
            "123",
            "12#00",
            "123#0",
            "123#0G",
            "800#",
            "123#000000000000000000",
            "123R",
        ] {
            assert!(bad.parse::<CanFrame>().is_err(), "{bad}");
        }
        assert_eq!(
            "1234#00".parse::<CanFrame>().unwrap_err().to_string(),
            "\"1234#00\" is not a frame in candump's compact form (123#DEADBEEF): the identifier \
             must be 3 (standard) or 8 (extended) hex digits"
        );
    }
}
