//! `rigd campaign run <plan>`, `rigd campaign resume <dir>`, `rigd campaign status <dir>`: the
//! command line over `rigd::campaign`, its front end to [`Launch`]: a progress bar (the
//! run, its state, the time left), a line per run and per notable journal event, the variant
//! prompts on stdin, Ctrl-C (once: finish the run and stop; twice: stop the run safely now).
//!
//! `--sim` runs on sim-rig's emulated bench in-process, in virtual time (a current-thread tokio
//! runtime started paused: rests and runs take no wall time) unless `--realtime`. On the real
//! bench the CAN interface is the rig config's, or `--bus`.
//!
//! Exit codes: 0 every planned run completed, 1 a runtime failure (a run failed and the plan
//! says stop, runs were skipped, the folder could not be written), 2 bad input (plan, folder),
//! 130 stopped by the operator.

use super::exit;
pub use super::exit::{EXIT_BAD_INPUT, EXIT_OK, EXIT_RUNTIME, EXIT_STOPPED};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};

use super::stop_signals::{StopSignal, StopSignals};
use crate::campaign::bench::BenchChoice;
use crate::campaign::hooks::CrashHooks;
use crate::campaign::journal::ClockKind;
use crate::campaign::launch::{self, Ended, FrontEnd, Launch, Opening, state_of};
use crate::campaign::plan::FailurePolicy;
use crate::campaign::plan_load::Plan;
use crate::campaign::session::{Session, SessionError};
use crate::campaign::{
    CampaignControl, CampaignEvent, Inspection, Outcome, Phase, StopRequest, inspect,
};
use crate::cli::describe::{journal_line, runs_bar, status_text};
use crate::report::ReportSummary;

/// Arguments of `rigd campaign`.
#[derive(Debug, Clone, clap::Args)]
pub struct CampaignArgs {
    /// What to do: run, resume or show a campaign.
    #[command(subcommand)]
    pub command: CampaignCommand,
}

/// The verbs of `rigd campaign`.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum CampaignCommand {
    /// Start a campaign from a plan: creates `campaigns/<name>-<UTC time>/`, runs every run, then
    /// writes the report.
    Run(RunArgs),
    /// Continue a stopped or killed campaign: completed runs are verified and kept, an
    /// interrupted run is redone, the remaining rest is honoured.
    Resume(ResumeArgs),
    /// Show how far a campaign got and what resuming it would do (changes nothing).
    Status(StatusArgs),
}

/// Arguments of `rigd campaign run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The campaign plan (TOML), e.g. rig-configs/campaigns/paper-protocol.toml.
    pub plan: PathBuf,
    /// Run on the simulated bench (sim-rig in-process), in virtual time unless --realtime.
    #[arg(long)]
    pub sim: bool,
    /// With --sim: run in real time instead of virtual time.
    #[arg(long, requires = "sim")]
    pub realtime: bool,
    /// Folder the campaign folder is created in.
    #[arg(long, default_value = "campaigns")]
    pub out: PathBuf,
    /// With --sim: do not wait for variant confirmations.
    #[arg(long, requires = "sim")]
    pub yes: bool,
    /// The real bench's CAN interface (default: the rig config's `can.interface`).
    #[arg(long, conflicts_with = "sim")]
    pub bus: Option<String>,
    /// Do not write the report at the end.
    #[arg(long)]
    pub no_report: bool,
    /// At the end, print the outcome and the report's summary as one JSON object on stdout
    /// (schema: docs/cli-json.md, `CampaignRunReport`) instead of the report's text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rigd campaign resume`.
