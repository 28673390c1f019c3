//! The ISO 8608 road generator checked against the standard: the PSD of generated profiles
//! (measured with Welch's method, averaged over seeds) against the class bounds, the fitted
//! `Gd(n0)` against the class mean, the mean square against the band integral of the PSD, and
//! seeds for reproducibility.

use rig_core::excitation::iso8608::{N0_CYCLES_PER_M, band_power_m2};
use rig_core::excitation::spectrum::welch_psd;
use rig_core::excitation::*;

/// A long record (3 km, 33 of the band's longest waves) so Welch segments of 819 m resolve the
/// band down to its lower edge, sampled every 5 cm (Nyquist 10 cycles/m, above the band).
fn long_road(method: RoadMethod, class: RoadClass) -> RoadSpec {
    let mut spec = RoadSpec::new(class, 10.0, 300.0);
    spec.method = method;
    spec
}
const LONG_RATE_HZ: f64 = 200.0;
const LONG_SPACING_M: f64 = 10.0 / LONG_RATE_HZ;
const SEGMENT: usize = 16_384;
const SEEDS: u64 = 32;

fn mean_square(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64
}

/// Over `SEEDS` class D profiles of `method`: the seed-averaged Welch PSD against the class
/// bounds and its fitted `Gd(n0)` against the class mean; each profile's mean square, and
/// their average, against the band integral of the PSD (returned for per-method checks).
fn check_class_d_against_the_standard(method: RoadMethod) -> Vec<f64> {
    let spec = long_road(method, RoadClass::D);
    let mut psd: Vec<f64> = Vec::new();
    let mut dn = 0.0;
    let mut mean_squares = Vec::new();
    for seed in 1..=SEEDS {
        let profile = sample(&spec.build(seed).unwrap(), LONG_RATE_HZ).displacement_m;
        mean_squares.push(mean_square(&profile));
        let one = welch_psd(&profile, LONG_SPACING_M, SEGMENT).unwrap();
        dn = one.resolution;
        psd.resize(one.density.len(), 0.0);
        for (m, p) in psd.iter_mut().zip(&one.density) {
            *m += p / SEEDS as f64;
        }
    }
    let (lower, upper) = RoadClass::D.bounds_m3();
    let band = Band::ISO_8608;
    // Bins two bin widths inside the band: the Hann window's main lobe straddles the band's
    // sharp edges nearer than that.
    let (mut bins, mut flattened_sum) = (0, 0.0);
    let (mut lowest, mut highest) = (f64::INFINITY, 0.0f64);
    for (k, p) in psd.iter().enumerate() {
        let n = k as f64 * dn;
        if n < band.min_cycles_per_m + 2.0 * dn || n > band.max_cycles_per_m - 2.0 * dn {
            continue;
        }
        let shape = (n / N0_CYCLES_PER_M).powi(-2);
        assert!(
            (lower * shape..=upper * shape).contains(p),
            "{method:?}: PSD {p:e} m^3 at n = {n:.4} cycles/m is outside class D ({:e}..{:e})",
            lower * shape,
            upper * shape
        );
        let flattened = p / shape;
        flattened_sum += flattened;
        lowest = lowest.min(flattened);
        highest = highest.max(flattened);
        bins += 1;
    }
    assert!(bins > 2000, "{bins} bins checked");
    // Gd(n0) with the slope fixed at -2 (inverse-variance weighted least squares).
    let fitted = flattened_sum / bins as f64;
    let mean = RoadClass::D.gd_n0_m3();
    assert!(
        (fitted / mean - 1.0).abs() < 0.10,
        "{method:?}: fitted Gd(n0) {fitted:e} m^3 vs class mean {mean:e}"
    );
    eprintln!(
        "{method:?}: fitted Gd(n0) / class mean = {:.4}; bins within {:.3}..{:.3} of it",
        fitted / mean,
        lowest / mean,
        highest / mean
    );
    mean_squares
}

/// integral of Gd over 0.011..2.83 cycles/m for class D: 9.273e-4 m^2 (30.5 mm rms).
fn class_d_band_integral_m2() -> f64 {
    band_power_m2(RoadClass::D.gd_n0_m3(), 0.011, 2.83)
}

#[test]
fn harmonic_class_d_matches_the_standard() {
    let expected = class_d_band_integral_m2();
    // Deterministic amplitudes: every record's mean square is the integral (the record is one
    // synthesis period, Parseval), which pins the FFT scaling and the bins' powers.
    for (seed, ms) in check_class_d_against_the_standard(RoadMethod::Harmonic)
        .iter()
        .enumerate()
    {
        assert!(
            (ms / expected - 1.0).abs() < 0.01,
            "seed {}: {ms:e} vs {expected:e}",
            seed + 1
        );
    }
}

#[test]
fn filtered_noise_class_d_matches_the_standard() {
    let expected = class_d_band_integral_m2();
    // Random amplitudes: a record's mean square scatters by about 10 % (the longest waves hold
    // most of it), so the mean of 32 is within 1.8 % (one sigma) of the integral: allow 3 sigma.
    let ms = check_class_d_against_the_standard(RoadMethod::FilteredNoise);
    let mean = ms.iter().sum::<f64>() / ms.len() as f64;
    eprintln!(
        "FilteredNoise: mean square / band integral = {:.4}",
        mean / expected
    );
    assert!(
        (mean / expected - 1.0).abs() < 0.055,
        "{mean:e} vs {expected:e}"
    );
}

