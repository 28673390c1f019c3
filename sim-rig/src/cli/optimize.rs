//! `sim-rig optimize`: the paper's design method from the command line (issue 14, parts 3-5).
//! Loads a base suspension file, runs one of `rig-optim`'s algorithms on the
//! [`SuspensionProblem`] (in parallel on the rayon pool, a progress line per iteration on
//! stderr, Ctrl-C stops and keeps the front so far), screens the front down to one
//! manufacturable design ([`choose_design`]) and writes, into `--out`:
//!
//! - `front.csv`, `front.json`: the final front, decision variables and objectives per point;
//! - `front.svg`: the front's three pairwise projections, the original and the chosen design marked;
//! - `history.csv`: per repeat and iteration the evaluations so far, the front size and its best
//!   figures (`--repeats N` runs seeds `seed .. seed + N - 1`; the front is their merged front);
//! - `chosen.toml`: the chosen, rounded design as a suspension file `sim-rig simulate` and a
//!   campaign plan take as they are, its provenance in the comments and `[variant] description`;
//! - `summary.md`: the run, the original against the chosen design, evaluations per second.
//!
//! Every design is also driven by the campaign plans' 0.05 m step, for the step overshoot the
//! summary reports; `--max-step-overshoot-pct` makes that overshoot a constraint, and `--rig`
//! makes the rig config's limits one (see [`crate::optimize::bench_limits`]).
//!
//! Bad input (an unreadable or invalid file, an unusable flag) is reported naming the file or
//! flag; `main` exits 2 for it ([`super::exit::of_optimize`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use clap::{Args, ValueEnum};
use rig_core::config::Rig;
use rig_core::excitation::{ExcitationSpec, RoadClass, RoadSpec, StepSpec};
use rig_optim::{
    ImprovedMopsoSettings, MopsoSettings, Nsga2Settings, Outcome, Progress, Solution,
    SwarmSettings, improved_mopso, mopso, nsga2,
};
use serde::Serialize;

use super::simulate::FormArg;
use crate::model::{ConfigError, Form, RunSettings, SuspensionParams};
use crate::optimize::problem::OBJECTIVE_NAMES;
use crate::optimize::{
    BenchLimits, Choice, Design, RoundingSteps, SuspensionProblem, choose_design,
};

/// `--algorithm`: which optimizer of `rig-optim` runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// The paper's improved MOPSO (Eqs. 16-24), rig-optim's default readings.
    ImprovedMopso,
    /// The standard MOPSO (Eqs. 14-15), w = 0.4, c1 = c2 = 2.
    Mopso,
    /// NSGA-II, SBX and polynomial mutation.
    Nsga2,
}

impl Algorithm {
    /// The name as given on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::ImprovedMopso => "improved-mopso",
            Self::Mopso => "mopso",
            Self::Nsga2 => "nsga2",
        }
    }
}

