//! The backend `rigd serve` uses until the campaign runner is wired in (see `service::backend`):
//! it answers status and refuses to start or resume campaigns with a message that says why. It
//! runs nothing and fakes nothing; it lets the daemon's own contract (socket, READY, watchdog,
//! SIGTERM) be exercised on a real system in the meantime.

use std::path::Path;

use super::api::Interrupted;
use super::backend::{Backend, CampaignHandle, EventSink, StartError};

/// Refuses every campaign; see the module docs.
#[derive(Debug, Clone)]
pub struct Unwired {
    pub bench: String,
}

const WHY: &str = "this build of rigd has no campaign runner wired into the daemon yet \
                   (rigd::campaign has not landed); use `rigd campaign run` without a daemon";

impl Backend for Unwired {
    fn bench(&self) -> String {
        self.bench.clone()
    }

    fn start(
        &self,
        _plan: &str,
        _source: &str,
        _events: EventSink,
    ) -> Result<Box<dyn CampaignHandle>, StartError> {
        Err(StartError::Refused(WHY.into()))
    }

    fn resume(
        &self,
        _dir: &Path,
        _events: EventSink,
    ) -> Result<Box<dyn CampaignHandle>, StartError> {
        Err(StartError::Refused(WHY.into()))
    }

    fn find_interrupted(&self) -> Result<Option<Interrupted>, String> {
        Ok(None)
    }
}
