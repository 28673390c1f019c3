//! The rig's typed messages: `EStop`, `ActuatorCmd`, `ActuatorStatus`, the `DaqSample*` frames,
//! `DaqStatus` and the heartbeats, as plain types; their layout in the DBC ([`layout`]), their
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

macro_rules! dbc_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $dbc:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name { $($(#[$vmeta])* $variant),+ }
        impl DbcEnum for $name {
            const NAMES: &'static [(Self, &'static str)] = &[$((Self::$variant, $dbc)),+];
        }
    };
}

dbc_enum!(
    /// Why an emergency stop was sent (`EStop.Reason`).
    EStopReason {
        Unspecified = "Unspecified",
        Operator = "Operator",
        LimitDetector = "LimitDetector",
        SensorFault = "SensorFault",
        ActuatorFault = "ActuatorFault",
        CommunicationLoss = "CommunicationLoss",
        Software = "Software",
    }
);

dbc_enum!(
    /// What the actuator does with the setpoint (`ActuatorCmd.Mode`).
    ActuatorMode {
        /// Follow the position setpoint.
        Position = "Position",
        /// Hold the present position, ignoring the setpoint.
        Hold = "Hold",
        /// Move to the home position on its own.
        Home = "Home",
    }
);

dbc_enum!(
    /// The actuator controller's state (`ActuatorStatus.State`).
    ActuatorState {
        Disabled = "Disabled",
        Enabled = "Enabled",
        Fault = "Fault",
    }
);

dbc_enum!(
    /// The actuator's latched fault (`ActuatorStatus.FaultCode`).
    FaultCode {
        None = "None",
        CommandWatchdog = "CommandWatchdog",
        BadChecksum = "BadChecksum",
        StaleAliveCounter = "StaleAliveCounter",
        StrokeLimit = "StrokeLimit",
        VelocityLimit = "VelocityLimit",
        FollowingError = "FollowingError",
        HydraulicPressure = "HydraulicPressure",
        EStop = "EStop",
        Internal = "Internal",
    }
);

dbc_enum!(
    /// The DAQ's acquisition state (`DaqStatus.DaqState`).
    DaqState {
        Idle = "Idle",
        Sampling = "Sampling",
        Fault = "Fault",
    }
);

dbc_enum!(
    /// CANopen NMT state in a heartbeat (`NodeState`).
    NodeState {
        BootUp = "BootUp",
        Stopped = "Stopped",
        Operational = "Operational",
        PreOperational = "PreOperational",
    }
);

/// Emergency stop: the actuator drops to its safe state on receipt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EStop {
    pub reason: EStopReason,
    /// Node id of the sender.
    pub source_node: u8,
}

/// Command to the actuator, sent at the control rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorCmd {
    pub position_setpoint_mm: f64,
    pub enable: bool,
    /// A rising edge acknowledges a latched fault.
    pub fault_reset: bool,
    pub mode: ActuatorMode,
    /// From [`ActuatorCmd::alive_counter`]'s `next()`.
    pub alive_counter: u8,
}

/// Status from the actuator, sent at the control rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorStatus {
    pub measured_position_mm: f64,
    pub state: ActuatorState,
    pub fault: FaultCode,
    pub alive_counter: u8,
}

/// One sensor channel's value in a DAQ sample frame, in the channel's DBC unit
/// ([`DaqChannel::unit`]); `None` when the DAQ marked it invalid (open wire, over-range, NaN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Index in [`Protocol::daq_channels`].
    pub channel: usize,
    pub value: Option<f64>,
}

/// One DAQ sample frame: the readings of the channels it carries, with the sample counter shared
/// by all frames of the same sample.
#[derive(Debug, Clone, PartialEq)]
pub struct DaqSample {
    /// Index in [`Protocol::daq_frames`].
    pub frame: usize,
    pub sample_counter: u32,
    /// One reading per channel of the frame, in the frame's channel order when decoded (any
    /// order when encoding).
    pub readings: Vec<Reading>,
}

/// DAQ status, sent at a low rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DaqStatus {
    pub state: DaqState,
    /// Samples the DAQ could not send since it started (wraps).
    pub dropped_samples: u16,
}

/// CANopen-style heartbeat of a node, on identifier `0x700 + node`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heartbeat {
    pub node: u8,
    pub state: NodeState,
}

/// A frame decoded into its typed message.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    EStop(EStop),
    ActuatorCmd(ActuatorCmd),
    ActuatorStatus(ActuatorStatus),
    DaqSample(DaqSample),
    DaqStatus(DaqStatus),
    Heartbeat(Heartbeat),
}

/// What a DBC message is to the rig.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageKind {
    EStop,
    ActuatorCmd,
    ActuatorStatus,
    /// A DAQ sample frame: index in [`Protocol::daq_frames`].
    DaqSample {
        frame: usize,
    },
    DaqStatus,
    Heartbeat {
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
    pub message: String,
    /// Indices in [`Protocol::daq_channels`], in the DBC's order.
    pub channels: Vec<usize>,
}
