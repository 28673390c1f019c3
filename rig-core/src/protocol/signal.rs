//! One DBC signal as the codec uses it: where its bits sit in the payload (Intel or Motorola
//! order), how a raw integer maps to a physical value, and the checked conversions both ways.
//!
//! Bit layout, as the DBC defines it: bit `b` of the payload is bit `b % 8` of byte `b / 8`
//! (bit 0 the least significant). An Intel (little-endian, `@1`) signal's start bit is its least
//! significant bit and it grows towards higher bit numbers across bytes 0, 1, 2, ...; a Motorola
//! (big-endian, `@0`) signal's start bit is its most significant bit and it grows towards lower
//! bits and then into the *next* byte (the "sawtooth"). Both become one shift and mask: an Intel
//! signal is contiguous in the payload read as a little-endian `u64`, a Motorola one is contiguous
//! in the payload read as a big-endian `u64`.

/// Byte order of a signal, as `@1` (Intel) or `@0` (Motorola) in the DBC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByteOrder {
    /// Little-endian; the DBC start bit is the least significant bit.
    Intel,
    /// Big-endian; the DBC start bit is the most significant bit.
    Motorola,
}

/// A signal of a message, with its layout resolved for the codec.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalDef {
    /// The signal's name in the DBC.
    pub name: String,
    /// Start bit as written in the DBC.
    pub start_bit: u32,
    /// Width in bits, 1 to 64.
    pub size_bits: u32,
    /// Intel (little-endian) or Motorola (big-endian), from the DBC's `@1` or `@0`.
    pub byte_order: ByteOrder,
    /// True for a two's-complement raw value (`-` in the DBC).
    pub signed: bool,
    /// physical = raw * factor + offset
    pub factor: f64,
    /// Added after scaling: physical = raw * factor + offset.
    pub offset: f64,
    /// Physical range from the DBC's `[min|max]`; `None` when the DBC writes `[0|0]` (no range,
    /// the convention cantools follows too).
    pub min: Option<f64>,
    /// Upper end of the physical range; `None` with `min`.
    pub max: Option<f64>,
    /// Physical unit as written in the DBC (`mm`, `m/s^2`), empty for none.
    pub unit: String,
    /// The DBC's `CM_ SG_` comment, when it has one.
    pub comment: Option<String>,
    /// The DBC's `VAL_` table for this signal: raw value and its name.
    pub value_names: Vec<(i64, String)>,
    /// Position of the least significant bit in the payload word of this signal's byte order.
    pub(crate) shift: u32,
}

/// Why a physical value could not become a raw value of a signal.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RawError {
    NotFinite,
    OutOfRange { min: f64, max: f64 },
}

