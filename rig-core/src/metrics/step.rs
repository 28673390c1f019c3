//! Step-response figures of one displacement series: peak, overshoot, settling time.
//!
//! Definitions (x0 the level before the step, x_f the final value, both in metres):
//!
//! - final value x_f: the mean of the response over its last `final_value_s` seconds;
//! - step size: x_f - x0 (signed; the step direction is its sign);
//! - peak: the largest |x - x0| after the step start, and the time it occurs;
//! - overshoot: how far the response goes beyond x_f in the step direction, relative to the step
//!   size, in %: 100 max(0, max over t of (x(t) - x_f) / (x_f - x0)); 0 for a response that never
//!   passes its final value. A second-order system with damping ratio zeta overshoots by
//!   100 exp(-zeta pi / sqrt(1 - zeta^2)) %;
//! - settling time: from the step's start time to the last time the response is outside the band
//!   x_f +/- band * |x_f - x0| (band = 0.02 or 0.05 usually), the exit interpolated linearly between
//!   samples. `None` when the response is still outside the band at its last sample: it did not
//!   settle within the record.

use super::error::{MetricsError, Result, require_finite, require_sample_rate};
use serde::{Deserialize, Serialize};

/// The default settling band, +/- 2 % of the step size.
pub const DEFAULT_SETTLING_BAND: f64 = 0.02;
/// The default length of the tail averaged for the final value, in seconds.
pub const DEFAULT_FINAL_VALUE_S: f64 = 1.0;

/// Where a step is and how its response is judged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepSpec {
    /// The time the step is applied, on the series' time base, s.
    pub start_s: f64,
    /// Half-width of the settling band as a fraction of the step size (0.02 for +/- 2 %).
    pub settling_band: f64,
    /// Length of the response's tail whose mean is the final value, s.
    pub final_value_s: f64,
}

impl StepSpec {
    /// A step at `start_s` judged with a +/- 2 % band and a 1 s final-value tail.
    pub fn at(start_s: f64) -> Self {
        Self {
            start_s,
            settling_band: DEFAULT_SETTLING_BAND,
            final_value_s: DEFAULT_FINAL_VALUE_S,
        }
    }

    fn validate(&self) -> Result<()> {
        if !self.start_s.is_finite() {
            return Err(MetricsError::InvalidParameter {
                what: "step start_s",
                value: self.start_s,
                reason: "must be a finite time",
            });
        }
        if !(self.settling_band > 0.0 && self.settling_band < 1.0) {
            return Err(MetricsError::InvalidParameter {
                what: "settling_band",
                value: self.settling_band,
                reason: "must be a fraction of the step size between 0 and 1 (0.02 for +/- 2 %)",
            });
        }
        if !(self.final_value_s.is_finite() && self.final_value_s > 0.0) {
            return Err(MetricsError::InvalidParameter {
                what: "final_value_s",
                value: self.final_value_s,
                reason: "must be a positive finite number of seconds",
            });
        }
        Ok(())
    }
}

/// The step-response figures; times are measured from the step's start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepMetrics {
    /// Level before the step, m.
    pub initial_m: f64,
    /// Final value, m.
    pub final_m: f64,
    /// x_f - x0, m.
    pub step_m: f64,
    /// Largest |x - x0| after the step, m.
    pub peak_m: f64,
    /// When the peak occurs, s after the step start.
    pub peak_time_s: f64,
    /// Overshoot beyond the final value in % of the step size (>= 0).
    pub overshoot_pct: f64,
    /// The band used, as a fraction of the step size.
    pub settling_band: f64,
    /// Settling time, s after the step start; `None` if it did not settle within the record.
    pub settling_time_s: Option<f64>,
}