#[derive(Debug, Clone, clap::Args)]
pub struct ResumeArgs {
    /// The campaign folder.
    pub dir: PathBuf,
    /// On the simulated bench: do not wait for variant confirmations.
    #[arg(long)]
    pub yes: bool,
    /// Do not write the report at the end.
    #[arg(long)]
    pub no_report: bool,
    /// At the end, print the outcome and the report's summary as one JSON object on stdout
    /// (schema: docs/cli-json.md, `CampaignRunReport`) instead of the report's text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `rigd campaign status`.
#[derive(Debug, Clone, clap::Args)]
pub struct StatusArgs {
    /// The campaign folder.
    pub dir: PathBuf,
    /// Print the status as one JSON object (schema: docs/cli-json.md, `CampaignStatusReport`).
    #[arg(long)]
    pub json: bool,
}

/// `rigd campaign run|resume --json`: how the campaign ended and the report written after it.
/// Read and written by this type (docs/cli-json.md); fields are only ever added.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignRunReport {
    /// The campaign folder.
    pub dir: PathBuf,
    /// How it ended, tagged by `result` (`completed`, `stopped_by_operator`,
    /// `stopped_on_failure`).
    pub outcome: Outcome,
    /// The process's exit code for that outcome (docs: README, "Campaigns").
    pub exit_code: u8,
    /// The report written at the end; `None` when none was due (not every run made) or
    /// `--no-report` was given, or it failed (then `report_error`).
    pub report: Option<ReportSummary>,
    /// Why the report failed; `rigd report <dir>` retries it.
    pub report_error: Option<String>,
}

/// `rigd campaign status --json`: how far a campaign got and what resuming it would do. Read and
/// written by this type (docs/cli-json.md); fields are only ever added.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampaignStatusReport {
    /// The plan's name.
    pub campaign: String,
    /// The campaign folder.
    pub dir: PathBuf,
    /// The bench it ran on, as journaled.
    pub bench: String,
    /// The clock its journal times are on.
    pub clock: ClockKind,
    /// Where it is, for people (`complete`, `stopped by the operator`, ...).
    pub state: String,
    /// Runs in the plan.
    pub total_runs: usize,
    /// The runs done and verified, `<variant>/<excitation>/run-NN`.
    pub completed: Vec<String>,
    /// The runs skipped after failing.
    pub skipped: Vec<String>,
    /// The runs still to make, in order.
    pub pending: Vec<String>,
    /// What a resume would note in the journal.
    pub resume_notes: Vec<String>,
    /// The files a resume would move aside.
    pub resume_moves: Vec<StatusMove>,
    /// Lines in the journal.
    pub journal_lines: usize,
    /// The journal's last line is torn (a kill mid-write); a resume drops it.
    pub torn_last_line: bool,
    /// The protocol the campaign runs by: the frozen plan's, every default written out.
    pub protocol: StatusProtocol,
}

/// The protocol of a campaign, in [`CampaignStatusReport`]: what its frozen plan resolved (the
/// rig config's defaults applied where the plan set none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatusProtocol {
    /// Repeats of each variant and excitation.
    pub repeats: u32,
    /// The rest after each run, s (at least this long).
    pub rest_s: f64,
    /// A rest also waits until the oil reads below this, degC; absent when rests do not wait.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_until_oil_c: Option<f64>,
    /// The longest rest, s (`rest_s` when rests do not wait for the oil).
    pub rest_max_s: f64,
    /// What a failed run does.
    pub on_failure: FailurePolicy,
    /// Attempts after the first, with `on_failure = "retry"`.
    pub max_retries: u32,
    /// Each variant is confirmed by the technician before its runs.
    pub confirm: bool,
}

impl StatusProtocol {
    fn of(plan: &Plan) -> Self {
        Self {
            repeats: plan.repeats,
            rest_s: plan.rest_s,
            rest_until_oil_c: plan.rest_until_oil_c,
            rest_max_s: plan.rest_max_s,
            on_failure: plan.on_failure,
            max_retries: plan.max_retries,
            confirm: plan.confirm,
        }
    }

