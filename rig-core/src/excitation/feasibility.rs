//! The actuator feasibility check: before any motion, a signal is compared against the
//! actuator's stroke, velocity and acceleration limits, and one the actuator cannot follow is
//! refused with what limit, by how much and when. Nothing is clipped.
//!
//! The signal is evaluated (its analytic displacement, velocity and acceleration) at the control
//! rate times [`CHECK_OVERSAMPLING`], so peaks between control ticks are seen too: a sinusoidal
//! component of frequency `f` can peak between two check points by at most
//! `1 - cos(pi f / (4 rate))` of its amplitude (0.08 % for 50 Hz at 1 kHz). The actuator is at
//! rest before and after the excitation (the run ramps to the start position and home at rest),
//! so a signal that starts or ends moving is refused unless its velocity there is what the
//! actuator can reach in one control period at its acceleration limit.

use crate::config::{Issue, RigConfig, Validate, join_path};
use serde::{Deserialize, Serialize};
use std::fmt;

use super::Signal;

/// Check points per control period.
pub const CHECK_OVERSAMPLING: usize = 4;

/// Relative slack on every limit, so a signal designed exactly at a limit passes despite
/// rounding.
const TOLERANCE: f64 = 1e-9;

/// What the actuator can do, from the rig config.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorLimits {
    /// Usable stroke, end stop to end stop, mm.
    pub stroke_mm: f64,
    /// Where home (displacement 0 of every signal) is within the stroke, mm from the retracted end.
    pub home_mm: f64,
    /// Largest velocity magnitude the actuator may be commanded, m/s.
    pub max_velocity_mps: f64,
    /// Largest acceleration magnitude the actuator may be commanded, m/s^2.
    pub max_acceleration_mps2: f64,
}

impl ActuatorLimits {
    /// The limits of `rig`'s actuator: the commandable travel (not the full stroke, whose ends
    /// are cushions) with home inside it. rigd checks every run against these before any motion,
    /// and the optimizer every excitation it drives (`sim-rig optimize --rig`).
    pub fn of_rig(rig: &RigConfig) -> Self {
        let a = &rig.actuator;
        Self {
            stroke_mm: a.travel_mm.max - a.travel_mm.min,
            home_mm: a.home_position_mm - a.travel_mm.min,
            max_velocity_mps: a.max_velocity_mps,
            max_acceleration_mps2: a.max_acceleration_mps2,
        }
    }

    /// Largest displacement from home towards the extended end, m.
    pub fn extend_m(&self) -> f64 {
        (self.stroke_mm - self.home_mm) / 1000.0
    }

    /// Largest displacement from home towards the retracted end, m (zero or negative).
    pub fn retract_m(&self) -> f64 {
        -self.home_mm / 1000.0
    }
}

impl Validate for ActuatorLimits {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        let mut positive = |key: &str, v: f64| {
            if !(v.is_finite() && v > 0.0) {
                issues.push(Issue::new(
                    join_path(path, key),
                    format!("must be a positive number, got {v}"),
                ));
            }
        };
        positive("stroke_mm", self.stroke_mm);
        positive("max_velocity_mps", self.max_velocity_mps);
        positive("max_acceleration_mps2", self.max_acceleration_mps2);
        if !(self.home_mm >= 0.0 && self.home_mm <= self.stroke_mm) {
            issues.push(Issue::new(
                join_path(path, "home_mm"),
                format!(
                    "{} is not within the stroke (0 to stroke_mm {})",
                    self.home_mm, self.stroke_mm
                ),
            ));
        }
    }
}

/// The largest (or smallest) value of a quantity and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extreme {
    /// The value, in the quantity's unit.
    pub value: f64,
    /// When it occurs, s from the start of the signal.
    pub at_t_s: f64,
}

/// How far a signal moves, how fast and how hard: what the check compares with the limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionEnvelope {
    /// Largest displacement from home, m (towards the extended end when positive).
    pub max_displacement_m: Extreme,
    /// Smallest displacement from home, m (towards the retracted end when negative).
    pub min_displacement_m: Extreme,
    /// Largest |velocity| (the value is the signed velocity there).
    pub peak_velocity_mps: Extreme,
    /// Largest |acceleration| (signed value).
    pub peak_acceleration_mps2: Extreme,
    /// Velocity at `t = 0`, m/s; the actuator starts from rest.
    pub start_velocity_mps: f64,
    /// Velocity at the end, m/s; the actuator must come to rest.
    pub end_velocity_mps: f64,
    /// The signal's length, s.
    pub duration_s: f64,
    /// The control rate it was checked for, Hz.
    pub rate_hz: f64,
}

