//! The servo-hydraulic actuator's closed position loop, as the controller's plant: a second-order
//! loop (natural frequency `natural_frequency_hz`, damping ratio `damping_ratio`) from the
//! reference to the rod position, with the rod's acceleration and velocity saturated at the rig's
//! limits (valve flow and its rate of change), and a hydraulic lock that stops and holds the rod.
//!
//! Integrated by semi-implicit Euler in substeps of at most [`MAX_SUBSTEP_S`]: with the loop's
//! omega * h below 0.02 the discretisation error is under 1 % of the response, and on a ramp the
//! steady lag is exactly the continuous loop's `2 zeta v / omega` (in steady state the
//! acceleration is zero, so the update is exact).

/// Longest integration substep of the loop, s.
pub const MAX_SUBSTEP_S: f64 = 1e-4;

/// Tuning of the emulated servo controller.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ServoParams {
    /// Natural frequency of the closed position loop, Hz. 30 Hz is a typical small-signal
    /// bandwidth of a servo-hydraulic bench actuator of this size.
    pub natural_frequency_hz: f64,
    /// Damping ratio of the loop (0.7: about 5 % overshoot on a step).
    pub damping_ratio: f64,
    /// An enable is accepted only with a setpoint this close to the measured position, mm.
    pub enable_window_mm: f64,
    /// This many refused command frames in a row (bad checksum or stale alive counter) fault the
    /// enabled actuator; single refusals are only counted.
    pub refused_frames_to_fault: u32,
}

impl Default for ServoParams {
    fn default() -> Self {
        Self {
            natural_frequency_hz: 30.0,
            damping_ratio: 0.7,
            enable_window_mm: 2.0,
            refused_frames_to_fault: 3,
        }
    }
}

impl ServoParams {
    /// The steady lag of the position behind a ramp at `velocity_mps`, mm: `2 zeta v / omega`.
    pub fn ramp_lag_mm(&self, velocity_mps: f64) -> f64 {
        2.0 * self.damping_ratio * velocity_mps * 1e3 / self.omega_rad_s()
    }

    fn omega_rad_s(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.natural_frequency_hz
    }

    /// The first problem found, as `(field, reason)`.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let positive = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((name, format!("must be positive and finite, is {v}")))
            }
        };
        positive("natural_frequency_hz", self.natural_frequency_hz)?;
        positive("damping_ratio", self.damping_ratio)?;
        positive("enable_window_mm", self.enable_window_mm)?;
        if self.refused_frames_to_fault == 0 {
            return Err(("refused_frames_to_fault", "must be at least 1".to_string()));
        }
        Ok(())
    }
}

/// The rod: position and velocity under the loop.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoLoop {
    omega_rad_s: f64,
    zeta: f64,
    max_velocity_mps: f64,
    max_acceleration_mps2: f64,
    position_m: f64,
    velocity_mps: f64,
}

impl ServoLoop {
    /// A rod at rest at `position_mm`. Parameters must be checked ([`ServoParams::check`]).
    pub fn new(
        params: &ServoParams,
        max_velocity_mps: f64,
        max_acceleration_mps2: f64,
        position_mm: f64,
    ) -> Self {
        Self {
            omega_rad_s: params.omega_rad_s(),
            zeta: params.damping_ratio,
            max_velocity_mps,
            max_acceleration_mps2,
            position_m: position_mm * 1e-3,
            velocity_mps: 0.0,
        }
    }

    /// Rod position, mm, 0 at mid-stroke.
    pub fn position_mm(&self) -> f64 {
        self.position_m * 1e3
    }

    /// Rod velocity, m/s.
    pub fn velocity_mps(&self) -> f64 {
        self.velocity_mps
    }

    /// Closed loop for `dt_s`, following `reference_mm` (held over the interval, as the
    /// controller holds the last setpoint it received).
    pub fn follow(&mut self, dt_s: f64, reference_mm: f64) {
        if dt_s.is_nan() || dt_s <= 0.0 {
            return;
        }
        let substeps = (dt_s / MAX_SUBSTEP_S).ceil().max(1.0);
        let h = dt_s / substeps;
        let r_m = reference_mm * 1e-3;
        let (w, z) = (self.omega_rad_s, self.zeta);
        for _ in 0..substeps as usize {
            let a = w * w * (r_m - self.position_m) - 2.0 * z * w * self.velocity_mps;
            let a = a.clamp(-self.max_acceleration_mps2, self.max_acceleration_mps2);
            self.velocity_mps =
                (self.velocity_mps + a * h).clamp(-self.max_velocity_mps, self.max_velocity_mps);
            self.position_m += self.velocity_mps * h;
        }
    }

