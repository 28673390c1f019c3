//! The recording read by the reference Python MCAP reader: `tests/python/check_mcap.py` checks
//! channel names, encodings, message counts and metadata, and validates every message against its
//! JSON Schema; with `--foxglove` it also applies the open-source Foxglove viewer's schema parser
//! (`tests/python/foxglove_schema.py`, a port of Lichtblick's `parseJsonSchema.ts`) to every
//! channel of a real `rigd run --sim` recording and decodes every message as the viewer does.
//! Fails (does not skip) when python3 or its `mcap`/`jsonschema` packages are missing, unless
//! `RIGD_SKIP_PYTHON=1`.

mod support;

use std::path::Path;
use std::process::Command;

use rigd::record::*;
use support::process::rigd_output;
use support::record::*;
use support::scratch;

fn skip_python() -> bool {
    let skip = std::env::var("RIGD_SKIP_PYTHON").as_deref() == Ok("1");
    if skip {
        eprintln!("RIGD_SKIP_PYTHON=1: not running the Python checks");
    }
    skip
}

fn check_mcap(file: &Path, args: &[String]) -> Option<std::process::Output> {
    if skip_python() {
        return None;
    }
    let script = support::repo().join("tests/python/check_mcap.py");
    let output = Command::new("python3")
        .arg(script)
        .arg(file)
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run python3 ({e}); install it, or set RIGD_SKIP_PYTHON=1 to skip")
        });
    if output.status.code() == Some(2) {
        panic!(
            "check_mcap.py is missing a Python package (pip install mcap jsonschema), or set \
             RIGD_SKIP_PYTHON=1 to skip:\n{}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    Some(output)
}

#[test]
fn python_mcap_reads_the_recording_with_the_expected_channels_and_counts() {
    let dir = scratch("python");
    let final_path = dir.join("run-01.mcap");
    let mut rec = unfinished_run_with_attachments(&final_path, 2500);
    // Non-finite values must still give schema-valid JSON (the field left out).
    let mut status = match &items_at(0)[6] {
        RecordItem::Status(_, s) => *s,
        other => panic!("item 6 is {other:?}"),
    };
    status.measured_m = f64::NAN;
    rec.write_status(T0_NS + 2_600_000_000, &status).unwrap();
    let path = rec.finish().unwrap();

    let want = expected(2500);
    let expect: Vec<String> = [
        ("/can/frames", want.frames.len()),
        ("/sensors", want.sensors.len()),
        ("/actuator/command", want.commands.len()),
        ("/actuator/status", want.statuses.len() + 1),
        ("/events", want.events.len()),
        ("/diagnostics", want.diagnostics.len()),
        ("/oil_temperature", want.oil_temperatures.len()),
    ]
    .iter()
    .flat_map(|(t, n)| ["--expect".to_string(), format!("{t}={n}")])
    .chain(["--validate".to_string()])
    .collect();
    let Some(out) = check_mcap(&path, &expect) else {
        return;
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "check_mcap.py failed:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains("/sensors: 2500 messages"), "{stdout}");

    // And the checker does fail on a wrong expectation, so the pass above means something.
    let wrong = vec![
        "--expect".into(),
        "/sensors=2499".into(),
        "--expect".into(),
        "/nope=1".into(),
    ];
    let out = check_mcap(&path, &wrong).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("/sensors: 2500 messages, expected 2499"),
        "{stderr}"
    );
    assert!(stderr.contains("channels missing: /nope"), "{stderr}");
    assert!(
        stderr.contains("unexpected channels: /actuator/command"),
        "{stderr}"
    );
}

/// `--expect TOPIC=COUNT` for every channel of `rec`, as read by rigd.
fn expect_counts(rec: &Recording) -> Vec<String> {
    Topic::ALL
        .iter()
        .flat_map(|&t| {
            [
                "--expect".to_string(),
                format!("{}={}", t.name(), rec.count(t)),
            ]
        })
        .collect()
}

/// CI's check that Foxglove shows every channel (issue 16): a real recording of `rigd run --sim`
/// passes the open-source viewer's schema rules on every channel, every message decodes as the
/// viewer decodes it (base64 frame data included), validates against its schema with `jsonschema`,
/// is read by the Python mcap reader with the counts rigd reads, and the shipped layout
/// (`deploy/foxglove/rigd-run.json`) loads its channels: every plot a numeric field, the Log panel
/// `/events`, the table `/can/frames`.
#[test]
fn every_channel_of_a_sim_run_passes_foxglove_s_schema_parser() {
    let dir = scratch("foxglove");
    let out = dir.join("step.mcap");
    let (code, _, stderr) = rigd_output(&[
        "run",
        "--config",
        "rig-configs/3wpg-3000.toml",
        "--suspension",
        "rig-configs/suspensions/original.toml",
        "--excitation",
        "step",
        "--sim",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let rec = Recording::open(&out).unwrap();
    assert!(rec.is_complete() && rec.count(Topic::Events) > 0);
    let args: Vec<String> = expect_counts(&rec)
        .into_iter()
        .chain([
            "--validate".into(),
            "--foxglove".into(),
            "--layout".into(),
            support::repo()
                .join("deploy/foxglove/rigd-run.json")
                .display()
                .to_string(),
        ])
        .collect();
    let Some(out) = check_mcap(&out, &args) else {
        return;
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "check_mcap.py --foxglove failed:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains("/events: "), "{stdout}");
}

/// The Foxglove check can fail: the viewer's rules refuse what it refuses (its self-test), and a
/// recording of format 2, whose schemas had `"type": ["number", "null"]`, fails them.
#[test]
fn the_foxglove_check_refuses_format_2_schemas() {
    if skip_python() {
        return;
    }
    for script in ["foxglove_schema.py", "foxglove_layout.py"] {
        let path = support::repo().join("tests/python").join(script);
        let out = Command::new("python3").arg(path).output().unwrap();
        assert!(
            out.status.success(),
            "{script} self-test:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let old = support::repo().join(FORMAT_2_RUN);
    let out = check_mcap(&old, &["--foxglove".to_string()]).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "/sensors: the Foxglove viewer would drop the channel: Unsupported type ['number', 'null'] for t_s"
        ),
        "{stderr}"
    );
}
