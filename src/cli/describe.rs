//! How a campaign reads to a technician: one line per notable journal event, the progress bar's
//! message from a status snapshot, durations. Shared by `rigd campaign` (the runner in-process)
//! and the daemon's clients (`rigd watch`, `rigd status`), which get the same types as JSON.

use crate::campaign::{
    CampaignStatus, ConfirmedBy, Event, FailureAction, OperatorAction, Phase, StopRequest,
};
use crate::service::api::{CampaignOutcome, ReportOutcome};

/// What the campaign is doing: `original/road-class-d/run-03 excitation 4/18 s`, `resting, 55 s left`.
pub fn phase_text(phase: &Phase) -> String {
    match phase {
        Phase::Starting => "starting".to_string(),
        Phase::AwaitingConfirmation { variant, .. } => {
            format!("waiting for `{variant}` to be fitted")
        }
        Phase::Resting {
            remaining_s,
            oil_c,
            until_oil_c,
            ..
        } => {
            let left = duration_text(*remaining_s);
            match (until_oil_c, oil_c) {
                (None, _) => format!("resting, {left} left"),
                (Some(limit), Some(oil)) => {
                    format!("resting, oil {oil:.1} C (until below {limit} C), about {left} left")
                }
                (Some(limit), None) => format!(
                    "resting, oil temperature unknown (until below {limit} C), about {left} left"
                ),
            }
        }
        Phase::Running {
            run,
            attempt,
            state,
            ..
        } => {
            let mut text = run.clone();
            if *attempt > 1 {
                text.push_str(&format!(" (attempt {attempt})"));
            }
            match state.step.as_str() {
                "" => text.push_str(" starting"),
                step => text.push_str(&format!(" {step} {:.0}/{:.0} s", state.t_s, state.total_s)),
            }
            text
        }
        Phase::Paused => "paused (resume to go on)".to_string(),
        Phase::Finished { outcome } => outcome.clone(),
    }
}

/// How a campaign the daemon ran ended, for people (`rigd status`, `rigd watch`).
pub fn outcome_text(outcome: &CampaignOutcome) -> String {
    match outcome {
        CampaignOutcome::Completed {
            completed,
            skipped,
            report,
        } => {
            let report = match report {
                ReportOutcome::Written { html, .. } => format!("report {}", html.display()),
                ReportOutcome::Failed { error } => {
                    format!("the report failed ({error}); `rigd report <folder>` retries it")
                }
            };
            format!("completed: {completed} runs done, {skipped} skipped; {report}")
        }
        CampaignOutcome::StoppedByOperator { immediate: true } => {
            "stopped by the operator (the current run was stopped safely)".to_string()
        }
        CampaignOutcome::StoppedByOperator { immediate: false } => {
            "stopped by the operator (after the current run)".to_string()
        }
        CampaignOutcome::StoppedOnFailure { run, reason, .. } => {
            format!("stopped: {run} failed: {reason}")
        }
        CampaignOutcome::Error { error } => format!("failed: {error}"),
    }
}

/// A campaign's progress bar: its length (the runs planned) and its position (the runs done or
/// skipped), never past the end.
pub fn runs_bar(s: &CampaignStatus) -> (u64, u64) {
    let total = u64::from(s.total_runs);
    (total, u64::from(s.completed + s.skipped).min(total))
}

/// A progress bar's message: [`phase_text`], the time left, a pending pause or stop.
pub fn status_text(s: &CampaignStatus) -> String {
    let mut text = format!(
        "{} | about {} left",
        phase_text(&s.phase),
        duration_text(s.eta_s)
    );
    match s.stop_requested {
        StopRequest::None if s.pause_requested => text.push_str(" | pausing after this run"),
        StopRequest::None => {}
        StopRequest::AfterRun => text.push_str(" | stopping after this run"),
        StopRequest::Now => text.push_str(" | stopping now"),
    }
    text
}

/// `1 h 05 min`, `4 min 10 s`, `35 s`.
pub fn duration_text(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s / 60 % 60),
    }
}

/// The line printed for a journal event, if it is one worth a line.
pub fn journal_line(event: &Event) -> Option<String> {
    Some(match event {
        Event::Note { message } => format!("note: {message}"),
        Event::FileMovedAside { from, to, why } => format!("moved aside ({why}): {from} -> {to}"),
        Event::VariantConfirmed { variant, by } => {
            let by = match by {
                ConfirmedBy::Operator => "by the technician",
                ConfirmedBy::YesFlag => "by --yes",
                ConfirmedBy::Plan => "by the plan's confirm = false",
            };
            format!("variant `{variant}` fitted (confirmed {by})")
        }
        Event::RunDone {
            run,
            metrics,
            oil_start_c,
            oil_end_c,
            ..
        } => {
            let oil = match (oil_start_c, oil_end_c) {
                (Some(a), Some(b)) => format!("; oil {a:.2} -> {b:.2} C"),
                _ => String::new(),
            };
            format!("{run} done{}{oil}", metrics_text(metrics))
        }
        Event::RestEnded { rested_s, oil_c } => format!(
            "rested {}: the oil is at {oil_c:.2} C",
            duration_text(*rested_s)
        ),
        Event::RunFailed {
            run,
            attempt,
            reason,
            then,
            ..
        } => {
            format!(
                "{run} FAILED (attempt {attempt}): {reason}; {}",
                match then {
                    FailureAction::Retry => "it is made again after the rest",
                    FailureAction::Skip => "skipped",
                    FailureAction::Stop => "the campaign stops",
                }
            )
        }
        Event::Operator { action } => format!(
            "operator: {}",
            match action {
                OperatorAction::Pause => "pause at the end of this run",
                OperatorAction::Resume => "resume",
                OperatorAction::Stop => "stop at the end of this run",
                OperatorAction::Abort => "abort: the current run stops safely now",
            }
        ),
        Event::StoppedByOperator { immediate } => format!(
            "campaign stopped by the operator ({}); it can be resumed",
            if *immediate {
                "its current run cut short"
            } else {
                "after its run"
            }
        ),
        Event::CampaignStopped { reason } => format!("campaign stopped: {reason}"),
        Event::CampaignAbandoned { reason } => format!("campaign abandoned: {reason}"),
        Event::CampaignDone { completed, skipped } => {
            format!("campaign done: {completed} runs completed, {skipped} skipped")
        }
        _ => return None,
    })
}

