//! Whole-body vibration after ISO 2631-1:1997: the Wk frequency weighting (vertical direction) as a
//! digital filter, and the figures computed from the weighted acceleration a_w: weighted RMS, crest
//! factor, vibration dose value (VDV) and maximum transient vibration value (MTVV).
//!
//! Wk is built from the standard's Annex A analogue definition (the same parameters as ISO 8041
//! Table 3.1), as four second-order sections with p = j 2 pi f, omega_i = 2 pi f_i:
//!
//! - band-limiting high-pass, 2nd-order Butterworth: H_h = 1 / (1 + sqrt2 omega_1 / p + (omega_1 / p)^2), f1 = 0.4 Hz
//! - band-limiting low-pass, 2nd-order Butterworth: H_l = 1 / (1 + sqrt2 p / omega_2 + (p / omega_2)^2), f2 = 100 Hz
//! - acceleration-velocity transition: H_t = (1 + p / omega_3) / (1 + p / (Q4 omega_4) + (p / omega_4)^2),
//!   f3 = f4 = 12.5 Hz, Q4 = 0.63
//! - upward step: H_s = (1 + p / (Q5 omega_5) + (p / omega_5)^2) / (1 + p / (Q6 omega_6) + (p / omega_6)^2) (omega_5 / omega_6)^2,
//!   f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91
//!
//! Each section goes through the bilinear transform with its corner frequencies pre-warped, at the
//! series' own sample rate. At 1 kHz the digital gain of a sine is within 0.02 % of the analogue
//! |H| from 0.5 Hz to 16 Hz, 0.25 % at 31.5 Hz and 0.75 % at 63 Hz (the low-pass's digital version
//! must reach zero at Nyquist); see `tests/metrics_iso2631.rs`. The tabulated Wk values of ISO 2631-1 Table 3 agree with the
//! analogue formula to 0.3 %.

use super::error::{MetricsError, Result, require_finite, require_sample_rate};
use super::filter::{AnalogSection, Cascade, prewarp_rad_s};
use super::series::{peak_abs, rms};
use serde::{Deserialize, Serialize};

/// The parameters of an ISO 2631-1 / ISO 8041 frequency weighting with finite corner frequencies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightingParams {
    /// f1, corner of the band-limiting high-pass, Hz.
    pub f1_hz: f64,
    /// f2, corner of the band-limiting low-pass, Hz.
    pub f2_hz: f64,
    /// f3, zero of the acceleration-velocity transition, Hz.
    pub f3_hz: f64,
    /// f4, pole of the acceleration-velocity transition, Hz.
    pub f4_hz: f64,
    /// Q4, quality factor of the f4 pole.
    pub q4: f64,
    /// f5, zero pair of the upward step, Hz.
    pub f5_hz: f64,
    /// Q5, quality factor of the f5 zeros.
    pub q5: f64,
    /// f6, pole pair of the upward step, Hz.
    pub f6_hz: f64,
    /// Q6, quality factor of the f6 poles.
    pub q6: f64,
}

/// Wk: vertical (z-axis) whole-body vibration, seated, standing or recumbent (ISO 2631-1 Table A.2).
pub const WK: WeightingParams = WeightingParams {
    f1_hz: 0.4,
    f2_hz: 100.0,
    f3_hz: 12.5,
    f4_hz: 12.5,
    q4: 0.63,
    f5_hz: 2.37,
    q5: 0.91,
    f6_hz: 3.35,
    q6: 0.91,
};

/// The running-RMS integration time ISO 2631-1 (6.3.1) recommends for MTVV, in seconds.
pub const MTVV_INTEGRATION_S: f64 = 1.0;

