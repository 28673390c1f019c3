//! The suspension design problem of the paper (section 2.2.2, Table 3) as a
//! [`rig_optim::Problem`]: five structural parameters of the strut, three RMS objectives of one
//! offline run on an ISO 8608 road, and the model's own limits as constraint violations.
//!
//! Decision variables, in this order ([`Design`]), each mapped onto one field of a base
//! suspension file (everything else, the form's constants and the gas mode included, stays as the
//! base file says):
//!
//! | # | paper | range (Table 3) | suspension file field |
//! |---|-------|-----------------|-----------------------|
//! | 0 | d2 | 55-90 mm | `strut.piston_diameter_mm` |
//! | 1 | d1 | 20-50 mm | `strut.rod_diameter_mm` |
//! | 2 | dz | 2-9 mm | `orifices.thick_diameter_mm` |
//! | 3 | dj | 2-9 mm | `orifices.slender_diameter_mm` |
//! | 4 | V0 | 2-7 L | `gas.charge_volume_l` |
//!
//! The slender orifices' length `orifices.slender_length_mm` is kept from the base file (the
//! paper's Table 3 does not vary it).
//!
//! Objectives (all minimised, SI units): RMS body acceleration (m/s^2), RMS suspension dynamic
//! deflection (m), RMS tire deflection (m), exactly the figures `sim-rig simulate` prints for the
//! same suspension, excitation and run settings: the evaluation calls the same
//! [`simulate()`](crate::model::simulate()) on the same signal. With several excitations
//! ([`SuspensionProblem::with_excitations`], e.g. one road driven with several seeds) each
//! objective is the mean of the runs' figures, and the lift-off check takes the largest peak.
//!
//! Constraints, as a violation in tiers so that an optimizer is led from the worst kind of
//! failure towards feasibility (each tier's overshoot is squashed into `[0, 1)` by
//! `s / (1 + s)`, so a higher tier is always worse than a lower one):
//!
//! - tier 3, the strut cannot be built: bore minus rod diameter below the wall
//!   [`SuspensionProblem::min_bore_rod_gap_mm`] (default 10 mm: a 5 mm radial land for the
//!   piston seal and the rod guide), or the modified file fails rig-core's validation (which
//!   includes a rest compression beyond the stroke: a strut that cannot carry the sprung weight
//!   is no design, whatever equations the dynamics are integrated with);
//! - tier 2, no static equilibrium: [`static_equilibrium`] refuses the design (the accumulator
//!   would be empty at rest; checked in both forms);
//! - tier 1, the run fails ([`ModelError`]: stroke exceeded, accumulator emptied, gas collapsed,
//!   diverged), measured by the part of the run not completed;
//! - tier 0, limits of a completed run, each measured by its relative excess and the excesses
//!   added: tire lift-off, the peak absolute tire dynamic load of a road run above the static tire
//!   load `(m_s + m_u) g` (the usual road-holding constraint `|F_d| < F_s`; `g` from the file's
//!   `[model] gravity_mps2`, in both forms); with [`SuspensionProblem::with_bench_limits`] (`sim-rig
//!   optimize --rig`), a reading beyond what the bench lets a run go on with
//!   ([`BenchLimits`]), on every run; with a step limit
//!   ([`SuspensionProblem::with_step`], `--max-step-overshoot-pct`), the step response's
//!   overshoot above it.
//!
//! The step run: the design is also driven by a step (the campaign plans' `step-0.05m`, 0.05 m
//! with a 0.1 s rise at 1 s, in the CLI) when a step limit is set, or when bench limits are, since
//! the bench test drives the step too. Its overshoot is rig-core's [`step_metrics`] of the
//! sprung displacement from the step's start, the figure the campaign report gives
//! (`step_overshoot_pct`), with the level before the step the static equilibrium (0 in the
//! trace, where the bench's pre-roll reference puts it). The step run enters no objective.
//!
//! A point whose run did not complete has no objective values; it gets
//! [`SuspensionProblem::FAILED_OBJECTIVE`] for each (finite, never NaN): under constrained
//! dominance a feasible point always beats it, so the placeholder never competes with a real
//! figure.