impl SignalDef {
    /// Builds the definition and checks that its bits fit a payload of `dlc` bytes. The error
    /// says, in words, what is wrong with the layout.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        name: String,
        start_bit: u32,
        size_bits: u32,
        byte_order: ByteOrder,
        signed: bool,
        factor: f64,
        offset: f64,
        dlc: usize,
    ) -> Result<Self, String> {
        if size_bits == 0 || size_bits > 64 {
            return Err(format!("size {size_bits} bits is outside 1..=64"));
        }
        if size_bits == 64 && !signed {
            return Err("unsigned 64-bit signals are not supported (raw values are i64)".into());
        }
        if !factor.is_finite() || factor == 0.0 || !offset.is_finite() {
            return Err(format!(
                "factor {factor} and offset {offset} must be finite, factor non-zero"
            ));
        }
        let payload_bits = dlc as u32 * 8;
        let shift = match byte_order {
            ByteOrder::Intel => {
                if start_bit + size_bits > payload_bits {
                    return Err(format!(
                        "bits {start_bit}..{} run past the {dlc}-byte payload",
                        start_bit + size_bits
                    ));
                }
                start_bit
            }
            ByteOrder::Motorola => {
                if start_bit >= payload_bits {
                    return Err(format!(
                        "start bit {start_bit} is past the {dlc}-byte payload"
                    ));
                }
                // The start bit's position in the payload read as a big-endian u64.
                let msb = (7 - start_bit / 8) * 8 + start_bit % 8;
                if msb + 1 < size_bits {
                    return Err(format!(
                        "{size_bits} bits from Motorola start bit {start_bit} run past byte 7"
                    ));
                }
                let lsb = msb + 1 - size_bits;
                // The byte holding the least significant bit must lie inside the payload.
                let lsb_byte = 7 - lsb / 8;
                if lsb_byte as usize >= dlc {
                    return Err(format!(
                        "{size_bits} bits from Motorola start bit {start_bit} run past the {dlc}-byte payload"
                    ));
                }
                lsb
            }
        };
        Ok(Self {
            name,
            start_bit,
            size_bits,
            byte_order,
            signed,
            factor,
            offset,
            min: None,
            max: None,
            unit: String::new(),
            comment: None,
            value_names: Vec::new(),
            shift,
        })
    }

    fn mask(&self) -> u64 {
        if self.size_bits == 64 {
            u64::MAX
        } else {
            (1u64 << self.size_bits) - 1
        }
    }

    /// Smallest and largest raw value the signal's bits can hold.
    pub fn raw_range(&self) -> (i64, i64) {
        if self.signed {
            let half = 1i128 << (self.size_bits - 1);
            ((-half) as i64, (half - 1) as i64)
        } else {
            (0, ((1i128 << self.size_bits) - 1) as i64)
        }
    }

    /// The physical range a value must lie in to be encoded: the DBC's `[min|max]` where given,
    /// intersected with what the raw bits can represent.
    pub fn physical_range(&self) -> (f64, f64) {
        let (raw_lo, raw_hi) = self.raw_range();
        let (a, b) = (self.physical(raw_lo), self.physical(raw_hi));
        let (mut lo, mut hi) = if a <= b { (a, b) } else { (b, a) };
        if let Some(min) = self.min {
            lo = lo.max(min);
        }
        if let Some(max) = self.max {
            hi = hi.min(max);
        }
        (lo, hi)
    }

    /// Physical value of a raw value.
    pub fn physical(&self, raw: i64) -> f64 {
        raw as f64 * self.factor + self.offset
    }

    /// The raw value for a physical one: rounded to the nearest step, ties to even (as Python's
    /// `round`, so rigd and cantools agree bit for bit), and refused, never clamped, when it is not
    /// finite, outside the DBC's `[min|max]` or beyond what the bits can hold. The `[min|max]`
    /// check allows one millionth of a step of slack for decimal factors, as cantools does.
    pub(crate) fn raw(&self, value: f64) -> Result<i64, RawError> {
        if !value.is_finite() {
            return Err(RawError::NotFinite);
        }
        let out_of_range = || {
            let (min, max) = self.physical_range();
            RawError::OutOfRange { min, max }
        };
        let slack = self.factor.abs() * 1e-6;
        if self.min.is_some_and(|min| value < min - slack)
            || self.max.is_some_and(|max| value > max + slack)
        {
            return Err(out_of_range());
        }
        let raw = ((value - self.offset) / self.factor).round_ties_even();
        let (lo, hi) = self.raw_range();
        if !(raw >= lo as f64 && raw <= hi as f64) {
            return Err(out_of_range());
        }
        Ok(raw as i64)
    }

    /// The name the DBC's `VAL_` table gives a raw value.
    pub fn value_name(&self, raw: i64) -> Option<&str> {
        self.value_names
            .iter()
            .find(|(v, _)| *v == raw)
            .map(|(_, n)| n.as_str())
    }

    /// The raw value the `VAL_` table gives a name.
    pub fn value_of_name(&self, name: &str) -> Option<i64> {
        self.value_names
            .iter()
            .find(|(_, n)| n == name)
            .map(|(v, _)| *v)
    }

    /// Index of the payload byte this signal occupies when it is exactly one byte-aligned byte
    /// (what a checksum signal must be).
    pub fn whole_byte_index(&self) -> Option<usize> {
        let aligned = match self.byte_order {
            ByteOrder::Intel => self.start_bit.is_multiple_of(8),
            ByteOrder::Motorola => self.start_bit % 8 == 7,
        };
        (self.size_bits == 8 && aligned).then_some(self.start_bit as usize / 8)
    }

    /// This signal's raw value in a payload.
    pub(crate) fn extract(&self, payload: &PayloadView) -> i64 {
        let word = match self.byte_order {
            ByteOrder::Intel => payload.le,
            ByteOrder::Motorola => payload.be,
        };
        let bits = (word >> self.shift) & self.mask();
        if self.signed && self.size_bits < 64 {
            // Sign-extend from size_bits.
            let unused = 64 - self.size_bits;
            ((bits << unused) as i64) >> unused
        } else {
            bits as i64
        }
    }

    /// Writes a raw value (already range-checked) into a payload being built.
    pub(crate) fn insert(&self, raw: i64, payload: &mut PayloadBuilder) {
        let bits = (raw as u64 & self.mask()) << self.shift;
        match self.byte_order {
            ByteOrder::Intel => payload.le |= bits,
            ByteOrder::Motorola => payload.be |= bits,
        }
    }
}

/// A received payload, padded to 8 bytes, read both as a little- and a big-endian word.
pub(crate) struct PayloadView {
    le: u64,
    be: u64,
}

impl PayloadView {
    pub(crate) fn new(data: &[u8]) -> Self {
        let mut bytes = [0u8; 8];
        let n = data.len().min(8);
        bytes[..n].copy_from_slice(&data[..n]);
        Self {
            le: u64::from_le_bytes(bytes),
            be: u64::from_be_bytes(bytes),
        }
    }
}

