//! The control API's wire types, shared by the server ([`super::routes`], [`super::daemon`]) and
//! the client ([`super::client`], `rigd start|status|watch|...`): request bodies (strict: unknown
//! fields are refused), responses, the campaign's status and outcome, the server-sent events
//! ([`ApiEvent`]), and [`ApiError`], the one error type every handler returns, which renders as
//! `{"error": "..."}` with its HTTP status. Both sides serialize and parse these types, so a
//! renamed field is a compile error, not a key the other side silently misses. Documented in
//! `docs/api.md`.

use std::path::PathBuf;

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};

use crate::campaign::{CampaignStatus, FailureKind};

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
    /// The campaign's id: its folder's name (`<name>-<UTC time>`).
    pub id: String,
    /// The campaign folder.
    pub dir: PathBuf,
    /// `true` when an interrupted campaign was taken up again.
    pub resumed: bool,
}

/// The answer to `POST /campaigns/current/resume`: `200` with [`Accepted`] when it undid a pause
/// of the running campaign, `201` with [`Started`] when it took an unfinished campaign up again.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum ResumeAnswer {
    /// `201`: an unfinished campaign was taken up again.
    Resumed(Started),
    /// `200`: the running campaign's pause was undone.
    Unpaused(Accepted),
}

/// The answer to the other control requests.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Accepted {
    /// Always `true`: a refused request is an [`ApiError`].
    pub ok: bool,
    /// What was done, for the operator.
    pub message: String,
}

impl Accepted {
    /// `{"ok": true, "message": message}`.
    pub fn new(message: String) -> Self {
        Self { ok: true, message }
    }
}

/// `GET /status`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Status {
    /// The daemon process itself.
    pub daemon: DaemonInfo,
    /// The campaign this daemon process runs or last ran, if any.
    pub campaign: Option<CampaignInfo>,
    /// A campaign found unfinished in the state directory (killed, crashed or stopped) that
    /// `POST /campaigns/current/resume` would continue; `None` while a campaign is active.
    pub interrupted: Option<Interrupted>,
}

/// The daemon process, in `GET /status`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct DaemonInfo {
    /// rigd's package version.
    pub version: String,
    /// The daemon's process id.
    pub pid: u32,
    /// `simulated` or the CAN interface.
    pub bench: String,
    /// The state directory (`--state-dir`): campaigns live in its `campaigns/`.
    pub state_dir: PathBuf,
    /// Time since the daemon started, s.
    pub uptime_s: f64,
    /// The control connections open on each listener, and their caps.
    pub connections: Connections,
}

/// The control connections of each listener, in `GET /status` (`null` for a listener the daemon
/// does not have).
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize, Serialize)]
pub struct Connections {
    /// On the Unix socket (this request's own connection included).
    pub unix: Option<ConnectionCount>,
    /// On the TCP listener (`--listen`).
    pub tcp: Option<ConnectionCount>,
}

/// A listener's connections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub struct ConnectionCount {
    /// Accepted and not yet closed.
    pub open: usize,
    /// At most this many are accepted at once; more wait in the kernel's listen backlog.
    pub max: usize,
}

/// The campaign this daemon process runs or last ran, in `GET /status`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct CampaignInfo {
    /// The campaign's id: its folder's name.
    pub id: String,
    /// The campaign folder.
    pub dir: PathBuf,
    /// Whether its runner is still going (running, resting, paused or waiting for a confirmation).
    pub active: bool,
    /// The campaign's own status snapshot (see docs/api.md).
    pub status: CampaignStatus,
    /// How it ended, once it has.
    pub outcome: Option<CampaignOutcome>,
}

/// How a campaign the daemon ran ended: `campaign.outcome` in the status, and the
/// `campaign_ended` event. Tagged by `result` (docs/api.md's table).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "result", rename_all = "snake_case")]
pub enum CampaignOutcome {
    /// No run left to make; the report was written (or failed) after the last one.
    Completed {
        /// Runs completed, over the whole campaign.
        completed: u32,
        /// Runs skipped after failing, over the whole campaign.
        skipped: u32,
        /// The report written after the last run, or why it failed.
        report: ReportOutcome,
    },
    /// The operator stopped it; `immediate` if the current run was cut short (abort, SIGTERM)
    /// rather than finished.
    StoppedByOperator {
        /// The current run was cut short rather than finished.
        immediate: bool,
    },
    /// A run failed and the plan's `on_failure` (or the kind of failure) said stop.
    StoppedOnFailure {
        /// The run that failed, `<variant>/<excitation>/run-NN`.
        run: String,
        /// Why it failed, as journaled.
        reason: String,
        /// What kind of failure.
        kind: FailureKind,
    },
    /// The campaign folder itself failed (journal, file system), or the campaign's thread ended
    /// without an outcome.
    Error {
        /// What failed.
        error: String,
    },
}

