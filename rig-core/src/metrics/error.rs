//! The one error type of the metrics library: every way an input can be unusable, each naming the
//! series, parameter or run that was wrong.

/// Why a metric could not be computed. `what` names the channel, parameter or input (for a run,
/// the [`super::RunSeries`] field name, e.g. `tire_deflection_m`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// A series (or the input `what` names) has no samples.
    #[error("{what}: no samples")]
    Empty {
        /// The series or input.
        what: &'static str,
    },

    /// A sample is NaN or infinite.
    #[error("{what}: sample {index} is {value}, expected a finite number")]
    NonFinite {
        /// The series.
        what: &'static str,
        /// Index of the first non-finite sample.
        index: usize,
        /// Its value.
        value: f64,
    },

    /// The channels of one run have different lengths.
    #[error(
        "{what} has {len} samples but {reference} has {expected}; all channels of a run must have the same length"
    )]
    LengthMismatch {
        /// The channel whose length differs.
        what: &'static str,
        /// Its length, in samples.
        len: usize,
        /// The channel the lengths are compared with (the sprung displacement).
        reference: &'static str,
        /// That channel's length, in samples.
        expected: usize,
    },

    /// A parameter is out of its domain (a sample rate, a stiffness or a duration that is not
    /// positive, a time that is not finite...).
    #[error("{what} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// The parameter.
        what: &'static str,
        /// The value given.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },

    /// A time window is not inside the series (or ends before it starts).
    #[error(
        "{what} {start_s} s .. {end_s} s is not inside the series, which spans {series_start_s} s .. {series_end_s} s"
    )]
    WindowOutOfRange {
        /// The window: `excitation window`, `pre-roll`, ...
        what: &'static str,
        /// Window start, s on the series' time base.
        start_s: f64,
        /// Window end, s.
        end_s: f64,
        /// Time of the series' first sample, s.
        series_start_s: f64,
        /// Time just after the series' last sample, s.
        series_end_s: f64,
    },

    /// Fewer samples than the computation needs.
    #[error("{what} needs at least {needed} samples, got {got}")]
    TooShort {
        /// The input.
        what: &'static str,
        /// Samples needed.
        needed: usize,
        /// Samples given.
        got: usize,
    },

    /// The metric has no meaning for this input (a step that does not move, a window mean as the
    /// static reference of a step run...).
    #[error("{what}: {reason}")]
    Undefined {
        /// The metric or input.
        what: &'static str,
        /// Why it is undefined.
        reason: &'static str,
    },

    /// A run's metric is NaN or infinite, so the runs cannot be summarised or ranked by it.
    #[error("run {run_index}: {metric} is {value}, expected a finite number")]
    NonFiniteRunMetric {
        /// Index of the run in the list given.
        run_index: usize,
        /// The metric's name ([`super::Metric::name`]).
        metric: &'static str,
        /// Its value.
        value: f64,
    },

    /// No run has a value for the ranking metric.
    #[error("no run has a value for {metric}, so the runs cannot be ranked by it")]
    NoRankableRun {
        /// The metric's name ([`super::Metric::name`]).
        metric: &'static str,
    },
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
    positive(
        "sample_rate_hz",
        sample_rate_hz,
        "must be a positive finite number of hertz",
    )
}

/// A physical constant such as a stiffness or a load, or a count such as the degrees of freedom,
/// must be positive and finite.
pub(crate) fn require_positive(what: &'static str, value: f64) -> Result<()> {
    positive(what, value, "must be a positive finite number")
}

fn positive(what: &'static str, value: f64, reason: &'static str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MetricsError::InvalidParameter {
            what,
            value,
            reason,
        })
    }
}
