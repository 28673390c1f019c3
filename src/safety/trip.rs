//! A trip: one safety check that fired, latched with when, on which channel, the value seen and
//! the threshold crossed, and the action it calls for. Values are in SI units (m, m/s^2, s);
//! the text gives them in the sensor's own unit as well.

use rig_core::config::Action;
use serde::{Deserialize, Serialize};

/// Which check fired.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TripKind {
    /// A limit detector of the rig config.
    Limit,
    /// The DAQ flagged a reading invalid (open wire, over-range, NaN).
    SensorInvalid,
    /// A reading outside the sensor's plausible range: a broken or misplaced sensor.
    SensorOutOfRange,
    /// A reading that stays bit-identical while the actuator moves.
    SensorFrozen,
    /// No valid reading for longer than the sensor timeout.
    SensorTimeout,
    /// Too many samples missing (counter gaps, partial samples) in the last second.
    SampleLoss,
    /// The DAQ reports its own fault.
    DaqFault,
    /// The actuator reports a fault.
    ActuatorFault,
    /// No valid actuator status for longer than the status timeout.
    ActuatorStatusMissing,
    /// Setpoint and measured position apart by more than the limit.
    FollowingError,
    /// A node's heartbeat stopped.
    HeartbeatMissing,
    /// The CAN controller went bus-off.
    BusOff,
    /// Error frames say frames may be lost or late (error-passive, protocol errors...).
    BusDegraded,
    /// A frame could not be sent.
    SendFailed,
    /// The tire deflection left the tire spring unloaded: the tire would leave the ground
    /// (judged against the variant's static tire load; a warning, the run goes on).
    TireLiftOff,
    /// The operator (or the campaign) asked for a stop.
    Operator,
}

impl TripKind {
    /// The kind's snake_case name, as serialised (`sensor_timeout`).
    pub fn as_str(self) -> &'static str {
        match self {
            TripKind::Limit => "limit",
            TripKind::SensorInvalid => "sensor_invalid",
            TripKind::SensorOutOfRange => "sensor_out_of_range",
            TripKind::SensorFrozen => "sensor_frozen",
            TripKind::SensorTimeout => "sensor_timeout",
            TripKind::SampleLoss => "sample_loss",
            TripKind::DaqFault => "daq_fault",
            TripKind::ActuatorFault => "actuator_fault",
            TripKind::ActuatorStatusMissing => "actuator_status_missing",
            TripKind::FollowingError => "following_error",
            TripKind::HeartbeatMissing => "heartbeat_missing",
            TripKind::BusOff => "bus_off",
            TripKind::BusDegraded => "bus_degraded",
            TripKind::SendFailed => "send_failed",
            TripKind::TireLiftOff => "tire_lift_off",
            TripKind::Operator => "operator",
        }
    }
}

/// One latched trip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trip {
    /// When, on the run time base, s.
    pub t_s: f64,
    /// Which check fired.
    pub kind: TripKind,
    /// What it makes the run do (indicate, stop-run, e-stop).
    pub action: Action,
    /// The sensor (config name), node or detector concerned.
    pub channel: Option<String>,
    /// The value seen and the threshold crossed, SI units.
    pub value: Option<f64>,
    /// The threshold crossed, SI units.
    pub threshold: Option<f64>,
    /// The limit detector's name, for [`TripKind::Limit`].
    pub detector: Option<String>,
    /// One line that says what happened, for the operator.
    pub text: String,
}

impl Trip {
    /// A trip at `t_s` (run time base, s) with no channel, value or detector.
    pub fn new(t_s: f64, kind: TripKind, action: Action, text: impl Into<String>) -> Self {
        Self {
            t_s,
            kind,
            action,
            channel: None,
            value: None,
            threshold: None,
            detector: None,
            text: text.into(),
        }
    }

    /// The trip with its channel set.
    pub fn on_channel(mut self, channel: impl Into<String>) -> Self {
        self.channel = Some(channel.into());
        self
    }

    /// The trip with the value seen and the threshold crossed (SI units).
    pub fn with_value(mut self, value: f64, threshold: Option<f64>) -> Self {
        self.value = Some(value);
        self.threshold = threshold;
        self
    }

    /// The config name of the action (`indicate`, `stop-run`, `e-stop`).
    pub fn action_name(&self) -> &'static str {
        action_name(self.action)
    }
}

/// The config name of `action` (`indicate`, `stop-run`, `e-stop`).
pub fn action_name(action: Action) -> &'static str {
    match action {
        Action::Indicate => "indicate",
        Action::StopRun => "stop-run",
        Action::EStop => "e-stop",
    }
}

/// The most severe action of `trips`, if any.
pub fn worst_action<'a>(trips: impl IntoIterator<Item = &'a Trip>) -> Option<Action> {
    trips.into_iter().map(|t| t.action).max()
}
