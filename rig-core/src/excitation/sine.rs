//! The sine: `x(t) = A sin(2 pi f t + phase)` for the excitation's duration, exact derivatives.
//! It starts moving at `A 2 pi f cos(phase)`, so it needs a fade-in to start from rest (see
//! [`super::Fade`]); the paper's section 2.1.2 excitation is 0.05 m at 3 Hz.

use super::validation::{check_finite, check_non_negative, check_positive, check_span};
use super::{At, Fade, Signal, at};
use crate::config::{Issue, Validate};
use std::f64::consts::PI;

/// A sine of constant amplitude and frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Sine {
    /// Amplitude in m (half the peak-to-peak displacement).
    pub amplitude_m: f64,
    /// Frequency in Hz.
    pub frequency_hz: f64,
    /// Phase at `t = 0`, in radians.
    pub phase_rad: f64,
    /// Length in s; the signal holds its end value after it.
    pub duration_s: f64,
}

impl Sine {
    /// A sine of `amplitude_m` at `frequency_hz` with phase `phase_rad`, lasting `duration_s`.
    pub fn new(amplitude_m: f64, frequency_hz: f64, phase_rad: f64, duration_s: f64) -> Self {
        Self {
            amplitude_m,
            frequency_hz,
            phase_rad,
            duration_s,
        }
    }

    fn omega(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }

    fn angle(&self, t_s: f64) -> f64 {
        self.omega() * t_s + self.phase_rad
    }
}

impl Signal for Sine {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let (At::Inside(t) | At::Held(t)) = at(t_s, self.duration_s);
        self.amplitude_m * self.angle(t).sin()
    }

    fn velocity_mps(&self, t_s: f64) -> f64 {
        match at(t_s, self.duration_s) {
            At::Inside(t) => self.amplitude_m * self.omega() * self.angle(t).cos(),
            At::Held(_) => 0.0,
        }
    }

    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        match at(t_s, self.duration_s) {
            At::Inside(t) => -self.amplitude_m * self.omega().powi(2) * self.angle(t).sin(),
            At::Held(_) => 0.0,
        }
    }

    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// `kind = "sine"`: `amplitude_m sin(2 pi frequency_hz t + phase_deg)`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Amplitude in m, 0 or more.
    pub amplitude_m: f64,
    /// Frequency in Hz, positive and below half the control rate.
    pub frequency_hz: f64,
    /// Phase at `t = 0` in degrees; default 0.
    #[serde(default)]
    pub phase_deg: f64,
    /// Length in s; default 10 s.
    #[serde(default = "super::default_duration_s")]
    pub duration_s: f64,
    /// Raised-cosine fade-in length in s; default 0. A sine with a non-zero phase or any motion at
    /// `t = 0` needs one to start from rest.
    #[serde(default)]
    pub fade_in_s: f64,
    /// Raised-cosine fade-out length in s; default 0.
    #[serde(default)]
    pub fade_out_s: f64,
}

impl SineSpec {
    /// A sine with zero phase, 10 s long, no fades.
    pub fn new(amplitude_m: f64, frequency_hz: f64) -> Self {
        Self {
            amplitude_m,
            frequency_hz,
            phase_deg: 0.0,
            duration_s: super::default_duration_s(),
            fade_in_s: 0.0,
            fade_out_s: 0.0,
        }
    }

    /// The sine the spec describes, phase in radians (unfaded; [`super::ExcitationSpec::build`] adds
    /// the fades).
    pub fn signal(&self) -> Sine {
        Sine::new(
            self.amplitude_m,
            self.frequency_hz,
            self.phase_deg.to_radians(),
            self.duration_s,
        )
    }

    /// The spec's fade-in and fade-out.
    pub fn fade(&self) -> Fade {
        Fade::new(self.fade_in_s, self.fade_out_s)
    }
}

impl Validate for SineSpec {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        check_non_negative(path, "amplitude_m", self.amplitude_m, issues);
        check_positive(path, "frequency_hz", self.frequency_hz, issues);
        check_finite(path, "phase_deg", self.phase_deg, issues);
        check_span(path, self.duration_s, self.fade(), issues);
    }
}
