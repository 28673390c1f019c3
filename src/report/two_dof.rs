//! The linear two-degree-of-freedom quarter car in closed form: its transmissibilities and its
//! modes. The reference the report's measured resonances are checked against (unit tests here,
//! `tests/report_sim.rs` on the model's linearised constants); no I/O.
//!
//! m_s x_s'' = -k (x_s - x_u) - c (x_s' - x_u')
//! m_u x_u'' =  k (x_s - x_u) + c (x_s' - x_u') - k_t (x_u - w) - c_t (x_u' - w')
//!
//! With s = i omega, A = m_s s^2 + c s + k, B = c s + k, C = m_u s^2 + (c + c_t) s + k + k_t,
//! D = k_t + c_t s and det = A C - B^2: X_s / W = B D / det (body over input) and
//! (X_u - W) / W = A D / det - 1 (tire deflection over input, the sensor's x_u - w). The modes are
//! the roots of det(s), a quartic with coefficients m_s m_u, m_s (c + c_t) + m_u c,
//! m_s (k + k_t) + m_u k + c c_t, c k_t + k c_t, k k_t; each complex pair
//! s = -zeta omega_n +- i omega_n sqrt(1 - zeta^2) gives omega_n = |s| and zeta = -Re s / |s|.

use realfft::num_complex::Complex;

/// The linear quarter car's constants, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoDof {
    /// Sprung mass m_s, kg.
    pub sprung_mass_kg: f64,
    /// Unsprung mass m_u, kg.
    pub unsprung_mass_kg: f64,
    /// Suspension stiffness k, N/m.
    pub suspension_stiffness_n_per_m: f64,
    /// Suspension damping c, N s/m.
    pub suspension_damping_n_s_per_m: f64,
    /// Tire stiffness k_t, N/m.
    pub tire_stiffness_n_per_m: f64,
    /// Tire damping c_t, N s/m.
    pub tire_damping_n_s_per_m: f64,
}

/// A mode of the linear quarter car.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency omega_n / (2 pi), Hz.
    pub natural_frequency_hz: f64,
    /// Modal damping ratio.
    pub damping_ratio: f64,
}

impl TwoDof {
    fn terms(&self, s: Complex<f64>) -> (Complex<f64>, Complex<f64>, Complex<f64>, Complex<f64>) {
        let (ms, mu) = (self.sprung_mass_kg, self.unsprung_mass_kg);
        let (k, c) = (
            self.suspension_stiffness_n_per_m,
            self.suspension_damping_n_s_per_m,
        );
        let (kt, ct) = (self.tire_stiffness_n_per_m, self.tire_damping_n_s_per_m);
        let a = ms * s * s + c * s + k;
        let b = c * s + k;
        let cc = mu * s * s + (c + ct) * s + k + kt;
        let d = kt + ct * s;
        (a, b, cc, d)
    }

    /// X_s / W at `f_hz`: body over input.
    pub fn body_over_input(&self, f_hz: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        let (a, b, c, d) = self.terms(s);
        b * d / (a * c - b * b)
    }

    /// (X_u - W) / W at `f_hz`: tire deflection over input.
    pub fn tire_deflection_over_input(&self, f_hz: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        let (a, b, c, d) = self.terms(s);
        a * d / (a * c - b * b) - 1.0
    }

    /// The oscillating modes, lowest first (an overdamped pair of real roots is no mode).
    pub fn modes(&self) -> Vec<Mode> {
        let (ms, mu) = (self.sprung_mass_kg, self.unsprung_mass_kg);
        let (k, c) = (
            self.suspension_stiffness_n_per_m,
            self.suspension_damping_n_s_per_m,
        );
        let (kt, ct) = (self.tire_stiffness_n_per_m, self.tire_damping_n_s_per_m);
        let quartic = [
            ms * mu,
            ms * (c + ct) + mu * c,
            ms * (k + kt) + mu * k + c * ct,
            c * kt + k * ct,
            k * kt,
        ];
        let mut modes: Vec<Mode> = polynomial_roots(&quartic)
            .into_iter()
            .filter(|r| r.im > 1e-9 * r.norm())
            .map(|r| Mode {
                natural_frequency_hz: r.norm() / (2.0 * std::f64::consts::PI),
                damping_ratio: -r.re / r.norm(),
            })
            .collect();
        modes.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
        modes
    }
}

