//! The stop-run trajectory: from wherever the setpoint is and however fast it moves, brake at the
//! actuator's rated acceleration to rest, then ramp home with the plan's raised cosine.
//!
//! Why brake first: a stop that starts the home ramp at rest from a moving setpoint asks for an
//! instant change of velocity (0.9 m/s to 0 in one 1 ms tick is 900 m/s^2). The actuator cannot
//! follow it, so it overshoots the held setpoint -- or, near home, where the home ramp is
//! empty, the run is disabled while the rod still moves. Braking at the rated acceleration never
//! leaves the envelope of a feasible excitation: the excitation itself must have had room to
//! stop at that acceleration before its travel limit.

use super::plan::{raised_cosine_ramp, ramp_duration_s};

/// A stop-run's setpoints, fixed at the moment of the stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopTrajectory {
    t0_s: f64,
    from_mm: f64,
    velocity_mps: f64,
    deceleration_mps2: f64,
    brake_s: f64,
    /// Where the setpoint comes to rest, mm.
    rest_mm: f64,
    home_mm: f64,
    home_ramp_s: f64,
}

impl StopTrajectory {
    /// The stop at `t0_s` of a setpoint at `from_mm` moving at `velocity_mps`, braking at
    /// `deceleration_mps2` (not positive or not finite: at once), then ramping to `home_mm` with a
    /// raised cosine peaking at `ramp_velocity_mps`.
    pub fn new(
        t0_s: f64,
        from_mm: f64,
        velocity_mps: f64,
        deceleration_mps2: f64,
        home_mm: f64,
        ramp_velocity_mps: f64,
    ) -> Self {
        let brakes = deceleration_mps2.is_finite() && deceleration_mps2 > 0.0;
        let velocity_mps = if brakes && velocity_mps.is_finite() {
            velocity_mps
        } else {
            0.0
        };
        let brake_s = if velocity_mps == 0.0 {
            0.0
        } else {
            velocity_mps.abs() / deceleration_mps2
        };
        let rest_mm = from_mm + 1000.0 * velocity_mps * brake_s / 2.0;
        Self {
            t0_s,
            from_mm,
            velocity_mps,
            deceleration_mps2,
            brake_s,
            rest_mm,
            home_mm,
            home_ramp_s: ramp_duration_s((rest_mm - home_mm) / 1000.0, ramp_velocity_mps),
        }
    }

    /// The setpoint at `t_s`, mm.
    pub fn setpoint_mm(&self, t_s: f64) -> f64 {
        let tau = (t_s - self.t0_s).max(0.0);
        if tau < self.brake_s {
            let braking = -self.velocity_mps.signum() * self.deceleration_mps2;
            self.from_mm + 1000.0 * (self.velocity_mps * tau + 0.5 * braking * tau * tau)
        } else {
            raised_cosine_ramp(
                self.rest_mm,
                self.home_mm,
                self.t0_s + self.brake_s,
                self.home_ramp_s,
                t_s,
            )
        }
    }

    /// Where the setpoint comes to rest before the home ramp, mm.
    pub fn rest_mm(&self) -> f64 {
        self.rest_mm
    }

    /// When the setpoint is home, s.
    pub fn end_s(&self) -> f64 {
        self.t0_s + self.brake_s + self.home_ramp_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_brakes_at_the_given_deceleration_then_ramps_home() {
        // 0.9 m/s at 30 m/s^2: 30 ms and 13.5 mm to rest, then 13.5 + 2 mm home at 0.02 m/s.
        let s = StopTrajectory::new(1.0, 2.0, 0.9, 30.0, 0.0, 0.02);
        assert!((s.rest_mm() - 15.5).abs() < 1e-9);
        let home_ramp_s = std::f64::consts::PI * 0.0155 / 0.04;
        assert!((s.end_s() - (1.0 + 0.03 + home_ramp_s)).abs() < 1e-12);
        // Velocity continuous at the stop, deceleration 30 m/s^2 while braking (central
        // differences at 1 ms), at rest where the ramp starts.
        let v = |t: f64| (s.setpoint_mm(t + 5e-4) - s.setpoint_mm(t - 5e-4)) / 1e-3 / 1000.0;
        assert!((v(1.0005) - 0.9).abs() < 0.02, "{}", v(1.0005));
        let a = (v(1.0205) - v(1.0105)) / 0.01;
        assert!((a + 30.0).abs() < 1e-6, "{a}");
        assert!(v(1.03).abs() < 0.02);
        assert_eq!(s.setpoint_mm(s.end_s()), 0.0);
        // Backwards, the same by symmetry.
        let b = StopTrajectory::new(0.0, -2.0, -0.9, 30.0, 0.0, 0.02);
        assert!((b.rest_mm() + 15.5).abs() < 1e-9);
    }

    #[test]
    fn at_rest_or_without_a_deceleration_it_is_the_plain_home_ramp() {
        for s in [
            StopTrajectory::new(1.0, 10.0, 0.0, 30.0, 0.0, 0.02),
            StopTrajectory::new(1.0, 10.0, 0.5, 0.0, 0.0, 0.02),
            StopTrajectory::new(1.0, 10.0, f64::NAN, 30.0, 0.0, 0.02),
        ] {
            assert_eq!(s.rest_mm(), 10.0);
            for t in [1.0, 1.2, 1.5, 2.0] {
                assert_eq!(
                    s.setpoint_mm(t),
                    raised_cosine_ramp(10.0, 0.0, 1.0, s.end_s() - 1.0, t)
                );
            }
        }
    }
}
