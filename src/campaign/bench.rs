//! The run engine behind a campaign: [`BenchExecutor`] turns each planned run into a
//! `rigd::run` request and makes it on the bench the campaign runs on: sim-rig's emulated bench
//! in-process on a fresh virtual bus (`--sim`, a new bench per run, its sensor noise seeded with
//! the run's seed), or the real bench over SocketCAN.

use std::sync::Arc;

use rig_core::can::{Bus, SocketCanOptions};
use tokio::sync::watch;

use super::control::StopRequest;
use super::executor::{FailureKind, RunAttempt, RunExecutor, RunFailed, RunState, RunSuccess};
use super::plan_load::Plan;
use super::session::SIMULATED_BENCH;
use crate::run::ticker::TickSource;
use crate::run::{self, CancelRequest, RunCancel, RunFailure, RunRequest, RunSummary};

/// Which bench a campaign runs on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BenchChoice {
    /// sim-rig in-process; virtual time unless `--realtime`.
    Simulated {
        /// Run in tokio's virtual (paused) time: runs and rests take no wall time.
        virtual_time: bool,
    },
    /// The real bench on a CAN interface (`None`: the rig config's).
    Can {
        /// The SocketCAN interface (`can0`), or `None` for the rig config's.
        interface: Option<String>,
    },
}

impl BenchChoice {
    /// As the journal names it: [`SIMULATED_BENCH`] or the interface (`None`: the rig's).
    pub fn label(&self) -> Option<String> {
        match self {
            BenchChoice::Simulated { .. } => Some(SIMULATED_BENCH.to_string()),
            BenchChoice::Can { interface } => interface.clone(),
        }
    }

    /// For the technician: `simulated bench (virtual time)`, `bench on can0`.
    pub fn describe(&self, rig_interface: &str) -> String {
        match self {
            BenchChoice::Simulated { virtual_time: true } => {
                "simulated bench, in virtual time".into()
            }
            BenchChoice::Simulated {
                virtual_time: false,
            } => "simulated bench, in real time".into(),
            BenchChoice::Can { interface } => {
                format!("bench on {}", interface.as_deref().unwrap_or(rig_interface))
            }
        }
    }
}

/// Makes the plan's runs with `rigd::run`.
#[derive(Debug, Clone)]
pub struct BenchExecutor {
    plan: Arc<Plan>,
    target: Target,
}

#[derive(Debug, Clone)]
enum Target {
    Simulated { virtual_time: bool },
    Can { interface: String },
}

impl BenchExecutor {
    /// An executor that makes `plan`'s runs on `bench`; a CAN bench without an interface uses the
    /// rig config's.
    pub fn new(plan: Arc<Plan>, bench: &BenchChoice) -> Self {
        let target = match bench {
            BenchChoice::Simulated { virtual_time } => Target::Simulated {
                virtual_time: *virtual_time,
            },
            BenchChoice::Can { interface } => Target::Can {
                interface: interface
                    .clone()
                    .unwrap_or_else(|| plan.rig.can.interface.clone()),
            },
        };
        Self { plan, target }
    }

    /// The run engine's request for a job.
    pub fn request(&self, job: &RunAttempt) -> RunRequest {
        let plan = &self.plan;
        let variant = &plan.variants[job.run.variant];
        let excitation = &plan.excitations[job.run.excitation];
        RunRequest {
            rig: plan.rig.clone(),
            protocol: plan.protocol.clone(),
            rig_config_path: plan.rig_path.clone(),
            dbc_path: plan.dbc_path.clone(),
            suspension_path: variant.suspension_path.clone(),
            variant: variant.name.clone(),
            excitation_name: excitation.name.clone(),
            excitation: excitation.spec.clone(),
            excitation_dir: plan.base_dir().to_path_buf(),
            // Only for a random excitation without its own seed, which a plan refuses.
            seed: job.run.noise_seed,
            repeat_index: job.run.repeat,
            campaign: plan.name.clone(),
            out_path: job.out_path.clone(),
            wall_clock_origin: job.wall_clock_origin,
            // Virtual time: written on the run task, so nothing is dropped and the clock waits.
            record_inline: self.virtual_time(),
            // Real time: the microsecond tick; virtual time has only tokio's.
            tick_source: if self.virtual_time() {
                TickSource::Tokio
            } else {
                TickSource::TimerFd
            },
        }
    }

