//! Property tests: no metric function panics on any input, empty, NaN and infinite samples
//! included; the checked functions answer with an error, the total ones propagate NaN.

use proptest::prelude::*;
use rig_core::metrics::{
    RunParams, RunSeries, StaticReference, StepSpec, TimeWindow, improvement_rate_pct, mean,
    peak_abs, repeat_stats, rms, run_metrics, step_metrics, t_quantile, welch_psd,
};

/// Samples that are mostly ordinary numbers, sometimes NaN, infinite or huge.
fn sample() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -10.0..10.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => any::<f64>(),
    ]
}

fn series(max_len: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(sample(), 0..max_len)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn reductions_propagate_nan(x in series(64)) {
        let (r, p, m) = (rms(&x), peak_abs(&x), mean(&x));
        if x.iter().any(|v| v.is_nan()) {
            prop_assert!(r.is_nan() && p.is_nan() && m.is_nan());
        }
        if x.iter().all(|v| v.is_finite()) && !x.is_empty() {
            prop_assert!(p >= 0.0 && r >= 0.0 && r <= p * (1.0 + 1e-12) || r.is_infinite());
        }
    }

    #[test]
    fn run_metrics_never_panics(
        len in 0usize..600,
        fs in prop_oneof![Just(1000.0), Just(250.0), Just(100.0), Just(0.0), Just(f64::NAN)],
        t0 in prop_oneof![Just(0.0), Just(-1.0), Just(f64::NAN)],
        start in -0.5..1.0f64,
        duration in -0.1..1.0f64,
        pre_roll in prop_oneof![Just(None), (-0.1..0.5f64).prop_map(Some)],
        step_at in prop_oneof![Just(None), (-0.1..1.0f64).prop_map(Some)],
        bad in prop::option::of((0usize..4, 0usize..600, sample())),
    ) {
        let ramp: Vec<f64> = (0..len).map(|i| (i as f64 * 0.01).sin()).collect();
        let mut s = RunSeries {
            sample_rate_hz: fs,
            t0_s: t0,
            sprung_displacement_m: ramp.iter().map(|v| 0.1 + 0.05 * v).collect(),
            body_acceleration_mps2: ramp.clone(),
            suspension_deflection_m: ramp.iter().map(|v| 0.2 + 0.01 * v).collect(),
            tire_deflection_m: ramp.iter().map(|v| 0.03 + 0.001 * v).collect(),
        };
        if let Some((channel, index, value)) = bad {
            let c = match channel {
                0 => &mut s.sprung_displacement_m,
                1 => &mut s.body_acceleration_mps2,
                2 => &mut s.suspension_deflection_m,
                _ => &mut s.tire_deflection_m,
            };
            if index < c.len() {
                c[index] = value;
            } else {
                c.push(value);
            }
        }
        let params = RunParams {
            window: TimeWindow { start_s: start, end_s: start + duration },
            reference: match pre_roll {
                Some(d) => StaticReference::PreRoll { duration_s: d },
                None => StaticReference::WindowMean,
            },
            tire_stiffness_n_per_m: 650e3,
            static_tire_load_n: 20e3,
            step: step_at.map(StepSpec::at),
        };
        if let Ok(m) = run_metrics(&s, &params) {
            prop_assert!(m.samples > 0);
        }
    }

    #[test]
    fn step_metrics_never_panics(x in series(300), initial in sample(), delay in sample(),
                                 band in sample(), tail in sample()) {
        let spec = StepSpec { start_s: 0.0, settling_band: band, final_value_s: tail };
        let _ = step_metrics(&x, 100.0, delay, initial, &spec);
    }

    #[test]
    fn welch_never_panics(x in series(300), segment in 0usize..400, fs in sample()) {
        if let Ok(psd) = welch_psd(&x, fs, segment) {
            prop_assert!(psd.density.iter().all(|p| p.is_finite() && *p >= 0.0));
        }
    }

    #[test]
    fn statistics_never_panic(x in series(40), p in sample(), nu in sample(), a in sample(), b in sample()) {
        if let Ok(s) = repeat_stats(&x) {
            prop_assert_eq!(s.n, x.len());
            prop_assert!(s.min <= s.max);
        }
        if let Ok(t) = t_quantile(p, nu) {
            prop_assert!(t.is_finite());
            prop_assert_eq!(t > 0.0, p > 0.5);
        }
        let _ = improvement_rate_pct(a, b);
    }
}
