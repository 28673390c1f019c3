//! The report warns when a variant's metric drifted over its repeats by more than the variants
//! differ (issue 18 item 4): a synthetic campaign folder, written with the real recorder, where
//! the original's body acceleration climbs 2 % per repeat and the optimized one's only scatters.

mod support;

use rigd::report;
use support::report::*;
use support::scratch;

/// Writes 2 variants x 2 excitations x 5 repeats; the original's body acceleration RMS is
/// `0.90 (1 + drift (repeat - 1))`, the optimized one's 0.92 with a small scatter.
fn campaign(dir: &std::path::Path, drift_per_repeat: f64) {
    std::fs::write(
        dir.join("plan.toml"),
        PLAN.replace("repeats = 3", "repeats = 5"),
    )
    .unwrap();
    let scatter = [0.0, -0.002, 0.002, 0.001, -0.001];
    for (excitation, kind) in [(STEP, "step"), (ROAD, "road")] {
        for repeat in 1..=5u32 {
            let k = f64::from(repeat - 1);
            for (variant, body_rms_mps2) in [
                ("original", 0.90 * (1.0 + drift_per_repeat * k)),
                ("optimized", 0.92 + scatter[repeat as usize - 1]),
            ] {
                let run = SynthRun {
                    variant: variant.into(),
                    excitation: excitation.into(),
                    kind,
                    repeat,
                    body_rms_mps2,
                    suspension_rms_m: 0.019,
                    tire_load_rms_n: 4200.0,
                };
                write_recording(&dir.join(run.rel_path()), &run, WriteOptions::SENSORS_ONLY);
            }
        }
    }
}

fn drift_warnings(summary: &report::ReportSummary) -> Vec<&String> {
    summary
        .warnings
        .iter()
        .filter(|w| w.contains("drifted"))
        .collect()
}

#[test]
fn a_drift_larger_than_the_difference_is_warned_of() {
    let dir = scratch("report-drift");
    campaign(&dir, 0.02);
    let summary = report::generate(&dir).unwrap();
    let warned = drift_warnings(&summary);
    // Both excitations, the original only, body acceleration only: its drift over the five
    // repeats is 0.90 x 0.08 = 0.072 m/s^2, the means differ by 0.92 - 0.936 = 0.016 m/s^2.
    assert_eq!(warned.len(), 2, "{:#?}", summary.warnings);
    for (w, excitation) in warned.iter().zip([STEP, ROAD]) {
        assert!(
            w.starts_with(&format!(
                "{excitation}: RMS body acceleration drifted over original's 5 repeats by 0.07"
            )),
            "{w}"
        );
        assert!(w.contains("between original and optimized"), "{w}");
    }
    let html = std::fs::read_to_string(&summary.html).unwrap();
    assert!(
        html.contains("drifted over original"),
        "the warning is in the report"
    );
}

#[test]
fn no_drift_no_warning() {
    let dir = scratch("report-no-drift");
    campaign(&dir, 0.0);
    let summary = report::generate(&dir).unwrap();
    assert!(
        drift_warnings(&summary).is_empty(),
        "{:#?}",
        summary.warnings
    );
}

/// With the thermal model on and no rest, the oil warms from run to run: the report plots each
/// paper metric against the oil temperature at run start and quotes the slope per kelvin; the
/// shipped thermal-off files read no oil, and have no such plot (`the_report_of_a_sim_campaign`
/// and the browser test count their plots).
#[test]
fn a_thermal_campaign_plots_each_metric_against_the_oil_temperature() {
    let dir = scratch("report-oil");
    let configs = support::campaign::thermal_configs(&dir, 20.0);
    let plan = support::campaign::plan("oil-drift")
        .configs(configs)
        .settings(
            "repeats = 4\nrest_s = 0.0\nexcitation_s = 4.0\non_failure = \"stop\"\nseed = 3\n",
        )
        .excitations(support::campaign::ROAD_D_EXCITATION)
        .write(dir.join("plan.toml"));
    let out = dir.join("campaigns");
    let args = support::process::sim_campaign_args(plan.to_str().unwrap(), out.to_str().unwrap());
    let (code, _, err) = support::process::rigd_output(&args);
    assert_eq!(code, 0, "{err}");
    let report_dir = support::campaign::the_campaign(&dir).join("report");
    let oil_plots: Vec<String> = std::fs::read_dir(report_dir.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("-oil-"))
        .collect();
    assert_eq!(oil_plots.len(), 3, "{oil_plots:?}");
    let md = std::fs::read_to_string(report_dir.join("report.md")).unwrap();
    for variant in ["original", "optimized"] {
        assert!(
            md.contains(&format!("{variant}: ")) && md.contains(" per K (95 % interval "),
            "no slope per kelvin for {variant}"
        );
    }
}
