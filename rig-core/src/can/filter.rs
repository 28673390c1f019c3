//! Receive filters on CAN identifiers, with SocketCAN's matching rule.
//!
//! The SocketCAN backend hands them to the kernel (`CAN_RAW_FILTER`); the virtual bus applies
//! [`IdFilter::matches`], which follows the kernel's rule, so a filter behaves the same on both.

use super::frame::{CanFrame, MAX_EXTENDED_ID, MAX_STANDARD_ID, id_limit};
use super::raw::{CAN_EFF_FLAG, CAN_RTR_FLAG};

/// Why a filter cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FilterError {
    /// The identifier has bits above the format's width.
    #[error("filter id {id:#x} does not fit in {bits} bits")]
    IdOutOfRange {
        /// The identifier as given.
        id: u32,
        /// The format's width: 11 or 29.
        bits: u8,
    },
    /// The mask has bits above the format's width.
    #[error("filter mask {mask:#x} does not fit in {bits} bits")]
    MaskOutOfRange {
        /// The mask as given.
        mask: u32,
        /// The format's width: 11 or 29.
        bits: u8,
    },
}

/// Accept frames whose identifier, masked, equals `id` masked, in one identifier format.
///
/// A frame passes a set of filters when it matches any of them; an empty set accepts every frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct IdFilter {
    id: u32,
    mask: u32,
    extended: bool,
}

impl IdFilter {
    /// Exactly one 11-bit identifier.
    pub fn standard(id: u32) -> Result<Self, FilterError> {
        Self::masked(id, MAX_STANDARD_ID, false)
    }

    /// Exactly one 29-bit identifier.
    pub fn extended(id: u32) -> Result<Self, FilterError> {
        Self::masked(id, MAX_EXTENDED_ID, true)
    }

    /// Identifiers that agree with `id` on the bits set in `mask` (e.g. `0x700`/`0x780` for every
    /// CANopen heartbeat), in the given format.
    pub fn masked(id: u32, mask: u32, extended: bool) -> Result<Self, FilterError> {
        let (max, bits) = id_limit(extended);
        if id > max {
            return Err(FilterError::IdOutOfRange { id, bits });
        }
        if mask > max {
            return Err(FilterError::MaskOutOfRange { mask, bits });
        }
        Ok(Self { id, mask, extended })
    }

    /// The kernel's rule: `(frame_id & mask) == (id & mask)`, with the format flag always compared.
    pub fn matches(&self, frame: &CanFrame) -> bool {
        frame.is_extended() == self.extended && (frame.id() & self.mask) == (self.id & self.mask)
    }

    /// `struct can_filter` for `CAN_RAW_FILTER`: the EFF flag selects the format and is part of the
    /// mask, so a standard filter never passes an extended frame; RTR is in the mask with value 0,
    /// so remote frames never pass.
    pub fn to_kernel(&self) -> (u32, u32) {
        let can_id = if self.extended {
            self.id | CAN_EFF_FLAG
        } else {
            self.id
        };
        (can_id, self.mask | CAN_EFF_FLAG | CAN_RTR_FLAG)
    }
}

/// True when `frame` passes `filters` (any match; an empty list passes everything).
pub fn passes(filters: &[IdFilter], frame: &CanFrame) -> bool {
    filters.is_empty() || filters.iter().any(|f| f.matches(frame))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn std_frame(id: u32) -> CanFrame {
        CanFrame::new_standard(id, &[]).unwrap()
    }

    #[test]
    fn exact_and_masked_matching() {
        let f = IdFilter::standard(0x123).unwrap();
        assert!(f.matches(&std_frame(0x123)));
        assert!(!f.matches(&std_frame(0x124)));
        assert!(!f.matches(&CanFrame::new_extended(0x123, &[]).unwrap()));

        let heartbeats = IdFilter::masked(0x700, 0x780, false).unwrap();
        assert!(heartbeats.matches(&std_frame(0x701)));
        assert!(heartbeats.matches(&std_frame(0x77F)));
        assert!(!heartbeats.matches(&std_frame(0x681)));
    }

    #[test]
    fn kernel_form_carries_format_and_rtr_bits() {
        assert_eq!(
            IdFilter::standard(0x123).unwrap().to_kernel(),
            (0x123, 0x7FF | CAN_EFF_FLAG | CAN_RTR_FLAG)
        );
        assert_eq!(
            IdFilter::extended(0x1234_5678).unwrap().to_kernel(),
            (
                0x1234_5678 | CAN_EFF_FLAG,
                0x1FFF_FFFF | CAN_EFF_FLAG | CAN_RTR_FLAG
            )
        );
    }

    #[test]
    fn kernel_rule_and_matches_agree() {
        // The kernel passes a frame when (can_id & mask) == (filter_id & mask) on the raw can_id.
        let filters = [
            IdFilter::standard(0x10).unwrap(),
            IdFilter::masked(0x100, 0x700, false).unwrap(),
            IdFilter::masked(0x1000_0000, 0x1F00_0000, true).unwrap(),
        ];
        let frames = [
            std_frame(0x10),
            std_frame(0x11),
            std_frame(0x1FF),
            std_frame(0x200),
            CanFrame::new_extended(0x10, &[]).unwrap(),
            CanFrame::new_extended(0x10AB_CDEF, &[]).unwrap(),
            CanFrame::new_extended(0x01AB_CDEF, &[]).unwrap(),
        ];
        for filter in filters {
            let (fid, fmask) = filter.to_kernel();
            for frame in frames {
                let raw_id = frame.id() | if frame.is_extended() { CAN_EFF_FLAG } else { 0 };
                let kernel = (raw_id & fmask) == (fid & fmask);
                assert_eq!(filter.matches(&frame), kernel, "{filter:?} on {frame}");
            }
        }
    }

    #[test]
    fn out_of_range_is_refused() {
        assert!(IdFilter::standard(0x800).is_err());
        assert!(IdFilter::masked(0x1, 0xFFF, false).is_err());
        assert!(IdFilter::extended(0x2000_0000).is_err());
        assert!(passes(&[], &std_frame(0x5)));
    }
}
