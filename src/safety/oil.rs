//! The oil-temperature check: the rig config's `[oil_temperature]` detectors (the usual tiers:
//! indicate, stop-run, e-stop) on the DAQ's low-rate oil reading, and the warning when the check
//! goes blind. Fed by the safety monitor once it is armed; nothing here knows about the bus.
//!
//! What is a trip, and why:
//! - A detector crossed: its own action (over-temperature: the oil ages, then the seals fail).
//! - A reading outside `plausible_range_c`: indicate, once; the check ignores it (a broken
//!   thermocouple, not the oil's temperature). Not a stop: the run's own data is unaffected.
//! - A reading that was valid in this run and is now flagged invalid, or no message at all for
//!   `timeout_ms`: indicate, once: the over-temperature check is blind for the rest of it.
//! - A reading flagged invalid from the run's start: no trip, the check is off. The DAQ's flag
//!   says it has no value (open wire, or no sensor fitted: the emulated DAQ sends it so when the
//!   thermal model is off), and the recording's `/oil_temperature` shows it run by run.

use rig_core::config::{Action, OIL_TEMPERATURE_CHANNEL, OilTemperatureSensor, Range};

use super::limits::Armed;
use super::trip::{Trip, TripKind};

/// Times are sums of f64 seconds: a message exactly one timeout old is not missing yet.
const TIME_SLACK_S: f64 = 1e-6;

/// The oil sensor's checks over one run.
#[derive(Debug, Clone)]
pub struct OilMonitor {
    detectors: Vec<Armed>,
    plausible_c: Range,
    timeout_s: f64,
    /// When the last message (valid or not) came.
    last_message_s: Option<f64>,
    /// A valid, plausible reading has come in this run.
    seen_valid: bool,
    /// The blind-check warning has been given (once a run).
    blind: bool,
}

impl OilMonitor {
    /// The checks `[oil_temperature]` configures; nothing latched.
    pub fn new(sensor: &OilTemperatureSensor) -> Self {
        Self {
            detectors: sensor
                .detectors
                .iter()
                .map(|d| Armed::new(OIL_TEMPERATURE_CHANNEL, "degC", 1.0, d))
                .collect(),
            plausible_c: sensor.plausible_range_c,
            timeout_s: f64::from(sensor.timeout_ms) / 1000.0,
            last_message_s: None,
            seen_valid: false,
            blind: false,
        }
    }

    /// Checks one reading received at `t_s`: degC, `None` when the DAQ flagged it invalid.
    pub fn on_reading(&mut self, t_s: f64, value_c: Option<f64>, out: &mut Vec<Trip>) {
        self.last_message_s = Some(t_s);
        match value_c.filter(|v| v.is_finite()) {
            Some(v) if self.plausible_c.contains(v) => {
                self.seen_valid = true;
                for d in &mut self.detectors {
                    d.check(t_s, v, out);
                }
            }
            Some(v) => {
                let r = self.plausible_c;
                let threshold = if v > r.max { r.max } else { r.min };
                let text = format!(
                    "sensor {OIL_TEMPERATURE_CHANNEL} reads {v:.2} degC, outside its plausible \
                     range {} to {} degC: broken or misplaced sensor; the over-temperature check \
                     ignores it",
                    r.min, r.max
                );
                self.warn(
                    t_s,
                    TripKind::SensorOutOfRange,
                    text,
                    Some((v, threshold)),
                    out,
                );
            }
            None if self.seen_valid => {
                let text = format!(
                    "sensor {OIL_TEMPERATURE_CHANNEL} reads invalid (open wire, over-range or NaN \
                     at the DAQ) after valid readings: the over-temperature check is blind"
                );
                self.warn(t_s, TripKind::SensorInvalid, text, None, out);
            }
            None => {}
        }
    }

    /// The timeout check at `now_s`; the run was armed at `armed_at_s`.
    pub fn on_tick(&mut self, now_s: f64, armed_at_s: f64, out: &mut Vec<Trip>) {
        let since = self.last_message_s.unwrap_or(armed_at_s).max(armed_at_s);
        let age_s = now_s - since;
        if age_s > self.timeout_s + TIME_SLACK_S {
            let text = format!(
                "sensor {OIL_TEMPERATURE_CHANNEL}: no oil-temperature message for {:.0} ms \
                 (timeout {:.0} ms): the over-temperature check is blind",
                age_s * 1000.0,
                self.timeout_s * 1000.0
            );
            self.warn(
                now_s,
                TripKind::SensorTimeout,
                text,
                Some((age_s, self.timeout_s)),
                out,
            );
        }
    }

    /// The one warning a run gets when the check cannot be trusted.
    fn warn(
        &mut self,
        t_s: f64,
        kind: TripKind,
        text: String,
        value: Option<(f64, f64)>,
        out: &mut Vec<Trip>,
    ) {
        if std::mem::replace(&mut self.blind, true) {
            return;
        }
        let mut trip =
            Trip::new(t_s, kind, Action::Indicate, text).on_channel(OIL_TEMPERATURE_CHANNEL);
        if let Some((v, threshold)) = value {
            trip = trip.with_value(v, Some(threshold));
        }
        out.push(trip);
    }