/// The figures of `response_m`, a displacement series whose first sample lies
/// `first_sample_delay_s` (0 <= delay < one sample period) after the step start, with `initial_m`
/// the level before the step.
pub fn step_metrics(
    response_m: &[f64],
    sample_rate_hz: f64,
    first_sample_delay_s: f64,
    initial_m: f64,
    spec: &StepSpec,
) -> Result<StepMetrics> {
    require_sample_rate(sample_rate_hz)?;
    spec.validate()?;
    require_finite("step response", response_m)?;
    if !initial_m.is_finite() {
        return Err(MetricsError::InvalidParameter {
            what: "step initial level",
            value: initial_m,
            reason: "must be finite",
        });
    }
    if !(first_sample_delay_s.is_finite() && first_sample_delay_s >= 0.0) {
        return Err(MetricsError::InvalidParameter {
            what: "first_sample_delay_s",
            value: first_sample_delay_s,
            reason: "must be a non-negative finite number of seconds",
        });
    }
    let tail_len = (spec.final_value_s * sample_rate_hz).round().max(1.0) as usize;
    if response_m.len() <= tail_len {
        return Err(MetricsError::TooShort {
            what: "step response (final-value tail plus one sample)",
            needed: tail_len.saturating_add(1),
            got: response_m.len(),
        });
    }
    let time_s = |i: f64| first_sample_delay_s + i / sample_rate_hz;

    let tail = &response_m[response_m.len() - tail_len..];
    let final_m = tail.iter().sum::<f64>() / tail_len as f64;
    let step_m = final_m - initial_m;
    // A step lost in round-off (a channel that did not move) has no overshoot or settling time.
    if step_m.abs() <= 1e-9 * initial_m.abs().max(final_m.abs()) || step_m == 0.0 {
        return Err(MetricsError::Undefined {
            what: "step response",
            reason: "its final value equals its initial level, so overshoot and settling are undefined",
        });
    }
    let direction = step_m.signum();

    let (mut peak_m, mut peak_index) = (0.0_f64, 0usize);
    let mut beyond_final_m = 0.0_f64;
    for (i, &x) in response_m.iter().enumerate() {
        let excursion = (x - initial_m).abs();
        if excursion > peak_m {
            peak_m = excursion;
            peak_index = i;
        }
        beyond_final_m = beyond_final_m.max(direction * (x - final_m));
    }
    let overshoot_pct = 100.0 * beyond_final_m / step_m.abs();

    let band_m = spec.settling_band * step_m.abs();
    let deviation = |i: usize| response_m[i] - final_m;
    let settling_time_s = match (0..response_m.len())
        .rev()
        .find(|&i| deviation(i).abs() > band_m)
    {
        None => Some(0.0),
        Some(last) if last + 1 == response_m.len() => None,
        Some(last) => {
            // The response leaves the band for good between samples `last` and `last + 1`:
            // interpolate where the deviation crosses the band edge on the side it left from.
            let (d0, d1) = (deviation(last), deviation(last + 1));
            let edge = band_m * d0.signum();
            let fraction = (d0 - edge) / (d0 - d1);
            Some(time_s(last as f64 + fraction))
        }
    };

    Ok(StepMetrics {
        initial_m,
        final_m,
        step_m,
        peak_m,
        peak_time_s: time_s(peak_index as f64),
        overshoot_pct,
        settling_band: spec.settling_band,
        settling_time_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_first_order_response_does_not_overshoot_and_settles_at_tau_ln_50() {
        // x = 1 - exp(-t / tau) enters the 2 % band at t = tau ln 50.
        let (fs, tau) = (1000.0, 0.2);
        let x: Vec<f64> = (0..10_000)
            .map(|i| 1.0 - (-(i as f64 / fs) / tau).exp())
            .collect();
        let m = step_metrics(&x, fs, 0.0, 0.0, &StepSpec::at(0.0)).unwrap();
        assert_eq!(m.overshoot_pct, 0.0);
        let expected = tau * 50f64.ln();
        let got = m.settling_time_s.unwrap();
        assert!((got - expected).abs() < 1e-5, "{got} vs {expected}");
        assert!((m.peak_m - 1.0).abs() < 1e-12);
    }

    #[test]
    fn an_unsettled_response_has_no_settling_time() {
        let fs = 100.0;
        let x: Vec<f64> = (0..500)
            .map(|i| 1.0 + 0.5 * (i as f64 * 0.7).sin())
            .collect();
        let m = step_metrics(&x, fs, 0.0, 0.0, &StepSpec::at(0.0)).unwrap();
        assert_eq!(m.settling_time_s, None);
    }

    #[test]
    fn a_response_that_does_not_move_is_an_error_not_a_division_by_zero() {
        let x = vec![0.3; 500];
        let err = step_metrics(&x, 100.0, 0.0, 0.3, &StepSpec::at(0.0)).unwrap_err();
        assert!(matches!(err, MetricsError::Undefined { .. }), "{err}");
    }
}