use rig_core::config::{Issue, Validate};
use rig_core::excitation::{
    BuildContext, Excitation, ExcitationError, ExcitationSpec, RoadClass, RoadSpec, StepSpec,
};
use rig_core::metrics::step::{StepSpec as StepJudging, step_metrics};
use rig_optim::{Bounds, Evaluation, Problem};
use serde::Serialize;

use super::bench_limits::BenchLimits;
use crate::model::{
    Form, ModelError, QuarterCar, RunMetrics, RunSettings, SuspensionParams, Trace, simulate,
    static_equilibrium,
};

/// The paper-protocol plan's `road-class-d` excitation (`rig-configs/campaigns/paper-protocol.toml`):
/// ISO 8608 class D at 3 m/s, seed 8608, 10 s, half-second fades in and out.
pub fn paper_protocol_road() -> ExcitationSpec {
    let mut road = RoadSpec::new(RoadClass::D, 3.0, 10.0);
    road.seed = Some(8608);
    road.fade_in_s = 0.5;
    road.fade_out_s = 0.5;
    ExcitationSpec::Road(road)
}

/// The five decision variables, in the order of the optimizer's vector.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Design {
    /// d2, hydraulic cylinder inner (piston) diameter, mm.
    pub piston_diameter_mm: f64,
    /// d1, piston rod diameter, mm.
    pub rod_diameter_mm: f64,
    /// dz, thick-walled damping hole diameter, mm.
    pub thick_orifice_diameter_mm: f64,
    /// dj, slender damping holes' diameter, mm.
    pub slender_orifice_diameter_mm: f64,
    /// V0, accumulator charge volume, L.
    pub charge_volume_l: f64,
}

impl Design {
    /// Column names of the variables, in vector order (CSV headers).
    pub const NAMES: [&'static str; 5] = [
        "piston_diameter_mm",
        "rod_diameter_mm",
        "thick_orifice_diameter_mm",
        "slender_orifice_diameter_mm",
        "charge_volume_l",
    ];

    /// The paper's Table 3 ranges, in vector order.
    pub const TABLE3_BOUNDS: [Bounds; 5] = [
        Bounds::new(55.0, 90.0),
        Bounds::new(20.0, 50.0),
        Bounds::new(2.0, 9.0),
        Bounds::new(2.0, 9.0),
        Bounds::new(2.0, 7.0),
    ];

    /// The design an optimizer's vector stands for (`x.len() == 5`).
    pub fn from_vector(x: &[f64]) -> Self {
        Self {
            piston_diameter_mm: x[0],
            rod_diameter_mm: x[1],
            thick_orifice_diameter_mm: x[2],
            slender_orifice_diameter_mm: x[3],
            charge_volume_l: x[4],
        }
    }

    /// The optimizer's vector.
    pub fn to_vector(&self) -> [f64; 5] {
        [
            self.piston_diameter_mm,
            self.rod_diameter_mm,
            self.thick_orifice_diameter_mm,
            self.slender_orifice_diameter_mm,
            self.charge_volume_l,
        ]
    }

    /// The design a suspension file describes.
    pub fn of(params: &SuspensionParams) -> Self {
        Self {
            piston_diameter_mm: params.strut.piston_diameter_mm,
            rod_diameter_mm: params.strut.rod_diameter_mm,
            thick_orifice_diameter_mm: params.orifices.thick_diameter_mm,
            slender_orifice_diameter_mm: params.orifices.slender_diameter_mm,
            charge_volume_l: params.gas.charge_volume_l,
        }
    }