/// The roots of the polynomial with `coefficients` (highest power first, the first non-zero),
/// by the Durand-Kerner (Weierstrass) iteration, polished to round-off.
fn polynomial_roots(coefficients: &[f64]) -> Vec<Complex<f64>> {
    let lead = coefficients[0];
    let monic: Vec<f64> = coefficients.iter().map(|c| c / lead).collect();
    let degree = monic.len() - 1;
    let eval = |z: Complex<f64>| {
        monic
            .iter()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * z + c)
    };
    // Start on a circle of the roots' geometric-mean magnitude, off the real axis.
    let scale = monic[degree].abs().powf(1.0 / degree as f64).max(1e-12);
    let mut roots: Vec<Complex<f64>> = (0..degree)
        .map(|i| {
            Complex::from_polar(
                scale,
                0.4 + 2.0 * std::f64::consts::PI * i as f64 / degree as f64,
            )
        })
        .collect();
    for _ in 0..500 {
        let mut largest_step = 0.0_f64;
        for i in 0..degree {
            let zi = roots[i];
            let denominator = (0..degree)
                .filter(|&j| j != i)
                .fold(Complex::new(1.0, 0.0), |acc, j| acc * (zi - roots[j]));
            let step = eval(zi) / denominator;
            roots[i] = zi - step;
            largest_step = largest_step.max(step.norm() / roots[i].norm().max(1e-300));
        }
        if largest_step < 1e-15 {
            break;
        }
    }
    roots
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::spectra::{HalfPower, resonances};

    /// The paper's masses and tire with a gas spring near the bench's (38 kN/m at rest).
    fn car(c: f64) -> TwoDof {
        TwoDof {
            sprung_mass_kg: 2400.0,
            unsprung_mass_kg: 470.0,
            suspension_stiffness_n_per_m: 38_000.0,
            suspension_damping_n_s_per_m: c,
            tire_stiffness_n_per_m: 650_000.0,
            tire_damping_n_s_per_m: 0.0,
        }
    }

    #[test]
    fn undamped_modes_are_the_roots_of_the_frequency_equation() {
        // m_s m_u w^4 - (m_s (k + k_t) + m_u k) w^2 + k k_t = 0.
        let q = car(0.0);
        let (ms, mu, k, kt) = (2400.0_f64, 470.0_f64, 38_000.0_f64, 650_000.0_f64);
        let b = ms * (k + kt) + mu * k;
        let disc = (b * b - 4.0 * ms * mu * k * kt).sqrt();
        let w2 = [(b - disc) / (2.0 * ms * mu), (b + disc) / (2.0 * ms * mu)];
        let modes = q.modes();
        assert_eq!(modes.len(), 2);
        for (m, w2) in modes.iter().zip(w2) {
            let f = w2.sqrt() / (2.0 * std::f64::consts::PI);
            assert!(
                (m.natural_frequency_hz - f).abs() < 1e-9 * f,
                "{m:?} vs {f}"
            );
            assert!(m.damping_ratio.abs() < 1e-9);
        }
        // Static limits: the body follows the input, the tire spring does not deflect.
        assert!((q.body_over_input(1e-6).norm() - 1.0).abs() < 1e-9);
        assert!(q.tire_deflection_over_input(1e-6).norm() < 1e-9);
    }

    #[test]
    fn half_power_on_the_closed_form_gives_the_modes() {
        // Light damping: the body mode zeta about 0.07, the wheel hop about 0.03.
        let q = car(2_000.0);
        let modes = q.modes();
        let df = 0.0005;
        let f: Vec<f64> = (1..40_000).map(|k| k as f64 * df).collect();
        let body: Vec<f64> = f.iter().map(|&x| q.body_over_input(x).norm()).collect();
        let tire: Vec<f64> = f
            .iter()
            .map(|&x| q.tire_deflection_over_input(x).norm())
            .collect();
        let body_mode = resonances(&f, &body, 0.05, 3.0);
        let wheel_mode = resonances(&f, &tire, 3.0, 19.0);
        assert_eq!(body_mode.len(), 1, "{body_mode:?}");
        assert_eq!(wheel_mode.len(), 1, "{wheel_mode:?}");
        for (read, mode) in [(body_mode[0], modes[0]), (wheel_mode[0], modes[1])] {
            assert_eq!(read.method, HalfPower::TwoSided);
            let (f_err, z_err) = (
                (read.frequency_hz - mode.natural_frequency_hz) / mode.natural_frequency_hz,
                (read.damping_ratio - mode.damping_ratio) / mode.damping_ratio,
            );
            // First-order in zeta, and the other mode's tail: within 2 % and 10 % here.
            assert!(f_err.abs() < 0.02, "{read:?} vs {mode:?}");
            assert!(z_err.abs() < 0.10, "{read:?} vs {mode:?}");
        }
    }

    #[test]
    fn roots_of_a_known_quartic() {
        // (s^2 + 1)(s^2 + 2 s + 5): roots +-i and -1 +- 2i.
        let roots = polynomial_roots(&[1.0, 2.0, 6.0, 2.0, 5.0]);
        for want in [
            Complex::new(0.0, 1.0),
            Complex::new(0.0, -1.0),
            Complex::new(-1.0, 2.0),
            Complex::new(-1.0, -2.0),
        ] {
            assert!(
                roots.iter().any(|r| (r - want).norm() < 1e-12),
                "{want} not in {roots:?}"
            );
        }
    }
}
