//! What the emulated bench did, returned by `BenchHandle::shutdown`: commands accepted and refused
//! (and why), faults raised, frames sent and withheld, and any model failure.

use serde::Serialize;

/// The actuator controller's command-frame counts.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct CommandCounts {
    /// Valid command frames (checksum right, alive counter advanced).
    pub accepted: u64,
    /// Refused: checksum wrong.
    pub refused_checksum: u64,
    /// Refused: not decodable on the command identifier (length, value table).
    pub refused_malformed: u64,
    /// Refused: alive counter repeated.
    pub refused_stale_alive: u64,
    /// Not heard at all, while a watchdog-trip fault was injected.
    pub unheard: u64,
    /// `EStop` frames received.
    pub estops: u64,
    /// Latched faults acknowledged by a FaultReset edge with Enable = 0.
    pub resets: u64,
    /// FaultReset edges ignored because Enable was 1.
    pub resets_refused: u64,
}

/// One latched actuator fault.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultRecord {
    /// s since the bench started.
    pub t_s: f64,
    /// The DBC name of the fault code (`CommandWatchdog`, ...).
    pub code: String,
    /// What raised it, in words.
    pub detail: String,
}

/// Frames per kind, and the ones injected faults withheld.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct FrameCounts {
    /// Frames put on the bus (all kinds).
    pub sent: u64,
    /// `DaqSample*` frames sent.
    pub daq_samples: u64,
    /// `DaqStatus` frames sent.
    pub daq_status: u64,
    /// `DaqOilTemperature` frames sent (none when the rig config has no oil sensor).
    pub oil_temperature: u64,
    /// `ActuatorStatus` frames sent.
    pub actuator_status: u64,
    /// Heartbeat frames sent (both nodes).
    pub heartbeats: u64,
    /// Withheld by an injected frame loss.
    pub lost_by_fault: u64,
    /// Withheld by an injected silent node.
    pub silenced: u64,
    /// The bus refused the send (counted in `DaqStatus.DroppedSamples` for sample frames).
    pub send_errors: u64,
    /// Frames from other nodes that are not for the bench (sensor frames of another DAQ, rigd's
    /// heartbeat, unknown identifiers).
    pub ignored_rx: u64,
}

/// The bench's account of a session.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct BenchReport {
    /// Bench time at shutdown, s.
    pub elapsed_s: f64,
    /// DAQ samples taken (whether or not sent).
    pub samples: u64,
    /// The actuator's command-frame counts.
    pub commands: CommandCounts,
    /// Every fault the actuator latched, in order.
    pub faults: Vec<FaultRecord>,
    /// Frames sent and withheld.
    pub frames: FrameCounts,
    /// Why the model stopped, if it did (the bench then reports a DAQ fault and an `Internal`
    /// actuator fault, and holds its last state).
    pub model_error: Option<String>,
    /// The bus failed for good (interface down or gone) and the bench stopped there.
    pub bus_error: Option<String>,
    /// The input trace (`sim-rig run --trace`) could not be written completely.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trace_error: Option<String>,
    /// The oil's and the gas's temperatures when the session ended (thermal model only): what a
    /// campaign's bench carries to its next session ([`WarmStrut`](super::WarmStrut)). Not in
    /// the JSON report, which stays as it was.
    #[serde(skip)]
    pub end_temperatures: Option<crate::model::Temperatures>,
}
