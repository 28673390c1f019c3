//! A signal sampled at a rate, and the figures `rigd signal --stats` prints about it.

use super::Signal;
use crate::metrics::{peak_abs, rms};

/// A signal at `t_k = k / rate_hz`, `k = 0..=floor(duration * rate)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    pub rate_hz: f64,
    pub t_s: Vec<f64>,
    pub displacement_m: Vec<f64>,
    pub velocity_mps: Vec<f64>,
    pub acceleration_mps2: Vec<f64>,
}

impl Samples {
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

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

/// Figures over a sampled signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalStats {
    pub samples: usize,
    pub rms_displacement_m: f64,
    pub peak_displacement_m: f64,
    pub min_displacement_m: f64,
    pub max_displacement_m: f64,
    pub peak_velocity_mps: f64,
    pub peak_acceleration_mps2: f64,
}

impl SignalStats {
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
