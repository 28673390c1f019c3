//! The daemon's state and what each control request does to it: one campaign at a time, the
//! unfinished campaign found at start (offered for resume, never started over), the event
//! broadcast. Transport-free: the routes in [`super::routes`] call these methods and render
//! their `Result`s.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use tokio::sync::{broadcast, watch};

use super::api::{
    Accepted, ApiError, ApiEvent, CampaignEnded, CampaignInfo, DaemonInfo, Interrupted,
    ResumeAnswer, Started, Status,
};
use super::backend::{Backend, CampaignHandle, StartError};
use crate::campaign::CampaignStatus;

/// Events kept for a slow SSE subscriber before it starts losing the oldest.
const EVENT_CAPACITY: usize = 4096;

/// Shared by every connection; cheap to clone.
#[derive(Clone)]
pub struct Daemon {
    inner: Arc<Inner>,
}

struct Inner {
    backend: Box<dyn Backend>,
    state_dir: PathBuf,
    started_at: Instant,
    events: broadcast::Sender<ApiEvent>,
    current: Mutex<Option<Arc<dyn CampaignHandle>>>,
    /// Set when the daemon stops, so long-lived responses (event streams) end.
    closing: watch::Sender<bool>,
}

impl From<StartError> for ApiError {
    fn from(e: StartError) -> Self {
        match e {
            StartError::Invalid(m) => ApiError::Unprocessable(m),
            StartError::Refused(m) => ApiError::Conflict(m),
            StartError::Failed(m) => ApiError::Internal(m),
        }
    }
}

impl Daemon {
    /// A daemon over `backend`, its campaigns under `state_dir`; no campaign yet.
    pub fn new(backend: Box<dyn Backend>, state_dir: PathBuf) -> Self {
        let (events, _) = broadcast::channel(EVENT_CAPACITY);
        Self {
            inner: Arc::new(Inner {
                backend,
                state_dir,
                started_at: Instant::now(),
                events,
                current: Mutex::new(None),
                closing: watch::channel(false).0,
            }),
        }
    }

