//! The control API and the CLI client against a daemon served in-process on a temporary socket,
//! with a scripted campaign backend (so the API's own behaviour is tested apart from the campaign
//! runner; tests/service_campaign.rs runs the real one): malformed requests get clear 4xx answers
//! and the daemon keeps answering; the `rigd` client binary drives a campaign through start,
//! watch, confirm, pause, resume and abort; a client outside the socket's group is refused by the
//! kernel (when the tests run as root).
//!
//! Nothing waits for time to pass: a scripted run ends when the test ends it
//! ([`TestDaemon::end_run`]) or on an abort, the scripted campaign reacts to requests as they come,
//! the watcher is followed once it says it is subscribed, and every deadline is a liveness limit.

mod support;

use std::io::{BufRead, BufReader, Read};
use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::Arc;
use std::time::Duration;

use hyper::{Method, StatusCode};
use rigd::campaign::{
    CampaignStatus, ConfirmedBy, Entry, Event, FailureAction, Phase, RunState, StopRequest,
};
use rigd::service::api::{ApiEvent, CampaignOutcome, Interrupted, MAX_BODY_BYTES, ReportOutcome};
use rigd::service::client::Client;
use rigd::service::limits::ConnectionCaps;
use rigd::service::peer::Peer;
use rigd::service::server::{Listen, serve_until};
use rigd::service::{Backend, CampaignHandle, Daemon, EventSink, StartError};
use support::process::RIGD;
use tokio::sync::{Notify, oneshot, watch};

/// How long anything here may take before the test gives up: a liveness limit only, generous for
/// a busy 2-core machine; no outcome depends on it.
const LIVENESS: Duration = Duration::from_secs(60);

/// What the scripted campaign's operator asked.
#[derive(Debug, Default, Clone)]
struct Requests {
    confirmed: bool,
    pause: bool,
    abort: bool,
}

/// A campaign of 3 runs that waits for variant `v1` to be confirmed; each run lasts until the
/// test ends it or the operator aborts.
struct Scripted {
    id: String,
    dir: PathBuf,
    requests: watch::Sender<Requests>,
    status: watch::Receiver<CampaignStatus>,
    outcome: watch::Receiver<Option<CampaignOutcome>>,
}

impl CampaignHandle for Scripted {
    fn id(&self) -> String {
        self.id.clone()
    }
    fn dir(&self) -> PathBuf {
        self.dir.clone()
    }
    fn status(&self) -> CampaignStatus {
        self.status.borrow().clone()
    }
    fn confirm(&self, variant: Option<&str>) -> Result<String, String> {
        if !matches!(
            self.status.borrow().phase,
            Phase::AwaitingConfirmation { .. }
        ) {
            return Err("not waiting for a confirmation".into());
        }
        match variant {
            Some(v) if v != "v1" => Err(format!("waiting for `v1`, not `{v}`")),
            _ => {
                self.requests.send_modify(|r| r.confirmed = true);
                Ok("v1".into())
            }
        }
    }
    fn pause(&self) {
        self.requests.send_modify(|r| r.pause = true);
    }
    fn resume(&self) {
        self.requests.send_modify(|r| r.pause = false);
    }
    fn abort(&self) {
        self.requests.send_modify(|r| r.abort = true);
    }
    fn outcome(&self) -> watch::Receiver<Option<CampaignOutcome>> {
        self.outcome.clone()
    }
}

struct ScriptedBackend {
    root: PathBuf,
    /// Ends the current run (a permit is kept if no run is going yet).
    run_end: Arc<Notify>,
    /// Holds the start of a plan named `held`.
    gate: Arc<LoadGate>,
}

/// Holds the start of a plan named `held` until the test opens it: a load that takes its time, as
/// a slow disk would (a FIFO or `/dev/zero` no longer can: they are refused at once).
#[derive(Default)]
struct LoadGate {
    /// (a held start has begun, the gate is open)
    state: std::sync::Mutex<(bool, bool)>,
    changed: std::sync::Condvar,
}

impl LoadGate {
    /// Called by a held start: says it has begun, then waits for the gate to open.
    fn pass(&self) {
        let mut s = self.state.lock().unwrap();
        s.0 = true;
        self.changed.notify_all();
        while !s.1 {
            s = self.changed.wait(s).unwrap();
        }
    }

