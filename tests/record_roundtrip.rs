//! Writing a run recording and reading it back: every channel, the metadata and attachments,
//! chunking by time, files cut short at any byte, and bad input.

mod support;

use std::collections::BTreeMap;

use rigd::record::metadata::{EXCITATION, MetadataRecord, RIG, RUN, SOFTWARE};
use rigd::record::*;
use support::record::*;
use support::scratch;

/// The chunk index entries of an MCAP file's chunks that hold messages, in file order.
fn message_chunks(mcap_bytes: &[u8]) -> Vec<mcap::records::ChunkIndex> {
    let summary = mcap::Summary::read(mcap_bytes).unwrap().unwrap();
    summary
        .chunk_indexes
        .into_iter()
        .filter(|c| !c.message_index_offsets.is_empty())
        .collect()
}

#[test]
fn every_channel_metadata_and_attachment_round_trips() {
    let dir = scratch("roundtrip");
    let final_path = dir.join("run-01.mcap");
    let mut rec = recorder_with_attachments(&final_path);
    assert_eq!(rec.partial_path(), dir.join("run-01.mcap.partial"));
    assert!(dir.join("run-01.mcap.partial").exists());
    write_run(&mut rec, 2500);
    // An error frame (bus-off) and an extended frame, which the synthetic run has none of.
    let error_frame = CanFrameMsg {
        t_s: 2.5,
        id: 0x40,
        extended: false,
        error: true,
        dlc: 8,
        data: CanData::from_slice(&[0, 0, 0, 0, 0, 0, 0, 0]).unwrap(),
        direction: Direction::Rx,
    };
    let ext = CanFrameMsg {
        id: 0x18FF_0102,
        extended: true,
        error: false,
        dlc: 3,
        data: CanData::from_slice(&[1, 2, 3]).unwrap(),
        ..error_frame
    };
    rec.write_frame(T0_NS + 2_500_000_000, &error_frame)
        .unwrap();
    rec.write_frame(T0_NS + 2_500_000_001, &ext).unwrap();
    let mut trip = EventMsg::new(2.5, EventKind::Trip, Severity::Critical, "stroke");
    trip.channel = Some("sprung_displacement_m".into());
    trip.value = Some(0.1012);
    trip.threshold = Some(0.1);
    trip.action = Some("e-stop".into());
    rec.write_event(T0_NS + 2_500_000_002, &trip).unwrap();
    assert_eq!(rec.count(Topic::Sensors), 2500);

    let done = rec.finish().unwrap();
    assert_eq!(done, final_path);
    assert!(final_path.exists());
    assert!(!dir.join("run-01.mcap.partial").exists());

    let back = Recording::open(&final_path).unwrap();
    assert_eq!(back.end, ReadEnd::Complete);
    assert_eq!(back.metadata, meta());
    assert_eq!(back.attachments, attachments());
    assert_eq!(back.attachment("rig.dbc").unwrap().media_type, "text/plain");

    let mut want = expected(2500);
    want.frames
        .push(stamped(T0_NS + 2_500_000_000, error_frame));
    want.frames.push(stamped(T0_NS + 2_500_000_001, ext));
    want.events.push(stamped(T0_NS + 2_500_000_002, trip));
    assert_same_messages(&actual(&back), &want, "got");
    // A sample the DAQ flagged invalid reads back as such.
    let deflection = rig_core::config::SensorRole::SuspensionDeflection;
    assert_eq!(back.sensors[7].msg.values[deflection], None);

    let end = back.recording_end.as_ref().unwrap();
    assert_eq!(end.dropped_messages, 0);
    assert_eq!(end.messages["/can/frames"], 10_002);
    assert_eq!(end.messages["/sensors"], 2500);
    assert_eq!(back.raw_metadata["recording"]["format_version"], "3");
}

#[test]
fn chunks_close_every_second_of_log_time() {
    let dir = scratch("chunking");
    let final_path = recorded_run(&dir.join("run.mcap"), 3500);
    let message_chunks = message_chunks(&std::fs::read(&final_path).unwrap());
    // Seconds 0, 1, 2 and the half second 3.0-3.5.
    assert_eq!(message_chunks.len(), 4, "{message_chunks:#?}");
    for (k, c) in message_chunks.iter().enumerate() {
        let start = T0_NS + k as u64 * 1_000_000_000;
        assert_eq!(c.message_start_time, start);
        assert!(c.message_end_time < start + 1_000_000_000);
        assert_eq!(c.compression, "zstd");
        assert!(
            c.compressed_size < c.uncompressed_size / 3,
            "zstd should compress JSON well"
        );
    }
}