    /// Events from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<ApiEvent> {
        self.inner.events.subscribe()
    }

    /// Becomes `true` when the daemon stops.
    pub fn closing(&self) -> watch::Receiver<bool> {
        self.inner.closing.subscribe()
    }

    /// Ends the event streams (the HTTP server then drains).
    pub fn close(&self) {
        self.inner.closing.send_replace(true);
    }

    fn current(&self) -> MutexGuard<'_, Option<Arc<dyn CampaignHandle>>> {
        // A handler that panicked while holding the lock left nothing half-done (the lock only
        // guards an Option swap), so a poisoned lock is taken over.
        self.inner.current.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The current campaign, if its runner is still going.
    pub fn active(&self) -> Option<Arc<dyn CampaignHandle>> {
        self.current()
            .as_ref()
            .filter(|h| h.outcome().borrow().is_none())
            .cloned()
    }

    fn active_or_conflict(&self) -> Result<Arc<dyn CampaignHandle>, ApiError> {
        self.active()
            .ok_or_else(|| ApiError::Conflict("no campaign is running".into()))
    }

    /// The `GET /status` answer: the daemon, its current (or last) campaign, and the unfinished
    /// campaign offered for resume while none is active.
    pub fn status(&self) -> Status {
        let campaign = self.current().as_ref().map(|h| {
            let outcome = h.outcome().borrow().clone();
            CampaignInfo {
                id: h.id(),
                dir: h.dir(),
                active: outcome.is_none(),
                status: h.status(),
                outcome,
            }
        });
        let interrupted = if campaign.as_ref().is_some_and(|c| c.active) {
            None
        } else {
            self.find_interrupted()
        };
        Status {
            daemon: DaemonInfo {
                version: env!("CARGO_PKG_VERSION").to_string(),
                pid: std::process::id(),
                bench: self.inner.backend.bench(),
                state_dir: self.inner.state_dir.clone(),
                uptime_s: self.inner.started_at.elapsed().as_secs_f64(),
            },
            campaign,
            interrupted,
        }
    }

    fn find_interrupted(&self) -> Option<Interrupted> {
        match self.inner.backend.find_interrupted() {
            Ok(found) => found,
            Err(e) => {
                tracing::warn!("looking for an unfinished campaign: {e}");
                None
            }
        }
    }

    /// `POST /campaigns`.
    pub fn start(&self, plan_toml: &str, source: &str) -> Result<Started, ApiError> {
        let mut current = self.current();
        if let Some(h) = current.as_ref().filter(|h| h.outcome().borrow().is_none()) {
            return Err(ApiError::Conflict(format!(
                "campaign {} is running; abort it or wait for it to end",
                h.id()
            )));
        }
        if let Some(i) = self.find_interrupted().filter(|i| i.resumable) {
            return Err(ApiError::Conflict(format!(
                "campaign {} in {} is unfinished ({} of {} runs done): resume it with \
                 POST /campaigns/current/resume (`rigd resume`) before starting another",
                i.id,
                i.dir.display(),
                i.completed_runs,
                i.total_runs
            )));
        }
        let handle = self
            .inner
            .backend
            .start(plan_toml, source, self.inner.events.clone())?;
        let started = self.take_up(&mut current, handle, false);
        tracing::info!(campaign = %started.id, dir = %started.dir.display(), "campaign started");
        Ok(started)
    }

    /// `POST /campaigns/current/resume`: undoes a pause of the running campaign, or takes the
    /// unfinished campaign on disk up again.
    pub fn resume(&self) -> Result<ResumeAnswer, ApiError> {
        let mut current = self.current();
        if let Some(h) = current.as_ref().filter(|h| h.outcome().borrow().is_none()) {
            h.resume();
            return Ok(ResumeAnswer::Unpaused(Accepted::new(format!(
                "campaign {}: resumed (no pause is pending any more)",
                h.id()
            ))));
        }
        let Some(found) = self.find_interrupted() else {
            return Err(ApiError::Conflict(
                "no campaign is paused or unfinished".into(),
            ));
        };
        if !found.resumable {
            // The detail says "cannot be resumed: <why>" itself.
            return Err(ApiError::Conflict(format!(
                "campaign {}: {}",
                found.id, found.detail
            )));
        }
        let handle = self
            .inner
            .backend
            .resume(&found.dir, self.inner.events.clone())?;
        let started = self.take_up(&mut current, handle, true);
        tracing::info!(campaign = %started.id, "campaign resumed from its journal");
        Ok(ResumeAnswer::Resumed(started))
    }

    /// Makes a campaign just started or resumed the current one and tells the subscribers, now
    /// and when it ends.
    fn take_up(
        &self,
        current: &mut Option<Arc<dyn CampaignHandle>>,
        handle: Box<dyn CampaignHandle>,
        resumed: bool,
    ) -> Started {
        let handle: Arc<dyn CampaignHandle> = handle.into();
        let started = Started {
            id: handle.id(),
            dir: handle.dir(),
            resumed,
        };
        self.announce_start(&handle, &started);
        *current = Some(handle);
        started
    }

    fn announce_start(&self, handle: &Arc<dyn CampaignHandle>, started: &Started) {
        let _ = self
            .inner
            .events
            .send(ApiEvent::CampaignStarted(started.clone()));
        // Tell subscribers when it ends, whoever asked it to.
        let mut outcome = handle.outcome();
        let events = self.inner.events.clone();
        let id = started.id.clone();
        tokio::spawn(async move {
            let ended = outcome.wait_for(Option::is_some).await.map(|o| o.clone());
            let outcome = ended.ok().flatten();
            tracing::info!(campaign = %id, ?outcome, "campaign ended");
            let _ = events.send(ApiEvent::CampaignEnded(CampaignEnded { id, outcome }));
        });
    }

    /// `POST /campaigns/current/confirm`.
    pub fn confirm(&self, variant: Option<&str>) -> Result<Accepted, ApiError> {
        let h = self.active_or_conflict()?;
        let confirmed = h.confirm(variant).map_err(ApiError::Conflict)?;
        tracing::info!(campaign = %h.id(), variant = %confirmed, "variant confirmed over the API");
        Ok(Accepted::new(format!("variant {confirmed} confirmed")))
    }

    /// `POST /campaigns/current/pause`.
    pub fn pause(&self) -> Result<Accepted, ApiError> {
        self.steer(
            "pause",
            |h| h.pause(),
            |id| format!("campaign {id}: pauses at the end of the current run"),
        )
    }

    /// `POST /campaigns/current/abort`.
    pub fn abort(&self) -> Result<Accepted, ApiError> {
        self.steer("abort", |h| h.abort(), |id| {
            format!(
                "campaign {id}: stopping the current run safely now; the campaign stays resumable"
            )
        })
    }

    /// Asks the running campaign for `what` (`act`); the answer says `message(id)`.
    fn steer(
        &self,
        what: &str,
        act: impl FnOnce(&dyn CampaignHandle),
        message: impl FnOnce(&str) -> String,
    ) -> Result<Accepted, ApiError> {
        let h = self.active_or_conflict()?;
        act(h.as_ref());
        let id = h.id();
        tracing::info!(campaign = %id, "{what} requested over the API");
        Ok(Accepted::new(message(&id)))
    }

    /// `POST /campaigns/interrupted/abandon`: the unfinished campaign on disk is offered for resume
    /// no more, and no longer holds new campaigns back. Its journal says so; nothing is deleted.
    pub fn abandon(&self) -> Result<Accepted, ApiError> {
        // Held throughout, so that a resume cannot take the campaign up meanwhile.
        let current = self.current();
        if current
            .as_ref()
            .is_some_and(|h| h.outcome().borrow().is_none())
        {
            return Err(ApiError::Conflict(
                "a campaign is running: abort it first, then abandon it".into(),
            ));
        }
        let Some(found) = self.find_interrupted() else {
            return Err(ApiError::Conflict(
                "no unfinished campaign to abandon".into(),
            ));
        };
        self.inner.backend.abandon(&found.dir)?;
        drop(current);
        tracing::info!(campaign = %found.id, "campaign abandoned over the API");
        Ok(Accepted::new(format!(
            "campaign {}: abandoned, no longer offered for resume; its folder {} stays as it \
                 is (`rigd campaign resume` on it can still continue it)",
            found.id,
            found.dir.display()
        )))
    }

    /// The daemon is stopping (SIGTERM): abort the current campaign and wait until its runner
    /// has stopped the run safely and finished its journal.
    pub async fn shut_down(&self) {
        let Some(h) = self.active() else { return };
        tracing::info!(campaign = %h.id(), "stopping: safe stop of the current run");
        h.abort();
        let mut outcome = h.outcome();
        let _ = outcome.wait_for(Option::is_some).await;
        tracing::info!(campaign = %h.id(), "stopped; journal finished");
    }

    /// One line for systemd's `STATUS=`.
    pub fn status_line(&self) -> String {
        match self.active() {
            Some(h) => status_line_of(&h.id(), &h.status()),
            None => match self.find_interrupted() {
                Some(i) if i.resumable => format!(
                    "idle; campaign {} unfinished ({}/{} runs), resumable",
                    i.id, i.completed_runs, i.total_runs
                ),
                _ => "idle".to_string(),
            },
        }
    }
}

/// `running campaign X: n/N runs done, <phase>` from the campaign's status.
pub fn status_line_of(id: &str, status: &CampaignStatus) -> String {
    format!(
        "running campaign {id}: {}/{} runs done, {}",
        status.completed,
        status.total_runs,
        status.phase.name()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::{Phase, StopRequest};

    #[test]
    fn status_line_reads_the_campaign_status() {
        let s = CampaignStatus {
            campaign: "c".into(),
            total_runs: 8,
            completed: 3,
            skipped: 0,
            phase: Phase::Resting {
                remaining_s: 1.0,
                rest_s: 2.0,
            },
            eta_s: 0.0,
            pause_requested: false,
            stop_requested: StopRequest::None,
        };
        assert_eq!(
            status_line_of("c1", &s),
            "running campaign c1: 3/8 runs done, resting"
        );
    }
}
