//! Digital filters from analogue prototypes: second-order analogue sections, the bilinear
//! transform with frequency pre-warping, and cascades of biquads run in transposed direct form II.
//!
//! The frequency weightings of ISO 2631-1 are defined as analogue transfer functions; this module
//! turns them into something that runs on sampled data. Nothing here knows about ISO 2631.

use realfft::num_complex::Complex;

use super::error::{Result, require_sample_rate};

/// An analogue second-order section H(s) = (b0 + b1 s + b2 s^2) / (a0 + a1 s + a2 s^2),
/// coefficients in ascending powers of s (s in rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalogSection {
    /// Numerator coefficients `[b0, b1, b2]`, ascending powers of s.
    pub num: [f64; 3],
    /// Denominator coefficients `[a0, a1, a2]`, ascending powers of s; not all zero.
    pub den: [f64; 3],
}

impl AnalogSection {
    /// The section's complex gain at `f_hz`.
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        let poly = |c: &[f64; 3]| c[0] + s * c[1] + s * s * c[2];
        poly(&self.num) / poly(&self.den)
    }

    /// The digital biquad at `sample_rate_hz` by the bilinear transform s = 2 f_s (1 - z^-1) / (1 + z^-1).
    /// The bilinear transform compresses the frequency axis (tan warping); pre-warp the section's
    /// characteristic frequencies with [`prewarp_rad_s`] before building it, so that they land where
    /// the analogue definition puts them.
    pub fn to_biquad(&self, sample_rate_hz: f64) -> Result<Biquad> {
        require_sample_rate(sample_rate_hz)?;
        let k = 2.0 * sample_rate_hz;
        // Substituting s and multiplying through by (1 + z^-1)^2 gives, for c0 + c1 s + c2 s^2:
        //   (c0 + c1 k + c2 k^2) + 2 (c0 - c2 k^2) z^-1 + (c0 - c1 k + c2 k^2) z^-2.
        let z = |c: &[f64; 3]| {
            [
                c[0] + c[1] * k + c[2] * k * k,
                2.0 * (c[0] - c[2] * k * k),
                c[0] - c[1] * k + c[2] * k * k,
            ]
        };
        let b = z(&self.num);
        let a = z(&self.den);
        let a0 = a[0];
        Ok(Biquad {
            b: [b[0] / a0, b[1] / a0, b[2] / a0],
            a: [a[1] / a0, a[2] / a0],
            state: [0.0; 2],
        })
    }
}

/// The analogue angular frequency that the bilinear transform at `sample_rate_hz` maps onto the
/// digital frequency `f_hz`: 2 f_s tan(pi f / f_s). Building a section from pre-warped corners makes
/// the digital filter's corners exact. `f_hz` must be below the Nyquist frequency (the caller checks).
pub fn prewarp_rad_s(f_hz: f64, sample_rate_hz: f64) -> f64 {
    2.0 * sample_rate_hz * (std::f64::consts::PI * f_hz / sample_rate_hz).tan()
}

/// One digital second-order section, y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x,
/// with its state. Transposed direct form II: two state variables and good round-off behaviour
/// for the low-frequency poles near z = 1 that a 0.4 Hz high-pass at 1 kHz has.
#[derive(Debug, Clone, PartialEq)]
pub struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    state: [f64; 2],
}

impl Biquad {
    /// Filters one sample.
    pub fn process(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.state[0];
        self.state[0] = self.b[1] * x - self.a[0] * y + self.state[1];
        self.state[1] = self.b[2] * x - self.a[1] * y;
        y
    }

    /// Forgets the past input (state to zero).
    pub fn reset(&mut self) {
        self.state = [0.0; 2];
    }

    /// The section's gain magnitude at `f_hz` for a filter running at `sample_rate_hz`.
    pub fn gain_at(&self, f_hz: f64, sample_rate_hz: f64) -> f64 {
        let z_inv = Complex::from_polar(1.0, -2.0 * std::f64::consts::PI * f_hz / sample_rate_hz);
        let num = self.b[0] + z_inv * (self.b[1] + z_inv * self.b[2]);
        let den = 1.0 + z_inv * (self.a[0] + z_inv * self.a[1]);
        (num / den).norm()
    }
}

/// Biquads in series, the usual way to run a higher-order filter without the coefficient
/// sensitivity of one high-order polynomial.
#[derive(Debug, Clone, PartialEq)]
pub struct Cascade {
    sections: Vec<Biquad>,
}

impl Cascade {
    /// The filter of `sections` in series, applied in order (each one's output feeds the next).
    pub fn new(sections: Vec<Biquad>) -> Self {
        Self { sections }
    }

    /// Filters a whole series from a zero state; the cascade's own state is left untouched, so
    /// the same cascade can filter many series.
    pub fn filter(&self, samples: &[f64]) -> Vec<f64> {
        let mut sections = self.sections.clone();
        sections.iter_mut().for_each(Biquad::reset);
        samples
            .iter()
            .map(|&x| sections.iter_mut().fold(x, |v, s| s.process(v)))
            .collect()
    }

    /// The cascade's gain magnitude at `f_hz` for a filter running at `sample_rate_hz`.
    pub fn gain_at(&self, f_hz: f64, sample_rate_hz: f64) -> f64 {
        self.sections
            .iter()
            .map(|s| s.gain_at(f_hz, sample_rate_hz))
            .product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_prewarped_butterworth_low_pass_is_minus_3_db_at_its_corner() {
        let fs = 1000.0;
        let fc = 100.0;
        let w = prewarp_rad_s(fc, fs);
        let section = AnalogSection {
            num: [w * w, 0.0, 0.0],
            den: [w * w, std::f64::consts::SQRT_2 * w, 1.0],
        };
        let bq = section.to_biquad(fs).unwrap();
        assert!((bq.gain_at(fc, fs) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        assert!((bq.gain_at(0.0, fs) - 1.0).abs() < 1e-12);
        // The bilinear transform maps s = infinity onto z = -1: zero gain at Nyquist.
        assert!(bq.gain_at(fs / 2.0, fs) < 1e-12);
    }

    #[test]
    fn the_filtered_impulse_response_matches_the_transfer_function() {
        // DC gain of a low-pass from its impulse response: the sum of the impulse response.
        let fs = 1000.0;
        let w = prewarp_rad_s(5.0, fs);
        let section = AnalogSection {
            num: [w * w, 0.0, 0.0],
            den: [w * w, 0.5 * w, 1.0],
        };
        let cascade = Cascade::new(vec![section.to_biquad(fs).unwrap()]);
        let mut impulse = vec![0.0; 20_000];
        impulse[0] = 1.0;
        let h = cascade.filter(&impulse);
        let dc: f64 = h.iter().sum();
        assert!((dc - 1.0).abs() < 1e-9, "{dc}");
    }
}
