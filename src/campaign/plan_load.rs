//! Loading a plan from disk (or from its text, as the daemon receives it) into a [`Plan`]: the plan file (parsed and validated, every problem
//! placed at file:line:column), the rig config with its DBC, each variant's suspension file, each
//! excitation built once and checked against the actuator's limits (so a drive file that
//! cannot be read, a signal above the control rate's Nyquist frequency or one the actuator cannot
//! follow is refused before the campaign starts), each excitation's run checked against the
//! limits of a run's length and recording (`run::budget`), and the defaults taken from
//! the rig's `test_protocol`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rig_core::config::SuspensionParams;
use rig_core::config::Validate;
use rig_core::config::{
    ConfigError, Issue, Rig, RigConfig, locate_issues, parse_toml, path_key, read_config,
};
use rig_core::excitation::{BuildContext, ExcitationSpec, check_feasibility};
use rig_core::limits;
use rig_core::protocol::Protocol;

use super::plan::{FailurePolicy, PlanFile, excitation_order, set_spec_duration_s, sets_duration};
use super::schedule::{PlannedRun, planned_runs};
use crate::record::RecordingRate;
use crate::run::budget;
use crate::run::prepare::{motion_plan, scheduled_run_s as scheduled_run_s_of};

/// A plan with everything it refers to loaded and every default applied.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The file it was loaded from (absolute), or for a plan loaded from text what its sender
    /// called it (the client's path, `posted plan`): for messages and the journal.
    pub path: PathBuf,
    /// The directory relative paths in the plan were resolved against (absolute).
    pub base_dir: PathBuf,
    /// The plan file as written (paths as written, defaults not applied).
    pub file: PlanFile,
    /// The campaign's name (`[campaign] name`).
    pub name: String,
    /// The plan's description; empty if it gives none.
    pub description: String,
    /// The rig config the plan names, loaded.
    pub rig: Arc<RigConfig>,
    /// The rig config's DBC, loaded.
    pub protocol: Arc<Protocol>,
    /// The rig config file (absolute).
    pub rig_path: PathBuf,
    /// The rig config's DBC file (absolute).
    pub dbc_path: PathBuf,
    /// Repeats of each variant and excitation, the rig's default applied (within
    /// [`limits::REPEATS`]).
    pub repeats: u32,
    /// Rest between two runs of the same variant, s, the rig's default applied (within
    /// [`limits::REST_S`]).
    pub rest_s: f64,
    /// A rest also waits until the oil reads below this, degC, and no run starts with the oil
    /// at or above it (within [`limits::REST_UNTIL_OIL_C`] and the rig's oil sensor's plausible
    /// range); `None`: rests are `rest_s`, the oil is not read between runs.
    pub rest_until_oil_c: Option<f64>,
    /// The longest rest, s, with `rest_until_oil_c` (within [`limits::REST_MAX_S`], at least
    /// `rest_s`); `rest_s` without it.
    pub rest_max_s: f64,
    /// Wait for the technician to confirm each variant (always asked on the real bench).
    pub confirm: bool,
    /// What to do when a run fails.
    pub on_failure: FailurePolicy,
    /// Attempts after the first, with [`FailurePolicy::Retry`] (within [`limits::MAX_RETRIES`]).
    pub max_retries: u32,
    /// Base seed of the simulated bench's sensor noise.
    pub seed: u64,
    /// In the plan's order.
    pub variants: Vec<PlanVariant>,
    /// In the plan file's order.
    pub excitations: Vec<PlanExcitation>,
}

/// One suspension variant of the plan, its file loaded.
#[derive(Debug, Clone)]
pub struct PlanVariant {
    /// The variant's name (the suspension file's `[variant] name`, checked).
    pub name: String,
    /// The suspension file (absolute).
    pub suspension_path: PathBuf,
    /// The suspension parameters the file gives (the simulated bench's model of the variant).
    pub params: SuspensionParams,
}

/// One excitation of the plan, ready to build.
#[derive(Debug, Clone)]
pub struct PlanExcitation {
    /// The excitation's name, its key in the plan's `[excitations]` (`step-0.05m`).
    pub name: String,
    /// With its duration resolved and (for a road) its seed; replay paths made absolute.
    pub spec: ExcitationSpec,
    /// How long one run of it takes as the run engine schedules it (preflight to disable), s:
    /// the campaign's time estimate before the first run is made.
    pub scheduled_run_s: f64,
    /// The expected size of one run's recording, bytes (an upper estimate, attachments aside:
    /// `run::budget`).
    pub recording_bytes: u64,
}

impl Plan {
    /// Every run, in campaign order.
    pub fn runs(&self) -> Vec<PlannedRun> {
        let variants: Vec<String> = self.variants.iter().map(|v| v.name.clone()).collect();
        let excitations: Vec<String> = self.excitations.iter().map(|e| e.name.clone()).collect();
        planned_runs(&variants, &excitations, self.repeats, self.seed)
    }