/// Arguments of `sim-rig optimize`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeArgs {
    /// Base suspension file: every constant but the five design variables comes from it,
    /// e.g. rig-configs/suspensions/original.toml.
    #[arg(long)]
    pub suspension: PathBuf,
    /// Optimizer.
    #[arg(long, value_enum, default_value = "improved-mopso")]
    pub algorithm: Algorithm,
    /// Population (particles or individuals); the paper's suspension run: 200.
    #[arg(long, default_value_t = 200)]
    pub population: usize,
    /// Iterations (generations) after the initial population; the paper's run: 100.
    #[arg(long, default_value_t = 100)]
    pub iterations: usize,
    /// Seed of the optimizer's random numbers (same seed, same front); repeat k uses seed + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Independent runs (seeds seed, seed + 1, ...); the front written is the non-dominated union of
    /// their fronts (the paper: 5 repeats).
    #[arg(long, default_value_t = 1)]
    pub repeats: usize,
    /// Output directory (created if missing; files in it are overwritten).
    #[arg(long)]
    pub out: PathBuf,
    /// Model form every design is integrated in.
    #[arg(long, value_enum, default_value = "paper")]
    pub form: FormArg,

    /// Road: ISO 8608 class, A to H (the paper-protocol plan: D).
    #[arg(long, default_value = "D", help_heading = "Road")]
    pub road_class: String,
    /// Road: vehicle speed, m/s (the paper-protocol plan: 3).
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 3.0,
        help_heading = "Road"
    )]
    pub road_speed_mps: f64,
    /// Road: seed of the profile (the paper-protocol plan: 8608).
    #[arg(long, default_value_t = 8608, help_heading = "Road")]
    pub road_seed: u64,
    /// Road: drive each design over this many profiles (seeds road-seed, road-seed + 1, ...) and
    /// minimise the mean of their RMS figures (1: the plan's one road).
    #[arg(long, default_value_t = 1, help_heading = "Road")]
    pub road_seeds: usize,
    /// Road: cosine fade-in and fade-out, s each (the paper-protocol plan: 0.5).
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.5,
        help_heading = "Road"
    )]
    pub road_fade_s: f64,
    /// Run length per evaluation, s (the RMS window).
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 10.0,
        help_heading = "Road"
    )]
    pub duration_s: f64,
    /// Output sample rate of each run, Hz (as `sim-rig simulate`).
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 1000.0,
        help_heading = "Road"
    )]
    pub rate_hz: f64,
    /// Longest RK4 substep, ms (as `sim-rig simulate`).
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 1.0,
        help_heading = "Road"
    )]
    pub max_step_ms: f64,

    /// Step: height of the step every design is also driven by, m (the campaign plans'
    /// `step-0.05m`: 0.05), at 1 s, for its overshoot.
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.05,
        help_heading = "Step"
    )]
    pub step_height_m: f64,
    /// Step: raised-cosine rise time, s (the campaign plans' `step-0.05m`: 0.1).
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.1,
        help_heading = "Step"
    )]
    pub step_rise_time_s: f64,
    /// Step: largest overshoot of the sprung displacement a design may have, % of the step
    /// (the campaign report's `step_overshoot_pct`); unset, the overshoot is only reported.
    #[arg(long, allow_negative_numbers = true, help_heading = "Step")]
    pub max_step_overshoot_pct: Option<f64>,

    /// Bench: a rig config (e.g. rig-configs/3wpg-3000.toml) whose limits a design must keep to be
    /// bench-tested: on the road and the step runs, each sensor's reading inside its plausible
    /// range and short of its stop-run and e-stop detectors; the actuator must be able to drive
    /// the excitations and the rig's tire spring must be the suspension file's tire.
    #[arg(long, help_heading = "Bench")]
    pub rig: Option<PathBuf>,

    /// Smallest bore minus rod diameter a design may have, mm (the wall the strut is built with).
    #[arg(long, allow_negative_numbers = true, default_value_t = SuspensionProblem::DEFAULT_MIN_BORE_ROD_GAP_MM, help_heading = "Design")]
    pub min_bore_rod_gap_mm: f64,
    /// Choice: designs within this relative margin of the best comfort are compared on
    /// suspension deflection (0.01 = 1 %).
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.01,
        help_heading = "Design"
    )]
    pub comfort_tolerance: f64,
    /// Choice: manufacturable step of the bore and rod diameters, mm.
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 1.0,
        help_heading = "Design"
    )]
    pub diameter_step_mm: f64,
    /// Choice: manufacturable step of the damping holes, mm.
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.5,
        help_heading = "Design"
    )]
    pub orifice_step_mm: f64,
    /// Choice: manufacturable step of the accumulator volume, L.
    #[arg(
        long,
        allow_negative_numbers = true,
        default_value_t = 0.5,
        help_heading = "Design"
    )]
    pub volume_step_l: f64,
    /// Choice: `[variant] name` of the chosen design's file.
    #[arg(long, default_value = "own-design", help_heading = "Design")]
    pub name: String,

    /// Worker threads for the evaluations (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// Why `sim-rig optimize` failed.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// The base suspension file could not be loaded.
    #[error("--suspension: {0}")]
    Suspension(#[from] ConfigError),
    /// The rig config could not be loaded.
    #[error("--rig: {0}")]
    Rig(ConfigError),
    /// A flag's value is unusable.
    #[error("{flag}: {message}")]
    Flag {
        /// The flag, e.g. `--population`.
        flag: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The base design does not run in the chosen form.
    #[error("{}: the base design does not run: {message}", path.display())]
    BaseDesign {
        /// The base file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// An output file could not be written.
    #[error("{}: cannot write: {source}", path.display())]
    Write {
        /// The file or directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// What a finished (or stopped) optimization did.
#[derive(Debug, Clone)]
pub struct OptimizeReport {
    /// The optimizer's result.
    pub outcome: Outcome,
    /// Wall time of the optimization, s.
    pub elapsed_s: f64,
    /// The chosen design, or why there is none.
    pub choice: Result<Choice, String>,
    /// Repeats completed (the last one possibly stopped early).
    pub repeats_done: usize,
    /// The step response's overshoot, %, of the original and of the chosen (rounded) design,
    /// each from its own run (or why there is none).
    pub step_overshoot_pct: StepOvershoots,
}

/// The step overshoot of the two designs the reports compare, %.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOvershoots {
    /// The base file's design.
    pub original: Result<f64, String>,
    /// The chosen design; `None` when none was chosen.
    pub chosen: Option<Result<f64, String>>,
}

impl StepOvershoots {
    fn of(problem: &SuspensionProblem, choice: &Result<Choice, String>) -> Self {
        let of = |d: &Design| {
            problem
                .step_overshoot_pct(d)
                .unwrap_or_else(|| Err("no step".into()))
        };
        Self {
            original: of(&Design::of(problem.base())),
            chosen: choice.as_ref().ok().map(|c| of(&c.rounded)),
        }
    }

    fn words(value: &Result<f64, String>) -> String {
        match value {
            Ok(pct) => format!("{pct:.1} %"),
            Err(e) => format!("none ({e})"),
        }
    }

    /// The original's and the chosen design's overshoot as the reports write them.
    fn both_words(&self) -> (String, String) {
        (
            Self::words(&self.original),
            self.chosen.as_ref().map_or_else(|| "-".into(), Self::words),
        )
    }
}

fn flag(flag: &'static str, message: impl Into<String>) -> OptimizeError {
    OptimizeError::Flag {
        flag,
        message: message.into(),
    }
}

fn positive(name: &'static str, value: f64) -> Result<(), OptimizeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(flag(
            name,
            format!("must be positive and finite, got {value}"),
        ))
    }
}

