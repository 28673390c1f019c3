//! Preflight: what must hold before the actuator is enabled (as a servo test system refuses to
//! start on an invalid sensor): every node's heartbeat present, the actuator reporting, disabled,
//! not faulted and at home, the DAQ not faulted, every sensor sampled recently, valid and inside
//! its plausible range, and disk space for the recording. Every failing check is reported, not
//! only the first.

use std::collections::HashMap;

use rig_core::config::RigConfig;
use rig_core::protocol::{ActuatorState, ActuatorStatus, DaqState, DbcEnum, FaultCode, NodeState};

use crate::acquire::{Acquired, ChannelMap};

/// How far from home the actuator may be and still count as at home, mm. The position loop of a
/// servo-hydraulic actuator holds well inside this; a bigger offset means it was left elsewhere.
pub const HOME_TOLERANCE_MM: f64 = 1.0;

/// What rigd has seen on the bus when preflight runs.
#[derive(Debug, Clone)]
pub struct PreflightView<'a> {
    /// When preflight runs, s on the run time base.
    pub now_s: f64,
    /// Node id to the time and state of its last heartbeat.
    pub heartbeats: &'a HashMap<u8, (f64, NodeState)>,
    /// The last valid actuator status and when it came.
    pub status: Option<(f64, ActuatorStatus)>,
    /// The DAQ's state from its last status frame, if any came.
    pub daq_state: Option<DaqState>,
    /// The latest sample.
    pub sample: Option<&'a Acquired>,
    /// Free disk space where the recording is written, MB, or why it could not be read.
    pub free_disk_mb: Result<u64, String>,
}

/// One failed preflight check.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PreflightProblem {
    /// `heartbeat`, `actuator`, `daq`, `sensor`, `disk`.
    pub check: String,
    /// What is wrong, for the operator.
    pub detail: String,
}

impl std::fmt::Display for PreflightProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.check, self.detail)
    }
}

fn problem(check: &'static str, detail: String) -> PreflightProblem {
    PreflightProblem {
        check: check.to_string(),
        detail,
    }
}

