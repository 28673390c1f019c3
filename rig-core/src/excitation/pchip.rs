//! Monotone piecewise cubic Hermite interpolation (PCHIP) through samples at strictly increasing,
//! not necessarily uniform, times: the interpolant a drive file is replayed through.
//!
//! Why this one: a drive file's samples are the motion wanted, and the interpolant must never
//! command more than they say. A C2 spline (the not-a-knot spline used before) rings on sparse
//! files: through `0,0 / 0.05,0.01 / 1,0.01` it swings to 55 mm for data that never exceeds
//! 10 mm. PCHIP cannot: on each interval the cubic is monotone and stays between the interval's
//! two samples (Fritsch and Carlson 1980: a cubic Hermite piece is monotone when both end slopes
//! lie within 0..3 times the secant slope, of its sign), so the whole curve stays within the
//! file's extremes, and a sample that is a local extremum (or the end of a plateau) gets slope 0.
//!
//! The knot slopes are those of scipy's `PchipInterpolator` (Fritsch and Butland 1984): at an
//! interior knot the weighted harmonic mean of the two secants, `(w1 + w2) / (w1 / s0 + w2 / s1)`
//! with `w1 = 2 h1 + h0`, `w2 = h1 + 2 h0`, or 0 where they differ in sign or one is 0; at the
//! ends the one-sided three-point estimate, set to 0 if its sign differs from the end secant's
//! and to 3 times that secant if the secants change sign and it is larger; two samples give
//! the straight line. `rig-core/tests/pchip_scipy.rs` checks values and both derivatives against
//! scipy.
//!
//! The interpolant is C1: velocity is continuous, acceleration is piecewise linear and jumps at
//! the samples (by little on a densely sampled file). Velocity and acceleration are the exact
//! derivatives of the displacement returned. Accuracy on smooth data is O(h^3) away from extrema
//! (the slopes are second-order estimates), O(h^2) next to them.

use super::Kinematics;

/// The first interval whose interpolant is not finite, and what is not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NonFinite {
    /// The sample index the interval starts at (it ends at `start + 1`); for a non-finite sample
    /// value, that sample.
    pub(crate) start: usize,
    /// `displacement`, `velocity` or `acceleration`.
    pub(crate) quantity: &'static str,
}

/// A PCHIP interpolant: the samples and the slope at each.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Pchip {
    t_s: Vec<f64>,
    x_m: Vec<f64>,
    slope_mps: Vec<f64>,
}

impl Pchip {
    /// The interpolant through `(t_s, x_m)`: `t_s` strictly increasing, the same length as `x_m`,
    /// at least 2 (the drive-file reader guarantees both; a violation is a bug). Refused if any
    /// value, velocity or acceleration of it would not be finite (a time step so small, or a
    /// displacement so large, that a secant, slope or curvature overflows).
    pub(crate) fn new(t_s: Vec<f64>, x_m: Vec<f64>) -> Result<Self, NonFinite> {
        assert!(
            t_s.len() >= 2 && t_s.len() == x_m.len(),
            "need 2 or more samples"
        );
        if let Some(start) = x_m.iter().position(|x| !x.is_finite()) {
            return Err(NonFinite {
                start,
                quantity: "displacement",
            });
        }
        let n = t_s.len();
        let h: Vec<f64> = t_s.windows(2).map(|w| w[1] - w[0]).collect();
        let secant: Vec<f64> = (0..n - 1).map(|i| (x_m[i + 1] - x_m[i]) / h[i]).collect();
        let mut slope_mps = vec![0.0; n];
        if n == 2 {
            slope_mps.fill(secant[0]);
        } else {
            for k in 1..n - 1 {
                let (s0, s1) = (secant[k - 1], secant[k]);
                if sign(s0) == sign(s1) && sign(s0) != 0 {
                    let (w1, w2) = (2.0 * h[k] + h[k - 1], h[k] + 2.0 * h[k - 1]);
                    slope_mps[k] = (w1 + w2) / (w1 / s0 + w2 / s1);
                }
            }
            slope_mps[0] = end_slope(h[0], h[1], secant[0], secant[1]);
            slope_mps[n - 1] = end_slope(h[n - 2], h[n - 3], secant[n - 2], secant[n - 3]);
        }
        let pchip = Self {
            t_s,
            x_m,
            slope_mps,
        };
        // In each interval the velocity is a quadratic between the two end slopes whose mean
        // is the secant, and the acceleration is linear: finite slopes and secant, and a finite
        // acceleration at both ends, make every value the interval gives finite.
        for (i, &secant) in secant.iter().enumerate() {
            let c = pchip.local(i);
            let slopes = [secant, c.d0, c.c2, c.c3];
            let quantity = if !slopes.iter().all(|v| v.is_finite()) {
                "velocity"
            } else if !(c.acceleration(0.0).is_finite() && c.acceleration(1.0).is_finite()) {
                "acceleration"
            } else {
                continue;
            };
            return Err(NonFinite { start: i, quantity });
        }
        Ok(pchip)
    }

