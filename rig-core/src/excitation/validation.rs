//! Why an excitation is refused: its error types, and the field checks every kind's validation
//! shares (each pushes one issue naming the field). Nothing here depends on a signal module, so
//! the signals and the spec that builds them both depend on this, not on each other.

use std::path::PathBuf;

use crate::config::{Issue, Validate, join_path};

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
    #[error("drive file {}: {source}", .path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}:{line}: {message}", .path.display())]
    Line {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("drive file {}: {message}", .path.display())]
    Content { path: PathBuf, message: String },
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
