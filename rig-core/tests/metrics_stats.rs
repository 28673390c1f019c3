//! Statistics over repeats, Student t, best run and improvement rate against known values:
//! scipy's t quantiles, closed forms, printed tables, the paper's Tables 6 and 7.

use rig_core::metrics::{
    BestRunCriterion, Metric, MetricsError, RunMetrics, StaticLevels, StepMetrics, TimeWindow,
    WeightedVibration, best_run, compare_variants, improvement_rate_pct, repeat_stats,
    summarize_variant, t_cdf, t_quantile,
};

/// `scipy.stats.t.ppf(0.975, nu)` for nu = 1 ..= 29 (scipy 1.x), the 95 % two-sided factor for
/// n = nu + 1 repeats.
const T_975_SCIPY: [f64; 29] = [
    12.706204736174694,
    4.302652729749462,
    3.1824463052837078,
    2.7764451051977934,
    2.5705818356363146,
    2.4469118511449786,
    2.364624251592784,
    2.306004135204166,
    2.262157162798205,
    2.228138851986274,
    2.200985160091639,
    2.1788128296672284,
    2.1603686564627913,
    2.144786687917804,
    2.131449545559776,
    2.1199052992212546,
    2.1098155778333156,
    2.1009220402410382,
    2.0930240544083087,
    2.085963447265864,
    2.0796138447276795,
    2.0738730679040254,
    2.0686576104190486,
    2.0638985616280245,
    2.0595385527532972,
    2.0555294386428735,
    2.0518305164802846,
    2.0484071417952454,
    2.045229642132703,
];

#[test]
fn t_quantiles_for_2_to_30_repeats_match_scipy() {
    for (i, &expected) in T_975_SCIPY.iter().enumerate() {
        let nu = (i + 1) as f64;
        let t = t_quantile(0.975, nu).unwrap();
        assert!(
            (t - expected).abs() < 1e-10 * expected,
            "nu {nu}: {t} vs {expected}"
        );
    }
}

#[test]
fn t_quantile_for_20_repeats_is_the_printed_2_093() {
    let t = t_quantile(0.975, 19.0).unwrap();
    assert_eq!((t * 1000.0).round() / 1000.0, 2.093);
}

#[test]
fn t_quantiles_match_other_scipy_points_including_fractional_dof_and_lower_tail() {
    let cases = [
        (0.995, 19.0, 2.8609346064649794),
        (0.9, 5.0, 1.4758840488244815),
        (0.025, 3.0, -3.1824463052837086),
        (0.9999, 2.5, 34.867969321116306),
        (0.975, 1e6, 1.959966356814107),
    ];
    for (p, nu, expected) in cases {
        let t = t_quantile(p, nu).unwrap();
        assert!(
            (t - expected).abs() < 1e-9 * expected.abs(),
            "p {p} nu {nu}: {t} vs {expected}"
        );
    }
}

#[test]
fn t_quantiles_match_the_closed_forms_for_one_two_and_four_dof() {
    let pi = std::f64::consts::PI;
    for &p in &[0.6, 0.9, 0.975, 0.999, 0.2, 0.01] {
        // nu = 1 is the Cauchy distribution.
        let t1 = (pi * (p - 0.5)).tan();
        // nu = 2: t = (2p - 1) / sqrt(2 p (1 - p)).
        let t2 = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
        // nu = 4: t = sign(p - 1/2) 2 sqrt(cos(theta / 3) / sqrt(alpha) - 1), alpha = 4 p (1 - p),
        // theta = acos(sqrt(alpha)).
        let alpha: f64 = 4.0 * p * (1.0 - p);
        let theta = alpha.sqrt().acos();
        let t4 = (p - 0.5).signum() * 2.0 * ((theta / 3.0).cos() / alpha.sqrt() - 1.0).sqrt();
        for (nu, expected) in [(1.0, t1), (2.0, t2), (4.0, t4)] {
            let t = t_quantile(p, nu).unwrap();
            assert!(
                (t - expected).abs() < 1e-11 * expected.abs().max(1.0),
                "p {p} nu {nu}: {t} vs {expected}"
            );
        }
    }
}

