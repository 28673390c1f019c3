//! The Wk weighting and the ISO 2631-1 figures against the standard: the gain of pure sines through
//! the digital filter versus the analogue definition of Annex A (written out independently here)
//! and versus the tabulated values of Table 3; VDV and crest factor of sines in closed form.

use std::f64::consts::PI;

use rig_core::metrics::iso2631::{WK, weighting_filter};
use rig_core::metrics::{rms, vdv, weighted_vibration, wk_weighted};

const FS_HZ: f64 = 1000.0;

/// |Wk(j 2 pi f)| from ISO 2631-1:1997 Annex A, with the parameters of Table A.2 written out
/// again here rather than taken from the library.
fn wk_analogue(f_hz: f64) -> f64 {
    #[derive(Clone, Copy)]
    struct C(f64, f64);
    impl C {
        fn abs(self) -> f64 {
            self.0.hypot(self.1)
        }
    }
    let w = |f: f64| 2.0 * PI * f;
    // p = j w; only |H| is needed, so each factor is written as the complex number it is at
    // p = j w (`p` below holds w): 1 + p / (Q wc) + (p / wc)^2 = (1 - (w / wc)^2) + j w / (Q wc).
    let p = w(f_hz);
    let quad = |wc: f64, q: f64| C(1.0 - (p / wc).powi(2), p / (q * wc));
    let sqrt2 = 2f64.sqrt();
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    // High-pass 1 / (1 + sqrt2 w1 / p + (w1 / p)^2) = 1 / (1 - (w1/p)^2 - j sqrt2 w1 / p).
    let hh = 1.0 / C(1.0 - (w1 / p).powi(2), -sqrt2 * w1 / p).abs();
    let hl = 1.0 / quad(w2, 1.0 / sqrt2).abs();
    let ht = C(1.0, p / w3).abs() / quad(w4, 0.63).abs();
    let hs = quad(w5, 0.91).abs() / quad(w6, 0.91).abs() * (w5 / w6).powi(2);
    hh * hl * ht * hs
}

/// `n` samples at `FS_HZ` of a sine of `amplitude` at `f_hz`, from phase 0.
fn sine(amplitude: f64, f_hz: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| amplitude * (2.0 * PI * f_hz * i as f64 / FS_HZ).sin())
        .collect()
}

/// `got` is within `tolerance` of `want`, relative to `want`; `what` names the figure.
#[track_caller]
fn assert_relative(what: &str, got: f64, want: f64, tolerance: f64) {
    assert!(
        (got - want).abs() / want < tolerance,
        "{what}: {got} vs {want}"
    );
}

/// The gain of the digital Wk filter for a unit sine at `f_hz`, measured in steady state: RMS of
/// the output over whole periods after the filter has settled, times sqrt 2.
fn measured_gain(f_hz: f64) -> f64 {
    let settle_s = 30.0;
    let periods = (10.0 * f_hz).ceil().max(10.0);
    let measure = (periods / f_hz * FS_HZ).round() as usize;
    let settle = (settle_s * FS_HZ) as usize;
    let y = wk_weighted(&sine(1.0, f_hz, settle + measure), FS_HZ).unwrap();
    rms(&y[settle..]) * 2f64.sqrt()
}

#[test]
fn the_analogue_formula_reproduces_table_3_of_iso_2631_1() {
    // ISO 2631-1:1997 Table 3, Wk factors at the nominal one-third-octave centres.
    let table = [
        (0.5, 0.418),
        (0.63, 0.459),
        (0.8, 0.477),
        (1.0, 0.482),
        (1.25, 0.484),
        (1.6, 0.494),
        (2.0, 0.531),
        (2.5, 0.631),
        (3.15, 0.804),
        (4.0, 0.967),
        (5.0, 1.039),
        (6.3, 1.054),
        (8.0, 1.036),
        (10.0, 0.988),
        (12.5, 0.902),
        (16.0, 0.768),
        (20.0, 0.636),
        (25.0, 0.513),
        (31.5, 0.405),
        (40.0, 0.314),
        (50.0, 0.246),
        (63.0, 0.186),
        (80.0, 0.132),
    ];
    for (f, expected) in table {
        assert_relative(&format!("{f} Hz"), wk_analogue(f), expected, 0.003);
    }
}

