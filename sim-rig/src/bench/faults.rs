//! The fault plan: which faults the emulated bench injects, from when and until when, as plain
//! data, and its validation. How each fault shows on the bus is implemented where the frame is
//! made (`daq` for sensor faults, `actuator` for the drive and watchdog faults, `task` for frame
//! loss and silence); this module only says what is planned and what is active at a time.
//!
//! | fault | how it shows on the bus |
//! |---|---|
//! | [`FaultKind::FrameLoss`] | that node's frames silently missing at random: gaps in the DAQ sample counter, in the status alive counter |
//! | [`FaultKind::FrozenSensor`] | the channel repeats the raw value it had at onset while the sample counter advances |
//! | [`FaultKind::NanSensor`] | the channel's validity bit is 0 and its value field raw 0, as the DAQ flags a NaN or open wire |
//! | [`FaultKind::OutOfRange`] | the channel reads a fixed value (valid bit 1) beyond the sensor's plausible range |
//! | [`FaultKind::ActuatorFault`] | `ActuatorStatus.State` Fault with the given code; the rod stops and holds; a reset is refused while the fault lasts |
//! | [`FaultKind::SilentNode`] | no frame at all from that node, heartbeat included; the node keeps working (its transmitter died) |
//! | [`FaultKind::WatchdogTrip`] | the actuator stops hearing commands; if it is enabled, its 20 ms watchdog trips (`CommandWatchdog`) |

use rig_core::config::SensorRole;
use rig_core::protocol::FaultCode;

/// An emulated bench node, as a fault target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Node {
    /// The servo actuator controller (`ActuatorStatus`, its heartbeat).
    Actuator,
    /// The DAQ (`DaqSample*`, `DaqStatus`, its heartbeat).
    Daq,
}

impl Node {
    /// Both emulated nodes.
    pub const ALL: [Node; 2] = [Node::Actuator, Node::Daq];

    /// The name used on the command line and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Node::Actuator => "actuator",
            Node::Daq => "daq",
        }
    }
}

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// Each frame of `node` is lost with this probability (0 to 1).
    FrameLoss {
        /// The node whose frames are lost.
        node: Node,
        /// Probability that one frame is lost, 0 to 1.
        probability: f64,
    },
    /// The sensor's reading stops changing.
    FrozenSensor {
        /// The sensor, by role.
        sensor: SensorRole,
    },
    /// The sensor reads NaN (or open wire): the DAQ marks it invalid.
    NanSensor {
        /// The sensor, by role.
        sensor: SensorRole,
    },
    /// The sensor reads `value`, in its DBC unit (a misplaced or broken sensor). Must be one the
    /// DBC signal can carry; to mean anything it is beyond the rig config's plausible range.
    OutOfRange {
        /// The sensor, by role.
        sensor: SensorRole,
        /// The reading, in the sensor's DBC unit.
        value: f64,
    },
    /// The drive faults with `code` (`HydraulicPressure` for a lost supply, `Internal`, ...).
    ActuatorFault {
        /// The fault code the drive latches.
        code: FaultCode,
    },
    /// The node sends nothing.
    SilentNode {
        /// The node that goes silent.
        node: Node,
    },
    /// The actuator hears no command.
    WatchdogTrip,
}

impl FaultKind {
    /// A short description for logs and reports.
    pub fn describe(&self) -> String {
        use rig_core::protocol::DbcEnum;
        match self {
            FaultKind::FrameLoss { node, probability } => {
                format!("{} frame loss {probability}", node.as_str())
            }
            FaultKind::FrozenSensor { sensor } => format!("{} frozen", sensor.as_str()),
            FaultKind::NanSensor { sensor } => format!("{} NaN", sensor.as_str()),
            FaultKind::OutOfRange { sensor, value } => {
                format!("{} out of range at {value}", sensor.as_str())
            }
            FaultKind::ActuatorFault { code } => format!("actuator fault {}", code.dbc_name()),
            FaultKind::SilentNode { node } => format!("{} silent", node.as_str()),
            FaultKind::WatchdogTrip => "actuator hears no command (watchdog trip)".to_string(),
        }
    }
}

/// One planned fault: `kind` from `at_s` (s since the bench started) until `until_s` (to the end
/// when `None`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// When the fault starts, s since the bench started.
    pub at_s: f64,
    /// When it ends, s since the bench started, after `at_s`; `None`: to the end of the session.
    pub until_s: Option<f64>,
    /// What goes wrong.
    pub kind: FaultKind,
}

