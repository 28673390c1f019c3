//! What the daemon asks of whatever runs campaigns: start one from a plan's text, resume an
//! unfinished one from its folder, find unfinished ones on disk, and a handle on the one
//! running. The control API is written against these traits only; [`super::campaigns`] adapts
//! `rigd::campaign` to them, and the API tests drive the server with a scripted one.

use std::path::{Path, PathBuf};

use tokio::sync::{broadcast, watch};

use super::api::{ApiEvent, CampaignOutcome, Interrupted};
use super::peer::Peer;
use crate::campaign::CampaignStatus;

/// Where a campaign's observers get its events; the daemon's one broadcast, shared by every
/// campaign this process runs, so an SSE subscriber stays subscribed across campaigns.
pub type EventSink = broadcast::Sender<ApiEvent>;

/// Why a campaign could not be started or resumed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StartError {
    /// The plan (or the folder to resume) is wrong: answered 422, with the loader's message
    /// (file:line:column: field: problem).
    #[error("{0}")]
    Invalid(String),
    /// Not possible in this daemon's state or set-up (for instance no bench for runs): 409.
    #[error("{0}")]
    Refused(String),
    /// The daemon failed (file system, thread): 500.
    #[error("{0}")]
    Failed(String),
}

/// A running (or finished) campaign.
pub trait CampaignHandle: Send + Sync {
    /// The campaign folder's name, unique under the state directory.
    fn id(&self) -> String;
    /// The campaign folder.
    fn dir(&self) -> PathBuf;
    /// The campaign's latest status snapshot.
    fn status(&self) -> CampaignStatus;
    /// Confirms the variant awaited (`None`: whichever it is); returns the variant confirmed, or
    /// says why not.
    fn confirm(&self, variant: Option<&str>) -> Result<String, String>;
    /// Pause at the end of the current run.
    fn pause(&self);
    /// Undo a pause.
    fn resume(&self);
    /// Stop the current run safely now, then stop the campaign (its journal stays resumable).
    fn abort(&self);
    /// `None` while the campaign goes on; its outcome once it has ended.
    fn outcome(&self) -> watch::Receiver<Option<CampaignOutcome>>;
}

/// Runs campaigns for the daemon.
pub trait Backend: Send + Sync + 'static {
    /// `simulated` or the CAN interface, for the status.
    fn bench(&self) -> String;
    /// Validates the plan (`plan_toml`, named `source` in messages) and starts it; `peer`, who
    /// posted it, decides how much an error may say of the files the plan names. Called off the
    /// async runtime, without the daemon's lock: it may read files and take its time.
    fn start(
        &self,
        plan_toml: &str,
        source: &str,
        peer: &Peer,
        events: EventSink,
    ) -> Result<Box<dyn CampaignHandle>, StartError>;
    /// Continues the unfinished campaign in `dir` (off the runtime, without the lock, as `start`).
    fn resume(&self, dir: &Path, events: EventSink) -> Result<Box<dyn CampaignHandle>, StartError>;
    /// The most recent unfinished campaign in the state directory, if any (reads files: called
    /// off the async runtime).
    fn find_interrupted(&self) -> Result<Option<Interrupted>, String>;
    /// Journals that the operator abandons the unfinished campaign in `dir`: it is offered for
    /// resume no more (its folder stays as it is).
    fn abandon(&self, dir: &Path) -> Result<(), StartError>;
}