/// Which limit a signal breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// Past the extended end of the stroke.
    StrokeExtend,
    /// Past the retracted end of the stroke.
    StrokeRetract,
    /// Faster than `max_velocity_mps`.
    Velocity,
    /// Harder than `max_acceleration_mps2`.
    Acceleration,
    /// Starts moving faster than the actuator can get going from rest in one control period.
    StartAtRest,
    /// Still moving at the end, faster than the actuator can stop in one control period.
    EndAtRest,
}

/// A signal the actuator cannot follow. `required` and `allowed` are in the limit's unit:
/// displacement from home in m for the stroke (signed: negative towards the retracted end),
/// m/s for velocity and for the start and end at rest, m/s^2 for acceleration.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub struct FeasibilityError {
    /// Which limit is broken.
    pub limit: Limit,
    /// What the signal needs there, in the limit's unit (see above).
    pub required: f64,
    /// What the limit allows, in the same unit.
    pub allowed: f64,
    /// When, s from the start of the signal.
    pub at_t_s: f64,
    /// The limits checked against (they name the stroke and home in messages).
    pub limits: ActuatorLimits,
    /// The control rate checked for, Hz: it sets how much velocity one period can gain or lose.
    pub rate_hz: f64,
}

impl FeasibilityError {
    /// How far beyond the limit, as a fraction of it (0.41 for 41 %).
    pub fn excess(&self) -> f64 {
        self.required.abs() / self.allowed.abs() - 1.0
    }
}

impl fmt::Display for FeasibilityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (t, l) = (self.at_t_s, &self.limits);
        let position_mm = l.home_mm + 1000.0 * self.required;
        let period_ms = 1000.0 / self.rate_hz;
        match self.limit {
            Limit::StrokeExtend => write!(
                f,
                "displacement {:+.3} m at t = {t:.3} s takes the actuator to {position_mm:.1} mm, \
                 past the extended end of its {:.1} mm stroke by {:.1} mm (home is at {:.1} mm)",
                self.required,
                l.stroke_mm,
                position_mm - l.stroke_mm,
                l.home_mm
            ),
            Limit::StrokeRetract => write!(
                f,
                "displacement {:+.3} m at t = {t:.3} s takes the actuator to {position_mm:.1} mm, \
                 past the retracted end of its stroke (0 mm) by {:.1} mm (home is at {:.1} mm)",
                self.required, -position_mm, l.home_mm
            ),
            Limit::Velocity => write!(
                f,
                "velocity {:.2} m/s at t = {t:.3} s exceeds the actuator limit {:.2} m/s by {:.0} %",
                self.required,
                self.allowed,
                100.0 * self.excess()
            ),
            Limit::Acceleration => write!(
                f,
                "acceleration {:.1} m/s^2 at t = {t:.3} s exceeds the actuator limit {:.1} m/s^2 \
                 by {:.0} %",
                self.required,
                self.allowed,
                100.0 * self.excess()
            ),
            Limit::StartAtRest => write!(
                f,
                "the signal starts moving at {:.3} m/s (t = {t:.3} s) but the actuator starts \
                 from rest and gains at most {:.3} m/s in one {period_ms:.3} ms control period: \
                 fade it in (fade_in_s)",
                self.required, self.allowed
            ),
            Limit::EndAtRest => write!(
                f,
                "the signal is still moving at {:.3} m/s when it ends (t = {t:.3} s) but the \
                 actuator loses at most {:.3} m/s in one {period_ms:.3} ms control period: fade \
                 it out (fade_out_s)",
                self.required, self.allowed
            ),
        }
    }
}

