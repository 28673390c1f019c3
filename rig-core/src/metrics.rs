//! Metrics over sample series: pure functions, no I/O. The report and sim-rig's offline simulation
//! use the same functions, so a figure means the same thing wherever it is printed.

/// Root mean square of a series; 0 for an empty one.
pub fn rms(samples: &[f64]) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    (samples.iter().map(|x| x * x).sum::<f64>() / samples.len() as f64).sqrt()
}

/// Largest absolute value of a series; 0 for an empty one.
pub fn peak_abs(samples: &[f64]) -> f64 {
    samples.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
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
}
