//! Power spectral density by Welch's method, for the report's PSD plots.
//!
//! Segments of `segment_len` samples overlapping by half, each with its mean removed and a
//! periodic Hann window applied; the one-sided periodograms are averaged. Density scaling:
//! P_k = c |X_k|^2 / (f_s sum w_n^2), c = 2 except at DC and Nyquist, in unit^2/Hz, so that
//! sum P_k df (df = f_s / segment_len) equals the mean windowed variance of the segments: the
//! integral of the PSD is the variance of the signal. (Same conventions as `scipy.signal.welch`
//! with its defaults.) `realfft` does not normalise; the scaling above accounts for that.

use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};

use super::error::{MetricsError, Result, require_finite, require_sample_rate};

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Psd {
    /// Bin frequencies, 0 to f_s / 2, Hz.
    pub frequencies_hz: Vec<f64>,
    /// Density in (unit of the input)^2 / Hz.
    pub density: Vec<f64>,
    /// Bin spacing df, Hz.
    pub resolution_hz: f64,
    /// Segments averaged.
    pub segments: usize,
}

impl Psd {
    /// Integral of the density over all bins, the signal's variance (unit^2).
    pub fn total_power(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution_hz
    }

    /// Integral of the density over the bins with lo_hz <= f <= hi_hz (unit^2).
    pub fn band_power(&self, lo_hz: f64, hi_hz: f64) -> f64 {
        self.frequencies_hz
            .iter()
            .zip(&self.density)
            .filter(|&(&f, _)| f >= lo_hz && f <= hi_hz)
            .map(|(_, p)| p)
            .sum::<f64>()
            * self.resolution_hz
    }
}

/// The Welch PSD of `samples` with segments of `segment_len` samples (a power of two is fastest;
/// the resolution is f_s / segment_len). Samples after the last whole segment are not used.
pub fn welch_psd(samples: &[f64], sample_rate_hz: f64, segment_len: usize) -> Result<Psd> {
    require_sample_rate(sample_rate_hz)?;
    if segment_len < 2 {
        return Err(MetricsError::InvalidParameter {
            what: "segment_len",
            value: segment_len as f64,
            reason: "a segment needs at least 2 samples",
        });
    }
    if samples.len() < segment_len {
        return Err(MetricsError::TooShort {
            what: "welch_psd input (one segment)",
            needed: segment_len,
            got: samples.len(),
        });
    }
    require_finite("welch_psd input", samples)?;

    let n = segment_len;
    let window: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos())
        .collect();
    let window_power: f64 = window.iter().map(|w| w * w).sum();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut input = fft.make_input_vec();
    let mut spectrum = fft.make_output_vec();
    let bins = spectrum.len();
    let mut density = vec![0.0; bins];

    let hop = n - n / 2;
    let segments = (samples.len() - n) / hop + 1;
    for s in 0..segments {
        let segment = &samples[s * hop..s * hop + n];
        let m = segment.iter().sum::<f64>() / n as f64;
        for ((x, &v), &w) in input.iter_mut().zip(segment).zip(&window) {
            *x = (v - m) * w;
        }
        fft.process(&mut input, &mut spectrum)
            .expect("buffers come from the plan, so their lengths match");
        for (p, c) in density.iter_mut().zip(&spectrum) {
            *p += c.norm_sqr();
        }
    }
    let scale = 1.0 / (sample_rate_hz * window_power * segments as f64);
    for (k, p) in density.iter_mut().enumerate() {
        // One-sided: fold the negative frequencies onto the positive ones; DC and (for even n)
        // Nyquist have no mirror image.
        let nyquist = n.is_multiple_of(2) && k == bins - 1;
        *p *= if k == 0 || nyquist {
            scale
        } else {
            2.0 * scale
        };
    }
    let resolution_hz = sample_rate_hz / n as f64;
    Ok(Psd {
        frequencies_hz: (0..bins).map(|k| k as f64 * resolution_hz).collect(),
        density,
        resolution_hz,
        segments,
    })
}
