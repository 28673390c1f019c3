//! The one error type of the metrics library: every way an input can be unusable, each naming the
//! series, parameter or run that was wrong.

/// Why a metric could not be computed. `what` names the channel, parameter or input (for a run,
/// the [`super::RunSeries`] field name, e.g. `tire_deflection_m`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    #[error("{what}: no samples")]
    Empty { what: &'static str },

    #[error("{what}: sample {index} is {value}, expected a finite number")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },

    #[error(
        "{what} has {len} samples but {reference} has {expected}; all channels of a run must have the same length"
    )]
    LengthMismatch {
        what: &'static str,
        len: usize,
        reference: &'static str,
        expected: usize,
    },

    #[error("{what} = {value} is invalid: {reason}")]
    InvalidParameter {
        what: &'static str,
        value: f64,
        reason: &'static str,
    },

    #[error(
        "{what} {start_s} s .. {end_s} s is not inside the series, which spans {series_start_s} s .. {series_end_s} s"
    )]
    WindowOutOfRange {
        what: &'static str,
        start_s: f64,
        end_s: f64,
        series_start_s: f64,
        series_end_s: f64,
    },

    #[error("{what} needs at least {needed} samples, got {got}")]
    TooShort {
        what: &'static str,
        needed: usize,
        got: usize,
    },

    #[error("{what}: {reason}")]
    Undefined {
        what: &'static str,
        reason: &'static str,
    },

    #[error("run {run_index}: {metric} is {value}, expected a finite number")]
    NonFiniteRunMetric {
        run_index: usize,
        metric: &'static str,
        value: f64,
    },

    #[error("no run has a value for {metric}, so the runs cannot be ranked by it")]
    NoRankableRun { metric: &'static str },
}

/// Shorthand for results of this module.
pub type Result<T> = std::result::Result<T, MetricsError>;

/// Fails on the first non-finite sample, naming it; the checks every public entry point shares.
pub(crate) fn require_finite(what: &'static str, samples: &[f64]) -> Result<()> {
    match samples.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(MetricsError::NonFinite {
            what,
            index,
            value: samples[index],
        }),
        None => Ok(()),
    }
}

/// A sample rate must be a positive finite number of hertz.
pub(crate) fn require_sample_rate(sample_rate_hz: f64) -> Result<()> {
    if sample_rate_hz.is_finite() && sample_rate_hz > 0.0 {
        Ok(())
    } else {
        Err(MetricsError::InvalidParameter {
            what: "sample_rate_hz",
            value: sample_rate_hz,
            reason: "must be a positive finite number of hertz",
        })
    }
}

/// A physical constant such as a stiffness or a load must be positive and finite.
pub(crate) fn require_positive(what: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MetricsError::InvalidParameter {
            what,
            value,
            reason: "must be a positive finite number",
        })
    }
}