/// Builds the problem the flags describe.
pub fn build_problem(args: &OptimizeArgs) -> Result<SuspensionProblem, OptimizeError> {
    let base = SuspensionParams::load(&args.suspension)?;
    positive("--duration-s", args.duration_s)?;
    positive("--rate-hz", args.rate_hz)?;
    positive("--max-step-ms", args.max_step_ms)?;
    positive("--road-speed-mps", args.road_speed_mps)?;
    if !(args.road_fade_s.is_finite() && args.road_fade_s >= 0.0) {
        return Err(flag(
            "--road-fade-s",
            format!("must be >= 0, got {}", args.road_fade_s),
        ));
    }
    if !(args.min_bore_rod_gap_mm.is_finite() && args.min_bore_rod_gap_mm >= 0.0) {
        return Err(flag(
            "--min-bore-rod-gap-mm",
            format!("must be >= 0, got {}", args.min_bore_rod_gap_mm),
        ));
    }
    let class: RoadClass = serde_json::from_value(serde_json::Value::String(
        args.road_class.trim().to_uppercase(),
    ))
    .map_err(|_| {
        flag(
            "--road-class",
            format!("{:?} is not an ISO 8608 class A to H", args.road_class),
        )
    })?;
    if args.road_seeds == 0 {
        return Err(flag("--road-seeds", "needs at least 1"));
    }
    let roads: Vec<ExcitationSpec> = (0..args.road_seeds as u64)
        .map(|k| {
            let mut road = RoadSpec::new(class, args.road_speed_mps, args.duration_s);
            road.seed = Some(args.road_seed.wrapping_add(k));
            road.fade_in_s = args.road_fade_s;
            road.fade_out_s = args.road_fade_s;
            ExcitationSpec::Road(road)
        })
        .collect();
    let settings = RunSettings {
        form: args.form.into(),
        duration_s: args.duration_s,
        rate_hz: args.rate_hz,
        max_step_s: args.max_step_ms * 1e-3,
    };
    if let Some(max_pct) = args.max_step_overshoot_pct
        && !(max_pct.is_finite() && max_pct >= 0.0)
    {
        return Err(flag(
            "--max-step-overshoot-pct",
            format!("must be >= 0, got {max_pct}"),
        ));
    }
    let step = StepSpec {
        rise_time_s: args.step_rise_time_s,
        ..StepSpec::new(args.step_height_m)
    };
    let mut problem = SuspensionProblem::with_excitations(base, roads, args.road_seed, settings)
        .map_err(|e| flag("--road-*", format!("the road does not build: {e}")))?
        .with_min_bore_rod_gap_mm(args.min_bore_rod_gap_mm)
        .with_step(step, args.max_step_overshoot_pct)
        .map_err(|e| flag("--step-*", e))?;
    if let Some(path) = &args.rig {
        let rig = Rig::load(path).map_err(OptimizeError::Rig)?;
        let limits = BenchLimits::of(&rig.config)
            .map_err(|e| flag("--rig", format!("{}: {e}", path.display())))?;
        problem = problem
            .with_bench_limits(limits)
            .map_err(|e| flag("--rig", format!("{}: {e}", path.display())))?;
    }
    problem
        .check_base()
        .map_err(|e| OptimizeError::BaseDesign {
            path: args.suspension.clone(),
            message: e.to_string(),
        })?;
    Ok(problem)
}