    /// One line for people: `20 repeats, rest 60 s, on failure retry (at most 2 retries),
    /// each variant confirmed`.
    fn describe(&self) -> String {
        let rest = match self.rest_until_oil_c {
            Some(c) => format!(
                "rest at least {} s and until the oil is below {c} C, at most {} s",
                self.rest_s, self.rest_max_s
            ),
            None => format!("rest {} s", self.rest_s),
        };
        let on_failure = match self.on_failure {
            FailurePolicy::Retry => format!("retry (at most {} retries)", self.max_retries),
            FailurePolicy::Skip => "skip".to_string(),
            FailurePolicy::Stop => "stop".to_string(),
        };
        format!(
            "{} repeats, {rest}, on failure {on_failure}, {}",
            self.repeats,
            if self.confirm {
                "each variant confirmed"
            } else {
                "no confirmation asked on the simulated bench"
            }
        )
    }
}

/// A file a resume would move aside, in [`CampaignStatusReport`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StatusMove {
    /// Where it is.
    pub from: PathBuf,
    /// Where it would go.
    pub to: PathBuf,
    /// Why.
    pub why: String,
}

/// Runs `rigd campaign`. Exit code ([`super::exit`]): 0 when every run completed, 1 for a
/// runtime failure (runs skipped, a run or the report failed), 2 for bad input, 130 when the
/// operator stopped it.
pub fn run(args: &CampaignArgs) -> ExitCode {
    ExitCode::from(match &args.command {
        CampaignCommand::Run(a) => hooks().map_or_else(|code| code, |h| run_campaign(a, h)),
        CampaignCommand::Resume(a) => hooks().map_or_else(|code| code, |h| resume_campaign(a, h)),
        CampaignCommand::Status(a) => status(a),
    })
}

fn hooks() -> Result<CrashHooks, u8> {
    CrashHooks::from_env().map_err(|e| {
        eprintln!("rigd campaign: {e}");
        EXIT_BAD_INPUT
    })
}

fn run_campaign(args: &RunArgs, hooks: CrashHooks) -> u8 {
    let bench = if args.sim {
        BenchChoice::Simulated {
            virtual_time: !args.realtime,
        }
    } else {
        BenchChoice::Can {
            interface: args.bus.clone(),
        }
    };
    let opening = Opening::PlanFile {
        plan: args.plan.clone(),
        out_root: args.out.clone(),
    };
    drive(
        opening,
        bench,
        args.yes,
        hooks,
        Finish::of(args.no_report, args.json),
    )
}

fn resume_campaign(args: &ResumeArgs, hooks: CrashHooks) -> u8 {
    // The bench and clock are the journal's: a campaign resumes where it was started.
    let inspection = match inspect(&args.dir) {
        Ok(i) => i,
        Err(e) => return session_failed(&e),
    };
    let bench = launch::bench_of(&inspection);
    if args.yes && !matches!(bench, BenchChoice::Simulated { .. }) {
        eprintln!(
            "rigd campaign resume: --yes is for the simulated bench only: {} ran on {}, where a \
             variant change is a hardware swap",
            args.dir.display(),
            inspection.bench
        );
        return EXIT_BAD_INPUT;
    }
    let opening = Opening::Resume {
        dir: args.dir.clone(),
    };
    drive(
        opening,
        bench,
        args.yes,
        hooks,
        Finish::of(args.no_report, args.json),
    )
}

/// What to do once the campaign has ended.
#[derive(Debug, Clone, Copy)]
struct Finish {
    /// Write the report (when every run was made).
    report: bool,
    /// Print [`CampaignRunReport`] instead of the report's text.
    json: bool,
}

impl Finish {
    /// From the flags `--no-report` and `--json`.
    fn of(no_report: bool, json: bool) -> Self {
        Self {
            report: !no_report,
            json,
        }
    }
}

fn session_failed(e: &SessionError) -> u8 {
    eprintln!("rigd campaign: {e}");
    exit::of_session(e)
}

