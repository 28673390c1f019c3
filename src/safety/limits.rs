//! The rig config's limit detectors, per channel: a detector trips when its channel goes above
//! `above` or below `below` (thresholds in the sensor's unit, compared here in SI), and then
//! stays latched for the rest of the run with the time, value and threshold of its first trip.

use rig_core::config::{Action, Detector, RigConfig, SensorRole};
use rig_core::sample::SensorSample;

use super::trip::{Trip, TripKind, action_name};
use crate::acquire::ChannelMap;

/// One detector on one channel, thresholds in SI.
#[derive(Debug, Clone)]
pub(super) struct Armed {
    sensor: String,
    unit: String,
    to_si: f64,
    name: String,
    above_si: Option<f64>,
    below_si: Option<f64>,
    action: Action,
    latched: bool,
}

/// Every detector of every sensor.
#[derive(Debug, Clone)]
pub struct LimitDetectors {
    armed: Vec<(SensorRole, Armed)>,
}

impl LimitDetectors {
    /// The detectors the rig config gives each sensor of `map`, thresholds converted to SI; none
    /// latched.
    pub fn new(rig: &RigConfig, map: &ChannelMap) -> Self {
        let mut armed = Vec::new();
        for slot in map.slots() {
            let sensor = &rig.sensors[slot.sensor];
            for d in &sensor.detectors {
                armed.push((
                    slot.role,
                    Armed::new(&sensor.name, &slot.unit, slot.to_si, d),
                ));
            }
        }
        Self { armed }
    }

    /// The trips `sample` causes among detectors not yet latched. Absent values trip nothing
    /// (validity is the monitor's concern).
    pub fn check(&mut self, sample: &SensorSample, out: &mut Vec<Trip>) {
        for (role, d) in &mut self.armed {
            if let Some(v) = sample.value(*role) {
                d.check(sample.t_s, v, out);
            }
        }
    }

    /// Detectors that have tripped, by name.
    pub fn latched(&self) -> impl Iterator<Item = &str> {
        self.armed.iter().filter_map(|(_, d)| d.latched_name())
    }
}

impl Armed {
    /// Detector `d` on the channel of `sensor`, whose unit is `to_si` SI units; not latched.
    pub(super) fn new(sensor: &str, unit: &str, to_si: f64, d: &Detector) -> Self {
        Armed {
            sensor: sensor.to_string(),
            unit: unit.to_string(),
            to_si,
            name: d.name.clone(),
            above_si: d.above.map(|a| a * to_si),
            below_si: d.below.map(|b| b * to_si),
            action: d.action,
            latched: false,
        }
    }

    /// The trip the value `v` (SI) at `t_s` causes, unless the detector is latched already.
    pub(super) fn check(&mut self, t_s: f64, v: f64, out: &mut Vec<Trip>) {
        if self.latched {
            return;
        }
        let crossed = match (self.above_si, self.below_si) {
            (Some(a), _) if v > a => Some(("above", a)),
            (_, Some(b)) if v < b => Some(("below", b)),
            _ => None,
        };
        let Some((side, threshold)) = crossed else {
            return;
        };
        self.latched = true;
        let text = format!(
            "{} {:.3} {} is {side} {:.3} {} (detector {}): {}",
            self.sensor,
            v / self.to_si,
            self.unit,
            threshold / self.to_si,
            self.unit,
            self.name,
            action_name(self.action)
        );
        let mut trip = Trip::new(t_s, TripKind::Limit, self.action, text)
            .on_channel(self.sensor.clone())
            .with_value(v, Some(threshold));
        trip.detector = Some(self.name.clone());
        out.push(trip);
    }

    /// The detector's name, when it has tripped.
    pub(super) fn latched_name(&self) -> Option<&str> {
        self.latched.then_some(self.name.as_str())
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use rig_core::config::Rig;

    use super::*;

    fn sample(values: [f64; 4]) -> SensorSample {
        SensorSample {
            counter: 0,
            t_s: 1.5,
            values: rig_core::sample::PerSensor(values.map(Some)),
        }
    }

    #[test]
    fn detectors_trip_once_in_si_with_the_configs_actions() {
        let rig = Rig::load(Path::new("rig-configs/3wpg-3000.toml")).unwrap();
        let map = ChannelMap::new(&rig.config, &rig.protocol).unwrap();
        let mut d = LimitDetectors::new(&rig.config, &map);
        let mut out = Vec::new();
        d.check(&sample([0.149, 9.9, 0.0, 0.0]), &mut out);
        assert!(out.is_empty());
        // Sprung displacement 0.26 m = 260 mm: above 150 (indicate) and 250 (stop-run), not 290.
        d.check(&sample([0.26, 0.0, 0.0, 0.0]), &mut out);
        let names: Vec<_> = out.iter().map(|t| t.detector.clone().unwrap()).collect();
        assert_eq!(names, ["sprung-travel-high", "sprung-travel-limit"]);
        assert_eq!(out[1].action, Action::StopRun);
        assert_eq!(out[1].threshold, Some(0.25));
        assert!(
            out[1].text.contains("260.000 mm is above 250.000 mm"),
            "{}",
            out[1].text
        );
        // Latched: the same excursion again trips nothing new; the tire lift-off (an extension
        // above 40 mm) does.
        out.clear();
        d.check(&sample([0.26, 0.0, 0.0, 0.041]), &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].detector.as_deref(), Some("tire-lift-off"));
        assert_eq!(out[0].action, Action::Indicate);
    }
}