/// `: RMS body acc. 0.714 m/s^2, susp. defl. 19.1 mm, tire load 4245 N`, from what is there.
fn metrics_text(metrics: &Option<Box<rig_core::metrics::RunMetrics>>) -> String {
    match metrics {
        Some(m) => format!(
            ": RMS body acc. {:.3} m/s^2, susp. defl. {:.2} mm, tire load {:.1} N",
            m.body_acceleration_rms_mps2,
            m.suspension_deflection_rms_m * 1000.0,
            m.tire_dynamic_load_rms_n
        ),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_well() {
        assert_eq!(duration_text(0.4), "0 s");
        assert_eq!(duration_text(59.4), "59 s");
        assert_eq!(duration_text(250.0), "4 min 10 s");
        assert_eq!(duration_text(3900.0), "1 h 05 min");
        assert_eq!(duration_text(-3.0), "0 s");
    }

    #[test]
    fn run_lines_show_the_key_metrics() {
        use rig_core::metrics::{RunMetrics, StaticLevels, TimeWindow, WeightedVibration};
        let m = RunMetrics {
            samples: 10_000,
            window: TimeWindow {
                start_s: 1.0,
                end_s: 11.0,
            },
            body_acceleration_rms_mps2: 0.7142,
            body_acceleration_peak_mps2: 2.0,
            suspension_deflection_rms_m: 0.0191,
            suspension_deflection_peak_m: 0.05,
            tire_deflection_rms_m: 0.0065,
            tire_deflection_peak_m: 0.02,
            tire_dynamic_load_rms_n: 4245.06,
            tire_dynamic_load_peak_n: 13000.0,
            dynamic_load_coefficient: 0.1,
            weighted: WeightedVibration {
                rms_mps2: 0.5,
                peak_mps2: 1.5,
                crest_factor: Some(3.0),
                vdv_mps1_75: 1.0,
                mtvv_mps2: None,
            },
            static_levels: StaticLevels {
                sprung_displacement_m: 0.0,
                body_acceleration_mps2: 0.0,
                suspension_deflection_m: 0.0,
                tire_deflection_m: 0.0,
            },
            step: None,
            step_unavailable: None,
        };
        assert_eq!(
            metrics_text(&Some(Box::new(m))),
            ": RMS body acc. 0.714 m/s^2, susp. defl. 19.10 mm, tire load 4245.1 N"
        );
        assert_eq!(metrics_text(&None), "");
    }

    #[test]
    fn a_rest_that_waits_for_the_oil_shows_it() {
        let resting = |oil_c, until_oil_c| Phase::Resting {
            remaining_s: 75.0,
            rest_s: 60.0,
            oil_c,
            until_oil_c,
        };
        assert_eq!(
            phase_text(&resting(Some(41.234), Some(40.0))),
            "resting, oil 41.2 C (until below 40 C), about 1 min 15 s left"
        );
        assert_eq!(
            phase_text(&resting(None, Some(40.0))),
            "resting, oil temperature unknown (until below 40 C), about 1 min 15 s left"
        );
        assert_eq!(phase_text(&resting(None, None)), "resting, 1 min 15 s left");
        // Without the plan's key the JSON is as it was.
        let json = serde_json::to_value(resting(None, None)).unwrap();
        assert_eq!(
            json,
            serde_json::json!({"phase": "resting", "remaining_s": 75.0, "rest_s": 60.0})
        );
        let line = journal_line(&Event::RestEnded {
            rested_s: 312.0,
            oil_c: 39.987,
        });
        assert_eq!(
            line.as_deref(),
            Some("rested 5 min 12 s: the oil is at 39.99 C")
        );
    }

    #[test]
    fn a_status_read_back_from_json_reads_the_same() {
        let status = CampaignStatus {
            campaign: "c".into(),
            total_runs: 80,
            completed: 3,
            skipped: 0,
            phase: Phase::Resting {
                remaining_s: 55.2,
                rest_s: 60.0,
                oil_c: None,
                until_oil_c: None,
            },
            eta_s: 3900.0,
            pause_requested: true,
            stop_requested: StopRequest::None,
        };
        let back: CampaignStatus =
            serde_json::from_value(serde_json::to_value(&status).unwrap()).unwrap();
        assert_eq!(back, status);
        assert_eq!(
            status_text(&back),
            "resting, 55 s left | about 1 h 05 min left | pausing after this run"
        );
    }
}