fn check_flags(args: &OptimizeArgs) -> Result<(), OptimizeError> {
    if args.population < 4 {
        return Err(flag(
            "--population",
            format!("needs at least 4, got {}", args.population),
        ));
    }
    if args.algorithm == Algorithm::Nsga2 && args.population % 2 == 1 {
        return Err(flag(
            "--population",
            format!(
                "NSGA-II pairs its parents: give an even size, got {}",
                args.population
            ),
        ));
    }
    if args.repeats == 0 {
        return Err(flag("--repeats", "needs at least 1"));
    }
    if args.iterations == 0 {
        return Err(flag("--iterations", "needs at least 1"));
    }
    positive("--diameter-step-mm", args.diameter_step_mm)?;
    positive("--orifice-step-mm", args.orifice_step_mm)?;
    positive("--volume-step-l", args.volume_step_l)?;
    if !(args.comfort_tolerance.is_finite() && args.comfort_tolerance >= 0.0) {
        return Err(flag(
            "--comfort-tolerance",
            format!("must be >= 0, got {}", args.comfort_tolerance),
        ));
    }
    if args.name.trim().is_empty() {
        return Err(flag("--name", "must not be empty"));
    }
    Ok(())
}

/// One row of `history.csv`.
#[derive(Debug, Clone, Serialize)]
struct HistoryRow {
    repeat: usize,
    iteration: usize,
    evaluations: usize,
    front_size: usize,
    feasible_in_front: usize,
    elapsed_s: f64,
    best: [f64; 3],
}

/// Sets the flag on the first Ctrl-C (SIGINT); a second one ends the process (130). Returns once
/// the handler is installed, so a Ctrl-C during the first iteration is already caught.
fn watch_ctrl_c(stop: Arc<AtomicBool>) {
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<()>();
    std::thread::spawn(move || {
        let Ok(rt) = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
        else {
            let _ = ready_tx.send(());
            return;
        };
        rt.block_on(async {
            use tokio::signal::unix::{SignalKind, signal};
            let Ok(mut interrupt) = signal(SignalKind::interrupt()) else {
                let _ = ready_tx.send(());
                return;
            };
            let _ = ready_tx.send(());
            if interrupt.recv().await.is_some() {
                stop.store(true, Ordering::SeqCst);
                eprintln!(
                    "sim-rig optimize: Ctrl-C: stopping after this iteration, the front so far is kept (Ctrl-C again to abort)"
                );
            }
            if interrupt.recv().await.is_some() {
                std::process::exit(130);
            }
        });
    });
    let _ = ready_rx.recv();
}

fn format_duration(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let s = s.round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}

