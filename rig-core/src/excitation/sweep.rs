//! The sine sweep (chirp) for frequency-response work: constant displacement amplitude, the
//! instantaneous frequency running from `f0` to `f1` over the duration `D`, linearly or
//! logarithmically (equal time per octave).
//!
//! `x = A sin(phi(t))`, `phi' = 2 pi f(t)`:
//! - linear: `f(t) = f0 + (f1 - f0) t / D`, `phi = 2 pi (f0 t + (f1 - f0) t^2 / (2 D))`;
//! - logarithmic: `f(t) = f0 k^(t/D)`, `k = f1 / f0`, `phi = 2 pi f0 D (k^(t/D) - 1) / ln k`.
//!
//! Velocity `A phi' cos phi`, acceleration `A (phi'' cos phi - phi'^2 sin phi)`, exact.

use super::validation::{check_non_negative, check_positive, check_span};
use super::{At, Fade, Signal, at};
use crate::config::{Issue, Validate};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the instantaneous frequency runs from start to end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepLaw {
    /// `f(t) = f0 + (f1 - f0) t / D`: equal time per hertz.
    Linear,
    /// `f(t) = f0 (f1 / f0)^(t / D)`: equal time per octave (`"log"` in TOML too).
    #[serde(alias = "log")]
    Logarithmic,
}

/// A constant-amplitude sine sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Displacement amplitude in m, constant over the sweep.
    pub amplitude_m: f64,
    /// Instantaneous frequency at `t = 0`, Hz.
    pub start_frequency_hz: f64,
    /// Instantaneous frequency at the end, Hz; above or below the start.
    pub end_frequency_hz: f64,
    /// How the frequency runs from start to end.
    pub law: SweepLaw,
    /// Length in s.
    pub duration_s: f64,
}

impl Sweep {
    /// A sweep of `amplitude_m` from `start_frequency_hz` to `end_frequency_hz` over `duration_s`.
    pub fn new(
        amplitude_m: f64,
        start_frequency_hz: f64,
        end_frequency_hz: f64,
        law: SweepLaw,
        duration_s: f64,
    ) -> Self {
        Self {
            amplitude_m,
            start_frequency_hz,
            end_frequency_hz,
            law,
            duration_s,
        }
    }

    /// Instantaneous frequency in Hz at `t_s` (inside the sweep).
    pub fn frequency_hz(&self, t_s: f64) -> f64 {
        let (f0, f1, d) = (
            self.start_frequency_hz,
            self.end_frequency_hz,
            self.duration_s,
        );
        match self.law {
            SweepLaw::Linear => f0 + (f1 - f0) * t_s / d,
            SweepLaw::Logarithmic => f0 * (f1 / f0).powf(t_s / d),
        }
    }

    /// `(phi, phi', phi'')` at `t_s`.
    fn phase(&self, t_s: f64) -> (f64, f64, f64) {
        let (f0, f1, d) = (
            self.start_frequency_hz,
            self.end_frequency_hz,
            self.duration_s,
        );
        let f = self.frequency_hz(t_s);
        match self.law {
            SweepLaw::Linear => {
                let rate = (f1 - f0) / d;
                (
                    2.0 * PI * (f0 * t_s + 0.5 * rate * t_s * t_s),
                    2.0 * PI * f,
                    2.0 * PI * rate,
                )
            }
            SweepLaw::Logarithmic => {
                let ln_k = (f1 / f0).ln();
                if ln_k == 0.0 {
                    // f1 == f0: a plain sine (the closed form's limit).
                    return (2.0 * PI * f0 * t_s, 2.0 * PI * f0, 0.0);
                }
                (
                    2.0 * PI * d * (f - f0) / ln_k,
                    2.0 * PI * f,
                    2.0 * PI * f * ln_k / d,
                )
            }
        }
    }
}

impl Signal for Sweep {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let (At::Inside(t) | At::Held(t)) = at(t_s, self.duration_s);
        self.amplitude_m * self.phase(t).0.sin()
    }

    fn velocity_mps(&self, t_s: f64) -> f64 {
        let At::Inside(t) = at(t_s, self.duration_s) else {
            return 0.0;
        };
        let (phi, dphi, _) = self.phase(t);
        self.amplitude_m * dphi * phi.cos()
    }

    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        let At::Inside(t) = at(t_s, self.duration_s) else {
            return 0.0;
        };
        let (phi, dphi, ddphi) = self.phase(t);
        let (sin, cos) = phi.sin_cos();
        self.amplitude_m * (ddphi * cos - dphi * dphi * sin)
    }

    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// `kind = "sweep"`: `amplitude_m` from `start_frequency_hz` to `end_frequency_hz` over
/// `duration_s`, `law = "linear"` or `"logarithmic"` (`"log"`, the default).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Displacement amplitude in m, 0 or more.
    pub amplitude_m: f64,
    /// Frequency at the start in Hz; positive.
    pub start_frequency_hz: f64,
    /// Frequency at the end in Hz; positive; the higher of the two must be below half the control
    /// rate.
    pub end_frequency_hz: f64,
    /// Length in s; positive.
    pub duration_s: f64,
    /// How the frequency runs; default `"logarithmic"`.
    #[serde(default = "default_law")]
    pub law: SweepLaw,
    /// Raised-cosine fade-in length in s; default 0.
    #[serde(default)]
    pub fade_in_s: f64,
    /// Raised-cosine fade-out length in s; default 0.
    #[serde(default)]
    pub fade_out_s: f64,
}

fn default_law() -> SweepLaw {
    SweepLaw::Logarithmic
}

impl SweepSpec {
    /// The sweep the spec describes (unfaded; [`super::ExcitationSpec::build`] adds the fades).
    pub fn signal(&self) -> Sweep {
        Sweep::new(
            self.amplitude_m,
            self.start_frequency_hz,
            self.end_frequency_hz,
            self.law,
            self.duration_s,
        )
    }

    /// The spec's fade-in and fade-out.
    pub fn fade(&self) -> Fade {
        Fade::new(self.fade_in_s, self.fade_out_s)
    }
}

impl Validate for SweepSpec {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        check_non_negative(path, "amplitude_m", self.amplitude_m, issues);
        check_positive(path, "start_frequency_hz", self.start_frequency_hz, issues);
        check_positive(path, "end_frequency_hz", self.end_frequency_hz, issues);
        check_span(path, self.duration_s, self.fade(), issues);
    }
}