    /// Waits until a held start has begun (the deadline is a liveness limit).
    fn wait_begun(&self) {
        let s = self.state.lock().unwrap();
        let (s, timeout) = self
            .changed
            .wait_timeout_while(s, LIVENESS, |s| !s.0)
            .unwrap();
        assert!(!timeout.timed_out() && s.0, "the held start never began");
    }

    fn open(&self) {
        self.state.lock().unwrap().1 = true;
        self.changed.notify_all();
    }
}

/// A status snapshot of the scripted campaign (the clients read it back).
fn status(id: &str, completed: u32, phase: Phase) -> CampaignStatus {
    CampaignStatus {
        campaign: id.to_string(),
        total_runs: 3,
        completed,
        skipped: 0,
        phase,
        eta_s: 30.0,
        pause_requested: false,
        stop_requested: StopRequest::None,
    }
}

/// Why the scripted campaign stopped before its end.
enum Halt {
    /// The operator aborted it.
    Aborted,
    /// The daemon dropped its handle.
    Gone,
}

/// Waits until the operator's requests satisfy `wanted`, or the operator aborts.
async fn operator(
    req: &mut watch::Receiver<Requests>,
    wanted: fn(&Requests) -> bool,
) -> Result<(), Halt> {
    // The handle holds the sender as long as the daemon holds the campaign.
    match req.wait_for(|r| wanted(r) || r.abort).await {
        Ok(r) if r.abort => Err(Halt::Aborted),
        Ok(_) => Ok(()),
        Err(_) => Err(Halt::Gone),
    }
}

/// The scripted campaign's steps, publishing its status and journal lines as it goes.
async fn script(
    id: String,
    mut req: watch::Receiver<Requests>,
    status_tx: watch::Sender<CampaignStatus>,
    events: EventSink,
    run_end: Arc<Notify>,
) -> Result<(), Halt> {
    let publish = |s: CampaignStatus| {
        status_tx.send_replace(s.clone());
        let _ = events.send(ApiEvent::Status(Box::new(s)));
    };
    let journal = |event: Event| {
        let entry = Entry {
            t_unix_ns: 1_800_000_000_000_000_000,
            event,
        };
        let _ = events.send(ApiEvent::Journal(Box::new(entry)));
    };
    publish(status(
        &id,
        0,
        Phase::AwaitingConfirmation {
            variant: "v1".into(),
            suspension: "v1.toml".into(),
        },
    ));
    operator(&mut req, |r| r.confirmed).await?;
    journal(Event::VariantConfirmed {
        variant: "v1".into(),
        by: ConfirmedBy::Operator,
    });
    for n in 0..3 {
        if req.borrow().pause {
            publish(status(&id, n, Phase::Paused));
            operator(&mut req, |r| !r.pause).await?;
        }
        publish(status(
            &id,
            n,
            Phase::Running {
                run: format!("run-{n}"),
                attempt: 1,
                index: n,
                state: RunState {
                    step: "excitation".into(),
                    t_s: 1.0,
                    total_s: 2.0,
                },
            },
        ));
        let run = format!("v1/step/run-{:02}", n + 1);
        journal(Event::RunStarted {
            run: run.clone(),
            attempt: 1,
            file: format!("{run}.mcap"),
            noise_seed: 0,
        });
        tokio::select! {
            () = run_end.notified() => journal(Event::RunDone {
                run,
                file: String::new(),
                sha256: String::new(),
                metrics: None,
                summary: serde_json::Value::Null,
                oil_start_c: None,
                oil_end_c: None,
            }),
            _ = req.wait_for(|r| r.abort) => {
                journal(Event::RunFailed {
                    run,
                    attempt: 1,
                    reason: "aborted by the operator".into(),
                    file: None,
                    then: FailureAction::Stop,
                });
                return Err(Halt::Aborted);
            }
        }
    }
    publish(status(
        &id,
        3,
        Phase::Finished {
            outcome: "completed".into(),
        },
    ));
    Ok(())
}

impl Backend for ScriptedBackend {
    fn bench(&self) -> String {
        "scripted".into()
    }

