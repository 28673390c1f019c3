//! The run engine behind a campaign: [`BenchExecutor`] turns each planned run into a
//! `rigd::run` request and makes it on the bench the campaign runs on: sim-rig's emulated bench
//! in-process on a fresh virtual bus (`--sim`, a new bench session per run, its sensor noise
//! seeded with the run's seed), or the real bench over SocketCAN. Between runs it reads the oil
//! temperature for a rest that waits for the oil (`run::oil_reading`, the same code on both).
//!
//! The simulated bench keeps its strut from one session to the next as a real bench does: with
//! the suspension file's thermal model on, each session starts from the temperatures the last
//! session of the same variant ended with, cooled by the model's law at rest for the time between
//! (`sim_rig::bench::WarmStrut`); a new variant is new hardware, fitted cold. With the thermal
//! model off there is nothing to carry and every session is the cold bench it always was.

use std::sync::{Arc, Mutex};

use rig_core::can::{Bus, SocketCanOptions};
use tokio::sync::watch;

use super::control::StopRequest;
use super::executor::{FailureKind, RunAttempt, RunExecutor, RunFailed, RunState, RunSuccess};
use super::plan_load::Plan;
use super::session::SIMULATED_BENCH;
use crate::run::oil_reading::OilReading;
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
    /// The simulated bench's strut as its last session left it (thermal model only).
    strut: Arc<Mutex<Option<CarriedStrut>>>,
}

/// The temperatures a simulated bench session ended with, and when.
#[derive(Debug, Clone, Copy)]
struct CarriedStrut {
    /// The plan's variant (index) fitted.
    variant: usize,
    temperatures: sim_rig::model::Temperatures,
    /// tokio's clock (virtual in a virtual-time campaign) at the session's end.
    at: tokio::time::Instant,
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
        Self {
            plan,
            target,
            strut: Arc::new(Mutex::new(None)),
        }
    }

    /// The executor of a started or resumed `session` on `bench`: [`Self::new`], and for a
    /// resumed campaign whose last run read the oil at its end, the simulated bench's strut as
    /// warm as that reading, cooled since ([`Self::warm_strut`]).
    pub fn for_session(session: &super::session::Session, bench: &BenchChoice) -> Self {
        let executor = Self::new(session.plan.clone(), bench);
        if let Some((variant, oil_c, t_ns)) = session.resumption.last_oil_end {
            let ago_s = session.clock.now_ns().saturating_sub(t_ns) as f64 * 1e-9;
            executor.warm_strut(variant, oil_c, ago_s);
        }
        executor
    }

    /// The simulated bench's strut of `variant` as it was `ago_s` before now at `oil_c` (the
    /// journal's last reading of a campaign resumed in another process): oil and gas both at it,
    /// as after a run (the gas follows the oil within seconds). A simulation's stand-in for the
    /// real strut, which kept its heat while rigd was down. No effect on the real bench, or with
    /// the thermal model off (a session then reports no temperature to carry).
    pub fn warm_strut(&self, variant: usize, oil_c: f64, ago_s: f64) {
        let k = oil_c + sim_rig::model::thermal::ZERO_CELSIUS_K;
        let ago = std::time::Duration::from_secs_f64(ago_s.max(0.0));
        let now = tokio::time::Instant::now();
        *self.strut.lock().unwrap_or_else(|e| e.into_inner()) = Some(CarriedStrut {
            variant,
            temperatures: sim_rig::model::Temperatures { oil_k: k, gas_k: k },
            at: now.checked_sub(ago).unwrap_or(now),
        });
    }

    /// The strut `variant`'s session starts with: warm if the last session was of the same
    /// variant (and the thermal model on), cooled for the time since.
    fn warm_for(&self, variant: usize) -> Option<sim_rig::bench::WarmStrut> {
        let carried = (*self.strut.lock().unwrap_or_else(|e| e.into_inner()))?;
        (carried.variant == variant).then(|| sim_rig::bench::WarmStrut {
            temperatures: carried.temperatures,
            stood_s: carried.at.elapsed().as_secs_f64(),
        })
    }

    /// Keeps what a session of `variant` ended with (nothing without the thermal model).
    fn carry(&self, variant: usize, report: Option<&sim_rig::bench::BenchReport>) {
        if let Some(temperatures) = report.and_then(|r| r.end_temperatures) {
            *self.strut.lock().unwrap_or_else(|e| e.into_inner()) = Some(CarriedStrut {
                variant,
                temperatures,
                at: tokio::time::Instant::now(),
            });
        }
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
                    warm: self.warm_for(job.run.variant),
                    ..sim_rig::bench::BenchOptions::default()
                };
                let sim = run::sim::run_with_sim(request, options, cancel, progress).await;
                self.carry(job.run.variant, sim.bench.as_ref());
                sim.result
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

impl BenchExecutor {
    async fn oil_reading(&self, variant: usize) -> Result<OilReading, String> {
        let plan = &self.plan;
        match &self.target {
            Target::Simulated { .. } => {
                let options = sim_rig::bench::BenchOptions {
                    warm: self.warm_for(variant),
                    ..sim_rig::bench::BenchOptions::default()
                };
                let params = plan.variants[variant].params.clone();
                let isothermal = sim_rig::model::ThermalModel::from_params(&params).is_none();
                let (reading, report) =
                    run::sim::read_oil_with_sim(&plan.rig, plan.protocol.clone(), params, options)
                        .await;
                self.carry(variant, report.as_ref());
                match reading {
                    // Why the emulated DAQ flags it, for the journal's reason if the rest gives up.
                    Ok(OilReading::Unknown) if isothermal => Err(format!(
                        "the emulated DAQ flags it invalid: {}'s thermal model is off, so the \
                         simulated strut has no temperature (set [thermal] enabled = true)",
                        plan.variants[variant].suspension_path.display()
                    )),
                    other => other,
                }
            }
            Target::Can { interface } => {
                let Some(sensor) = plan.rig.oil_temperature.as_ref() else {
                    return Err("the rig config has no [oil_temperature] sensor".into());
                };
                let mut bus = Bus::open(interface, &SocketCanOptions::default())
                    .map_err(|e| format!("cannot open the CAN interface {interface}: {e}"))?;
                run::oil_reading::read_oil(&mut bus, &plan.protocol, sensor).await
            }
        }
    }
}

impl RunExecutor for BenchExecutor {
    fn read_oil(
        &self,
        variant: usize,
    ) -> impl std::future::Future<Output = Result<OilReading, String>> {
        self.oil_reading(variant)
    }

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
