//! `rigd::report::generate` over a synthetic campaign folder written with the real recorder: the
//! figures against their closed forms, the statistics and improvement rates, the verdict (the
//! paper's claims judged on known spreads) and the traceability block on the first page, one
//! number notation per table column, the runs that cannot be used (a `.partial` cut short, an
//! interrupted attempt, a failure in the journal), the journal cross-check, and byte-identical
//! regeneration.

mod support;

use std::collections::BTreeMap;
use std::path::Path;

use rig_core::metrics::Metric;
use rig_core::metrics::iso2631::{WK, weighting_filter};
use rigd::campaign::journal::{ClockKind, Event, FailureAction};
use rigd::report::{self, load::sha256_hex};
use serde_json::Value;
use support::campaign::journal_line;
use support::report::*;
use support::scratch;

const T_975_2DOF: f64 = 4.302652729911275;

fn close(got: f64, want: f64, rel: f64) -> bool {
    (got - want).abs() <= rel * want.abs().max(1e-300)
}

macro_rules! assert_close {
    ($got:expr, $want:expr, $rel:expr) => {{
        let (g, w) = ($got, $want);
        assert!(
            close(g, w, $rel),
            "{} = {g}, expected {w} (rel {})",
            stringify!($got),
            $rel
        );
    }};
}

/// The synthetic campaign: 2 variants x 2 excitations x 3 repeats, of which optimized/step/run-03
/// was cut short (only a `.partial` is left, and the journal says it failed), with an interrupted
/// attempt of original/road/run-02 moved aside, a journal whose figure for original/road/run-01
/// is wrong, and whose last line is torn.
fn build_campaign(dir: &Path) -> Vec<SynthRun> {
    std::fs::write(dir.join("plan.toml"), PLAN).unwrap();
    let runs = synthetic_runs(3);
    // Written with the journal's own types, as the campaign runner writes it (journal_line).
    let mut journal = journal_line(
        T0_NS,
        Event::CampaignStarted {
            campaign: "synthetic".into(),
            plan_sha256: sha256_hex(PLAN.as_bytes()),
            inputs: Default::default(),
            source: "/plans/synthetic.toml".into(),
            runs: 12,
            clock: ClockKind::Virtual,
            bench: "simulated".into(),
        },
    );
    for run in &runs {
        let path = dir.join(run.rel_path());
        let cut_short = run.variant == "optimized" && run.excitation == STEP && run.repeat == 3;
        if cut_short {
            let whole = dir.join("whole.mcap");
            write_recording(&whole, run, WriteOptions::SENSORS_ONLY);
            let bytes = std::fs::read(&whole).unwrap();
            std::fs::remove_file(&whole).unwrap();
            let partial = format!("{}.partial", path.display());
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&partial, &bytes[..bytes.len() * 2 / 5]).unwrap();
            let interrupted = dir.join("runs/original/road-class-d/run-02.mcap.interrupted-1");
            std::fs::create_dir_all(interrupted.parent().unwrap()).unwrap();
            std::fs::write(interrupted, &bytes[..bytes.len() / 3]).unwrap();
            journal.push_str(&journal_line(
                T0_NS + 1,
                Event::RunFailed {
                    run: run_id(run),
                    attempt: 1,
                    reason: "stopped: tire-overload trip at 5.2 s".into(),
                    file: Some(run.rel_path()),
                    then: FailureAction::Skip,
                },
            ));
            continue;
        }
        write_recording(&path, run, WriteOptions::SENSORS_ONLY);
        let sha = sha256_hex(&std::fs::read(&path).unwrap());
        // The journal holds what the run engine computed from the samples it recorded, which is
        // what the report recomputes from the file, to the bit (not the closed forms, which
        // they match to round-off).
        let recording = rigd::record::Recording::open(&path).unwrap();
        let (_, _, journaled) =
            rigd::series::run_metrics_of(&recording.sensors, &recording.metadata).unwrap();
        let wrong = run.variant == "original" && run.excitation == ROAD && run.repeat == 1;
        let body = if wrong {
            journaled.body_acceleration_rms_mps2 * 1.01
        } else {
            journaled.body_acceleration_rms_mps2
        };
        // Absolute paths for one variant, relative for the other: the journal may write either.
        let file = if run.variant == "original" {
            path.canonicalize().unwrap().display().to_string()
        } else {
            run.rel_path()
        };
        journal.push_str(&journal_line(
            T0_NS + 2,
            Event::RunDone {
                run: run_id(run),
                file,
                sha256: sha,
                metrics: Some(Box::new(rig_core::metrics::RunMetrics {
                    body_acceleration_rms_mps2: body,
                    ..journaled
                })),
                summary: Value::Null,
                oil_start_c: None,
                oil_end_c: None,
            },
        ));
    }
    journal.push_str("{\"t\": \"2026-01-01T00:00:03Z\", \"event\": \"run_sta");
    std::fs::write(dir.join("journal.jsonl"), journal).unwrap();
    runs
}

