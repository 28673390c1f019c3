//! The step: hold a level, then rise by a height with a raised-cosine rise a servo actuator can
//! follow (an ideal step would need infinite velocity), then hold.
//!
//! `x(t) = hold + h (1 - cos(pi s)) / 2`, `s = (t - start) / T_rise` clamped to `0..=1`.
//! Peak velocity `pi h / (2 T_rise)` at mid-rise, peak acceleration `pi^2 h / (2 T_rise^2)` at
//! both ends of the rise. The rise attenuates content at frequency `f` by
//! `|cos(pi f T) / (1 - (2 f T)^2)|` relative to an ideal step: with the default `T = 0.05 s` that
//! is -0.7 dB at the bench's wheel-hop mode (`sqrt(k_t / m_u) / 2 pi` = 5.9 Hz for 650 kN/m and
//! 470 kg) and nothing at the 1-2 Hz body mode, so the response is the step response the paper
//! means; `T = 0.1 s` would already lose 3 dB at wheel hop.

use super::validation::{check_finite, check_non_negative, check_positive, check_span};
use super::{Fade, Signal};
use crate::config::{Issue, Validate, join_path};
use std::f64::consts::PI;

/// A raised-cosine step. Build with [`Step::new`]; parameters validated by the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Level held before the step, in m from home.
    pub hold_m: f64,
    /// How far the step rises, in m; negative steps down.
    pub height_m: f64,
    /// When the rise begins, in s from the start of the excitation.
    pub start_s: f64,
    /// Length of the raised-cosine rise in s; positive.
    pub rise_time_s: f64,
    /// Length of the whole excitation in s; at least `start_s + rise_time_s`.
    pub duration_s: f64,
}

impl Step {
    /// The default hold before the step: one second, so a recording has a settled baseline
    /// (for overshoot and settling figures) before the step, after the ramp to start.
    pub const DEFAULT_START_S: f64 = 1.0;
    /// The default rise time, see the module documentation for why 0.05 s.
    pub const DEFAULT_RISE_TIME_S: f64 = 0.05;

    /// A step from `hold_m` by `height_m`, rising from `start_s` over `rise_time_s`, lasting
    /// `duration_s` (in m and s; see the fields).
    pub fn new(
        hold_m: f64,
        height_m: f64,
        start_s: f64,
        rise_time_s: f64,
        duration_s: f64,
    ) -> Self {
        Self {
            hold_m,
            height_m,
            start_s,
            rise_time_s,
            duration_s,
        }
    }

    /// Phase through the rise, `0..=1`, and whether `t_s` is strictly inside it.
    fn phase(&self, t_s: f64) -> (f64, bool) {
        let s = (t_s - self.start_s) / self.rise_time_s;
        if s <= 0.0 {
            (0.0, false)
        } else if s >= 1.0 {
            (1.0, false)
        } else {
            (s, true)
        }
    }
}

impl Signal for Step {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let (s, _) = self.phase(t_s.min(self.duration_s));
        self.hold_m + self.height_m * 0.5 * (1.0 - (PI * s).cos())
    }

    fn velocity_mps(&self, t_s: f64) -> f64 {
        match self.phase(t_s) {
            (s, true) if t_s <= self.duration_s => {
                self.height_m * 0.5 * PI / self.rise_time_s * (PI * s).sin()
            }
            _ => 0.0,
        }
    }

    /// Inside the rise, including its end points where the raised cosine's acceleration is
    /// largest (so a check sampled exactly there sees the peak); zero outside.
    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        let s = (t_s - self.start_s) / self.rise_time_s;
        if !(0.0..=1.0).contains(&s) || t_s > self.duration_s || t_s < 0.0 {
            return 0.0;
        }
        let k = PI / self.rise_time_s;
        self.height_m * 0.5 * k * k * (PI * s).cos()
    }

    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// `kind = "step"`: hold `hold_m` until `start_s`, rise by `height_m` over `rise_time_s`, hold.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepSpec {
    /// How far the step rises, in m; negative steps down.
    pub height_m: f64,
    /// Level held before the step, in m from home; default 0.
    #[serde(default)]
    pub hold_m: f64,
    /// When the rise begins, in s; default 1 s ([`Step::DEFAULT_START_S`]).
    #[serde(default = "default_start_s")]
    pub start_s: f64,
    /// Length of the rise in s; default 0.05 s ([`Step::DEFAULT_RISE_TIME_S`]).
    #[serde(default = "default_rise_time_s")]
    pub rise_time_s: f64,
    /// Length of the excitation in s; default 10 s; must not end before the rise does.
    #[serde(default = "super::default_duration_s")]
    pub duration_s: f64,
    /// Raised-cosine fade-in length in s; default 0.
    #[serde(default)]
    pub fade_in_s: f64,
    /// Raised-cosine fade-out length in s; default 0.
    #[serde(default)]
    pub fade_out_s: f64,
}

fn default_start_s() -> f64 {
    Step::DEFAULT_START_S
}
fn default_rise_time_s() -> f64 {
    Step::DEFAULT_RISE_TIME_S
}

impl StepSpec {
    /// A step of `height_m` with the defaults: from 0, at 1 s, 0.05 s rise, 10 s long, no fades.
    pub fn new(height_m: f64) -> Self {
        Self {
            height_m,
            hold_m: 0.0,
            start_s: default_start_s(),
            rise_time_s: default_rise_time_s(),
            duration_s: super::default_duration_s(),
            fade_in_s: 0.0,
            fade_out_s: 0.0,
        }
    }

    /// The step the spec describes (unfaded; [`super::ExcitationSpec::build`] adds the fades).
    pub fn signal(&self) -> Step {
        Step::new(
            self.hold_m,
            self.height_m,
            self.start_s,
            self.rise_time_s,
            self.duration_s,
        )
    }

    /// The spec's fade-in and fade-out.
    pub fn fade(&self) -> Fade {
        Fade::new(self.fade_in_s, self.fade_out_s)
    }
}

impl Validate for StepSpec {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        check_finite(path, "height_m", self.height_m, issues);
        check_finite(path, "hold_m", self.hold_m, issues);
        check_non_negative(path, "start_s", self.start_s, issues);
        check_positive(path, "rise_time_s", self.rise_time_s, issues);
        let end_s = self.start_s + self.rise_time_s;
        if end_s.is_finite() && self.duration_s.is_finite() && end_s > self.duration_s {
            issues.push(Issue::new(
                join_path(path, "duration_s"),
                format!(
                    "{} s ends before the rise does (start_s {} + rise_time_s {} = {end_s} s)",
                    self.duration_s, self.start_s, self.rise_time_s
                ),
            ));
        }
        check_span(path, self.duration_s, self.fade(), issues);
    }
}