    /// `base` with this design's five fields.
    pub fn apply(&self, base: &SuspensionParams) -> SuspensionParams {
        let mut p = base.clone();
        p.strut.piston_diameter_mm = self.piston_diameter_mm;
        p.strut.rod_diameter_mm = self.rod_diameter_mm;
        p.orifices.thick_diameter_mm = self.thick_orifice_diameter_mm;
        p.orifices.slender_diameter_mm = self.slender_orifice_diameter_mm;
        p.gas.charge_volume_l = self.charge_volume_l;
        p
    }
}

/// Everything one evaluation found, for reports (the optimizer sees only its [`Evaluation`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// Each run's figures, one per excitation, when every run completed (else empty).
    pub metrics: Vec<RunMetrics>,
    /// The three objectives (placeholders when the run did not complete).
    pub objectives: [f64; 3],
    /// Total constraint violation; 0 is feasible.
    pub violation: f64,
    /// Why the point is infeasible, one line per constraint broken; empty when feasible.
    pub reasons: Vec<String>,
    /// Overshoot of the step response, %, when the evaluation drove the step.
    pub step_overshoot_pct: Option<f64>,
}

impl Assessment {
    /// Whether every constraint holds.
    pub fn is_feasible(&self) -> bool {
        self.violation <= 0.0
    }

    /// What the optimizer is told.
    pub fn evaluation(&self) -> Evaluation {
        Evaluation {
            objectives: self.objectives.to_vec(),
            constraint_violation: self.violation,
        }
    }
}

/// The suspension design problem: a base file, a road and the run settings.
#[derive(Debug)]
pub struct SuspensionProblem {
    base: SuspensionParams,
    bounds: [Bounds; 5],
    specs: Vec<ExcitationSpec>,
    signals: Vec<Excitation>,
    settings: RunSettings,
    min_bore_rod_gap_mm: f64,
    bench: Option<BenchLimits>,
    step: Option<StepCheck>,
}

/// The step every design is also driven by, and the overshoot it may have.
#[derive(Debug)]
struct StepCheck {
    spec: StepSpec,
    signal: Excitation,
    max_overshoot_pct: Option<f64>,
}

/// Squashes an overshoot `s >= 0` into `[0, 1)`.
fn squash(s: f64) -> f64 {
    let s = if s.is_finite() { s.max(0.0) } else { 1e300 };
    s / (1.0 + s)
}

impl SuspensionProblem {
    /// Each objective of a run that did not complete.
    pub const FAILED_OBJECTIVE: f64 = 1.0e3;

    /// Default wall between bore and rod, mm (see the module doc).
    pub const DEFAULT_MIN_BORE_ROD_GAP_MM: f64 = 10.0;

    /// The problem on `base` under the excitation `spec` (built with seed `seed` if the spec has
    /// none of its own, at the run's sample rate), with Table 3's bounds and the default wall.
    pub fn new(
        base: SuspensionParams,
        spec: ExcitationSpec,
        seed: u64,
        settings: RunSettings,
    ) -> Result<Self, ExcitationError> {
        Self::with_excitations(base, vec![spec], seed, settings)
    }

    /// As [`new`](Self::new) with several excitations: the objectives are the means of the runs'
    /// figures (`specs` must not be empty).
    pub fn with_excitations(
        base: SuspensionParams,
        specs: Vec<ExcitationSpec>,
        seed: u64,
        settings: RunSettings,
    ) -> Result<Self, ExcitationError> {
        let context = BuildContext {
            seed,
            rate_hz: settings.rate_hz,
            base_dir: std::path::PathBuf::from("."),
        };
        let signals = specs
            .iter()
            .map(|spec| spec.build(&context))
            .collect::<Result<Vec<_>, _>>()?;
        assert!(!signals.is_empty(), "a problem needs an excitation");
        Ok(Self {
            base,
            bounds: Design::TABLE3_BOUNDS,
            specs,
            signals,
            settings,
            min_bore_rod_gap_mm: Self::DEFAULT_MIN_BORE_ROD_GAP_MM,
            bench: None,
            step: None,
        })
    }

    fn context(&self) -> BuildContext {
        BuildContext {
            seed: 0,
            rate_hz: self.settings.rate_hz,
            base_dir: std::path::PathBuf::from("."),
        }
    }

