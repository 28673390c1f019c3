//! The rig's typed messages: `EStop`, `ActuatorCmd`, `ActuatorStatus`, the `DaqSample*` frames,
//! `DaqStatus`, `DaqOilTemperature` (optional: a DBC without it loads) and the heartbeats, as plain types; their layout in the DBC ([`layout`]), their
//! encode ([`encode`]) and the typed [`Protocol::decode`] ([`decode`]).
//!
//! Only names are fixed in code (message, signal and value-table names); identifiers, bit layouts,
//! scalings and raw enum values come from the DBC and are resolved once, at load, by
//! `layout::RigLayout::resolve`, which fails with a clear error when the DBC lacks something. DBC
//! conventions the code relies on:
//! - DAQ sample frames are the messages named `DaqSample*`; each has a `SampleCounter` and, for
//!   every sensor channel `X` it carries, a 1-bit `XValid` (0: the DAQ saw open wire or NaN).
//! - Heartbeats are the standard-id messages 0x701 to 0x77F (`0x700 + node`) with a `NodeState`.
//! - `ActuatorCmd` and `ActuatorStatus` carry an `AliveCounter` and a byte-aligned `Checksum`
//!   (see `integrity`); positions are in mm.

use std::fmt::Debug;

#[cfg(doc)]
use super::codec::Protocol;

mod decode;
mod encode;
mod layout;

pub(crate) use layout::RigLayout;

/// A DBC value table as a Rust enum: each variant has the name the DBC's `VAL_` gives it.
pub trait DbcEnum: Copy + Eq + Debug + 'static {
    /// Every variant and its DBC name.
    const NAMES: &'static [(Self, &'static str)];

    /// The DBC name of this variant.
    fn dbc_name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(v, _)| *v == self)
            .map_or("?", |(_, n)| n)
    }
}

/// A value table's enum; each variant's DBC name is the variant's own name.
macro_rules! dbc_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name { $($(#[$vmeta])* $variant),+ }
        impl DbcEnum for $name {
            const NAMES: &'static [(Self, &'static str)] =
                &[$((Self::$variant, stringify!($variant))),+];
        }
    };
}

dbc_enum!(
    /// Why an emergency stop was sent (`EStop.Reason`).
    EStopReason {
        /// No reason given.
        Unspecified,
        /// The operator asked for it.
        Operator,
        /// A limit detector on a sensor tripped.
        LimitDetector,
        /// A sensor failed: invalid, out of range, frozen, timed out, samples lost, or the DAQ faulted.
        SensorFault,
        /// The actuator reported a fault or exceeded its following error.
        ActuatorFault,
        /// A node's heartbeat or the actuator's status went missing, the bus went off or degraded, or a
        /// send failed.
        CommunicationLoss,
        /// A software failure in the sender.
        Software,
    }
);

dbc_enum!(
    /// What the actuator does with the setpoint (`ActuatorCmd.Mode`).
    ActuatorMode {
        /// Follow the position setpoint.
        Position,
        /// Hold the present position, ignoring the setpoint.
        Hold,
        /// Move to the home position on its own.
        Home,
    }
);

dbc_enum!(
    /// The actuator controller's state (`ActuatorStatus.State`).
    ActuatorState {
        /// Hydraulics off, position loop open.
        Disabled,
        /// Hydraulics on, position loop closed.
        Enabled,
        /// A fault is latched (see [`FaultCode`]); the actuator holds its safe state until a fault reset.
        Fault,
    }
);

dbc_enum!(
    /// The actuator's latched fault (`ActuatorStatus.FaultCode`).
    FaultCode {
        /// No fault.
        None,
        /// No valid command arrived within the watchdog time.
        CommandWatchdog,
        /// A command frame's checksum was wrong.
        BadChecksum,
        /// A command frame's alive counter did not advance.
        StaleAliveCounter,
        /// A setpoint or the rod left the travel range.
        StrokeLimit,
        /// The commanded motion exceeded the velocity limit.
        VelocityLimit,
        /// The rod was too far from the setpoint (or, at enable, the setpoint too far from the rod).
        FollowingError,
        /// Hydraulic supply pressure lost.
        HydraulicPressure,
        /// An `EStop` frame was received.
        EStop,
        /// The controller's own failure.
        Internal,
    }
);

dbc_enum!(
    /// The DAQ's acquisition state (`DaqStatus.DaqState`).
    DaqState {
        /// Powered, not sampling.
        Idle,
        /// Sampling and sending sample frames at the sample rate.
        Sampling,
        /// A fault stopped the acquisition.
        Fault,
    }
);

dbc_enum!(
    /// CANopen NMT state in a heartbeat (`NodeState`).
    NodeState {
        /// The node has just started (raw value 0).
        BootUp,
        /// NMT stopped: the node sends only its heartbeat (raw value 4).
        Stopped,
        /// NMT operational: the node does its work (raw value 5).
        Operational,
        /// NMT pre-operational: configured but not yet working (raw value 127).
        PreOperational,
    }
);

/// Emergency stop: the actuator drops to its safe state on receipt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EStop {
    /// Why the stop was sent.
    pub reason: EStopReason,
    /// Node id of the sender.
    pub source_node: u8,
}

