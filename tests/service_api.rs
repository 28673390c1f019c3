//! The control API and the CLI client against a daemon served in-process on a temporary socket,
//! with a scripted campaign backend (runs are timers, so the API's own behaviour is tested apart
//! from the campaign runner; tests/service_campaign.rs runs the real one): malformed requests get clear 4xx answers and the daemon keeps answering; the
//! `rigd` client binary drives a campaign through start, watch, confirm, pause, resume and abort;
//! a client outside the socket's group is refused by the kernel (when the tests run as root).

use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use hyper::{Method, StatusCode};
use rigd::service::api::{ApiEvent, Interrupted, MAX_BODY_BYTES, event_kind};
use rigd::service::client::Client;
use rigd::service::server::{Listen, serve_until};
use rigd::service::{Backend, CampaignHandle, Daemon, EventSink, StartError};
use tokio::sync::{oneshot, watch};

const RIGD: &str = env!("CARGO_BIN_EXE_rigd");

/// What the scripted campaign's operator asked.
#[derive(Debug, Default, Clone)]
struct Requests {
    confirmed: bool,
    pause: bool,
    abort: bool,
}

/// A campaign of `total` runs of `run_ms` each that waits for variant `v1` to be confirmed.
struct Scripted {
    id: String,
    dir: PathBuf,
    requests: Arc<Mutex<Requests>>,
    status: watch::Receiver<serde_json::Value>,
    outcome: watch::Receiver<Option<serde_json::Value>>,
}

impl CampaignHandle for Scripted {
    fn id(&self) -> String {
        self.id.clone()
    }
    fn dir(&self) -> PathBuf {
        self.dir.clone()
    }
    fn status(&self) -> serde_json::Value {
        self.status.borrow().clone()
    }
    fn confirm(&self, variant: Option<&str>) -> Result<String, String> {
        let phase = self.status.borrow()["phase"]["phase"].clone();
        if phase != "awaiting_confirmation" {
            return Err("not waiting for a confirmation".into());
        }
        match variant {
            Some(v) if v != "v1" => Err(format!("waiting for `v1`, not `{v}`")),
            _ => {
                self.requests.lock().unwrap().confirmed = true;
                Ok("v1".into())
            }
        }
    }
    fn pause(&self) {
        self.requests.lock().unwrap().pause = true;
    }
    fn resume(&self) {
        self.requests.lock().unwrap().pause = false;
    }
    fn abort(&self) {
        self.requests.lock().unwrap().abort = true;
    }
    fn outcome(&self) -> watch::Receiver<Option<serde_json::Value>> {
        self.outcome.clone()
    }
}

struct ScriptedBackend {
    root: PathBuf,
    run_ms: u64,
}

/// A status snapshot as the runner's `CampaignStatus` serializes it (the clients read it back).
fn status(id: &str, completed: u32, phase: serde_json::Value) -> serde_json::Value {
    serde_json::json!({
        "campaign": id, "total_runs": 3, "completed": completed, "skipped": 0, "phase": phase,
        "eta_s": 30.0, "pause_requested": false, "stop_requested": "none",
    })
}

impl Backend for ScriptedBackend {
    fn bench(&self) -> String {
        "scripted".into()
    }