/// Makes the campaign go ([`Launch::go`]) with the console as its front end, then finishes as
/// `finish` says.
fn drive(opening: Opening, bench: BenchChoice, yes: bool, hooks: CrashHooks, finish: Finish) -> u8 {
    let launch = Launch {
        opening,
        bench,
        yes,
        hooks,
    };
    let mut console = Console::default();
    let ended = launch.go(&mut console);
    console.bar.finish_and_clear();
    let Ended { dir, result } = match ended {
        Ok(ended) => ended,
        Err(e) => {
            eprintln!("rigd campaign: {e}");
            return exit::of_launch(&e);
        }
    };
    let outcome = match result {
        Ok(o) => o,
        Err(e) => {
            eprintln!("rigd campaign: {e}");
            eprintln!(
                "rigd campaign: resume with `rigd campaign resume {}`",
                dir.display()
            );
            return EXIT_RUNTIME;
        }
    };
    conclude(&dir, outcome, finish)
}

/// Prints the outcome, writes the report, and gives the exit code.
fn conclude(dir: &Path, outcome: Outcome, finish: Finish) -> u8 {
    let resume_hint = format!("resume with `rigd campaign resume {}`", dir.display());
    match &outcome {
        Outcome::Completed { completed, skipped } => {
            eprintln!("rigd campaign: done: {completed} runs completed, {skipped} skipped");
        }
        Outcome::StoppedByOperator { immediate } => {
            let how = if *immediate {
                "the current run was stopped safely"
            } else {
                "after the current run"
            };
            eprintln!("rigd campaign: stopped by the operator ({how}); {resume_hint}");
        }
        Outcome::StoppedOnFailure { run, reason, .. } => {
            eprintln!("rigd campaign: stopped: {run} failed: {reason}; {resume_hint}");
        }
    }
    eprintln!("rigd campaign: campaign folder: {}", dir.display());
    let mut code = exit::of_campaign(&outcome);
    let (mut report, mut report_error) = (None, None);
    if finish.report && launch::report_due(&outcome) {
        match launch::write_report(dir) {
            Ok(summary) => report = Some(summary),
            Err(e) => {
                eprintln!(
                    "rigd campaign: the campaign is complete but its report failed: {e}; try \
                     again with `rigd report {}`",
                    dir.display()
                );
                report_error = Some(e.to_string());
                code = EXIT_RUNTIME;
            }
        }
    }
    let text = if finish.json {
        crate::cli::json::document(&CampaignRunReport {
            dir: dir.to_path_buf(),
            outcome,
            exit_code: code,
            report,
            report_error,
        })
    } else {
        report
            .as_ref()
            .map(super::report::describe)
            .unwrap_or_default()
    };
    let _ = write!(rig_core::stdout::stdout(), "{text}");
    code
}

fn header(session: &Session, bench: &BenchChoice) {
    let plan = &session.plan;
    let runs = plan.runs().len();
    let r = &session.resumption;
    let verb = if session.resumed {
        "resuming"
    } else {
        "starting"
    };
    let rests = match plan.rest_until_oil_c {
        None => format!("{} s rests", plan.rest_s),
        Some(limit_c) => format!(
            "rests of {} s and until the oil is below {limit_c} C, at most {} s",
            plan.rest_s, plan.rest_max_s
        ),
    };
    eprintln!(
        "rigd campaign: {verb} {}: {runs} runs ({} variants x {} excitations x {} repeats, {rests}) on the {}",
        plan.name,
        plan.variants.len(),
        plan.excitations.len(),
        plan.repeats,
        bench.describe(&plan.rig.can.interface),
    );
    if session.resumed {
        eprintln!(
            "rigd campaign: {} runs done and verified, {} skipped, {} to make",
            r.completed.len(),
            r.skipped.len(),
            r.pending.len()
        );
    }
    eprintln!("rigd campaign: folder {}", session.dir.display());
}

