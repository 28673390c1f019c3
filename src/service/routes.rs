//! The HTTP side of the control API: routes, request bodies read under a size limit and parsed
//! strictly, every failure answered as `{"error": "..."}` with a 4xx (never a panic, never an
//! empty body), server-sent events, and the bearer-token check used on the TCP listener (before
//! any route or body is read; a refused connection is closed). A request's [`Peer`] comes as a
//! request extension from [`super::connections`]; without one the client is unknown.

use std::convert::Infallible;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::body::{Body, Bytes};
use axum::extract::{Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{MethodRouter, get, post};
use axum::{Extension, Json, extract::DefaultBodyLimit};
use tokio::sync::broadcast::error::RecvError;

use super::api::{
    Accepted, ApiError, ApiEvent, ConfirmRequest, Lagged, MAX_BODY_BYTES, ResumeAnswer,
    StartRequest,
};
use super::daemon::{Daemon, off_the_runtime};
use super::peer::Peer;

/// The API's routes over `daemon`.
pub fn router(daemon: Daemon) -> Router {
    Router::new()
        .route("/status", get(status))
        .route("/campaigns", post(start))
        .route("/campaigns/current/confirm", post(confirm))
        .route("/campaigns/current/pause", control(Daemon::pause))
        .route("/campaigns/current/resume", post(resume))
        .route("/campaigns/current/abort", control(Daemon::abort))
        .route("/campaigns/interrupted/abandon", post(abandon))
        .route("/events", get(events))
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        // The limit is enforced by `read_body`; axum's own default (2 MB) is lifted so that
        // its plain-text 413 never answers instead of ours.
        .layer(DefaultBodyLimit::disable())
        .with_state(daemon)
}

/// The routes behind a bearer token, for the TCP listener.
pub fn router_with_token(daemon: Daemon, token: String) -> Router {
    let token = Arc::new(token);
    router(daemon).layer(middleware::from_fn(move |req: Request, next: Next| {
        let token = token.clone();
        async move {
            if bearer_matches(req.headers(), &token) {
                next.run(req).await
            } else {
                // Closed after the answer: a client without the token keeps no connection slot.
                let mut refused = ApiError::Unauthorized.into_response();
                refused.headers_mut().insert(
                    header::CONNECTION,
                    header::HeaderValue::from_static("close"),
                );
                refused
            }
        }
    }))
}

/// Whether the request carries `Authorization: Bearer <token>`; compared in constant time. The
/// scheme is case-insensitive and may be followed by more than one space (RFC 7235 section 2.1:
/// `credentials = auth-scheme 1*SP token68`).
pub fn bearer_matches(headers: &HeaderMap, token: &str) -> bool {
    let Some((scheme, given)) = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split_once(' '))
    else {
        return false;
    };
    if !scheme.eq_ignore_ascii_case("Bearer") {
        return false;
    }
    let given = given.trim_start_matches(' ');
    let (a, b) = (given.as_bytes(), token.as_bytes());
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

async fn not_found(req: Request) -> ApiError {
    ApiError::NotFound(format!("{} {}", req.method(), req.uri().path()))
}

async fn method_not_allowed(req: Request) -> ApiError {
    ApiError::MethodNotAllowed(format!(
        "{} is not allowed on {}",
        req.method(),
        req.uri().path()
    ))
}

/// Reads the whole body, refusing more than [`MAX_BODY_BYTES`] (by its `Content-Length` before
/// reading anything, or as soon as a chunked body goes past it).
async fn read_body(headers: &HeaderMap, body: Body) -> Result<Bytes, ApiError> {
    let too_large = ApiError::TooLarge {
        limit: MAX_BODY_BYTES,
    };
    let declared = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok());
    if declared.is_some_and(|n| n > MAX_BODY_BYTES as u64) {
        return Err(too_large);
    }
    axum::body::to_bytes(body, MAX_BODY_BYTES)
        .await
        .map_err(|e| {
            if is_length_limit(&e) {
                too_large
            } else {
                ApiError::BadRequest(format!("cannot read the request body: {e}"))
            }
        })
}

fn is_length_limit(e: &axum::Error) -> bool {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(s) = source {
        if s.is::<http_body_util::LengthLimitError>() {
            return true;
        }
        source = s.source();
    }
    false
}

/// The media type of the request, lower case, without parameters (`charset=...`).
fn media_type(headers: &HeaderMap) -> Option<String> {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(|v| {
            v.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        })
}

/// Parses a JSON body strictly; an empty body is `T::default()` when `empty_ok`.
fn parse_json<T: serde::de::DeserializeOwned + Default>(
    headers: &HeaderMap,
    bytes: &[u8],
    empty_ok: bool,
) -> Result<T, ApiError> {
    if bytes.iter().all(u8::is_ascii_whitespace) && empty_ok {
        return Ok(T::default());
    }
    match media_type(headers).as_deref() {
        Some("application/json") => {}
        Some(other) => {
            return Err(ApiError::UnsupportedMediaType(format!(
                "Content-Type {other}: this request takes application/json"
            )));
        }
        None => {
            return Err(ApiError::UnsupportedMediaType(
                "no Content-Type: this request takes application/json".into(),
            ));
        }
    }
    serde_json::from_slice(bytes).map_err(|e| ApiError::BadRequest(format!("request body: {e}")))
}

fn utf8(bytes: &[u8], what: &str) -> Result<String, ApiError> {
    String::from_utf8(bytes.to_vec())
        .map_err(|e| ApiError::BadRequest(format!("{what} is not UTF-8: {e}")))
}

async fn status(State(daemon): State<Daemon>) -> Result<Response, ApiError> {
    let status = off_the_runtime(move || Ok(daemon.status())).await?;
    Ok(Json(status).into_response())
}