    fn start(
        &self,
        plan_toml: &str,
        _source: &str,
        _peer: &Peer,
        events: EventSink,
    ) -> Result<Box<dyn CampaignHandle>, StartError> {
        // Stands in for the plan loader: a syntax error or a missing name is a 422 with its place.
        let value: toml::Table = toml::from_str(plan_toml)
            .map_err(|e| StartError::Invalid(format!("posted plan: {e}")))?;
        let id = value
            .get("campaign")
            .and_then(|c| c.get("name"))
            .and_then(|n| n.as_str())
            .ok_or_else(|| StartError::Invalid("posted plan: campaign.name: missing".into()))?
            .to_string();
        if id == "held" {
            self.gate.pass();
        }
        let (requests, req) = watch::channel(Requests::default());
        let (status_tx, status_rx) = watch::channel(status(&id, 0, Phase::Starting));
        let (outcome_tx, outcome_rx) = watch::channel(None);
        let (run_end, cid) = (self.run_end.clone(), id.clone());
        tokio::spawn(async move {
            let outcome = match script(cid, req, status_tx, events, run_end).await {
                Ok(()) => CampaignOutcome::Completed {
                    completed: 3,
                    skipped: 0,
                    report: ReportOutcome::Failed {
                        error: "the scripted backend writes no report".into(),
                    },
                },
                Err(Halt::Aborted) => CampaignOutcome::StoppedByOperator { immediate: true },
                Err(Halt::Gone) => return,
            };
            outcome_tx.send_replace(Some(outcome));
        });
        Ok(Box::new(Scripted {
            dir: self.root.join(&id),
            id,
            requests,
            status: status_rx,
            outcome: outcome_rx,
        }))
    }

    fn resume(
        &self,
        _dir: &Path,
        _events: EventSink,
    ) -> Result<Box<dyn CampaignHandle>, StartError> {
        Err(StartError::Refused(
            "scripted backend: nothing to resume".into(),
        ))
    }

    fn find_interrupted(&self) -> Result<Option<Interrupted>, String> {
        Ok(None)
    }

    fn abandon(&self, dir: &Path) -> Result<(), StartError> {
        Err(StartError::Refused(format!(
            "{}: the scripted backend leaves nothing unfinished",
            dir.display()
        )))
    }
}

/// A daemon on a fresh socket, served on a runtime of its own (so that a daemon that blocked its
/// runtime could not block the test's); dropping `stop` shuts it down.
struct TestDaemon {
    dir: PathBuf,
    socket: PathBuf,
    stop: Option<oneshot::Sender<()>>,
    served: Option<std::thread::JoinHandle<()>>,
    run_end: Arc<Notify>,
    gate: Arc<LoadGate>,
}

