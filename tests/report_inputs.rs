//! Bad and partial campaign folders: a report is still written and says what is wrong with each
//! file; only a folder that is not a campaign at all is an error. And `rigd report` itself.

mod support;

use rigd::report::{self, ReportError};
use support::campaign::journal_line;
use support::process::rigd;
use support::report::*;
use support::scratch;

/// One good run, one with a DAQ gap inside its window, one that is not MCAP at all, a stray file;
/// no plan and no journal.
fn messy_folder(name: &str) -> std::path::PathBuf {
    let dir = scratch(name);
    let runs = synthetic_runs(2);
    let good = &runs[0];
    write_recording(&dir.join(good.rel_path()), good, WriteOptions::SENSORS_ONLY);
    let gappy = &runs[1];
    write_recording(
        &dir.join(gappy.rel_path()),
        gappy,
        WriteOptions {
            gap: Some((5000, 5003)),
            ..WriteOptions::SENSORS_ONLY
        },
    );
    let garbage = dir.join("runs/original/step-0.05m/run-03.mcap");
    std::fs::write(&garbage, b"not a recording at all").unwrap();
    std::fs::write(
        dir.join("runs/original/step-0.05m/notes.txt"),
        "fitted by J.",
    )
    .unwrap();
    dir
}

#[test]
fn unusable_files_are_listed_with_the_reason_and_do_not_stop_the_report() {
    let dir = messy_folder("report_inputs_messy");
    let summary = report::generate(&dir).unwrap();
    assert_eq!(summary.runs_used, 1);
    assert_eq!(summary.recordings_excluded, 2);
    assert_eq!(summary.runs_planned, None);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary.json).unwrap()).unwrap();
    let excluded = json["excluded"].as_array().unwrap();
    let reason = |file: &str| {
        excluded
            .iter()
            .find(|e| e["file"] == file)
            .unwrap_or_else(|| panic!("{file} not excluded: {excluded:?}"))["reason"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        reason("runs/original/step-0.05m/run-02.mcap"),
        "sensor data: 3 sample(s) missing (counter gaps) in the pre-roll and excitation window, \
         the first at 5 s"
    );
    assert!(
        reason("runs/original/step-0.05m/run-03.mcap").contains("not an MCAP file"),
        "{excluded:?}"
    );
    let warnings = summary.warnings.join("\n");
    for text in [
        "no plan.toml",
        "no journal.jsonl",
        "runs/original/step-0.05m/notes.txt: not a recording, ignored",
    ] {
        assert!(warnings.contains(text), "`{text}` not in {warnings}");
    }
    // With one variant there is nothing to compare, but its table is there.
    assert_eq!(json["comparisons"], serde_json::json!([]));
    assert!(summary.comparison_text.contains("RMS body acceleration"));
}

#[test]
fn a_folder_that_is_not_a_campaign_is_an_error_naming_it() {
    let missing = scratch("report_inputs_missing").join("nope");
    let err = report::generate(&missing).unwrap_err();
    assert!(matches!(err, ReportError::NotACampaign { .. }), "{err}");
    assert!(err.to_string().contains("nope"), "{err}");

    let empty = scratch("report_inputs_empty");
    let err = report::generate(&empty).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: not a campaign folder: it has no plan.toml, no journal.jsonl and no runs/ folder",
            empty.display()
        )
    );
}

#[test]
fn rigd_report_prints_where_the_report_is_and_the_table() {
    let dir = messy_folder("report_inputs_cli");
    let out = rigd().arg("report").arg(&dir).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    // The report is written, and the exit code says two recordings were unusable: bad input
    // (issue 15, finding 8: it was 0).
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("rigd report: 2 recording(s) damaged or unusable, left out of the figures"),
        "{stderr}"
    );
    assert!(
        stdout.starts_with(&format!(
            "report: {}",
            dir.join("report/report.html").display()
        )),
        "{stdout}"
    );
    assert!(stdout.contains("runs in the figures: 1;"), "{stdout}");
    assert!(stdout.contains("warning: no plan.toml"), "{stdout}");
    assert!(stdout.contains("step-0.05m (step)"), "{stdout}");
    assert!(stdout.contains("RMS body acceleration (m/s²)"), "{stdout}");

    let out = rigd()
        .arg("report")
        .arg(dir.join("absent"))
        .output()
        .unwrap();
    // Bad input: exit code 2.
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.starts_with("rigd report: ") && stderr.contains("not a campaign folder"),
        "{stderr}"
    );
}

