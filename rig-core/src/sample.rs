//! One sample of the bench's four sensors: the one shape a sample has from the DAQ's frames to the
//! report. rigd's acquisition assembles it from the DAQ frames, the run's safety monitor and
//! preview read it, the recording's `/sensors` channel stores it, and the report reads it back.
//!
//! A sample is indexed by the sensor's role ([`PerSensor`], `sample.values[SensorRole::TireDeflection]`),
//! and every quantity has one name, its role's [`SensorRole::key`] (`body_acceleration_mps2`), in
//! code, JSON, CSV and docs.
//!
//! On disk (`/sensors`, JSON) a sample is flat: `counter`, `t_s`, and for each sensor its value
//! (left out when the DAQ sent none, or a non-finite one; recording formats 1 and 2 wrote `null`)
//! and a `_valid` flag. The flat form is private to this module: [`SensorSample`] is written and
//! read through it, and its JSON Schema is generated from it, so the three cannot drift.

use std::ops::{Index, IndexMut};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::SensorRole;
use crate::json_float;

/// One value per bench sensor, indexed by [`SensorRole`] (stored in [`SensorRole::ALL`] order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct PerSensor<T>(pub [T; 4]);

impl<T> PerSensor<T> {
    /// The value of every role, in [`SensorRole::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (SensorRole, &T)> {
        SensorRole::ALL.into_iter().zip(self.0.iter())
    }

    /// A value per role, computed from the role.
    pub fn from_fn(mut f: impl FnMut(SensorRole) -> T) -> Self {
        PerSensor(SensorRole::ALL.map(&mut f))
    }

    /// Each value mapped.
    pub fn map<U>(self, f: impl FnMut(T) -> U) -> PerSensor<U> {
        PerSensor(self.0.map(f))
    }
}

impl<T> Index<SensorRole> for PerSensor<T> {
    type Output = T;
    fn index(&self, role: SensorRole) -> &T {
        &self.0[role.index()]
    }
}

impl<T> IndexMut<SensorRole> for PerSensor<T> {
    fn index_mut(&mut self, role: SensorRole) -> &mut T {
        &mut self.0[role.index()]
    }
}

/// One sample of the four bench sensors, in SI units, on the DAQ's time base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(into = "SampleJson", from = "SampleJson")]
pub struct SensorSample {
    /// The DAQ's sample counter, unwrapped (it never goes back within a run).
    pub counter: u64,
    /// Sample time on the run time base, s: the first sample's receive time plus
    /// `(counter - first counter) / f_s`, so bus jitter never enters it.
    pub t_s: f64,
    /// Each sensor's value in SI units (m, m/s^2); `None` when the DAQ flagged the reading
    /// invalid (open wire, over-range, NaN) or its frame never came.
    pub values: PerSensor<Option<f64>>,
}

impl SensorSample {
    /// The sensor's value if the DAQ sent a valid, finite one.
    pub fn value(&self, role: SensorRole) -> Option<f64> {
        self.values[role].filter(|v| v.is_finite())
    }

    /// Every sensor has a valid, finite value.
    pub fn is_whole(&self) -> bool {
        SensorRole::ALL.iter().all(|&r| self.value(r).is_some())
    }
}

/// The flat JSON form of a [`SensorSample`] (see the module doc). `_valid` is redundant with a
/// value being there for what rigd writes; it is kept because a plot of the flag is what an
/// engineer looks for in Foxglove, and a reader honours it (a value flagged invalid is not used).
/// Field docs are the schema's descriptions.
#[derive(Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(description = "One DAQ sample of the four bench sensors in SI units")]
struct SampleJson {
    /// DAQ sample counter, unwrapped.
    counter: u64,
    /// Sample time on the DAQ time base, s.
    #[serde(
        skip_serializing_if = "json_float::is_not_finite",
        default = "json_float::nan",
        deserialize_with = "json_float::or_nan"
    )]
    t_s: f64,
    /// Sensor 1, frame to mass block, m.
    #[serde(skip_serializing_if = "json_float::is_none_or_not_finite", default)]
    #[schemars(with = "f64")]
    sprung_displacement_m: Option<f64>,
    /// The DAQ flagged sensor 1's reading valid.
    sprung_displacement_valid: bool,
    /// Sensor 2, mass block acceleration, m/s^2. Recording format 1 named it `body_accel_m_s2`.
    #[serde(
        alias = "body_accel_m_s2",
        skip_serializing_if = "json_float::is_none_or_not_finite",
        default
    )]
    #[schemars(with = "f64")]
    body_acceleration_mps2: Option<f64>,
    /// The DAQ flagged sensor 2's reading valid.
    #[serde(alias = "body_accel_valid")]
    body_acceleration_valid: bool,
    /// Sensor 3, across the cylinder, m.
    #[serde(skip_serializing_if = "json_float::is_none_or_not_finite", default)]
    #[schemars(with = "f64")]
    suspension_deflection_m: Option<f64>,
    /// The DAQ flagged sensor 3's reading valid.
    suspension_deflection_valid: bool,
    /// Sensor 4, across the tire spring, m.
    #[serde(skip_serializing_if = "json_float::is_none_or_not_finite", default)]
    #[schemars(with = "f64")]
    tire_deflection_m: Option<f64>,
    /// The DAQ flagged sensor 4's reading valid.
    tire_deflection_valid: bool,
}