/// Evaluates `signal` at `CHECK_OVERSAMPLING` points per control period (and at its end).
pub fn motion_envelope<S: Signal + ?Sized>(signal: &S, rate_hz: f64) -> MotionEnvelope {
    let duration_s = signal.duration_s();
    let check_rate_hz = rate_hz * CHECK_OVERSAMPLING as f64;
    let steps = (duration_s * check_rate_hz).floor();
    let steps = if steps.is_finite() && steps > 0.0 {
        steps as u64
    } else {
        0
    };
    let start = Extreme {
        value: signal.displacement_m(0.0),
        at_t_s: 0.0,
    };
    let mut env = MotionEnvelope {
        max_displacement_m: start,
        min_displacement_m: start,
        peak_velocity_mps: Extreme {
            value: 0.0,
            at_t_s: 0.0,
        },
        peak_acceleration_mps2: Extreme {
            value: 0.0,
            at_t_s: 0.0,
        },
        start_velocity_mps: signal.velocity_mps(0.0),
        end_velocity_mps: signal.velocity_mps(duration_s),
        duration_s,
        rate_hz,
    };
    let times = (0..=steps)
        .map(|i| i as f64 / check_rate_hz)
        .chain(std::iter::once(duration_s));
    for t in times {
        let state = signal.kinematics(t);
        let x = state.displacement_m;
        if beyond(x, env.max_displacement_m.value, false) {
            env.max_displacement_m = Extreme {
                value: x,
                at_t_s: t,
            };
        }
        if beyond(x, env.min_displacement_m.value, true) {
            env.min_displacement_m = Extreme {
                value: x,
                at_t_s: t,
            };
        }
        let v = state.velocity_mps;
        if beyond(v.abs(), env.peak_velocity_mps.value.abs(), false) {
            env.peak_velocity_mps = Extreme {
                value: v,
                at_t_s: t,
            };
        }
        let a = state.acceleration_mps2;
        if beyond(a.abs(), env.peak_acceleration_mps2.value.abs(), false) {
            env.peak_acceleration_mps2 = Extreme {
                value: a,
                at_t_s: t,
            };
        }
    }
    env
}

/// Whether `candidate` is a new extreme over `current` (above it, or below it with `below`).
/// A NaN is the worst value of all, so a broken signal is never waved through.
fn beyond(candidate: f64, current: f64, below: bool) -> bool {
    if current.is_nan() {
        return false;
    }
    if candidate.is_nan() {
        return true;
    }
    if below {
        candidate < current
    } else {
        candidate > current
    }
}

/// Whether `required` (magnitude) passes `allowed`; NaN never does.
fn exceeds(required: f64, allowed: f64) -> bool {
    required.is_nan() || required.abs() > allowed.abs() * (1.0 + TOLERANCE)
}

impl MotionEnvelope {
    /// Every limit the motion breaks, in the order stroke, velocity, acceleration, start, end.
    pub fn violations(&self, limits: &ActuatorLimits) -> Vec<FeasibilityError> {
        let error = |limit, required, allowed, at_t_s| FeasibilityError {
            limit,
            required,
            allowed,
            at_t_s,
            limits: *limits,
            rate_hz: self.rate_hz,
        };
        let mut out = Vec::new();
        let (hi, lo) = (self.max_displacement_m, self.min_displacement_m);
        if hi.value.is_nan() || hi.value > limits.extend_m() * (1.0 + TOLERANCE) + 1e-12 {
            out.push(error(
                Limit::StrokeExtend,
                hi.value,
                limits.extend_m(),
                hi.at_t_s,
            ));
        }
        if lo.value.is_nan() || lo.value < limits.retract_m() * (1.0 + TOLERANCE) - 1e-12 {
            out.push(error(
                Limit::StrokeRetract,
                lo.value,
                limits.retract_m(),
                lo.at_t_s,
            ));
        }
        let peaks = [
            (
                Limit::Velocity,
                self.peak_velocity_mps,
                limits.max_velocity_mps,
            ),
            (
                Limit::Acceleration,
                self.peak_acceleration_mps2,
                limits.max_acceleration_mps2,
            ),
        ];
        for (limit, peak, allowed) in peaks {
            if exceeds(peak.value, allowed) {
                out.push(error(limit, peak.value.abs(), allowed, peak.at_t_s));
            }
        }
        // From rest, one control period at full acceleration.
        let reachable_mps = limits.max_acceleration_mps2 / self.rate_hz;
        if exceeds(self.start_velocity_mps, reachable_mps) {
            out.push(error(
                Limit::StartAtRest,
                self.start_velocity_mps.abs(),
                reachable_mps,
                0.0,
            ));
        }
        if exceeds(self.end_velocity_mps, reachable_mps) {
            out.push(error(
                Limit::EndAtRest,
                self.end_velocity_mps.abs(),
                reachable_mps,
                self.duration_s,
            ));
        }
        out
    }
}

/// Checks `signal` against `limits` for commanding at `rate_hz`: its motion envelope if the
/// actuator can follow it, else the first limit it breaks (see [`MotionEnvelope::violations`]
/// for all of them). `limits` are assumed valid (see its [`Validate`]).
pub fn check_feasibility<S: Signal + ?Sized>(
    signal: &S,
    limits: &ActuatorLimits,
    rate_hz: f64,
) -> Result<MotionEnvelope, FeasibilityError> {
    let envelope = motion_envelope(signal, rate_hz);
    match envelope.violations(limits).into_iter().next() {
        Some(e) => Err(e),
        None => Ok(envelope),
    }
}