/// Every failed check; empty when the run may start.
pub fn preflight(
    rig: &RigConfig,
    map: &ChannelMap,
    view: &PreflightView<'_>,
) -> Vec<PreflightProblem> {
    let mut out = Vec::new();
    let t = &rig.timing;
    let heartbeat_timeout_s = f64::from(t.heartbeat_timeout_ms) / 1000.0;
    for (label, node) in [("actuator", rig.nodes.actuator), ("DAQ", rig.nodes.daq)] {
        match view.heartbeats.get(&node) {
            None => out.push(problem(
                "heartbeat",
                format!(
                    "no heartbeat from the {label} (node {node}, id {:#x})",
                    0x700 + u32::from(node)
                ),
            )),
            Some((at, _)) if view.now_s - at > heartbeat_timeout_s => out.push(problem(
                "heartbeat",
                format!(
                    "the {label}'s last heartbeat is {:.0} ms old (timeout {} ms)",
                    (view.now_s - at) * 1000.0,
                    t.heartbeat_timeout_ms
                ),
            )),
            Some((_, state)) if *state != NodeState::Operational => out.push(problem(
                "heartbeat",
                format!("the {label} is {} (not Operational)", state.dbc_name()),
            )),
            Some(_) => {}
        }
    }

    let status_timeout_s = f64::from(rig.actuator.command_watchdog_ms) / 1000.0;
    match view.status {
        None => out.push(problem(
            "actuator",
            "no valid ActuatorStatus received".into(),
        )),
        Some((at, _)) if view.now_s - at > status_timeout_s => out.push(problem(
            "actuator",
            format!(
                "its last status is {:.0} ms old (timeout {} ms)",
                (view.now_s - at) * 1000.0,
                rig.actuator.command_watchdog_ms
            ),
        )),
        Some((_, s)) => {
            if s.state == ActuatorState::Fault || s.fault != FaultCode::None {
                out.push(problem(
                    "actuator",
                    format!(
                        "it is faulted ({}, fault {}): acknowledge the fault at the controller",
                        s.state.dbc_name(),
                        s.fault.dbc_name()
                    ),
                ));
            } else if s.state != ActuatorState::Disabled {
                out.push(problem(
                    "actuator",
                    format!(
                        "it is {} already: another controller may be driving it",
                        s.state.dbc_name()
                    ),
                ));
            }
            let home = rig.actuator.home_position_mm;
            if (s.measured_position_mm - home).abs() > HOME_TOLERANCE_MM {
                out.push(problem(
                    "actuator",
                    format!(
                        "it is at {:.2} mm, not at home ({home} mm +- {HOME_TOLERANCE_MM} mm)",
                        s.measured_position_mm
                    ),
                ));
            }
        }
    }

    if view.daq_state == Some(DaqState::Fault) {
        out.push(problem("daq", "the DAQ reports a fault".into()));
    }

    let sensor_timeout_s = f64::from(t.sensor_timeout_ms) / 1000.0;
    match view.sample {
        None => out.push(problem("sensor", "no DAQ sample received".into())),
        Some(s) if view.now_s - s.rx_t_s > sensor_timeout_s => out.push(problem(
            "sensor",
            format!(
                "the last DAQ sample is {:.0} ms old (timeout {} ms)",
                (view.now_s - s.rx_t_s) * 1000.0,
                t.sensor_timeout_ms
            ),
        )),
        Some(s) => {
            for slot in map.slots() {
                let sensor = &rig.sensors[slot.sensor];
                let r = sensor.plausible_range;
                match s.sample.value(slot.role) {
                    None => out.push(problem(
                        "sensor",
                        format!(
                            "{} is invalid (the DAQ flags it, or its frame is missing)",
                            sensor.name
                        ),
                    )),
                    Some(v) if !r.contains(v / slot.to_si) => out.push(problem(
                        "sensor",
                        format!(
                            "{} reads {:.3} {}, outside its plausible range {} to {} {}",
                            sensor.name,
                            v / slot.to_si,
                            slot.unit,
                            r.min,
                            r.max,
                            slot.unit
                        ),
                    )),
                    Some(_) => {}
                }
            }
        }
    }

    match &view.free_disk_mb {
        Ok(mb) if *mb < rig.preflight.min_free_disk_mb => out.push(problem(
            "disk",
            format!(
                "{mb} MB free where the recording goes, {} MB needed",
                rig.preflight.min_free_disk_mb
            ),
        )),
        Ok(_) => {}
        Err(e) => out.push(problem("disk", e.clone())),
    }
    out
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use rig_core::config::{Rig, SensorRole};
    use rig_core::sample::{PerSensor, SensorSample};

    use super::*;

    fn healthy_sample() -> Acquired {
        Acquired {
            sample: SensorSample {
                counter: 10,
                t_s: 0.35,
                values: PerSensor([Some(0.0); 4]),
            },
            rx_t_s: 0.35,
            received: PerSensor([true; 4]),
            complete: true,
        }
    }

    fn status(state: ActuatorState, fault: FaultCode, at_mm: f64) -> ActuatorStatus {
        ActuatorStatus {
            measured_position_mm: at_mm,
            state,
            fault,
            alive_counter: 0,
        }
    }

    fn checks(view: &PreflightView<'_>) -> Vec<String> {
        let rig = Rig::load(Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let map = ChannelMap::new(&rig.config, &rig.protocol).unwrap();
        preflight(&rig.config, &map, view)
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    #[test]
    fn a_healthy_bench_passes_and_every_problem_is_reported() {
        let op = NodeState::Operational;
        let heartbeats = HashMap::from([(2, (0.3, op)), (3, (0.3, op))]);
        let sample = healthy_sample();
        let ok = PreflightView {
            now_s: 0.35,
            heartbeats: &heartbeats,
            status: Some((0.35, status(ActuatorState::Disabled, FaultCode::None, 0.2))),
            daq_state: Some(DaqState::Sampling),
            sample: Some(&sample),
            free_disk_mb: Ok(10_000),
        };
        assert!(checks(&ok).is_empty(), "{:?}", checks(&ok));

        let stale = HashMap::from([(2, (0.3, op)), (3, (-0.1, op))]);
        let mut bad_sample = sample;
        // 200 mm on the tire spring: implausible.
        bad_sample.sample.values[SensorRole::TireDeflection] = Some(0.2);
        bad_sample.sample.values[SensorRole::BodyAcceleration] = None;
        let bad = PreflightView {
            heartbeats: &stale,
            status: Some((0.35, status(ActuatorState::Fault, FaultCode::EStop, 5.0))),
            sample: Some(&bad_sample),
            free_disk_mb: Ok(100),
            ..ok.clone()
        };
        let found = checks(&bad);
        let expect = [
            "heartbeat: the DAQ's last heartbeat is 450 ms old (timeout 350 ms)",
            "actuator: it is faulted (Fault, fault EStop): acknowledge the fault at the controller",
            "actuator: it is at 5.00 mm, not at home (0 mm +- 1 mm)",
            "sensor: body_acceleration is invalid (the DAQ flags it, or its frame is missing)",
            "sensor: tire_deflection reads 200.000 mm, outside its plausible range -100 to 100 mm",
            "disk: 100 MB free where the recording goes, 1024 MB needed",
        ];
        assert_eq!(found, expect);

        let silent = HashMap::new();
        let none = PreflightView {
            heartbeats: &silent,
            status: None,
            sample: None,
            ..ok
        };
        let found = checks(&none);
        assert_eq!(found.len(), 4, "{found:?}");
        assert!(found[0].contains("no heartbeat from the actuator (node 2, id 0x702)"));
    }
}
