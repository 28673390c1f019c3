//! Joins the DAQ's sample frames (one per group of channels, all with the same sample counter)
//! into one [`SensorSample`] per counter, in SI units, timed on the DAQ's time base.
//!
//! Time base: the first sample's counter `n0` is anchored at the receive time of its first frame
//! `t_a`; sample `n` is at `t_a + (n - n0) / f_s`. Bus jitter therefore never enters sample
//! times; the receive time is kept beside it for diagnostics.
//!
//! Counter: it wraps at 2^bits (24 bits on the rig's DBC); it is unwrapped by taking each new
//! value as the nearest one ahead of the last. A counter that jumps by more than one is a gap:
//! the missing samples are counted, never filled in. A sample whose frames did not all arrive is
//! emitted as it is (the missing channels absent and invalid) and counted as partial. Frames of
//! a counter older than the one being assembled are late and dropped (counted).

use rig_core::config::SensorRole;
use rig_core::protocol::DaqSample;
use rig_core::sample::{PerSensor, SensorSample};

use super::channels::ChannelMap;

/// A sample as acquisition delivers it: the [`SensorSample`] (what is recorded and analysed) and
/// how its frames arrived (what the safety checks need besides).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Acquired {
    /// The sample: counter, time on the DAQ time base (s on the run time base) and SI values.
    pub sample: SensorSample,
    /// Receive time of the sample's first frame on the run time base, s.
    pub rx_t_s: f64,
    /// The frame carrying the sensor arrived: a `None` value with its frame received is the DAQ
    /// flagging the sensor invalid, one without is a lost frame.
    pub received: PerSensor<bool>,
    /// Every frame of the sample arrived.
    pub complete: bool,
}

impl Acquired {
    /// The DAQ sent the sensor's frame and flagged the reading invalid.
    pub fn flagged_invalid(&self, role: SensorRole) -> bool {
        self.received[role] && self.sample.values[role].is_none()
    }
}

/// The samples one DAQ frame completes: none, one or two.
pub type Emitted = std::iter::Flatten<std::array::IntoIter<Option<Acquired>, 2>>;

/// Counters since the assembler started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct AcquireStats {
    /// Samples emitted (complete or partial).
    pub samples: u64,
    /// Samples emitted with at least one frame missing.
    pub partial_samples: u64,
    /// Samples missing from the counter sequence.
    pub gap_samples: u64,
    /// Times the counter jumped.
    pub gaps: u64,
    /// Frames of an older counter than the one being assembled, or repeated ones.
    pub late_frames: u64,
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    counter: u64,
    frames_seen: u32,
    rx_t_s: f64,
    values: PerSensor<Option<f64>>,
    received: PerSensor<bool>,
}

/// Builds samples out of DAQ frames.
#[derive(Debug, Clone)]
pub struct Assembler {
    map: ChannelMap,
    sample_rate_hz: f64,
    /// Last raw counter seen and its unwrapped value.
    last: Option<(u32, u64)>,
    /// First counter and the receive time it is anchored at.
    anchor: Option<(u64, f64)>,
    pending: Option<Pending>,
    /// The last counter emitted.
    emitted: Option<u64>,
    stats: AcquireStats,
}

impl Assembler {
    /// An assembler for the sensors of `map`, sampled at `sample_rate_hz` (the DAQ's rate, Hz): the
    /// rate spaces the sample times of successive counters.
    pub fn new(map: ChannelMap, sample_rate_hz: f64) -> Self {
        Self {
            map,
            sample_rate_hz,
            last: None,
            anchor: None,
            pending: None,
            emitted: None,
            stats: AcquireStats::default(),
        }
    }

    /// The channel map the assembler resolves frames with.
    pub fn map(&self) -> &ChannelMap {
        &self.map
    }

    /// The counters so far.
    pub fn stats(&self) -> AcquireStats {
        self.stats
    }

    /// The first sample's counter and its time on the run time base, once a sample has arrived.
    pub fn anchor(&self) -> Option<(u64, f64)> {
        self.anchor
    }

