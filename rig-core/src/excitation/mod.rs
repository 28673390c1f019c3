//! Excitation signals: what the actuator is asked to do, as pure functions of time.
//!
//! Displacements are relative to the actuator's home position, in metres. Every signal is a plain
//! value built once (the road profile synthesised, the drive file read and its slopes computed,
//! all up front) and then evaluated cheaply at any time: the run engine calls it at the 1 kHz control rate
//! and sim-rig at every integration step.
//!
//! - [`Step`], [`Sine`], [`Sweep`]: closed forms, exact derivatives.
//! - [`Road`]: an ISO 8608 road profile (classes A to H, see [`iso8608`]) driven at a speed.
//! - [`Replay`]: a drive file (`t_s,displacement_m` CSV) through a monotone cubic that never
//!   leaves its samples' range.
//! - [`Fade`] / [`Faded`]: raised-cosine fade in and out for any signal, so that motion starts and
//!   ends at rest at home.
//! - [`ExcitationSpec`]: the TOML form (`kind = "road"`, `class = "D"`, ...), validated, built into
//!   an [`Excitation`] by [`ExcitationSpec::build`].
//! - [`check_feasibility`]: refuses a signal the actuator cannot follow (stroke, velocity,
//!   acceleration), before any motion.
//! - [`sample`], [`SignalStats`], [`fit_road`]: sampling at a rate, figures, and the ISO 8608
//!   class a profile's spectrum fits.

mod fade;
mod feasibility;
mod hermite;
pub mod iso8608;
mod pchip;
mod replay;
mod road;
mod road_fit;
mod sample;
mod sine;
mod spec;
pub mod spectrum;
mod step;
mod sweep;
mod validation;
mod waveform;

pub use fade::{Fade, Faded};
pub use feasibility::{
    ActuatorLimits, CHECK_OVERSAMPLING, Extreme, FeasibilityError, Limit, MotionEnvelope,
    check_feasibility, motion_envelope,
};
pub use hermite::UniformHermite;
pub use iso8608::{Band, RoadClass};
pub use replay::{DriveSamples, Replay, ReplaySpec, parse_drive_csv};
pub use road::{Road, RoadMethod, RoadSpec};
pub use road_fit::{FitError, RoadFit, fit_road};
pub use sample::{Samples, SignalStats, sample};
pub use sine::{Sine, SineSpec};
pub use spec::{BuildContext, ExcitationSpec};
pub use step::{Step, StepSpec};
pub use sweep::{Sweep, SweepLaw, SweepSpec};
pub use validation::{DriveFileError, ExcitationError};
pub use waveform::{Excitation, Waveform};

/// A displacement signal for the actuator: deterministic, a pure function of time since the start
/// of the excitation. Times outside `0..=duration_s()` hold the end values.
pub trait Signal: Send + Sync {
    /// Actuator displacement in metres at `t_s` seconds.
    fn displacement_m(&self, t_s: f64) -> f64;
    /// Its first time derivative, m/s.
    fn velocity_mps(&self, t_s: f64) -> f64;
    /// Its second time derivative, m/s^2.
    fn acceleration_mps2(&self, t_s: f64) -> f64;
    /// Length of the excitation in seconds.
    fn duration_s(&self) -> f64;

    /// Displacement, velocity and acceleration at once: what sampling and the feasibility check
    /// need. Precomputed signals override it to locate and evaluate their interpolant once.
    fn kinematics(&self, t_s: f64) -> Kinematics {
        Kinematics {
            displacement_m: self.displacement_m(t_s),
            velocity_mps: self.velocity_mps(t_s),
            acceleration_mps2: self.acceleration_mps2(t_s),
        }
    }
}

/// A signal's state at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Displacement from home in m, positive as the signal's own sign (see [`Signal::displacement_m`]).
    pub displacement_m: f64,
    /// Velocity in m/s; zero outside the signal's duration.
    pub velocity_mps: f64,
    /// Acceleration in m/s^2; zero outside the signal's duration.
    pub acceleration_mps2: f64,
}

/// The length of a step, sine or road whose spec gives none, s.
pub const DEFAULT_DURATION_S: f64 = 10.0;

/// [`DEFAULT_DURATION_S`], for the specs' `#[serde(default = ...)]`.
pub(crate) fn default_duration_s() -> f64 {
    DEFAULT_DURATION_S
}

/// Where a signal that is defined on `0..=duration_s` is evaluated at `t_s`: inside, the time
/// itself; outside, the end it holds, and motion (velocity, acceleration) there is zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum At {
    Inside(f64),
    Held(f64),
}

pub(crate) fn at(t_s: f64, duration_s: f64) -> At {
    if t_s < 0.0 {
        At::Held(0.0)
    } else if t_s > duration_s {
        At::Held(duration_s)
    } else {
        At::Inside(t_s)
    }
}
