//! The bench's limits a design must keep to be bench-tested (`sim-rig optimize --rig`), from the
//! rig config: what a run of the design on the bench would be stopped by.
//!
//! Which of the rig config's limits a design changes, and which it does not:
//!
//! - `[actuator]` travel, velocity and acceleration bind the excitation, not the design: the
//!   actuator is position-controlled and drives the tire spring along the road whatever strut
//!   sits above it (the emulated servo's loop does not see the load, `bench/servo.rs`). They are
//!   checked once, on every excitation the problem drives ([`BenchLimits::check_excitation`],
//!   rig-core's feasibility check as rigd runs it before any motion): a road the actuator cannot
//!   follow is refused up front, since no design could then be tested on it.
//! - `[tire] stiffness_n_per_m` is the bench's tire spring: the suspension file must have the
//!   same (as a campaign plan requires of its variants), else the model evaluates another tire.
//! - What a design changes is what the four sensors read. During a run rigd stops it when a
//!   reading leaves its sensor's `plausible_range` (stop-run) or trips a `stop-run` or `e-stop`
//!   detector; `indicate` detectors let the run go on and are no constraint. So each sensor gets
//!   the band inside which the bench lets a run go on: the tightest of those limits on each side,
//!   in SI. The tire-deflection limits are the tire spring's force on the actuator
//!   (`k_t` times the deflection: the 3WPG-3000's `tire-overload` at 60 mm compression is 39 kN of
//!   dynamic load), the suspension-deflection ones the strut's travel against the cylinder's
//!   end stops.
//!
//! The model's trace is what the bench's sensors read: displacements from the static
//! equilibrium, where the bench zeroes them (the emulated DAQ tares at rest), in the sensors' sign
//! conventions (`model::Trace`).

use rig_core::config::{Action, RigConfig, SensorRole};
use rig_core::excitation::{ActuatorLimits, FeasibilityError, Signal, check_feasibility};

use crate::model::Trace;

/// One side of a sensor's band: the limit in SI and what sets it.
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    /// The limit, in the sensor's SI unit (m or m/s^2).
    pub value_si: f64,
    /// What sets it: `detector <name> (<action>)` or `plausible range`.
    pub source: String,
}

/// The band a sensor's reading must stay inside for the bench to let a run go on.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorBand {
    /// The sensor's name in the rig config.
    pub sensor: String,
    /// What it measures.
    pub role: SensorRole,
    /// The unit of its thresholds in the rig config (reasons quote limits in it).
    pub unit: String,
    /// SI to that unit.
    pub scale: f64,
    /// The highest reading allowed.
    pub upper: Limit,
    /// The lowest reading allowed.
    pub lower: Limit,
}

/// The rig config's limits, as the suspension problem checks them.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchLimits {
    /// The rig's name.
    pub rig_name: String,
    /// One band per sensor, in the rig config's order.
    pub bands: Vec<SensorBand>,
    /// The actuator's limits as the feasibility check takes them.
    pub actuator: ActuatorLimits,
    /// The rate the actuator is commanded at, Hz.
    pub control_rate_hz: f64,
    /// The bench's tire spring, N/m.
    pub tire_stiffness_n_per_m: f64,
}

fn action_name(action: Action) -> &'static str {
    match action {
        Action::Indicate => "indicate",
        Action::StopRun => "stop-run",
        Action::EStop => "e-stop",
    }
}

impl BenchLimits {
    /// The limits of a loaded (so validated) rig config; an error names a sensor whose unit is
    /// not one the bench's DAQ knows.
    pub fn of(rig: &RigConfig) -> Result<Self, String> {
        let mut bands = Vec::with_capacity(rig.sensors.len());
        for s in &rig.sensors {
            let scale = rig_core::units::sensor_unit(s.role, &s.unit)
                .ok_or_else(|| {
                    format!(
                        "sensors `{}`: unit {:?} is not one of {}",
                        s.name,
                        s.unit,
                        rig_core::units::known_units(s.role)
                    )
                })?
                .from_si;
            let plausible = |value: f64| Limit {
                value_si: value / scale,
                source: "plausible range".into(),
            };
            let mut upper = plausible(s.plausible_range.max);
            let mut lower = plausible(s.plausible_range.min);
            for d in s.detectors.iter().filter(|d| d.action != Action::Indicate) {
                let source = format!("detector {} ({})", d.name, action_name(d.action));
                if let Some(above) = d.above.map(|v| v / scale)
                    && above < upper.value_si
                {
                    upper = Limit {
                        value_si: above,
                        source: source.clone(),
                    };
                }
                if let Some(below) = d.below.map(|v| v / scale)
                    && below > lower.value_si
                {
                    lower = Limit {
                        value_si: below,
                        source,
                    };
                }
            }
            bands.push(SensorBand {
                sensor: s.name.clone(),
                role: s.role,
                unit: s.unit.clone(),
                scale,
                upper,
                lower,
            });
        }
        Ok(Self {
            rig_name: rig.name.clone(),
            bands,
            // The limits rigd checks every run against before any motion.
            actuator: ActuatorLimits::of_rig(rig),
            control_rate_hz: rig.timing.control_rate_hz,
            tire_stiffness_n_per_m: rig.tire.stiffness_n_per_m,
        })
    }

    /// Whether the actuator can follow `signal` (design-independent: see the module doc).
    pub fn check_excitation(&self, signal: &dyn Signal) -> Result<(), FeasibilityError> {
        check_feasibility(signal, &self.actuator, self.control_rate_hz).map(|_| ())
    }

    /// How far a run's readings leave the bands: the sum over sensors and sides of the excess
    /// relative to the limit (`(reading - limit) / |limit|`, 0 inside), and one reason per
    /// limit crossed.
    pub fn excess(&self, trace: &Trace) -> (f64, Vec<String>) {
        let mut total = 0.0;
        let mut reasons = Vec::new();
        for band in &self.bands {
            let series = reading(trace, band.role);
            let high = series.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let low = series.iter().copied().fold(f64::INFINITY, f64::min);
            for (value, limit, beyond) in [
                (high, &band.upper, high > band.upper.value_si),
                (low, &band.lower, low < band.lower.value_si),
            ] {
                if beyond {
                    total += (value - limit.value_si).abs() / limit.value_si.abs().max(1e-9);
                    reasons.push(format!(
                        "bench {}: {} reads {:.2} {}, beyond its {} at {} {}",
                        self.rig_name,
                        band.sensor,
                        value * band.scale,
                        band.unit,
                        limit.source,
                        limit.value_si * band.scale,
                        band.unit
                    ));
                }
            }
        }
        (total, reasons)
    }
}

/// The trace's column a sensor of `role` reads.
fn reading(trace: &Trace, role: SensorRole) -> &[f64] {
    match role {
        SensorRole::SprungDisplacement => &trace.sprung_displacement_m,
        SensorRole::BodyAcceleration => &trace.body_acceleration_mps2,
        SensorRole::SuspensionDeflection => &trace.suspension_deflection_m,
        SensorRole::TireDeflection => &trace.tire_deflection_m,
    }
}