/// Runs `sim-rig optimize`: writes the files of the module doc into `--out`. `stop` stops the
/// run after the current iteration (Ctrl-C sets it in `main`; tests set it directly).
pub fn run_with_stop(
    args: &OptimizeArgs,
    stop: Arc<AtomicBool>,
) -> Result<OptimizeReport, OptimizeError> {
    check_flags(args)?;
    let problem = build_problem(args)?;
    std::fs::create_dir_all(&args.out).map_err(|source| OptimizeError::Write {
        path: args.out.clone(),
        source,
    })?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .map_err(|e| flag("--threads", e.to_string()))?;
    let threads = pool.current_num_threads();

    let started = Instant::now();
    let mut history: Vec<HistoryRow> = Vec::new();
    let quiet = args.quiet;
    let mut fronts: Vec<Solution> = Vec::new();
    let mut evaluations = 0;
    let mut last: Option<Outcome> = None;
    let mut repeats_done = 0;
    for repeat in 0..args.repeats {
        let seed = args.seed.wrapping_add(repeat as u64);
        let evaluations_before = evaluations;
        let callback = |p: &Progress<'_>| {
            let elapsed_s = started.elapsed().as_secs_f64();
            let feasible: Vec<&Solution> = p
                .front
                .iter()
                .filter(|s| s.evaluation.is_feasible())
                .collect();
            let best = [0, 1, 2].map(|k| {
                feasible
                    .iter()
                    .map(|s| s.objectives()[k])
                    .fold(f64::NAN, f64::min)
            });
            history.push(HistoryRow {
                repeat,
                iteration: p.iteration,
                evaluations: evaluations_before + p.evaluations,
                front_size: p.front.len(),
                feasible_in_front: feasible.len(),
                elapsed_s,
                best,
            });
            if !quiet {
                let done = repeat * (p.iterations + 1) + p.iteration + 1;
                let total = args.repeats * (p.iterations + 1);
                let eta_s = elapsed_s / done as f64 * (total - done) as f64;
                eprintln!(
                    "repeat {}/{} iteration {}/{}: {} evaluations ({:.0}/s), front {} ({} feasible), best acc {:.4} m/s^2, elapsed {}, ETA {}",
                    repeat + 1,
                    args.repeats,
                    p.iteration,
                    p.iterations,
                    evaluations_before + p.evaluations,
                    (evaluations_before + p.evaluations) as f64 / elapsed_s.max(1e-9),
                    p.front.len(),
                    feasible.len(),
                    best[0],
                    format_duration(elapsed_s),
                    format_duration(eta_s),
                );
            }
            if stop.load(Ordering::SeqCst) {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        };
        let outcome = pool.install(|| match args.algorithm {
            Algorithm::ImprovedMopso => {
                let settings = ImprovedMopsoSettings {
                    swarm: SwarmSettings {
                        population: args.population,
                        iterations: args.iterations,
                        parallel: true,
                        ..SwarmSettings::default()
                    },
                    ..ImprovedMopsoSettings::default()
                };
                improved_mopso::run(&problem, &settings, seed, callback)
            }
            Algorithm::Mopso => {
                let settings = MopsoSettings {
                    swarm: SwarmSettings {
                        population: args.population,
                        iterations: args.iterations,
                        parallel: true,
                        ..SwarmSettings::default()
                    },
                    ..MopsoSettings::default()
                };
                mopso::run(&problem, &settings, seed, callback)
            }
            Algorithm::Nsga2 => {
                let settings = Nsga2Settings {
                    population: args.population,
                    iterations: args.iterations,
                    parallel: true,
                    ..Nsga2Settings::default()
                };
                nsga2::run(&problem, &settings, seed, callback)
            }
        });
        evaluations += outcome.evaluations;
        repeats_done += 1;
        fronts.extend(outcome.front.iter().cloned());
        let stopped = outcome.stopped_early;
        last = Some(outcome);
        if stopped {
            break;
        }
    }
    let last = last.expect("at least one repeat");
    let merged: Vec<&rig_optim::Evaluation> = fronts.iter().map(|s| &s.evaluation).collect();
    let keep = rig_optim::pareto::non_dominated_indices(&merged);
    let outcome = Outcome {
        front: keep.into_iter().map(|i| fronts[i].clone()).collect(),
        iterations: last.iterations,
        evaluations,
        stopped_early: last.stopped_early,
    };
    let elapsed_s = started.elapsed().as_secs_f64();

    let steps = RoundingSteps {
        diameter_mm: args.diameter_step_mm,
        orifice_mm: args.orifice_step_mm,
        volume_l: args.volume_step_l,
    };
    let choice = choose_design(&problem, &outcome.front, &steps, args.comfort_tolerance)
        .map_err(|e| e.to_string());
    let step_overshoot_pct = StepOvershoots::of(&problem, &choice);
    let report = OptimizeReport {
        outcome,
        elapsed_s,
        choice,
        repeats_done,
        step_overshoot_pct,
    };
    write_outputs(args, &problem, &report, &history, threads)?;
    Ok(report)
}

/// Runs `sim-rig optimize` with Ctrl-C stopping it (the front so far is kept).
pub fn run(args: &OptimizeArgs) -> Result<OptimizeReport, OptimizeError> {
    let stop = Arc::new(AtomicBool::new(false));
    watch_ctrl_c(stop.clone());
    run_with_stop(args, stop)
}

/// `front.json`.
#[derive(Serialize)]
struct FrontJson<'a> {
    algorithm: &'static str,
    seed: u64,
    repeats_asked: usize,
    repeats_done: usize,
    population: usize,
    iterations_asked: usize,
    iterations_done: usize,
    evaluations: usize,
    stopped_early: bool,
    form: Form,
    suspension_file: &'a Path,
    excitations: &'a [ExcitationSpec],
    min_bore_rod_gap_mm: f64,
    step: Option<&'a StepSpec>,
    max_step_overshoot_pct: Option<f64>,
    rig_file: Option<&'a Path>,
    points: Vec<FrontPoint>,
}

