//! One run, start to end: prepare (excitation, feasibility, schedule, metadata), open the
//! recording, run the loop (preflight, enable, motion, disable) against the bus, always close
//! the recording, and report what happened.
//!
//! - [`request`]: the public types ([`RunRequest`], [`RunCancel`], [`RunSummary`], [`RunFailure`]).
//! - [`prepare`]: what is worked out before the bus is touched; its errors are bad input.
//! - [`budget`]: the run's length and its recording's size against the limits, and the disk.
//! - [`engine`]: the run loop.
//! - [`sink`]: the recording, inline (virtual time) or on the recorder thread (real time).
//! - [`preview`](mod@preview): the run's metrics from its samples, for the summary.
//! - [`ticker`]: the control tick's clock (tokio's, or a timerfd in real time).
//! - [`sim`]: a run against sim-rig's emulated bench in-process, on a virtual bus.
//!
//! The recording: `/can/frames` has every frame received and sent, `/sensors` every sample on
//! the DAQ time base, `/actuator/command` and `/actuator/status` each command and valid status,
//! `/events` phase changes, preflight problems, trips and the end, `/diagnostics` once a second.
//! Its metadata holds the excitation window, so a report needs nothing but the file.

pub mod budget;
pub mod engine;
pub mod oil_reading;
pub mod prepare;
pub mod preview;
pub mod request;
pub mod sim;
pub mod sink;
pub mod ticker;

use tokio::sync::watch;

pub use request::{
    CancelRequest, FailureKind, RunCancel, RunCounters, RunFailure, RunProgress, RunRequest,
    RunSummary,
};

use crate::actuator::{ActuatorSession, SessionOutcome, StopKind};
use crate::safety::{Action, Trip, TripKind};
use engine::{Engine, EngineParts, LoopResult};
use preview::preview;
use rig_core::can::Bus;
use rig_core::metrics::TimeWindow;

/// Runs one run on `bus`. See the module documentation.
pub async fn execute(
    request: RunRequest,
    bus: Bus,
    cancel: RunCancel,
) -> Result<RunSummary, RunFailure> {
    execute_observed(request, bus, cancel, RunProgress::unwatched()).await
}

/// [`execute`], publishing its progress on `progress`.
pub async fn execute_observed(
    request: RunRequest,
    bus: Bus,
    cancel: RunCancel,
    progress: watch::Sender<RunProgress>,
) -> Result<RunSummary, RunFailure> {
    let prepared = prepare::prepare(&request)?;
    let sink = sink::Sink::create(
        &request.out_path,
        &prepared.metadata,
        &prepared.attachments,
        request.record_inline,
    )
    .map_err(|e| RunFailure {
        kind: FailureKind::Recording,
        reason: format!("cannot start the recording: {e}"),
        recording: None,
        summary: None,
    })?;
    let (tx, rx) = bus.split();
    let out_dir = request
        .out_path
        .parent()
        .map(std::path::Path::to_path_buf)
        .unwrap_or_default();
    let plan = prepared.plan.clone();
    let engine = Engine::new(EngineParts {
        rig: &request.rig,
        protocol: &request.protocol,
        map: prepared.map.clone(),
        session: ActuatorSession::new(plan),
        out_dir,
        origin_ns: prepared.metadata.run.t0_unix_ns,
        sink,
        tx,
        progress,
        tick_source: request.tick_source,
        tire: prepared.tire,
    });
    let result = engine.run(rx, cancel).await;
    conclude(&request, &prepared, result).await
}

/// Closes the recording and turns the loop's result into the summary or the failure.
async fn conclude(
    request: &RunRequest,
    prepared: &prepare::Prepared,
    result: LoopResult,
) -> Result<RunSummary, RunFailure> {
    let LoopResult {
        session,
        samples,
        trips,
        preflight,
        counters,
        acquisition,
        duration_s,
        sink,
        oil_first_last_c,
    } = result;
    let times = *prepared.plan.times();
    let window = TimeWindow {
        start_s: times.excitation_s,
        end_s: times.post_roll_s,
    };
    let outcome = session
        .outcome()
        .cloned()
        .unwrap_or(SessionOutcome::Completed);
    let (preview, preview_unavailable) = if outcome == SessionOutcome::Completed {
        match preview(&samples, &prepared.metadata) {
            Ok(m) => (Some(m), None),
            Err(e) => (None, Some(e)),
        }
    } else {
        (None, Some("the run did not complete".to_string()))
    };
    let partial = sink.partial_path().to_path_buf();
    let finished = sink.finish().await;
    let mut summary = RunSummary {
        out_path: finished.as_ref().ok().cloned().or(Some(partial)),
        run_id: request.run_id(),
        variant: request.variant.clone(),
        excitation: request.excitation_name.clone(),
        repeat_index: request.repeat_index,
        duration_s,
        plan: times,
        excitation_window_s: (window.start_s, window.end_s),
        outcome: outcome.clone(),
        acquisition,
        counters,
        preflight,
        trips,
        preview,
        preview_unavailable,
        oil_start_c: oil_first_last_c.map(|(first, _)| first),
        oil_end_c: oil_first_last_c.map(|(_, last)| last),
    };
    let disabled_note = if session.disable_confirmed() {
        ""
    } else {
        "; the actuator never confirmed it is disabled"
    };
    let failure = |kind, reason: String, summary: RunSummary| RunFailure {
        kind,
        reason: format!("{reason}{disabled_note}"),
        recording: summary.out_path.clone(),
        summary: Some(Box::new(summary)),
    };
    let stopping_trip =
        |trips: &[Trip]| trips.iter().find(|t| t.action >= Action::StopRun).cloned();
    let result = match &outcome {
        // A trip once the motion was over (while disabling) still fails the run.
        SessionOutcome::Completed => match stopping_trip(&summary.trips) {
            Some(t) => Err((
                FailureKind::Trip,
                format!(
                    "{} at {:.3} s, after the motion: {} ({})",
                    t.action_name(),
                    t.t_s,
                    t.text,
                    t.kind.as_str()
                ),
            )),
            None => Ok(()),
        },
        SessionOutcome::Refused => Err((
            FailureKind::PreflightRefused,
            format!(
                "preflight refused the start: {}",
                summary
                    .preflight
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        )),
        SessionOutcome::EnableFailed { detail } => Err((FailureKind::EnableFailed, detail.clone())),
        SessionOutcome::Stopped { kind, at_s } => {
            let how = match kind {
                StopKind::StopRun => "stopped (ramped home)",
                StopKind::EStop => "emergency-stopped",
            };
            match stopping_trip(&summary.trips) {
                Some(t) if t.kind == TripKind::Operator => Err((
                    FailureKind::Cancelled,
                    format!("{how} at {at_s:.3} s on the operator's request"),
                )),
                Some(t) => Err((
                    FailureKind::Trip,
                    format!("{how} at {at_s:.3} s: {} ({})", t.text, t.kind.as_str()),
                )),
                None => Err((FailureKind::Trip, format!("{how} at {at_s:.3} s"))),
            }
        }
    };
    match (result, finished) {
        (Ok(()), Ok(_)) => Ok(summary),
        (Ok(()), Err(e)) => {
            summary.preview = None;
            Err(failure(
                FailureKind::Recording,
                format!("the recording could not be closed: {e}"),
                summary,
            ))
        }
        (Err((kind, reason)), Ok(_)) => Err(failure(kind, reason, summary)),
        (Err((kind, reason)), Err(e)) => Err(failure(
            kind,
            format!("{reason}; and the recording could not be closed: {e}"),
            summary,
        )),
    }
}
