//! Helpers shared by the model tests: the shipped suspension files, and excitation signals written
//! out here in closed form so that the tests do not depend on anything but the model.
#![allow(dead_code)]

use std::f64::consts::PI;
use std::path::PathBuf;

use rig_core::excitation::Signal;
use sim_rig::model::{Form, QuarterCar, RunSettings, SuspensionParams};

pub fn suspension_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../rig-configs/suspensions")
        .join(format!("{name}.toml"))
}

pub fn load(name: &str) -> SuspensionParams {
    SuspensionParams::load(&suspension_path(name)).expect("shipped suspension file loads")
}

/// The paper protocol's run: 10 s sampled at 1 kHz, the default substep.
pub fn settings_10s(form: Form) -> RunSettings {
    RunSettings {
        form,
        duration_s: 10.0,
        rate_hz: 1000.0,
        max_step_s: QuarterCar::DEFAULT_MAX_STEP_S,
    }
}

/// Sine `amplitude_m sin(2 pi f t)` for `duration_s`.
pub struct Sine {
    pub amplitude_m: f64,
    pub frequency_hz: f64,
    pub duration_s: f64,
}

impl Signal for Sine {
    fn displacement_m(&self, t_s: f64) -> f64 {
        self.amplitude_m * (2.0 * PI * self.frequency_hz * t_s).sin()
    }
    fn velocity_mps(&self, t_s: f64) -> f64 {
        let w = 2.0 * PI * self.frequency_hz;
        self.amplitude_m * w * (w * t_s).cos()
    }
    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        let w = 2.0 * PI * self.frequency_hz;
        -self.amplitude_m * w * w * (w * t_s).sin()
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// Step of `height_m` starting at `start_s`, rising along a raised cosine over `rise_s`.
pub struct Step {
    pub height_m: f64,
    pub start_s: f64,
    pub rise_s: f64,
    pub duration_s: f64,
}

impl Signal for Step {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let s = ((t_s - self.start_s) / self.rise_s).clamp(0.0, 1.0);
        self.height_m * 0.5 * (1.0 - (PI * s).cos())
    }
    fn velocity_mps(&self, t_s: f64) -> f64 {
        let s = (t_s - self.start_s) / self.rise_s;
        if (0.0..=1.0).contains(&s) {
            self.height_m * 0.5 * PI / self.rise_s * (PI * s).sin()
        } else {
            0.0
        }
    }
    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        let s = (t_s - self.start_s) / self.rise_s;
        if (0.0..=1.0).contains(&s) {
            self.height_m * 0.5 * (PI / self.rise_s).powi(2) * (PI * s).cos()
        } else {
            0.0
        }
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}

/// ISO 8608 road of class geometric mean `gd_n0_m3` at n0 = 0.1 cycles/m, by harmonic
/// superposition over 0.011-2.83 cycles/m with phases from a small deterministic generator,
/// evaluated on a 1 kHz grid and interpolated with cubic Hermite segments through the exact
/// position and velocity (the tests need a reproducible broadband input with the standard's
/// spectrum, independent of the excitation library).
pub struct Road {
    rate_hz: f64,
    w_m: Vec<f64>,
    w_dot_mps: Vec<f64>,
    duration_s: f64,
}

impl Road {
    pub fn class_d(speed_mps: f64, duration_s: f64, seed: u64) -> Self {
        Self::new(1024e-6, speed_mps, duration_s, seed)
    }

    pub fn new(gd_n0_m3: f64, speed_mps: f64, duration_s: f64, seed: u64) -> Self {
        let (n_lo, n_hi, harmonics) = (0.011, 2.83, 400);
        let dn = (n_hi - n_lo) / harmonics as f64;
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut uniform = || {
            // xorshift64*: deterministic, good enough for phases.
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(2685821657736338717) >> 11) as f64 / (1u64 << 53) as f64
        };
        let parts: Vec<(f64, f64, f64)> = (0..harmonics)
            .map(|i| {
                let n = n_lo + (i as f64 + 0.5) * dn;
                let g = gd_n0_m3 * (n / 0.1).powi(-2);
                let amplitude = (2.0 * g * dn).sqrt();
                (amplitude, 2.0 * PI * n * speed_mps, 2.0 * PI * uniform())
            })
            .collect();
        let rate_hz = 1000.0;
        let samples = (duration_s * rate_hz) as usize + 2;
        let mut w_m = Vec::with_capacity(samples);
        let mut w_dot_mps = Vec::with_capacity(samples);
        for k in 0..samples {
            let t = k as f64 / rate_hz;
            let (mut w, mut v) = (0.0, 0.0);
            for &(a, omega, phase) in &parts {
                let (s, c) = (omega * t + phase).sin_cos();
                w += a * s;
                v += a * omega * c;
            }
            w_m.push(w);
            w_dot_mps.push(v);
        }
        Self {
            rate_hz,
            w_m,
            w_dot_mps,
            duration_s,
        }
    }

    /// Segment index, its length, and the position in it (0..1).
    fn segment(&self, t_s: f64) -> (usize, f64, f64) {
        let x = (t_s * self.rate_hz).clamp(0.0, (self.w_m.len() - 2) as f64);
        let i = (x.floor() as usize).min(self.w_m.len() - 2);
        (i, 1.0 / self.rate_hz, x - i as f64)
    }
}

impl Signal for Road {
    fn displacement_m(&self, t_s: f64) -> f64 {
        let (i, h, s) = self.segment(t_s);
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * self.w_m[i]
            + (s3 - 2.0 * s2 + s) * h * self.w_dot_mps[i]
            + (-2.0 * s3 + 3.0 * s2) * self.w_m[i + 1]
            + (s3 - s2) * h * self.w_dot_mps[i + 1]
    }
    fn velocity_mps(&self, t_s: f64) -> f64 {
        let (i, h, s) = self.segment(t_s);
        let s2 = s * s;
        (6.0 * s2 - 6.0 * s) * (self.w_m[i] - self.w_m[i + 1]) / h
            + (3.0 * s2 - 4.0 * s + 1.0) * self.w_dot_mps[i]
            + (3.0 * s2 - 2.0 * s) * self.w_dot_mps[i + 1]
    }
    fn acceleration_mps2(&self, t_s: f64) -> f64 {
        let (i, h, s) = self.segment(t_s);
        (12.0 * s - 6.0) * (self.w_m[i] - self.w_m[i + 1]) / (h * h)
            + (6.0 * s - 4.0) * self.w_dot_mps[i] / h
            + (6.0 * s - 2.0) * self.w_dot_mps[i + 1] / h
    }
    fn duration_s(&self) -> f64 {
        self.duration_s
    }
}