#[derive(Serialize)]
struct FrontPoint {
    variables: Design,
    objectives: Objectives,
    constraint_violation: f64,
}

#[derive(Serialize)]
struct Objectives {
    body_acceleration_rms_mps2: f64,
    suspension_deflection_rms_m: f64,
    tire_deflection_rms_m: f64,
}

impl Objectives {
    fn of(o: &[f64]) -> Self {
        Self {
            body_acceleration_rms_mps2: o[0],
            suspension_deflection_rms_m: o[1],
            tire_deflection_rms_m: o[2],
        }
    }
}

fn write_file(
    path: PathBuf,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), OptimizeError> {
    let result = (|| {
        let mut file = std::io::BufWriter::new(std::fs::File::create(&path)?);
        write(&mut file)?;
        file.flush()
    })();
    result.map_err(|source| OptimizeError::Write { path, source })
}

fn write_outputs(
    args: &OptimizeArgs,
    problem: &SuspensionProblem,
    report: &OptimizeReport,
    history: &[HistoryRow],
    threads: usize,
) -> Result<(), OptimizeError> {
    let front = &report.outcome.front;
    write_file(args.out.join("front.csv"), |f| {
        writeln!(
            f,
            "{},{},constraint_violation",
            Design::NAMES.join(","),
            OBJECTIVE_NAMES.join(",")
        )?;
        for s in front {
            let cells: Vec<String> = s
                .variables
                .iter()
                .chain(s.objectives())
                .map(|v| format!("{v:.9e}"))
                .collect();
            writeln!(
                f,
                "{},{:.9e}",
                cells.join(","),
                s.evaluation.constraint_violation
            )?;
        }
        Ok(())
    })?;
    let json = FrontJson {
        algorithm: args.algorithm.name(),
        seed: args.seed,
        repeats_asked: args.repeats,
        repeats_done: report.repeats_done,
        population: args.population,
        iterations_asked: args.iterations,
        iterations_done: report.outcome.iterations,
        evaluations: report.outcome.evaluations,
        stopped_early: report.outcome.stopped_early,
        form: problem.form(),
        suspension_file: &args.suspension,
        excitations: problem.excitations(),
        min_bore_rod_gap_mm: problem.min_bore_rod_gap_mm(),
        step: problem.step(),
        max_step_overshoot_pct: problem.max_step_overshoot_pct(),
        rig_file: args.rig.as_deref(),
        points: front
            .iter()
            .map(|s| FrontPoint {
                variables: Design::from_vector(&s.variables),
                objectives: Objectives::of(s.objectives()),
                constraint_violation: s.evaluation.constraint_violation,
            })
            .collect(),
    };
    write_file(args.out.join("front.json"), |f| {
        serde_json::to_writer_pretty(&mut *f, &json).map_err(std::io::Error::other)?;
        writeln!(f)
    })?;
    write_file(args.out.join("history.csv"), |f| {
        writeln!(
            f,
            "repeat,iteration,evaluations,front_size,feasible_in_front,elapsed_s,best_{},best_{},best_{}",
            OBJECTIVE_NAMES[0], OBJECTIVE_NAMES[1], OBJECTIVE_NAMES[2]
        )?;
        for h in history {
            writeln!(
                f,
                "{},{},{},{},{},{:.3},{:.9e},{:.9e},{:.9e}",
                h.repeat,
                h.iteration,
                h.evaluations,
                h.front_size,
                h.feasible_in_front,
                h.elapsed_s,
                h.best[0],
                h.best[1],
                h.best[2]
            )?;
        }
        Ok(())
    })?;
    if let Ok(choice) = &report.choice {
        let text = chosen_toml(args, problem, report, choice);
        write_file(args.out.join("chosen.toml"), |f| {
            f.write_all(text.as_bytes())
        })?;
    } else {
        // A stale chosen.toml from an earlier run must not pass for this run's.
        let _ = std::fs::remove_file(args.out.join("chosen.toml"));
    }
    let original = problem.assess(&Design::of(problem.base())).objectives;
    let chosen = report
        .choice
        .as_ref()
        .ok()
        .map(|c| c.rounded_assessment.objectives);
    match crate::optimize::plot::front_svg(front, original, chosen) {
        Ok(svg) => write_file(args.out.join("front.svg"), |f| f.write_all(svg.as_bytes()))?,
        Err(e) => eprintln!("sim-rig optimize: front.svg not drawn: {e}"),
    }
    let summary = summary_md(args, problem, report, threads);
    write_file(args.out.join("summary.md"), |f| {
        f.write_all(summary.as_bytes())
    })
}