#[test]
fn t_cdf_of_zero_is_one_half_and_bad_arguments_are_errors() {
    assert!((t_cdf(0.0, 7.0).unwrap() - 0.5).abs() < 1e-15);
    assert!(t_quantile(0.0, 5.0).is_err());
    assert!(t_quantile(1.0, 5.0).is_err());
    assert!(t_quantile(f64::NAN, 5.0).is_err());
    assert!(t_quantile(0.9, 0.0).is_err());
    assert!(t_quantile(0.9, f64::INFINITY).is_err());
    assert!(t_cdf(f64::NAN, 3.0).is_err());
}

#[test]
fn repeat_stats_of_one_to_five() {
    let s = repeat_stats(&[3.0, 1.0, 4.0, 5.0, 2.0]).unwrap();
    assert_eq!(s.n, 5);
    assert_eq!(s.mean, 3.0);
    // Sum of squared deviations 10, over n - 1 = 4.
    let sd = 2.5f64.sqrt();
    assert!((s.std_dev.unwrap() - sd).abs() < 1e-15);
    let half = 2.7764451051977934 * sd / 5f64.sqrt();
    let ci = s.ci95.unwrap();
    assert!((ci.half_width - half).abs() < 1e-12);
    assert!((ci.low - (3.0 - half)).abs() < 1e-12 && (ci.high - (3.0 + half)).abs() < 1e-12);
    assert_eq!((s.min, s.max), (1.0, 5.0));
}

#[test]
fn improvement_rates_reproduce_the_papers_tables_6_and_7() {
    // (original, optimized, printed rate %, printed precision).
    let table = [
        (0.72, 0.59, 18.1, 0.05),
        (0.023, 0.019, 17.4, 0.05),
        (0.0062, 0.0061, 1.6, 0.05),
        (0.97, 0.81, 16.5, 0.05),
        (0.0191, 0.0172, 9.9, 0.1), // 9.95 %, printed as 9.9
        (4245.06, 4207.64, 0.9, 0.05),
    ];
    for (original, optimized, printed, tolerance) in table {
        let rate = improvement_rate_pct(original, optimized).unwrap();
        assert!(
            (rate - printed).abs() <= tolerance,
            "{original} -> {optimized}: {rate} vs {printed}"
        );
    }
}

#[test]
fn improvement_rate_is_positive_when_the_optimized_value_is_lower() {
    assert!((improvement_rate_pct(2.0, 1.0).unwrap() - 50.0).abs() < 1e-12);
    assert!((improvement_rate_pct(1.0, 1.5).unwrap() + 50.0).abs() < 1e-12);
    assert_eq!(improvement_rate_pct(1.0, 1.0).unwrap(), 0.0);
    assert!(matches!(
        improvement_rate_pct(0.0, 1.0),
        Err(MetricsError::InvalidParameter { .. })
    ));
    assert!(improvement_rate_pct(-1.0, 1.0).is_err());
    assert!(improvement_rate_pct(1.0, f64::NAN).is_err());
}

/// A run whose RMS body acceleration is `a` and RMS suspension deflection `d`; the rest fixed.
fn run(a: f64, d: f64, settling_time_s: Option<f64>) -> RunMetrics {
    RunMetrics {
        samples: 10_000,
        window: TimeWindow {
            start_s: 1.0,
            end_s: 11.0,
        },
        body_acceleration_rms_mps2: a,
        body_acceleration_peak_mps2: 3.0 * a,
        suspension_deflection_rms_m: d,
        suspension_deflection_peak_m: 3.0 * d,
        tire_deflection_rms_m: 0.006,
        tire_deflection_peak_m: 0.02,
        tire_dynamic_load_rms_n: 3900.0,
        tire_dynamic_load_peak_n: 13000.0,
        dynamic_load_coefficient: 0.1,
        weighted: WeightedVibration {
            rms_mps2: 0.8 * a,
            peak_mps2: 2.5 * a,
            crest_factor: Some(3.1),
            vdv_mps1_75: 1.5 * a,
            mtvv_mps2: Some(a),
        },
        static_levels: StaticLevels {
            sprung_displacement_m: 0.0,
            body_acceleration_mps2: 0.0,
            suspension_deflection_m: 0.0,
            tire_deflection_m: 0.03,
        },
        step: Some(StepMetrics {
            initial_m: 0.0,
            final_m: 0.05,
            step_m: 0.05,
            peak_m: 0.06,
            peak_time_s: 0.3,
            overshoot_pct: 20.0,
            settling_band: 0.02,
            settling_time_s,
        }),
        step_unavailable: None,
    }
}

