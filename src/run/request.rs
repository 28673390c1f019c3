//! The run engine's public types: what a caller asks for ([`RunRequest`]), how it can stop a run
//! ([`RunCancel`]), and what it gets back ([`RunSummary`], or a [`RunFailure`] that still names
//! the closed recording and carries the summary).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::SystemTime;

use rig_core::config::{Rig, RigConfig};
use rig_core::excitation::ExcitationSpec;
use rig_core::metrics::RunMetrics;
use rig_core::protocol::Protocol;
use serde::{Deserialize, Serialize};
use tokio::sync::watch;

use crate::acquire::AcquireStats;
use crate::actuator::{PlanTimes, RunPhase, SessionOutcome};
use crate::run::ticker::TickSource;
use crate::safety::{PreflightProblem, Trip};

/// One run to do.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The rig config the run uses.
    pub rig: Arc<RigConfig>,
    /// The rig config's DBC, loaded: the frames the run sends and decodes.
    pub protocol: Arc<Protocol>,
    /// The rig config file and its DBC as used: attached to the recording.
    pub rig_config_path: PathBuf,
    /// The DBC file: attached to the recording.
    pub dbc_path: PathBuf,
    /// The suspension variant's file: attached, and its parameters recorded as metadata.
    pub suspension_path: PathBuf,
    /// The variant's name (the suspension file's `[variant] name` unless the campaign says else).
    pub variant: String,
    /// The excitation's name in the plan (`step-0.05m`) and its spec.
    pub excitation_name: String,
    /// The excitation's spec, as the plan or the command line gives it.
    pub excitation: ExcitationSpec,
    /// Where relative paths in the excitation spec (drive files) are resolved from.
    pub excitation_dir: PathBuf,
    /// Seed of a random excitation whose spec fixes none.
    pub seed: u64,
    /// 1-based repeat index within its variant and excitation.
    pub repeat_index: u32,
    /// The campaign's name, recorded in the metadata; empty for a run outside a campaign.
    pub campaign: String,
    /// The final recording path; `<out_path>.partial` while it is written.
    pub out_path: PathBuf,
    /// Wall-clock time of the run's start: MCAP log times are this plus tokio's elapsed time, so
    /// that virtual-time runs get sensible times.
    pub wall_clock_origin: SystemTime,
    /// Write the recording on the run task itself instead of the recorder thread. For virtual
    /// time: nothing is ever dropped and virtual time does not run on while a chunk is written.
    /// In real time leave it false: the control loop must never wait on the disk.
    pub record_inline: bool,
    /// The control tick's clock: tokio's (the default; the only one in virtual time) or a
    /// timerfd, which ticks within microseconds in real time (`run::ticker`).
    pub tick_source: TickSource,
}

impl RunRequest {
    /// A request for a run on `rig` with defaults for the rest: variant from the caller, seed 1,
    /// repeat 1, no campaign, recording on the recorder thread, started now.
    pub fn new(
        rig: &Rig,
        suspension_path: impl Into<PathBuf>,
        variant: impl Into<String>,
        excitation_name: impl Into<String>,
        excitation: ExcitationSpec,
        out_path: impl Into<PathBuf>,
    ) -> Self {
        Self {
            rig: Arc::new(rig.config.clone()),
            protocol: Arc::new(rig.protocol.clone()),
            rig_config_path: rig.config_path.clone(),
            dbc_path: rig.dbc_path.clone(),
            suspension_path: suspension_path.into(),
            variant: variant.into(),
            excitation_name: excitation_name.into(),
            excitation,
            excitation_dir: PathBuf::from("."),
            seed: 1,
            repeat_index: 1,
            campaign: String::new(),
            out_path: out_path.into(),
            wall_clock_origin: SystemTime::now(),
            record_inline: false,
            tick_source: TickSource::Tokio,
        }
    }

    /// `variant/excitation/run-NN`, the run's id in recordings and reports.
    pub fn run_id(&self) -> String {
        format!(
            "{}/{}/run-{:02}",
            self.variant, self.excitation_name, self.repeat_index
        )
    }
}

/// What the caller of a run may ask while it goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CancelRequest {
    /// Nothing asked.
    #[default]
    None,
    /// Let the current run finish, then stop (for the caller's loop: no effect on the run).
    FinishThenStop,
    /// Stop the run now, safely: the stop-run path (ramp home if the actuator is healthy).
    StopNow,
}

/// The run's side of the cancel channel.
#[derive(Debug, Clone)]
pub struct RunCancel {
    rx: watch::Receiver<CancelRequest>,
}

impl RunCancel {
    /// A cancel channel: set the sender to [`CancelRequest::StopNow`] to stop the run.
    pub fn channel() -> (watch::Sender<CancelRequest>, RunCancel) {
        let (tx, rx) = watch::channel(CancelRequest::None);
        (tx, RunCancel { rx })
    }

    /// A run nobody will cancel.
    pub fn never() -> RunCancel {
        Self::channel().1
    }

    /// The request now.
    pub fn current(&self) -> CancelRequest {
        *self.rx.borrow()
    }