#[test]
fn every_class_fits_its_own_mean_not_its_boundary() {
    // The fit must land within 10 % of each class's mean: a generator scaled to the class
    // boundary would be off by a factor 2 and fail.
    for class in RoadClass::ALL {
        let spec = long_road(RoadMethod::Harmonic, class);
        let profile = sample(&spec.build(3).unwrap(), LONG_RATE_HZ).displacement_m;
        let fit = fit_road(&profile, LONG_SPACING_M, Band::ISO_8608).unwrap();
        let ratio = fit.gd_n0_m3 / class.gd_n0_m3();
        assert!(
            (ratio - 1.0).abs() < 0.10,
            "class {class}: fitted / mean = {ratio:.3}"
        );
        assert_eq!(fit.class, Some(class));
    }
}

#[test]
fn a_ten_second_class_d_road_at_3_mps_fits_class_d() {
    // The paper's excitation, sampled at the 1 kHz control rate. A 30 m record resolves the
    // band from 0.2 cycles/m; the fit scatters by about 13 % per record.
    let spec = RoadSpec::new(RoadClass::D, 3.0, 10.0);
    let mut ratios = Vec::new();
    for seed in 1..=20 {
        let profile = sample(&spec.build(seed).unwrap(), 1000.0).displacement_m;
        let fit = fit_road(&profile, 3.0 / 1000.0, Band::ISO_8608).unwrap();
        assert_eq!(fit.class, Some(RoadClass::D), "seed {seed}: {fit:?}");
        ratios.push(fit.gd_n0_m3 / RoadClass::D.gd_n0_m3());
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    assert!(
        (mean - 1.0).abs() < 0.10,
        "mean fitted / class mean = {mean:.3}"
    );
}

#[test]
fn the_same_seed_gives_the_same_profile_bit_for_bit_and_different_seeds_differ() {
    for method in [RoadMethod::Harmonic, RoadMethod::FilteredNoise] {
        let mut spec = RoadSpec::new(RoadClass::D, 3.0, 10.0);
        spec.method = method;
        let a = sample(&spec.build(42).unwrap(), 1000.0);
        let b = sample(&spec.build(42).unwrap(), 1000.0);
        let c = sample(&spec.build(43).unwrap(), 1000.0);
        let bits = |s: &Samples| {
            s.displacement_m
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a), bits(&b), "{method:?}");
        let differing = a
            .displacement_m
            .iter()
            .zip(&c.displacement_m)
            .filter(|(x, y)| x != y)
            .count();
        assert!(
            differing > a.len() * 99 / 100,
            "{method:?}: {differing} of {}",
            a.len()
        );
        let correlation: f64 = a
            .displacement_m
            .iter()
            .zip(&c.displacement_m)
            .map(|(x, y)| x * y)
            .sum::<f64>()
            / (mean_square(&a.displacement_m) * mean_square(&c.displacement_m)).sqrt()
            / a.len() as f64;
        assert!(
            correlation.abs() < 0.9,
            "{method:?}: seeds 42 and 43 correlate {correlation:.2}"
        );
    }
    // The spec's own seed wins over the build context's.
    let mut spec = RoadSpec::new(RoadClass::D, 3.0, 10.0);
    spec.seed = Some(5);
    assert_eq!(spec.build(99).unwrap().seed(), 5);
}

#[test]
fn classes_scale_by_two_in_amplitude_for_the_same_seed() {
    // Harmonic amplitudes go as sqrt(Gd(n0)): class E is exactly twice class D.
    let d = RoadSpec::new(RoadClass::D, 3.0, 10.0).build(1).unwrap();
    let e = RoadSpec::new(RoadClass::E, 3.0, 10.0).build(1).unwrap();
    for i in 0..1000 {
        let t = i as f64 * 0.01;
        let (xd, xe) = (d.displacement_m(t), e.displacement_m(t));
        assert!(
            (xe - 2.0 * xd).abs() <= 1e-12 * xd.abs().max(1e-3),
            "t = {t}"
        );
    }
}

#[test]
fn velocity_and_acceleration_are_the_derivatives_of_displacement() {
    let road = RoadSpec::new(RoadClass::D, 3.0, 10.0).build(8).unwrap();
    let h = 1e-4;
    for i in 1..500 {
        let t = i as f64 * 0.0197;
        let dx = (road.displacement_m(t + h) - road.displacement_m(t - h)) / (2.0 * h);
        let dv = (road.velocity_mps(t + h) - road.velocity_mps(t - h)) / (2.0 * h);
        assert!((dx - road.velocity_mps(t)).abs() < 1e-6, "velocity at {t}");
        assert!(
            (dv - road.acceleration_mps2(t)).abs() < 1e-3,
            "acceleration at {t}"
        );
    }
    // Outside the excitation the profile holds its end values, at rest.
    assert_eq!(road.displacement_m(12.0), road.displacement_m(10.0));
    assert_eq!(road.velocity_mps(-1.0), 0.0);
    assert_eq!(road.acceleration_mps2(11.0), 0.0);
}

#[test]
fn the_fit_refuses_a_record_too_short_for_the_band() {
    let road = RoadSpec::new(RoadClass::D, 3.0, 0.5).build(1).unwrap();
    let profile = sample(&road, 1000.0).displacement_m;
    let err = fit_road(&profile, 0.003, Band::ISO_8608).unwrap_err();
    assert!(err.to_string().contains("too short"), "{err}");
}