    /// The cubic of interval `i` in its local variable `u = (t - t_i) / h`.
    fn local(&self, i: usize) -> Cubic {
        let h_s = self.t_s[i + 1] - self.t_s[i];
        let secant = (self.x_m[i + 1] - self.x_m[i]) / h_s;
        let (d0, d1) = (self.slope_mps[i], self.slope_mps[i + 1]);
        Cubic {
            h_s,
            x0_m: self.x_m[i],
            d0,
            c2: 3.0 * secant - 2.0 * d0 - d1,
            c3: d0 + d1 - 2.0 * secant,
        }
    }

    /// The interval holding `t_s` (clamped to the samples' span) and the time into it: the last
    /// sample at or before it, the last interval from the last sample on.
    fn locate(&self, t_s: f64) -> (usize, f64) {
        let last = self.t_s.len() - 1;
        let t_s = t_s.clamp(self.t_s[0], self.t_s[last]);
        let i = self
            .t_s
            .partition_point(|&t| t <= t_s)
            .saturating_sub(1)
            .min(last - 1);
        (i, t_s - self.t_s[i])
    }

    /// Displacement, velocity and acceleration at `t_s`; outside the samples' span, those at
    /// its nearest end. At every sample but the last the displacement is the sample's exactly;
    /// at the last, within rounding.
    pub(crate) fn kinematics(&self, t_s: f64) -> Kinematics {
        let (i, tau_s) = self.locate(t_s);
        let c = self.local(i);
        let u = tau_s / c.h_s;
        Kinematics {
            displacement_m: c.displacement(tau_s, u),
            velocity_mps: c.d0 + u * (2.0 * c.c2 + 3.0 * u * c.c3),
            acceleration_mps2: c.acceleration(u),
        }
    }

    /// Displacement only (the run engine's hot path).
    pub(crate) fn displacement_m(&self, t_s: f64) -> f64 {
        let (i, tau_s) = self.locate(t_s);
        let c = self.local(i);
        c.displacement(tau_s, tau_s / c.h_s)
    }
}

/// One interval's cubic, `x = x0 + tau (d0 + u (c2 + u c3))` with `u = tau / h`: slopes in m/s
/// (so nothing overflows that the motion itself does not), the velocity `d0 + u (2 c2 + 3 u c3)`
/// and the acceleration `(2 c2 + 6 u c3) / h`.
struct Cubic {
    h_s: f64,
    x0_m: f64,
    d0: f64,
    c2: f64,
    c3: f64,
}

impl Cubic {
    fn displacement(&self, tau_s: f64, u: f64) -> f64 {
        self.x0_m + tau_s * (self.d0 + u * (self.c2 + u * self.c3))
    }

    fn acceleration(&self, u: f64) -> f64 {
        (2.0 * self.c2 + 6.0 * u * self.c3) / self.h_s
    }
}

/// The slope at an end sample: the three-point estimate through the end interval (`h0`,
/// secant `s0`) and its neighbour (`h1`, `s1`), kept shape-preserving as scipy does.
fn end_slope(h0: f64, h1: f64, s0: f64, s1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
    if sign(d) != sign(s0) {
        0.0
    } else if sign(s0) != sign(s1) && d.abs() > 3.0 * s0.abs() {
        3.0 * s0
    } else {
        d
    }
}

