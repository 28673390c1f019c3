//! `rigd start|status|watch|confirm|pause|resume|abort`: the CLI client of the daemon's control
//! API (`rigd serve`), over its Unix socket (`--socket`, else `$RIGD_SOCKET`, else
//! `/run/rigd/rigd.sock`). Exit codes: 0 done, 1 the daemon could not be reached or failed, 2 the
//! daemon refused the request as bad input (a plan with errors, a malformed request).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use hyper::Method;

use crate::campaign::Phase;
use crate::campaign::utc::rfc3339_ns;
use crate::cli::describe::{
    duration_text, journal_line, outcome_text, phase_text, runs_bar, status_text,
};
use crate::cli::exit;
use crate::service::api::{
    ApiEvent, ConfirmRequest, ResumeAnswer, StartRequest, Started, Status, event_kind,
};
use crate::service::client::{Client, ClientError, Received, socket_path};

/// The client verbs' `--socket` option.
#[derive(Debug, Clone, clap::Args)]
pub struct SocketArg {
    /// The daemon's control socket [default: $RIGD_SOCKET, else /run/rigd/rigd.sock].
    #[arg(long, global = true)]
    pub socket: Option<PathBuf>,
}

/// The client verbs' `--json` option.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct JsonArg {
    /// Print the daemon's answer as JSON on stdout (schema: docs/cli-json.md) instead of text;
    /// errors still go to stderr.
    #[arg(long)]
    pub json: bool,
}

/// `rigd watch --json`: one line per event of the daemon's stream, its kind and its data as the
/// daemon sent them (docs/api.md, `GET /events`; [`ApiEvent::parse`] reads a line's pair back).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WatchLine {
    /// The event's kind (`daemon_status`, `status`, `journal`, `campaign_started`,
    /// `campaign_ended`, `lagged`).
    pub event: String,
    /// Its data.
    pub data: serde_json::Value,
}

