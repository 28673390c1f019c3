//! The control API's wire types: request bodies (strict: unknown fields are refused), responses,
//! the server-sent events, and [`ApiError`], the one error type every handler returns, which
//! renders as `{"error": "..."}` with its HTTP status. Documented in `docs/api.md`.

use std::path::PathBuf;

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};

/// Largest request body the daemon reads, bytes. A campaign plan is a few kB; this leaves room
/// for comments and many variants while keeping a hostile client from making the daemon buffer
/// megabytes.
pub const MAX_BODY_BYTES: usize = 256 * 1024;

/// `POST /campaigns` with `Content-Type: application/json`. (With `application/toml` or
/// `text/plain` the body is the plan itself.)
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StartRequest {
    /// The plan file's text (TOML).
    pub plan: String,
    /// What the client calls the plan (its path), for messages and the journal; optional.
    #[serde(default)]
    pub source: Option<String>,
}

/// `POST /campaigns/current/confirm` body (optional: without it the variant the campaign waits
/// for is confirmed).
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ConfirmRequest {
    /// The variant the technician has fitted; refused unless it is the one awaited.
    #[serde(default)]
    pub variant: Option<String>,
}

/// The answer to `POST /campaigns` and `POST /campaigns/current/resume` when a campaign starts.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Started {
    pub id: String,
    pub dir: PathBuf,
    /// `true` when an interrupted campaign was taken up again.
    pub resumed: bool,
}

/// The answer to the other control requests.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Accepted {
    pub ok: bool,
    pub message: String,
}

/// `GET /status`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Status {
    pub daemon: DaemonInfo,
    /// The campaign this daemon process runs or last ran, if any.
    pub campaign: Option<CampaignInfo>,
    /// A campaign found unfinished in the state directory (killed, crashed or stopped) that
    /// `POST /campaigns/current/resume` would continue; `None` while a campaign is active.
    pub interrupted: Option<Interrupted>,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct DaemonInfo {
    pub version: String,
    pub pid: u32,
    /// `simulated` or the CAN interface.
    pub bench: String,
    pub state_dir: PathBuf,
    pub uptime_s: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct CampaignInfo {
    pub id: String,
    pub dir: PathBuf,
    /// Whether its runner is still going (running, resting, paused or waiting for a confirmation).
    pub active: bool,
    /// The campaign runner's own status snapshot (see docs/api.md).
    pub status: serde_json::Value,
    /// How it ended, once it has.
    pub outcome: Option<serde_json::Value>,
}

/// An unfinished campaign found on disk.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Interrupted {
    pub id: String,
    pub dir: PathBuf,
    /// Whether it can be resumed as it is (its plan and inputs unchanged, its journal readable).
    pub resumable: bool,
    pub completed_runs: u32,
    pub total_runs: u32,
    /// What a resume would do, or why it cannot.
    pub detail: String,
}

/// One server-sent event: `event: <kind>` and `data: <data as JSON>`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ApiEvent {
    pub kind: &'static str,
    pub data: serde_json::Value,
}

/// Event kinds on `GET /events`.
pub mod event_kind {
    /// A journal line of the current campaign (run started/finished, trips, rests, operator
    /// actions), as the campaign wrote it.
    pub const JOURNAL: &str = "journal";
    /// A campaign status snapshot (phase, runs done, rest countdown, time left).
    pub const STATUS: &str = "status";
    /// The daemon took a campaign up (started or resumed).
    pub const CAMPAIGN_STARTED: &str = "campaign_started";
    /// The current campaign's runner ended, with its outcome.
    pub const CAMPAIGN_ENDED: &str = "campaign_ended";
    /// The subscriber was too slow and missed this many events.
    pub const LAGGED: &str = "lagged";
}

/// Every way a request can fail; the variant decides the HTTP status.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ApiError {
    /// Malformed request: bad JSON, unknown field, wrong type.
    #[error("{0}")]
    BadRequest(String),
    #[error("missing or wrong bearer token")]
    Unauthorized,
    #[error("no such resource: {0}")]
    NotFound(String),
    #[error("{0}")]
    MethodNotAllowed(String),
    /// The request does not fit the daemon's state (a campaign already running, nothing to
    /// confirm).
    #[error("{0}")]
    Conflict(String),
    #[error("request body larger than the {limit} byte limit")]
    TooLarge { limit: usize },
    #[error("{0}")]
    UnsupportedMediaType(String),
    /// Well-formed, but its content is wrong: a plan with errors (file:line:col in the message).
    #[error("{0}")]
    Unprocessable(String),
    /// The daemon failed (file system, a thread that could not start).
    #[error("{0}")]
    Internal(String),
}

impl ApiError {
    pub fn status_code(&self) -> StatusCode {
        match self {
            ApiError::BadRequest(_) => StatusCode::BAD_REQUEST,
            ApiError::Unauthorized => StatusCode::UNAUTHORIZED,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::MethodNotAllowed(_) => StatusCode::METHOD_NOT_ALLOWED,
            ApiError::Conflict(_) => StatusCode::CONFLICT,
            ApiError::TooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::UnsupportedMediaType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ApiError::Unprocessable(_) => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }
}

/// The body of every error answer.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
pub struct ErrorBody {
    pub error: String,
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut response = (
            self.status_code(),
            Json(ErrorBody {
                error: self.to_string(),
            }),
        )
            .into_response();
        if self == ApiError::Unauthorized {
            response.headers_mut().insert(
                axum::http::header::WWW_AUTHENTICATE,
                axum::http::HeaderValue::from_static("Bearer"),
            );
        }
        response
    }
}