/// The weighting as a cascade of four biquads at `sample_rate_hz`. Every corner frequency must lie
/// below the Nyquist frequency (for Wk: a sample rate above 200 Hz; accuracy is verified at 1 kHz).
pub fn weighting_filter(params: &WeightingParams, sample_rate_hz: f64) -> Result<Cascade> {
    require_sample_rate(sample_rate_hz)?;
    let nyquist_hz = sample_rate_hz / 2.0;
    let p = params;
    for f in [p.f1_hz, p.f2_hz, p.f3_hz, p.f4_hz, p.f5_hz, p.f6_hz] {
        if !(f.is_finite() && f > 0.0 && f < nyquist_hz) {
            return Err(MetricsError::InvalidParameter {
                what: "sample_rate_hz",
                value: sample_rate_hz,
                reason: "every corner frequency of the weighting must be below the Nyquist frequency (Wk: above 200 Hz)",
            });
        }
    }
    let w = |f| prewarp_rad_s(f, sample_rate_hz);
    let (w1, w2, w3, w4, w5, w6) = (
        w(p.f1_hz),
        w(p.f2_hz),
        w(p.f3_hz),
        w(p.f4_hz),
        w(p.f5_hz),
        w(p.f6_hz),
    );
    let sqrt2 = std::f64::consts::SQRT_2;
    // The upward step's gain is the ratio of the nominal corners, so that the low-frequency
    // asymptote is the standard's whatever the sample rate.
    let step_gain = (p.f5_hz / p.f6_hz).powi(2);
    let sections = [
        // High-pass s^2 / (s^2 + sqrt2 w1 s + w1^2).
        AnalogSection {
            num: [0.0, 0.0, 1.0],
            den: [w1 * w1, sqrt2 * w1, 1.0],
        },
        // Low-pass w2^2 / (s^2 + sqrt2 w2 s + w2^2).
        AnalogSection {
            num: [w2 * w2, 0.0, 0.0],
            den: [w2 * w2, sqrt2 * w2, 1.0],
        },
        AnalogSection {
            num: [1.0, 1.0 / w3, 0.0],
            den: [1.0, 1.0 / (p.q4 * w4), 1.0 / (w4 * w4)],
        },
        AnalogSection {
            num: [step_gain, step_gain / (p.q5 * w5), step_gain / (w5 * w5)],
            den: [1.0, 1.0 / (p.q6 * w6), 1.0 / (w6 * w6)],
        },
    ];
    let biquads = sections
        .iter()
        .map(|s| s.to_biquad(sample_rate_hz))
        .collect::<Result<Vec<_>>>()?;
    Ok(Cascade::new(biquads))
}

/// The Wk-weighted acceleration a_w of `acceleration_mps2`, filtered from a zero state. Remove a
/// static offset (accelerometer bias) first and start the series some seconds before the part you
/// evaluate, so that the 0.4 Hz high-pass has settled there.
pub fn wk_weighted(acceleration_mps2: &[f64], sample_rate_hz: f64) -> Result<Vec<f64>> {
    require_finite("acceleration_mps2", acceleration_mps2)?;
    Ok(weighting_filter(&WK, sample_rate_hz)?.filter(acceleration_mps2))
}

/// Vibration dose value VDV = (integral of a_w^4 dt)^(1/4), in m/s^1.75, the integral taken as the
/// rectangle sum over the samples. 0 for an empty series, NaN propagates.
pub fn vdv(weighted_mps2: &[f64], sample_rate_hz: f64) -> f64 {
    let sum4: f64 = weighted_mps2.iter().map(|a| a.powi(4)).sum();
    (sum4 / sample_rate_hz).powf(0.25)
}

/// Crest factor: peak |a_w| over RMS a_w (ISO 2631-1 6.2.1). NaN for an all-zero or empty series,
/// where it is undefined.
pub fn crest_factor(weighted_mps2: &[f64]) -> f64 {
    let r = rms(weighted_mps2);
    if r == 0.0 {
        return f64::NAN;
    }
    peak_abs(weighted_mps2) / r
}

