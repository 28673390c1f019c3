//! The run-time safety monitor: every check that runs while the actuator may move, fed by the
//! run loop with samples, actuator status, heartbeats, error frames and the control tick's time,
//! returning latched [`Trip`]s. Each check trips once per run (per channel or node).
//!
//! Actions, and why:
//! - Limit detectors: the action the rig config gives them.
//! - Tire lift-off (the tire deflection beyond the tire spring's static compression under the
//!   variant's weight, [`lift_off`](mod@rig_core::metrics::lift_off)): indicate, once. The
//!   bench's spring is fastened to the actuator and does not really lift, so the run is still
//!   valid; the warning says a real tire would have left the road, which the run's figures do
//!   not show.
//! - A sensor that is invalid, implausible, frozen or silent: stop-run. The actuator is healthy,
//!   so a controlled ramp home is the safe way out; the run's data is no longer trustworthy.
//! - Too many samples lost in a second: stop-run (the run cannot be evaluated).
//! - Actuator fault, missing status, following error: e-stop. The actuator is not doing what it
//!   is told, so no ramp can be trusted to it.
//! - The oil temperature ([`super::oil`], when the rig config has `[oil_temperature]`): its
//!   detectors' own actions; a blind check (a lost, implausible or silent sensor) indicates.
//! - A missing heartbeat: stop-run. Bus-off or a failed send: e-stop. Error-passive and other
//!   degraded-bus error frames: indicate (the run goes on; frame loss, if any, trips elsewhere).

use std::collections::{HashMap, HashSet, VecDeque};

use rig_core::can::{BusError, ErrorFrame, ErrorSeverity};
use rig_core::config::{Action, RigConfig, SensorRole};
use rig_core::metrics::TireLoad;
use rig_core::protocol::{ActuatorState, ActuatorStatus, DaqState, DaqStatus, DbcEnum, FaultCode};

use super::limits::LimitDetectors;
use super::oil::OilMonitor;
use super::trip::{Trip, TripKind};
use crate::acquire::{AcquireStats, Acquired, ChannelMap, StaleTracker};

/// The monitor's thresholds, from the rig config.
#[derive(Debug, Clone, PartialEq)]
pub struct MonitorSettings {
    /// A sensor is stale after this long without a valid reading, s.
    pub sensor_timeout_s: f64,
    /// The actuator's status is missing after this long without a valid one.
    pub status_timeout_s: f64,
    /// A node's heartbeat is missing after this long without one, s.
    pub heartbeat_timeout_s: f64,
    /// Largest |setpoint - measured position| while following, m; beyond it the bench e-stops.
    pub following_error_limit_m: f64,
    /// Samples lost (gaps and partial samples) in any one second beyond which the run stops.
    pub max_lost_samples_per_s: u64,
    /// A reading that does not change for this long while the setpoint travels
    /// `frozen_travel_m` is frozen.
    pub frozen_travel_m: f64,
    /// How long a reading must stay unchanged while the setpoint travels `frozen_travel_m`
    /// before it counts as frozen, s.
    pub frozen_min_s: f64,
    /// The actuator's node id (its heartbeat is watched).
    pub actuator_node: u8,
    /// The DAQ's node id (its heartbeat is watched).
    pub daq_node: u8,
}

/// One percent of the samples of a second: beyond it the run's RMS figures are not trustworthy.
const MAX_LOST_FRACTION: f64 = 0.01;
/// Every bench sensor responds to 5 mm of actuator travel (the tire spring alone deflects by a
/// share of it): a bit-identical value over that much travel is a frozen sensor, not a quiet one.
const FROZEN_TRAVEL_M: f64 = 0.005;
/// ... once the response has had time to show: the sprung mass lags a fast input by its body
/// mode (about 1.5 Hz), so it has moved by many quantisation steps half a second after a step.
const FROZEN_MIN_S: f64 = 0.5;
/// Times are sums of f64 seconds: a message exactly one timeout old is not missing yet.
const TIME_SLACK_S: f64 = 1e-6;