/// Every table of a Markdown document: no column holds both fixed-notation and scientific
/// numbers.
fn assert_one_notation_per_column(md: &str) {
    let scientific = |cell: &str| {
        let t = cell.trim().trim_start_matches(['+', '-']);
        t.split_once('e').is_some_and(|(m, e)| {
            m.parse::<f64>().is_ok() && e.trim_start_matches('-').parse::<i32>().is_ok()
        })
    };
    // A zero is written the same in both.
    let fixed =
        |cell: &str| cell.trim() != "0" && cell.trim().parse::<f64>().is_ok() && !scientific(cell);
    let mut tables = 0;
    for table in md.split("\n\n").filter(|b| b.starts_with('|')) {
        tables += 1;
        let rows: Vec<Vec<&str>> = table
            .lines()
            .skip(2)
            .map(|l| l.trim_matches('|').split(" | ").collect())
            .collect();
        let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
        for c in 0..columns {
            // Every number of the column, two in a cell such as `mean ± std` or `[low, high]`.
            let numbers: Vec<&str> = rows
                .iter()
                .filter_map(|r| r.get(c).copied())
                .flat_map(|cell| cell.split(|ch: char| ch.is_whitespace() || "[],±".contains(ch)))
                .filter(|t| !t.is_empty())
                .collect();
            assert!(
                !(numbers.iter().any(|x| fixed(x)) && numbers.iter().any(|x| scientific(x))),
                "column {c} mixes notations: {numbers:?}\n{table}"
            );
        }
    }
    assert!(tables > 5, "{tables} tables");
}

/// The campaign's id of a run.
fn run_id(run: &SynthRun) -> String {
    format!("{}/{}/run-{:02}", run.variant, run.excitation, run.repeat)
}

/// One run's cells of metrics.csv, by column.
type Row = BTreeMap<String, String>;
/// (variant, excitation, repeat).
type Key = (String, String, u32);

/// metrics.csv: its header, and each run's row keyed by (variant, excitation, repeat).
fn read_csv(text: &str) -> (Vec<String>, BTreeMap<Key, Row>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut rows = BTreeMap::new();
    for line in lines {
        let cells: Row = header
            .iter()
            .cloned()
            .zip(line.split(',').map(String::from))
            .collect();
        let key = (
            cells["variant"].clone(),
            cells["excitation"].clone(),
            cells["repeat"].parse().unwrap(),
        );
        rows.insert(key, cells);
    }
    (header, rows)
}

fn number(cells: &BTreeMap<String, String>, metric: Metric) -> f64 {
    cells[metric.name()]
        .parse()
        .unwrap_or_else(|_| panic!("{}: `{}`", metric.name(), cells[metric.name()]))
}

fn report_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    for sub in ["report", "report/plots"] {
        for entry in std::fs::read_dir(dir.join(sub)).unwrap() {
            let path = entry.unwrap().path();
            if path.is_file() {
                files.insert(
                    path.strip_prefix(dir).unwrap().display().to_string(),
                    std::fs::read(&path).unwrap(),
                );
            }
        }
    }
    files
}

