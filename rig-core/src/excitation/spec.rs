//! The excitation as declared in a campaign plan or rig config (TOML), its validation, and the
//! build step that turns it into an evaluable [`Excitation`].
//!
//! ```toml
//! [excitations."step-0.05m"]   # quoted: a bare key's dot would nest tables
//! kind = "step"
//! height_m = 0.05
//!
//! [excitations.road-class-d]
//! kind = "road"
//! class = "D"
//! speed_mps = 3.0
//! fade_in_s = 0.5
//! fade_out_s = 0.5
//! ```
//!
//! Every kind takes `fade_in_s` and `fade_out_s` (default 0). Each kind's own keys live with its
//! signal: [`StepSpec`], [`SineSpec`], [`RoadSpec`], [`SweepSpec`], [`ReplaySpec`]. Unknown keys
//! are refused when parsing; values are checked by [`Validate`] (every problem, by field path) and
//! again by [`ExcitationSpec::build`], which also checks what depends on the control rate.

use super::replay::ReplaySpec;
use super::road::RoadSpec;
use super::sine::SineSpec;
use super::step::StepSpec;
use super::sweep::SweepSpec;
use super::waveform::{Excitation, Waveform};
use super::{Fade, Faded};
use crate::config::{Issue, Validate, join_path};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One excitation, tagged by `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ExcitationSpec {
    Step(StepSpec),
    Sine(SineSpec),
    Road(RoadSpec),
    Sweep(SweepSpec),
    Replay(ReplaySpec),
}

/// What building an excitation needs from its surroundings.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildContext {
    /// Seed for random signals whose spec does not fix one (the run's seed).
    pub seed: u64,
    /// The control rate the signal will be commanded at, Hz: drive files are resampled to it and
    /// content at or above its Nyquist frequency is refused.
    pub rate_hz: f64,
    /// Directory relative paths in the spec (drive files) are resolved against: the directory of
    /// the config file that declared it.
    pub base_dir: PathBuf,
}

/// Why an excitation could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ExcitationError {
    #[error("invalid excitation: {}", list(.0))]
    Invalid(Vec<Issue>),
    #[error("control rate {rate_hz} Hz: must be a positive number")]
    ControlRate { rate_hz: f64 },
    #[error(
        "{what} reaches {frequency_hz:.1} Hz, at or above {nyquist_hz:.1} Hz, the Nyquist \
         frequency of the {rate_hz} Hz control rate: it cannot be commanded without aliasing",
        nyquist_hz = .rate_hz / 2.0
    )]
    AboveNyquist {
        what: String,
        frequency_hz: f64,
        rate_hz: f64,
    },
    #[error(transparent)]
    DriveFile(#[from] super::replay::DriveFileError),
}

fn list(issues: &[Issue]) -> String {
    issues
        .iter()
        .map(|i| format!("{}: {}", i.field, i.message))
        .collect::<Vec<_>>()
        .join("; ")
}

impl ExcitationError {
    /// `Err(Invalid)` with every issue `value` reports (field paths from its own root).
    pub(crate) fn from_issues(value: &impl Validate) -> Result<(), ExcitationError> {
        let mut issues = Vec::new();
        value.validate("", &mut issues);
        if issues.is_empty() {
            Ok(())
        } else {
            Err(ExcitationError::Invalid(issues))
        }
    }
}

impl ExcitationSpec {
    /// The kind's name as written in TOML.
    pub fn kind(&self) -> &'static str {
        match self {
            ExcitationSpec::Step(_) => "step",
            ExcitationSpec::Sine(_) => "sine",
            ExcitationSpec::Road(_) => "road",
            ExcitationSpec::Sweep(_) => "sweep",
            ExcitationSpec::Replay(_) => "replay",
        }
    }

    pub fn fade(&self) -> Fade {
        let (fade_in_s, fade_out_s) = match self {
            ExcitationSpec::Step(s) => (s.fade_in_s, s.fade_out_s),
            ExcitationSpec::Sine(s) => (s.fade_in_s, s.fade_out_s),
            ExcitationSpec::Road(s) => (s.fade_in_s, s.fade_out_s),
            ExcitationSpec::Sweep(s) => (s.fade_in_s, s.fade_out_s),
            ExcitationSpec::Replay(s) => (s.fade_in_s, s.fade_out_s),
        };
        Fade {
            fade_in_s,
            fade_out_s,
        }
    }

    /// Validates, then builds the signal: synthesises a road, reads and resamples a drive file.
    pub fn build(&self, ctx: &BuildContext) -> Result<Excitation, ExcitationError> {
        if !(ctx.rate_hz.is_finite() && ctx.rate_hz > 0.0) {
            return Err(ExcitationError::ControlRate {
                rate_hz: ctx.rate_hz,
            });
        }
        ExcitationError::from_issues(self)?;
        let (what, frequency_hz) = match self {
            ExcitationSpec::Sine(s) => ("the sine".to_string(), s.frequency_hz),
            ExcitationSpec::Sweep(s) => (
                "the sweep".to_string(),
                s.start_frequency_hz.max(s.end_frequency_hz),
            ),
            ExcitationSpec::Road(s) => (
                format!(
                    "the road ({} cycles/m at {} m/s)",
                    s.band_max_cycles_per_m, s.speed_mps
                ),
                s.max_frequency_hz(),
            ),
            ExcitationSpec::Step(_) | ExcitationSpec::Replay(_) => (String::new(), 0.0),
        };
        if frequency_hz >= ctx.rate_hz / 2.0 {
            return Err(ExcitationError::AboveNyquist {
                what,
                frequency_hz,
                rate_hz: ctx.rate_hz,
            });
        }
        let waveform = match self {
            ExcitationSpec::Step(s) => Waveform::Step(s.signal()),
            ExcitationSpec::Sine(s) => Waveform::Sine(s.signal()),
            ExcitationSpec::Sweep(s) => Waveform::Sweep(s.signal()),
            ExcitationSpec::Road(s) => Waveform::Road(s.build(ctx.seed)?),
            ExcitationSpec::Replay(s) => Waveform::Replay(s.build(&ctx.base_dir, ctx.rate_hz)?),
        };
        Ok(Faded::new(waveform, self.fade()))
    }
}

impl Validate for ExcitationSpec {
    fn validate(&self, path: &str, issues: &mut Vec<Issue>) {
        match self {
            ExcitationSpec::Step(s) => s.validate(path, issues),
            ExcitationSpec::Sine(s) => s.validate(path, issues),
            ExcitationSpec::Road(s) => s.validate(path, issues),
            ExcitationSpec::Sweep(s) => s.validate(path, issues),
            ExcitationSpec::Replay(s) => s.validate(path, issues),
        }
    }
}

// Field checks shared by the kinds' validations. Each pushes one issue naming the field.

pub(crate) fn check_finite(path: &str, key: &str, value: f64, issues: &mut Vec<Issue>) -> bool {
    if value.is_finite() {
        return true;
    }
    issues.push(Issue::new(
        join_path(path, key),
        format!("must be a finite number, got {value}"),
    ));
    false
}

pub(crate) fn check_positive(path: &str, key: &str, value: f64, issues: &mut Vec<Issue>) {
    if check_finite(path, key, value, issues) && value <= 0.0 {
        issues.push(Issue::new(
            join_path(path, key),
            format!("must be positive, got {value}"),
        ));
    }
}

pub(crate) fn check_non_negative(path: &str, key: &str, value: f64, issues: &mut Vec<Issue>) {
    if check_finite(path, key, value, issues) && value < 0.0 {
        issues.push(Issue::new(
            join_path(path, key),
            format!("must not be negative, got {value}"),
        ));
    }
}

/// `hi` (the field `hi_key`) must be above `lo` (the field `lo_key`).
pub(crate) fn check_ranged(
    path: &str,
    hi_key: &str,
    hi: f64,
    lo: f64,
    lo_key: &str,
    issues: &mut Vec<Issue>,
) {
    if hi.is_finite() && lo.is_finite() && hi <= lo {
        issues.push(Issue::new(
            join_path(path, hi_key),
            format!("{hi} must be above {lo_key} ({lo})"),
        ));
    }
}

/// Both fades non-negative and, together, no longer than the signal.
pub(crate) fn check_fade(
    path: &str,
    fade_in_s: f64,
    fade_out_s: f64,
    duration_s: f64,
    issues: &mut Vec<Issue>,
) {
    check_non_negative(path, "fade_in_s", fade_in_s, issues);
    check_non_negative(path, "fade_out_s", fade_out_s, issues);
    if duration_s.is_finite() && duration_s > 0.0 && fade_in_s + fade_out_s > duration_s {
        issues.push(Issue::new(
            join_path(path, "fade_out_s"),
            format!(
                "fade_in_s ({fade_in_s}) + fade_out_s ({fade_out_s}) is longer than the \
                 excitation ({duration_s} s): the fades would overlap"
            ),
        ));
    }
}
