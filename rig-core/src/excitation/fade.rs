//! Fades: a raised-cosine envelope that ramps any signal in from home at rest and out to home at
//! rest, so motion never starts or ends with a jump in position or velocity.
//!
//! The faded signal is `y = w x` with `w` rising as `(1 - cos(pi t / T_in)) / 2` over the first
//! `T_in` seconds and falling the same way over the last `T_out`. `w` and `w'` are zero at the ends
//! and `w = 1`, `w' = 0` where the fades meet the signal, so `y` and `y'` are continuous everywhere
//! and zero at both ends. The acceleration jumps by `w'' x`, finite (`pi^2 / (2 T^2) * x`), at the
//! joints; it is included in what [`Signal::acceleration_mps2`] returns, so the feasibility check
//! sees it.

use super::{At, Kinematics, Signal, at};
use std::f64::consts::PI;

/// Fade-in and fade-out lengths in seconds; zero means no fade at that end.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fade {
    /// Length of the raised-cosine fade-in in s, 0 or more.
    pub fade_in_s: f64,
    /// Length of the raised-cosine fade-out in s, 0 or more; with `fade_in_s`, no longer than the
    /// signal.
    pub fade_out_s: f64,
}

impl Fade {
    /// No fade at either end.
    pub const NONE: Fade = Fade::new(0.0, 0.0);

    /// A fade-in of `fade_in_s` and a fade-out of `fade_out_s`, s.
    pub const fn new(fade_in_s: f64, fade_out_s: f64) -> Self {
        Self {
            fade_in_s,
            fade_out_s,
        }
    }

    /// The envelope `(w, w', w'')` at `t_s` for a signal lasting `duration_s`.
    pub fn envelope(&self, t_s: f64, duration_s: f64) -> (f64, f64, f64) {
        if self.fade_in_s > 0.0 && t_s < self.fade_in_s {
            rise(t_s.max(0.0), self.fade_in_s, 1.0)
        } else if self.fade_out_s > 0.0 && t_s > duration_s - self.fade_out_s {
            // Mirror image of the rise: time runs backwards from the end, so w' changes sign.
            rise((duration_s - t_s).max(0.0), self.fade_out_s, -1.0)
        } else {
            (1.0, 0.0, 0.0)
        }
    }
}

/// Raised cosine rising from 0 to 1 over `len_s`, at `s` seconds into it; `dir = -1` when time
/// runs the other way.
fn rise(s: f64, len_s: f64, dir: f64) -> (f64, f64, f64) {
    let k = PI / len_s;
    let (sin, cos) = (k * s).sin_cos();
    (0.5 * (1.0 - cos), dir * 0.5 * k * sin, 0.5 * k * k * cos)
}

/// A signal with a fade in and out applied (product rule for the derivatives).
#[derive(Debug, Clone, PartialEq)]
pub struct Faded<S> {
    signal: S,
    fade: Fade,
}

impl<S: Signal> Faded<S> {
    /// `fade` lengths must be non-negative and fit in the signal's duration together; the spec's
    /// validation checks that for built excitations.
    pub fn new(signal: S, fade: Fade) -> Self {
        Self { signal, fade }
    }

    /// The signal before fading.
    pub fn inner(&self) -> &S {
        &self.signal
    }

    /// The fade lengths applied.
    pub fn fade(&self) -> Fade {
        self.fade
    }
}

impl<S: Signal> Signal for Faded<S> {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let d = self.signal.duration_s();
        let t = match at(t_s, d) {
            At::Inside(t) | At::Held(t) => t,
        };
        let (w, _, _) = self.fade.envelope(t, d);
        w * self.signal.displacement_m(t)
    }

    fn velocity_mps(&self, t_s: f64) -> f64 {
        let d = self.signal.duration_s();
        let At::Inside(t) = at(t_s, d) else {
            return 0.0;
        };
        let (w, dw, _) = self.fade.envelope(t, d);
        dw * self.signal.displacement_m(t) + w * self.signal.velocity_mps(t)
    }

    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        let d = self.signal.duration_s();
        let At::Inside(t) = at(t_s, d) else {
            return 0.0;
        };
        let (w, dw, ddw) = self.fade.envelope(t, d);
        let s = &self.signal;
        ddw * s.displacement_m(t) + 2.0 * dw * s.velocity_mps(t) + w * s.acceleration_mps2(t)
    }

    fn duration_s(&self) -> f64 {
        self.signal.duration_s()
    }

    fn kinematics(&self, t_s: f64) -> Kinematics {
        let d = self.signal.duration_s();
        let (At::Inside(t) | At::Held(t)) = at(t_s, d);
        let k = self.signal.kinematics(t);
        let (w, dw, ddw) = self.fade.envelope(t, d);
        let x = w * k.displacement_m;
        if let At::Held(_) = at(t_s, d) {
            return Kinematics {
                displacement_m: x,
                ..Kinematics::default()
            };
        }
        Kinematics {
            displacement_m: x,
            velocity_mps: dw * k.displacement_m + w * k.velocity_mps,
            acceleration_mps2: ddw * k.displacement_m
                + 2.0 * dw * k.velocity_mps
                + w * k.acceleration_mps2,
        }
    }
}
