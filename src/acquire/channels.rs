//! The sensor channel map: for each of the bench's four sensor roles, the DAQ channel (DBC
//! message and signal) the rig config names, the DAQ frame that carries it, and the factor that
//! takes its DBC unit to SI.

use rig_core::config::{RigConfig, SensorRole};
use rig_core::protocol::Protocol;

/// Why the sensors of a rig config cannot be acquired with this DBC.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AcquireError {
    /// A sensor's message and signal are not a DAQ sample channel of the DBC.
    #[error(
        "sensor {sensor}: {message}.{signal} is not a DAQ sample channel of {dbc} \
         (check the sensor's message and signal against the DBC)"
    )]
    UnknownChannel {
        /// The sensor's name in the rig config.
        sensor: String,
        /// The DBC message the rig config names.
        message: String,
        /// The DBC signal the rig config names.
        signal: String,
        /// The DBC file.
        dbc: String,
    },
    /// A sensor channel's DBC unit is not one its role reports in (`rig_core::units`).
    #[error("sensor {sensor}: unit \"{unit}\" is not one it can report in (known: {known})")]
    UnknownUnit {
        /// The sensor's name in the rig config.
        sensor: String,
        /// The DBC unit.
        unit: String,
        /// The units a sensor of its role reports in.
        known: String,
    },
    /// No sensor of the rig config has this role: a run needs all four.
    #[error("no sensor has role {role}: the run needs all four bench sensors")]
    MissingRole {
        /// The role's name (`body-acceleration`).
        role: &'static str,
    },
    /// The DAQ message has no `SampleCounter` signal, so samples cannot be joined or unwrapped.
    #[error("DBC {dbc}: DAQ message {message} has no SampleCounter signal")]
    NoCounter {
        /// The DBC file.
        dbc: String,
        /// The DAQ message (that of the first sensor's frame).
        message: String,
    },
}

/// One sensor as acquired.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSlot {
    /// The sensor's name in the rig config (`sprung_displacement`).
    pub name: String,
    /// The sensor's role on the bench, by which samples index it.
    pub role: SensorRole,
    /// Index in the rig config's `sensors`.
    pub sensor: usize,
    /// Index in [`Protocol::daq_channels`].
    pub daq_channel: usize,
    /// Index in [`Protocol::daq_frames`].
    pub frame: usize,
    /// DBC unit to SI.
    pub to_si: f64,
    /// The DBC unit (that of the config's ranges and thresholds).
    pub unit: String,
}

/// The four bench sensors, indexed by `SensorRole::index`, and the DAQ frames that carry them.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelMap {
    slots: [ChannelSlot; 4],
    /// Bit `f` set when DAQ frame `f` carries at least one configured sensor.
    needed_frames: u32,
    /// Modulus of the DAQ's sample counter (2^bits of `SampleCounter`).
    counter_modulus: u64,
}

impl ChannelMap {
    /// Resolves every sensor of `rig` in `protocol`.
    pub fn new(rig: &RigConfig, protocol: &Protocol) -> Result<Self, AcquireError> {
        let mut slots: [Option<ChannelSlot>; 4] = Default::default();
        for (i, s) in rig.sensors.iter().enumerate() {
            let daq_channel = protocol.daq_channel(&s.message, &s.signal).ok_or_else(|| {
                AcquireError::UnknownChannel {
                    sensor: s.name.clone(),
                    message: s.message.clone(),
                    signal: s.signal.clone(),
                    dbc: protocol.file().to_string(),
                }
            })?;
            let c = &protocol.daq_channels()[daq_channel];
            let to_si = rig_core::units::sensor_unit(s.role, &c.unit)
                .ok_or_else(|| AcquireError::UnknownUnit {
                    sensor: s.name.clone(),
                    unit: c.unit.clone(),
                    known: rig_core::units::known_units(s.role),
                })?
                .to_si;
            slots[s.role.index()] = Some(ChannelSlot {
                name: s.name.clone(),
                role: s.role,
                sensor: i,
                daq_channel,
                frame: c.frame,
                to_si,
                unit: c.unit.clone(),
            });
        }
        let mut resolved = Vec::with_capacity(4);
        for (slot, role) in slots.into_iter().zip(SensorRole::ALL) {
            resolved.push(slot.ok_or(AcquireError::MissingRole {
                role: role.as_str(),
            })?);
        }
        let needed_frames = resolved.iter().fold(0u32, |m, s| m | (1 << s.frame));
        let first_frame = &protocol.daq_frames()[resolved[0].frame].message;
        let bits = protocol
            .message(first_frame)
            .and_then(|m| m.signal("SampleCounter"))
            .map(|s| s.size_bits)
            .ok_or_else(|| AcquireError::NoCounter {
                dbc: protocol.file().to_string(),
                message: first_frame.clone(),
            })?;
        let slots: [ChannelSlot; 4] = resolved
            .try_into()
            .unwrap_or_else(|_| unreachable!("four roles resolved"));
        Ok(Self {
            slots,
            needed_frames,
            counter_modulus: 1u64 << bits.min(63),
        })
    }

    /// The sensors in [`SensorRole::ALL`] order.
    pub fn slots(&self) -> &[ChannelSlot; 4] {
        &self.slots
    }

    /// The sensor with this role.
    pub fn slot(&self, role: SensorRole) -> &ChannelSlot {
        &self.slots[role.index()]
    }

    /// Bit mask of the DAQ frames a complete sample needs.
    pub fn needed_frames(&self) -> u32 {
        self.needed_frames
    }

    /// Modulus of the DAQ's sample counter: 2^bits of the DBC's `SampleCounter` (2^24 on the rig's
    /// DBC).
    pub fn counter_modulus(&self) -> u64 {
        self.counter_modulus
    }
}