#[test]
fn best_run_by_lowest_value_and_by_closeness_to_the_median() {
    let runs = [
        run(0.9, 0.019, Some(1.0)),
        run(0.8, 0.021, Some(1.0)),
        run(1.0, 0.018, Some(1.0)),
        run(0.8, 0.017, Some(1.0)),
        run(0.95, 0.020, Some(1.0)),
    ];
    // Lowest body acceleration: runs 1 and 3 tie at 0.8; the earlier wins.
    assert_eq!(best_run(&runs, BestRunCriterion::DEFAULT).unwrap(), 1);
    assert_eq!(
        best_run(
            &runs,
            BestRunCriterion::Lowest(Metric::SuspensionDeflectionRms)
        )
        .unwrap(),
        3
    );
    // Median of 0.9, 0.8, 1.0, 0.8, 0.95 is 0.9: run 0.
    assert_eq!(
        best_run(
            &runs,
            BestRunCriterion::ClosestToMedian(Metric::BodyAccelerationRms)
        )
        .unwrap(),
        0
    );
}

#[test]
fn best_run_names_a_run_with_a_non_finite_value() {
    let runs = [run(0.9, 0.019, None), run(f64::NAN, 0.02, None)];
    assert_eq!(
        best_run(&runs, BestRunCriterion::DEFAULT)
            .unwrap_err()
            .to_string(),
        "run 1: body_acceleration_rms_mps2 is NaN, expected a finite number"
    );
    assert!(matches!(
        best_run(&runs, BestRunCriterion::Lowest(Metric::SettlingTime)),
        Err(MetricsError::NoRankableRun { .. })
    ));
}

#[test]
fn variant_summaries_and_their_comparison() {
    let original = [
        run(1.0, 0.020, Some(2.0)),
        run(0.9, 0.019, Some(2.2)),
        run(1.1, 0.021, None),
    ];
    let optimized = [
        run(0.85, 0.018, Some(1.5)),
        run(0.80, 0.017, Some(1.4)),
        run(0.75, 0.016, Some(1.6)),
    ];
    let a = summarize_variant(&original, BestRunCriterion::DEFAULT).unwrap();
    let b = summarize_variant(&optimized, BestRunCriterion::DEFAULT).unwrap();
    assert_eq!((a.runs, a.best_run_index, b.best_run_index), (3, 1, 2));

    let acc = a.metric(Metric::BodyAccelerationRms).unwrap();
    assert!((acc.stats.mean - 1.0).abs() < 1e-12);
    assert_eq!(acc.best_run_value, Some(0.9));
    // The run that did not settle is counted as missing, not as zero.
    let settling = a.metric(Metric::SettlingTime).unwrap();
    assert_eq!((settling.stats.n, settling.missing), (2, 1));
    assert!((settling.stats.mean - 2.1).abs() < 1e-12);

    let table = compare_variants(&a, &b);
    let row = table
        .iter()
        .find(|r| r.metric == Metric::BodyAccelerationRms)
        .unwrap();
    assert!((row.mean_improvement_pct.unwrap() - 20.0).abs() < 1e-9);
    // Best runs 0.9 -> 0.75.
    let best = 100.0 * (0.9 - 0.75) / 0.9;
    assert!((row.best_improvement_pct.unwrap() - best).abs() < 1e-9);
    assert_eq!(table.len(), Metric::ALL.len());
}

#[test]
fn summarising_no_runs_is_an_error() {
    assert!(matches!(
        summarize_variant(&[], BestRunCriterion::DEFAULT),
        Err(MetricsError::Empty { .. })
    ));
}
