//! Why an excitation is refused: its error types, and the field checks every kind's validation
//! shares (each pushes one issue naming the field). Nothing here depends on a signal module (only
//! on the plain [`Fade`] value), so the signals and the spec that builds them both depend on this,
//! not on each other.

use std::path::PathBuf;

use super::Fade;
use crate::config::{Issue, Validate, join_path};

/// Why an excitation could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ExcitationError {
    /// The spec's values are invalid: every issue, with its field path from the spec's root.
    #[error("invalid excitation: {}", list(.0))]
    Invalid(Vec<Issue>),
    /// The control rate given to the build is not a positive number.
    #[error("control rate {rate_hz} Hz: must be a positive number")]
    ControlRate {
        /// The rate given, Hz.
        rate_hz: f64,
    },
    /// The signal has content at or above half the control rate, which commanding at that rate
    /// would alias.
    #[error(
        "{what} reaches {frequency_hz:.1} Hz, at or above {nyquist_hz:.1} Hz, the Nyquist \
         frequency of the {rate_hz} Hz control rate: it cannot be commanded without aliasing",
        nyquist_hz = .rate_hz / 2.0
    )]
    AboveNyquist {
        /// Which signal, e.g. `the sine` or `the road (2.83 cycles/m at 3 m/s)`.
        what: String,
        /// Its highest frequency, Hz.
        frequency_hz: f64,
        /// The control rate, Hz.
        rate_hz: f64,
    },
    /// The drive file of a replay could not be used.
    #[error(transparent)]
    DriveFile(#[from] DriveFileError),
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

/// What was wrong with a drive file.
#[derive(Debug, thiserror::Error)]
pub enum DriveFileError {
    /// The file could not be read.
    #[error("drive file {}: {source}", .path.display())]
    Read {
        /// The file's path, resolved against the config's directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A line of the file is malformed (bad header, missing field, not a finite number, time not
    /// increasing).
    #[error("{}:{line}: {message}", .path.display())]
    Line {
        /// The file's path.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        message: String,
    },
    /// The file as a whole is unusable (fewer than two samples, shorter than a control period, too
    /// long to hold).
    #[error("drive file {}: {message}", .path.display())]
    Content {
        /// The file's path.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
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

/// An excitation's length: finite and within [`limits::EXCITATION_S`](crate::limits::EXCITATION_S).
pub(crate) fn check_duration(path: &str, duration_s: f64, issues: &mut Vec<Issue>) {
    if check_finite(path, "duration_s", duration_s, issues) {
        let field = join_path(path, "duration_s");
        crate::limits::EXCITATION_S.check(issues, field, duration_s);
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

/// The length and fades of a kind whose spec gives its length (all but the replay, whose length is
/// the file's): `duration_s` within its bound ([`crate::limits::EXCITATION_S`]), and `fade` fitting in it (see [`check_fade`]).
pub(crate) fn check_span(path: &str, duration_s: f64, fade: Fade, issues: &mut Vec<Issue>) {
    check_duration(path, duration_s, issues);
    check_fade(path, fade.fade_in_s, fade.fade_out_s, duration_s, issues);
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