/// -1, 0 or 1 (numpy's `sign`: 0 for zero, where `f64::signum` gives 1).
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pchip(t: &[f64], x: &[f64]) -> Pchip {
        Pchip::new(t.to_vec(), x.to_vec()).unwrap()
    }

    #[test]
    fn passes_through_the_samples_and_is_exact_for_a_line() {
        let t = [0.0, 0.3, 0.5, 1.2, 2.0];
        let x: Vec<f64> = t.iter().map(|t| 1.0 - 2.0 * t).collect();
        let p = pchip(&t, &x);
        for (k, s) in t.iter().enumerate() {
            assert_eq!(p.displacement_m(*s), x[k]);
        }
        for s in [0.1, 0.9, 1.7] {
            let k = p.kinematics(s);
            assert!((k.displacement_m - (1.0 - 2.0 * s)).abs() < 1e-15);
            assert!((k.velocity_mps + 2.0).abs() < 1e-12);
            assert!(k.acceleration_mps2.abs() < 1e-10);
        }
    }

    #[test]
    fn never_leaves_an_interval_s_samples() {
        // The sparse file: a rise then a long plateau. Every point of the rise lies in
        // 0..10 mm, every point of the plateau is 10 mm.
        let p = pchip(&[0.0, 0.05, 1.0], &[0.0, 0.01, 0.01]);
        for k in 0..=10_000 {
            let t = k as f64 * 1e-4;
            let x = p.displacement_m(t);
            assert!((0.0..=0.01).contains(&x), "x({t}) = {x}");
            if t >= 0.05 {
                assert_eq!(x, 0.01, "plateau at {t}");
            }
        }
        // A spike between two quiet samples, on uneven steps: no undershoot below 0 either side.
        let p = pchip(&[0.0, 0.01, 0.02, 0.5, 0.51], &[0.0, 0.0, 0.02, 0.0, 0.0]);
        for k in 0..=5100 {
            let x = p.displacement_m(k as f64 * 1e-4);
            assert!((0.0..=0.02).contains(&x), "x = {x}");
        }
    }

    #[test]
    fn derivatives_are_those_of_the_displacement() {
        let t = [0.0, 0.1, 0.35, 0.4, 0.8, 1.3, 1.31, 2.0];
        let x = [0.0, 0.02, -0.01, 0.0, 0.03, 0.035, 0.0, -0.02];
        let p = pchip(&t, &x);
        let h = 1e-6;
        for k in 1..200 {
            let s = k as f64 * 0.01 + 0.0031;
            let (a, b) = (p.kinematics(s - h), p.kinematics(s + h));
            let k0 = p.kinematics(s);
            let v = (b.displacement_m - a.displacement_m) / (2.0 * h);
            let acc = (b.velocity_mps - a.velocity_mps) / (2.0 * h);
            assert!((v - k0.velocity_mps).abs() < 1e-6, "v at {s}");
            assert!((acc - k0.acceleration_mps2).abs() < 1e-4, "a at {s}");
        }
        // C1: the velocity is continuous across every sample.
        for &s in &t[1..t.len() - 1] {
            let (a, b) = (p.kinematics(s - 1e-12), p.kinematics(s));
            assert!((a.velocity_mps - b.velocity_mps).abs() < 1e-8, "at {s}");
        }
    }

    #[test]
    fn an_overflowing_step_is_refused_naming_its_interval() {
        let e = Pchip::new(vec![0.0, 5e-324, 1.0], vec![0.0, 0.01, 0.01]).unwrap_err();
        assert_eq!(
            e,
            NonFinite {
                start: 0,
                quantity: "velocity"
            }
        );
        // A finite secant whose curvature overflows.
        let e = Pchip::new(vec![0.0, 1e-300, 1.0], vec![0.0, 1e-3, 1e-3]).unwrap_err();
        assert_eq!(
            e,
            NonFinite {
                start: 0,
                quantity: "acceleration"
            }
        );
        let e = Pchip::new(vec![0.0, 1.0], vec![0.0, f64::INFINITY]).unwrap_err();
        assert_eq!(e.start, 1);
    }
}
