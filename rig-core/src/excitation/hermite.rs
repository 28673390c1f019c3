//! Quintic Hermite interpolation on a uniform time grid: the evaluator behind the precomputed
//! signals (road profile, replayed drive file).
//!
//! Each node stores the exact displacement, velocity and acceleration; between two nodes the
//! interpolant is the unique degree-5 polynomial matching all six. So it is C2 (acceleration is
//! continuous across nodes), velocity and acceleration are the exact derivatives of the displacement
//! it returns, it reproduces the node values exactly, and polynomials up to degree 5 exactly.
//! The error for a sinusoid of angular frequency `w` on a grid of spacing `h` is at most
//! `(w h / 2)^6 / 720` of its amplitude (the Hermite remainder bound): 8e-8 at 16 nodes per period.
//! Evaluation is an index computation and a dozen multiply-adds, no search.

use super::Kinematics;

/// A quintic Hermite interpolant on nodes `t_k = k * step_s`, `k = 0..len`.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformHermite {
    step_s: f64,
    displacement_m: Vec<f64>,
    velocity_mps: Vec<f64>,
    acceleration_mps2: Vec<f64>,
}

impl UniformHermite {
    /// Nodes at `k * step_s`. The three series must have the same length, at least 2, and `step_s`
    /// must be positive: the builders in this module guarantee both, so a violation is a bug.
    pub fn new(
        step_s: f64,
        displacement_m: Vec<f64>,
        velocity_mps: Vec<f64>,
        acceleration_mps2: Vec<f64>,
    ) -> Self {
        assert!(step_s > 0.0, "grid step must be positive");
        assert!(displacement_m.len() >= 2, "need at least two nodes");
        assert_eq!(displacement_m.len(), velocity_mps.len());
        assert_eq!(displacement_m.len(), acceleration_mps2.len());
        Self {
            step_s,
            displacement_m,
            velocity_mps,
            acceleration_mps2,
        }
    }

    /// Grid spacing in seconds.
    pub fn step_s(&self) -> f64 {
        self.step_s
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.displacement_m.len()
    }

    /// Never true: an interpolant has at least two nodes.
    pub fn is_empty(&self) -> bool {
        self.displacement_m.is_empty()
    }

    /// Time of the last node.
    pub fn end_s(&self) -> f64 {
        (self.len() - 1) as f64 * self.step_s
    }

    /// The node displacements, at `k * step_s`.
    pub fn nodes_m(&self) -> &[f64] {
        &self.displacement_m
    }

    /// Displacement, velocity and acceleration at `t_s`; outside the grid, the end polynomial
    /// extended (callers clamp time first).
    pub fn kinematics(&self, t_s: f64) -> Kinematics {
        let c = self.coefficients(t_s);
        let (u, h) = (c.u, self.step_s);
        let [c0, c1, c2, c3, c4, c5] = c.c;
        let x = c0 + u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * c5))));
        let dx = c1 + u * (2.0 * c2 + u * (3.0 * c3 + u * (4.0 * c4 + u * 5.0 * c5)));
        let ddx = 2.0 * c2 + u * (6.0 * c3 + u * (12.0 * c4 + u * 20.0 * c5));
        Kinematics {
            displacement_m: x,
            velocity_mps: dx / h,
            acceleration_mps2: ddx / (h * h),
        }
    }

    /// Displacement only (the hot path of the run engine).
    pub fn displacement_m(&self, t_s: f64) -> f64 {
        let c = self.coefficients(t_s);
        let [c0, c1, c2, c3, c4, c5] = c.c;
        let u = c.u;
        c0 + u * (c1 + u * (c2 + u * (c3 + u * (c4 + u * c5))))
    }

    /// The polynomial of the interval holding `t_s`, in the local variable `u = (t - t_k) / h`.
    fn coefficients(&self, t_s: f64) -> Local {
        let h = self.step_s;
        let s = t_s / h;
        let last = self.len() - 2;
        // Saturating float-to-int cast: negative and NaN give 0, huge gives usize::MAX.
        let k = (s.floor() as usize).min(last);
        let u = s - k as f64;
        let (x0, x1) = (self.displacement_m[k], self.displacement_m[k + 1]);
        // Derivatives in the local variable u: d/du = h d/dt.
        let (v0, v1) = (h * self.velocity_mps[k], h * self.velocity_mps[k + 1]);
        let (a0, a1) = (
            h * h * self.acceleration_mps2[k],
            h * h * self.acceleration_mps2[k + 1],
        );
        let (c0, c1, c2) = (x0, v0, 0.5 * a0);
        // What the cubic-and-up part must add at u = 1 to match x1, v1, a1.
        let d0 = x1 - (c0 + c1 + c2);
        let d1 = v1 - (c1 + 2.0 * c2);
        let d2 = a1 - 2.0 * c2;
        Local {
            u,
            c: [
                c0,
                c1,
                c2,
                10.0 * d0 - 4.0 * d1 + 0.5 * d2,
                -15.0 * d0 + 7.0 * d1 - d2,
                6.0 * d0 - 3.0 * d1 + 0.5 * d2,
            ],
        }
    }
}

struct Local {
    u: f64,
    c: [f64; 6],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_fn(step_s: f64, n: usize, f: impl Fn(f64) -> (f64, f64, f64)) -> UniformHermite {
        let (mut x, mut v, mut a) = (vec![], vec![], vec![]);
        for k in 0..n {
            let (xi, vi, ai) = f(k as f64 * step_s);
            x.push(xi);
            v.push(vi);
            a.push(ai);
        }
        UniformHermite::new(step_s, x, v, a)
    }

    #[test]
    fn reproduces_a_quintic_exactly() {
        let p = |t: f64| {
            (
                1.0 - 2.0 * t + 0.5 * t.powi(3) + 0.1 * t.powi(5),
                -2.0 + 1.5 * t * t + 0.5 * t.powi(4),
                3.0 * t + 2.0 * t.powi(3),
            )
        };
        let h = from_fn(0.25, 9, p);
        for i in 0..=200 {
            let t = 2.0 * i as f64 / 200.0;
            let k = h.kinematics(t);
            let (x, v, a) = (k.displacement_m, k.velocity_mps, k.acceleration_mps2);
            let (xe, ve, ae) = p(t);
            assert!((x - xe).abs() < 1e-12, "x at {t}");
            assert!((v - ve).abs() < 1e-11, "v at {t}");
            assert!((a - ae).abs() < 1e-10, "a at {t}");
        }
    }

    #[test]
    fn sine_error_is_within_the_remainder_bound() {
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let step = 1.0 / (16.0 * 3.0);
        let h = from_fn(step, 100, |t| {
            ((w * t).sin(), w * (w * t).cos(), -w * w * (w * t).sin())
        });
        let bound = (w * step / 2.0).powi(6) / 720.0;
        let mut worst: f64 = 0.0;
        for i in 0..10_000 {
            let t = h.end_s() * i as f64 / 10_000.0;
            worst = worst.max((h.displacement_m(t) - (w * t).sin()).abs());
        }
        assert!(worst <= bound, "worst {worst:e} > bound {bound:e}");
        assert!(worst > bound / 100.0, "bound is not tight: {worst:e}");
    }
}