    /// Takes one decoded DAQ frame received at `rx_t_s`; returns the samples it completes, in
    /// order: the previous counter's, if this frame starts a new one, and this one's, if it is
    /// now complete.
    pub fn push(&mut self, frame: &DaqSample, rx_t_s: f64) -> Emitted {
        let mut emitted = [None, None];
        self.push_into(frame, rx_t_s, &mut emitted);
        emitted.into_iter().flatten()
    }

    fn push_into(&mut self, frame: &DaqSample, rx_t_s: f64, out: &mut [Option<Acquired>; 2]) {
        let Some(counter) = self.unwrap(frame.sample_counter) else {
            self.stats.late_frames += 1;
            return;
        };
        if self.emitted.is_some_and(|e| counter <= e) {
            self.stats.late_frames += 1;
            return;
        }
        match self.pending {
            Some(p) if p.counter == counter => {}
            Some(p) if p.counter > counter => {
                self.stats.late_frames += 1;
                return;
            }
            Some(_) => {
                out[0] = self.take_pending();
            }
            None => {}
        }
        let p = self.pending.get_or_insert(Pending {
            counter,
            frames_seen: 0,
            rx_t_s,
            values: PerSensor::default(),
            received: PerSensor::default(),
        });
        let bit = 1u32 << frame.frame.min(31);
        if p.frames_seen & bit != 0 {
            self.stats.late_frames += 1;
            return;
        }
        p.frames_seen |= bit;
        for slot in self.map.slots() {
            if slot.frame != frame.frame {
                continue;
            }
            if let Some(r) = frame
                .readings
                .iter()
                .find(|r| r.channel == slot.daq_channel)
            {
                p.received[slot.role] = true;
                p.values[slot.role] = r.value.map(|v| v * slot.to_si);
            }
        }
        if p.frames_seen & self.map.needed_frames() == self.map.needed_frames() {
            out[1] = self.take_pending();
        }
    }

    /// Emits a sample still waiting for frames (at the end of the run, or when its frames are
    /// overdue).
    pub fn flush(&mut self) -> Option<Acquired> {
        self.take_pending()
    }

    /// The unwrapped counter, or `None` for one behind the last seen (a late frame).
    fn unwrap(&mut self, raw: u32) -> Option<u64> {
        let modulus = self.map.counter_modulus();
        let raw64 = u64::from(raw) % modulus;
        let unwrapped = match self.last {
            None => raw64,
            Some((last_raw, last)) => {
                let delta = (raw64 + modulus - u64::from(last_raw) % modulus) % modulus;
                if delta > modulus / 2 {
                    // Behind the last counter: nearer backwards than forwards.
                    return Some(last - (modulus - delta)).filter(|_| last >= modulus - delta);
                }
                last + delta
            }
        };
        self.last = Some((raw, unwrapped));
        Some(unwrapped)
    }

