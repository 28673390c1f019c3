//! Reductions of one sample series to one number: RMS, peak, mean, standard deviation.
//!
//! These are total functions, they never fail and never panic: a NaN anywhere in the input gives
//! NaN (it is propagated, never skipped, so a corrupt channel cannot produce a plausible figure),
//! and an empty series gives the value stated on each function. The checked entry points
//! ([`super::run_metrics`] and friends) reject non-finite samples with an error before they get here.

/// Root mean square of a series; 0 for an empty one.
pub fn rms(samples: &[f64]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    (samples.iter().map(|x| x * x).sum::<f64>() / samples.len() as f64).sqrt()
}

/// Largest absolute value of a series; 0 for an empty one, NaN if any sample is NaN.
pub fn peak_abs(samples: &[f64]) -> f64 {
    // f64::max ignores a NaN operand, which would hide a corrupt sample: propagate it instead.
    samples.iter().fold(0.0_f64, |m, x| {
        if m.is_nan() || x.is_nan() {
            f64::NAN
        } else {
            m.max(x.abs())
        }
    })
}

/// Arithmetic mean; NaN for an empty series.
pub fn mean(samples: &[f64]) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    samples.iter().sum::<f64>() / samples.len() as f64
}

/// Standard deviation of a signal about its own mean, dividing by N (the "AC RMS" of a signal,
/// as for the dynamic load coefficient); NaN for an empty series. For the spread of a sample of
/// repeats, dividing by N - 1, see [`super::stats::sample_std_dev`].
pub fn std_dev(samples: &[f64]) -> f64 {
    let m = mean(samples);
    let squares: f64 = samples.iter().map(|x| (x - m) * (x - m)).sum();
    (squares / samples.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_of_a_full_period_sine_is_amplitude_over_root_two() {
        let n = 1000;
        let a = 0.05;
        let x: Vec<f64> = (0..n)
            .map(|i| a * (2.0 * std::f64::consts::PI * i as f64 / n as f64).sin())
            .collect();
        assert!((rms(&x) - a / 2f64.sqrt()).abs() < 1e-12);
        assert!((peak_abs(&x) - a).abs() < 1e-6);
    }

    #[test]
    fn peak_abs_propagates_nan_wherever_it_is() {
        assert!(peak_abs(&[f64::NAN, 1.0]).is_nan());
        assert!(peak_abs(&[1.0, f64::NAN]).is_nan());
        assert!(rms(&[1.0, f64::NAN]).is_nan());
    }

    #[test]
    fn empty_series_give_the_documented_values() {
        assert_eq!(rms(&[]), 0.0);
        assert_eq!(peak_abs(&[]), 0.0);
        assert!(mean(&[]).is_nan());
        assert!(std_dev(&[]).is_nan());
    }

    #[test]
    fn std_dev_of_a_square_wave_about_an_offset_is_its_half_amplitude() {
        // +/-1 about 3: the offset must not enter.
        let x: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { 4.0 } else { 2.0 })
            .collect();
        assert!((mean(&x) - 3.0).abs() < 1e-12);
        assert!((std_dev(&x) - 1.0).abs() < 1e-12);
    }
}
