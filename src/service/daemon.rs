//! The daemon's state and what each control request does to it: one campaign at a time, the
//! unfinished campaign found at start (offered for resume, never started over), the event
//! broadcast. Transport-free: the routes in [`super::routes`] call these methods and render
//! their `Result`s.
//!
//! Nothing that reads a file runs on the async runtime or under the state lock: a start, resume
//! or abandon first takes the campaign slot (a `Reservation`, under the lock for an instant:
//! a second one is a 409), then loads and checks on a blocking thread
//! ([`tokio::task::spawn_blocking`]), and takes the lock again only to register the campaign it
//! started. `GET /status` answers meanwhile; a plan naming a FIFO or `/dev/zero` is a 422 at once
//! (`rig_core::input_file`). A stop of the daemon waits for a reservation to end, then stops
//! whatever it started.

use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};
use std::time::Instant;

use tokio::sync::{Semaphore, broadcast, watch};

use super::api::{
    Accepted, ApiError, ApiEvent, CampaignEnded, CampaignInfo, ConnectionCount, Connections,
    DaemonInfo, Interrupted, ResumeAnswer, Started, Status,
};
use super::backend::{Backend, CampaignHandle, StartError};
use super::peer::Peer;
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
    state: Mutex<State>,
    /// `true` while a [`Reservation`] is held: a stop waits for it to end.
    reserved: watch::Sender<bool>,
    /// Set when the daemon stops, so long-lived responses (event streams) end.
    closing: watch::Sender<bool>,
    /// Each listener's connection slots, once serving ([`Daemon::count_connections`]).
    connections: OnceLock<Vec<(&'static str, ConnectionSlots)>>,
}

/// What the state lock guards: quick to read and change, never held across file I/O.
#[derive(Default)]
struct State {
    /// The campaign this process runs or last ran.
    current: Option<Arc<dyn CampaignHandle>>,
    /// What holds the campaign slot (`a start`, `a resume`, `an abandon`), while one does.
    reserved_by: Option<&'static str>,
    /// The daemon is stopping: nothing new is taken up.
    stopping: bool,
}

/// A listener's connection slots: its cap, and the semaphore whose permits are its free slots.
#[derive(Debug, Clone)]
pub struct ConnectionSlots {
    /// The semaphore the listener takes a permit of per connection.
    pub free: Arc<Semaphore>,
    /// Its cap.
    pub max: usize,
}

/// The campaign slot, taken for one start, resume or abandon; given back when dropped, however the
/// work ends (an error, a panic on the blocking thread).
struct Reservation {
    daemon: Daemon,
}

