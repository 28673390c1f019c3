//! Recordings written before recording format 3 still read and report. The fixture is a real run
//! of `rigd run --sim` made by the code of format 2 (tests/fixtures/recording-format-2/README.md):
//! its frames hold hex data, its events are flat `rigd.Event`s with `null`s; the reader must give
//! the same typed messages the file holds, and `rigd report` the same figures as the format-2
//! code gave for it.

mod support;

use rigd::record::*;
use support::process::rigd_output;
use support::record::{FORMAT_2_CAMPAIGN, FORMAT_2_RUN};
use support::{repo, scratch};

/// The fixture's messages as the file holds them, decoded here with serde_json alone (not the
/// reader's types): each topic's JSON objects in file order.
fn raw_messages(bytes: &[u8], topic: &str) -> Vec<serde_json::Value> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect()
}

#[test]
fn a_format_2_recording_reads_into_today_s_types() {
    let path = repo().join(FORMAT_2_RUN);
    let bytes = std::fs::read(&path).unwrap();
    let rec = Recording::from_bytes(&bytes, &path).unwrap();
    assert!(rec.is_complete(), "{}", rec.end);
    assert_eq!(rec.raw_metadata["recording"]["format_version"], "2");
    let counts: Vec<usize> = Topic::ALL.iter().map(|&t| rec.count(t)).collect();
    // Format 2 had no `/oil_temperature`: it reads as an empty channel.
    assert_eq!(counts, [5876, 1412, 1412, 1412, 12, 6, 0]);

    // Every frame's bytes are the hex the file holds.
    let frames = raw_messages(&bytes, "/can/frames");
    assert_eq!(frames.len(), rec.frames.len());
    for (raw, read) in frames.iter().zip(&rec.frames) {
        let hex = raw["data"].as_str().unwrap();
        let want: Vec<u8> = (0..hex.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
            .collect();
        assert_eq!(read.msg.data.as_slice(), want, "{raw}");
        assert_eq!(u64::from(read.msg.id), raw["id"].as_u64().unwrap());
        assert_eq!(read.msg.t_s, raw["t_s"].as_f64().unwrap());
    }

    // Events: severity by name, nulls as None, the trip's fields.
    let events = raw_messages(&bytes, "/events");
    for (raw, read) in events.iter().zip(&rec.events) {
        assert_eq!(read.msg.text, raw["text"].as_str().unwrap());
        assert_eq!(read.msg.state.as_deref(), raw["state"].as_str());
    }
    let trip = &rec
        .events
        .iter()
        .find(|e| e.msg.kind == EventKind::Trip)
        .expect("the fixture's indicate trip")
        .msg;
    assert_eq!(trip.severity, Severity::Warning);
    assert_eq!(trip.channel.as_deref(), Some("sprung_displacement"));
    assert_eq!(trip.value, Some(0.02068));
    assert_eq!(trip.threshold, Some(0.02));
    assert_eq!(trip.action.as_deref(), Some("indicate"));
    assert_eq!(trip.state, None);

    // The other channels read with today's types; a format-2 command carries its tick.
    assert!(rec.commands.iter().all(|c| c.msg.tick.is_some()));
    assert!(rec.sensors.iter().all(|s| s.msg.is_whole()));
}

/// A copy of the fixture campaign in a scratch folder (the report writes into it).
fn fixture_campaign(name: &str) -> std::path::PathBuf {
    let dir = scratch(name);
    let run = dir.join("runs/original/step-short");
    std::fs::create_dir_all(&run).unwrap();
    std::fs::copy(repo().join(FORMAT_2_RUN), run.join("run-01.mcap")).unwrap();
    dir
}

#[test]
fn rigd_report_gives_the_figures_format_2_code_gave() {
    let dir = fixture_campaign("legacy_report");
    let (code, stdout, stderr) = rigd_output(&["report", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let csv = std::fs::read_to_string(dir.join("report/metrics.csv")).unwrap();
    let want = std::fs::read_to_string(
        repo()
            .join(FORMAT_2_CAMPAIGN)
            .join("metrics-by-format-2-rigd.csv"),
    )
    .unwrap();
    assert_eq!(csv, want, "every figure to the last digit");
}
