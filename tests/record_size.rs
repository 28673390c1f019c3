//! The expected size of a recording (`rigd::record::RecordingRate`, what `run::budget` checks
//! against the limits and the free disk) against a real run on the emulated bench: the estimate's
//! message count is the recording's, its bytes bound the messages as written (JSON, MCAP record
//! and index), and the file on disk (zstd chunks) is smaller still.

mod support;

use rigd::record::{RecordMessage, Recording, RecordingRate, Stamped};
use rigd::run::budget::checked_run_s;
use rigd::run::prepare::prepare;
use sim_rig::bench::FaultPlan;
use support::run::{request, road_spec, run_sim};
use support::scratch;

/// MCAP message record and message index entry, per message (`record::size`).
const PER_MESSAGE_BYTES: u64 = 31 + 16;

/// A message's bytes in the file before compression: its JSON form as the writer writes it, and
/// its record and index entry.
fn json_len<M: RecordMessage>(m: &Stamped<M>) -> u64 {
    serde_json::to_vec(&m.msg.to_json(m.log_time_ns))
        .unwrap()
        .len() as u64
        + PER_MESSAGE_BYTES
}

#[tokio::test(start_paused = true)]
async fn the_estimate_counts_every_message_and_bounds_the_bytes_of_a_real_run() {
    let dir = scratch("size");
    let request = request(&dir, "road", road_spec());
    let prepared = prepare(&request).unwrap();
    let run_s = checked_run_s(prepared.plan.times()).unwrap();
    let rate = RecordingRate::of(&request.rig, &request.protocol);
    let run = run_sim(request, FaultPlan::none()).await;
    let summary = run.result.unwrap();
    let path = summary.out_path.unwrap();
    let rec = Recording::open(&path).unwrap();

    // Messages: the streams the estimate counts, over the run as it went.
    let streams = (rec.frames.len()
        + rec.sensors.len()
        + rec.commands.len()
        + rec.statuses.len()
        + rec.diagnostics.len()) as f64;
    let counted = rate.messages_per_s * summary.duration_s;
    assert!(
        (streams / counted - 1.0).abs() < 0.02,
        "{streams} messages recorded, {counted:.0} estimated over {} s",
        summary.duration_s
    );

    // Bytes: the messages as written, without compression, against the estimate over the
    // scheduled length (what is checked before the run).
    let written: u64 = rec.frames.iter().map(json_len).sum::<u64>()
        + rec.sensors.iter().map(json_len).sum::<u64>()
        + rec.commands.iter().map(json_len).sum::<u64>()
        + rec.statuses.iter().map(json_len).sum::<u64>()
        + rec.diagnostics.iter().map(json_len).sum::<u64>()
        + rec.events.iter().map(json_len).sum::<u64>();
    let estimate = rate.recording_bytes(run_s);
    let file = std::fs::metadata(&path).unwrap().len();
    eprintln!(
        "run {:.3} s (scheduled {run_s:.3} s): {streams} messages; written {written} B before \
         compression, estimated {estimate} B ({:.3} x), file {file} B ({:.3} of the estimate)",
        summary.duration_s,
        estimate as f64 / written as f64,
        file as f64 / estimate as f64
    );
    assert!(estimate >= written, "{estimate} < {written}");
    // An upper estimate, not a wild one: the widest numbers cost at most 30 % more.
    assert!(
        (estimate as f64) < 1.3 * written as f64,
        "{estimate} vs {written}"
    );
    assert!(file < estimate, "{file} >= {estimate}");
}
