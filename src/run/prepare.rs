//! Everything a run needs that can be worked out before the bus is touched: the excitation built
//! and checked against the actuator's limits, the suspension file read, the sensor channel map,
//! the motion schedule, its length and its recording's size against the limits (`budget`), and
//! the recording's metadata and attachments. Any problem here is bad input (but for a disk too
//! full for the recording, a preflight refusal): nothing has moved.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use rig_core::config::RigConfig;
use rig_core::config::SuspensionParams;
use rig_core::excitation::{
    ActuatorLimits, BuildContext, Excitation, ExcitationSpec, Signal, check_feasibility,
};
use rig_core::metrics::TireLoad;

use super::budget;
use super::request::{FailureKind, RunFailure, RunRequest};
use crate::acquire::ChannelMap;
use crate::actuator::{MotionPlan, PhaseDurations};
use crate::record::{
    AttachmentFile, ExcitationInfo, RecordingRate, RigInfo, RunInfo, RunMetadata, SoftwareInfo,
    VariantInfo,
};

/// Attachment names in every recording.
pub const ATTACHMENT_RIG_CONFIG: &str = "rig.toml";
/// The DBC's attachment name.
pub const ATTACHMENT_DBC: &str = "rig.dbc";
/// The suspension file's attachment name.
pub const ATTACHMENT_SUSPENSION: &str = "suspension.toml";

/// Rest at the start position before the excitation: each channel's mean over it is the static
/// level the metrics take dynamic values about. One second holds 1000 samples at 1 kHz, and the
/// body mode (about 1.5 Hz) has settled after the ramp to start, which starts and ends at rest.
pub const PRE_ROLL_S: f64 = 1.0;
/// Rest after the excitation, for the step response to settle before the ramp home.
pub const POST_ROLL_S: f64 = 2.0;

/// A request, worked out.
pub struct Prepared {
    /// The excitation, built (seed and drive files resolved) and checked against the actuator.
    pub excitation: Arc<Excitation>,
    /// The run's motion schedule.
    pub plan: MotionPlan,
    /// The sensors resolved in the DBC.
    pub map: ChannelMap,
    /// `run.t0_unix_ns` is the request's wall-clock origin.
    pub metadata: RunMetadata,
    /// The rig config, the DBC and the suspension file, as read, to attach.
    pub attachments: Vec<AttachmentFile>,
    /// The tire's static load, (m_s + m_u) g of the fitted variant, and the bench's tire
    /// stiffness: what the run monitor judges lift-off against.
    pub tire: TireLoad,
    /// How long each fixed phase lasts.
    pub durations: PhaseDurations,
}

/// The motion schedule of a run of `signal` on `rig`.
pub fn motion_plan(rig: &RigConfig, signal: Arc<dyn Signal>) -> MotionPlan {
    MotionPlan::new(
        signal,
        rig.actuator.home_position_mm,
        rig.actuator.ramp_velocity_mps,
        rig.actuator.max_acceleration_mps2,
        phase_durations(rig),
    )
}

/// How long a run with the schedule `times` takes, s: to the disable phase, plus its shortest
/// length (the actuator confirming at once).
pub fn scheduled_run_s(times: &crate::actuator::PlanTimes) -> f64 {
    times.disable_s + crate::actuator::session::DISABLE_MIN_S
}

/// The phases' fixed durations for a rig: preflight listens for one heartbeat timeout, so a
/// node that is up has been heard; the enable phase is the actuator's enable window.
pub fn phase_durations(rig: &RigConfig) -> PhaseDurations {
    PhaseDurations {
        preflight_s: f64::from(rig.timing.heartbeat_timeout_ms) / 1000.0,
        enable_s: f64::from(rig.actuator.enable_timeout_ms) / 1000.0,
        pre_roll_s: PRE_ROLL_S,
        post_roll_s: POST_ROLL_S,
    }
}

fn read_attachment(
    path: &Path,
    name: &str,
    media_type: &str,
) -> Result<AttachmentFile, RunFailure> {
    let data =
        rig_core::input_file::read(path, rig_core::input_file::CONFIG_MAX_BYTES).map_err(|e| {
            RunFailure::bad_input(format!(
                "{}: cannot read it to attach it: {e}",
                path.display()
            ))
        })?;
    Ok(AttachmentFile {
        name: name.to_string(),
        media_type: media_type.to_string(),
        data,
    })
}

/// Flattens a serde value to `a.b.c = text` pairs.
fn flatten(prefix: &str, value: &serde_json::Value, out: &mut BTreeMap<String, String>) {
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                flatten(&key(k), v, out);
            }
        }
        serde_json::Value::String(s) => {
            out.insert(prefix.to_string(), s.clone());
        }
        serde_json::Value::Null => {}
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}

/// The spec's own parameters (every key but `kind` and `seed`, which the record has), as text,
/// under `spec.` (the spec's `start_s` and `duration_s` are the signal's, not the run's window).
fn excitation_parameters(spec: &ExcitationSpec) -> Result<BTreeMap<String, String>, RunFailure> {
    let mut value = serde_json::to_value(spec)
        .map_err(|e| RunFailure::bad_input(format!("excitation: cannot record its spec: {e}")))?;
    if let Some(map) = value.as_object_mut() {
        map.remove("kind");
        map.remove("seed");
    }
    let mut out = BTreeMap::new();
    flatten("spec", &value, &mut out);
    Ok(out)
}

