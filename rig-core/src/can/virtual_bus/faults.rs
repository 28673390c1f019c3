//! Fault injection on the virtual bus: what can go wrong with a frame, and the seeded draw that
//! decides, per frame, whether it does.
//!
//! Faults are set for the whole bus and per sending node; a frame gets both (probabilities combine
//! as independent events, latencies add). All randomness comes from one `ChaCha8Rng` seeded at
//! construction and drawn in send order, so a test with the same seed and the same sends gets the
//! same faults.

use std::time::Duration;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::can::frame::CanFrame;

/// Why a fault setting is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// A probability outside 0 to 1 (or NaN).
    #[error("{field} = {value} is not a probability: it must be between 0 and 1")]
    NotAProbability {
        /// The field: `drop_probability` or `corrupt_probability`.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}

/// What goes wrong with the frames a node (or every node) sends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Probability that a frame never reaches the bus: no node receives it.
    pub drop_probability: f64,
    /// Probability that one data bit, chosen at random, is flipped for every receiver: corruption
    /// that got past the CAN CRC (a faulty node), to exercise the protocol's own checksums. Frames
    /// without data bytes are never corrupted.
    pub corrupt_probability: f64,
    /// Added delay between the send and the delivery. A sender's frames are never reordered, even
    /// when this changes while they are in flight.
    pub latency: Duration,
    /// Nothing sent is delivered (a dead transmitter, or with bus-wide faults, a dead bus).
    pub silent: bool,
}

impl Faults {
    /// No faults.
    pub const NONE: Self = Self {
        drop_probability: 0.0,
        corrupt_probability: 0.0,
        latency: Duration::ZERO,
        silent: false,
    };

    /// Check that the probabilities are probabilities.
    pub fn validate(&self) -> Result<(), FaultError> {
        for (field, value) in [
            ("drop_probability", self.drop_probability),
            ("corrupt_probability", self.corrupt_probability),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(FaultError::NotAProbability { field, value });
            }
        }
        Ok(())
    }

    /// Bus-wide and per-node faults acting together on one frame.
    pub(crate) fn combine(&self, other: &Faults) -> Faults {
        let either = |a: f64, b: f64| 1.0 - (1.0 - a) * (1.0 - b);
        Faults {
            drop_probability: either(self.drop_probability, other.drop_probability),
            corrupt_probability: either(self.corrupt_probability, other.corrupt_probability),
            latency: self.latency + other.latency,
            silent: self.silent || other.silent,
        }
    }
}

/// What happens to one sent frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Fate {
    Silenced,
    Dropped,
    Delivered { frame: CanFrame, corrupted: bool },
}

/// Decide the fate of `frame` under `faults`. The generator is drawn only for probabilities above
/// zero, so adding a fault of one kind does not shift the draws of a run that had none.
pub(crate) fn decide(faults: &Faults, frame: CanFrame, rng: &mut ChaCha8Rng) -> Fate {
    if faults.silent {
        return Fate::Silenced;
    }
    if faults.drop_probability > 0.0 && rng.random_bool(faults.drop_probability) {
        return Fate::Dropped;
    }
    if frame.is_empty()
        || faults.corrupt_probability <= 0.0
        || !rng.random_bool(faults.corrupt_probability)
    {
        return Fate::Delivered {
            frame,
            corrupted: false,
        };
    }
    let bit = rng.random_range(0..frame.len() * 8);
    let mut data = [0u8; 8];
    data[..frame.len()].copy_from_slice(frame.data());
    data[bit / 8] ^= 1 << (bit % 8);
    let corrupted = CanFrame::new(frame.id(), frame.is_extended(), &data[..frame.len()])
        .expect("same id and length as a valid frame");
    Fate::Delivered {
        frame: corrupted,
        corrupted: true,
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;

    fn frame() -> CanFrame {
        CanFrame::new_standard(0x100, &[0u8; 8]).unwrap()
    }

    #[test]
    fn probabilities_are_validated() {
        let bad = Faults {
            drop_probability: 1.5,
            ..Faults::NONE
        };
        assert_eq!(
            bad.validate(),
            Err(FaultError::NotAProbability {
                field: "drop_probability",
                value: 1.5
            })
        );
        let nan = Faults {
            corrupt_probability: f64::NAN,
            ..Faults::NONE
        };
        assert!(nan.validate().is_err());
        assert!(Faults::NONE.validate().is_ok());
    }

    #[test]
    fn corruption_flips_exactly_one_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let faults = Faults {
            corrupt_probability: 1.0,
            ..Faults::NONE
        };
        for _ in 0..100 {
            let Fate::Delivered {
                frame: got,
                corrupted,
            } = decide(&faults, frame(), &mut rng)
            else {
                panic!("corruption must not drop");
            };
            assert!(corrupted);
            let flipped: u32 = got.data().iter().map(|b| b.count_ones()).sum();
            assert_eq!(flipped, 1);
            assert_eq!(got.id(), 0x100);
        }
        let empty = CanFrame::new_standard(0x1, &[]).unwrap();
        assert_eq!(
            decide(&faults, empty, &mut rng),
            Fate::Delivered {
                frame: empty,
                corrupted: false
            }
        );
    }

    #[test]
    fn drop_rate_follows_the_probability() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let faults = Faults {
            drop_probability: 0.25,
            ..Faults::NONE
        };
        let n = 20_000;
        let dropped = (0..n)
            .filter(|_| decide(&faults, frame(), &mut rng) == Fate::Dropped)
            .count();
        // Binomial(20000, 0.25): sd = 61, so 4 sd is about 245.
        assert!((dropped as i64 - 5000).abs() < 245, "dropped {dropped}");
    }

    #[test]
    fn same_seed_same_fates() {
        let faults = Faults {
            drop_probability: 0.3,
            corrupt_probability: 0.3,
            ..Faults::NONE
        };
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..200)
                .map(|_| decide(&faults, frame(), &mut rng))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
    }

    #[test]
    fn combining_is_independent_events() {
        let a = Faults {
            drop_probability: 0.5,
            latency: Duration::from_millis(2),
            ..Faults::NONE
        };
        let b = Faults {
            drop_probability: 0.5,
            latency: Duration::from_millis(3),
            silent: true,
            ..Faults::NONE
        };
        let c = a.combine(&b);
        assert_eq!(c.drop_probability, 0.75);
        assert_eq!(c.latency, Duration::from_millis(5));
        assert!(c.silent);
    }
}