/// `POST /campaigns`: the plan as `application/toml` / `text/plain`, or as JSON
/// `{"plan": "...", "source": "..."}`.
async fn start(
    State(daemon): State<Daemon>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    let bytes = read_body(&headers, body).await?;
    let (plan, source) = match media_type(&headers).as_deref() {
        Some("application/toml" | "text/toml" | "text/x-toml" | "text/plain") => {
            (utf8(&bytes, "the plan")?, "posted plan".to_string())
        }
        Some("application/json") => {
            let req: StartRequest = serde_json::from_slice(&bytes)
                .map_err(|e| ApiError::BadRequest(format!("request body: {e}")))?;
            let source = req.source.unwrap_or_else(|| "posted plan".to_string());
            (req.plan, source)
        }
        Some(other) => {
            return Err(ApiError::UnsupportedMediaType(format!(
                "Content-Type {other}: POST /campaigns takes the plan as application/toml \
                 (or text/plain), or application/json {{\"plan\": \"...\"}}"
            )));
        }
        None => {
            return Err(ApiError::UnsupportedMediaType(
                "no Content-Type: POST /campaigns takes the plan as application/toml".into(),
            ));
        }
    };
    if plan.trim().is_empty() {
        return Err(ApiError::BadRequest("the plan is empty".into()));
    }
    let peer = peer.map_or(Peer::Unknown, |Extension(p)| p);
    let started = daemon.start(plan, source, peer).await?;
    Ok((StatusCode::CREATED, Json(started)).into_response())
}

async fn confirm(
    State(daemon): State<Daemon>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    let bytes = read_body(&headers, body).await?;
    let req: ConfirmRequest = parse_json(&headers, &bytes, true)?;
    Ok(Json(daemon.confirm(req.variant.as_deref())?).into_response())
}

/// The bodiless control requests take no body: anything in it is refused, so that a client that
/// thinks it is sending options learns they are not read.
async fn no_body(headers: &HeaderMap, body: Body) -> Result<(), ApiError> {
    let bytes = read_body(headers, body).await?;
    let value: serde_json::Value = parse_json(headers, &bytes, true)?;
    match value {
        serde_json::Value::Null => Ok(()),
        serde_json::Value::Object(m) if m.is_empty() => Ok(()),
        serde_json::Value::Object(m) => Err(ApiError::BadRequest(format!(
            "request body: unknown field(s) {}: this request takes no body",
            m.keys()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ))),
        _ => Err(ApiError::BadRequest("this request takes no body".into())),
    }
}

/// The route of a bodiless control request: its body checked, then `act` done on the daemon.
fn control(act: fn(&Daemon) -> Result<Accepted, ApiError>) -> MethodRouter<Daemon> {
    post(
        move |State(daemon): State<Daemon>, headers: HeaderMap, body: Body| async move {
            no_body(&headers, body).await?;
            act(&daemon).map(Json)
        },
    )
}

async fn abandon(
    State(daemon): State<Daemon>,
    headers: HeaderMap,
    body: Body,
) -> Result<Json<Accepted>, ApiError> {
    no_body(&headers, body).await?;
    daemon.abandon().await.map(Json)
}

async fn resume(
    State(daemon): State<Daemon>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    no_body(&headers, body).await?;
    Ok(match daemon.resume().await? {
        ResumeAnswer::Unpaused(a) => Json(a).into_response(),
        ResumeAnswer::Resumed(s) => (StatusCode::CREATED, Json(s)).into_response(),
    })
}

/// `GET /events`: server-sent events, starting with the current status.
async fn events(
    State(daemon): State<Daemon>,
) -> Sse<impl futures_core::Stream<Item = Result<Event, Infallible>>> {
    let mut rx = daemon.subscribe();
    let mut closing = daemon.closing();
    let stream = async_stream(move |tx| async move {
        let Ok(status) = off_the_runtime(move || Ok(daemon.status())).await else {
            return;
        };
        let first = ApiEvent::DaemonStatus(Box::new(status));
        if tx.send(sse(&first)).await.is_err() {
            return;
        }
        loop {
            let received = tokio::select! {
                r = rx.recv() => r,
                _ = closing.wait_for(|c| *c) => return,
            };
            let event = match received {
                Ok(e) => e,
                Err(RecvError::Lagged(missed)) => ApiEvent::Lagged(Lagged { missed }),
                Err(RecvError::Closed) => return,
            };
            if tx.send(sse(&event)).await.is_err() {
                return;
            }
        }
    });
    Sse::new(stream).keep_alive(KeepAlive::new().interval(Duration::from_secs(15)))
}

/// An API event as a server-sent event.
fn sse(event: &ApiEvent) -> Event {
    Event::default().event(event.kind()).data(event.data_json())
}

/// A stream fed by a task through a small channel: the task ends when the client goes away
/// (its send fails), so a dropped SSE connection leaves nothing behind.
fn async_stream<F, Fut>(f: F) -> impl futures_core::Stream<Item = Result<Event, Infallible>>
where
    F: FnOnce(tokio::sync::mpsc::Sender<Event>) -> Fut,
    Fut: std::future::Future<Output = ()> + Send + 'static,
{
    let (tx, rx) = tokio::sync::mpsc::channel(64);
    tokio::spawn(f(tx));
    ReceiverStream(rx)
}

struct ReceiverStream(tokio::sync::mpsc::Receiver<Event>);

impl futures_core::Stream for ReceiverStream {
    type Item = Result<Event, Infallible>;
    fn poll_next(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Option<Self::Item>> {
        self.0.poll_recv(cx).map(|e| e.map(Ok))
    }
}
