//! Welch PSD against known spectra: white noise (flat at sigma^2 / (f_s / 2), integral sigma^2) and
//! sines (all power A^2 / 2 at the sine's frequency), on and off the bin grid.

use std::f64::consts::PI;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rig_core::metrics::{MetricsError, std_dev, welch_psd};

const FS_HZ: f64 = 1000.0;

fn white_noise(sigma: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, sigma).unwrap();
    (0..n).map(|_| normal.sample(&mut rng)).collect()
}

#[test]
fn white_noise_psd_is_flat_and_integrates_to_the_variance() {
    let sigma = 2.0;
    let x = white_noise(sigma, 200_000, 7);
    let psd = welch_psd(&x, FS_HZ, 1024).unwrap();
    assert_eq!(psd.frequencies_hz.len(), 513);
    assert_eq!(psd.resolution_hz, FS_HZ / 1024.0);
    assert_eq!(psd.segments, (200_000 - 1024) / 512 + 1);

    let variance = std_dev(&x).powi(2);
    let total = psd.total_power();
    // Each segment's windowed variance estimates sigma^2; 389 averaged segments leave ~0.3 % noise.
    assert!(
        (total - variance).abs() / variance < 0.01,
        "{total} vs {variance}"
    );
    // Flat: sigma^2 spread over 0 .. f_s / 2.
    let level = sigma * sigma / (FS_HZ / 2.0);
    for (lo, hi) in [(10.0, 100.0), (100.0, 250.0), (250.0, 490.0)] {
        let band = psd.band_power(lo, hi);
        let bins = psd
            .frequencies_hz
            .iter()
            .filter(|&&f| f >= lo && f <= hi)
            .count() as f64;
        let mean_density = band / (bins * psd.resolution_hz);
        assert!(
            (mean_density - level).abs() / level < 0.03,
            "{lo}..{hi} Hz: {mean_density} vs {level}"
        );
    }
}

#[test]
fn a_sine_puts_its_mean_square_at_its_frequency() {
    let amplitude = 0.3;
    // On the grid (bin 41 of 1000 / 1024 Hz) and between bins.
    for f in [41.0 * FS_HZ / 1024.0, 12.34] {
        let x: Vec<f64> = (0..50_000)
            .map(|i| amplitude * (2.0 * PI * f * i as f64 / FS_HZ + 0.4).sin())
            .collect();
        let psd = welch_psd(&x, FS_HZ, 1024).unwrap();
        let mean_square = amplitude * amplitude / 2.0;
        let total = psd.total_power();
        assert!(
            (total - mean_square).abs() / mean_square < 0.01,
            "{f} Hz: total {total} vs {mean_square}"
        );
        // Hann leaks into the neighbouring bins only: +/- 3 bins hold all but a trace of it.
        let band = psd.band_power(f - 3.0 * psd.resolution_hz, f + 3.0 * psd.resolution_hz);
        assert!(
            (band - mean_square).abs() / mean_square < 0.01,
            "{f} Hz: band {band}"
        );
        let peak = psd
            .density
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0;
        assert!((psd.frequencies_hz[peak] - f).abs() <= psd.resolution_hz / 2.0);
    }
}

#[test]
fn odd_segment_lengths_work_too() {
    let x = white_noise(1.0, 20_000, 3);
    let psd = welch_psd(&x, FS_HZ, 1001).unwrap();
    assert_eq!(psd.frequencies_hz.len(), 501);
    let variance = std_dev(&x).powi(2);
    assert!((psd.total_power() - variance).abs() / variance < 0.03);
}

#[test]
fn a_constant_offset_does_not_enter_the_spectrum() {
    let x: Vec<f64> = white_noise(1.0, 20_000, 5)
        .iter()
        .map(|v| v + 9.81)
        .collect();
    let psd = welch_psd(&x, FS_HZ, 512).unwrap();
    assert!(psd.total_power() < 1.1);
}

#[test]
fn unusable_input_is_an_error() {
    assert!(matches!(
        welch_psd(&[0.0; 100], FS_HZ, 256),
        Err(MetricsError::TooShort {
            needed: 256,
            got: 100,
            ..
        })
    ));
    assert!(welch_psd(&[0.0; 100], FS_HZ, 1).is_err());
    assert!(welch_psd(&[0.0; 100], 0.0, 16).is_err());
    let mut x = vec![0.0; 100];
    x[50] = f64::NAN;
    assert_eq!(
        welch_psd(&x, FS_HZ, 16).unwrap_err().to_string(),
        "welch_psd input: sample 50 is NaN, expected a finite number"
    );
}