/// A payload being built: Intel and Motorola signals accumulate in their own word, and the two
/// are merged into bytes at the end (signals never overlap, which the loader checks).
#[derive(Default)]
pub(crate) struct PayloadBuilder {
    le: u64,
    be: u64,
}

impl PayloadBuilder {
    pub(crate) fn bytes(&self) -> [u8; 8] {
        let le = self.le.to_le_bytes();
        let be = self.be.to_be_bytes();
        std::array::from_fn(|i| le[i] | be[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sig(start: u32, size: u32, order: ByteOrder, signed: bool, dlc: usize) -> SignalDef {
        SignalDef::new("s".into(), start, size, order, signed, 1.0, 0.0, dlc).unwrap()
    }

    fn encode_one(s: &SignalDef, raw: i64) -> [u8; 8] {
        let mut b = PayloadBuilder::default();
        s.insert(raw, &mut b);
        b.bytes()
    }

    #[test]
    fn motorola_24_bit_from_start_bit_7_is_bytes_0_to_2_msb_first() {
        // 7|24@0- : byte 0 holds the most significant byte.
        let s = sig(7, 24, ByteOrder::Motorola, true, 5);
        assert_eq!(encode_one(&s, 0x123456)[..3], [0x12, 0x34, 0x56]);
        assert_eq!(encode_one(&s, -1)[..4], [0xFF, 0xFF, 0xFF, 0x00]);
        assert_eq!(s.extract(&PayloadView::new(&[0xFF, 0xFF, 0xFE, 0, 0])), -2);
    }

    #[test]
    fn motorola_nibble_sits_in_the_low_bits_of_its_byte() {
        // 27|4@0+ : bits 3..0 of byte 3.
        let s = sig(27, 4, ByteOrder::Motorola, false, 5);
        assert_eq!(encode_one(&s, 0xA), [0, 0, 0, 0x0A, 0, 0, 0, 0]);
    }

    #[test]
    fn motorola_signal_crossing_a_byte_uses_the_sawtooth() {
        // 3|8@0+ : bits 3..0 of byte 0 are the high nibble, bits 7..4 of byte 1 the low nibble.
        let s = sig(3, 8, ByteOrder::Motorola, false, 2);
        assert_eq!(encode_one(&s, 0xAB)[..2], [0x0A, 0xB0]);
    }

    #[test]
    fn intel_signal_crossing_bytes_is_little_endian() {
        // 4|12@1+ : low nibble of the value in the high nibble of byte 0, rest in byte 1.
        let s = sig(4, 12, ByteOrder::Intel, false, 2);
        assert_eq!(encode_one(&s, 0xABC)[..2], [0xC0, 0xAB]);
        let v = sig(24, 16, ByteOrder::Intel, true, 8);
        assert_eq!(
            v.extract(&PayloadView::new(&[0, 0, 0, 0x18, 0xFC, 0, 0, 0])),
            -1000
        );
    }

    #[test]
    fn layouts_past_the_payload_are_refused() {
        assert!(SignalDef::new("s".into(), 60, 8, ByteOrder::Intel, false, 1.0, 0.0, 8).is_err());
        assert!(
            SignalDef::new("s".into(), 39, 16, ByteOrder::Motorola, false, 1.0, 0.0, 5).is_err()
        );
        assert!(SignalDef::new("s".into(), 1, 8, ByteOrder::Motorola, false, 1.0, 0.0, 8).is_ok());
        assert!(
            SignalDef::new("s".into(), 57, 8, ByteOrder::Motorola, false, 1.0, 0.0, 8).is_err()
        );
    }

    #[test]
    fn raw_conversion_rounds_ties_to_even_and_refuses_out_of_range() {
        let mut s =
            SignalDef::new("s".into(), 0, 8, ByteOrder::Intel, false, 0.5, 10.0, 1).unwrap();
        assert_eq!(s.raw(11.25), Ok(2)); // 2.5 -> 2
        assert_eq!(s.raw(11.75), Ok(4)); // 3.5 -> 4
        assert_eq!(s.physical_range(), (10.0, 137.5));
        assert!(matches!(s.raw(9.0), Err(RawError::OutOfRange { .. })));
        assert!(matches!(s.raw(f64::NAN), Err(RawError::NotFinite)));
        s.max = Some(20.0);
        assert!(matches!(
            s.raw(20.5),
            Err(RawError::OutOfRange {
                min: 10.0,
                max: 20.0
            })
        ));
    }

    #[test]
    fn signed_raw_range() {
        let s = sig(0, 16, ByteOrder::Intel, true, 2);
        assert_eq!(s.raw_range(), (-32768, 32767));
        let s = sig(0, 64, ByteOrder::Intel, true, 8);
        assert_eq!(s.raw_range(), (i64::MIN, i64::MAX));
    }
}