#[test]
fn a_file_cut_at_any_byte_gives_the_messages_of_its_complete_chunks() {
    let dir = scratch("cut");
    let final_path = dir.join("run.mcap");
    unfinished_run_with_attachments(&final_path, 3000)
        .finish()
        .unwrap();
    let bytes = std::fs::read(&final_path).unwrap();
    let chunks = message_chunks(&bytes);
    assert_eq!(chunks.len(), 3);
    let all = expected(3000);

    // Cut in the middle of each message chunk, and one byte short of its end: exactly the
    // chunks before it come back, whole.
    for (k, chunk) in chunks.iter().enumerate() {
        let chunk_end = (chunk.chunk_start_offset + chunk.chunk_length) as usize;
        let mid = (chunk.chunk_start_offset + chunk.chunk_length / 2) as usize;
        for cut in [mid, chunk_end - 1] {
            let back = Recording::from_bytes(&bytes[..cut], "cut.mcap").unwrap();
            let ReadEnd::Truncated {
                messages_read,
                last_log_time_ns,
                reason,
            } = &back.end
            else {
                panic!("a cut file must not read as complete");
            };
            let ms = 1000 * k as u64;
            let want = expected(ms);
            assert_same(&back.sensors, &want.sensors, &format!("cut at {cut}"));
            assert_same(&back.frames, &want.frames, &format!("cut at {cut}"));
            assert_same(&back.statuses, &want.statuses, &format!("cut at {cut}"));
            assert_same(&back.events, &want.events, &format!("cut at {cut}"));
            assert_eq!(back.metadata, meta());
            assert_eq!(back.attachments, attachments());
            assert!(back.recording_end.is_none());
            let n = back.frames.len()
                + back.sensors.len()
                + back.commands.len()
                + back.statuses.len()
                + back.events.len()
                + back.diagnostics.len()
                + back.oil_temperatures.len();
            assert_eq!(*messages_read, n as u64);
            if k > 0 {
                assert_eq!(
                    *last_log_time_ns,
                    Some(want.statuses.last().unwrap().log_time_ns)
                );
            }
            assert!(!reason.is_empty());
        }
    }

    // Any cut: never an error once the metadata is in, never more than the file holds, and
    // never fewer messages for a longer file.
    let first_message_chunk = chunks[0].chunk_start_offset as usize;
    let mut last = 0;
    let step = (bytes.len() / 31).max(1);
    for cut in (0..bytes.len()).step_by(step) {
        match Recording::from_bytes(&bytes[..cut], "cut.mcap") {
            Ok(back) => {
                assert!(!back.is_complete());
                let n = back.sensors.len();
                assert!(n >= last, "cut at {cut}: {n} sensors after {last}");
                assert_same(&back.sensors, &all.sensors[..n], "prefix");
                last = n;
            }
            Err(e) => {
                assert!(cut < first_message_chunk, "cut at {cut}: {e}");
                let text = e.to_string();
                assert!(text.contains("cut.mcap"), "{text}");
            }
        }
    }
}

#[test]
fn a_dropped_recorder_leaves_its_partial_file() {
    let dir = scratch("dropped");
    let final_path = dir.join("run-02.mcap");
    drop(unfinished_run(&final_path, 1500));
    assert!(!final_path.exists());
    let partial = dir.join("run-02.mcap.partial");
    let back = Recording::open(&partial).unwrap();
    // Nothing is lost: mcap's writer still closes its chunk when dropped.
    assert_same(&back.sensors, &expected(1500).sensors, "back.sensors");
    assert!(back.recording_end.is_none(), "finish never ran");
}

#[test]
fn create_refuses_a_finished_run_and_replaces_a_crashed_attempt() {
    let dir = scratch("create");
    let final_path = dir.join("run.mcap");
    std::fs::write(dir.join("run.mcap.partial"), b"left by a crash").unwrap();
    recorded_run(&final_path, 10);
    let err = RunRecorder::create(&final_path, &meta()).err().unwrap();
    assert!(matches!(err, WriteError::FinalExists { .. }));
    assert!(
        err.to_string()
            .contains("run.mcap: a finished recording is already there"),
        "{err}"
    );

    let mut bad = meta();
    bad.variant.parameters.insert("name".into(), "x".into());
    let err = RunRecorder::create(dir.join("other.mcap"), &bad)
        .err()
        .unwrap();
    assert!(
        err.to_string().contains("parameter `name` clashes"),
        "{err}"
    );

    let err = RunRecorder::create(dir.join("no/such/dir/run.mcap"), &meta())
        .err()
        .unwrap();
    assert!(
        err.to_string()
            .contains("no/such/dir/run.mcap.partial: cannot create the file"),
        "{err}"
    );
}