#[test]
fn sines_through_the_digital_wk_have_the_analogue_gain_at_1_khz() {
    // Relative tolerance per frequency: the bilinear low-pass must fall to zero at 500 Hz, so the
    // digital curve leaves the analogue one as f approaches the band limit of 100 Hz.
    let cases = [
        (0.5, 1e-3),
        (1.0, 1e-3),
        (2.0, 1e-3),
        (4.0, 1e-3),
        (5.0, 1e-3),
        (8.0, 1e-3),
        (16.0, 1e-3),
        (31.5, 0.005),
        (63.0, 0.015),
    ];
    for (f, tolerance) in cases {
        let measured = measured_gain(f);
        let analogue = wk_analogue(f);
        let error = (measured - analogue) / analogue;
        eprintln!(
            "{f:>5} Hz: digital {measured:.5} analogue {analogue:.5} ({:+.3} %)",
            100.0 * error
        );
        assert!(
            error.abs() < tolerance,
            "{f} Hz: digital {measured:.5} analogue {analogue:.5} ({:+.3} %)",
            100.0 * error
        );
    }
}

#[test]
fn sines_through_the_digital_wk_have_the_tabulated_gain() {
    // Table 3 values, to the 3 significant figures printed plus the analogue formula's 0.3 %.
    for (f, expected) in [
        (1.0, 0.482),
        (2.0, 0.531),
        (4.0, 0.967),
        (8.0, 1.036),
        (16.0, 0.768),
    ] {
        assert_relative(&format!("{f} Hz"), measured_gain(f), expected, 0.01);
    }
}

#[test]
fn the_filter_frequency_response_agrees_with_the_measured_sine_gain() {
    // The cascade's evaluated |H(e^jw)| and the time-domain measurement are two routes to the same
    // number: a check on the filter loop itself.
    let cascade = weighting_filter(&WK, FS_HZ).unwrap();
    for f in [0.5, 4.0, 31.5] {
        let g = cascade.gain_at(f, FS_HZ);
        assert_relative(&format!("{f} Hz"), measured_gain(f), g, 2e-3);
    }
}

#[test]
fn vdv_of_a_sine_is_the_fourth_root_of_three_eighths_a4_t() {
    // Over whole periods, the mean of sin^4 is 3/8.
    let (a, f, t) = (1.7, 4.0, 8.0);
    let x = sine(a, f, (t * FS_HZ) as usize);
    let expected = (a.powi(4) * t * 3.0 / 8.0).powf(0.25);
    assert!((vdv(&x, FS_HZ) - expected).abs() < 1e-12 * expected);
}

#[test]
fn weighted_figures_of_a_settled_sine() {
    // A 4 Hz sine of 1 m/s^2 amplitude: a_w is a sine of amplitude |Wk(4 Hz)|.
    let f = 4.0;
    let settle = 20_000;
    let y = wk_weighted(&sine(1.0, f, settle + 10_000), FS_HZ).unwrap();
    let w = weighted_vibration(&y[settle..], FS_HZ).unwrap();
    let amplitude = wk_analogue(f);
    assert!((w.rms_mps2 - amplitude / 2f64.sqrt()).abs() / amplitude < 0.01);
    assert_relative("peak", w.peak_mps2, amplitude, 0.01);
    assert!((w.crest_factor.unwrap() - 2f64.sqrt()).abs() < 1e-3);
    let vdv_expected = (amplitude.powi(4) * 10.0 * 3.0 / 8.0).powf(0.25);
    assert_relative("vdv", w.vdv_mps1_75, vdv_expected, 0.01);
    // A steady sine's 1 s running RMS is its RMS (1 s holds 4 whole periods).
    assert!((w.mtvv_mps2.unwrap() - w.rms_mps2).abs() < 1e-3 * w.rms_mps2);
}

#[test]
fn wk_rejects_non_finite_samples_and_low_sample_rates() {
    assert_eq!(
        wk_weighted(&[0.0, f64::INFINITY], FS_HZ)
            .unwrap_err()
            .to_string(),
        "acceleration_mps2: sample 1 is inf, expected a finite number"
    );
    assert!(wk_weighted(&[0.0; 10], 100.0).is_err());
    assert!(weighted_vibration(&[], FS_HZ).is_err());
}
