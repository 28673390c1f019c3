//! One run's metrics from synthetic series with known answers: a second-order step response
//! (overshoot and settling time in closed form), sines on static offsets (RMS, peak, tire load,
//! DLC), and the errors bad input gets.

use std::f64::consts::PI;

use rig_core::metrics::{
    MetricsError, RunMetrics, RunParams, RunSeries, StaticReference, StepSpec, StepUnavailable,
    TimeWindow, run_metrics, step_metrics,
};

const FS_HZ: f64 = 1000.0;
const K_T_N_PER_M: f64 = 650e3;
const STATIC_LOAD_N: f64 = 20e3;

/// A unit step response of a second-order system, natural frequency `fn_hz`, damping `zeta` < 1:
/// y(t) = 1 - exp(-zeta wn t) / sqrt(1 - zeta^2) sin(wd t + acos zeta), and its second derivative.
struct SecondOrder {
    zeta: f64,
    wn: f64,
}

impl SecondOrder {
    fn wd(&self) -> f64 {
        self.wn * (1.0 - self.zeta * self.zeta).sqrt()
    }
    fn sigma(&self) -> f64 {
        self.zeta * self.wn
    }
    fn y(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let r = (1.0 - self.zeta * self.zeta).sqrt();
        1.0 - (-self.sigma() * t).exp() / r * (self.wd() * t + self.zeta.acos()).sin()
    }
    fn y_ddot(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let r = (1.0 - self.zeta * self.zeta).sqrt();
        self.wn / r
            * (-self.sigma() * t).exp()
            * (self.wd() * (self.wd() * t).cos() - self.sigma() * (self.wd() * t).sin())
    }
    /// Overshoot in %, 100 exp(-zeta pi / sqrt(1 - zeta^2)).
    fn overshoot_pct(&self) -> f64 {
        100.0 * (-self.zeta * PI / (1.0 - self.zeta * self.zeta).sqrt()).exp()
    }
    /// The exact settling time into +/- band: the extremes of y - 1 are at t_k = k pi / wd with
    /// |y - 1| = exp(-sigma t_k); after the last extreme outside the band, |y - 1| falls
    /// monotonically to the next zero crossing, and the band edge is found there by bisection on
    /// the analytic response.
    fn settling_time_s(&self, band: f64) -> f64 {
        let half_period = PI / self.wd();
        let k = (1..)
            .take_while(|&k| (-self.sigma() * k as f64 * half_period).exp() > band)
            .last()
            .expect("the first overshoot exceeds the band");
        let (mut lo, mut hi) = (
            k as f64 * half_period,
            ((k + 1) as f64 * PI - self.zeta.acos()) / self.wd(),
        );
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if (self.y(mid) - 1.0).abs() > band {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// A 11 s run at 1 kHz: 1 s at rest, then a 0.05 m step of the sprung mass at `step_s`, following
/// `system`; the sensors read static offsets at rest.
fn step_run(system: &SecondOrder, step_s: f64) -> RunSeries {
    let n = 11_000;
    let t = |i: usize| i as f64 / FS_HZ;
    RunSeries {
        sample_rate_hz: FS_HZ,
        t0_s: 0.0,
        sprung_displacement_m: (0..n)
            .map(|i| 0.12 + 0.05 * system.y(t(i) - step_s))
            .collect(),
        body_acceleration_mps2: (0..n)
            .map(|i| 0.05 * system.y_ddot(t(i) - step_s))
            .collect(),
        suspension_deflection_m: (0..n)
            .map(|i| 0.2 + 0.01 * (system.y(t(i) - step_s) - system.y(t(i) - step_s - 0.05)))
            .collect(),
        tire_deflection_m: vec![0.031; n],
    }
}

fn step_params(spec: StepSpec) -> RunParams {
    RunParams {
        window: TimeWindow {
            start_s: 1.0,
            end_s: 11.0,
        },
        reference: StaticReference::PreRoll { duration_s: 1.0 },
        tire_stiffness_n_per_m: K_T_N_PER_M,
        static_tire_load_n: STATIC_LOAD_N,
        step: Some(spec),
    }
}

#[test]
fn second_order_step_overshoot_and_settling_time_match_the_closed_forms() {
    for (zeta, fn_hz) in [(0.3, 1.5), (0.5, 1.2), (0.15, 2.0)] {
        let system = SecondOrder {
            zeta,
            wn: 2.0 * PI * fn_hz,
        };
        let series = step_run(&system, 1.0);
        for band in [0.02, 0.05] {
            let spec = StepSpec {
                settling_band: band,
                ..StepSpec::at(1.0)
            };
            let m = run_metrics(&series, &step_params(spec)).unwrap();
            let step = m.step.unwrap();
            assert!((step.initial_m - 0.12).abs() < 1e-12);
            assert!((step.step_m - 0.05).abs() < 1e-9);
            assert!(
                (step.overshoot_pct - system.overshoot_pct()).abs() < 0.01,
                "zeta {zeta}: overshoot {} vs {}",
                step.overshoot_pct,
                system.overshoot_pct()
            );
            assert!((step.peak_m - 0.05 * (1.0 + system.overshoot_pct() / 100.0)).abs() < 1e-6);
            assert!((step.peak_time_s - PI / system.wd()).abs() <= 0.5 / FS_HZ);
            let expected = system.settling_time_s(band);
            let got = step.settling_time_s.unwrap();
            assert!(
                (got - expected).abs() < 1e-4,
                "zeta {zeta} band {band}: settling {got} vs {expected}"
            );
        }
    }
}

#[test]
fn a_step_between_samples_is_timed_from_its_own_start() {
    let system = SecondOrder {
        zeta: 0.3,
        wn: 2.0 * PI * 1.5,
    };
    let step_s = 1.0004;
    let series = step_run(&system, step_s);
    let m = run_metrics(&series, &step_params(StepSpec::at(step_s))).unwrap();
    let got = m.step.unwrap().settling_time_s.unwrap();
    let expected = system.settling_time_s(0.02);
    assert!((got - expected).abs() < 1e-4, "{got} vs {expected}");
}

#[test]
fn a_step_too_late_for_the_final_value_tail_leaves_only_the_step_figures_out() {
    let system = SecondOrder {
        zeta: 0.3,
        wn: 2.0 * PI * 1.5,
    };
    // 0.8 s from the step to the window's end, less than the 1 s final-value tail.
    let series = step_run(&system, 10.2);
    let m = run_metrics(&series, &step_params(StepSpec::at(10.2))).unwrap();
    assert_eq!(m.step, None);
    assert_eq!(
        m.step_unavailable,
        Some(StepUnavailable::TooShort {
            needed: 1001,
            got: 800
        })
    );
    assert!(m.body_acceleration_rms_mps2 > 0.0 && m.samples == 10_000);
    // The RMS figures are those of the same run with no step analysis asked for.
    let plain = run_metrics(
        &series,
        &RunParams {
            step: None,
            ..step_params(StepSpec::at(10.2))
        },
    )
    .unwrap();
    assert_eq!(
        RunMetrics {
            step_unavailable: None,
            ..m
        },
        plain
    );
}

#[test]
fn step_metrics_on_a_bare_series_match_the_closed_form() {
    let system = SecondOrder {
        zeta: 0.4,
        wn: 2.0 * PI,
    };
    let x: Vec<f64> = (0..8000)
        .map(|i| -0.05 * system.y(i as f64 / FS_HZ))
        .collect();
    // A downward step: overshoot is still measured in the step direction.
    let m = step_metrics(&x, FS_HZ, 0.0, 0.0, &StepSpec::at(0.0)).unwrap();
    assert!((m.step_m + 0.05).abs() < 1e-9);
    assert!((m.overshoot_pct - system.overshoot_pct()).abs() < 0.01);
    assert!((m.settling_time_s.unwrap() - system.settling_time_s(0.02)).abs() < 1e-4);
}

/// 12 s at 1 kHz from t0 = 5 s: 2 s at rest on static offsets, then 10 s of sines.
fn sine_run() -> RunSeries {
    let n = 12_000;
    let t = |i: usize| 5.0 + i as f64 / FS_HZ;
    let moving = |i: usize| if t(i) >= 7.0 { 1.0 } else { 0.0 };
    let sine = |i: usize, f: f64| moving(i) * (2.0 * PI * f * (t(i) - 7.0)).sin();
    RunSeries {
        sample_rate_hz: FS_HZ,
        t0_s: 5.0,
        sprung_displacement_m: (0..n).map(|i| 0.3 + 0.01 * sine(i, 1.0)).collect(),
        // An accelerometer bias of 0.15 m/s^2.
        body_acceleration_mps2: (0..n).map(|i| 0.15 + 1.2 * sine(i, 4.0)).collect(),
        suspension_deflection_m: (0..n).map(|i| 0.21 + 0.02 * sine(i, 2.0)).collect(),
        tire_deflection_m: (0..n).map(|i| 0.031 + 0.006 * sine(i, 8.0)).collect(),
    }
}

fn road_params(reference: StaticReference) -> RunParams {
    RunParams {
        window: TimeWindow {
            start_s: 7.0,
            end_s: 17.0,
        },
        reference,
        tire_stiffness_n_per_m: K_T_N_PER_M,
        static_tire_load_n: STATIC_LOAD_N,
        step: None,
    }
}

#[test]
fn sines_on_static_offsets_give_their_rms_peak_tire_load_and_dlc() {
    let m = run_metrics(
        &sine_run(),
        &road_params(StaticReference::PreRoll { duration_s: 2.0 }),
    )
    .unwrap();
    let root2 = 2f64.sqrt();
    let close = |got: f64, expected: f64, tolerance: f64| {
        assert!(
            (got - expected).abs() <= tolerance * expected,
            "{got} vs {expected}"
        );
    };
    assert_eq!(m.samples, 10_000);
    close(m.static_levels.tire_deflection_m, 0.031, 1e-12);
    close(m.static_levels.body_acceleration_mps2, 0.15, 1e-12);
    // Peaks are sampled: a 4 Hz crest falls between 1 kHz samples, (2 pi 4 Hz 0.5 ms)^2 / 2 = 8e-5 low.
    close(m.body_acceleration_rms_mps2, 1.2 / root2, 1e-9);
    close(m.body_acceleration_peak_mps2, 1.2, 1e-4);
    close(m.suspension_deflection_rms_m, 0.02 / root2, 1e-9);
    close(m.suspension_deflection_peak_m, 0.02, 1e-4);
    close(m.tire_deflection_rms_m, 0.006 / root2, 1e-9);
    close(m.tire_deflection_peak_m, 0.006, 1e-4);
    close(m.tire_dynamic_load_rms_n, K_T_N_PER_M * 0.006 / root2, 1e-9);
    close(m.tire_dynamic_load_peak_n, K_T_N_PER_M * 0.006, 1e-4);
    close(
        m.dynamic_load_coefficient,
        K_T_N_PER_M * 0.006 / root2 / STATIC_LOAD_N,
        1e-9,
    );
    // Wk at 4 Hz is 0.967 (ISO 2631-1 Table 3). The sine starts abruptly at the window's start, so
    // the filter's start-up transient (-0.4 % of the 10 s RMS here) is inside the window.
    close(m.weighted.rms_mps2, 0.967 * 1.2 / root2, 0.01);
    assert!(m.step.is_none());

    // The record survives the journal's JSON (to the last bit only with serde_json's
    // `float_roundtrip` feature, which the workspace does not enable: 1 ulp here).
    let json = serde_json::to_string(&m).unwrap();
    let back: rig_core::metrics::RunMetrics = serde_json::from_str(&json).unwrap();
    close(back.weighted.rms_mps2, m.weighted.rms_mps2, 1e-15);
    close(
        back.suspension_deflection_peak_m,
        m.suspension_deflection_peak_m,
        1e-15,
    );
    assert_eq!(
        back.weighted.crest_factor.is_some(),
        m.weighted.crest_factor.is_some()
    );
    assert_eq!(
        (back.samples, back.window, back.step),
        (m.samples, m.window, m.step)
    );
}

#[test]
fn a_window_mean_reference_agrees_for_zero_mean_signals() {
    let series = sine_run();
    let pre = run_metrics(
        &series,
        &road_params(StaticReference::PreRoll { duration_s: 2.0 }),
    )
    .unwrap();
    let mean = run_metrics(&series, &road_params(StaticReference::WindowMean)).unwrap();
    // Whole periods of every sine lie in the window, so its mean is the static level.
    for (a, b) in [
        (
            pre.body_acceleration_rms_mps2,
            mean.body_acceleration_rms_mps2,
        ),
        (pre.tire_dynamic_load_rms_n, mean.tire_dynamic_load_rms_n),
        (
            pre.suspension_deflection_rms_m,
            mean.suspension_deflection_rms_m,
        ),
    ] {
        assert!((a - b).abs() < 1e-9 * a, "{a} vs {b}");
    }
}

#[test]
fn bad_input_gets_an_error_that_names_it() {
    let params = road_params(StaticReference::PreRoll { duration_s: 2.0 });
    let mut short = sine_run();
    short.tire_deflection_m.pop();
    assert_eq!(
        run_metrics(&short, &params).unwrap_err().to_string(),
        "tire_deflection_m has 11999 samples but sprung_displacement_m has 12000; all channels of a run must have the same length"
    );

    let mut nan = sine_run();
    nan.body_acceleration_mps2[4321] = f64::NAN;
    assert_eq!(
        run_metrics(&nan, &params).unwrap_err().to_string(),
        "body_acceleration_mps2: sample 4321 is NaN, expected a finite number"
    );
    assert!(matches!(
        run_metrics(&nan, &params),
        Err(MetricsError::NonFinite {
            what: "body_acceleration_mps2",
            index: 4321,
            ..
        })
    ));

    let series = sine_run();
    let late = RunParams {
        window: TimeWindow {
            start_s: 7.0,
            end_s: 18.0,
        },
        ..params
    };
    assert_eq!(
        run_metrics(&series, &late).unwrap_err().to_string(),
        "excitation window 7 s .. 18 s is not inside the series, which spans 5 s .. 17 s"
    );
    let long_pre_roll = road_params(StaticReference::PreRoll { duration_s: 3.0 });
    assert!(matches!(
        run_metrics(&series, &long_pre_roll),
        Err(MetricsError::WindowOutOfRange {
            what: "pre-roll",
            ..
        })
    ));
    let step_without_pre_roll = RunParams {
        step: Some(StepSpec::at(7.0)),
        ..road_params(StaticReference::WindowMean)
    };
    assert!(matches!(
        run_metrics(&series, &step_without_pre_roll),
        Err(MetricsError::Undefined { .. })
    ));
    let step_outside = RunParams {
        step: Some(StepSpec::at(6.0)),
        ..params
    };
    assert!(matches!(
        run_metrics(&series, &step_outside),
        Err(MetricsError::InvalidParameter {
            what: "step start_s",
            ..
        })
    ));
    let soft_tire = RunParams {
        tire_stiffness_n_per_m: 0.0,
        ..params
    };
    assert_eq!(
        run_metrics(&series, &soft_tire).unwrap_err().to_string(),
        "tire_stiffness_n_per_m = 0 is invalid: must be a positive finite number"
    );
    let mut empty = sine_run();
    for channel in [
        &mut empty.sprung_displacement_m,
        &mut empty.body_acceleration_mps2,
        &mut empty.suspension_deflection_m,
        &mut empty.tire_deflection_m,
    ] {
        channel.clear();
    }
    assert!(matches!(
        run_metrics(&empty, &params),
        Err(MetricsError::Empty { .. })
    ));
}
