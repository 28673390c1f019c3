//! `rigd run`: one run of an excitation on the bench, recorded to MCAP.
//!
//! ```text
//! rigd run --config rig-configs/3wpg-3000.toml --excitation step \
//!     --suspension rig-configs/suspensions/original.toml --out run.mcap [--bus can0 | --sim [--realtime]]
//! ```
//!
//! `--excitation` is a built-in (`step`: a 0.05 m raised-cosine step with a 0.1 s rise, the
//! fastest the 3WPG-3000 actuator's 1 m/s and 30 m/s^2 allow; `road`: an ISO 8608 class D road at
//! 3 m/s with 0.5 s fades) or a TOML file holding one excitation spec (`kind = "sine"`, ...).
//! Without `--bus` or `--sim` the config's CAN interface is used. With `--sim` the emulated
//! bench runs in-process on a virtual bus, in virtual time unless `--realtime`.
//! Progress is shown while it runs (on a terminal); a summary at the end. Ctrl-C stops the run
//! safely (the stop-run path). Exit codes: 0 ok, 2 bad input, 1 runtime failure (trip, fault,
//! bus), each with a one-line reason.

use super::exit;
pub use super::exit::{EXIT_BAD_INPUT, EXIT_OK, EXIT_RUNTIME};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};
use rig_core::can::{Bus, SocketCanOptions};
use rig_core::config::SuspensionParams;
use rig_core::config::{Rig, load_toml};
use rig_core::excitation::ExcitationSpec;
use tokio::sync::watch;

use super::stop_signals::StopSignals;
use crate::run::sim::run_with_sim;
use crate::run::{
    CancelRequest, RunCancel, RunFailure, RunProgress, RunRequest, RunSummary, execute_observed,
};
use sim_rig::bench::BenchOptions;

/// Arguments of `rigd run`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The rig config (TOML); its DBC is found relative to it.
    #[arg(long)]
    pub config: PathBuf,
    /// A built-in excitation (`step`, `road`) or a TOML file with one excitation spec.
    #[arg(long)]
    pub excitation: String,
    /// The suspension variant's file (rig-configs/suspensions/*.toml).
    #[arg(long)]
    pub suspension: PathBuf,
    /// The recording to write (`<out>.partial` while the run goes).
    #[arg(long)]
    pub out: PathBuf,
    /// SocketCAN interface (default: the config's `can.interface`).
    #[arg(long, conflicts_with = "sim")]
    pub bus: Option<String>,
    /// Run against the emulated bench, in-process on a virtual bus.
    #[arg(long)]
    pub sim: bool,
    /// With --sim: run in real time instead of virtual time.
    #[arg(long, requires = "sim")]
    pub realtime: bool,
    /// Seed of a random excitation (road) whose spec fixes none.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Repeat index recorded in the metadata.
    #[arg(long, default_value_t = 1)]
    pub repeat: u32,
    /// Campaign name recorded in the metadata.
    #[arg(long, default_value = "")]
    pub campaign: String,
    /// Variant name (default: the suspension file's).
    #[arg(long)]
    pub variant: Option<String>,
    /// Print the run summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Why `rigd run` could not even start.