fn provenance(args: &OptimizeArgs, problem: &SuspensionProblem, report: &OptimizeReport) -> String {
    let mut constraints = String::new();
    if let Some(max_pct) = problem.max_step_overshoot_pct() {
        constraints += &format!(", step overshoot at most {max_pct} %");
    }
    if let (Some(path), Some(limits)) = (&args.rig, problem.bench_limits()) {
        constraints += &format!(
            ", within the limits of rig {} ({})",
            limits.rig_name,
            path.display()
        );
    }
    format!(
        "sim-rig optimize --algorithm {} --seed {}{} --population {} --iterations {}{} on {} ({:?} form, {}{constraints}), front of {} points",
        args.algorithm.name(),
        args.seed,
        if args.repeats > 1 {
            format!(
                " --repeats {} ({} done, fronts merged)",
                args.repeats, report.repeats_done
            )
        } else {
            String::new()
        },
        args.population,
        report.outcome.iterations,
        if report.outcome.stopped_early {
            format!(" (stopped early, {} asked)", args.iterations)
        } else {
            String::new()
        },
        args.suspension.display(),
        problem.form(),
        road_words(problem),
        report.outcome.front.len()
    )
}

fn road_words(problem: &SuspensionProblem) -> String {
    match problem.excitation() {
        ExcitationSpec::Road(r) => {
            let n = problem.excitations().len();
            let seed = r.seed.unwrap_or_default();
            format!(
                "ISO 8608 class {:?} road at {} m/s, seed {}, {} s",
                r.class,
                r.speed_mps,
                if n > 1 {
                    format!("{seed} to {} (mean of {n})", seed + n as u64 - 1)
                } else {
                    seed.to_string()
                },
                r.duration_s
            )
        }
        other => other.kind().to_string(),
    }
}

fn chosen_toml(
    args: &OptimizeArgs,
    problem: &SuspensionProblem,
    report: &OptimizeReport,
    choice: &Choice,
) -> String {
    let o = choice.original_assessment.objectives;
    let r = choice.rounded_assessment.objectives;
    let c = choice.change_percent();
    let mut params = choice.rounded.apply(problem.base());
    params.variant.name = args.name.clone();
    params.variant.description = format!(
        "chosen by {}; rounded design: RMS body acceleration {:.4} m/s^2 ({:+.1} % vs original), \
         suspension deflection {:.3} mm ({:+.1} %), tire deflection {:.3} mm ({:+.1} %) on the model",
        provenance(args, problem, report),
        r[0],
        c[0],
        r[1] * 1e3,
        c[1],
        r[2] * 1e3,
        c[2]
    );
    let body = toml::to_string(&params).unwrap_or_default();
    let raw = choice.raw_assessment.objectives;
    let (step_original, step_chosen) = report.step_overshoot_pct.both_words();
    format!(
        "# A suspension design chosen by `sim-rig optimize` (issue 14): every constant but the five design\n\
         # variables (piston and rod diameters, the two damping holes, the accumulator volume) is the base file's.\n\
         #\n\
         # Provenance: {}.\n\
         # Choice: front point {} of {} ({} candidates with tire deflection no worse than the original's),\n\
         # rounded to {} mm diameters, {} mm holes, {} L volume.\n\
         #\n\
         #                                  original    optimizer's point   rounded (this file)\n\
         # RMS body acceleration, m/s^2   {:>10.5}    {:>10.5}          {:>10.5}  ({:+.1} %)\n\
         # RMS suspension deflection, mm  {:>10.4}    {:>10.4}          {:>10.4}  ({:+.1} %)\n\
         # RMS tire deflection, mm        {:>10.4}    {:>10.4}          {:>10.4}  ({:+.1} %)\n\
         #\n\
         # Step overshoot ({} m step, {} s rise, sprung displacement): {} original, {} this file.\n\
         # Optimizer's point before rounding: d2 {:.3} mm, d1 {:.3} mm, dz {:.3} mm, dj {:.3} mm, V0 {:.3} L.\n\n{}",
        provenance(args, problem, report),
        choice.front_index,
        report.outcome.front.len(),
        choice.candidates,
        args.diameter_step_mm,
        args.orifice_step_mm,
        args.volume_step_l,
        o[0],
        raw[0],
        r[0],
        c[0],
        o[1] * 1e3,
        raw[1] * 1e3,
        r[1] * 1e3,
        c[1],
        o[2] * 1e3,
        raw[2] * 1e3,
        r[2] * 1e3,
        c[2],
        args.step_height_m,
        args.step_rise_time_s,
        step_original,
        step_chosen,
        choice.raw.piston_diameter_mm,
        choice.raw.rod_diameter_mm,
        choice.raw.thick_orifice_diameter_mm,
        choice.raw.slender_orifice_diameter_mm,
        choice.raw.charge_volume_l,
        body
    )
}

