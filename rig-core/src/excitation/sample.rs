//! A signal sampled at a rate, and the figures `rigd signal --stats` prints about it.

use super::Signal;
use crate::metrics::{peak_abs, rms};

/// A signal at `t_k = k / rate_hz`, `k = 0..=floor(duration * rate)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    /// The sampling rate in Hz.
    pub rate_hz: f64,
    /// Sample times in s from the start of the signal, `k / rate_hz`.
    pub t_s: Vec<f64>,
    /// Displacement in m at each time.
    pub displacement_m: Vec<f64>,
    /// Velocity in m/s at each time.
    pub velocity_mps: Vec<f64>,
    /// Acceleration in m/s^2 at each time.
    pub acceleration_mps2: Vec<f64>,
}

impl Samples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// True when there are no samples (a rate that is not a positive number).
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }
}

/// Samples `signal` at `rate_hz` over its duration (both ends included when the duration is a
/// whole number of periods). Times are `k / rate_hz`, never accumulated, so they do not drift.
/// A rate that is not a positive number gives no samples.
pub fn sample<S: Signal + ?Sized>(signal: &S, rate_hz: f64) -> Samples {
    // The tolerance keeps the end sample of a 10 s signal at 1 kHz despite rounding.
    let last = (signal.duration_s() * rate_hz + 1e-6).floor();
    let count = if last.is_finite() && last >= 0.0 && rate_hz > 0.0 {
        last as usize + 1
    } else {
        0
    };
    let mut out = Samples {
        rate_hz,
        t_s: Vec::with_capacity(count),
        displacement_m: Vec::with_capacity(count),
        velocity_mps: Vec::with_capacity(count),
        acceleration_mps2: Vec::with_capacity(count),
    };
    for k in 0..count {
        let t = k as f64 / rate_hz;
        let state = signal.kinematics(t);
        out.t_s.push(t);
        out.displacement_m.push(state.displacement_m);
        out.velocity_mps.push(state.velocity_mps);
        out.acceleration_mps2.push(state.acceleration_mps2);
    }
    out
}

/// Figures over a sampled signal (in `rigd signal --json`, docs/cli-json.md).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SignalStats {
    /// Number of samples the figures are over.
    pub samples: usize,
    /// RMS of the displacement in m.
    pub rms_displacement_m: f64,
    /// Largest absolute displacement in m.
    pub peak_displacement_m: f64,
    /// Smallest (most negative) displacement in m; +infinity for no samples.
    pub min_displacement_m: f64,
    /// Largest displacement in m; -infinity for no samples.
    pub max_displacement_m: f64,
    /// Largest absolute velocity in m/s.
    pub peak_velocity_mps: f64,
    /// Largest absolute acceleration in m/s^2.
    pub peak_acceleration_mps2: f64,
}

impl SignalStats {
    /// The figures over `samples`.
    pub fn of(samples: &Samples) -> Self {
        let x = &samples.displacement_m;
        SignalStats {
            samples: samples.len(),
            rms_displacement_m: rms(x),
            peak_displacement_m: peak_abs(x),
            min_displacement_m: x.iter().copied().fold(f64::INFINITY, f64::min),
            max_displacement_m: x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            peak_velocity_mps: peak_abs(&samples.velocity_mps),
            peak_acceleration_mps2: peak_abs(&samples.acceleration_mps2),
        }
    }
}