impl Drop for Reservation {
    fn drop(&mut self) {
        self.daemon.state().reserved_by = None;
        self.daemon.inner.reserved.send_replace(false);
    }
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
                state: Mutex::new(State::default()),
                reserved: watch::channel(false).0,
                closing: watch::channel(false).0,
                connections: OnceLock::new(),
            }),
        }
    }

    /// Counts the connections of each listener (`unix`, `tcp`) in the status from now on.
    pub fn count_connections(&self, listeners: Vec<(&'static str, ConnectionSlots)>) {
        let _ = self.inner.connections.set(listeners);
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

    fn state(&self) -> MutexGuard<'_, State> {
        // A handler that panicked while holding the lock left nothing half-done (the lock only
        // guards field swaps), so a poisoned lock is taken over.
        self.inner.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The current campaign, if its runner is still going.
    pub fn active(&self) -> Option<Arc<dyn CampaignHandle>> {
        active_in(&self.state())
    }

    /// Takes the campaign slot for `what` (`a start`): refused while a campaign runs (409, saying
    /// `running(its id)`), while another request holds the slot (409), or while the daemon stops
    /// (503).
    fn reserve(
        &self,
        what: &'static str,
        running: impl FnOnce(&str) -> String,
    ) -> Result<Reservation, ApiError> {
        let mut state = self.state();
        if state.stopping {
            return Err(ApiError::Unavailable(
                "the daemon is stopping: it takes no new campaign".into(),
            ));
        }
        if let Some(by) = state.reserved_by {
            return Err(ApiError::Conflict(format!(
                "{by} of a campaign is under way; ask again once it has answered"
            )));
        }
        if let Some(h) = active_in(&state) {
            return Err(ApiError::Conflict(running(&h.id())));
        }
        state.reserved_by = Some(what);
        self.inner.reserved.send_replace(true);
        Ok(Reservation {
            daemon: self.clone(),
        })
    }

    fn active_or_conflict(&self) -> Result<Arc<dyn CampaignHandle>, ApiError> {
        self.active()
            .ok_or_else(|| ApiError::Conflict("no campaign is running".into()))
    }

    /// The `GET /status` answer: the daemon, its current (or last) campaign, and the unfinished
    /// campaign offered for resume while none is active.
    /// Reads the state directory: call it off the async runtime.
    pub fn status(&self) -> Status {
        let current = self.state().current.clone();
        let campaign = current.map(|h| {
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
                connections: self.connections(),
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

    /// The open connections of each listener, once serving.
    fn connections(&self) -> Connections {
        let count = |name: &str| {
            let listeners = self.inner.connections.get()?;
            let (_, slots) = listeners.iter().find(|(n, _)| *n == name)?;
            Some(ConnectionCount {
                open: slots.max.saturating_sub(slots.free.available_permits()),
                max: slots.max,
            })
        };
        Connections {
            unix: count("unix"),
            tcp: count("tcp"),
        }
    }

    /// `POST /campaigns`: `peer` posted `plan_toml` (named `source`).
    pub async fn start(
        &self,
        plan_toml: String,
        source: String,
        peer: Peer,
    ) -> Result<Started, ApiError> {
        let slot = self.reserve("a start", |id| {
            format!("campaign {id} is running; abort it or wait for it to end")
        })?;
        let daemon = self.clone();
        off_the_runtime(move || {
            if let Some(i) = daemon.find_interrupted().filter(|i| i.resumable) {
                return Err(ApiError::Conflict(format!(
                    "campaign {} in {} is unfinished ({} of {} runs done): resume it with \
                     POST /campaigns/current/resume (`rigd resume`) before starting another",
                    i.id,
                    i.dir.display(),
                    i.completed_runs,
                    i.total_runs
                )));
            }
            let handle = daemon.inner.backend.start(
                &plan_toml,
                &source,
                &peer,
                daemon.inner.events.clone(),
            )?;
            let started = daemon.take_up(slot, handle, false);
            tracing::info!(campaign = %started.id, dir = %started.dir.display(), "campaign started");
            Ok(started)
        })
        .await
    }

    /// `POST /campaigns/current/resume`: undoes a pause of the running campaign, or takes the
    /// unfinished campaign on disk up again.
    pub async fn resume(&self) -> Result<ResumeAnswer, ApiError> {
        if let Some(h) = self.active() {
            h.resume();
            return Ok(ResumeAnswer::Unpaused(Accepted::new(format!(
                "campaign {}: resumed (no pause is pending any more)",
                h.id()
            ))));
        }
        // Running is answered above; one that started since is the same answer.
        let slot = self.reserve("a resume", |id| {
            format!("campaign {id} is running; abort it or wait for it to end")
        })?;
        let daemon = self.clone();
        off_the_runtime(move || {
            let Some(found) = daemon.find_interrupted() else {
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
            let handle = daemon
                .inner
                .backend
                .resume(&found.dir, daemon.inner.events.clone())?;
            let started = daemon.take_up(slot, handle, true);
            tracing::info!(campaign = %started.id, "campaign resumed from its journal");
            Ok(ResumeAnswer::Resumed(started))
        })
        .await
    }

    /// Makes a campaign just started or resumed the current one and tells the subscribers, now
    /// and when it ends.
    /// and when it ends; gives the slot back. A stop that came meanwhile has waited for this: it
    /// stops the campaign now.
    fn take_up(
        &self,
        slot: Reservation,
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
        self.state().current = Some(handle);
        drop(slot);
        started
    }

    fn announce_start(&self, handle: &Arc<dyn CampaignHandle>, started: &Started) {
        let _ = self
            .inner
            .events
            .send(ApiEvent::CampaignStarted(started.clone()));
        // Tell subscribers when it ends, whoever asked it to. (Called on a blocking thread of the
        // runtime, which has the runtime's context.)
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
    pub async fn abandon(&self) -> Result<Accepted, ApiError> {
        // The slot is held throughout, so that a resume cannot take the campaign up meanwhile.
        let slot = self.reserve("an abandon", |_| {
            "a campaign is running: abort it first, then abandon it".into()
        })?;
        let daemon = self.clone();
        off_the_runtime(move || {
            let _slot = slot;
            let Some(found) = daemon.find_interrupted() else {
                return Err(ApiError::Conflict(
                    "no unfinished campaign to abandon".into(),
                ));
            };
            daemon.inner.backend.abandon(&found.dir)?;
            tracing::info!(campaign = %found.id, "campaign abandoned over the API");
            Ok(Accepted::new(format!(
                "campaign {}: abandoned, no longer offered for resume; its folder {} stays as it \
                 is (`rigd campaign resume` on it can still continue it)",
                found.id,
                found.dir.display()
            )))
        })
        .await
    }

    /// The daemon is stopping (SIGTERM): take no new campaign, wait for a start or resume under
    /// way to answer, then abort the current campaign and wait until its runner has stopped the
    /// run safely and finished its journal.
    pub async fn shut_down(&self) {
        self.state().stopping = true;
        let mut reserved = self.inner.reserved.subscribe();
        let _ = reserved.wait_for(|r| !*r).await;
        let Some(h) = self.active() else { return };
        tracing::info!(campaign = %h.id(), "stopping: safe stop of the current run");
        h.abort();
        let mut outcome = h.outcome();
        let _ = outcome.wait_for(Option::is_some).await;
        tracing::info!(campaign = %h.id(), "stopped; journal finished");
    }

    /// One line for systemd's `STATUS=`; reads the state directory: call it off the runtime.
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

/// The current campaign in `state`, if its runner is still going.
fn active_in(state: &State) -> Option<Arc<dyn CampaignHandle>> {
    state
        .current
        .as_ref()
        .filter(|h| h.outcome().borrow().is_none())
        .cloned()
}

/// Runs `work` on a blocking thread and answers with its result; a panic there is a 500.
pub async fn off_the_runtime<T: Send + 'static>(
    work: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(work).await.unwrap_or_else(|e| {
        Err(ApiError::Internal(format!(
            "the request's worker failed: {e}"
        )))
    })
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
                oil_c: None,
                until_oil_c: None,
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