    /// The expected size of the recordings of the runs `runs` (indices into [`Plan::runs`]),
    /// bytes.
    pub fn recording_bytes(&self, runs: impl IntoIterator<Item = u32>) -> u64 {
        let all = self.runs();
        runs.into_iter()
            .filter_map(|k| all.get(k as usize))
            .map(|run| self.excitations[run.excitation].recording_bytes)
            .fold(0, u64::saturating_add)
    }

    /// Directory relative paths in the plan are resolved against.
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }
}

/// Loads and resolves a plan. Every problem is reported at its place in the plan file; a rig
/// config or suspension file that cannot be loaded is a problem at the field naming it, with
/// that file's own problems in the message.
pub fn load_plan(path: &Path) -> Result<Plan, ConfigError> {
    let text = read_config(path)?;
    let base = path.parent().unwrap_or(Path::new(""));
    let mut plan = load_plan_text(&text, &path.display().to_string(), base)?;
    plan.path = absolute(path);
    Ok(plan)
}

/// [`load_plan`] on a plan's text (the daemon gets plans as text from its clients):
/// `source_name` names it in every message (`file:line:column`), and relative paths in it (rig
/// config, suspension files, drive files) are resolved against `base_dir`.
pub fn load_plan_text(text: &str, source_name: &str, base_dir: &Path) -> Result<Plan, ConfigError> {
    let file_name = source_name.to_string();
    let file: PlanFile = parse_toml(&file_name, text)?;
    // Every problem of the plan at once: the file's own, then what loading its rig config,
    // suspension files and excitations finds. What a problem already found would only repeat is
    // not checked again: an excitation that is itself invalid is not built, and without its rig
    // config nothing else can be checked.
    let mut issues = Vec::new();
    file.validate("", &mut issues);
    let base = base_dir;
    let rig_path = base.join(&file.campaign.rig);
    let rig = match Rig::load(&rig_path) {
        Ok(rig) => rig,
        Err(e) => {
            issues.push(Issue::new(
                "campaign.rig",
                format!("cannot load {}: {e}", rig_path.display()),
            ));
            return Err(locate_issues(&file_name, text, &issues));
        }
    };
    let defaults = &rig.config.test_protocol;
    let repeats = file.campaign.repeats.unwrap_or(defaults.repeats);
    let rest_s = file.campaign.rest_s.unwrap_or(defaults.rest_s);
    let rest_until_oil_c = file.campaign.rest_until_oil_c;
    let rest_max_s = file.campaign.rest_max_s.unwrap_or(rest_s);
    if let Some(limit_c) = rest_until_oil_c {
        match &rig.config.oil_temperature {
            None => issues.push(Issue::new(
                "campaign.rest_until_oil_c",
                format!(
                    "the rig config {} has no [oil_temperature] sensor: nothing can tell when the \
                     oil is below {limit_c} C",
                    rig_path.display()
                ),
            )),
            Some(sensor) if !sensor.plausible_range_c.contains(limit_c) => {
                issues.push(Issue::new(
                    "campaign.rest_until_oil_c",
                    format!(
                        "{limit_c} C is outside the oil sensor's plausible range {} to {} C \
                         (oil_temperature.plausible_range_c): no reading could end the rest",
                        sensor.plausible_range_c.min, sensor.plausible_range_c.max
                    ),
                ));
            }
            Some(_) => {}
        }
        // The rig's default rest (the plan's own was checked with the file).
        if file.campaign.rest_s.is_none() && rest_max_s < rest_s {
            issues.push(Issue::new(
                "campaign.rest_max_s",
                format!(
                    "{rest_max_s} s is shorter than the rig's test_protocol.rest_s = {rest_s} s: a \
                     rest lasts at least rest_s"
                ),
            ));
        }
    }
    let excitation_s = file.campaign.excitation_s.unwrap_or(defaults.excitation_s);
    // The rig's defaults are within the same bounds as the plan's own values (the rig config's
    // validation checks them against `rig_core::limits`); the plan's size is checked here.
    let runs = file.variants.len() * file.excitations.len() * repeats as usize;
    // Not when a count it multiplies is itself refused: that problem is already said.
    if !issues
        .iter()
        .any(|i| ["campaign.repeats", "variants", "excitations"].contains(&i.field.as_str()))
    {
        limits::CAMPAIGN_RUNS.check(&mut issues, "campaign", runs as f64);
    }

    let mut variants = Vec::new();
    for (i, v) in file.variants.iter().enumerate() {
        let field = format!("variants[{i}].suspension");
        let suspension_path = base.join(&v.suspension);
        match SuspensionParams::load(&suspension_path) {
            Ok(params) => {
                if params.variant.name != v.name {
                    issues.push(Issue::new(
                        format!("variants[{i}].name"),
                        format!(
                            "`{}`, but {} describes variant `{}`: a mix-up of files?",
                            v.name,
                            suspension_path.display(),
                            params.variant.name
                        ),
                    ));
                }
                let (bench_kt, variant_kt) = (
                    rig.config.tire.stiffness_n_per_m,
                    params.tire.stiffness_n_per_m,
                );
                if bench_kt != variant_kt {
                    issues.push(Issue::new(
                        field.clone(),
                        format!(
                            "its tire stiffness is {variant_kt} N/m but the rig's tire spring is {bench_kt} N/m \
                             (tire.stiffness_n_per_m): the tire is part of the bench, not of the variant"
                        ),
                    ));
                }
                variants.push(PlanVariant {
                    name: v.name.clone(),
                    suspension_path,
                    params,
                });
            }
            Err(e) => issues.push(Issue::new(field, format!("cannot load: {e}"))),
        }
    }

    let recording_rate = RecordingRate::of(&rig.config, &rig.protocol);
    let order = excitation_order(text, file.excitations.keys().cloned());
    let mut excitations = Vec::new();
    for name in order {
        let mut spec = file.excitations[&name].clone();
        if !sets_duration(text, &name) {
            set_spec_duration_s(&mut spec, excitation_s);
        }
        let ctx = BuildContext {
            seed: 0,
            rate_hz: rig.config.timing.control_rate_hz,
            base_dir: base.to_path_buf(),
        };
        // Built and checked against the actuator as the run engine will, so that a signal the
        // bench cannot follow is refused now rather than when its first run comes.
        let field = format!("excitations.{}", path_key(&name));
        let mut scheduled_run_s = 0.0;
        let mut recording_bytes = 0;
        let invalid = issues.iter().any(|i| is_within(&i.field, &field))
            || (!sets_duration(text, &name)
                && issues.iter().any(|i| i.field == "campaign.excitation_s"));
        match spec.build(&ctx) {
            _ if invalid => {}
            Ok(signal) => {
                let signal = std::sync::Arc::new(signal);
                let plan = motion_plan(&rig.config, signal.clone());
                scheduled_run_s = scheduled_run_s_of(plan.times());
                // The run's length and recording as the run engine will check them, and the
                // cheap checks first: a run of days is refused before its feasibility is worked out.
                let within = budget::checked_run_s(plan.times())
                    .and_then(|run_s| budget::checked_recording_bytes(&recording_rate, run_s));
                let within = match within {
                    Ok(bytes) => {
                        recording_bytes = bytes;
                        true
                    }
                    Err(e) => {
                        issues.push(Issue::new(field.clone(), e));
                        false
                    }
                };
                let limits = rig_core::excitation::ActuatorLimits::of_rig(&rig.config);
                let rate_hz = rig.config.timing.control_rate_hz;
                if within && let Err(e) = check_feasibility(signal.as_ref(), &limits, rate_hz) {
                    issues.push(Issue::new(
                        field.clone(),
                        format!("the bench's actuator cannot follow it: {e}"),
                    ));
                }
            }
            Err(e) => issues.push(Issue::new(field.clone(), e.to_string())),
        }
        // Built against the plan's folder; from here on the drive file is named absolutely.
        if let ExcitationSpec::Replay(replay) = &mut spec {
            replay.file = absolute(&base.join(&replay.file));
        }
        excitations.push(PlanExcitation {
            name,
            spec,
            scheduled_run_s,
            recording_bytes,
        });
    }
    if !issues.is_empty() {
        return Err(locate_issues(&file_name, text, &issues));
    }
    let rig_path_abs = absolute(&rig.config_path);
    let dbc_path = absolute(&rig.dbc_path);
    Ok(Plan {
        path: PathBuf::from(source_name),
        base_dir: absolute(base),
        name: file.campaign.name.clone(),
        description: file.campaign.description.clone(),
        rig: Arc::new(rig.config),
        protocol: Arc::new(rig.protocol),
        rig_path: rig_path_abs,
        dbc_path,
        repeats,
        rest_s,
        rest_until_oil_c,
        rest_max_s,
        confirm: file.campaign.confirm,
        on_failure: file.campaign.on_failure,
        max_retries: file.campaign.max_retries,
        seed: file.campaign.seed,
        variants: variants
            .into_iter()
            .map(|mut v| {
                v.suspension_path = absolute(&v.suspension_path);
                v
            })
            .collect(),
        excitations,
        file,
    })
}

/// Whether the field path `field` is `parent` or inside it (`parent.key`, `parent[0]`).
fn is_within(field: &str, parent: &str) -> bool {
    field
        .strip_prefix(parent)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with('.') || rest.starts_with('['))
}

/// `path` made absolute against the working directory (not canonicalised: symlinks are kept
/// as the technician wrote them).
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}