impl MonitorSettings {
    /// The thresholds the rig config gives (timeouts in ms converted to s, mm to m).
    pub fn from_rig(rig: &RigConfig) -> Self {
        let t = &rig.timing;
        Self {
            sensor_timeout_s: f64::from(t.sensor_timeout_ms) / 1000.0,
            // A status missing for the actuator's own watchdog time means the link is down.
            status_timeout_s: f64::from(rig.actuator.command_watchdog_ms) / 1000.0,
            heartbeat_timeout_s: f64::from(t.heartbeat_timeout_ms) / 1000.0,
            following_error_limit_m: rig.actuator.following_error_limit_mm / 1000.0,
            max_lost_samples_per_s: (t.sample_rate_hz * MAX_LOST_FRACTION).ceil().max(1.0) as u64,
            frozen_travel_m: FROZEN_TRAVEL_M,
            frozen_min_s: FROZEN_MIN_S,
            actuator_node: rig.nodes.actuator,
            daq_node: rig.nodes.daq,
        }
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct Frozen {
    last_bits: Option<u64>,
    /// First setpoint motion since the value last changed.
    moving_since_s: Option<f64>,
    travel_m: f64,
}

/// The run-time checks. Call [`SafetyMonitor::arm`] when preflight has passed; before that,
/// nothing trips.
#[derive(Debug, Clone)]
pub struct SafetyMonitor {
    settings: MonitorSettings,
    detectors: LimitDetectors,
    names: [String; 4],
    units: [(String, f64); 4],
    plausible_si: [(f64, f64); 4],
    armed_at_s: Option<f64>,
    latched: HashSet<(TripKind, Option<String>)>,
    frozen: [Frozen; 4],
    last_setpoint_m: Option<f64>,
    loss: VecDeque<(f64, u64)>,
    last_lost: u64,
    last_status_s: Option<f64>,
    heartbeats: HashMap<u8, f64>,
    following_checked: bool,
    tire: Option<TireLoad>,
    /// The oil-temperature checks; `None` on a bench without the sensor.
    oil: Option<OilMonitor>,
}

impl SafetyMonitor {
    /// The checks for the sensors of `map` with the thresholds and detectors of `rig`; not armed.
    pub fn new(rig: &RigConfig, map: &ChannelMap) -> Self {
        let slots = map.slots();
        let sensor = |i: usize| &rig.sensors[slots[i].sensor];
        Self {
            settings: MonitorSettings::from_rig(rig),
            detectors: LimitDetectors::new(rig, map),
            names: std::array::from_fn(|i| slots[i].name.clone()),
            units: std::array::from_fn(|i| (slots[i].unit.clone(), slots[i].to_si)),
            plausible_si: std::array::from_fn(|i| {
                let r = sensor(i).plausible_range;
                (r.min * slots[i].to_si, r.max * slots[i].to_si)
            }),
            armed_at_s: None,
            latched: HashSet::new(),
            frozen: [Frozen::default(); 4],
            last_setpoint_m: None,
            loss: VecDeque::new(),
            last_lost: 0,
            last_status_s: None,
            heartbeats: HashMap::new(),
            following_checked: false,
            tire: None,
            oil: rig.oil_temperature.as_ref().map(OilMonitor::new),
        }
    }

    /// The same checks, and a warning when the tire deflection says the tire left the ground
    /// under `tire` (the fitted variant's static load, the bench's tire stiffness).
    pub fn with_lift_off(mut self, tire: TireLoad) -> Self {
        self.tire = Some(tire);
        self
    }

    /// The thresholds in use.
    pub fn settings(&self) -> &MonitorSettings {
        &self.settings
    }

    /// Starts the checks at `now_s`; timeouts count from here at the earliest.
    pub fn arm(&mut self, now_s: f64) {
        self.armed_at_s.get_or_insert(now_s);
    }

    /// Whether [`SafetyMonitor::arm`] has been called.
    pub fn is_armed(&self) -> bool {
        self.armed_at_s.is_some()
    }

    /// Whether the following error is checked (only while the actuator is meant to follow).
    pub fn check_following(&mut self, on: bool) {
        self.following_checked = on;
    }

    /// Detector names that have tripped.
    pub fn latched_detectors(&self) -> Vec<String> {
        let oil = self.oil.iter().flat_map(OilMonitor::latched);
        self.detectors
            .latched()
            .chain(oil)
            .map(str::to_string)
            .collect()
    }

    /// Checks an oil-temperature reading received at `t_s` (degC, `None` when flagged invalid);
    /// nothing on a bench without the sensor, or before arming.
    pub fn on_oil_temperature(&mut self, t_s: f64, value_c: Option<f64>, out: &mut Vec<Trip>) {
        if let (Some(oil), Some(_)) = (&mut self.oil, self.armed_at_s) {
            oil.on_reading(t_s, value_c, out);
        }
    }

    fn latch(&mut self, kind: TripKind, channel: Option<&str>) -> bool {
        self.armed_at_s.is_some() && self.latched.insert((kind, channel.map(str::to_string)))
    }

    fn in_unit(&self, i: usize, v: f64) -> String {
        let (unit, to_si) = &self.units[i];
        format!("{:.3} {unit}", v / to_si)
    }

    /// The setpoint commanded at `t_s`, m (for the frozen-sensor check).
    pub fn on_setpoint(&mut self, t_s: f64, setpoint_m: f64) {
        if let Some(last) = self.last_setpoint_m {
            let step = (setpoint_m - last).abs();
            if step > 0.0 {
                for f in &mut self.frozen {
                    f.moving_since_s.get_or_insert(t_s);
                    f.travel_m += step;
                }
            }
        }
        self.last_setpoint_m = Some(setpoint_m);
    }

    /// Checks one sample; `stats` are the assembler's counters after it.
    pub fn on_sample(&mut self, acquired: &Acquired, stats: AcquireStats, out: &mut Vec<Trip>) {
        let sample = &acquired.sample;
        // Losses before arming are counted by the assembler but are not the run's.
        self.check_loss(sample.t_s, stats, out);
        if self.armed_at_s.is_none() {
            return;
        }
        for role in SensorRole::ALL {
            let i = role.index();
            let name = self.names[i].clone();
            match sample.values[role] {
                Some(v) if v.is_finite() => {
                    let (lo, hi) = self.plausible_si[i];
                    if !(lo..=hi).contains(&v) {
                        if self.latch(TripKind::SensorOutOfRange, Some(&name)) {
                            let text = format!(
                                "sensor {name} reads {}, outside its plausible range {} to {}: \
                                 broken or misplaced sensor",
                                self.in_unit(i, v),
                                self.in_unit(i, lo),
                                self.in_unit(i, hi)
                            );
                            let threshold = if v > hi { hi } else { lo };
                            out.push(
                                Trip::new(
                                    sample.t_s,
                                    TripKind::SensorOutOfRange,
                                    Action::StopRun,
                                    text,
                                )
                                .on_channel(name)
                                .with_value(v, Some(threshold)),
                            );
                        }
                        continue;
                    }
                    self.check_frozen(i, v, sample.t_s, out);
                }
                // A missing frame is the loss check's business; a present, invalid reading is
                // the DAQ saying the sensor is broken.
                _ if !acquired.received[role] => {}
                value => {
                    if self.latch(TripKind::SensorInvalid, Some(&name)) {
                        let what = match value {
                            Some(v) => format!("a non-finite value ({v})"),
                            None => "invalid (open wire, over-range or NaN at the DAQ)".into(),
                        };
                        out.push(
                            Trip::new(
                                sample.t_s,
                                TripKind::SensorInvalid,
                                Action::StopRun,
                                format!("sensor {name} reads {what}"),
                            )
                            .on_channel(name),
                        );
                    }
                }
            }
        }
        // Limits only on plausible values: an implausible one is a sensor fault, not motion.
        let mut plausible = *sample;
        for (v, (lo, hi)) in plausible.values.0.iter_mut().zip(self.plausible_si) {
            if v.is_some_and(|x| !(lo..=hi).contains(&x)) {
                *v = None;
            }
        }
        self.detectors.check(&plausible, out);
        self.check_lift_off(&plausible, out);
    }

    fn check_lift_off(&mut self, sample: &rig_core::sample::SensorSample, out: &mut Vec<Trip>) {
        let (Some(tire), Some(v)) = (self.tire, sample.values[SensorRole::TireDeflection]) else {
            return;
        };
        let i = SensorRole::TireDeflection.index();
        let name = self.names[i].clone();
        if !tire.lifted_off(v) || !self.latch(TripKind::TireLiftOff, Some(&name)) {
            return;
        }
        let threshold = tire.static_compression_m();
        let text = format!(
            "the tire leaves the ground: sensor {name} reads {}, beyond the tire spring's static \
             compression {} ({:.0} N static load over {:.0} N/m), so its dynamic load {:.0} N \
             unloads it completely",
            self.in_unit(i, v),
            self.in_unit(i, threshold),
            tire.static_load_n,
            tire.stiffness_n_per_m,
            tire.dynamic_load_n(v)
        );
        out.push(
            Trip::new(sample.t_s, TripKind::TireLiftOff, Action::Indicate, text)
                .on_channel(name)
                .with_value(v, Some(threshold)),
        );
    }

    fn check_frozen(&mut self, i: usize, v: f64, t_s: f64, out: &mut Vec<Trip>) {
        let f = &mut self.frozen[i];
        if f.last_bits != Some(v.to_bits()) {
            *f = Frozen {
                last_bits: Some(v.to_bits()),
                moving_since_s: None,
                travel_m: 0.0,
            };
            return;
        }
        let Some(moving_since_s) = f.moving_since_s else {
            return;
        };
        let (travel_m, held_s) = (f.travel_m, t_s - moving_since_s);
        if travel_m > self.settings.frozen_travel_m && held_s >= self.settings.frozen_min_s {
            let name = self.names[i].clone();
            if self.latch(TripKind::SensorFrozen, Some(&name)) {
                let text = format!(
                    "sensor {name} has read exactly {} over {held_s:.2} s in which the actuator \
                     travelled {:.1} mm: frozen sensor",
                    self.in_unit(i, v),
                    travel_m * 1000.0
                );
                out.push(
                    Trip::new(t_s, TripKind::SensorFrozen, Action::StopRun, text)
                        .on_channel(name)
                        .with_value(v, None),
                );
            }
        }
    }

    fn check_loss(&mut self, t_s: f64, stats: AcquireStats, out: &mut Vec<Trip>) {
        let lost = stats.gap_samples + stats.partial_samples;
        let new = lost.saturating_sub(self.last_lost);
        self.last_lost = lost;
        if new > 0 && self.armed_at_s.is_some() {
            self.loss.push_back((t_s, new));
        }
        while self.loss.front().is_some_and(|(t, _)| t_s - t >= 1.0) {
            self.loss.pop_front();
        }
        let in_window: u64 = self.loss.iter().map(|(_, n)| n).sum();
        let limit = self.settings.max_lost_samples_per_s;
        if in_window > limit && self.latch(TripKind::SampleLoss, None) {
            let text = format!(
                "{in_window} samples lost in the last second (counter gaps or missing frames), \
                 more than the {limit} allowed: the run cannot be evaluated"
            );
            out.push(
                Trip::new(t_s, TripKind::SampleLoss, Action::StopRun, text)
                    .with_value(in_window as f64, Some(limit as f64)),
            );
        }
    }

    /// Checks a valid actuator status. `setpoint_m` is the setpoint last commanded.
    pub fn on_status(
        &mut self,
        t_s: f64,
        status: &ActuatorStatus,
        setpoint_m: f64,
        out: &mut Vec<Trip>,
    ) {
        self.last_status_s = Some(t_s);
        if status.state == ActuatorState::Fault || status.fault != FaultCode::None {
            if self.latch(TripKind::ActuatorFault, Some("actuator")) {
                let text = format!(
                    "actuator reports {} with fault {}",
                    status.state.dbc_name(),
                    status.fault.dbc_name()
                );
                out.push(
                    Trip::new(t_s, TripKind::ActuatorFault, Action::EStop, text)
                        .on_channel("actuator"),
                );
            }
            return;
        }
        if self.following_checked && status.state == ActuatorState::Enabled {
            let measured_m = status.measured_position_mm / 1000.0;
            let error = (setpoint_m - measured_m).abs();
            let limit = self.settings.following_error_limit_m;
            if error > limit && self.latch(TripKind::FollowingError, Some("actuator")) {
                let text = format!(
                    "following error {:.2} mm (setpoint {:.2} mm, measured {:.2} mm) is over \
                     the {:.2} mm limit",
                    error * 1000.0,
                    setpoint_m * 1000.0,
                    measured_m * 1000.0,
                    limit * 1000.0
                );
                out.push(
                    Trip::new(t_s, TripKind::FollowingError, Action::EStop, text)
                        .on_channel("actuator")
                        .with_value(error, Some(limit)),
                );
            }
        }
    }

    /// A heartbeat from `node` came at `t_s` (run time base, s).
    pub fn on_heartbeat(&mut self, t_s: f64, node: u8) {
        self.heartbeats.insert(node, t_s);
    }

    /// Checks a DAQ status received at `t_s`: a DAQ fault stops the run.
    pub fn on_daq_status(&mut self, t_s: f64, status: &DaqStatus, out: &mut Vec<Trip>) {
        if status.state == DaqState::Fault && self.latch(TripKind::DaqFault, Some("daq")) {
            out.push(
                Trip::new(
                    t_s,
                    TripKind::DaqFault,
                    Action::StopRun,
                    format!(
                        "the DAQ reports its own fault ({} samples dropped so far)",
                        status.dropped_samples
                    ),
                )
                .on_channel("daq"),
            );
        }
    }

    /// Checks an error frame received at `t_s`: bus-off e-stops, a degraded bus only indicates.
    pub fn on_error_frame(&mut self, t_s: f64, error: &ErrorFrame, out: &mut Vec<Trip>) {
        let (kind, action) = match error.severity() {
            ErrorSeverity::BusOff => (TripKind::BusOff, Action::EStop),
            ErrorSeverity::Degraded => (TripKind::BusDegraded, Action::Indicate),
            ErrorSeverity::Info => return,
        };
        if self.latch(kind, None) {
            out.push(Trip::new(t_s, kind, action, error.to_string()));
        }
    }

    /// A frame (`what`) could not be sent at `t_s`: e-stops, since the actuator may no longer
    /// hear the setpoint.
    pub fn on_send_failure(&mut self, t_s: f64, what: &str, error: &BusError, out: &mut Vec<Trip>) {
        if self.latch(TripKind::SendFailed, None) {
            out.push(Trip::new(
                t_s,
                TripKind::SendFailed,
                Action::EStop,
                format!("sending {what} failed: {error}"),
            ));
        }
    }

    /// The checks that depend on time passing: sensor timeout, missing status, heartbeats.
    pub fn on_tick(&mut self, now_s: f64, stale: &StaleTracker, out: &mut Vec<Trip>) {
        let Some(armed_at) = self.armed_at_s else {
            return;
        };
        if let Some(oil) = &mut self.oil {
            oil.on_tick(now_s, armed_at, out);
        }
        let timeout = self.settings.sensor_timeout_s;
        for (role, since) in stale.stale(now_s, armed_at, timeout) {
            let name = self.names[role.index()].clone();
            if self.latch(TripKind::SensorTimeout, Some(&name)) {
                let text = match since {
                    Some(s) => format!(
                        "sensor {name}: no valid reading for {:.0} ms (timeout {:.0} ms)",
                        s * 1000.0,
                        timeout * 1000.0
                    ),
                    None => format!("sensor {name}: no valid reading since the run was armed"),
                };
                out.push(
                    Trip::new(now_s, TripKind::SensorTimeout, Action::StopRun, text)
                        .on_channel(name)
                        .with_value(since.unwrap_or(now_s - armed_at), Some(timeout)),
                );
            }
        }
        let status_age = now_s - self.last_status_s.unwrap_or(armed_at).max(armed_at);
        let limit = self.settings.status_timeout_s;
        if status_age > limit + TIME_SLACK_S
            && self.latch(TripKind::ActuatorStatusMissing, Some("actuator"))
        {
            let text = format!(
                "no valid actuator status for {:.0} ms (timeout {:.0} ms): the actuator is \
                 silent or its frames are corrupt",
                status_age * 1000.0,
                limit * 1000.0
            );
            out.push(
                Trip::new(now_s, TripKind::ActuatorStatusMissing, Action::EStop, text)
                    .on_channel("actuator")
                    .with_value(status_age, Some(limit)),
            );
        }
        for (node, label) in [
            (self.settings.actuator_node, "actuator"),
            (self.settings.daq_node, "daq"),
        ] {
            let last = self.heartbeats.get(&node).copied().unwrap_or(armed_at);
            let age = now_s - last.max(armed_at);
            let limit = self.settings.heartbeat_timeout_s;
            let channel = format!("{label} heartbeat");
            if age > limit + TIME_SLACK_S && self.latch(TripKind::HeartbeatMissing, Some(&channel))
            {
                let text = format!(
                    "no heartbeat from the {label} (node {node}) for {:.0} ms (timeout {:.0} ms)",
                    age * 1000.0,
                    limit * 1000.0
                );
                out.push(
                    Trip::new(now_s, TripKind::HeartbeatMissing, Action::StopRun, text)
                        .on_channel(channel)
                        .with_value(age, Some(limit)),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use rig_core::config::Rig;

    use super::*;

    fn monitor() -> SafetyMonitor {
        let rig = Rig::load(Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let map = ChannelMap::new(&rig.config, &rig.protocol).unwrap();
        SafetyMonitor::new(&rig.config, &map)
    }

    fn status(state: ActuatorState, at_mm: f64) -> ActuatorStatus {
        ActuatorStatus {
            measured_position_mm: at_mm,
            state,
            fault: FaultCode::None,
            alive_counter: 0,
        }
    }

    #[test]
    fn nothing_trips_before_arming() {
        let mut m = monitor();
        let mut out = Vec::new();
        m.on_tick(5.0, &StaleTracker::default(), &mut out);
        m.on_status(5.0, &status(ActuatorState::Fault, 0.0), 0.0, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn following_error_is_checked_only_while_following() {
        let mut m = monitor();
        m.arm(0.0);
        let mut out = Vec::new();
        m.on_status(0.1, &status(ActuatorState::Enabled, 0.0), 0.02, &mut out);
        assert!(out.is_empty());
        m.check_following(true);
        m.on_status(0.2, &status(ActuatorState::Enabled, 9.0), 0.0, &mut out);
        assert!(out.is_empty());
        m.on_status(0.3, &status(ActuatorState::Enabled, 0.0), 0.0105, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].kind, TripKind::FollowingError);
        assert_eq!(out[0].action, Action::EStop);
        assert!(
            out[0].text.contains("following error 10.50 mm"),
            "{}",
            out[0].text
        );
        // Latched.
        m.on_status(0.4, &status(ActuatorState::Enabled, 0.0), 0.02, &mut out);
        assert_eq!(out.len(), 1);
    }

    #[test]
    fn timeouts_count_from_arming_and_from_the_last_message() {
        let mut m = monitor();
        m.arm(1.0);
        let mut out = Vec::new();
        m.on_heartbeat(1.0, 2);
        m.on_heartbeat(1.0, 3);
        m.on_status(1.0, &status(ActuatorState::Disabled, 0.0), 0.0, &mut out);
        let mut stale = StaleTracker::default();
        stale.update(&Acquired {
            sample: rig_core::sample::SensorSample {
                counter: 0,
                t_s: 1.0,
                values: rig_core::sample::PerSensor([Some(0.0); 4]),
            },
            rx_t_s: 1.0,
            received: rig_core::sample::PerSensor([true; 4]),
            complete: true,
        });
        m.on_tick(1.010, &stale, &mut out);
        assert!(out.is_empty(), "{out:?}");
        m.on_tick(1.0105, &stale, &mut out);
        let kinds: Vec<_> = out.iter().map(|t| t.kind).collect();
        assert_eq!(kinds, [TripKind::SensorTimeout; 4]);
        out.clear();
        m.on_tick(1.0205, &stale, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].kind, TripKind::ActuatorStatusMissing);
        out.clear();
        m.on_tick(1.351, &stale, &mut out);
        let kinds: Vec<_> = out.iter().map(|t| t.kind).collect();
        assert_eq!(kinds, [TripKind::HeartbeatMissing; 2]);
    }

    fn tire_sample(t_s: f64, tire_deflection_m: f64) -> Acquired {
        Acquired {
            sample: rig_core::sample::SensorSample {
                counter: 0,
                t_s,
                values: rig_core::sample::PerSensor([
                    Some(0.0),
                    Some(0.0),
                    Some(0.0),
                    Some(tire_deflection_m),
                ]),
            },
            rx_t_s: t_s,
            received: rig_core::sample::PerSensor([true; 4]),
            complete: true,
        }
    }

    #[test]
    fn a_tire_off_the_ground_is_a_warning_once() {
        // The original variant on the bench: 28145 N static over 650 kN/m, 43.3 mm.
        let tire = TireLoad {
            static_load_n: 2870.0 * 9.80665,
            stiffness_n_per_m: 650_000.0,
        };
        let mut m = monitor().with_lift_off(tire);
        m.arm(0.0);
        let mut out = Vec::new();
        let stats = AcquireStats::default();
        // Compressed, and extended up to the static compression: on the ground.
        for (t, x) in [(0.1, -0.05), (0.2, 0.0433)] {
            m.on_sample(&tire_sample(t, x), stats, &mut out);
        }
        let lift: Vec<_> = out
            .iter()
            .filter(|t| t.kind == TripKind::TireLiftOff)
            .collect();
        assert!(lift.is_empty(), "{out:?}");
        out.clear();
        m.on_sample(&tire_sample(0.3, 0.0434), stats, &mut out);
        m.on_sample(&tire_sample(0.4, 0.09), stats, &mut out);
        let lift: Vec<_> = out
            .iter()
            .filter(|t| t.kind == TripKind::TireLiftOff)
            .collect();
        assert_eq!(lift.len(), 1, "{out:?}");
        let trip = lift[0];
        assert_eq!((trip.t_s, trip.action), (0.3, Action::Indicate));
        assert_eq!(trip.channel.as_deref(), Some("tire_deflection"));
        assert!(
            trip.text.starts_with(
                "the tire leaves the ground: sensor tire_deflection reads 43.400 mm, beyond the \
                 tire spring's static compression 43.300 mm (28145 N static load over 650000 N/m)"
            ),
            "{}",
            trip.text
        );
        // Without the variant's tire load there is no such check.
        let mut plain = monitor();
        plain.arm(0.0);
        let mut out = Vec::new();
        plain.on_sample(&tire_sample(0.3, 0.09), stats, &mut out);
        assert!(out.iter().all(|t| t.kind != TripKind::TireLiftOff));
    }
}
