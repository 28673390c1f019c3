//! The control API's client: HTTP/1.1 over the daemon's Unix socket (hyper), one connection per
//! request, one method per route taking and giving the API's types ([`super::api`], the ones the
//! server uses), errors as [`ClientError`] with the daemon's own message; and the event stream
//! read line by line as server-sent events, each parsed into an [`ApiEvent`].

use std::path::{Path, PathBuf};

use http_body_util::{BodyExt, Full};
use hyper::body::{Bytes, Incoming};
use hyper::{Method, Request, Response, StatusCode};
use hyper_util::rt::TokioIo;

use super::api::{
    Accepted, ApiEvent, ConfirmRequest, ErrorBody, ResumeAnswer, StartRequest, Started, Status,
};

/// The socket the client talks to when none is given: `$RIGD_SOCKET`, else this.
pub const DEFAULT_SOCKET: &str = "/run/rigd/rigd.sock";
/// The environment variable that names the socket.
pub const SOCKET_ENV: &str = "RIGD_SOCKET";

/// Why a client request failed.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// The socket exists but this user may not connect to it.
    #[error("{}: permission denied: connecting needs membership of the socket's group (rig)", socket.display())]
    PermissionDenied {
        /// The control socket.
        socket: PathBuf,
    },
    /// Nothing listens on the socket (no such file, or connection refused).
    #[error("{}: no daemon is listening ({source}); is rigd serve running?", socket.display())]
    NotRunning {
        /// The control socket.
        socket: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Connecting to the socket failed otherwise.
    #[error("{}: {source}", socket.display())]
    Connect {
        /// The control socket.
        socket: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The plan file to send cannot be read.
    #[error("{}: cannot read the plan: {source}", path.display())]
    ReadPlan {
        /// The plan file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The HTTP exchange failed (hyper's message).
    #[error("HTTP: {0}")]
    Http(String),
    /// The daemon answered with an error.
    #[error("the daemon refused ({status}): {message}")]
    Refused {
        /// The answer's HTTP status.
        status: StatusCode,
        /// The daemon's `error` message (or the body as it came).
        message: String,
    },
    /// The daemon's answer does not parse as what the request expects.
    #[error("unexpected answer from the daemon: {0}")]
    BadAnswer(String),
}

/// The socket from the flag, else the environment, else [`DEFAULT_SOCKET`].
pub fn socket_path(flag: Option<PathBuf>) -> PathBuf {
    flag.or_else(|| std::env::var_os(SOCKET_ENV).map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(DEFAULT_SOCKET))
}

/// A client of the daemon at one socket.
#[derive(Debug, Clone)]
pub struct Client {
    socket: PathBuf,
}

impl Client {
    /// A client of the daemon listening at `socket`; nothing is connected until a request.
    pub fn new(socket: impl Into<PathBuf>) -> Self {
        Self {
            socket: socket.into(),
        }
    }

    /// The control socket.
    pub fn socket(&self) -> &Path {
        &self.socket
    }

    async fn connect(
        &self,
    ) -> Result<hyper::client::conn::http1::SendRequest<Full<Bytes>>, ClientError> {
        let stream = tokio::net::UnixStream::connect(&self.socket)
            .await
            .map_err(|source| match source.kind() {
                std::io::ErrorKind::PermissionDenied => ClientError::PermissionDenied {
                    socket: self.socket.clone(),
                },
                std::io::ErrorKind::NotFound | std::io::ErrorKind::ConnectionRefused => {
                    ClientError::NotRunning {
                        socket: self.socket.clone(),
                        source,
                    }
                }
                _ => ClientError::Connect {
                    socket: self.socket.clone(),
                    source,
                },
            })?;
        let (sender, conn) = hyper::client::conn::http1::handshake(TokioIo::new(stream))
            .await
            .map_err(|e| ClientError::Http(e.to_string()))?;
        tokio::spawn(async move {
            let _ = conn.await;
        });
        Ok(sender)
    }

    /// Sends one request; the raw response (its body not read yet).
    pub async fn send(
        &self,
        method: Method,
        path: &str,
        content_type: Option<&str>,
        body: Vec<u8>,
    ) -> Result<Response<Incoming>, ClientError> {
        let mut sender = self.connect().await?;
        let mut req = Request::builder()
            .method(method)
            .uri(path)
            .header(hyper::header::HOST, "rigd");
        if let Some(ct) = content_type {
            req = req.header(hyper::header::CONTENT_TYPE, ct);
        }
        let req = req
            .body(Full::new(Bytes::from(body)))
            .map_err(|e| ClientError::Http(e.to_string()))?;
        sender
            .send_request(req)
            .await
            .map_err(|e| ClientError::Http(e.to_string()))
    }

    /// Sends one request and reads the whole answer: `(status, body)`.
    pub async fn request_raw(
        &self,
        method: Method,
        path: &str,
        content_type: Option<&str>,
        body: Vec<u8>,
    ) -> Result<(StatusCode, Bytes), ClientError> {
        let response = self.send(method, path, content_type, body).await?;
        let status = response.status();
        let bytes = response
            .into_body()
            .collect()
            .await
            .map_err(|e| ClientError::Http(e.to_string()))?
            .to_bytes();
        Ok((status, bytes))
    }

    /// Sends one request; a 2xx answer parsed as `T`, anything else as [`ClientError::Refused`]
    /// with the daemon's message.
    pub async fn request<T: serde::de::DeserializeOwned>(
        &self,
        method: Method,
        path: &str,
        content_type: Option<&str>,
        body: Vec<u8>,
    ) -> Result<T, ClientError> {
        let (status, bytes) = self.request_raw(method, path, content_type, body).await?;
        if !status.is_success() {
            let message = serde_json::from_slice::<ErrorBody>(&bytes)
                .map(|b| b.error)
                .unwrap_or_else(|_| String::from_utf8_lossy(&bytes).into_owned());
            return Err(ClientError::Refused { status, message });
        }
        serde_json::from_slice(&bytes).map_err(|e| {
            ClientError::BadAnswer(format!("{e}: {}", String::from_utf8_lossy(&bytes)))
        })
    }

    /// Sends `body` as JSON; the answer parsed as `T`, as [`Client::request`] does.
    async fn post_json<T: serde::de::DeserializeOwned>(
        &self,
        path: &str,
        body: &impl serde::Serialize,
    ) -> Result<T, ClientError> {
        let body = serde_json::to_vec(body).map_err(|e| ClientError::Http(e.to_string()))?;
        self.request(Method::POST, path, Some("application/json"), body)
            .await
    }

    /// A bodiless `POST`.
    async fn post<T: serde::de::DeserializeOwned>(&self, path: &str) -> Result<T, ClientError> {
        self.request(Method::POST, path, None, Vec::new()).await
    }

    /// `GET /status`.
    pub async fn status(&self) -> Result<Status, ClientError> {
        self.request(Method::GET, "/status", None, Vec::new()).await
    }

    /// `POST /campaigns` (as JSON).
    pub async fn start(&self, request: &StartRequest) -> Result<Started, ClientError> {
        self.post_json("/campaigns", request).await
    }

    /// `POST /campaigns/current/confirm`.
    pub async fn confirm(&self, request: &ConfirmRequest) -> Result<Accepted, ClientError> {
        self.post_json("/campaigns/current/confirm", request).await
    }

    /// `POST /campaigns/current/pause`.
    pub async fn pause(&self) -> Result<Accepted, ClientError> {
        self.post("/campaigns/current/pause").await
    }

    /// `POST /campaigns/current/resume`.
    pub async fn resume(&self) -> Result<ResumeAnswer, ClientError> {
        self.post("/campaigns/current/resume").await
    }

    /// `POST /campaigns/current/abort`.
    pub async fn abort(&self) -> Result<Accepted, ClientError> {
        self.post("/campaigns/current/abort").await
    }

    /// `POST /campaigns/interrupted/abandon`.
    pub async fn abandon(&self) -> Result<Accepted, ClientError> {
        self.post("/campaigns/interrupted/abandon").await
    }

    /// `GET /events`, calling `on_event` for each event until the stream ends or `on_event`
    /// returns `false`. Events of a kind this client does not know are skipped.
    pub async fn events(
        &self,
        mut on_event: impl FnMut(Received) -> bool,
    ) -> Result<(), ClientError> {
        let response = self.send(Method::GET, "/events", None, Vec::new()).await?;
        if !response.status().is_success() {
            return Err(ClientError::Refused {
                status: response.status(),
                message: "GET /events".into(),
            });
        }
        let mut body = response.into_body();
        let mut parser = SseParser::default();
        while let Some(frame) = body.frame().await {
            let frame = frame.map_err(|e| ClientError::Http(e.to_string()))?;
            let Ok(data) = frame.into_data() else {
                continue;
            };
            for (kind, data) in parser.push(&data) {
                let received = match ApiEvent::parse(&kind, &data) {
                    None => continue,
                    Some(Ok(event)) => Received::Event(event),
                    Some(Err(e)) => Received::Unreadable {
                        kind,
                        data,
                        error: e.to_string(),
                    },
                };
                if !on_event(received) {
                    return Ok(());
                }
            }
        }
        Ok(())
    }
}

/// One event off the stream, as [`Client::events`] read it.
#[derive(Debug, Clone, PartialEq)]
pub enum Received {
    /// An event that parsed.
    Event(ApiEvent),
    /// An event of a known kind whose data does not parse (a daemon of another version).
    Unreadable {
        /// The event's kind (`event:` line).
        kind: String,
        /// Its data as received.
        data: String,
        /// Why it does not parse.
        error: String,
    },
}

/// Splits a server-sent event stream into `(event, data)` pairs; keeps partial lines between
/// chunks. Comments (keep-alives) and events without data are skipped.
#[derive(Debug, Default)]
pub struct SseParser {
    buf: Vec<u8>,
    event: String,
    data: Vec<String>,
}

impl SseParser {
    /// Feeds `chunk` in; returns the events it completes, in order, as `(event, data)` (the data
    /// lines of an event joined with newlines).
    pub fn push(&mut self, chunk: &[u8]) -> Vec<(String, String)> {
        self.buf.extend_from_slice(chunk);
        let mut out = Vec::new();
        while let Some(nl) = self.buf.iter().position(|&b| b == b'\n') {
            let line: Vec<u8> = self.buf.drain(..=nl).collect();
            let line = String::from_utf8_lossy(&line);
            let line = line.trim_end_matches(['\n', '\r']);
            if line.is_empty() {
                if !self.data.is_empty() {
                    let kind = std::mem::take(&mut self.event);
                    let kind = if kind.is_empty() {
                        "message".to_string()
                    } else {
                        kind
                    };
                    out.push((kind, self.data.join("\n")));
                    self.data.clear();
                }
                self.event.clear();
            } else if let Some(v) = line.strip_prefix("event:") {
                self.event = v.trim_start().to_string();
            } else if let Some(v) = line.strip_prefix("data:") {
                self.data.push(v.strip_prefix(' ').unwrap_or(v).to_string());
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sse_events_split_across_chunks() {
        let mut p = SseParser::default();
        assert!(p.push(b"event: status\nda").is_empty());
        let got = p.push(b"ta: {\"a\":1}\n\n: keep-alive\n\nevent: journal\ndata: x\ndata: y\n\n");
        assert_eq!(
            got,
            vec![
                ("status".to_string(), "{\"a\":1}".to_string()),
                ("journal".to_string(), "x\ny".to_string())
            ]
        );
    }
}