/// Works out `request`: builds the excitation and checks it against the actuator's limits,
/// resolves the sensor channels, fixes the motion schedule and reads the metadata and
/// attachments. Refuses (as bad input) what cannot be run.
pub fn prepare(request: &RunRequest) -> Result<Prepared, RunFailure> {
    let rig = &request.rig;
    let rate_hz = rig.timing.control_rate_hz;
    let excitation = request
        .excitation
        .build(&BuildContext {
            seed: request.seed,
            rate_hz,
            base_dir: request.excitation_dir.clone(),
        })
        .map_err(|e| {
            RunFailure::bad_input(format!("excitation {}: {e}", request.excitation_name))
        })?;
    let excitation = Arc::new(excitation);
    let durations = phase_durations(rig);
    let plan = motion_plan(rig, excitation.clone());
    // The cheap bounds first: a run of days, or one whose recording no disk holds, is refused
    // before its feasibility is worked out.
    let run_s = budget::checked_run_s(plan.times()).map_err(RunFailure::bad_input)?;
    let rate = RecordingRate::of(rig, &request.protocol);
    let recording_bytes =
        budget::checked_recording_bytes(&rate, run_s).map_err(RunFailure::bad_input)?;
    let limits = ActuatorLimits::of_rig(rig);
    check_feasibility(excitation.as_ref(), &limits, rate_hz).map_err(|e| {
        RunFailure::bad_input(format!(
            "excitation {} is not feasible on {}: {e}",
            request.excitation_name, rig.name
        ))
    })?;
    let suspension = SuspensionParams::load(&request.suspension_path)
        .map_err(|e| RunFailure::bad_input(e.to_string()))?;
    let map = ChannelMap::new(rig, &request.protocol)
        .map_err(|e| RunFailure::bad_input(e.to_string()))?;

    let static_tire_load_n = suspension.static_tire_load_n();
    let mut parameters = BTreeMap::new();
    let value = serde_json::to_value(&suspension)
        .map_err(|e| RunFailure::bad_input(format!("suspension: cannot record it: {e}")))?;
    flatten("", &value, &mut parameters);

    let metadata = RunMetadata {
        rig: RigInfo {
            name: rig.name.clone(),
            tire_stiffness_n_per_m: rig.tire.stiffness_n_per_m,
            static_tire_load_n,
            sample_rate_hz: rig.timing.sample_rate_hz,
            control_rate_hz: rate_hz,
            can_interface: rig.can.interface.clone(),
            bitrate_bps: rig.can.bitrate_bps,
        },
        variant: VariantInfo {
            name: request.variant.clone(),
            parameters,
        },
        excitation: ExcitationInfo {
            kind: request.excitation.kind().to_string(),
            seed: excitation.seed(),
            start_s: plan.times().excitation_s,
            duration_s: plan.excitation_duration_s(),
            pre_roll_s: durations.pre_roll_s,
            step_start_s: match &request.excitation {
                ExcitationSpec::Step(step) => Some(plan.times().excitation_s + step.start_s),
                _ => None,
            },
            parameters: excitation_parameters(&request.excitation)?,
        },
        run: RunInfo {
            campaign: request.campaign.clone(),
            run_id: request.run_id(),
            repeat_index: request.repeat_index,
            t0_unix_ns: unix_ns(request.wall_clock_origin),
        },
        software: SoftwareInfo::current(),
    };
    let attachments = vec![
        read_attachment(
            &request.rig_config_path,
            ATTACHMENT_RIG_CONFIG,
            "application/toml",
        )?,
        read_attachment(&request.dbc_path, ATTACHMENT_DBC, "text/plain")?,
        read_attachment(
            &request.suspension_path,
            ATTACHMENT_SUSPENSION,
            "application/toml",
        )?,
    ];
    let attached: u64 = attachments.iter().map(|a| a.data.len() as u64).sum();
    let recording_bytes = recording_bytes.saturating_add(attached);
    // Not bad input: the same run goes once there is room.
    let out_dir = request.out_path.parent().unwrap_or(Path::new(""));
    let reserve_mb = rig.preflight.min_free_disk_mb;
    budget::check_disk(out_dir, recording_bytes, reserve_mb, "the recording").map_err(
        |reason| RunFailure {
            kind: FailureKind::PreflightRefused,
            reason,
            recording: None,
            summary: None,
        },
    )?;
    Ok(Prepared {
        excitation,
        plan,
        map,
        metadata,
        attachments,
        tire: TireLoad {
            static_load_n: static_tire_load_n,
            stiffness_n_per_m: rig.tire.stiffness_n_per_m,
        },
        durations,
    })
}

/// Nanoseconds since the Unix epoch (0 before it).
pub fn unix_ns(t: std::time::SystemTime) -> u64 {
    t.duration_since(std::time::UNIX_EPOCH)
        .map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
        .unwrap_or(0)
}