#[derive(Debug, thiserror::Error)]
pub enum RunCliError {
    /// The rig config, its DBC or the excitation file does not load or check.
    #[error("{0}")]
    Config(#[from] rig_core::config::ConfigError),
    /// `--excitation` is neither a built-in name nor a `*.toml` file.
    #[error("--excitation {0}: neither a built-in (step, road) nor an excitation file (*.toml)")]
    UnknownExcitation(String),
    /// The CAN bus cannot be opened.
    #[error("{0}")]
    Bus(#[from] rig_core::can::BusError),
    /// The tokio runtime cannot be built.
    #[error("cannot start the async runtime: {0}")]
    Runtime(std::io::Error),
}

/// The built-in excitations, by name.
pub fn builtin_excitation(name: &str) -> Option<ExcitationSpec> {
    let toml = match name {
        "step" | "step-0.05m" => "kind = \"step\"\nheight_m = 0.05\nrise_time_s = 0.1\n",
        "road" | "road-class-d" => {
            "kind = \"road\"\nclass = \"D\"\nspeed_mps = 3.0\nfade_in_s = 0.5\nfade_out_s = 0.5\n"
        }
        _ => return None,
    };
    toml::from_str(toml).ok()
}

/// The excitation named by `--excitation`, and the directory its relative paths start from.
fn excitation(arg: &str) -> Result<(String, ExcitationSpec, PathBuf), RunCliError> {
    if let Some(spec) = builtin_excitation(arg) {
        return Ok((arg.to_string(), spec, PathBuf::from(".")));
    }
    let path = Path::new(arg);
    if path.extension().is_some_and(|e| e == "toml") {
        let spec: ExcitationSpec = load_toml(path)?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| arg.to_string());
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        return Ok((name, spec, dir));
    }
    Err(RunCliError::UnknownExcitation(arg.to_string()))
}

/// The request the arguments describe.
pub fn request(args: &RunArgs) -> Result<RunRequest, RunCliError> {
    let rig = Rig::load(&args.config)?;
    let suspension = SuspensionParams::load(&args.suspension)?;
    let (name, spec, dir) = excitation(&args.excitation)?;
    let variant = args
        .variant
        .clone()
        .unwrap_or_else(|| suspension.variant.name.clone());
    let mut request = RunRequest::new(&rig, &args.suspension, variant, name, spec, &args.out);
    request.excitation_dir = dir;
    request.seed = args.seed;
    request.repeat_index = args.repeat;
    request.campaign = args.campaign.clone();
    let virtual_time = args.sim && !args.realtime;
    // Virtual time: write on the run task, so nothing is dropped and the clock waits.
    request.record_inline = virtual_time;
    // Real time (the bench, or --sim --realtime): the microsecond control tick.
    if !virtual_time {
        request.tick_source = crate::run::ticker::TickSource::TimerFd;
    }
    Ok(request)
}

/// Runs `rigd run` and prints its outcome.
pub fn run(args: &RunArgs) -> ExitCode {
    let result = run_inner(args);
    let code = match &result {
        Ok(summary) => {
            print_summary(summary);
            EXIT_OK
        }
        Err(Outcome::Failed(f)) => {
            eprintln!("rigd run: {}", f.reason);
            if let Some(p) = &f.recording {
                eprintln!("rigd run: the recording is closed: {}", p.display());
            }
            if let Some(s) = &f.summary {
                print_summary(s);
            }
            exit::of_run_failure(f)
        }
        Err(Outcome::NotStarted(e)) => {
            eprintln!("rigd run: {e}");
            exit::of_run_cli(e)
        }
    };
    if args.json {
        let summary = match &result {
            Ok(s) => Some(s),
            Err(Outcome::Failed(f)) => f.summary.as_deref(),
            Err(Outcome::NotStarted(_)) => None,
        };
        if let Some(s) = summary
            && let Ok(text) = serde_json::to_string_pretty(s)
        {
            let _ = writeln!(rig_core::stdout::stdout(), "{text}");
        }
    }
    ExitCode::from(code)
}

enum Outcome {
    NotStarted(RunCliError),
    Failed(Box<RunFailure>),
}

fn run_inner(args: &RunArgs) -> Result<RunSummary, Outcome> {
    let request = request(args).map_err(Outcome::NotStarted)?;
    // Bad input (an infeasible excitation, say) is refused before the bus is touched.
    crate::run::prepare::prepare(&request).map_err(|f| Outcome::Failed(Box::new(f)))?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        // Virtual time: the emulated bench and the run share the paused clock.
        .start_paused(args.sim && !args.realtime)
        .build()
        .map_err(|e| Outcome::NotStarted(RunCliError::Runtime(e)))?;
    let result = runtime.block_on(async {
        if args.sim {
            return Ok(with_progress(|cancel, progress| async move {
                let run = run_with_sim(request, BenchOptions::default(), cancel, progress).await;
                if let Some(b) = &run.bench {
                    eprintln!(
                        "rigd run: emulated bench: {} commands accepted, {} refused, {} faults",
                        b.commands.accepted,
                        b.commands.refused_checksum
                            + b.commands.refused_malformed
                            + b.commands.refused_stale_alive,
                        b.faults.len()
                    );
                }
                run.result
            })
            .await);
        }
        let iface = args
            .bus
            .clone()
            .unwrap_or_else(|| request.rig.can.interface.clone());
        let bus = Bus::open(&iface, &SocketCanOptions::default()).map_err(RunCliError::from)?;
        Ok(
            with_progress(|cancel, progress| execute_observed(request, bus, cancel, progress))
                .await,
        )
    });
    match result {
        Err(e) => Err(Outcome::NotStarted(e)),
        Ok(r) => r.map_err(|f| Outcome::Failed(Box::new(f))),
    }
}

/// Runs `run` with a progress bar and Ctrl-C handling (Ctrl-C: a safe stop).
async fn with_progress<F, Fut>(run: F) -> Result<RunSummary, RunFailure>
where
    F: FnOnce(RunCancel, watch::Sender<RunProgress>) -> Fut,
    Fut: std::future::Future<Output = Result<RunSummary, RunFailure>>,
{
    let (cancel_tx, cancel) = RunCancel::channel();
    let (progress_tx, progress_rx) = watch::channel(RunProgress::default());
    let bar = progress_bar();
    let show = tokio::spawn(show_progress(progress_rx, bar.clone()));
    // Ctrl-C, SIGTERM and SIGHUP alike stop the run safely (ramp home, recording closed).
    let signals = StopSignals::install();
    let stop = tokio::spawn(async move {
        let mut signals = match signals {
            Ok(signals) => signals,
            Err(e) => {
                eprintln!("rigd run: cannot catch Ctrl-C, SIGTERM and SIGHUP ({e})");
                return;
            }
        };
        eprintln!("rigd run: started; Ctrl-C, SIGTERM or SIGHUP stops the run safely");
        if let Some(signal) = signals.next().await {
            eprintln!("rigd run: stopping safely ({})", signal.name());
            let _ = cancel_tx.send(CancelRequest::StopNow);
            // Keep the sender and the handlers: a dropped sender would read as "nothing more
            // will come", and a further signal must not kill the run while it stops.
            let _keep = signals;
            std::future::pending::<()>().await;
        }
    });
    let result = run(cancel, progress_tx).await;
    stop.abort();
    let _ = show.await;
    bar.finish_and_clear();
    result
}

fn progress_bar() -> ProgressBar {
    let bar = ProgressBar::new(1);
    bar.set_style(
        ProgressStyle::with_template("{spinner} [{bar:40}] {pos}/{len} ms {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

async fn show_progress(mut rx: watch::Receiver<RunProgress>, bar: ProgressBar) {
    let mut shown_ms = 0u64;
    while rx.changed().await.is_ok() {
        let p = rx.borrow_and_update().clone();
        let ms = (p.t_s * 1000.0) as u64;
        if ms < shown_ms + 50 {
            continue;
        }
        shown_ms = ms;
        let (len_ms, pos_ms) = bar_ms(&p);
        bar.set_length(len_ms);
        bar.set_position(pos_ms);
        let phase = p.phase.map_or("", |ph| ph.as_str());
        bar.set_message(format!("{phase}, {} samples, {} trips", p.samples, p.trips));
    }
}

/// The run's progress bar, ms: its length (the scheduled total) and its position, never past the
/// end (a safe stop after a trip, or the ramp home, report times beyond the schedule).
pub fn bar_ms(p: &RunProgress) -> (u64, u64) {
    let len_ms = (p.total_s.max(0.0) * 1000.0) as u64;
    let pos_ms = (p.t_s.max(0.0) * 1000.0) as u64;
    (len_ms, pos_ms.min(len_ms))
}

/// The end-of-run summary on stderr.
pub fn print_summary(s: &RunSummary) {
    let out = s
        .out_path
        .as_ref()
        .map_or("(no recording)".into(), |p| p.display().to_string());
    eprintln!("rigd run: {} -> {out}", s.run_id);
    let c = &s.counters;
    let a = &s.acquisition;
    eprintln!(
        "  duration {:.3} s; frames rx {} tx {}; drops {} (bus) {} (recorder); samples {} \
         ({} missing in {} gaps, {} partial); late ticks {} (max jitter {:.0} us)",
        s.duration_s,
        c.frames_rx,
        c.frames_tx,
        c.rx_dropped,
        c.recorder_dropped,
        a.samples,
        a.gap_samples,
        a.gaps,
        a.partial_samples,
        c.late_ticks,
        c.max_tick_jitter_us
    );
    if s.trips.is_empty() {
        eprintln!("  no trips");
    }
    for t in &s.trips {
        eprintln!("  trip at {:.3} s [{}]: {}", t.t_s, t.action_name(), t.text);
    }
    match (&s.preview, &s.preview_unavailable) {
        (Some(m), _) => eprintln!(
            "  RMS over {:.2}-{:.2} s: body acceleration {:.4} m/s^2, suspension deflection \
             {:.2} mm, tire deflection {:.3} mm, tire dynamic load {:.1} N",
            m.window.start_s,
            m.window.end_s,
            m.body_acceleration_rms_mps2,
            1000.0 * m.suspension_deflection_rms_m,
            1000.0 * m.tire_deflection_rms_m,
            m.tire_dynamic_load_rms_n
        ),
        (None, Some(why)) => eprintln!("  no RMS preview: {why}"),
        (None, None) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_progress_bar_never_goes_past_its_end() {
        let at = |t_s: f64| RunProgress {
            t_s,
            total_s: 10.0,
            ..RunProgress::default()
        };
        assert_eq!(bar_ms(&at(2.5)), (10_000, 2_500));
        assert_eq!(bar_ms(&at(10.0)), (10_000, 10_000));
        // A safe stop that ends after the schedule.
        assert_eq!(bar_ms(&at(12.75)), (10_000, 10_000));
        assert_eq!(bar_ms(&at(-1.0)), (10_000, 0));
    }
}