#[test]
fn bad_files_give_errors_that_name_them() {
    let dir = scratch("bad");
    let err = Recording::open(dir.join("missing.mcap")).unwrap_err();
    assert!(
        err.to_string()
            .contains("missing.mcap: cannot read the file"),
        "{err}"
    );
    let path = dir.join("text.mcap");
    std::fs::write(&path, b"not an mcap file").unwrap();
    let err = Recording::open(&path).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: not an MCAP file (16 bytes, no MCAP magic at the start)",
            path.display()
        )
    );
    let err = Recording::from_bytes(mcap::MAGIC, "magic-only.mcap").unwrap_err();
    assert!(matches!(err, ReadError::NoMetadata { .. }), "{err}");

    // An MCAP file from elsewhere, without our metadata.
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::Writer::new(&mut buf).unwrap();
        w.finish().unwrap();
    }
    let err = Recording::from_bytes(buf.get_ref(), "foreign.mcap").unwrap_err();
    assert_eq!(
        err.to_string(),
        "foreign.mcap: metadata record `rig` is missing"
    );
}

#[test]
fn a_corrupt_chunk_stops_the_read_there() {
    let dir = scratch("corrupt");
    let final_path = recorded_run(&dir.join("run.mcap"), 3000);
    let mut bytes = std::fs::read(&final_path).unwrap();
    let chunks = message_chunks(&bytes);
    // Flip a byte inside the compressed data of the second message chunk.
    let target = (chunks[1].chunk_start_offset + chunks[1].chunk_length - 100) as usize;
    bytes[target] ^= 0xFF;
    let back = Recording::from_bytes(&bytes, "corrupt.mcap").unwrap();
    assert!(!back.is_complete());
    assert_same(&back.sensors, &expected(1000).sensors, "back.sensors");
}

/// The writer thread over a fresh recording of the fixture's metadata in scratch folder `name`,
/// with a queue of `queue` messages.
fn writer_thread(name: &str, queue: usize) -> RecorderHandle {
    let rec = RunRecorder::create(scratch(name).join("run.mcap"), &meta()).unwrap();
    RecorderHandle::spawn(rec, queue).unwrap()
}

#[tokio::test]
async fn the_writer_thread_records_what_tasks_send() {
    let handle = writer_thread("task", 4096);
    let sender = handle.sender();
    let producer = tokio::spawn(async move {
        for ms in 0..2000 {
            for item in items_at(ms) {
                if matches!(item, RecordItem::Event(..)) {
                    assert!(sender.record_reliably(item).await);
                } else {
                    while !sender.record(item.clone()) {
                        // The test wants every message: back off instead of dropping. The run
                        // engine drops instead (and the drop is counted); see below.
                        tokio::task::yield_now().await;
                    }
                }
            }
        }
        sender.dropped()
    });
    let dropped_while_retrying = producer.await.unwrap();
    let path = handle.finish().await.unwrap();
    let back = Recording::open(&path).unwrap();
    assert!(back.is_complete());
    let want = expected(2000);
    assert_same(&back.sensors, &want.sensors, "back.sensors");
    assert_same(&back.frames, &want.frames, "back.frames");
    assert_same(&back.events, &want.events, "back.events");
    let end = back.recording_end.unwrap();
    assert_eq!(end.dropped_messages, dropped_while_retrying);
}

#[tokio::test]
async fn drops_of_a_full_queue_are_counted_and_recorded() {
    let handle = writer_thread("drops", 8);
    let mut sent = 0u64;
    let mut accepted = 0u64;
    let mut diagnostics_accepted = 0;
    for ms in 0..3000 {
        for item in items_at(ms) {
            let is_diag = matches!(item, RecordItem::Diagnostics(..));
            sent += 1;
            if handle.record(item) {
                accepted += 1;
                diagnostics_accepted += usize::from(is_diag);
            }
        }
    }
    let dropped = handle.dropped();
    assert_eq!(accepted + dropped, sent);
    assert!(
        dropped > 0,
        "a queue of 8 cannot take {sent} messages sent at once"
    );
    let path = handle.finish().await.unwrap();
    let back = Recording::open(&path).unwrap();
    let read: usize = Topic::ALL.iter().map(|&t| back.count(t)).sum();
    assert_eq!(read as u64, accepted);
    assert_eq!(back.recording_end.unwrap().dropped_messages, dropped);
    // Each diagnostics message carries the drops counted when it was written.
    assert_eq!(back.diagnostics.len(), diagnostics_accepted);
    let stamped: Vec<u64> = back
        .diagnostics
        .iter()
        .map(|d| d.msg.recorder_dropped)
        .collect();
    assert!(stamped.windows(2).all(|w| w[0] <= w[1]), "{stamped:?}");
    assert!(stamped.iter().all(|&d| d <= dropped));
}