#[test]
fn a_synthetic_campaign_gives_its_closed_form_figures() {
    let dir = scratch("report_campaign");
    let runs = build_campaign(&dir);
    let summary = report::generate(&dir).unwrap();

    assert_eq!(summary.runs_used, 11);
    assert_eq!(summary.runs_planned, Some(12));
    assert_eq!(summary.recordings_excluded, 2);
    assert_eq!(summary.failed_attempts, 1);
    assert_eq!(summary.runs_missing, 1);
    for path in [
        &summary.html,
        &summary.markdown,
        &summary.csv,
        &summary.json,
    ] {
        assert!(path.is_file(), "{}", path.display());
    }
    // Per excitation: 3 time histories (+ the step response), 3 scatters, 1 PSD.
    assert_eq!(summary.plots.len(), 8 + 7);

    // metrics.csv: the identifying columns, then every metric; one row per run used.
    let csv = std::fs::read_to_string(&summary.csv).unwrap();
    let (header, rows) = read_csv(&csv);
    let mut expected_header: Vec<String> = ["variant", "excitation", "repeat", "file", "sha256"]
        .map(String::from)
        .to_vec();
    expected_header.extend(Metric::ALL.iter().map(|m| m.name().to_string()));
    assert_eq!(header, expected_header);
    assert_eq!(rows.len(), 11);

    let wk_gain = weighting_filter(&WK, FS_HZ)
        .unwrap()
        .gain_at(BODY_HZ, FS_HZ);
    for run in runs
        .iter()
        .filter(|r| !(r.variant == "optimized" && r.excitation == STEP && r.repeat == 3))
    {
        let cells = &rows[&(run.variant.clone(), run.excitation.clone(), run.repeat)];
        assert_eq!(cells["file"], run.rel_path());
        let sha = sha256_hex(&std::fs::read(dir.join(run.rel_path())).unwrap());
        assert_eq!(cells["sha256"], sha);
        // RMS of a whole number of sine periods about the static level: amplitude / sqrt 2.
        assert_close!(
            number(cells, Metric::BodyAccelerationRms),
            run.body_rms_mps2,
            1e-12
        );
        assert_close!(
            number(cells, Metric::SuspensionDeflectionRms),
            run.suspension_rms_m,
            1e-12
        );
        assert_close!(
            number(cells, Metric::TireDynamicLoadRms),
            run.tire_load_rms_n,
            1e-12
        );
        assert_close!(
            number(cells, Metric::TireDeflectionRms),
            run.tire_load_rms_n / K_T,
            1e-12
        );
        assert_close!(
            number(cells, Metric::BodyAccelerationPeak),
            run.body_rms_mps2 * 2f64.sqrt(),
            1e-9
        );
        // DLC: the load's standard deviation (its window mean is 0) over the static load.
        assert_close!(
            number(cells, Metric::DynamicLoadCoefficient),
            run.tire_load_rms_n / STATIC_LOAD_N,
            1e-12
        );
        // Wk: the weighting's gain at 2 Hz times the RMS, VDV = G A (3T/8)^(1/4) for a sine of
        // amplitude A over T; within the start-up transient of the 0.4 Hz high-pass.
        assert_close!(
            number(cells, Metric::WeightedAccelerationRms),
            wk_gain * run.body_rms_mps2,
            0.02
        );
        let amplitude = wk_gain * run.body_rms_mps2 * 2f64.sqrt();
        assert_close!(
            number(cells, Metric::VibrationDoseValue),
            amplitude * (3.0 * WINDOW_S / 8.0).powf(0.25),
            0.02
        );
        if run.is_step() {
            // First-order response: no overshoot, into the 2 % band at tau ln 50.
            assert_close!(number(cells, Metric::SprungDisplacementPeak), STEP_M, 1e-9);
            assert!(number(cells, Metric::Overshoot).abs() < 1e-9);
            assert_close!(
                number(cells, Metric::SettlingTime),
                STEP_TAU_S * 50f64.ln(),
                1e-4
            );
        } else {
            for m in [
                Metric::SprungDisplacementPeak,
                Metric::Overshoot,
                Metric::SettlingTime,
            ] {
                assert_eq!(cells[m.name()], "", "{m} of a road run");
            }
        }
    }

    // metrics.json: statistics, best runs, improvement rates, and the runs not in the figures.
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(&summary.json).unwrap()).unwrap();
    assert_eq!(json["campaign"], "synthetic");
    assert_eq!(json["baseline"], "original");
    assert_eq!(
        json["variants"],
        serde_json::json!(["original", "optimized"])
    );
    let group = |variant: &str, excitation: &str| {
        json["groups"]
            .as_array()
            .unwrap()
            .iter()
            .find(|g| g["variant"] == variant && g["excitation"] == excitation)
            .unwrap()
            .clone()
    };
    let metric_summary = |g: &Value, metric: Metric| {
        g["summary"]["metrics"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["metric"] == metric.name())
            .unwrap()
            .clone()
    };
    let original_road = group("original", ROAD);
    assert_eq!(original_road["best_run"]["repeat"], 2);
    assert_eq!(original_road["repeats"], serde_json::json!([1, 2, 3]));
    let body = metric_summary(&original_road, Metric::BodyAccelerationRms);
    let stats = &body["stats"];
    assert_close!(stats["mean"].as_f64().unwrap(), 0.97, 1e-12);
    assert_close!(stats["std_dev"].as_f64().unwrap(), 0.97 * 0.02, 1e-9);
    assert_close!(
        stats["ci95"]["half_width"].as_f64().unwrap(),
        T_975_2DOF * 0.97 * 0.02 / 3f64.sqrt(),
        1e-9
    );
    assert_close!(body["best_run_value"].as_f64().unwrap(), 0.97 * 0.98, 1e-12);
    assert_eq!(group("optimized", ROAD)["best_run"]["repeat"], 2);
    assert_eq!(
        group("optimized", STEP)["repeats"],
        serde_json::json!([1, 2])
    );

    let comparison = |excitation: &str, metric: Metric| {
        json["comparisons"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["excitation"] == excitation)
            .unwrap()["metrics"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["metric"] == metric.name())
            .unwrap()
            .clone()
    };
    for (metric, original, optimized) in [
        (
            Metric::BodyAccelerationRms,
            ORIGINAL_NOMINAL.0,
            OPTIMIZED_NOMINAL.0,
        ),
        (
            Metric::SuspensionDeflectionRms,
            ORIGINAL_NOMINAL.1,
            OPTIMIZED_NOMINAL.1,
        ),
        (
            Metric::TireDynamicLoadRms,
            ORIGINAL_NOMINAL.2,
            OPTIMIZED_NOMINAL.2,
        ),
    ] {
        let c = comparison(ROAD, metric);
        assert_close!(
            c["mean_improvement_pct"].as_f64().unwrap(),
            100.0 * (original - optimized) / original,
            1e-9
        );
        // Best runs: repeat 2 of each (0.98 and 0.99 of nominal).
        let (a, b) = (original * 0.98, optimized * 0.99);
        assert_close!(
            c["best_improvement_pct"].as_f64().unwrap(),
            100.0 * (a - b) / a,
            1e-9
        );
    }
    // The paper's rates for these nominal values: 16.5, 9.9, 0.9 %.
    let rate = comparison(ROAD, Metric::BodyAccelerationRms)["mean_improvement_pct"]
        .as_f64()
        .unwrap();
    assert!((rate - 16.5).abs() < 0.05, "{rate}");
    // Step: the optimized mean is over its two usable runs (1.01 and 0.99 of nominal).
    assert_close!(
        comparison(STEP, Metric::BodyAccelerationRms)["optimized_mean"]
            .as_f64()
            .unwrap(),
        OPTIMIZED_NOMINAL.0,
        1e-12
    );

    let excluded = json["excluded"].as_array().unwrap();
    assert_eq!(excluded.len(), 2);
    let partial = excluded
        .iter()
        .find(|e| e["file"] == "runs/optimized/step-0.05m/run-03.mcap.partial")
        .unwrap();
    assert!(
        partial["reason"]
            .as_str()
            .unwrap()
            .starts_with("incomplete recording (.partial"),
        "{partial}"
    );
    assert_eq!(partial["run"]["repeat"], 3);
    assert!(excluded.iter().any(|e| {
        e["file"] == "runs/original/road-class-d/run-02.mcap.interrupted-1"
            && e["reason"]
                .as_str()
                .unwrap()
                .contains("interrupted attempt")
    }));
    let failed = json["failed"].as_array().unwrap();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["reason"], "stopped: tire-overload trip at 5.2 s");
    assert_eq!(failed[0]["redone"], false);
    assert_eq!(
        json["missing"],
        serde_json::json!([{"variant": "optimized", "excitation": STEP, "repeat": 3}])
    );

    // The journal: 11 runs compared, the one wrong figure found, the torn line noted.
    assert_eq!(json["journal"]["runs_compared"], 11);
    let disagreements = json["journal"]["disagreements"].as_array().unwrap();
    assert_eq!(disagreements.len(), 1, "{disagreements:?}");
    assert_eq!(
        disagreements[0]["file"],
        "runs/original/road-class-d/run-01.mcap"
    );
    assert_eq!(disagreements[0]["metric"], "body_acceleration_rms_mps2");
    let warnings = summary.warnings.join("\n");
    assert!(
        warnings.contains("line 14: not JSON (the last line, cut short"),
        "{warnings}"
    );
    assert!(warnings.contains("differ from the journal's"), "{warnings}");

    // The documents: self-contained HTML with every plot inlined, the paper's values labelled.
    let html = std::fs::read_to_string(&summary.html).unwrap();
    assert_eq!(html.matches("<svg").count(), summary.plots.len());
    assert!(
        !html.contains("<link") && !html.contains("src="),
        "external resource in the HTML"
    );
    for text in [
        "How these numbers were computed",
        "The paper's figures",
        "the paper's Table 7 (bench)",
        "runs/optimized/step-0.05m/run-03.mcap.partial",
        "stopped: tire-overload trip at 5.2 s",
        "RMS body acceleration (m/s²)",
    ] {
        assert!(html.contains(text), "{text} not in the HTML");
    }
    let md = std::fs::read_to_string(&summary.markdown).unwrap();
    assert!(md.contains("](plots/road-class-d-psd-body-acceleration.svg)"));

    // The first page: the title says the bench was simulated; the verdict, then the traceability.
    assert!(md.starts_with("# Suspension test report (SIMULATED bench): synthetic\n"));
    let at = |text: &str| {
        html.find(text)
            .unwrap_or_else(|| panic!("{text} not in the HTML"))
    };
    assert!(at("<h2>Verdict</h2>") < at("<h2>Traceability</h2>"));
    assert!(at("<h2>Traceability</h2>") < at("<h2>Runs</h2>"));
    assert!(html.contains("Bench: SIMULATED"));
    assert!(html.contains("Time: virtual"));
    assert!(html.contains(&format!(
        "<td>plan.toml</td><td>{}</td><td>the same</td>",
        sha256_hex(PLAN.as_bytes())
    )));
    // The runs are built with the paper's Table 7 values as their means and spreads of 2 % and
    // 1 % over 3 repeats: body acceleration (16.5 %) and suspension deflection (9.9 %) come out
    // significant with the claimed rates inside their intervals; the tire load's 0.9 % is well
    // inside the spread (Welch's t = 0.68).
    let verdict = json["verdict"].as_str().unwrap();
    assert!(verdict.contains("2 of 3 reproduced"), "{verdict}");
    assert!(
        verdict.contains("body acceleration reproduced"),
        "{verdict}"
    );
    assert!(
        verdict.contains("suspension deflection reproduced"),
        "{verdict}"
    );
    assert!(
        verdict.contains("tire load no difference beyond the spread"),
        "{verdict}"
    );
    assert!(
        verdict.contains(
            "RMS tire dynamic load 4.208 against 4.245 kN: optimized better by 0.9 % \
                          (within the repeat-to-repeat spread"
        ),
        "{verdict}"
    );
    // The claims are a road's: the step's sentence has none.
    let step = &verdict[..verdict.find("road-class-d (road)").unwrap()];
    assert!(
        step.starts_with("step-0.05m (step)") && !step.contains("Table 7"),
        "{step}"
    );

    // Readable numbers: deflections in mm, loads in kN, and no column of any table that mixes
    // fixed and scientific notation.
    assert!(md.contains("RMS suspension dynamic deflection (mm)"));
    assert!(md.contains("RMS tire dynamic load (kN)"));
    assert_one_notation_per_column(&md);
    assert!(summary.comparison_text.contains("RMS body acceleration"));

    // Regenerating gives the same bytes, every file.
    let first = report_files(&dir);
    let again = report::generate(&dir).unwrap();
    assert_eq!(again, summary);
    assert_eq!(report_files(&dir), first);
}