    /// Waits for the request to change; `false` when the sender is gone (nothing will change).
    pub(crate) async fn changed(&mut self) -> bool {
        self.rx.changed().await.is_ok()
    }
}

/// Progress, published while the run goes (for a progress bar).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RunProgress {
    /// The phase the run is in; `None` before it starts.
    pub phase: Option<RunPhase>,
    /// Time since the run started and the scheduled total, s.
    pub t_s: f64,
    /// The run's scheduled total (its disable time), s.
    pub total_s: f64,
    /// DAQ samples assembled so far.
    pub samples: u64,
    /// Safety trips acted on so far.
    pub trips: usize,
}

impl RunProgress {
    /// Where a run nobody watches publishes its progress.
    pub fn unwatched() -> watch::Sender<RunProgress> {
        watch::channel(RunProgress::default()).0
    }
}

/// Bus and loop figures of a run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RunCounters {
    /// Frames already queued when the run started, discarded.
    pub before_start: u64,
    /// Frames received during the run (error frames not included).
    pub frames_rx: u64,
    /// Frames sent.
    pub frames_tx: u64,
    /// Frames lost before rigd read them (socket or receive queue overflow) during the run.
    pub rx_dropped: u64,
    /// Error frames received.
    pub error_frames: u64,
    /// Frames with an identifier the DBC does not have.
    pub unknown_ids: u64,
    /// Frames the DBC has that did not decode (bad checksum, length, value), and commands
    /// (`ActuatorCmd`, `EStop`) sent by another node: rigd is the bench's only master.
    pub decode_errors: u64,
    /// Actuator status frames refused for a stale alive counter.
    pub stale_status: u64,
    /// Actuator status frames skipped, by their alive counter.
    pub lost_status: u64,
    /// Control ticks run.
    pub control_ticks: u64,
    /// Ticks that ran a whole control period late or more.
    pub late_ticks: u64,
    /// Largest tick jitter (lateness against schedule), µs.
    pub max_tick_jitter_us: f64,
    /// Messages the recorder had to drop.
    pub recorder_dropped: u64,
}

/// What a run did, failed or not.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// The closed recording (`None` only if it could not be created at all).
    pub out_path: Option<PathBuf>,
    /// The run's id, `<variant>/<excitation>/run-NN`.
    pub run_id: String,
    /// The variant's name.
    pub variant: String,
    /// The excitation's name.
    pub excitation: String,
    /// 1-based repeat index within its variant and excitation.
    pub repeat_index: u32,
    /// From the run's start to the end of cleanup, s.
    pub duration_s: f64,
    /// When each phase started, on the run time base.
    pub plan: PlanTimes,
    /// The excitation window on the run time base, s.
    pub excitation_window_s: (f64, f64),
    /// How the actuator session ended.
    pub outcome: SessionOutcome,
    /// What acquisition counted: samples, partial samples, gaps, late frames.
    pub acquisition: AcquireStats,
    /// Bus and loop figures.
    pub counters: RunCounters,
    /// What preflight refused the start for (empty when it passed).
    pub preflight: Vec<PreflightProblem>,
    /// The safety trips acted on, in order.
    pub trips: Vec<Trip>,
    /// The run's metrics computed from the acquired samples (`None` with a reason when they
    /// cannot be: a run cut short, gaps in the samples).
    pub preview: Option<RunMetrics>,
    /// Why there is no `preview`, when there is none.
    pub preview_unavailable: Option<String>,
    /// The oil temperature at the run's start, degC: the DAQ's first valid reading (in the
    /// preflight, before any motion). Absent when the DAQ sent none (no sensor, or flagged
    /// invalid: the emulated bench without its thermal model), so such summaries read as before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oil_start_c: Option<f64>,
    /// The oil temperature at the run's end, degC: the DAQ's last valid reading. Absent as
    /// `oil_start_c`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oil_end_c: Option<f64>,
}

/// Why a run failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FailureKind {
    /// The request was unusable (excitation, suspension file, feasibility): nothing moved.
    BadInput,
    /// Preflight refused the start: nothing moved.
    PreflightRefused,
    /// The actuator did not enable.
    EnableFailed,
    /// A safety trip stopped the run.
    Trip,
    /// The caller asked for a stop.
    Cancelled,
    /// The recording could not be written or closed.
    Recording,
}

/// A failed run: why, and what it left.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[error("{reason}")]
pub struct RunFailure {
    /// What kind of failure (the CLI's exit code follows from it: `cli::exit`).
    pub kind: FailureKind,
    /// One line that says what happened.
    pub reason: String,
    /// The closed recording, if one was started.
    pub recording: Option<PathBuf>,
    /// Everything the run did up to the failure (none for a request refused before starting).
    pub summary: Option<Box<RunSummary>>,
}

impl RunFailure {
    pub(crate) fn bad_input(reason: impl Into<String>) -> Self {
        Self {
            kind: FailureKind::BadInput,
            reason: reason.into(),
            recording: None,
            summary: None,
        }
    }
}