#[test]
fn a_read_of_some_topics_decodes_only_those_and_still_checks_the_summary() {
    let dir = scratch("topics");
    let path = dir.join("run-01.mcap");
    recorded_run(&path, 1200);
    let bytes = std::fs::read(&path).unwrap();

    let all = Recording::from_bytes(&bytes, &path).unwrap();
    let sensors_only =
        Recording::from_bytes_topics(&bytes, &path, Topics::only(&[Topic::Sensors])).unwrap();
    assert!(sensors_only.is_complete());
    assert_eq!(sensors_only.sensors, all.sensors);
    assert_eq!(sensors_only.metadata, all.metadata);
    assert!(sensors_only.frames.is_empty() && sensors_only.commands.is_empty());
    assert_eq!(
        sensors_only.not_decoded.get(Topic::CanFrames.name()),
        Some(&(all.frames.len() as u64))
    );
    assert!(!sensors_only.not_decoded.contains_key(Topic::Sensors.name()));
    assert!(all.not_decoded.is_empty());
}

/// The fixture's metadata as the records a recording stores, by name.
fn records_of(meta: &RunMetadata) -> BTreeMap<String, MetadataRecord> {
    let records = meta.to_records().unwrap().into_iter();
    records.map(|(k, v)| (k.to_string(), v)).collect()
}

#[test]
fn metadata_records_round_trip_exactly() {
    let mut meta = meta();
    meta.rig.tire_stiffness_n_per_m = 0.1 + 0.2; // not a short decimal
    meta.excitation.seed = Some(u64::MAX);
    meta.excitation.step_start_s = Some(2.5);
    meta.run.t0_unix_ns = 1_700_000_000_123_456_789; // more digits than an f64 holds
    let records = records_of(&meta);
    assert_eq!(RunMetadata::from_records(&records).unwrap(), meta);
    assert_eq!(records[EXCITATION]["class"], "D");
    assert_eq!(records[EXCITATION]["seed"], u64::MAX.to_string());

    assert_eq!(records[SOFTWARE]["git_dirty"], "false");
    assert_eq!(records[SOFTWARE]["build_profile"], "release");

    meta.software.git_dirty = Some(true);
    assert_eq!(RunMetadata::from_records(&records_of(&meta)).unwrap(), meta);

    // What a recording from before the dirty flag and the profile has: the keys are left out.
    meta.excitation.seed = None;
    meta.software.git_revision = None;
    meta.software.git_dirty = None;
    meta.software.build_profile = None;
    let records = records_of(&meta);
    assert!(!records[SOFTWARE].contains_key("git_dirty"));
    assert_eq!(RunMetadata::from_records(&records).unwrap(), meta);
}

#[test]
fn bad_metadata_records_name_the_record_and_key() {
    let mut records = records_of(&meta());
    records
        .get_mut(RIG)
        .unwrap()
        .insert("sample_rate_hz".into(), "fast".into());
    let err = RunMetadata::from_records(&records).unwrap_err();
    assert_eq!(
        err.to_string(),
        "metadata record `rig`, key `sample_rate_hz`: `fast` is not a number"
    );
    records.get_mut(RIG).unwrap().remove("sample_rate_hz");
    let err = RunMetadata::from_records(&records).unwrap_err();
    assert_eq!(
        err.to_string(),
        "metadata record `rig` has no key `sample_rate_hz`"
    );
    records.remove(RUN);
    let err = RunMetadata::from_records(&records).unwrap_err();
    assert_eq!(err.to_string(), "metadata record `run` is missing");
}

#[test]
fn a_metadata_parameter_may_not_shadow_a_record_key() {
    let mut meta = meta();
    meta.excitation.parameters.insert("seed".into(), "1".into());
    assert_eq!(
        meta.to_records().unwrap_err(),
        MetadataError::ReservedKey {
            record: EXCITATION,
            key: "seed".into()
        }
    );
}