    /// The same problem for a design to be bench-tested on a rig: every run must keep the
    /// readings inside `limits`' bands (a tier-0 violation otherwise). Refused, saying why, when
    /// the base file's tire is not the rig's tire spring or the actuator cannot follow one of
    /// the excitations (no design could be tested then).
    pub fn with_bench_limits(mut self, limits: BenchLimits) -> Result<Self, String> {
        let (bench_kt, file_kt) = (
            limits.tire_stiffness_n_per_m,
            self.base.tire.stiffness_n_per_m,
        );
        if bench_kt != file_kt {
            return Err(format!(
                "the rig's tire spring is {bench_kt} N/m but the suspension file's tire.stiffness_n_per_m \
                 is {file_kt} N/m: the tire is part of the bench, so the model would evaluate another tire"
            ));
        }
        self.bench = Some(limits);
        self.check_excitations_on_bench()?;
        Ok(self)
    }

    /// The same problem with every design also driven by the step `spec` (its duration is the
    /// run's), its overshoot at most `max_overshoot_pct` when given (a tier-0 violation
    /// otherwise). Without a limit the step is only run for reports
    /// ([`step_overshoot_pct`](Self::step_overshoot_pct)) and when bench limits are set.
    pub fn with_step(
        mut self,
        mut spec: StepSpec,
        max_overshoot_pct: Option<f64>,
    ) -> Result<Self, String> {
        spec.duration_s = self.settings.duration_s;
        let signal = ExcitationSpec::Step(spec.clone())
            .build(&self.context())
            .map_err(|e| format!("the step does not build: {e}"))?;
        self.step = Some(StepCheck {
            spec,
            signal,
            max_overshoot_pct,
        });
        self.check_excitations_on_bench()?;
        Ok(self)
    }

    fn check_excitations_on_bench(&self) -> Result<(), String> {
        let Some(bench) = &self.bench else {
            return Ok(());
        };
        let step = self
            .step
            .iter()
            .map(|s| (&s.signal, "the step".to_string()));
        let roads = self
            .signals
            .iter()
            .enumerate()
            .map(|(k, s)| (s, format!("road {} of {}", k + 1, self.signals.len())));
        for (signal, name) in roads.chain(step) {
            bench.check_excitation(signal).map_err(|e| {
                format!(
                    "the actuator of rig {} cannot drive {name}: {e}",
                    bench.rig_name
                )
            })?;
        }
        Ok(())
    }

    /// The bench limits every run is checked against, if any.
    pub fn bench_limits(&self) -> Option<&BenchLimits> {
        self.bench.as_ref()
    }

    /// The step designs are also driven by, if any.
    pub fn step(&self) -> Option<&StepSpec> {
        self.step.as_ref().map(|s| &s.spec)
    }

    /// The step overshoot limit, %, if any.
    pub fn max_step_overshoot_pct(&self) -> Option<f64> {
        self.step.as_ref().and_then(|s| s.max_overshoot_pct)
    }

    /// The step response's overshoot of `design`, %, from its own run (`None` without a step).
    pub fn step_overshoot_pct(&self, design: &Design) -> Option<Result<f64, String>> {
        let step = self.step.as_ref()?;
        let params = design.apply(&self.base);
        Some(
            simulate(&params, &step.signal, &self.settings)
                .map_err(|e| e.to_string())
                .and_then(|run| self.overshoot_pct(step, &run.trace)),
        )
    }

    /// rig-core's step overshoot of the sprung displacement in `trace` (see the module doc).
    fn overshoot_pct(&self, step: &StepCheck, trace: &Trace) -> Result<f64, String> {
        let rate_hz = self.settings.rate_hz;
        let start_s = step.spec.start_s;
        let first = ((start_s * rate_hz).ceil().max(0.0) as usize).min(trace.t_s.len());
        let delay_s = (first as f64 / rate_hz - start_s).max(0.0);
        step_metrics(
            &trace.sprung_displacement_m[first..],
            rate_hz,
            delay_s,
            0.0,
            &StepJudging::at(start_s),
        )
        .map(|m| m.overshoot_pct)
        .map_err(|e| format!("the step response has no overshoot figure: {e}"))
    }

