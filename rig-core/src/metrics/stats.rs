//! Statistics of one figure over repeated runs: mean, sample standard deviation, the Student-t
//! confidence interval of the mean, min and max.

use serde::{Deserialize, Serialize};

use super::error::{MetricsError, Result, require_finite};
use super::series::mean;
use super::student_t::t_quantile;

/// The confidence level of [`RepeatStats::ci95`].
pub const CONFIDENCE_LEVEL: f64 = 0.95;

/// A two-sided confidence interval of a mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConfidenceInterval {
    /// Lower end, `mean - half_width`.
    pub low: f64,
    /// Upper end, `mean + half_width`.
    pub high: f64,
    /// t_{(1+level)/2, n-1} s / sqrt(n).
    pub half_width: f64,
}

/// One figure over n repeats.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RepeatStats {
    /// Number of repeats the figures are over, at least 1.
    pub n: usize,
    /// Arithmetic mean over the repeats.
    pub mean: f64,
    /// Sample standard deviation (divides by n - 1); `None` for a single run.
    pub std_dev: Option<f64>,
    /// 95 % confidence interval of the mean, Student t with n - 1 degrees of freedom (assumes the
    /// repeats are independent and roughly normal); `None` for a single run.
    pub ci95: Option<ConfidenceInterval>,
    /// Smallest value over the repeats.
    pub min: f64,
    /// Largest value over the repeats.
    pub max: f64,
}

/// Sample standard deviation, dividing by n - 1; NaN for fewer than two values, NaN propagates.
pub fn sample_std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return f64::NAN;
    }
    let m = mean(values);
    let squares: f64 = values.iter().map(|x| (x - m) * (x - m)).sum();
    (squares / (values.len() - 1) as f64).sqrt()
}

/// The two-sided `level` confidence interval of a mean of `n` values with sample standard
/// deviation `std_dev`. Needs n >= 2.
pub fn mean_confidence_interval(
    mean: f64,
    std_dev: f64,
    n: usize,
    level: f64,
) -> Result<ConfidenceInterval> {
    if n < 2 {
        return Err(MetricsError::TooShort {
            what: "confidence interval of a mean",
            needed: 2,
            got: n,
        });
    }
    if !(level > 0.0 && level < 1.0) {
        return Err(MetricsError::InvalidParameter {
            what: "confidence level",
            value: level,
            reason: "must lie strictly between 0 and 1 (0.95 for 95 %)",
        });
    }
    let t = t_quantile(0.5 + level / 2.0, (n - 1) as f64)?;
    let half_width = t * std_dev / (n as f64).sqrt();
    Ok(ConfidenceInterval {
        low: mean - half_width,
        high: mean + half_width,
        half_width,
    })
}

/// The statistics of one figure over repeats. Every value must be finite.
pub fn repeat_stats(values: &[f64]) -> Result<RepeatStats> {
    if values.is_empty() {
        return Err(MetricsError::Empty {
            what: "repeat values",
        });
    }
    require_finite("repeat values", values)?;
    let n = values.len();
    let m = mean(values);
    let (std_dev, ci95) = if n >= 2 {
        let s = sample_std_dev(values);
        (
            Some(s),
            Some(mean_confidence_interval(m, s, n, CONFIDENCE_LEVEL)?),
        )
    } else {
        (None, None)
    };
    Ok(RepeatStats {
        n,
        mean: m,
        std_dev,
        ci95,
        min: values.iter().copied().fold(f64::INFINITY, f64::min),
        max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_run_has_a_mean_but_no_spread() {
        let s = repeat_stats(&[0.8]).unwrap();
        assert_eq!((s.n, s.mean, s.min, s.max), (1, 0.8, 0.8, 0.8));
        assert_eq!((s.std_dev, s.ci95), (None, None));
    }

    #[test]
    fn empty_or_non_finite_repeats_are_errors_that_say_which() {
        assert!(matches!(repeat_stats(&[]), Err(MetricsError::Empty { .. })));
        assert_eq!(
            repeat_stats(&[1.0, f64::NAN]).unwrap_err().to_string(),
            "repeat values: sample 1 is NaN, expected a finite number"
        );
    }
}
