//! Power spectral density estimation (Welch's method): what the road fit and the road tests
//! measure a profile with, written independently of the generator.
//!
//! Segments of `segment_len` samples overlapping by half, each with its least-squares line
//! removed (long waves and offsets would otherwise leak) and a periodic Hann window, one-sided
//! density `P_k = 2 |Y_k|^2 dx / sum(w^2)` (no doubling at 0 and Nyquist), averaged over segments.
//! Normalised so that `sum P_k dn` is the (detrended) mean square: density in units^2 per
//! cycle per unit of spacing, e.g. m^2 per cycle/m = m^3 for a profile sampled in metres.

use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// A one-sided PSD: bin `k` is at `k * resolution`.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin spacing, cycles per unit of sample spacing.
    pub resolution: f64,
    /// One-sided density per bin, in the samples' unit squared per (cycle per unit of spacing): m^3
    /// for a profile sampled in metres.
    pub density: Vec<f64>,
    /// Segments averaged.
    pub segments: usize,
}

impl Psd {
    /// Frequency of bin `k`.
    pub fn frequency(&self, k: usize) -> f64 {
        k as f64 * self.resolution
    }
}

/// Why a PSD could not be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    /// The sample spacing is not a positive number.
    #[error("sample spacing {spacing} must be a positive number")]
    Spacing {
        /// The spacing given.
        spacing: f64,
    },
    /// Segments shorter than 8 samples.
    #[error("segment of {segment_len} samples: at least 8 are needed")]
    SegmentTooShort {
        /// The segment length given, in samples.
        segment_len: usize,
    },
    /// Fewer samples than one segment.
    #[error("{samples} samples are fewer than one segment of {segment_len}")]
    TooFewSamples {
        /// Samples given.
        samples: usize,
        /// The segment length, in samples.
        segment_len: usize,
    },
}

/// Welch PSD of `samples` taken every `spacing` (seconds, metres...), segments of `segment_len`.
pub fn welch_psd(samples: &[f64], spacing: f64, segment_len: usize) -> Result<Psd, SpectrumError> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(SpectrumError::Spacing { spacing });
    }
    if segment_len < 8 {
        return Err(SpectrumError::SegmentTooShort { segment_len });
    }
    if samples.len() < segment_len {
        return Err(SpectrumError::TooFewSamples {
            samples: samples.len(),
            segment_len,
        });
    }
    let n = segment_len;
    let window: Vec<f64> = (0..n)
        .map(|j| 0.5 * (1.0 - (2.0 * PI * j as f64 / n as f64).cos()))
        .collect();
    let window_power: f64 = window.iter().map(|w| w * w).sum();
    let forward = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut input = forward.make_input_vec();
    let mut output = forward.make_output_vec();
    let mut scratch = forward.make_scratch_vec();
    let mut density = vec![0.0; output.len()];
    let hop = n / 2;
    let mut segments = 0;
    let mut start = 0;
    while start + n <= samples.len() {
        let segment = &samples[start..start + n];
        let (offset, slope) = line_fit(segment);
        for (j, (slot, x)) in input.iter_mut().zip(segment).enumerate() {
            *slot = (x - offset - slope * j as f64) * window[j];
        }
        forward
            .process_with_scratch(&mut input, &mut output, &mut scratch)
            .expect("buffers come from the plan");
        for (d, y) in density.iter_mut().zip(&output) {
            *d += y.norm_sqr();
        }
        segments += 1;
        start += hop;
    }
    let last = density.len() - 1;
    for (k, d) in density.iter_mut().enumerate() {
        let one_sided = if k == 0 || (k == last && n.is_multiple_of(2)) {
            1.0
        } else {
            2.0
        };
        *d *= one_sided * spacing / (window_power * segments as f64);
    }
    Ok(Psd {
        resolution: 1.0 / (n as f64 * spacing),
        density,
        segments,
    })
}

/// Least-squares line `offset + slope * j` through `y[j]`.
fn line_fit(y: &[f64]) -> (f64, f64) {
    let n = y.len() as f64;
    let mean_j = (n - 1.0) / 2.0;
    let mean_y = y.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (j, v) in y.iter().enumerate() {
        let dj = j as f64 - mean_j;
        sxy += dj * (v - mean_y);
        sxx += dj * dj;
    }
    let slope = sxy / sxx;
    (mean_y - slope * mean_j, slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sinusoid_s_power_is_its_mean_square() {
        let (dx, n) = (0.01, 20_000);
        let (a, f) = (0.3, 7.3);
        let x: Vec<f64> = (0..n)
            .map(|j| a * (2.0 * PI * f * j as f64 * dx).sin())
            .collect();
        let psd = welch_psd(&x, dx, 2048).unwrap();
        let power: f64 = psd.density.iter().sum::<f64>() * psd.resolution;
        assert!((power - a * a / 2.0).abs() < 1e-3 * a * a, "{power}");
        let peak = (0..psd.density.len())
            .max_by(|&i, &j| psd.density[i].total_cmp(&psd.density[j]))
            .unwrap();
        assert!((psd.frequency(peak) - f).abs() <= psd.resolution);
    }

    #[test]
    fn white_noise_is_flat_at_twice_variance_times_spacing() {
        // A fixed linear congruential sequence: uniform in [-0.5, 0.5), variance 1/12.
        let mut state: u64 = 12345;
        let x: Vec<f64> = (0..200_000)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let dx = 0.002;
        let psd = welch_psd(&x, dx, 1024).unwrap();
        let expected = 2.0 * dx / 12.0;
        // Average over the interior bins (the detrend and window bend the first few).
        let interior = &psd.density[8..psd.density.len() - 1];
        let mean = interior.iter().sum::<f64>() / interior.len() as f64;
        assert!((mean / expected - 1.0).abs() < 0.01, "{mean} vs {expected}");
    }
}