/// The report written when a campaign completes: where it is, or why it failed (then
/// `rigd report <dir>` retries it).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum ReportOutcome {
    /// The report was written.
    Written {
        /// `report/report.html`.
        html: PathBuf,
        /// The report folder.
        dir: PathBuf,
    },
    /// The report failed; `rigd report <dir>` retries it.
    Failed {
        /// Why.
        error: String,
    },
}

/// An unfinished campaign found on disk.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct Interrupted {
    /// The campaign's id: its folder's name.
    pub id: String,
    /// The campaign folder.
    pub dir: PathBuf,
    /// Whether it can be resumed as it is (its plan and inputs unchanged, its journal readable).
    pub resumable: bool,
    /// Runs completed so far (kept by a resume).
    pub completed_runs: u32,
    /// Runs in the plan.
    pub total_runs: u32,
    /// What a resume would do, or why it cannot.
    pub detail: String,
}

/// `data` of the `campaign_ended` event.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
pub struct CampaignEnded {
    /// The campaign's id: its folder's name.
    pub id: String,
    /// `None` only if the campaign's outcome could not be read at all.
    pub outcome: Option<CampaignOutcome>,
}

/// `data` of the `lagged` event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
pub struct Lagged {
    /// Events this subscriber lost.
    pub missed: u64,
}

/// One server-sent event on `GET /events`: `event: <kind>` and `data: <its JSON>`; the kind
/// names are [`event_kind`]'s.
#[derive(Debug, Clone, PartialEq)]
pub enum ApiEvent {
    /// The first event of every stream: the `GET /status` answer.
    DaemonStatus(Box<Status>),
    /// `campaign_started`: a campaign started or was resumed.
    CampaignStarted(Started),
    /// `status`: the campaign's status changed.
    Status(Box<CampaignStatus>),
    /// A journal line as the campaign wrote it, in the journal's own schema
    /// (`rigd::campaign::Entry`). A line a client cannot read (a newer daemon's event) arrives as
    /// an unreadable event, which the client shows as it came.
    Journal(Box<crate::campaign::Entry>),
    /// `campaign_ended`: the campaign ended.
    CampaignEnded(CampaignEnded),
    /// `lagged`: this subscriber fell behind and lost events.
    Lagged(Lagged),
}

impl ApiEvent {
    /// The SSE `event:` field.
    pub fn kind(&self) -> &'static str {
        match self {
            ApiEvent::DaemonStatus(_) => event_kind::DAEMON_STATUS,
            ApiEvent::CampaignStarted(_) => event_kind::CAMPAIGN_STARTED,
            ApiEvent::Status(_) => event_kind::STATUS,
            ApiEvent::Journal(_) => event_kind::JOURNAL,
            ApiEvent::CampaignEnded(_) => event_kind::CAMPAIGN_ENDED,
            ApiEvent::Lagged(_) => event_kind::LAGGED,
        }
    }

    /// The SSE `data:` field.
    pub fn data_json(&self) -> String {
        let data = match self {
            ApiEvent::DaemonStatus(s) => serde_json::to_string(s),
            ApiEvent::CampaignStarted(s) => serde_json::to_string(s),
            ApiEvent::Status(s) => serde_json::to_string(s),
            ApiEvent::Journal(j) => serde_json::to_string(j),
            ApiEvent::CampaignEnded(e) => serde_json::to_string(e),
            ApiEvent::Lagged(l) => serde_json::to_string(l),
        };
        // These types always serialize (no maps with non-string keys).
        data.unwrap_or_default()
    }

    /// The event an SSE `(event, data)` pair carries: `None` for a kind this client does not
    /// know (a newer daemon's), an error for a known kind whose data does not parse.
    pub fn parse(kind: &str, data: &str) -> Option<Result<ApiEvent, serde_json::Error>> {
        Some(match kind {
            event_kind::DAEMON_STATUS => serde_json::from_str(data).map(ApiEvent::DaemonStatus),
            event_kind::CAMPAIGN_STARTED => {
                serde_json::from_str(data).map(ApiEvent::CampaignStarted)
            }
            event_kind::STATUS => serde_json::from_str(data).map(ApiEvent::Status),
            event_kind::JOURNAL => serde_json::from_str(data).map(ApiEvent::Journal),
            event_kind::CAMPAIGN_ENDED => serde_json::from_str(data).map(ApiEvent::CampaignEnded),
            event_kind::LAGGED => serde_json::from_str(data).map(ApiEvent::Lagged),
            _ => return None,
        })
    }
}