impl Fault {
    /// `kind` from `at_s` on, to the end.
    pub fn at(at_s: f64, kind: FaultKind) -> Self {
        Self {
            at_s,
            until_s: None,
            kind,
        }
    }

    /// The same fault, ending at `until_s`.
    pub fn until(self, until_s: f64) -> Self {
        Self {
            until_s: Some(until_s),
            ..self
        }
    }

    /// Whether it is active at `t_s`.
    pub fn active(&self, t_s: f64) -> bool {
        t_s >= self.at_s && self.until_s.is_none_or(|u| t_s < u)
    }
}

/// Every fault the bench injects. Empty by default: a healthy bench.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FaultPlan {
    /// The faults, in any order; they may overlap.
    pub faults: Vec<Fault>,
}

/// Why a fault plan was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("fault {index} ({what}): {reason}")]
pub struct FaultPlanError {
    /// Position in [`FaultPlan::faults`].
    pub index: usize,
    /// The fault, as the command line would write it.
    pub what: String,
    /// Why it is refused.
    pub reason: String,
}

impl FaultPlan {
    /// No faults.
    pub fn none() -> Self {
        Self::default()
    }

    /// This plan with one more fault.
    pub fn with(mut self, fault: Fault) -> Self {
        self.faults.push(fault);
        self
    }

    /// The active faults at `t_s`.
    pub fn active(&self, t_s: f64) -> impl Iterator<Item = &FaultKind> {
        self.faults
            .iter()
            .filter(move |f| f.active(t_s))
            .map(|f| &f.kind)
    }

    /// Checks times and probabilities; values are checked against the DBC when the bench starts.
    pub fn validate(&self) -> Result<(), FaultPlanError> {
        for (index, f) in self.faults.iter().enumerate() {
            let error = |reason: String| FaultPlanError {
                index,
                what: f.kind.describe(),
                reason,
            };
            if !(f.at_s.is_finite() && f.at_s >= 0.0) {
                return Err(error(format!(
                    "start time {} s must be a finite number >= 0",
                    f.at_s
                )));
            }
            if let Some(u) = f.until_s
                && !(u.is_finite() && u > f.at_s)
            {
                return Err(error(format!(
                    "end time {u} s must be finite and after the start time {} s",
                    f.at_s
                )));
            }
            match f.kind {
                FaultKind::FrameLoss { probability, .. } if !(0.0..=1.0).contains(&probability) => {
                    return Err(error(format!(
                        "loss probability {probability} must be between 0 and 1"
                    )));
                }
                FaultKind::OutOfRange { value, .. } if !value.is_finite() => {
                    return Err(error(format!(
                        "value {value} must be finite (use a NaN fault for NaN)"
                    )));
                }
                FaultKind::ActuatorFault {
                    code: FaultCode::None,
                } => {
                    return Err(error(
                        "an actuator fault needs a fault code other than None".to_string(),
                    ));
                }
                _ => {}
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fault_is_active_from_its_start_to_before_its_end() {
        let f = Fault::at(1.0, FaultKind::WatchdogTrip).until(2.0);
        assert!(!f.active(0.999));
        assert!(f.active(1.0));
        assert!(f.active(1.999));
        assert!(!f.active(2.0));
        assert!(Fault::at(1.0, FaultKind::WatchdogTrip).active(1e9));
    }

    #[test]
    fn validation_names_the_fault_and_the_problem() {
        let plan = FaultPlan::none()
            .with(Fault::at(0.0, FaultKind::WatchdogTrip))
            .with(Fault::at(
                1.0,
                FaultKind::FrameLoss {
                    node: Node::Daq,
                    probability: 1.5,
                },
            ));
        let e = plan.validate().unwrap_err();
        assert_eq!(e.index, 1);
        assert!(e.to_string().contains("daq frame loss"), "{e}");
        assert!(e.to_string().contains("between 0 and 1"), "{e}");

        let e = FaultPlan::none()
            .with(Fault::at(2.0, FaultKind::WatchdogTrip).until(1.0))
            .validate()
            .unwrap_err();
        assert!(e.reason.contains("after the start"), "{e}");
        let e = FaultPlan::none()
            .with(Fault::at(f64::NAN, FaultKind::WatchdogTrip))
            .validate()
            .unwrap_err();
        assert!(e.reason.contains("start time"), "{e}");
        let e = FaultPlan::none()
            .with(Fault::at(
                0.0,
                FaultKind::ActuatorFault {
                    code: FaultCode::None,
                },
            ))
            .validate()
            .unwrap_err();
        assert!(e.reason.contains("other than None"), "{e}");
    }
}
