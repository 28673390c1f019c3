//! The emulated DAQ: turns what the model's sensors truly read into the DBC's sample frames, as
//! the bench's acquisition unit does: zeroed at rest, converted to each channel's DBC unit, with
//! seeded Gaussian noise, quantised to the signal's resolution (by the codec's round-to-nearest),
//! flagged invalid when over the signal's range, and with the injected sensor faults applied.
//!
//! Zeroing: the bench's technician zeroes the displacement channels and the accelerometer with
//! the bench at rest and the actuator at home before a run; the emulated DAQ takes that tare from
//! the model's noise-free reading at rest when the bench starts (zero in the model's coordinates,
//! so the tare is a no-op unless the model's rest state changes) and subtracts it from every sample.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rig_core::config::{RigConfig, SensorRole};
use rig_core::protocol::{DaqSample, Protocol, Reading};

use super::faults::{FaultKind, FaultPlan};
use crate::model::SensorTruth;

/// Sensor noise, RMS, before quantisation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SensorNoise {
    /// Displacement sensors 1, 3 and 4, mm.
    pub displacement_mm_rms: f64,
    /// Accelerometer (sensor 2), m/s^2.
    pub acceleration_mps2_rms: f64,
}

impl Default for SensorNoise {
    /// Typical of the bench's sensors: 0.02 mm on a 600 mm displacement transducer (about 3e-5 of
    /// full scale), 0.01 m/s^2 (1 mg) on a +-3 g accelerometer over the 500 Hz band.
    fn default() -> Self {
        Self {
            displacement_mm_rms: 0.02,
            acceleration_mps2_rms: 0.01,
        }
    }
}

impl SensorNoise {
    /// No noise: the frames carry the quantised truth.
    pub const NONE: SensorNoise = SensorNoise {
        displacement_mm_rms: 0.0,
        acceleration_mps2_rms: 0.0,
    };

    fn rms_si(&self, role: SensorRole) -> f64 {
        match role {
            SensorRole::BodyAcceleration => self.acceleration_mps2_rms,
            _ => self.displacement_mm_rms * 1e-3,
        }
    }
}

