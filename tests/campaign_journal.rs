//! The journal file: every event round-trips, torn last lines are set aside (never trusted),
//! corruption elsewhere is an error naming the line, and the writer appends durable lines.

mod support;

use std::collections::BTreeMap;
use std::path::Path;

use rigd::campaign::hooks::CrashHooks;
use rigd::campaign::journal::{
    ClockKind, ConfirmedBy, Entry, Event, FailureAction, JournalError, JournalWriter,
    OperatorAction, parse, read,
};
use support::scratch;

fn every_event() -> Vec<Event> {
    vec![
        Event::CampaignStarted {
            campaign: "paper-protocol".into(),
            plan_sha256: "ab".repeat(32),
            inputs: BTreeMap::from([("inputs/rig.toml".to_string(), "cd".repeat(32))]),
            source: "rig-configs/campaigns/paper-protocol.toml".into(),
            runs: 80,
            clock: ClockKind::Virtual,
            bench: "simulated".into(),
        },
        Event::CampaignResumed {
            clock: ClockKind::Wall,
            bench: "can0".into(),
        },
        Event::Note {
            message: "a \"quoted\" note\nwith a newline".into(),
        },
        Event::FileMovedAside {
            from: "runs/a/s/run-01.mcap.partial".into(),
            to: "runs/a/s/run-01.mcap.interrupted-1".into(),
            why: "interrupted".into(),
        },
        Event::VariantConfirmed {
            variant: "original".into(),
            by: ConfirmedBy::Operator,
        },
        // A rest that waits for the oil (a plain rest's line: `lines_read_like_the_design_says`).
        Event::RestStarted {
            until: 1_800_000_060_123_456_789,
            rest_s: 60.0,
            until_oil_c: Some(40.0),
            max_until: Some(1_800_001_800_000_000_001),
            oil_c: Some(41.25),
        },
        Event::RunStarted {
            run: "original/step-0.05m/run-01".into(),
            attempt: 2,
            file: "runs/original/step-0.05m/run-01.mcap".into(),
            noise_seed: u64::MAX,
        },
        Event::RunDone {
            run: "original/step-0.05m/run-01".into(),
            file: "runs/original/step-0.05m/run-01.mcap".into(),
            sha256: "ef".repeat(32),
            metrics: None,
            summary: serde_json::json!({"frames": 12345, "duration_s": 0.1 + 0.2}),
            oil_start_c: Some(39.99),
            oil_end_c: Some(40.16),
        },
        Event::RunFailed {
            run: "original/step-0.05m/run-02".into(),
            attempt: 1,
            reason: "tire deflection above 30 mm".into(),
            file: Some("runs/original/step-0.05m/run-02.mcap.failed-1".into()),
            then: FailureAction::Retry,
        },
        Event::Operator {
            action: OperatorAction::Abort,
        },
        Event::StoppedByOperator { immediate: true },
        Event::CampaignStopped {
            reason: "retries exhausted".into(),
        },
        Event::CampaignDone {
            completed: 79,
            skipped: 1,
        },
        Event::RestEnded {
            rested_s: 312.5,
            oil_c: 39.99,
        },
    ]
}