    /// The same problem with another bore-to-rod wall, mm.
    pub fn with_min_bore_rod_gap_mm(mut self, gap_mm: f64) -> Self {
        self.min_bore_rod_gap_mm = gap_mm;
        self
    }

    /// The smallest `d2 - d1` a design may have, mm.
    pub fn min_bore_rod_gap_mm(&self) -> f64 {
        self.min_bore_rod_gap_mm
    }

    /// The base suspension file's parameters.
    pub fn base(&self) -> &SuspensionParams {
        &self.base
    }

    /// The (first) excitation every design is driven with.
    pub fn excitation(&self) -> &ExcitationSpec {
        &self.specs[0]
    }

    /// Every excitation each design is driven with.
    pub fn excitations(&self) -> &[ExcitationSpec] {
        &self.specs
    }

    /// The run settings (form, duration, rate, step).
    pub fn settings(&self) -> &RunSettings {
        &self.settings
    }

    /// Evaluates one design with every detail.
    pub fn assess(&self, design: &Design) -> Assessment {
        let failed = |violation: f64, reasons: Vec<String>| Assessment {
            metrics: Vec::new(),
            objectives: [Self::FAILED_OBJECTIVE; 3],
            violation,
            reasons,
            step_overshoot_pct: None,
        };
        let params = design.apply(&self.base);

        // Tier 3: buildable and valid.
        let gap_mm = design.piston_diameter_mm - design.rod_diameter_mm;
        let mut overshoot = 0.0;
        let mut reasons = Vec::new();
        if gap_mm.is_nan() || gap_mm < self.min_bore_rod_gap_mm {
            overshoot += (self.min_bore_rod_gap_mm - gap_mm) / self.min_bore_rod_gap_mm.max(1.0);
            reasons.push(format!(
                "bore {:.2} mm minus rod {:.2} mm is {gap_mm:.2} mm, below the {} mm wall",
                design.piston_diameter_mm, design.rod_diameter_mm, self.min_bore_rod_gap_mm
            ));
        }
        let mut issues: Vec<Issue> = Vec::new();
        params.validate("", &mut issues);
        for issue in &issues {
            overshoot += 1.0;
            reasons.push(format!("{}: {}", issue.field, issue.message));
        }
        if !reasons.is_empty() {
            return failed(3.0 + squash(overshoot.max(f64::MIN_POSITIVE)), reasons);
        }

        // Tier 2: a static equilibrium (the validation above has refused one beyond the stroke).
        if let Err(e) = static_equilibrium(&params) {
            let crate::model::EquilibriumError::AccumulatorEmptyAtRest { extension_mm, .. } = &e;
            let s = extension_mm.abs() / params.strut.stroke_mm;
            return failed(2.0 + squash(s.max(f64::MIN_POSITIVE)), vec![e.to_string()]);
        }

        // Tier 1: every run completes: the roads, then the step when it is checked.
        let step = self
            .step
            .as_ref()
            .filter(|s| s.max_overshoot_pct.is_some() || self.bench.is_some());
        let roads = self.signals.len();
        let runs: Vec<&Excitation> = self.signals.iter().chain(step.map(|s| &s.signal)).collect();
        let mut metrics = Vec::with_capacity(roads);
        let mut limit_excess = 0.0;
        let mut reasons = Vec::new();
        let mut step_overshoot_pct = None;
        for (k, signal) in runs.iter().enumerate() {
            let run_failed = |done_in_run: f64, message: String| {
                let unfinished = 1.0 - (k as f64 + done_in_run) / runs.len() as f64;
                failed(
                    1.0 + squash(unfinished.max(f64::MIN_POSITIVE)),
                    vec![format!("run {} of {} failed: {message}", k + 1, runs.len())],
                )
            };
            let run = match simulate(&params, *signal, &self.settings) {
                Ok(run) => run,
                Err(e) => {
                    let done_in_run = match failure_time_s(&e) {
                        Some(t_s) => (t_s / self.settings.duration_s).clamp(0.0, 1.0),
                        None => 0.0,
                    };
                    return run_failed(done_in_run, e.to_string());
                }
            };
            if let Some(bench) = &self.bench {
                let (excess, why) = bench.excess(&run.trace);
                limit_excess += excess;
                reasons.extend(why);
            }
            match (k < roads, step) {
                (true, _) => metrics.push(run.metrics),
                (false, Some(step)) => {
                    let pct = match self.overshoot_pct(step, &run.trace) {
                        Ok(pct) => pct,
                        Err(e) => return run_failed(1.0, e),
                    };
                    step_overshoot_pct = Some(pct);
                    if let Some(max_pct) = step.max_overshoot_pct
                        && pct > max_pct
                    {
                        limit_excess += (pct - max_pct) / max_pct.max(1.0);
                        reasons.push(format!(
                            "step overshoot {pct:.1} % above the {max_pct} % limit"
                        ));
                    }
                }
                (false, None) => unreachable!("only the step follows the roads"),
            }
        }
        let runs = roads as f64;
        let mean = |f: fn(&RunMetrics) -> f64| metrics.iter().map(f).sum::<f64>() / runs;
        let objectives = [
            mean(|m| m.body_acceleration_mps2.rms),
            mean(|m| m.suspension_deflection_m.rms),
            mean(|m| m.tire_deflection_m.rms),
        ];
        if objectives.iter().any(|v| !v.is_finite()) {
            return failed(
                1.0 + squash(1.0),
                vec!["the run gave non-finite figures".into()],
            );
        }

        // Tier 0: no tire lift-off on the roads, the bench's limits, the step's overshoot.
        let static_load_n = params.static_tire_load_n();
        let peak_n = metrics
            .iter()
            .map(|m| m.tire_dynamic_load_n.peak)
            .fold(0.0, f64::max);
        if peak_n > static_load_n {
            limit_excess += peak_n / static_load_n - 1.0;
            reasons.insert(
                0,
                format!(
                    "tire lift-off: peak dynamic load {peak_n:.0} N exceeds the static load {static_load_n:.0} N"
                ),
            );
        }
        Assessment {
            metrics,
            objectives,
            violation: if reasons.is_empty() {
                0.0
            } else {
                squash(limit_excess.max(f64::MIN_POSITIVE))
            },
            reasons,
            step_overshoot_pct,
        }
    }