    /// The hydraulic lock: valves closed, the rod stops where it is.
    pub fn lock(&mut self) {
        self.velocity_mps = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn servo(v_max: f64, a_max: f64) -> ServoLoop {
        ServoLoop::new(&ServoParams::default(), v_max, a_max, 0.0)
    }

    /// Unit-step response of the continuous second-order loop (zeta < 1).
    fn step_response(p: &ServoParams, t: f64) -> f64 {
        let w = p.omega_rad_s();
        let z = p.damping_ratio;
        let wd = w * (1.0 - z * z).sqrt();
        1.0 - (-z * w * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin())
    }

    #[test]
    fn small_step_follows_the_second_order_closed_form() {
        let p = ServoParams::default();
        // 0.1 mm: far below the rate limits, so the loop is linear.
        let mut s = servo(1.0, 30.0);
        let mut worst = 0.0f64;
        for k in 1..=200 {
            s.follow(1e-3, 0.1);
            let exact = 0.1 * step_response(&p, k as f64 * 1e-3);
            worst = worst.max((s.position_mm() - exact).abs());
        }
        // Within 1 % of the step at every millisecond.
        assert!(worst < 1e-3, "worst error {worst} mm");
        // Overshoot of zeta = 0.7: exp(-pi zeta / sqrt(1 - zeta^2)) = 4.6 %.
        assert!((s.position_mm() - 0.1).abs() < 1e-5);
    }

    #[test]
    fn ramp_lag_is_two_zeta_v_over_omega() {
        let p = ServoParams::default();
        let mut s = servo(1.0, 30.0);
        let v = 0.02; // m/s, the rig's ramp speed
        let dt = 1e-4;
        let mut t = 0.0;
        for _ in 0..5000 {
            t += dt;
            s.follow(dt, v * t * 1e3);
        }
        let lag = v * t * 1e3 - s.position_mm();
        // The reference is held over each step, and the position update uses the new velocity:
        // in steady state r(t_k) - x(t_{k-1}) = 2 zeta v / omega, so r - x at the same instant is
        // one step's travel less.
        let expected = p.ramp_lag_mm(v) - v * dt * 1e3;
        assert!(
            (lag - expected).abs() < 1e-9,
            "lag {lag} mm, expected {expected} mm"
        );
        assert!(
            (p.ramp_lag_mm(v) - 2.0 * 0.7 * 20.0 / (2.0 * std::f64::consts::PI * 30.0)).abs()
                < 1e-12
        );
    }

    #[test]
    fn a_large_step_is_limited_in_velocity_and_acceleration() {
        let mut s = servo(1.0, 30.0);
        let mut last_v = 0.0;
        let dt = 1e-4;
        for _ in 0..5000 {
            s.follow(dt, 100.0);
            let v = s.velocity_mps();
            assert!(v.abs() <= 1.0 + 1e-12);
            assert!((v - last_v).abs() / dt <= 30.0 + 1e-6);
            last_v = v;
        }
        assert!((s.position_mm() - 100.0).abs() < 0.5);
    }

    #[test]
    fn the_lock_stops_the_rod() {
        let mut s = servo(1.0, 30.0);
        s.follow(0.05, 50.0);
        assert!(s.velocity_mps() > 0.1);
        let at = s.position_mm();
        s.lock();
        assert_eq!(s.velocity_mps(), 0.0);
        assert_eq!(s.position_mm(), at);
    }

    #[test]
    fn params_are_checked() {
        let bad = ServoParams {
            damping_ratio: 0.0,
            ..ServoParams::default()
        };
        assert_eq!(bad.check().unwrap_err().0, "damping_ratio");
        assert!(ServoParams::default().check().is_ok());
    }
}