/// The client verbs, flattened into `rigd`'s subcommands.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum ClientCommand {
    /// Start a campaign on the daemon from a plan file (its contents are sent).
    Start {
        /// The campaign plan (TOML), e.g. rig-configs/campaigns/paper-protocol.toml; its paths are
        /// resolved next to it if the daemon can read that folder, else under the daemon's
        /// `<rig config dir>/campaigns/` (docs/api.md).
        plan: PathBuf,
        /// `--json`: the daemon's answer.
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Show the daemon's status: the campaign, its phase, an unfinished campaign to resume.
    Status {
        /// `--json`: the daemon's `GET /status` answer as it sent it.
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Follow the current campaign live (progress and events) until it ends.
    Watch {
        /// Keep following after the campaign ends (through later campaigns).
        #[arg(long)]
        follow: bool,
        /// `--json`: one JSON object per event, as the daemon sent it (JSON Lines).
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Confirm that the variant the campaign waits for is fitted.
    Confirm {
        /// The variant fitted; refused unless it is the one awaited (default: the one awaited).
        variant: Option<String>,
        /// `--json`: the daemon's answer.
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Pause the campaign at the end of the current run.
    Pause {
        /// `--json`: the daemon's answer.
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Resume a paused campaign, or continue the unfinished one the daemon found.
    Resume {
        /// `--json`: the daemon's answer.
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Stop the current run safely now and stop the campaign (it stays resumable).
    Abort {
        /// `--json`: the daemon's answer.
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Give up the unfinished campaign the daemon offers for resume, so that a new one can start
    /// (its folder and journal stay; `rigd campaign resume <folder>` can still continue it).
    Abandon {
        /// `--json`: the daemon's answer.
        #[command(flatten)]
        output: JsonArg,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
}

/// Runs a client verb on a small runtime of its own.
pub fn run(cmd: ClientCommand) -> ExitCode {
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("rigd: cannot start the async runtime: {e}");
            return ExitCode::from(exit::EXIT_RUNTIME);
        }
    };
    match runtime.block_on(execute(cmd, &mut rig_core::stdout::stdout())) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rigd: {e}");
            ExitCode::from(exit::of_client(&e))
        }
    }
}

fn socket_of(cmd: &ClientCommand) -> PathBuf {
    let s = match cmd {
        ClientCommand::Start { socket, .. }
        | ClientCommand::Status { socket, .. }
        | ClientCommand::Watch { socket, .. }
        | ClientCommand::Confirm { socket, .. }
        | ClientCommand::Pause { socket, .. }
        | ClientCommand::Resume { socket, .. }
        | ClientCommand::Abort { socket, .. }
        | ClientCommand::Abandon { socket, .. } => socket.socket.clone(),
    };
    socket_path(s)
}

/// Executes `cmd`, writing what the user reads to `out`.
pub async fn execute(cmd: ClientCommand, out: &mut dyn Write) -> Result<(), ClientError> {
    let client = Client::new(socket_of(&cmd));
    let w = |out: &mut dyn Write, text: String| {
        let _ = write!(out, "{text}");
    };
    // An answer as text for people, or as its JSON document.
    let answer = |json: JsonArg, value: &dyn erased::Json, text: String| {
        if json.json {
            value.document()
        } else {
            format!("{text}\n")
        }
    };
    match cmd {
        ClientCommand::Start { plan, output, .. } => {
            let max_bytes = rig_core::input_file::CONFIG_MAX_BYTES;
            let text =
                rig_core::input_file::read_to_string(&plan, max_bytes).map_err(|source| {
                    ClientError::ReadPlan {
                        path: plan.clone(),
                        source,
                    }
                })?;
            // Named absolutely: the daemon resolves the plan's relative paths against its folder
            // when it can read it there (docs/api.md).
            let source = crate::campaign::plan_load::absolute(&plan);
            let started = client
                .start(&StartRequest {
                    plan: text,
                    source: Some(source.display().to_string()),
                })
                .await?;
            let text = started_text(&started);
            w(out, answer(output, &started, text));
        }
        ClientCommand::Status { output, .. } if output.json => {
            // The daemon's own text, as it sent it.
            let (status, bytes) = client
                .request_raw(Method::GET, "/status", None, Vec::new())
                .await?;
            if !status.is_success() {
                return Err(ClientError::Refused {
                    status,
                    message: String::from_utf8_lossy(&bytes).into_owned(),
                });
            }
            let mut text = String::from_utf8_lossy(&bytes).into_owned();
            if !text.ends_with('\n') {
                text.push('\n');
            }
            w(out, text);
        }
        ClientCommand::Status { .. } => {
            w(out, format!("{}\n", render_status(&client.status().await?)))
        }
        ClientCommand::Watch { follow, output, .. } => {
            watch(&client, follow, output.json, out).await?
        }
        ClientCommand::Confirm {
            variant, output, ..
        } => {
            let a = client.confirm(&ConfirmRequest { variant }).await?;
            w(out, answer(output, &a, a.message.clone()));
        }
        ClientCommand::Pause { output, .. } => {
            let a = client.pause().await?;
            w(out, answer(output, &a, a.message.clone()));
        }
        ClientCommand::Abort { output, .. } => {
            let a = client.abort().await?;
            w(out, answer(output, &a, a.message.clone()));
        }
        ClientCommand::Abandon { output, .. } => {
            let a = client.abandon().await?;
            w(out, answer(output, &a, a.message.clone()));
        }
        ClientCommand::Resume { output, .. } => {
            let resumed = client.resume().await?;
            let text = match &resumed {
                ResumeAnswer::Resumed(s) => format!(
                    "campaign {} resumed from its journal in {}",
                    s.id,
                    s.dir.display()
                ),
                ResumeAnswer::Unpaused(a) => a.message.clone(),
            };
            w(out, answer(output, &resumed, text));
        }
    }
    Ok(())
}

/// A value the client prints with `--json`, whatever its type.
mod erased {
    /// [`crate::cli::json::document`] behind a trait object.
    pub trait Json {
        /// The value as a JSON document.
        fn document(&self) -> String;
    }

    impl<T: serde::Serialize> Json for T {
        fn document(&self) -> String {
            crate::cli::json::document(self)
        }
    }
}

/// `campaign <id> started in <dir>` (or resumed).
fn started_text(s: &Started) -> String {
    let verb = if s.resumed { "resumed" } else { "started" };
    format!("campaign {} {verb} in {}", s.id, s.dir.display())
}

/// The status as a few lines for people.
pub fn render_status(s: &Status) -> String {
    let mut lines = vec![format!(
        "rigd {} (pid {}), bench {}, state {}",
        s.daemon.version,
        s.daemon.pid,
        s.daemon.bench,
        s.daemon.state_dir.display()
    )];
    match &s.campaign {
        Some(c) => {
            let status = &c.status;
            let state = if c.active { "active" } else { "ended" };
            lines.push(format!(
                "campaign {} ({state}): {}/{} runs done",
                c.id, status.completed, status.total_runs
            ));
            lines.push(format!("  phase: {}", phase_text(&status.phase)));
            if matches!(status.phase, Phase::AwaitingConfirmation { .. }) {
                lines.push("  confirm with `rigd confirm` once it is fitted".to_string());
            }
            if c.active {
                lines.push(format!(
                    "  time left: about {}",
                    duration_text(status.eta_s)
                ));
            }
            if let Some(o) = &c.outcome {
                lines.push(format!("  outcome: {}", outcome_text(o)));
            }
        }
        None => lines.push("no campaign started by this daemon".to_string()),
    }
    if let Some(i) = &s.interrupted {
        lines.push(format!(
            "unfinished campaign {} ({}/{} runs done){}: {}",
            i.id,
            i.completed_runs,
            i.total_runs,
            if i.resumable {
                ", resumable with `rigd resume`"
            } else {
                ", NOT resumable"
            },
            i.detail
        ));
    }
    lines.join("\n")
}

/// `rigd watch`: a progress bar from status events, one line per journal event; with `json`,
/// every event as a [`WatchLine`] instead. Its first line comes with the daemon's first event
/// (`daemon_status`), which the daemon sends once this stream is subscribed: it says what is
/// followed, and no later event is missed (a script or a test can wait for it before it starts
/// or steers a campaign). Without `follow` it ends with the campaign (at once when none runs),
/// and in any case once its reader has gone (`rigd watch | head`).
async fn watch(
    client: &Client,
    follow: bool,
    json: bool,
    out: &mut dyn Write,
) -> Result<(), ClientError> {
    let bar = if json {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(0)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} runs  {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut ended = false;
    // Lines go above the bar on a TTY; without one the bar hides itself and lines go to `out`
    // as they come (a log, a test).
    let mut emit = |line: String| {
        if bar.is_hidden() {
            let _ = writeln!(out, "{line}");
            let _ = out.flush();
        } else {
            bar.println(line);
        }
    };
    let streamed = client
        .events(|received| {
            let event = match received {
                Received::Event(event) => event,
                Received::Unreadable { kind, data, .. } if json => {
                    let data =
                        serde_json::from_str(&data).unwrap_or(serde_json::Value::String(data));
                    emit(
                        crate::cli::json::line(&WatchLine { event: kind, data })
                            .trim_end()
                            .to_string(),
                    );
                    return !rig_core::stdout::closed();
                }
                // A journal event this client does not know (a newer daemon): as it came.
                Received::Unreadable { kind, data, .. } if kind == event_kind::JOURNAL => {
                    emit(format!("journal: {data}"));
                    return !rig_core::stdout::closed();
                }
                Received::Unreadable { kind, data, error } => {
                    emit(format!("(unreadable {kind} event: {error}: {data})"));
                    return !rig_core::stdout::closed();
                }
            };
            let last = match &event {
                ApiEvent::DaemonStatus(status) => {
                    !follow && !status.campaign.as_ref().is_some_and(|c| c.active)
                }
                ApiEvent::CampaignEnded(_) => !follow,
                _ => false,
            };
            if json {
                let data = serde_json::from_str(&event.data_json()).unwrap_or_default();
                let line = WatchLine {
                    event: event.kind().to_string(),
                    data,
                };
                emit(crate::cli::json::line(&line).trim_end().to_string());
            } else if let Some(line) = watch_text(&event, follow, &bar) {
                emit(line);
            }
            // `rigd watch | head`: the reader has seen enough; following on would only end
            // with the campaign.
            if last || rig_core::stdout::closed() {
                ended = true;
                return false;
            }
            true
        })
        .await;
    // Cleared however the stream ended, an error included.
    bar.finish_and_clear();
    streamed?;
    if !ended && !json {
        let _ = writeln!(out, "the daemon closed the event stream");
    }
    Ok(())
}

/// The line `rigd watch` shows for `event` (a status moves `bar` instead).
fn watch_text(event: &ApiEvent, follow: bool, bar: &indicatif::ProgressBar) -> Option<String> {
    match event {
        ApiEvent::DaemonStatus(status) => {
            let campaign = status.campaign.as_ref().filter(|c| c.active);
            Some(match (campaign, follow) {
                (None, false) => "no campaign is running".to_string(),
                (None, true) => "watching the daemon: no campaign is running now".to_string(),
                (Some(c), false) => format!("watching campaign {}", c.id),
                (Some(c), true) => format!("watching the daemon: campaign {} is running", c.id),
            })
        }
        ApiEvent::Status(status) => {
            let (len, pos) = runs_bar(status);
            bar.set_length(len);
            bar.set_position(pos);
            bar.set_message(status_text(status));
            None
        }
        ApiEvent::Journal(entry) => {
            journal_line(&entry.event).map(|line| format!("{} {line}", rfc3339_ns(entry.t_unix_ns)))
        }
        ApiEvent::CampaignStarted(started) => Some(started_text(started)),
        ApiEvent::CampaignEnded(ended) => Some(match &ended.outcome {
            Some(o) => format!("campaign ended: {}", outcome_text(o)),
            None => "campaign ended (its outcome could not be read)".to_string(),
        }),
        ApiEvent::Lagged(l) => Some(format!(
            "({} events missed: this client fell behind)",
            l.missed
        )),
    }
}
