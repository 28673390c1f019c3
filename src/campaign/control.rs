//! How the outside sees and steers a campaign while it runs: a broadcast of [`CampaignEvent`]s
//! (every journal line as it is written, and status updates) and a [`CampaignControl`] handle
//! (confirm a variant, pause at the end of the run, resume, stop after the run, abort now).
//! The CLI is one consumer (progress bar, prompts on stdin, Ctrl-C); the daemon's control API is
//! meant to be another, which is why everything here is plain, serialisable data.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use tokio::sync::{broadcast, watch};

use super::journal::Entry;

/// What the runner tells its observers.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum CampaignEvent {
    /// A journal line, once it is durable.
    Journal(Entry),
    /// The campaign's status changed.
    Status(CampaignStatus),
}

/// A snapshot of the campaign, sent whenever it changes (every second while resting). The
/// daemon's clients read it back (`rigd status`, `rigd watch`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignStatus {
    /// The campaign's name, from the plan.
    pub campaign: String,
    /// Runs in the plan.
    pub total_runs: u32,
    /// Runs completed so far, over the whole campaign (earlier processes included).
    pub completed: u32,
    /// Runs skipped after failing, over the whole campaign.
    pub skipped: u32,
    /// What the runner is doing now.
    pub phase: Phase,
    /// Estimated time left on the campaign clock, s: the runs left at the mean duration of the
    /// runs made so far (their excitation plus a margin before the first), and the rests.
    pub eta_s: f64,
    /// Whether a pause is pending or in effect.
    pub pause_requested: bool,
    /// The stop the operator asked for, if any.
    pub stop_requested: StopRequest,
}

/// What the runner is doing, as in [`CampaignStatus::phase`]; tagged `phase` in JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "phase", rename_all = "snake_case")]
pub enum Phase {
    /// Opening the campaign, before the first run or confirmation.
    Starting,
    /// Waiting for the technician to fit `variant` and confirm.
    AwaitingConfirmation {
        /// The variant's name.
        variant: String,
        /// The variant's suspension file, as an absolute path.
        suspension: String,
    },
    /// Resting between two runs of one variant.
    Resting {
        /// Rest left, s on the campaign clock.
        remaining_s: f64,
        /// The whole rest, s (the plan's `rest_s`).
        rest_s: f64,
        /// The oil's last reading, degC, in a rest that waits for the oil (`None`: not read, or
        /// the sensor does not know).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        oil_c: Option<f64>,
        /// The plan's `rest_until_oil_c`: the rest also lasts until the oil reads below it
        /// (then `remaining_s` is an estimate from the rests taken so far).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        until_oil_c: Option<f64>,
    },
    /// Making a run.
    Running {
        /// The run's id (`<variant>/<excitation>/run-NN`).
        run: String,
        /// 1 for the first attempt in this process, counting retries.
        attempt: u32,
        /// The run's 0-based position in campaign order.
        index: u32,
        /// Where the run is, as its executor last said (updated about once a second).
        state: super::executor::RunState,
    },
    /// Paused on the operator's request, between runs.
    Paused,
    /// The campaign is over; nothing more happens.
    Finished {
        /// How it ended, as text (`done: 12 runs completed, 0 skipped`, `stopped by the operator`, ...).
        outcome: String,
    },
}

impl Phase {
    /// The phase's name, as its `phase` tag in JSON: `starting`, `awaiting_confirmation`, ...
    pub fn name(&self) -> &'static str {
        match self {
            Phase::Starting => "starting",
            Phase::AwaitingConfirmation { .. } => "awaiting_confirmation",
            Phase::Resting { .. } => "resting",
            Phase::Running { .. } => "running",
            Phase::Paused => "paused",
            Phase::Finished { .. } => "finished",
        }
    }
}

/// A request to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopRequest {
    /// No stop asked for.
    #[default]
    None,
    /// Finish the current run, then stop (Ctrl-C once).
    AfterRun,
    /// Stop the current run safely now (Ctrl-C twice).
    Now,
}

/// What the operator has asked for, as the runner reads it.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Requests {
    pub stop: StopRequest,
    pub pause: bool,
    /// The variant the runner waits to see confirmed, set by the runner.
    pub awaiting: Option<String>,
    pub confirmed: Option<String>,
}

/// The operator's handle on a campaign; cheap to clone.
#[derive(Debug, Clone)]
pub struct CampaignControl {
    requests: Arc<watch::Sender<Requests>>,
    status: watch::Receiver<CampaignStatus>,
    events: broadcast::Sender<CampaignEvent>,
}

/// A control request that does not apply now.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ControlError {
    /// A confirmation named a variant the campaign is not waiting for.
    #[error("not waiting for variant `{variant}` to be confirmed ({})", match awaiting {
        Some(a) => format!("waiting for `{a}`"),
        None => "not waiting for a confirmation".to_string(),
    })]
    NotAwaiting {
        /// The variant the request named.
        variant: String,
        /// The variant the campaign waits for, or `None` when it waits for none.
        awaiting: Option<String>,
    },
}

/// The runner's side of the control handle.
#[derive(Debug)]
pub struct ControlLink {
    pub(crate) requests: watch::Receiver<Requests>,
    pub(crate) requests_tx: Arc<watch::Sender<Requests>>,
    pub(crate) status: watch::Sender<CampaignStatus>,
    pub(crate) events: broadcast::Sender<CampaignEvent>,
}

