//! What a run will cost, known before it starts: how long it lasts as scheduled (each phase's
//! share) and how large its recording grows ([`RecordingRate`]), both checked against
//! `rig_core::limits`, and whether the disk where recordings go holds them (statvfs, with the rig
//! config's `preflight.min_free_disk_mb` kept free after them).
//!
//! [`prepare`](super::prepare::prepare) checks every run with it (`rigd run`, each run of a
//! campaign) before the bus is touched; a campaign plan checks each excitation's run when it is
//! loaded, and the campaign's recordings still to make against the disk when it starts or resumes.

use std::path::Path;

use rig_core::limits::{RECORDING_MB, RUN_S};

use crate::actuator::PlanTimes;
use crate::actuator::session::DISABLE_TIMEOUT_S;
use crate::record::RecordingRate;
use crate::safety::disk::free_space_mb;

/// Bytes in the MB of [`RECORDING_MB`] and `preflight.min_free_disk_mb` (10^6, as statvfs is read).
const MB: f64 = 1e6;

/// A run's length as scheduled, at most: preflight to the end of the disable phase at its latest.
/// Refused above [`RUN_S`] with each phase's share.
pub fn checked_run_s(times: &PlanTimes) -> Result<f64, String> {
    let run_s = times.disable_s + DISABLE_TIMEOUT_S;
    if RUN_S.contains(run_s) {
        return Ok(run_s);
    }
    let phases = [
        ("preflight", times.enable_s),
        ("enable", times.ramp_to_start_s - times.enable_s),
        ("ramp to start", times.pre_roll_s - times.ramp_to_start_s),
        ("pre-roll", times.excitation_s - times.pre_roll_s),
        ("excitation", times.post_roll_s - times.excitation_s),
        ("post-roll", times.ramp_home_s - times.post_roll_s),
        ("ramp home", times.disable_s - times.ramp_home_s),
    ]
    .map(|(name, s)| format!("{name} {}", round(s)));
    Err(format!(
        "the run is scheduled to last {} ({}, disable up to {DISABLE_TIMEOUT_S} s)",
        RUN_S.refusal(round(run_s)),
        phases.join(", ")
    ))
}

/// The expected size of a recording spanning `run_s` at `rate`, bytes; refused above
/// [`RECORDING_MB`] with how it comes about.
pub fn checked_recording_bytes(rate: &RecordingRate, run_s: f64) -> Result<u64, String> {
    let bytes = rate.recording_bytes(run_s);
    let mb = round(bytes as f64 / MB);
    if RECORDING_MB.contains(mb) {
        return Ok(bytes);
    }
    Err(format!(
        "its recording is expected to take up to {} ({} s at {} MB/s before compression)",
        RECORDING_MB.refusal(mb),
        round(run_s),
        round(rate.bytes_per_s / MB)
    ))
}

/// Whether the file system holding `dir` (or, if it does not exist yet, its nearest existing
/// parent) has room for `needed_bytes` of `what` with `reserve_mb` left free.
pub fn check_disk(
    dir: &Path,
    needed_bytes: u64,
    reserve_mb: u64,
    what: &str,
) -> Result<(), String> {
    let existing = dir
        .ancestors()
        .find(|d| d.as_os_str().is_empty() || d.is_dir())
        .unwrap_or(dir);
    let free_mb = free_space_mb(existing)?;
    let needed_mb = (needed_bytes as f64 / MB).ceil() as u64;
    if free_mb >= needed_mb.saturating_add(reserve_mb) {
        return Ok(());
    }
    let shown = if existing.as_os_str().is_empty() {
        Path::new(".")
    } else {
        existing
    };
    Err(format!(
        "disk: {needed_mb} MB needed for {what} and {reserve_mb} MB kept free \
         (preflight.min_free_disk_mb), but {} has {free_mb} MB free",
        shown.display()
    ))
}

/// Three significant decimals at most, for messages.
fn round(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn times(excitation_s: f64) -> PlanTimes {
        PlanTimes {
            enable_s: 0.35,
            ramp_to_start_s: 0.55,
            pre_roll_s: 0.55,
            excitation_s: 1.55,
            post_roll_s: 1.55 + excitation_s,
            ramp_home_s: 3.55 + excitation_s,
            disable_s: 3.55 + excitation_s,
        }
    }

    #[test]
    fn a_run_too_long_is_refused_with_each_phase() {
        assert_eq!(checked_run_s(&times(10.0)), Ok(14.05));
        assert_eq!(
            checked_run_s(&times(1e7)).unwrap_err(),
            "the run is scheduled to last 10000004.05 s: must be above 0 s, at most 3600 s \
             (preflight 0.35, enable 0.2, ramp to start 0, pre-roll 1, excitation 10000000, \
             post-roll 2, ramp home 0, disable up to 0.5 s)"
        );
    }

    #[test]
    fn a_recording_too_large_is_refused_with_its_rate() {
        let rate = RecordingRate {
            messages_per_s: 1000.0,
            bytes_per_s: 1e6,
        };
        assert!(checked_recording_bytes(&rate, 100.0).is_ok());
        let e = checked_recording_bytes(&rate, 5000.0).unwrap_err();
        assert!(
            e.starts_with("its recording is expected to take up to 5000.")
                && e.ends_with(
                    " MB: must be above 0 MB, at most 4000 MB (5000 s at 1 MB/s before compression)"
                ),
            "{e}"
        );
    }

    #[test]
    fn the_disk_must_hold_the_recording_and_the_reserve() {
        let dir = std::env::temp_dir();
        let free_mb = free_space_mb(&dir).unwrap();
        assert!(check_disk(&dir, 0, 1, "the recording").is_ok());
        // A reserve a terabyte beyond what is free now cannot be met.
        let reserve_mb = free_mb + 1_000_000;
        let e = check_disk(
            &dir.join("not/yet/made"),
            1_000_000,
            reserve_mb,
            "the recording",
        )
        .unwrap_err();
        assert!(
            e.starts_with(&format!(
                "disk: 1 MB needed for the recording and {reserve_mb} MB kept free \
                 (preflight.min_free_disk_mb), but {} has ",
                dir.display()
            )),
            "{e}"
        );
    }
}