impl From<SensorSample> for SampleJson {
    fn from(s: SensorSample) -> Self {
        let [sprung, body, suspension, tire] = s.values.0;
        SampleJson {
            counter: s.counter,
            t_s: s.t_s,
            sprung_displacement_m: sprung,
            sprung_displacement_valid: sprung.is_some(),
            body_acceleration_mps2: body,
            body_acceleration_valid: body.is_some(),
            suspension_deflection_m: suspension,
            suspension_deflection_valid: suspension.is_some(),
            tire_deflection_m: tire,
            tire_deflection_valid: tire.is_some(),
        }
    }
}

impl From<SampleJson> for SensorSample {
    fn from(j: SampleJson) -> Self {
        let valid = |value: Option<f64>, valid: bool| value.filter(|_| valid);
        SensorSample {
            counter: j.counter,
            t_s: j.t_s,
            values: PerSensor([
                valid(j.sprung_displacement_m, j.sprung_displacement_valid),
                valid(j.body_acceleration_mps2, j.body_acceleration_valid),
                valid(j.suspension_deflection_m, j.suspension_deflection_valid),
                valid(j.tire_deflection_m, j.tire_deflection_valid),
            ]),
        }
    }
}

/// The schema of the flat form, which is what serde writes for a [`SensorSample`].
impl JsonSchema for SensorSample {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "SensorSample".into()
    }

    fn json_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
        SampleJson::json_schema(generator)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> SensorSample {
        SensorSample {
            counter: 7,
            t_s: 0.007,
            values: PerSensor([Some(0.012), None, Some(-0.003), Some(1e-4)]),
        }
    }

    #[test]
    fn indexed_by_role() {
        let s = sample();
        assert_eq!(s.values[SensorRole::SprungDisplacement], Some(0.012));
        assert_eq!(s.value(SensorRole::BodyAcceleration), None);
        assert_eq!(s.value(SensorRole::TireDeflection), Some(1e-4));
        assert!(!s.is_whole());
    }

    #[test]
    fn json_is_flat_and_reads_back() {
        let s = sample();
        let v = serde_json::to_value(s).unwrap();
        assert!(v.get("body_acceleration_mps2").is_none(), "{v}");
        assert_eq!(v["body_acceleration_valid"], false);
        assert_eq!(v["sprung_displacement_valid"], true);
        let back: SensorSample = serde_json::from_value(v).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn format_one_names_and_the_valid_flag_are_honoured() {
        let text = r#"{"counter":1,"t_s":null,"sprung_displacement_m":0.5,"sprung_displacement_valid":false,
            "body_accel_m_s2":0.25,"body_accel_valid":true,"suspension_deflection_m":null,
            "suspension_deflection_valid":false,"tire_deflection_m":0.0,"tire_deflection_valid":true}"#;
        let s: SensorSample = serde_json::from_str(text).unwrap();
        assert!(s.t_s.is_nan());
        assert_eq!(s.values, PerSensor([None, Some(0.25), None, Some(0.0)]));
    }

    #[test]
    fn unknown_fields_are_refused() {
        let mut v = serde_json::to_value(sample()).unwrap();
        v["extra"] = serde_json::json!(1);
        assert!(serde_json::from_value::<SensorSample>(v).is_err());
    }
}