/// Capacity of the event broadcast: a slow observer loses the oldest events (and is told so by
/// `broadcast`), it never slows the campaign down.
const EVENT_CAPACITY: usize = 1024;

/// A control handle and the runner's end of it, for a campaign of `total_runs` runs.
pub fn channel(campaign: &str, total_runs: u32) -> (CampaignControl, ControlLink) {
    let (requests_tx, requests) = watch::channel(Requests::default());
    let requests_tx = Arc::new(requests_tx);
    let (status_tx, status) = watch::channel(CampaignStatus {
        campaign: campaign.to_string(),
        total_runs,
        completed: 0,
        skipped: 0,
        phase: Phase::Starting,
        eta_s: 0.0,
        pause_requested: false,
        stop_requested: StopRequest::None,
    });
    let (events, _) = broadcast::channel(EVENT_CAPACITY);
    (
        CampaignControl {
            requests: requests_tx.clone(),
            status,
            events: events.clone(),
        },
        ControlLink {
            requests,
            requests_tx,
            status: status_tx,
            events,
        },
    )
}

impl CampaignControl {
    /// Events from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<CampaignEvent> {
        self.events.subscribe()
    }

    /// The latest status.
    pub fn status(&self) -> CampaignStatus {
        self.status.borrow().clone()
    }

    /// A receiver of status snapshots.
    pub fn watch_status(&self) -> watch::Receiver<CampaignStatus> {
        self.status.clone()
    }

    /// Confirms that `variant` is fitted; only while the runner waits for exactly that.
    pub fn confirm(&self, variant: &str) -> Result<(), ControlError> {
        let mut result = Ok(());
        self.requests.send_if_modified(|r| {
            if r.awaiting.as_deref() == Some(variant) {
                r.confirmed = Some(variant.to_string());
                true
            } else {
                result = Err(ControlError::NotAwaiting {
                    variant: variant.to_string(),
                    awaiting: r.awaiting.clone(),
                });
                false
            }
        });
        result
    }

    /// Pause at the end of the current run (or now, between runs).
    pub fn pause(&self) {
        self.requests
            .send_if_modified(|r| !std::mem::replace(&mut r.pause, true));
    }

    /// Lift a pause: the campaign goes on.
    pub fn resume(&self) {
        self.requests
            .send_if_modified(|r| std::mem::replace(&mut r.pause, false));
    }

    /// Finish the current run, then stop.
    pub fn stop(&self) {
        self.requests.send_if_modified(|r| {
            let change = r.stop == StopRequest::None;
            if change {
                r.stop = StopRequest::AfterRun;
            }
            change
        });
    }

    /// Stop the current run safely now, then stop the campaign.
    pub fn abort(&self) {
        self.requests.send_if_modified(|r| {
            std::mem::replace(&mut r.stop, StopRequest::Now) != StopRequest::Now
        });
    }

    /// Ctrl-C: the first asks to stop after the run, the next to stop now. Returns the request
    /// now in effect.
    pub fn interrupt(&self) -> StopRequest {
        let mut now = StopRequest::None;
        self.requests.send_modify(|r| {
            r.stop = match r.stop {
                StopRequest::None => StopRequest::AfterRun,
                StopRequest::AfterRun | StopRequest::Now => StopRequest::Now,
            };
            now = r.stop;
        });
        now
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_phase_is_named_as_its_json_tag() {
        let phases = [
            Phase::Starting,
            Phase::AwaitingConfirmation {
                variant: "v".into(),
                suspension: "s".into(),
            },
            Phase::Resting {
                remaining_s: 1.0,
                rest_s: 2.0,
                oil_c: Some(50.0),
                until_oil_c: Some(45.0),
            },
            Phase::Running {
                run: "r".into(),
                attempt: 1,
                index: 0,
                state: Default::default(),
            },
            Phase::Paused,
            Phase::Finished {
                outcome: "done".into(),
            },
        ];
        for phase in phases {
            assert_eq!(serde_json::to_value(&phase).unwrap()["phase"], phase.name());
        }
    }

    #[test]
    fn confirm_only_what_is_awaited() {
        let (control, link) = channel("c", 4);
        assert!(matches!(
            control.confirm("original"),
            Err(ControlError::NotAwaiting { awaiting: None, .. })
        ));
        link.requests_tx
            .send_modify(|r| r.awaiting = Some("original".into()));
        assert!(control.confirm("optimized").is_err());
        control.confirm("original").unwrap();
        assert_eq!(
            link.requests.borrow().confirmed.as_deref(),
            Some("original")
        );
    }

    #[test]
    fn ctrl_c_twice_escalates() {
        let (control, link) = channel("c", 4);
        assert_eq!(control.interrupt(), StopRequest::AfterRun);
        assert_eq!(control.interrupt(), StopRequest::Now);
        assert_eq!(control.interrupt(), StopRequest::Now);
        // A later plain stop does not soften an abort.
        control.stop();
        assert_eq!(link.requests.borrow().stop, StopRequest::Now);
    }

    #[test]
    fn pause_and_resume() {
        let (control, link) = channel("c", 4);
        control.pause();
        assert!(link.requests.borrow().pause);
        control.resume();
        assert!(!link.requests.borrow().pause);
    }
}