    fn virtual_time(&self) -> bool {
        matches!(self.target, Target::Simulated { virtual_time: true })
    }

    async fn make(
        &self,
        job: &RunAttempt,
        cancel: RunCancel,
        progress: watch::Sender<run::RunProgress>,
    ) -> Result<RunSummary, RunFailure> {
        let request = self.request(job);
        match &self.target {
            Target::Simulated { .. } => {
                let options = sim_rig::bench::BenchOptions {
                    noise_seed: job.run.noise_seed,
                    ..sim_rig::bench::BenchOptions::default()
                };
                run::sim::run_with_sim(request, options, cancel, progress)
                    .await
                    .result
            }
            Target::Can { interface } => {
                let bus =
                    Bus::open(interface, &SocketCanOptions::default()).map_err(|e| RunFailure {
                        kind: run::FailureKind::PreflightRefused,
                        reason: format!("cannot open the CAN interface {interface}: {e}"),
                        recording: None,
                        summary: None,
                    })?;
                run::execute_observed(request, bus, cancel, progress).await
            }
        }
    }
}

impl RunExecutor for BenchExecutor {
    async fn execute(
        &self,
        job: &RunAttempt,
        mut stop: watch::Receiver<StopRequest>,
        state: watch::Sender<RunState>,
    ) -> Result<RunSuccess, RunFailed> {
        let (cancel_tx, cancel) = RunCancel::channel();
        let forward = |request: StopRequest| {
            if request == StopRequest::Now {
                let _ = cancel_tx.send(CancelRequest::StopNow);
            }
        };
        forward(*stop.borrow_and_update());
        let (progress_tx, mut progress) = watch::channel(run::RunProgress::default());
        let mut progress_open = true;
        let making = self.make(job, cancel, progress_tx);
        tokio::pin!(making);
        let result = loop {
            tokio::select! {
                result = &mut making => break result,
                changed = progress.changed(), if progress_open => {
                    if changed.is_err() {
                        progress_open = false;
                        continue;
                    }
                    let p = progress.borrow_and_update().clone();
                    state.send_replace(RunState {
                        step: p.phase.map(|phase| phase.as_str().to_string()).unwrap_or_default(),
                        t_s: p.t_s,
                        total_s: p.total_s,
                    });
                }
                changed = stop.changed() => match changed {
                    Ok(()) => forward(*stop.borrow_and_update()),
                    Err(_) => break making.await,
                },
            }
        };
        match result {
            Ok(summary) => Ok(success(job, summary)),
            Err(failure) => Err(RunFailed {
                kind: match failure.kind {
                    run::FailureKind::BadInput => FailureKind::BadInput,
                    run::FailureKind::Cancelled => FailureKind::Stopped,
                    _ => FailureKind::Runtime,
                },
                reason: failure.reason,
                recording: failure.recording,
            }),
        }
    }
}

/// The journal's view of a completed run: the metrics on their own, the rest of the summary.
fn success(job: &RunAttempt, mut summary: RunSummary) -> RunSuccess {
    let metrics = summary.preview.take();
    let mut value = serde_json::to_value(&summary).unwrap_or(serde_json::Value::Null);
    if let Some(object) = value.as_object_mut() {
        object.remove("preview");
    }
    RunSuccess {
        recording: summary
            .out_path
            .clone()
            .unwrap_or_else(|| job.out_path.clone()),
        metrics,
        summary: value,
    }
}