fn progress_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("[{bar:30.cyan/blue}] {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// A line above the bar, or on stderr when the bar is hidden (no terminal).
fn say(bar: &ProgressBar, line: &str) {
    if bar.is_hidden() {
        eprintln!("{line}");
    } else {
        bar.println(line);
    }
}

/// The terminal as a campaign's front end: the header, a progress bar, a line per notable journal
/// event, the variant prompts on stdin, Ctrl-C.
struct Console {
    /// Hidden until the campaign is open.
    bar: ProgressBar,
    control: Option<CampaignControl>,
    /// The variant last prompted for, so that each is asked for once.
    prompted: Option<String>,
    /// The sequencer's final status came: the display is done.
    finished: bool,
}

impl Default for Console {
    fn default() -> Self {
        Self {
            bar: ProgressBar::hidden(),
            control: None,
            prompted: None,
            finished: false,
        }
    }
}

impl FrontEnd for Console {
    fn ready(&mut self, session: &Session, bench: &BenchChoice, control: &CampaignControl) {
        header(session, bench);
        if matches!(bench, BenchChoice::Can { .. }) && !session.plan.confirm {
            eprintln!(
                "rigd campaign: note: the plan's confirm = false applies to the simulated bench \
                 only; on the bench each variant change is a hardware swap and is confirmed"
            );
        }
        self.bar = progress_bar(session.plan.runs().len() as u64);
        // Ends with the campaign's runtime.
        tokio::spawn(stop_on_signals(control.clone(), self.bar.clone()));
        self.control = Some(control.clone());
    }

    fn event(&mut self, event: CampaignEvent) {
        if self.finished {
            return;
        }
        match event {
            CampaignEvent::Status(status) => {
                if matches!(status.phase, Phase::Finished { .. }) {
                    self.finished = true;
                    return;
                }
                let (len, pos) = runs_bar(&status);
                self.bar.set_length(len);
                self.bar.set_position(pos);
                self.bar.set_message(status_text(&status));
                if let Phase::AwaitingConfirmation {
                    variant,
                    suspension,
                } = &status.phase
                    && self.prompted.as_deref() != Some(variant.as_str())
                    && let Some(control) = &self.control
                {
                    self.prompted = Some(variant.clone());
                    prompt(control, &self.bar, variant, suspension);
                }
            }
            CampaignEvent::Journal(entry) => {
                if let Some(line) = journal_line(&entry.event) {
                    say(&self.bar, &line);
                }
            }
        }
    }

    fn lagged(&mut self, missed: u64) {
        say(&self.bar, &format!("({missed} progress events missed)"));
    }
}

/// Asks the technician to fit `variant`; Enter confirms, end of input stops the campaign.
fn prompt(control: &CampaignControl, bar: &ProgressBar, variant: &str, suspension: &str) {
    say(
        bar,
        &format!(
            "Fit the `{variant}` suspension ({suspension}) on the bench, then press Enter to \
             confirm (Ctrl-C stops the campaign)."
        ),
    );
    let (control, variant, bar) = (control.clone(), variant.to_string(), bar.clone());
    tokio::task::spawn_blocking(move || {
        let mut line = String::new();
        match std::io::stdin().read_line(&mut line) {
            Ok(n) if n > 0 => {
                if let Err(e) = control.confirm(&variant) {
                    say(&bar, &format!("rigd campaign: {e}"));
                }
            }
            _ => {
                say(
                    &bar,
                    "rigd campaign: no input to confirm with (stdin closed); stopping",
                );
                control.stop();
            }
        }
    });
}

/// Ctrl-C once finishes the current run, then stops; Ctrl-C again, SIGTERM or SIGHUP stop the
/// current run safely now. The campaign stays resumable either way.
async fn stop_on_signals(control: CampaignControl, bar: ProgressBar) {
    let mut signals = match StopSignals::install() {
        Ok(signals) => signals,
        Err(e) => {
            let line = format!(
                "rigd campaign: cannot catch Ctrl-C, SIGTERM and SIGHUP ({e}): they kill the \
                 campaign, which `rigd campaign resume` then continues"
            );
            say(&bar, &line);
            return;
        }
    };
    while let Some(signal) = signals.next().await {
        let line = match signal {
            StopSignal::Interrupt => match control.interrupt() {
                StopRequest::AfterRun => {
                    "Ctrl-C: the current run finishes, then the campaign stops (Ctrl-C again stops the run now, safely)".to_string()
                }
                _ => "Ctrl-C again: stopping the current run safely now".to_string(),
            },
            StopSignal::Terminate | StopSignal::Hangup => {
                control.abort();
                format!("{}: stopping the current run safely now", signal.name())
            }
        };
        say(&bar, &line);
    }
}

fn status(args: &StatusArgs) -> u8 {
    let inspection = match inspect(&args.dir) {
        Ok(i) => i,
        Err(e) => return session_failed(&e),
    };
    let text = if args.json {
        crate::cli::json::document(&status_report(&inspection))
    } else {
        format!("{}\n", status_text_of(&inspection))
    };
    let _ = write!(rig_core::stdout::stdout(), "{text}");
    EXIT_OK
}

fn status_text_of(i: &Inspection) -> String {
    use std::fmt::Write as _;
    let plan = &i.plan;
    let r = &i.resumption;
    let runs = plan.runs();
    let mut out = String::new();
    let _ = writeln!(out, "campaign {} ({})", plan.name, i.dir.display());
    let _ = writeln!(
        out,
        "  {} runs: {} done and verified, {} skipped, {} to make; {}",
        runs.len(),
        r.completed.len(),
        r.skipped.len(),
        r.pending.len(),
        state_of(i)
    );
    let _ = writeln!(out, "  bench: {}, clock: {:?}", i.bench, i.clock);
    let _ = writeln!(out, "  protocol: {}", StatusProtocol::of(plan).describe());
    for v in &plan.variants {
        for e in &plan.excitations {
            let of = |list: &[u32]| {
                list.iter()
                    .filter(|&&k| {
                        let run = &runs[k as usize];
                        plan.variants[run.variant].name == v.name
                            && plan.excitations[run.excitation].name == e.name
                    })
                    .count()
            };
            let _ = writeln!(
                out,
                "  {:<24} {:>3}/{} done{}",
                format!("{}/{}", v.name, e.name),
                of(&r.completed),
                plan.repeats,
                match of(&r.skipped) {
                    0 => String::new(),
                    n => format!(", {n} skipped"),
                }
            );
        }
    }
    if let Some(last) = i.parsed.entries.last() {
        let kind = serde_json::to_value(&last.event)
            .ok()
            .and_then(|v| v.get("event").and_then(|e| e.as_str()).map(str::to_string))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "  last journal line: {} at {}",
            kind,
            crate::campaign::utc::rfc3339_ns(last.t_unix_ns)
        );
    }
    if let Some(&next) = r.pending.first() {
        let _ = writeln!(out, "  next run: {}", runs[next as usize].id);
    }
    for note in &r.notes {
        let _ = writeln!(out, "  resume would note: {note}");
    }
    for m in &r.moves {
        let _ = writeln!(
            out,
            "  resume would move aside: {} -> {}",
            m.from.display(),
            m.to.display()
        );
    }
    out.trim_end().to_string()
}

/// The status of an inspected campaign as [`CampaignStatusReport`].
pub fn status_report(i: &Inspection) -> CampaignStatusReport {
    let runs = i.plan.runs();
    let ids = |list: &[u32]| {
        list.iter()
            .map(|&k| runs[k as usize].id.clone())
            .collect::<Vec<_>>()
    };
    let r = &i.resumption;
    CampaignStatusReport {
        campaign: i.plan.name.clone(),
        dir: i.dir.clone(),
        bench: i.bench.clone(),
        clock: i.clock,
        state: state_of(i).to_string(),
        total_runs: runs.len(),
        completed: ids(&r.completed),
        skipped: ids(&r.skipped),
        pending: ids(&r.pending),
        resume_notes: r.notes.clone(),
        resume_moves: r
            .moves
            .iter()
            .map(|m| StatusMove {
                from: m.from.clone(),
                to: m.to.clone(),
                why: m.why.clone(),
            })
            .collect(),
        journal_lines: i.parsed.entries.len(),
        torn_last_line: i.parsed.torn.is_some(),
        protocol: StatusProtocol::of(&i.plan),
    }
}