/// Event kinds on `GET /events`.
pub mod event_kind {
    /// The daemon's status (`GET /status`), first on every stream.
    pub const DAEMON_STATUS: &str = "daemon_status";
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
    /// `401`: the bearer token (TCP listener only) is missing or wrong.
    #[error("missing or wrong bearer token")]
    Unauthorized,
    /// `404`: no such route or resource.
    #[error("no such resource: {0}")]
    NotFound(String),
    /// `405`: the route does not take this method.
    #[error("{0}")]
    MethodNotAllowed(String),
    /// The request does not fit the daemon's state (a campaign already running, nothing to
    /// confirm).
    #[error("{0}")]
    Conflict(String),
    /// `413`: the request body is larger than [`MAX_BODY_BYTES`].
    #[error("request body larger than the {limit} byte limit")]
    TooLarge {
        /// The limit, bytes.
        limit: usize,
    },
    /// `415`: the body's `Content-Type` is not one the route reads.
    #[error("{0}")]
    UnsupportedMediaType(String),
    /// Well-formed, but its content is wrong: a plan with errors (file:line:col in the message).
    #[error("{0}")]
    Unprocessable(String),
    /// The daemon failed (file system, a thread that could not start).
    #[error("{0}")]
    Internal(String),
    /// `503`: the daemon is stopping.
    #[error("{0}")]
    Unavailable(String),
}

impl ApiError {
    /// The HTTP status the error answers with.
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
            ApiError::Unavailable(_) => StatusCode::SERVICE_UNAVAILABLE,
        }
    }
}

/// The body of every error answer.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize, Serialize)]
pub struct ErrorBody {
    /// The error's message.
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

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn outcomes_are_tagged_by_result_as_the_api_doc_says() {
        let cases = [
            (
                CampaignOutcome::Completed {
                    completed: 2,
                    skipped: 1,
                    report: ReportOutcome::Written {
                        html: "r/index.html".into(),
                        dir: "r".into(),
                    },
                },
                json!({"result": "completed", "completed": 2, "skipped": 1,
                       "report": {"html": "r/index.html", "dir": "r"}}),
            ),
            (
                CampaignOutcome::Completed {
                    completed: 2,
                    skipped: 0,
                    report: ReportOutcome::Failed { error: "x".into() },
                },
                json!({"result": "completed", "completed": 2, "skipped": 0,
                       "report": {"error": "x"}}),
            ),
            (
                CampaignOutcome::StoppedByOperator { immediate: true },
                json!({"result": "stopped_by_operator", "immediate": true}),
            ),
            (
                CampaignOutcome::StoppedOnFailure {
                    run: "a/b/run-01".into(),
                    reason: "trip".into(),
                    kind: FailureKind::BadInput,
                },
                json!({"result": "stopped_on_failure", "run": "a/b/run-01", "reason": "trip",
                       "kind": "bad_input"}),
            ),
            (
                CampaignOutcome::Error { error: "e".into() },
                json!({"result": "error", "error": "e"}),
            ),
        ];
        for (outcome, expected) in cases {
            assert_eq!(serde_json::to_value(&outcome).unwrap(), expected);
            assert_eq!(
                serde_json::from_value::<CampaignOutcome>(expected).unwrap(),
                outcome
            );
        }
    }

    #[test]
    fn an_event_reads_back_from_its_kind_and_data() {
        let events = [
            ApiEvent::CampaignStarted(Started {
                id: "c".into(),
                dir: "/s/c".into(),
                resumed: false,
            }),
            ApiEvent::Journal(Box::new(crate::campaign::Entry {
                t_unix_ns: 1_767_225_600_000_000_000,
                event: crate::campaign::Event::Note {
                    message: "n".into(),
                },
            })),
            ApiEvent::CampaignEnded(CampaignEnded {
                id: "c".into(),
                outcome: Some(CampaignOutcome::StoppedByOperator { immediate: false }),
            }),
            ApiEvent::Lagged(Lagged { missed: 3 }),
        ];
        for event in events {
            let back = ApiEvent::parse(event.kind(), &event.data_json());
            assert_eq!(back.unwrap().unwrap(), event);
        }
        assert_eq!(
            ApiEvent::Lagged(Lagged { missed: 3 }).data_json(),
            r#"{"missed":3}"#
        );
        assert!(ApiEvent::parse("from_a_newer_daemon", "{}").is_none());
        assert!(ApiEvent::parse(event_kind::LAGGED, "{}").unwrap().is_err());
    }
}