#[test]
fn a_journal_with_whole_run_metrics_is_cross_checked_figure_by_figure() {
    let dir = scratch("report_inputs_journal");
    let run = &synthetic_runs(1)[0];
    let path = dir.join(run.rel_path());
    write_recording(&path, run, WriteOptions::SENSORS_ONLY);
    let first = report::generate(&dir).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&first.json).unwrap()).unwrap();
    // What the campaign runner journals: the run's whole `RunMetrics`, written with the journal's
    // own types.
    let mut detail = json["runs"][0]["detail"].clone();
    let line = |detail: &serde_json::Value| {
        let done = rigd::campaign::journal::Event::RunDone {
            run: format!("{}/{}/run-{:02}", run.variant, run.excitation, run.repeat),
            file: run.rel_path(),
            sha256: rigd::report::load::sha256_hex(&std::fs::read(&path).unwrap()),
            metrics: Some(serde_json::from_value(detail.clone()).unwrap()),
            summary: serde_json::Value::Null,
            oil_start_c: None,
            oil_end_c: None,
        };
        journal_line(1_800_000_000_000_000_000, done)
    };
    std::fs::write(dir.join("journal.jsonl"), line(&detail)).unwrap();
    let json = |s: &rigd::report::ReportSummary| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(&s.json).unwrap()).unwrap()
    };
    let agreed = json(&report::generate(&dir).unwrap());
    assert_eq!(agreed["journal"]["runs_compared"], 1);
    assert_eq!(agreed["journal"]["disagreements"], serde_json::json!([]));

    let rms = detail["weighted"]["rms_mps2"].as_f64().unwrap();
    // One unit in the last place is a disagreement: the figures are the same numbers or not.
    detail["weighted"]["rms_mps2"] = serde_json::json!(f64::from_bits(rms.to_bits() + 1));
    std::fs::write(dir.join("journal.jsonl"), line(&detail)).unwrap();
    let disagreed = json(&report::generate(&dir).unwrap());
    let d = &disagreed["journal"]["disagreements"];
    assert_eq!(d.as_array().unwrap().len(), 1, "{d}");
    assert_eq!(d[0]["metric"], "wk_weighted_acceleration_rms_mps2");
}

/// The traceability block checks the frozen inputs against the journal: an input edited since
/// the campaign froze it, one gone, and a plan that is not text are each said, and the report is
/// still written. plan.toml and journal.jsonl are read through `rig_core::input_file` with their
/// own size bounds: a FIFO in the plan's place is refused at once, not waited on.
#[test]
fn inputs_changed_since_the_campaign_froze_them_are_warnings() {
    let dir = messy_folder("report_inputs_changed");
    std::fs::create_dir_all(dir.join("inputs/suspensions")).unwrap();
    std::fs::write(dir.join("inputs/rig.toml"), "name = \"edited\"\n").unwrap();
    nix::unistd::mkfifo(
        &dir.join("plan.toml"),
        nix::sys::stat::Mode::S_IRUSR | nix::sys::stat::Mode::S_IWUSR,
    )
    .unwrap();
    let journal = journal_line(
        T0_NS,
        rigd::campaign::journal::Event::CampaignStarted {
            campaign: "messy".into(),
            plan_sha256: "00".repeat(32),
            inputs: [
                ("inputs/rig.toml".to_string(), "11".repeat(32)),
                ("inputs/suspensions/gone.toml".to_string(), "22".repeat(32)),
            ]
            .into(),
            source: "/plans/messy.toml".into(),
            runs: 2,
            clock: rigd::campaign::journal::ClockKind::Wall,
            bench: "can0".into(),
        },
    );
    std::fs::write(dir.join("journal.jsonl"), journal).unwrap();

    let summary = report::generate(&dir).unwrap();
    let warnings = summary.warnings.join("\n");
    for text in [
        "plan.toml: cannot be read (not a regular file (a FIFO)",
        &format!(
            "inputs/rig.toml: sha256 {} differs from the {} the journal recorded",
            rig_core::digest::sha256_hex(b"name = \"edited\"\n"),
            "11".repeat(32)
        ),
        "inputs/suspensions/gone.toml: the journal records it, but it is not in the folder",
        "plan.toml: the journal records it, but it could not be read",
    ] {
        assert!(warnings.contains(text), "`{text}` not in {warnings}");
    }
    let md = std::fs::read_to_string(&summary.markdown).unwrap();
    assert!(
        md.starts_with("# Suspension test report: "),
        "{}",
        &md[..80]
    );
    assert!(md.contains("Bench: the real bench, over the CAN interface can0."));
    assert!(md.contains("Time: real (wall clock)."));
    assert!(md.contains(&format!(
        "| inputs/rig.toml | {} | DIFFERENT: {} |",
        rig_core::digest::sha256_hex(b"name = \"edited\"\n"),
        "11".repeat(32)
    )));
}