    /// A suspension file's parameters under this problem's form: does the base file itself run?
    pub fn check_base(&self) -> Result<(), ModelError> {
        QuarterCar::new(&self.base, self.settings.form, self.settings.max_step_s).map(|_| ())
    }

    /// The form the model is integrated in.
    pub fn form(&self) -> Form {
        self.settings.form
    }
}

/// Model time at which a run failed, when the error says.
fn failure_time_s(e: &ModelError) -> Option<f64> {
    match e {
        ModelError::InvalidInput { t_s, .. }
        | ModelError::StrokeExceeded { t_s, .. }
        | ModelError::AccumulatorEmptied { t_s, .. }
        | ModelError::GasCollapsed { t_s, .. }
        | ModelError::NonFinite { t_s, .. } => Some(*t_s),
        _ => None,
    }
}

impl Problem for SuspensionProblem {
    fn bounds(&self) -> &[Bounds] {
        &self.bounds
    }

    fn objective_count(&self) -> usize {
        3
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.assess(&Design::from_vector(x)).evaluation()
    }
}

/// The objective names, in vector order (CSV headers).
pub const OBJECTIVE_NAMES: [&str; 3] = [
    "body_acceleration_rms_mps2",
    "suspension_deflection_rms_m",
    "tire_deflection_rms_m",
];