fn summary_md(
    args: &OptimizeArgs,
    problem: &SuspensionProblem,
    report: &OptimizeReport,
    threads: usize,
) -> String {
    let out = &report.outcome;
    let feasible = out
        .front
        .iter()
        .filter(|s| s.evaluation.is_feasible())
        .count();
    let mut s = format!(
        "# sim-rig optimize: {}\n\n\
         - Run: {}.\n\
         - {} iterations of {}, {} model evaluations in {:.1} s on {} threads: {:.1} evaluations/s{}.\n\
         - Front: {} points, {} feasible. Files: `front.csv`, `front.json`, `front.svg`, `history.csv`{}.\n\n",
        args.algorithm.name(),
        provenance(args, problem, report),
        out.iterations,
        args.iterations,
        out.evaluations,
        report.elapsed_s,
        threads,
        out.evaluations as f64 / report.elapsed_s.max(1e-9),
        if out.stopped_early {
            " (stopped early by Ctrl-C: the front so far)"
        } else {
            ""
        },
        out.front.len(),
        feasible,
        if report.choice.is_ok() {
            ", `chosen.toml`"
        } else {
            ""
        },
    );
    match &report.choice {
        Ok(c) => {
            let o = c.original_assessment.objectives;
            let r = c.rounded_assessment.objectives;
            let raw = c.raw_assessment.objectives;
            let pct = c.change_percent();
            let (step_original, step_chosen) = report.step_overshoot_pct.both_words();
            let d = |d: &Design| {
                format!(
                    "{:.2} | {:.2} | {:.2} | {:.2} | {:.2}",
                    d.piston_diameter_mm,
                    d.rod_diameter_mm,
                    d.thick_orifice_diameter_mm,
                    d.slender_orifice_diameter_mm,
                    d.charge_volume_l
                )
            };
            s += &format!(
                "## Chosen design\n\n\
                 Rule: tire deflection no worse than the original's, then the best ride comfort (within {:.1} %, the least \
                 suspension deflection), rounded to {} mm / {} mm / {} L and re-evaluated.\n\n\
                 | design | d2, mm | d1, mm | dz, mm | dj, mm | V0, L |\n|---|---|---|---|---|---|\n\
                 | original | {} |\n| optimizer's point {} | {} |\n| rounded (`chosen.toml`) | {} |\n\n\
                 | objective (model, same road) | original | optimizer's point | rounded | change |\n|---|---|---|---|---|\n\
                 | RMS body acceleration, m/s^2 | {:.5} | {:.5} | {:.5} | {:+.1} % |\n\
                 | RMS suspension deflection, mm | {:.4} | {:.4} | {:.4} | {:+.1} % |\n\
                 | RMS tire deflection, mm | {:.4} | {:.4} | {:.4} | {:+.1} % |\n\n\
                 Step ({} m, {} s rise) overshoot of the sprung displacement: original {}, rounded {}{}.\n",
                args.comfort_tolerance * 100.0,
                args.diameter_step_mm,
                args.orifice_step_mm,
                args.volume_step_l,
                d(&c.original),
                c.front_index,
                d(&c.raw),
                d(&c.rounded),
                o[0],
                raw[0],
                r[0],
                pct[0],
                o[1] * 1e3,
                raw[1] * 1e3,
                r[1] * 1e3,
                pct[1],
                o[2] * 1e3,
                raw[2] * 1e3,
                r[2] * 1e3,
                pct[2],
                args.step_height_m,
                args.step_rise_time_s,
                step_original,
                step_chosen,
                problem
                    .max_step_overshoot_pct()
                    .map_or_else(String::new, |max| format!(" (limit {max} %)")),
            );
        }
        Err(e) => s += &format!("## No design chosen\n\n{e}\n"),
    }
    s
}
