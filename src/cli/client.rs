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
use crate::cli::describe::{duration_text, journal_line, phase_text, status_text};
use crate::cli::exit;
use crate::service::api::{
    ApiEvent, CampaignOutcome, ConfirmRequest, ResumeAnswer, StartRequest, Status, event_kind,
};
use crate::service::client::{Client, ClientError, Received, socket_path};

/// The client verbs' `--socket` option.
#[derive(Debug, Clone, clap::Args)]
pub struct SocketArg {
    /// The daemon's control socket [default: $RIGD_SOCKET, else /run/rigd/rigd.sock].
    #[arg(long, global = true)]
    pub socket: Option<PathBuf>,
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
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Show the daemon's status: the campaign, its phase, an unfinished campaign to resume.
    Status {
        /// Print the raw JSON status.
        #[arg(long)]
        json: bool,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Follow the current campaign live (progress and events) until it ends.
    Watch {
        /// Keep following after the campaign ends (through later campaigns).
        #[arg(long)]
        follow: bool,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Confirm that the variant the campaign waits for is fitted.
    Confirm {
        /// The variant fitted; refused unless it is the one awaited (default: the one awaited).
        variant: Option<String>,
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Pause the campaign at the end of the current run.
    Pause {
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Resume a paused campaign, or continue the unfinished one the daemon found.
    Resume {
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Stop the current run safely now and stop the campaign (it stays resumable).
    Abort {
        /// The control socket to connect to.
        #[command(flatten)]
        socket: SocketArg,
    },
    /// Give up the unfinished campaign the daemon offers for resume, so that a new one can start
    /// (its folder and journal stay; `rigd campaign resume <folder>` can still continue it).
    Abandon {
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
        | ClientCommand::Pause { socket }
        | ClientCommand::Resume { socket }
        | ClientCommand::Abort { socket }
        | ClientCommand::Abandon { socket } => socket.socket.clone(),
    };
    socket_path(s)
}

/// Executes `cmd`, writing what the user reads to `out`.
pub async fn execute(cmd: ClientCommand, out: &mut dyn Write) -> Result<(), ClientError> {
    let client = Client::new(socket_of(&cmd));
    let w = |out: &mut dyn Write, line: String| {
        let _ = writeln!(out, "{line}");
    };
    match cmd {
        ClientCommand::Start { plan, .. } => {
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
            w(
                out,
                format!(
                    "campaign {} started in {}",
                    started.id,
                    started.dir.display()
                ),
            );
        }
        ClientCommand::Status { json: true, .. } => {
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
            w(out, String::from_utf8_lossy(&bytes).into_owned());
        }
        ClientCommand::Status { json: false, .. } => w(out, render_status(&client.status().await?)),
        ClientCommand::Watch { follow, .. } => watch(&client, follow, out).await?,
        ClientCommand::Confirm { variant, .. } => {
            w(
                out,
                client.confirm(&ConfirmRequest { variant }).await?.message,
            );
        }
        ClientCommand::Pause { .. } => w(out, client.pause().await?.message),
        ClientCommand::Abort { .. } => w(out, client.abort().await?.message),
        ClientCommand::Abandon { .. } => w(out, client.abandon().await?.message),
        ClientCommand::Resume { .. } => match client.resume().await? {
            ResumeAnswer::Resumed(s) => w(
                out,
                format!(
                    "campaign {} resumed from its journal in {}",
                    s.id,
                    s.dir.display()
                ),
            ),
            ResumeAnswer::Unpaused(a) => w(out, a.message),
        },
    }
    Ok(())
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
                lines.push(format!("  outcome: {}", outcome_json(o)));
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

/// The outcome as the API's JSON (`{"result": "completed", ...}`), on one line.
fn outcome_json(outcome: &CampaignOutcome) -> String {
    serde_json::to_string(outcome).unwrap_or_default()
}

/// `rigd watch`: a progress bar from status events, one line per journal event. Its first line
/// comes with the daemon's first event (`daemon_status`), which the daemon sends once this
/// stream is subscribed: it says what is followed, and no later event is missed (a script or a
/// test can wait for it before it starts or steers a campaign).
async fn watch(client: &Client, follow: bool, out: &mut dyn Write) -> Result<(), ClientError> {
    let bar = indicatif::ProgressBar::new(0);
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
    client
        .events(|received| {
            let event = match received {
                Received::Event(event) => event,
                // A journal event this client does not know (a newer daemon): as it came.
                Received::Unreadable { kind, data, .. } if kind == event_kind::JOURNAL => {
                    emit(format!("journal: {data}"));
                    return true;
                }
                Received::Unreadable { kind, data, error } => {
                    emit(format!("(unreadable {kind} event: {error}: {data})"));
                    return true;
                }
            };
            match event {
                ApiEvent::DaemonStatus(status) => {
                    let campaign = status.campaign.as_ref().filter(|c| c.active);
                    let id = campaign.map_or("?", |c| c.id.as_str());
                    match (campaign, follow) {
                        (None, false) => {
                            emit("no campaign is running".to_string());
                            ended = true;
                            return false;
                        }
                        (None, true) => {
                            emit("watching the daemon: no campaign is running now".to_string())
                        }
                        (Some(_), false) => emit(format!("watching campaign {id}")),
                        (Some(_), true) => {
                            emit(format!("watching the daemon: campaign {id} is running"))
                        }
                    }
                }
                ApiEvent::Status(status) => {
                    bar.set_length(u64::from(status.total_runs));
                    bar.set_position(u64::from(status.completed + status.skipped));
                    bar.set_message(status_text(&status));
                }
                ApiEvent::Journal(entry) => {
                    if let Some(line) = journal_line(&entry.event) {
                        emit(format!("{} {line}", rfc3339_ns(entry.t_unix_ns)));
                    }
                }
                ApiEvent::CampaignStarted(started) => {
                    let started = serde_json::to_string(&started).unwrap_or_default();
                    emit(format!("campaign started: {started}"));
                }
                ApiEvent::CampaignEnded(ended_event) => {
                    emit(format!(
                        "campaign ended: {}",
                        ended_event
                            .outcome
                            .as_ref()
                            .map_or_else(|| "null".to_string(), outcome_json)
                    ));
                    if !follow {
                        ended = true;
                        return false;
                    }
                }
                ApiEvent::Lagged(_) => {}
            }
            true
        })
        .await?;
    bar.finish_and_clear();
    if !ended {
        let _ = writeln!(out, "the daemon closed the event stream");
    }
    Ok(())
}
