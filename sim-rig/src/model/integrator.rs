//! The fixed-step integrator: classical fourth-order Runge-Kutta on `nalgebra` vectors, with the
//! system's external input sampled at the three instants the stages need (start, middle, end).
//!
//! Fixed-step because the emulated bench advances on a bus clock, one control period at a time,
//! and because a fixed grid makes runs bit-for-bit reproducible. The model splits each period
//! into substeps no longer than its `max_step_s`; the convergence tests in `tests/model_*.rs`
//! show the default step's error on every RMS metric.

use nalgebra::SVector;

/// One RK4 step of `y' = f(y, u)` over `h`, with the input `u` at the start (`u0`), the
/// midpoint (`u_mid`) and the end (`u1`) of the step.
pub fn rk4_step<const N: usize, U>(
    y: &SVector<f64, N>,
    h: f64,
    u0: &U,
    u_mid: &U,
    u1: &U,
    f: impl Fn(&SVector<f64, N>, &U) -> SVector<f64, N>,
) -> SVector<f64, N> {
    let k1 = f(y, u0);
    let k2 = f(&(y + k1 * (h / 2.0)), u_mid);
    let k3 = f(&(y + k2 * (h / 2.0)), u_mid);
    let k4 = f(&(y + k3 * h), u1);
    y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator x'' = -w^2 x + u(t), u = sin(t), integrated to t = 10.
    fn end_error(steps: usize) -> f64 {
        let w = 3.0_f64;
        let h = 10.0 / steps as f64;
        let f = |y: &Vector2<f64>, u: &f64| Vector2::new(y[1], -w * w * y[0] + u);
        let mut y = Vector2::new(1.0, 0.0);
        for i in 0..steps {
            let t = i as f64 * h;
            y = rk4_step(&y, h, &t.sin(), &(t + h / 2.0).sin(), &(t + h).sin(), f);
        }
        // Exact: x = A cos(wt) + B sin(wt) + sin(t) / (w^2 - 1), with x(0) = 1, x'(0) = 0.
        let t: f64 = 10.0;
        let particular = 1.0 / (w * w - 1.0);
        let exact = (w * t).cos() - particular / w * (w * t).sin() + particular * t.sin();
        (y[0] - exact).abs()
    }

    #[test]
    fn rk4_is_fourth_order() {
        let coarse = end_error(500);
        let fine = end_error(1000);
        let ratio = coarse / fine;
        assert!(
            (14.0..18.0).contains(&ratio),
            "error ratio {ratio} (coarse {coarse:e}, fine {fine:e})"
        );
    }
}