/// Maximum transient vibration value: the largest running RMS with linear integration over
/// `integration_s` (ISO 2631-1 6.3.1, tau = 1 s recommended), over windows lying wholly inside the
/// series. `None` when the series is shorter than one integration time.
pub fn mtvv(weighted_mps2: &[f64], sample_rate_hz: f64, integration_s: f64) -> Result<Option<f64>> {
    require_sample_rate(sample_rate_hz)?;
    if !(integration_s.is_finite() && integration_s > 0.0) {
        return Err(MetricsError::InvalidParameter {
            what: "integration_s",
            value: integration_s,
            reason: "must be a positive finite number of seconds",
        });
    }
    let len = ((integration_s * sample_rate_hz).round() as usize).max(1);
    if weighted_mps2.len() < len {
        return Ok(None);
    }
    // Sliding sum of squares; re-summed every window start would be O(n * len).
    let squares: Vec<f64> = weighted_mps2.iter().map(|a| a * a).collect();
    let mut sum: f64 = squares[..len].iter().sum();
    let mut max_sum = sum;
    for i in len..squares.len() {
        sum += squares[i] - squares[i - len];
        // Subtraction can leave a tiny negative sum after a loud transient; it is a square sum.
        sum = sum.max(0.0);
        max_sum = if max_sum.is_nan() || sum.is_nan() {
            f64::NAN
        } else {
            max_sum.max(sum)
        };
    }
    Ok(Some((max_sum / len as f64).sqrt()))
}

/// The ISO 2631-1 figures of one weighted acceleration series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WeightedVibration {
    /// RMS of the Wk-weighted acceleration, a_w, m/s^2.
    pub rms_mps2: f64,
    /// Peak |a_w|, m/s^2.
    pub peak_mps2: f64,
    /// Peak over RMS; ISO 2631-1 considers the RMS method alone sufficient up to 9. `None` for
    /// an all-zero signal, where it is undefined (and NaN would not survive JSON).
    pub crest_factor: Option<f64>,
    /// Vibration dose value, m/s^1.75.
    pub vdv_mps1_75: f64,
    /// Maximum 1 s running RMS, m/s^2; `None` for a window shorter than 1 s.
    pub mtvv_mps2: Option<f64>,
}

/// All ISO 2631-1 figures of an already weighted series (see [`wk_weighted`]).
pub fn weighted_vibration(weighted_mps2: &[f64], sample_rate_hz: f64) -> Result<WeightedVibration> {
    require_sample_rate(sample_rate_hz)?;
    if weighted_mps2.is_empty() {
        return Err(MetricsError::Empty {
            what: "weighted acceleration",
        });
    }
    require_finite("weighted acceleration", weighted_mps2)?;
    Ok(WeightedVibration {
        rms_mps2: rms(weighted_mps2),
        peak_mps2: peak_abs(weighted_mps2),
        crest_factor: Some(crest_factor(weighted_mps2)).filter(|c| c.is_finite()),
        vdv_mps1_75: vdv(weighted_mps2, sample_rate_hz),
        mtvv_mps2: mtvv(weighted_mps2, sample_rate_hz, MTVV_INTEGRATION_S)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wk_needs_a_sample_rate_above_twice_its_low_pass_corner() {
        assert!(weighting_filter(&WK, 200.0).is_err());
        assert!(weighting_filter(&WK, 250.0).is_ok());
        assert!(weighting_filter(&WK, f64::NAN).is_err());
        assert!(weighting_filter(&WK, -1.0).is_err());
    }

    #[test]
    fn mtvv_of_a_burst_is_the_rms_of_the_burst_over_one_second() {
        let fs = 100.0;
        // 3 s of silence, 1 s of a constant 2 m/s^2, 3 s of silence.
        let mut x = vec![0.0; 700];
        x[300..400].iter_mut().for_each(|v| *v = 2.0);
        let m = mtvv(&x, fs, 1.0).unwrap().unwrap();
        assert!((m - 2.0).abs() < 1e-12, "{m}");
        assert!((rms(&x) - 2.0 / 7f64.sqrt()).abs() < 1e-12);
        assert_eq!(mtvv(&x[..50], fs, 1.0).unwrap(), None);
    }

    #[test]
    fn crest_factor_of_a_sine_is_root_two() {
        let x: Vec<f64> = (0..1000)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 / 100.0 + 0.3).sin())
            .collect();
        assert!((crest_factor(&x) - 2f64.sqrt()).abs() < 1e-3);
        assert!(crest_factor(&[0.0; 10]).is_nan());
    }
}