    fn start(
        &self,
        plan_toml: &str,
        _source: &str,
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
        let requests = Arc::new(Mutex::new(Requests::default()));
        let (status_tx, status_rx) =
            watch::channel(status(&id, 0, serde_json::json!({"phase": "starting"})));
        let (outcome_tx, outcome_rx) = watch::channel(None);
        let (req, run_ms, cid) = (requests.clone(), self.run_ms, id.clone());
        tokio::spawn(async move {
            let publish = |s: serde_json::Value| {
                status_tx.send_replace(s.clone());
                let _ = events.send(ApiEvent {
                    kind: event_kind::STATUS,
                    data: s,
                });
            };
            let journal = |event: &str| {
                let _ = events.send(ApiEvent {
                    kind: event_kind::JOURNAL,
                    data: serde_json::json!({"t": "now", "event": event}),
                });
            };
            publish(status(
                &cid,
                0,
                serde_json::json!({"phase": "awaiting_confirmation", "variant": "v1", "suspension": "v1.toml"}),
            ));
            let finish = |outcome: &str| {
                outcome_tx.send_replace(Some(serde_json::json!(outcome)));
            };
            loop {
                if req.lock().unwrap().abort {
                    return finish("stopped_by_operator");
                }
                if req.lock().unwrap().confirmed {
                    journal("variant_confirmed");
                    break;
                }
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
            for n in 0..3 {
                while req.lock().unwrap().pause {
                    publish(status(&cid, n, serde_json::json!({"phase": "paused"})));
                    if req.lock().unwrap().abort {
                        return finish("stopped_by_operator");
                    }
                    tokio::time::sleep(Duration::from_millis(10)).await;
                }
                publish(status(
                    &cid,
                    n,
                    serde_json::json!({
                        "phase": "running", "run": format!("run-{n}"), "attempt": 1, "index": n,
                        "state": {"step": "excitation", "t_s": 1.0, "total_s": 2.0},
                    }),
                ));
                journal("run_started");
                for _ in 0..run_ms / 10 {
                    if req.lock().unwrap().abort {
                        journal("run_failed");
                        return finish("stopped_by_operator");
                    }
                    tokio::time::sleep(Duration::from_millis(10)).await;
                }
                journal("run_done");
            }
            publish(status(
                &cid,
                3,
                serde_json::json!({"phase": "finished", "outcome": "completed"}),
            ));
            finish("completed");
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

/// A daemon on a fresh socket; dropping `stop` shuts it down.
struct TestDaemon {
    dir: PathBuf,
    socket: PathBuf,
    stop: Option<oneshot::Sender<()>>,
    served: tokio::task::JoinHandle<()>,
}

async fn start_daemon(name: &str, run_ms: u64, group: Option<&str>) -> TestDaemon {
    let dir = std::env::temp_dir().join(format!("rigd-service-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // Other uids must be able to reach the socket file for the access test to mean anything.
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    let socket = dir.join("rigd.sock");
    let backend = ScriptedBackend {
        root: dir.join("campaigns"),
        run_ms,
    };
    let daemon = Daemon::new(Box::new(backend), dir.clone());
    let listen = Listen {
        socket: socket.clone(),
        socket_group: group.map(str::to_string),
        tcp: None,
    };
    let (stop, stopped) = oneshot::channel::<()>();
    let served = tokio::spawn(async move {
        serve_until(daemon, listen, async move {
            let _ = stopped.await;
            "test"
        })
        .await
        .unwrap();
    });
    // Ready when it answers: the socket file exists a moment before its mode and group are set.
    let client = Client::new(&socket);
    for _ in 0..200 {
        if client
            .request_raw(Method::GET, "/status", None, vec![])
            .await
            .is_ok()
        {
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    TestDaemon {
        dir,
        socket,
        stop: Some(stop),
        served,
    }
}

impl TestDaemon {
    async fn shut_down(mut self) {
        let _ = self.stop.take().unwrap().send(());
        tokio::time::timeout(Duration::from_secs(10), self.served)
            .await
            .unwrap()
            .unwrap();
        assert!(!self.socket.exists(), "the socket file is removed at exit");
        let _ = std::fs::remove_dir_all(&self.dir);
    }

    fn client(&self) -> Client {
        Client::new(&self.socket)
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

async fn wait_phase(client: &Client, phase: &str) {
    for _ in 0..500 {
        let s: serde_json::Value = client
            .request(Method::GET, "/status", None, vec![])
            .await
            .unwrap();
        if s["campaign"]["status"]["phase"]["phase"] == phase {
            return;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    panic!("phase {phase} never reached");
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
    let d = start_daemon("malformed", 50, None).await;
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
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        let mut s = tokio::net::UnixStream::connect(&d.socket).await.unwrap();
        let head = format!(
            "POST /campaigns HTTP/1.1\r\nHost: rigd\r\nContent-Type: application/toml\r\nContent-Length: {}\r\n\r\n#",
            MAX_BODY_BYTES + 1
        );
        s.write_all(head.as_bytes()).await.unwrap();
        let mut answer = vec![0u8; 4096];
        let n = s.read(&mut answer).await.unwrap();
        String::from_utf8_lossy(&answer[..n]).into_owned()
    };
    assert!(raw.starts_with("HTTP/1.1 413"), "{raw}");
    assert!(raw.contains("262144 byte limit"), "{raw}");
    // A chunked body with no Content-Length is cut off at the limit too.
    let raw = {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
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
        let mut answer = vec![0u8; 4096];
        let n = s.read(&mut answer).await.unwrap();
        String::from_utf8_lossy(&answer[..n]).into_owned()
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
    let d = start_daemon("cli", 300, None).await;
    let plan = d.dir.join("plan.toml");
    std::fs::write(&plan, "[campaign]\nname = \"c1\"\n").unwrap();
    let bad_plan = d.dir.join("bad.toml");
    std::fs::write(&bad_plan, "[campaign]\nname = [\n").unwrap();

    let out = rigd(&d.socket, &["start", bad_plan.to_str().unwrap()]).await;
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("422"), "{}", text(&out));

    // watch, started before the campaign, follows it to its end.
    let watch = {
        let socket = d.socket.clone();
        tokio::spawn(async move { rigd(&socket, &["watch", "--follow"]).await })
    };
    tokio::time::sleep(Duration::from_millis(200)).await;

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

    wait_phase(&d.client(), "running").await;
    let out = rigd(&d.socket, &["pause"]).await;
    assert!(out.status.success(), "{}", text(&out));
    wait_phase(&d.client(), "paused").await;
    let out = rigd(&d.socket, &["resume"]).await;
    assert!(
        out.status.success() && text(&out).contains("resumed"),
        "{}",
        text(&out)
    );
    wait_phase(&d.client(), "running").await;
    let out = rigd(&d.socket, &["abort"]).await;
    assert!(
        out.status.success() && text(&out).contains("stopping the current run"),
        "{}",
        text(&out)
    );

    let mut ended = false;
    for _ in 0..300 {
        let s: serde_json::Value = d
            .client()
            .request(Method::GET, "/status", None, vec![])
            .await
            .unwrap();
        if s["campaign"]["active"] == false {
            assert_eq!(s["campaign"]["outcome"], "stopped_by_operator");
            ended = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    assert!(ended);
    tokio::time::sleep(Duration::from_millis(100)).await;
    let out = rigd(&d.socket, &["status", "--json"]).await;
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["campaign"]["id"], "c1");

    d.shut_down().await;
    let watched = watch.await.unwrap();
    let w = text(&watched);
    for expected in [
        "campaign started",
        "variant_confirmed",
        "run_started",
        "run_failed",
        "campaign ended: \"stopped_by_operator\"",
    ] {
        assert!(w.contains(expected), "watch output lacks {expected}:\n{w}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_outside_the_group_is_refused_by_the_kernel() {
    let root = nix::unistd::geteuid().is_root();
    if !root {
        eprintln!("not root: cannot run a client as another uid; the check is skipped");
        return;
    }
    // The socket belongs to root:nogroup (65534), 0660.
    let d = start_daemon("access", 50, Some("nogroup")).await;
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