    /// Detector names that have tripped.
    pub fn latched(&self) -> impl Iterator<Item = &str> {
        self.detectors.iter().filter_map(Armed::latched_name)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use rig_core::config::Rig;

    use super::*;
    use crate::acquire::{ChannelMap, StaleTracker};
    use crate::safety::SafetyMonitor;

    fn bench() -> Rig {
        Rig::load(Path::new("rig-configs/3wpg-3000.toml")).unwrap()
    }

    fn oil() -> OilMonitor {
        OilMonitor::new(bench().config.oil_temperature.as_ref().unwrap())
    }

    #[test]
    fn the_over_temperature_tiers_trip_once_each_with_their_actions() {
        let mut m = oil();
        let mut out = Vec::new();
        for (t, c) in [(0.1, 20.0), (0.2, 59.99), (0.3, 60.0)] {
            m.on_reading(t, Some(c), &mut out);
        }
        assert!(out.is_empty(), "{out:?}");
        m.on_reading(0.4, Some(60.01), &mut out);
        m.on_reading(0.5, Some(70.0), &mut out);
        m.on_reading(0.6, Some(80.5), &mut out);
        m.on_reading(0.7, Some(101.0), &mut out);
        m.on_reading(0.8, Some(120.0), &mut out);
        let tiers: Vec<_> = out
            .iter()
            .map(|t| (t.t_s, t.kind, t.action, t.detector.clone().unwrap()))
            .collect();
        assert_eq!(
            tiers,
            [
                (
                    0.4,
                    TripKind::Limit,
                    Action::Indicate,
                    "oil-warm".to_string()
                ),
                (0.6, TripKind::Limit, Action::StopRun, "oil-hot".to_string()),
                (
                    0.7,
                    TripKind::Limit,
                    Action::EStop,
                    "oil-overheat".to_string()
                ),
            ]
        );
        assert_eq!(out[1].channel.as_deref(), Some("oil_temperature"));
        assert_eq!((out[1].value, out[1].threshold), (Some(80.5), Some(80.0)));
        assert!(
            out[1]
                .text
                .starts_with("oil_temperature 80.500 degC is above 80.000 degC (detector oil-hot)"),
            "{}",
            out[1].text
        );
        let latched: Vec<_> = m.latched().collect();
        assert_eq!(latched, ["oil-warm", "oil-hot", "oil-overheat"]);
    }

    #[test]
    fn an_implausible_reading_warns_once_and_trips_no_detector() {
        let mut m = oil();
        let mut out = Vec::new();
        m.on_reading(0.1, Some(300.0), &mut out);
        m.on_reading(0.2, Some(-50.0), &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        let t = &out[0];
        assert_eq!(
            (t.kind, t.action),
            (TripKind::SensorOutOfRange, Action::Indicate)
        );
        assert_eq!((t.value, t.threshold), (Some(300.0), Some(150.0)));
        assert_eq!(m.latched().count(), 0);
    }

    #[test]
    fn invalid_from_the_start_is_no_trip_and_invalid_after_valid_is_a_warning() {
        let mut m = oil();
        let mut out = Vec::new();
        for i in 0..30 {
            m.on_reading(0.1 * f64::from(i), None, &mut out);
            m.on_tick(0.1 * f64::from(i), 0.0, &mut out);
        }
        assert!(out.is_empty(), "{out:?}");
        m.on_reading(3.1, Some(25.0), &mut out);
        m.on_reading(3.2, None, &mut out);
        m.on_reading(3.3, None, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(
            (out[0].t_s, out[0].kind, out[0].action),
            (3.2, TripKind::SensorInvalid, Action::Indicate)
        );
        // Blind already: a later timeout adds nothing.
        m.on_tick(10.0, 0.0, &mut out);
        assert_eq!(out.len(), 1);
    }

    #[test]
    fn a_silent_sensor_warns_after_its_timeout() {
        let mut m = oil();
        let mut out = Vec::new();
        m.on_tick(1.0, 0.0, &mut out);
        assert!(out.is_empty());
        m.on_reading(0.9, Some(25.0), &mut out);
        m.on_tick(1.9, 0.0, &mut out);
        assert!(out.is_empty(), "{out:?}");
        m.on_tick(1.901, 0.0, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(
            (out[0].kind, out[0].action, out[0].threshold),
            (TripKind::SensorTimeout, Action::Indicate, Some(1.0))
        );
    }

    #[test]
    fn the_safety_monitor_checks_the_oil_only_when_armed_and_configured() {
        let rig = bench();
        let map = ChannelMap::new(&rig.config, &rig.protocol).unwrap();
        let mut m = SafetyMonitor::new(&rig.config, &map);
        let mut out = Vec::new();
        m.on_oil_temperature(0.0, Some(120.0), &mut out);
        m.on_tick(5.0, &StaleTracker::default(), &mut out);
        assert!(out.is_empty(), "{out:?}");
        m.arm(0.0);
        m.on_oil_temperature(0.1, Some(85.0), &mut out);
        let actions: Vec<_> = out.iter().map(|t| t.action).collect();
        assert_eq!(actions, [Action::Indicate, Action::StopRun]);
        assert_eq!(m.latched_detectors(), ["oil-warm", "oil-hot"]);

        // Without the table there is no oil check at all.
        let mut config = rig.config.clone();
        config.oil_temperature = None;
        let mut plain = SafetyMonitor::new(&config, &map);
        plain.arm(0.0);
        let mut out = Vec::new();
        plain.on_oil_temperature(0.1, Some(120.0), &mut out);
        assert!(out.is_empty());
    }
}