/// Command to the actuator, sent at the control rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorCmd {
    /// Position the rod is to follow, in mm, 0 at mid-stroke; the DBC allows -300 to 300 at 1 um
    /// resolution, the rig config's `travel_mm` less.
    pub position_setpoint_mm: f64,
    /// True: hydraulics enabled and position loop closed; false: disabled.
    pub enable: bool,
    /// A rising edge acknowledges a latched fault.
    pub fault_reset: bool,
    /// What the actuator does with the setpoint.
    pub mode: ActuatorMode,
    /// From [`ActuatorCmd::alive_counter`]'s `next()`.
    pub alive_counter: u8,
}

/// Status from the actuator, sent at the control rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorStatus {
    /// Measured rod position in mm, 0 at mid-stroke, 1 um resolution.
    pub measured_position_mm: f64,
    /// The controller's state.
    pub state: ActuatorState,
    /// The latched fault, [`FaultCode::None`] when none.
    pub fault: FaultCode,
    /// Alive counter of the status frame, 0 to 15, one more (mod 16) on every frame.
    pub alive_counter: u8,
}

/// One sensor channel's value in a DAQ sample frame, in the channel's DBC unit
/// ([`DaqChannel::unit`]); `None` when the DAQ marked it invalid (open wire, over-range, NaN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Index in [`Protocol::daq_channels`].
    pub channel: usize,
    /// The value in the channel's DBC unit, `None` when the frame's `XValid` bit is 0.
    pub value: Option<f64>,
}

/// One DAQ sample frame: the readings of the channels it carries, with the sample counter shared
/// by all frames of the same sample.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqSample {
    /// Index in [`Protocol::daq_frames`].
    pub frame: usize,
    /// Sample index since the DAQ started sampling, the same in every frame of one sample; 24 bits,
    /// wraps at 2^24.
    pub sample_counter: u32,
    /// One reading per channel of the frame, in the frame's channel order when decoded (any
    /// order when encoding).
    pub readings: Vec<Reading>,
}

/// DAQ status, sent at a low rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DaqStatus {
    /// The acquisition state.
    pub state: DaqState,
    /// Samples the DAQ could not send since it started (wraps).
    pub dropped_samples: u16,
}

/// The strut's oil temperature (`DaqOilTemperature`), sent by the DAQ at a low rate (10 Hz on the
/// bench), apart from the 1 kHz sample frames: it has no sample counter, and its time is its
/// receive time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OilTemperature {
    /// The oil temperature in degC (the DBC's unit), `None` when `OilTemperatureValid` is 0 (open
    /// wire, over-range, no sensor fitted).
    pub temperature_c: Option<f64>,
}

/// CANopen-style heartbeat of a node, on identifier `0x700 + node`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heartbeat {
    /// The sender's node id, 1 to 127; the frame's identifier is `0x700 + node`.
    pub node: u8,
    /// The node's CANopen NMT state.
    pub state: NodeState,
}

/// A frame decoded into its typed message.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// An `EStop` frame.
    EStop(EStop),
    /// An `ActuatorCmd` frame (as the actuator sees it).
    ActuatorCmd(ActuatorCmd),
    /// An `ActuatorStatus` frame.
    ActuatorStatus(ActuatorStatus),
    /// One of the `DaqSample*` frames.
    DaqSample(DaqSample),
    /// A `DaqStatus` frame.
    DaqStatus(DaqStatus),
    /// A `DaqOilTemperature` frame.
    OilTemperature(OilTemperature),
    /// A heartbeat of any node.
    Heartbeat(Heartbeat),
}

/// What a DBC message is to the rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    /// The `EStop` message.
    EStop,
    /// The `ActuatorCmd` message.
    ActuatorCmd,
    /// The `ActuatorStatus` message.
    ActuatorStatus,
    /// A DAQ sample frame: index in [`Protocol::daq_frames`].
    DaqSample {
        /// Index in [`Protocol::daq_frames`].
        frame: usize,
    },
    /// The `DaqStatus` message.
    DaqStatus,
    /// The `DaqOilTemperature` message.
    OilTemperature,
    /// A heartbeat message, on identifier `0x700 + node`.
    Heartbeat {
        /// The sending node's id.
        node: u8,
    },
    /// A message rigd has no typed form for (decode it with [`Protocol::decode_signals`]).
    Other,
}

/// A sensor channel carried by a DAQ sample frame.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqChannel {
    /// The DAQ sample message and the value signal, as named in the DBC.
    pub message: String,
    /// The value signal's name in the DBC (`SprungDisplacement`); its validity bit is `<signal>Valid`.
    pub signal: String,
    /// The value's unit in the DBC.
    pub unit: String,
    /// Index in [`Protocol::daq_frames`].
    pub frame: usize,
    /// Smallest and largest value the signal can carry.
    pub range: (f64, f64),
}

/// A DAQ sample frame and the channels it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqFrame {
    /// The message's name in the DBC (`DaqSampleA`).
    pub message: String,
    /// Indices in [`Protocol::daq_channels`], in the DBC's order.
    pub channels: Vec<usize>,
}