    fn take_pending(&mut self) -> Option<Acquired> {
        let p = self.pending.take()?;
        let (n0, t_a) = *self.anchor.get_or_insert((p.counter, p.rx_t_s));
        if let Some(e) = self.emitted {
            let missing = p.counter - e - 1;
            if missing > 0 {
                self.stats.gaps += 1;
                self.stats.gap_samples += missing;
            }
        }
        self.emitted = Some(p.counter);
        let complete = p.frames_seen & self.map.needed_frames() == self.map.needed_frames();
        self.stats.samples += 1;
        if !complete {
            self.stats.partial_samples += 1;
        }
        Some(Acquired {
            sample: SensorSample {
                counter: p.counter,
                t_s: t_a + (p.counter - n0) as f64 / self.sample_rate_hz,
                values: p.values,
            },
            rx_t_s: p.rx_t_s,
            received: p.received,
            complete,
        })
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use rig_core::config::Rig;
    use rig_core::protocol::Reading;

    use super::*;

    fn assembler() -> (Assembler, Rig) {
        let rig = Rig::load(Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let map = ChannelMap::new(&rig.config, &rig.protocol).unwrap();
        (Assembler::new(map, 1000.0), rig)
    }

    /// DAQ frame `frame` of sample `counter`, every channel reading `value` (DBC unit).
    fn frame(rig: &Rig, frame: usize, counter: u32, value: Option<f64>) -> DaqSample {
        DaqSample {
            frame,
            sample_counter: counter,
            readings: rig.protocol.daq_frames()[frame]
                .channels
                .iter()
                .map(|&channel| Reading { channel, value })
                .collect(),
        }
    }

    #[test]
    fn frames_of_one_counter_make_one_sample_in_si_units_on_the_daq_time_base() {
        let (mut a, rig) = assembler();
        let mut out = Vec::new();
        // Received late and jittery: the sample times do not care.
        out.extend(a.push(&frame(&rig, 0, 100, Some(12.5)), 0.2503));
        assert!(out.is_empty());
        out.extend(a.push(&frame(&rig, 1, 100, Some(12.5)), 0.2504));
        out.extend(a.push(&frame(&rig, 0, 101, Some(1.0)), 0.2519));
        out.extend(a.push(&frame(&rig, 1, 101, Some(1.0)), 0.2519));
        assert_eq!(out.len(), 2);
        let a0 = out[0];
        let s = a0.sample;
        assert!(a0.complete);
        assert_eq!(s.counter, 100);
        assert_eq!(s.t_s, 0.2503);
        assert_eq!(out[1].sample.t_s, 0.2503 + 0.001);
        // Displacements in mm become m; the acceleration is already m/s^2.
        assert_eq!(s.values[SensorRole::SprungDisplacement], Some(0.0125));
        assert_eq!(s.values[SensorRole::BodyAcceleration], Some(12.5));
        assert_eq!(a.stats().gap_samples, 0);
    }

    #[test]
    fn gaps_partial_samples_and_late_frames_are_counted() {
        let (mut a, rig) = assembler();
        let mut out = Vec::new();
        for (f, c) in [
            (0, 10),
            (1, 10),
            (0, 11),
            (0, 15),
            (1, 15),
            (1, 11),
            (0, 16),
            (1, 16),
        ] {
            out.extend(a.push(&frame(&rig, f, c, Some(1.0)), 0.0));
        }
        // 10 complete; 11 partial (its second frame came after 15 had started: late, dropped);
        // 12..14 missing; 15, 16 complete.
        let counters: Vec<u64> = out.iter().map(|s| s.sample.counter).collect();
        assert_eq!(counters, [10, 11, 15, 16]);
        assert!(!out[1].complete);
        let deflection = SensorRole::SuspensionDeflection;
        assert_eq!(out[1].sample.values[deflection], None);
        assert!(!out[1].received[deflection] && out[1].received[SensorRole::SprungDisplacement]);
        assert!(!out[1].flagged_invalid(deflection));
        let st = a.stats();
        assert_eq!(
            (st.gaps, st.gap_samples, st.partial_samples, st.late_frames),
            (1, 3, 1, 1)
        );
    }

    #[test]
    fn the_counter_unwraps_past_its_24_bits() {
        let (mut a, rig) = assembler();
        let mut out = Vec::new();
        let top = (1u32 << 24) - 2;
        for c in [top, top + 1, 0, 1] {
            out.extend(a.push(&frame(&rig, 0, c, Some(1.0)), 0.0));
            out.extend(a.push(&frame(&rig, 1, c, Some(1.0)), 0.0));
        }
        let counters: Vec<u64> = out.iter().map(|s| s.sample.counter).collect();
        let top = u64::from(top);
        assert_eq!(counters, [top, top + 1, top + 2, top + 3]);
        assert_eq!(a.stats().gap_samples, 0);
    }

    #[test]
    fn an_invalid_reading_is_absent_and_flagged() {
        let (mut a, rig) = assembler();
        let mut out = Vec::new();
        out.extend(a.push(&frame(&rig, 0, 1, None), 0.0));
        out.extend(a.push(&frame(&rig, 1, 1, Some(2.0)), 0.0));
        let a0 = out[0];
        assert!(a0.complete);
        let sprung = SensorRole::SprungDisplacement;
        assert_eq!(
            (a0.sample.values[sprung], a0.received[sprung]),
            (None, true)
        );
        assert!(a0.flagged_invalid(sprung));
        assert_eq!(
            a0.sample.values[SensorRole::SuspensionDeflection],
            Some(0.002)
        );
    }
}