/// Why the DAQ cannot be set up for this rig and DBC.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DaqSetupError {
    /// A sensor of the rig config names a DAQ channel the DBC does not have.
    #[error("sensor {sensor}: the DBC has no DAQ sample channel {message}.{signal}")]
    NoChannel {
        /// The sensor's name in the rig config.
        sensor: String,
        /// The DBC message named.
        message: String,
        /// The DBC signal named.
        signal: String,
    },
    /// A sensor's DBC unit is not one the emulated DAQ can produce for the sensor's quantity.
    #[error(
        "sensor {sensor}: unit \"{unit}\" of {channel} is not one the emulated DAQ can produce \
         for this sensor (it knows {known})"
    )]
    Unit {
        /// The sensor's name in the rig config.
        sensor: String,
        /// `Message.Signal`.
        channel: String,
        /// The DBC unit.
        unit: String,
        /// The units the DAQ knows for the sensor's quantity.
        known: String,
    },
    /// A sensor-noise setting is negative or not finite.
    #[error("sensor noise {field} = {value} must be a finite number >= 0")]
    Noise {
        /// The [`SensorNoise`] field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// One channel of one DAQ frame.
#[derive(Debug, Clone)]
struct Slot {
    channel: usize,
    /// The sensor wired to it; `None` reads as open wire (invalid).
    role: Option<SensorRole>,
    /// From SI (m, m/s^2) to the channel's unit.
    scale: f64,
    /// What the signal can carry, in the channel's unit.
    range: (f64, f64),
}

/// The DAQ's channel wiring, noise source and fault memory.
#[derive(Debug, Clone)]
pub struct Daq {
    frames: Vec<Vec<Slot>>,
    noise: SensorNoise,
    rng: ChaCha8Rng,
    /// Tare per role (in [`SensorRole::ALL`] order), SI.
    zero_si: [f64; 4],
    /// A frozen channel's value, per role, while a frozen fault is active.
    frozen: [Option<Option<f64>>; 4],
}

fn role_index(role: SensorRole) -> usize {
    SensorRole::ALL
        .iter()
        .position(|r| *r == role)
        .expect("ALL lists every role")
}

fn truth_si(truth: &SensorTruth, role: SensorRole) -> f64 {
    match role {
        SensorRole::SprungDisplacement => truth.sprung_displacement_m,
        SensorRole::BodyAcceleration => truth.body_acceleration_mps2,
        SensorRole::SuspensionDeflection => truth.suspension_deflection_m,
        SensorRole::TireDeflection => truth.tire_deflection_m,
    }
}

impl Daq {
    /// Wires every DAQ sample channel of the DBC to the rig's sensor that names it, and tares at
    /// `rest` (the model's reading at rest, actuator home).
    pub fn new(
        rig: &RigConfig,
        protocol: &Protocol,
        noise: SensorNoise,
        seed: u64,
        rest: &SensorTruth,
    ) -> Result<Self, DaqSetupError> {
        for (field, value) in [
            ("displacement_mm_rms", noise.displacement_mm_rms),
            ("acceleration_mps2_rms", noise.acceleration_mps2_rms),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DaqSetupError::Noise { field, value });
            }
        }
        let mut wired: Vec<Option<(SensorRole, f64)>> = vec![None; protocol.daq_channels().len()];
        for s in &rig.sensors {
            let channel = protocol.daq_channel(&s.message, &s.signal).ok_or_else(|| {
                DaqSetupError::NoChannel {
                    sensor: s.name.clone(),
                    message: s.message.clone(),
                    signal: s.signal.clone(),
                }
            })?;
            let unit = &protocol.daq_channels()[channel].unit;
            let scale = rig_core::units::sensor_unit(s.role, unit)
                .ok_or_else(|| DaqSetupError::Unit {
                    sensor: s.name.clone(),
                    channel: format!("{}.{}", s.message, s.signal),
                    unit: unit.clone(),
                    known: rig_core::units::known_units(s.role),
                })?
                .from_si;
            wired[channel] = Some((s.role, scale));
        }
        let frames = protocol
            .daq_frames()
            .iter()
            .map(|f| {
                f.channels
                    .iter()
                    .map(|&channel| Slot {
                        channel,
                        role: wired[channel].map(|(r, _)| r),
                        scale: wired[channel].map_or(1.0, |(_, s)| s),
                        range: protocol.daq_channels()[channel].range,
                    })
                    .collect()
            })
            .collect();
        let zero_si = SensorRole::ALL.map(|r| truth_si(rest, r));
        Ok(Self {
            frames,
            noise,
            rng: ChaCha8Rng::seed_from_u64(seed),
            zero_si,
            frozen: [None; 4],
        })
    }

    /// The value range the channel read by `role` can carry, in its unit; `None` when no DAQ
    /// channel is wired to that role.
    pub fn channel_range(&self, role: SensorRole) -> Option<(f64, f64)> {
        self.frames
            .iter()
            .flatten()
            .find(|s| s.role == Some(role))
            .map(|s| s.range)
    }

    /// Sample `counter` at `t_s`: one [`DaqSample`] per DBC sample frame. `truth` is `None` when
    /// the model has failed (every channel then reads invalid).
    pub fn sample(
        &mut self,
        counter: u32,
        t_s: f64,
        truth: Option<&SensorTruth>,
        faults: &FaultPlan,
    ) -> Vec<DaqSample> {
        // Draw one noise value per wired channel every sample, faulted or not, so that a fault
        // changes no other sample's noise.
        let mut readings = [None; 4];
        for slot in self.frames.iter().flatten() {
            let Some(role) = slot.role else { continue };
            let z: f64 = StandardNormal.sample(&mut self.rng);
            let i = role_index(role);
            readings[i] = truth.map(|t| {
                let si = truth_si(t, role) - self.zero_si[i] + z * self.noise.rms_si(role);
                si * slot.scale
            });
        }
        self.apply_faults(t_s, faults, &mut readings);
        self.frames
            .iter()
            .enumerate()
            .map(|(frame, slots)| DaqSample {
                frame,
                sample_counter: counter,
                readings: slots
                    .iter()
                    .map(|slot| Reading {
                        channel: slot.channel,
                        value: slot.role.and_then(|r| {
                            let (lo, hi) = slot.range;
                            // Over the signal's range the DAQ flags the channel, as over-range.
                            readings[role_index(r)].filter(|v| (lo..=hi).contains(v))
                        }),
                    })
                    .collect(),
            })
            .collect()
    }

    fn apply_faults(&mut self, t_s: f64, faults: &FaultPlan, readings: &mut [Option<f64>; 4]) {
        let mut frozen_now = [false; 4];
        for kind in faults.active(t_s) {
            match *kind {
                FaultKind::FrozenSensor { sensor } => {
                    let i = role_index(sensor);
                    frozen_now[i] = true;
                    readings[i] = *self.frozen[i].get_or_insert(readings[i]);
                }
                FaultKind::NanSensor { sensor } => readings[role_index(sensor)] = None,
                FaultKind::OutOfRange { sensor, value } => {
                    readings[role_index(sensor)] = Some(value)
                }
                _ => {}
            }
        }
        for (memory, now) in self.frozen.iter_mut().zip(frozen_now) {
            if !now {
                *memory = None;
            }
        }
    }
}
