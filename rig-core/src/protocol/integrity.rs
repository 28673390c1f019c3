//! End-to-end protection of the command and status frames: the CRC-8 checksum and the alive
//! counter, as the DBC's header comment defines them.
//!
//! Checksum: CRC-8 SAE J1850 (polynomial 0x1D, initial value 0xFF, final XOR 0xFF, neither input
//! nor output reflected; check value 0x4B over the ASCII bytes `123456789`), computed over the CAN
//! identifier, low byte first (2 bytes for an 11-bit identifier, 4 for a 29-bit one), followed by
//! every payload byte except the checksum byte, in payload order. Covering the identifier means a
//! frame that a fault put on the wrong identifier fails the check.

/// CRC-8 SAE J1850 of `bytes`, starting from the standard initial value.
pub fn crc8_sae_j1850(bytes: &[u8]) -> u8 {
    crc8_update(0xFF, bytes) ^ 0xFF
}

/// CRC of every byte value, so the hot path does one lookup per byte instead of eight shifts.
const CRC8_TABLE: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u8;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ 0x1D
            } else {
                crc << 1
            };
            bit += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
};

fn crc8_update(mut crc: u8, bytes: &[u8]) -> u8 {
    for &b in bytes {
        crc = CRC8_TABLE[usize::from(crc ^ b)];
    }
    crc
}

/// The checksum of a frame: over the identifier and the payload without the checksum byte at
/// `checksum_byte` (see the module documentation).
pub fn frame_checksum(id: u32, extended: bool, data: &[u8], checksum_byte: usize) -> u8 {
    let id_bytes = id.to_le_bytes();
    let id_len = if extended { 4 } else { 2 };
    let mut crc = crc8_update(0xFF, &id_bytes[..id_len]);
    for (i, b) in data.iter().enumerate() {
        if i != checksum_byte {
            crc = crc8_update(crc, std::slice::from_ref(b));
        }
    }
    crc ^ 0xFF
}

/// The sender's alive counter: 0, 1, ..., modulus - 1, 0, ...
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AliveCounter {
    next: u8,
    modulus: u16,
}

impl AliveCounter {
    /// A counter for a signal of `bits` bits (1 to 8), starting at 0.
    pub fn new(bits: u32) -> Self {
        let bits = bits.clamp(1, 8);
        Self {
            next: 0,
            modulus: 1 << bits,
        }
    }

    /// The value for the next frame; advances the counter.
    #[allow(clippy::should_implement_trait)] // not an iterator: it never ends
    pub fn next(&mut self) -> u8 {
        let value = self.next;
        self.next = ((u16::from(value) + 1) % self.modulus) as u8;
        value
    }

    /// Number of distinct counter values (16 for a 4-bit counter).
    pub fn modulus(&self) -> u16 {
        self.modulus
    }
}

/// What a receiver concludes from a frame's alive counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AliveCheck {
    /// The first frame seen: nothing to compare with.
    First,
    /// The counter advanced; `lost` frames were skipped in between (0 when none).
    Fresh {
        /// Frames missed between the previous counter and this one, modulo the counter's range.
        lost: u16,
    },
    /// The counter did not advance: a repeated or frozen sender. Refuse the frame.
    Stale,
}

/// The receiver's side: compares each counter with the previous accepted one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AliveMonitor {
    last: Option<u8>,
    modulus: u16,
}

impl AliveMonitor {
    /// A monitor for counters that wrap at `modulus` (see [`AliveCounter::modulus`]).
    pub fn new(modulus: u16) -> Self {
        Self {
            last: None,
            modulus: modulus.max(1),
        }
    }

    /// Checks a received counter; a fresh or first one becomes the new reference, a stale one
    /// does not.
    pub fn check(&mut self, counter: u8) -> AliveCheck {
        let counter_mod = (u16::from(counter) % self.modulus) as u8;
        let result = match self.last {
            None => AliveCheck::First,
            Some(last) => {
                let delta =
                    (u16::from(counter_mod) + self.modulus - u16::from(last)) % self.modulus;
                if delta == 0 {
                    AliveCheck::Stale
                } else {
                    AliveCheck::Fresh { lost: delta - 1 }
                }
            }
        };
        if result != AliveCheck::Stale {
            self.last = Some(counter_mod);
        }
        result
    }

    /// Forgets the reference (after a restart of the sender, for instance).
    pub fn reset(&mut self) {
        self.last = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc8_sae_j1850_matches_the_catalogue_check_value() {
        // Catalogue of parametrised CRC algorithms, CRC-8/SAE-J1850: check = 0x4B.
        assert_eq!(crc8_sae_j1850(b"123456789"), 0x4B);
        // AUTOSAR CRC specification, SAE J1850 examples.
        assert_eq!(crc8_sae_j1850(&[0x00, 0x00, 0x00, 0x00]), 0x59);
        assert_eq!(crc8_sae_j1850(&[0xF2, 0x01, 0x83]), 0x37);
        assert_eq!(crc8_sae_j1850(&[0x0F, 0xAA, 0x00, 0x55]), 0x79);
    }

    #[test]
    fn frame_checksum_covers_id_and_skips_its_own_byte() {
        let data = [0x12, 0x34, 0x56, 0x78, 0x00];
        let c = frame_checksum(0x100, false, &data, 4);
        assert_eq!(c, crc8_sae_j1850(&[0x00, 0x01, 0x12, 0x34, 0x56, 0x78]));
        let mut other = data;
        other[4] = 0xEE;
        assert_eq!(frame_checksum(0x100, false, &other, 4), c);
        assert_ne!(frame_checksum(0x101, false, &data, 4), c);
        assert_eq!(
            frame_checksum(0x100, true, &data, 4),
            crc8_sae_j1850(&[0x00, 0x01, 0x00, 0x00, 0x12, 0x34, 0x56, 0x78])
        );
    }

    #[test]
    fn alive_counter_wraps_at_its_modulus() {
        let mut c = AliveCounter::new(4);
        let seq: Vec<u8> = (0..18).map(|_| c.next()).collect();
        assert_eq!(&seq[..3], &[0, 1, 2]);
        assert_eq!(&seq[15..], &[15, 0, 1]);
    }

    #[test]
    fn alive_monitor_counts_lost_frames_and_flags_stale_ones() {
        let mut m = AliveMonitor::new(16);
        assert_eq!(m.check(14), AliveCheck::First);
        assert_eq!(m.check(15), AliveCheck::Fresh { lost: 0 });
        assert_eq!(m.check(15), AliveCheck::Stale);
        assert_eq!(m.check(2), AliveCheck::Fresh { lost: 2 });
        m.reset();
        assert_eq!(m.check(2), AliveCheck::First);
    }
}