async fn start_daemon(name: &str, group: Option<&str>) -> TestDaemon {
    let dir = support::scratch(name);
    // Other uids must be able to reach the socket file for the access test to mean anything.
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    let socket = dir.join("rigd.sock");
    let run_end = Arc::new(Notify::new());
    let gate = Arc::new(LoadGate::default());
    let backend = ScriptedBackend {
        root: dir.join("campaigns"),
        run_end: run_end.clone(),
        gate: gate.clone(),
    };
    let daemon = Daemon::new(Box::new(backend), dir.clone());
    let listen = Listen {
        socket: socket.clone(),
        socket_group: group.map(str::to_string),
        tcp: None,
        caps: ConnectionCaps::for_this_process(false).unwrap(),
    };
    let (stop, stopped) = oneshot::channel::<()>();
    let served = std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        runtime
            .block_on(serve_until(daemon, listen, async move {
                let _ = stopped.await;
                "test"
            }))
            .unwrap();
    });
    // Ready when it answers: the socket file exists a moment before its mode and group are set.
    let client = Client::new(&socket);
    let end = tokio::time::Instant::now() + LIVENESS;
    loop {
        match client
            .request_raw(Method::GET, "/status", None, vec![])
            .await
        {
            Ok(_) => break,
            Err(e) => assert!(
                tokio::time::Instant::now() < end,
                "the in-process daemon does not answer GET /status on {} within {LIVENESS:?}: {e}",
                socket.display()
            ),
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    TestDaemon {
        dir,
        socket,
        stop: Some(stop),
        served: Some(served),
        run_end,
        gate,
    }
}

impl TestDaemon {
    async fn shut_down(mut self) {
        let _ = self.stop.take().unwrap().send(());
        let served = self.served.take().unwrap();
        tokio::time::timeout(LIVENESS, tokio::task::spawn_blocking(move || served.join()))
            .await
            .expect("the daemon shuts down (liveness limit)")
            .unwrap()
            .unwrap();
        assert!(!self.socket.exists(), "the socket file is removed at exit");
        let _ = std::fs::remove_dir_all(&self.dir);
    }

    fn client(&self) -> Client {
        Client::new(&self.socket)
    }

    /// Ends the scripted campaign's current run (or its next one, if none is going).
    fn end_run(&self) {
        self.run_end.notify_one();
    }
}

/// Runs the client binary (off the runtime's threads).
async fn rigd(socket: &Path, args: &[&str]) -> Output {
    let (socket, args): (PathBuf, Vec<String>) = (
        socket.to_path_buf(),
        args.iter().map(|s| s.to_string()).collect(),
    );
    tokio::task::spawn_blocking(move || {
        Command::new(RIGD)
            .args(&args)
            .arg("--socket")
            .arg(&socket)
            .output()
            .unwrap()
    })
    .await
    .unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Polls the daemon's status until `pred` holds; the deadline is a liveness limit.
async fn wait_status(
    client: &Client,
    what: &str,
    pred: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let end = tokio::time::Instant::now() + LIVENESS;
    loop {
        let s: serde_json::Value = client
            .request(Method::GET, "/status", None, vec![])
            .await
            .unwrap();
        if pred(&s) {
            return s;
        }
        assert!(
            tokio::time::Instant::now() < end,
            "{what} not reached within {LIVENESS:?}; the last status: {s:#}"
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

async fn wait_phase(client: &Client, phase: &str) -> serde_json::Value {
    wait_status(client, &format!("phase {phase}"), |s| {
        s["campaign"]["status"]["phase"]["phase"] == phase
    })
    .await
}

/// `rigd watch <args>` started, once it has said (its first line) that it is subscribed: every
/// event from now on reaches it. Its first line, and a task giving its exit status and the whole
/// output (stdout, then stderr) when it ends.
async fn watching(
    socket: &Path,
    args: &[&str],
) -> (
    String,
    tokio::task::JoinHandle<(std::process::ExitStatus, String)>,
) {
    let mut child = Command::new(RIGD)
        .args(args)
        .arg("--socket")
        .arg(socket)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let (first_tx, first_rx) = oneshot::channel();
    let rest = tokio::task::spawn_blocking(move || {
        let mut first = String::new();
        let _ = stdout.read_line(&mut first);
        let _ = first_tx.send(first.clone());
        let mut text = first;
        let _ = stdout.read_to_string(&mut text);
        let _ = child.stderr.take().unwrap().read_to_string(&mut text);
        (child.wait().unwrap(), text)
    });
    let first = tokio::time::timeout(LIVENESS, first_rx)
        .await
        .expect("rigd watch says it is subscribed (liveness limit)")
        .unwrap();
    (first, rest)
}

/// One HTTP answer read off a raw connection: up to the end of its head and its
/// `Content-Length` of body (one read may return only a part), or the connection's end.
async fn read_answer(s: &mut tokio::net::UnixStream) -> String {
    use tokio::io::AsyncReadExt;
    let mut answer = Vec::new();
    let mut buf = vec![0u8; 4096];
    loop {
        let text = String::from_utf8_lossy(&answer).into_owned();
        if let Some(head_end) = text.find("\r\n\r\n") {
            let length = text[..head_end].lines().find_map(|l| {
                let (name, value) = l.split_once(':')?;
                name.eq_ignore_ascii_case("content-length")
                    .then(|| value.trim().parse::<usize>().ok())
                    .flatten()
            });
            if length.is_some_and(|n| answer.len() >= head_end + 4 + n) {
                return text;
            }
        }
        let n = tokio::time::timeout(LIVENESS, s.read(&mut buf))
            .await
            .expect("the daemon answers (liveness limit)")
            .unwrap();
        if n == 0 {
            return text;
        }
        answer.extend_from_slice(&buf[..n]);
    }
}

/// method, path, content type, body, expected status, expected part of the message.
type Case = (
    Method,
    &'static str,
    Option<&'static str>,
    Vec<u8>,
    StatusCode,
    &'static str,
);

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_requests_get_4xx_and_the_daemon_keeps_running() {
    let d = start_daemon("malformed", None).await;
    let c = d.client();
    let json = Some("application/json");
    let toml = Some("application/toml");
    let cases: Vec<Case> = vec![
        (
            Method::POST,
            "/campaigns",
            json,
            b"{\"plan\": ".to_vec(),
            StatusCode::BAD_REQUEST,
            "EOF while parsing",
        ),
        (
            Method::POST,
            "/campaigns",
            json,
            b"{\"plan\": \"x\", \"force\": true}".to_vec(),
            StatusCode::BAD_REQUEST,
            "unknown field `force`",
        ),
        (
            Method::POST,
            "/campaigns",
            json,
            b"{\"plan\": 3}".to_vec(),
            StatusCode::BAD_REQUEST,
            "invalid type",
        ),
        (
            Method::POST,
            "/campaigns",
            Some("image/png"),
            b"x".to_vec(),
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "image/png",
        ),
        (
            Method::POST,
            "/campaigns",
            None,
            b"x".to_vec(),
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "no Content-Type",
        ),
        (
            Method::POST,
            "/campaigns",
            toml,
            vec![0xff, 0xfe],
            StatusCode::BAD_REQUEST,
            "not UTF-8",
        ),
        (
            Method::POST,
            "/campaigns",
            toml,
            b"[campaign]\nname = \n".to_vec(),
            StatusCode::UNPROCESSABLE_ENTITY,
            "line 2, column 8",
        ),
        (
            Method::POST,
            "/campaigns",
            toml,
            b"[campaign]\nrepeats = 2\n".to_vec(),
            StatusCode::UNPROCESSABLE_ENTITY,
            "campaign.name: missing",
        ),
        (
            Method::POST,
            "/campaigns/current/confirm",
            json,
            b"{\"variant\": \"v1\", \"x\": 1}".to_vec(),
            StatusCode::BAD_REQUEST,
            "unknown field `x`",
        ),
        (
            Method::POST,
            "/campaigns/current/pause",
            json,
            b"{\"now\": true}".to_vec(),
            StatusCode::BAD_REQUEST,
            "unknown field(s) `now`",
        ),
        (
            Method::POST,
            "/campaigns/current/pause",
            None,
            vec![],
            StatusCode::CONFLICT,
            "no campaign is running",
        ),
        (
            Method::GET,
            "/campaigns/current/abort",
            None,
            vec![],
            StatusCode::METHOD_NOT_ALLOWED,
            "GET is not allowed",
        ),
        (
            Method::GET,
            "/nothing/here",
            None,
            vec![],
            StatusCode::NOT_FOUND,
            "/nothing/here",
        ),
    ];
    for (method, path, ct, body, want, message) in cases {
        let (status, bytes) = c.request_raw(method.clone(), path, ct, body).await.unwrap();
        let answer: serde_json::Value = serde_json::from_slice(&bytes)
            .unwrap_or_else(|e| panic!("{method} {path}: not JSON ({e}): {bytes:?}"));
        let error = answer["error"].as_str().unwrap_or_default();
        assert_eq!(status, want, "{method} {path}: {error}");
        assert!(
            error.contains(message),
            "{method} {path}: `{error}` lacks `{message}`"
        );
        // Still alive and answering after each.
        let (ok, _) = c
            .request_raw(Method::GET, "/status", None, vec![])
            .await
            .unwrap();
        assert_eq!(ok, StatusCode::OK);
    }
    // A body declared larger than the limit is refused before it is read (raw request: the
    // answer comes while the client is still sending, which an ordinary client may not read).
    let raw = {
        use tokio::io::AsyncWriteExt;
        let mut s = tokio::net::UnixStream::connect(&d.socket).await.unwrap();
        let head = format!(
            "POST /campaigns HTTP/1.1\r\nHost: rigd\r\nContent-Type: application/toml\r\nContent-Length: {}\r\n\r\n#",
            MAX_BODY_BYTES + 1
        );
        s.write_all(head.as_bytes()).await.unwrap();
        read_answer(&mut s).await
    };
    assert!(raw.starts_with("HTTP/1.1 413"), "{raw}");
    assert!(raw.contains("262144 byte limit"), "{raw}");
    // A chunked body with no Content-Length is cut off at the limit too.
    let raw = {
        use tokio::io::AsyncWriteExt;
        let mut s = tokio::net::UnixStream::connect(&d.socket).await.unwrap();
        s.write_all(b"POST /campaigns HTTP/1.1\r\nHost: rigd\r\nContent-Type: application/toml\r\nTransfer-Encoding: chunked\r\n\r\n").await.unwrap();
        // Exactly one byte over the limit and no terminating chunk: the daemon has read all that
        // was sent when it answers, so the answer is not lost to a reset.
        let chunk = vec![b'#'; MAX_BODY_BYTES / 4];
        for part in [&chunk[..], &chunk[..], &chunk[..], &chunk[..], b"#"] {
            s.write_all(format!("{:x}\r\n", part.len()).as_bytes())
                .await
                .unwrap();
            s.write_all(part).await.unwrap();
            s.write_all(b"\r\n").await.unwrap();
        }
        read_answer(&mut s).await
    };
    assert!(raw.starts_with("HTTP/1.1 413"), "{raw}");
    // Garbage that is not HTTP at all does not take the daemon down.
    {
        use tokio::io::AsyncWriteExt;
        let mut s = tokio::net::UnixStream::connect(&d.socket).await.unwrap();
        s.write_all(b"\x00\x01\x02 not http\r\n\r\n").await.unwrap();
    }
    let (ok, _) = c
        .request_raw(Method::GET, "/status", None, vec![])
        .await
        .unwrap();
    assert_eq!(ok, StatusCode::OK);
    d.shut_down().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_cli_client_drives_a_campaign() {
    let d = start_daemon("cli", None).await;
    let plan = d.dir.join("plan.toml");
    std::fs::write(&plan, "[campaign]\nname = \"c1\"\n").unwrap();
    let bad_plan = d.dir.join("bad.toml");
    std::fs::write(&bad_plan, "[campaign]\nname = [\n").unwrap();

    let out = rigd(&d.socket, &["start", bad_plan.to_str().unwrap()]).await;
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("422"), "{}", text(&out));

    // watch, started (subscribed) before the campaign, follows it to its end.
    let (first, watch) = watching(&d.socket, &["watch", "--follow"]).await;
    assert_eq!(
        first.trim_end(),
        "watching the daemon: no campaign is running now"
    );

    let out = rigd(&d.socket, &["start", plan.to_str().unwrap()]).await;
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("campaign c1 started"), "{}", text(&out));
    let out = rigd(&d.socket, &["start", plan.to_str().unwrap()]).await;
    assert_eq!(
        out.status.code(),
        Some(1),
        "a second campaign is a conflict: {}",
        text(&out)
    );
    assert!(text(&out).contains("is running"), "{}", text(&out));

    wait_phase(&d.client(), "awaiting_confirmation").await;
    let out = rigd(&d.socket, &["status"]).await;
    assert!(
        text(&out).contains("waiting for `v1` to be fitted") && text(&out).contains("rigd confirm"),
        "{}",
        text(&out)
    );
    let out = rigd(&d.socket, &["confirm", "v2"]).await;
    assert!(
        !out.status.success() && text(&out).contains("waiting for `v1`"),
        "{}",
        text(&out)
    );
    let out = rigd(&d.socket, &["confirm"]).await;
    assert!(
        out.status.success() && text(&out).contains("variant v1 confirmed"),
        "{}",
        text(&out)
    );

    // Run 0 goes until the test ends it: the pause is asked for mid-run, for its end.
    let running = wait_phase(&d.client(), "running").await;
    assert_eq!(running["campaign"]["status"]["phase"]["run"], "run-0");
    let out = rigd(&d.socket, &["pause"]).await;
    assert!(out.status.success(), "{}", text(&out));
    d.end_run();
    let paused = wait_phase(&d.client(), "paused").await;
    assert_eq!(paused["campaign"]["status"]["completed"], 1);
    let out = rigd(&d.socket, &["resume"]).await;
    assert!(
        out.status.success() && text(&out).contains("resumed"),
        "{}",
        text(&out)
    );
    // Run 1 is going, and goes on until the abort.
    let running = wait_phase(&d.client(), "running").await;
    assert_eq!(running["campaign"]["status"]["phase"]["run"], "run-1");
    let out = rigd(&d.socket, &["abort"]).await;
    assert!(
        out.status.success() && text(&out).contains("stopping the current run"),
        "{}",
        text(&out)
    );

    let ended = wait_status(&d.client(), "the campaign's end", |s| {
        s["campaign"]["active"] == false
    })
    .await;
    assert_eq!(
        ended["campaign"]["outcome"]["result"],
        "stopped_by_operator"
    );
    let out = rigd(&d.socket, &["status", "--json"]).await;
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["campaign"]["id"], "c1");

    d.shut_down().await;
    let (watched, w) = tokio::time::timeout(LIVENESS, watch)
        .await
        .expect("rigd watch ends with the daemon (liveness limit)")
        .unwrap();
    assert!(watched.success(), "{w}");
    // The journal lines as `rigd watch` describes them (a run's start shows on the progress bar,
    // not as a line).
    for expected in [
        "campaign c1 started in ",
        "variant `v1` fitted (confirmed by the technician)",
        "FAILED (attempt 1): aborted by the operator; the campaign stops",
        "campaign ended: stopped by the operator (the current run was stopped safely)",
    ] {
        assert!(w.contains(expected), "watch output lacks {expected}:\n{w}");
    }
    // Text for people, not the API's JSON (`rigd watch --json` gives that).
    assert!(!w.contains('{'), "JSON in rigd watch's text:\n{w}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_outside_the_group_is_refused_by_the_kernel() {
    let root = nix::unistd::geteuid().is_root();
    if !root {
        eprintln!("not root: cannot run a client as another uid; the check is skipped");
        return;
    }
    // The socket belongs to root:nogroup (65534), 0660.
    let d = start_daemon("access", Some("nogroup")).await;
    use std::os::unix::fs::MetadataExt;
    let meta = std::fs::symlink_metadata(&d.socket).unwrap();
    assert_eq!(meta.mode() & 0o777, 0o660);
    assert_eq!(meta.gid(), 65534);
    let as_user = |uid: u32, gid: u32| {
        let socket = d.socket.clone();
        tokio::task::spawn_blocking(move || {
            Command::new(RIGD)
                .args(["status", "--socket"])
                .arg(&socket)
                .uid(uid)
                .gid(gid)
                .output()
                .unwrap()
        })
    };
    // uid 65533, gid 65533: neither owner nor group: EACCES from connect(2).
    let out = as_user(65533, 65533).await.unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("permission denied"), "{}", text(&out));
    // The same uid in the socket's group gets in.
    let out = as_user(65533, 65534).await.unwrap();
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("bench scripted"), "{}", text(&out));
    d.shut_down().await;
}

/// Finding 1: a plan's load runs off the daemon's runtime and outside its lock. While one is held
/// (as a slow disk would hold it), `GET /status` answers, a second start is told one is under way,
/// and the held start then completes.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_daemon_answers_while_a_plan_loads() {
    let d = start_daemon("held", None).await;
    let c = d.client();
    let held = tokio::spawn({
        let c = d.client();
        async move {
            c.request_raw(
                Method::POST,
                "/campaigns",
                Some("application/toml"),
                b"[campaign]\nname = \"held\"\n".to_vec(),
            )
            .await
            .unwrap()
        }
    });
    let gate = d.gate.clone();
    tokio::task::spawn_blocking(move || gate.wait_begun())
        .await
        .unwrap();
    // The load is under way and stays so until the gate opens: these must answer meanwhile.
    let answer = |path: &'static str, body: &'static [u8]| {
        let c = d.client();
        async move {
            let method = if body.is_empty() {
                Method::GET
            } else {
                Method::POST
            };
            let ct = (!body.is_empty()).then_some("application/toml");
            tokio::time::timeout(LIVENESS, c.request_raw(method, path, ct, body.to_vec()))
                .await
                .unwrap_or_else(|_| panic!("{path} does not answer while a plan loads"))
                .unwrap()
        }
    };
    let (status, body) = answer("/status", b"").await;
    assert_eq!(status, StatusCode::OK);
    let body: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(body["campaign"], serde_json::Value::Null, "{body:#}");
    let (status, body) = answer("/campaigns", b"[campaign]\nname = \"c2\"\n").await;
    assert_eq!(status, StatusCode::CONFLICT);
    assert!(
        String::from_utf8_lossy(&body).contains("a start of a campaign is under way"),
        "{}",
        String::from_utf8_lossy(&body)
    );
    d.gate.open();
    let (status, body) = tokio::time::timeout(LIVENESS, held)
        .await
        .expect("the held start answers once its load ends")
        .unwrap();
    assert_eq!(
        status,
        StatusCode::CREATED,
        "{}",
        String::from_utf8_lossy(&body)
    );
    wait_phase(&c, "awaiting_confirmation").await;
    rigd(&d.socket, &["abort"]).await;
    wait_status(&c, "the abort", |s| s["campaign"]["active"] == false).await;
    d.shut_down().await;
}
