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
//! - tier 0, tire lift-off: the peak absolute tire dynamic load exceeds the static tire load
//!   `(m_s + m_u) g` (the usual road-holding constraint `|F_d| < F_s`; `g` from the file's
//!   `[model] gravity_mps2`, in both forms), measured by the relative excess.
//!
//! A point whose run did not complete has no objective values; it gets
//! [`SuspensionProblem::FAILED_OBJECTIVE`] for each (finite, never NaN): under constrained
//! dominance a feasible point always beats it, so the placeholder never competes with a real
//! figure.

use rig_core::config::{Issue, Validate};
use rig_core::excitation::{
    BuildContext, Excitation, ExcitationError, ExcitationSpec, RoadClass, RoadSpec,
};
use rig_optim::{Bounds, Evaluation, Problem};
use serde::Serialize;

use crate::model::{
    Form, ModelError, QuarterCar, RunMetrics, RunSettings, SuspensionParams, simulate,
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
        })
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

        // Tier 1: every run completes.
        let runs = self.signals.len() as f64;
        let mut metrics = Vec::with_capacity(self.signals.len());
        for (k, signal) in self.signals.iter().enumerate() {
            match simulate(&params, signal, &self.settings) {
                Ok(run) => metrics.push(run.metrics),
                Err(e) => {
                    let done_in_run = match failure_time_s(&e) {
                        Some(t_s) => (t_s / self.settings.duration_s).clamp(0.0, 1.0),
                        None => 0.0,
                    };
                    let unfinished = 1.0 - (k as f64 + done_in_run) / runs;
                    return failed(
                        1.0 + squash(unfinished.max(f64::MIN_POSITIVE)),
                        vec![format!(
                            "run {} of {} failed: {e}",
                            k + 1,
                            self.signals.len()
                        )],
                    );
                }
            }
        }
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

        // Tier 0: no tire lift-off.
        let static_load_n = params.static_tire_load_n();
        let peak_n = metrics
            .iter()
            .map(|m| m.tire_dynamic_load_n.peak)
            .fold(0.0, f64::max);
        let (violation, reasons) = if peak_n > static_load_n {
            (
                squash(peak_n / static_load_n - 1.0),
                vec![format!(
                    "tire lift-off: peak dynamic load {peak_n:.0} N exceeds the static load {static_load_n:.0} N"
                )],
            )
        } else {
            (0.0, Vec::new())
        };
        Assessment {
            metrics,
            objectives,
            violation,
            reasons,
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