#[test]
fn oil_fields_are_written_only_when_known_and_older_lines_read_without_them() {
    let with = String::from_utf8(lines(vec![Event::RestStarted {
        until: 1_800_000_060_000_000_000,
        rest_s: 60.0,
        until_oil_c: Some(40.0),
        max_until: Some(1_800_000_600_000_000_000),
        oil_c: None,
    }]))
    .unwrap();
    assert!(
        with.contains(r#""until_oil_c":40.0,"max_until":"2027-01-15T08:10:00.000000000Z""#)
            && !with.contains("\"oil_c\""),
        "{with}"
    );
    // A run_done and a rest_started as journals wrote them before the oil was journaled.
    let old = concat!(
        r#"{"t":"2027-01-15T08:00:00.000000000Z","event":"rest_started","until":"2027-01-15T08:01:00.000000000Z","rest_s":60.0}"#,
        "\n",
        r#"{"t":"2027-01-15T08:01:00.000000000Z","event":"run_done","run":"a/s/run-01","file":"runs/a/s/run-01.mcap","sha256":"ab","metrics":null,"summary":{}}"#,
        "\n"
    );
    let parsed = parse(old.as_bytes(), Path::new("j")).unwrap();
    assert!(matches!(
        parsed.entries[0].event,
        Event::RestStarted {
            until_oil_c: None,
            max_until: None,
            oil_c: None,
            ..
        }
    ));
    assert!(matches!(
        parsed.entries[1].event,
        Event::RunDone {
            oil_start_c: None,
            oil_end_c: None,
            ..
        }
    ));
}

fn lines(events: Vec<Event>) -> Vec<u8> {
    let mut text = Vec::new();
    for (i, event) in events.into_iter().enumerate() {
        let entry = Entry {
            t_unix_ns: 1_800_000_000_000_000_000 + i as u64,
            event,
        };
        text.extend(serde_json::to_vec(&entry).unwrap());
        text.push(b'\n');
    }
    text
}

#[test]
fn every_event_round_trips_bit_for_bit() {
    let text = lines(every_event());
    let parsed = parse(&text, Path::new("j")).unwrap();
    assert_eq!(parsed.torn, None);
    let events: Vec<Event> = parsed.entries.iter().map(|e| e.event.clone()).collect();
    assert_eq!(events, every_event());
    assert_eq!(parsed.entries[3].t_unix_ns, 1_800_000_000_000_000_003);
    // f64 in the summary survives exactly (serde_json's float_roundtrip).
    let Event::RunDone { summary, .. } = &events[7] else {
        panic!()
    };
    assert_eq!(summary["duration_s"].as_f64(), Some(0.1 + 0.2));
}

#[test]
fn lines_read_like_the_design_says() {
    let text = String::from_utf8(lines(vec![Event::RestStarted {
        until: 1_800_000_060_000_000_000,
        rest_s: 60.0,
        until_oil_c: None,
        max_until: None,
        oil_c: None,
    }]))
    .unwrap();
    assert_eq!(
        text,
        "{\"t\":\"2027-01-15T08:00:00.000000000Z\",\"event\":\"rest_started\",\
         \"until\":\"2027-01-15T08:01:00.000000000Z\",\"rest_s\":60.0}\n"
    );
}

#[test]
fn a_last_line_without_its_newline_is_torn_even_if_it_parses() {
    let mut text = lines(every_event()[..3].to_vec());
    let complete = text.len() as u64;
    let last = lines(vec![Event::StoppedByOperator { immediate: false }]);
    text.extend(&last[..last.len() - 1]);
    let parsed = parse(&text, Path::new("j")).unwrap();
    assert_eq!(parsed.entries.len(), 3);
    let torn = parsed.torn.unwrap();
    assert_eq!(torn.offset, complete);
    assert_eq!(torn.bytes, last[..last.len() - 1]);

    // Cut in the middle of a line, and a journal that is nothing but a torn line.
    let half = &last[..last.len() / 2];
    let parsed = parse(half, Path::new("j")).unwrap();
    assert!(parsed.entries.is_empty());
    assert_eq!(parsed.torn.unwrap().offset, 0);
}

#[test]
fn corruption_before_the_end_names_the_line() {
    let mut text = lines(every_event()[..2].to_vec());
    text.extend(b"{\"t\": 3, garbage}\n");
    text.extend(lines(every_event()[..1].to_vec()));
    match parse(&text, Path::new("c/journal.jsonl")) {
        Err(e @ JournalError::Corrupt { line: 3, .. }) => {
            assert!(
                e.to_string()
                    .starts_with("c/journal.jsonl:3: not a journal entry"),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    let mut text = lines(every_event()[..1].to_vec());
    text.extend(b"\n");
    text.extend(lines(every_event()[..1].to_vec()));
    assert!(matches!(
        parse(&text, Path::new("j")),
        Err(JournalError::Corrupt { line: 2, .. })
    ));
    // An unknown event kind, and a bad time.
    let bad = b"{\"t\":\"2026-12-13T04:22:34.000000000Z\",\"event\":\"run_exploded\"}\n";
    assert!(matches!(
        parse(bad, Path::new("j")),
        Err(JournalError::Corrupt { line: 1, .. })
    ));
    let bad = b"{\"t\":\"yesterday\",\"event\":\"note\",\"message\":\"x\"}\n";
    let err = parse(bad, Path::new("j")).unwrap_err().to_string();
    assert!(err.contains("yesterday"), "{err}");
}

#[test]
fn the_writer_appends_and_resume_cuts_the_torn_tail() {
    let dir = scratch("writer");
    let path = dir.join("journal.jsonl");
    let events = every_event();
    let entry = |i: usize| Entry {
        t_unix_ns: 1_800_000_000_000_000_000 + i as u64,
        event: events[i].clone(),
    };
    let mut w = JournalWriter::create(&path, CrashHooks::default()).unwrap();
    w.append(&entry(0)).unwrap();
    w.append(&entry(1)).unwrap();
    assert_eq!(w.appended(), 2);
    drop(w);
    assert!(matches!(
        JournalWriter::create(&path, CrashHooks::default()),
        Err(JournalError::Io {
            action: "create the journal",
            ..
        })
    ));
    // A torn write at the end, as a kill inside the write leaves it.
    let mut bytes = std::fs::read(&path).unwrap();
    let complete = bytes.len() as u64;
    bytes.extend(b"{\"t\":\"2027-01");
    std::fs::write(&path, &bytes).unwrap();
    let parsed = read(&path).unwrap();
    assert_eq!(parsed.entries.len(), 2);
    assert_eq!(parsed.torn.as_ref().unwrap().offset, complete);

    let mut w = JournalWriter::reopen(&path, complete, CrashHooks::default()).unwrap();
    w.append(&entry(2)).unwrap();
    drop(w);
    let parsed = read(&path).unwrap();
    assert_eq!(parsed.torn, None);
    assert_eq!(parsed.entries, vec![entry(0), entry(1), entry(2)]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn one_process_at_a_time() {
    let dir = scratch("lock");
    let path = dir.join("journal.jsonl");
    let holder = JournalWriter::create(&path, CrashHooks::default()).unwrap();
    let len = std::fs::metadata(&path).unwrap().len();
    match JournalWriter::reopen(&path, len, CrashHooks::default()) {
        Err(e @ JournalError::Locked { .. }) => {
            assert!(e.to_string().contains("another rigd process"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    drop(holder);
    JournalWriter::reopen(&path, len, CrashHooks::default()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_event_names_its_tag_and_run() {
    let mut names = std::collections::BTreeSet::new();
    for event in every_event() {
        let value = serde_json::to_value(&event).unwrap();
        assert_eq!(value["event"], event.name(), "{event:?}");
        assert_eq!(value["run"].as_str(), event.run(), "{event:?}");
        names.insert(event.name());
    }
    // every_event() has each kind once, so a kind added without a name fails here.
    assert_eq!(names.len(), every_event().len());
}
