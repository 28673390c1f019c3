//! The metrics of one run: from the four sensor series of a recording, over the excitation window,
//! to the plain [`RunMetrics`] record the campaign journal and the report store.
//!
//! "Dynamic" quantities are taken about the static position: each channel's static level (by
//! default its mean over a pre-roll before the excitation, see [`StaticReference`]) is subtracted
//! before any RMS or peak. Why not the window mean: the paper's Table 6/7 figures are deviations
//! from static equilibrium (the tire dynamic load is the tire force about the static load), and
//! the window mean is not the static level for a step run, whose sprung mass ends 0.05 m higher;
//! removing it would also hide a drift of the strut's static height during the run. For a road run
//! the two agree to within the profile's low-frequency content. [`StaticReference::WindowMean`] is
//! there for recordings without a pre-roll (the RMS is then the standard deviation).

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::config::SensorRole;

use super::error::{MetricsError, Result, require_finite, require_positive, require_sample_rate};
use super::iso2631::{WeightedVibration, weighted_vibration, wk_weighted};
use super::series::{mean, peak_abs, rms, std_dev};
use super::step::{StepMetrics, StepSpec, step_metrics};

/// The sensor series of one run on one time base: sample `i` of every channel is at
/// `t0_s + i / sample_rate_hz`. All channels have the same length; each field is named by its
/// sensor's [`SensorRole::key`] ([`RunSeries::channel`] indexes them by role).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSeries {
    /// Sample rate of every channel, Hz; positive.
    pub sample_rate_hz: f64,
    /// Time of sample 0, s, on the recording's time base (the window is on the same base).
    pub t0_s: f64,
    /// Sensor 1, frame to mass block, m.
    pub sprung_displacement_m: Vec<f64>,
    /// Sensor 2, on the mass block, m/s^2.
    pub body_acceleration_mps2: Vec<f64>,
    /// Sensor 3, across the cylinder (x_s - x_u), m.
    pub suspension_deflection_m: Vec<f64>,
    /// Sensor 4, across the tire spring (x_u - w), m.
    pub tire_deflection_m: Vec<f64>,
}

/// A time interval `start_s <= t < end_s` on the series' time base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeWindow {
    /// Start, s, included.
    pub start_s: f64,
    /// End, s, excluded; after `start_s`.
    pub end_s: f64,
}

/// What a channel's static level is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum StaticReference {
    /// The channel's mean over the `duration_s` just before the window: the bench at rest under
    /// its static load. Needed for step runs.
    PreRoll {
        /// Length of the pre-roll in s; positive, and inside the series.
        duration_s: f64,
    },
    /// The channel's mean over the window itself.
    WindowMean,
}

/// Everything besides the series that the run's metrics depend on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunParams {
    /// The excitation window the metrics are taken over.
    pub window: TimeWindow,
    /// How each channel's static level is found.
    pub reference: StaticReference,
    /// Tire (coil spring) stiffness k_t, N/m; 650e3 on the paper's bench.
    pub tire_stiffness_n_per_m: f64,
    /// Static tire load (the sprung and unsprung weight on the tire), N, for the DLC.
    pub static_tire_load_n: f64,
    /// For a step run: where the step is and how to judge the sprung displacement's response.
    pub step: Option<StepSpec>,
}

/// The static level each channel's dynamic part is taken about.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticLevels {
    /// Sensor 1's static level, m.
    pub sprung_displacement_m: f64,
    /// Sensor 2's static level, m/s^2 (about 0 with a gravity-compensated accelerometer).
    pub body_acceleration_mps2: f64,
    /// Sensor 3's static level, m.
    pub suspension_deflection_m: f64,
    /// Sensor 4's static level, m (the tire's static deflection relative to the sensor's zero).
    pub tire_deflection_m: f64,
}

/// The metrics of one run over its excitation window. RMS and peak (largest absolute value) are
/// of the dynamic part, about [`StaticLevels`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// Samples in the window.
    pub samples: usize,
    /// The window the figures are over, as given.
    pub window: TimeWindow,
    /// RMS of the dynamic body acceleration, m/s^2 (unweighted).
    pub body_acceleration_rms_mps2: f64,
    /// Largest absolute dynamic body acceleration, m/s^2.
    pub body_acceleration_peak_mps2: f64,
    /// RMS of the dynamic suspension deflection, m.
    pub suspension_deflection_rms_m: f64,
    /// Largest absolute dynamic suspension deflection, m.
    pub suspension_deflection_peak_m: f64,
    /// RMS of the dynamic tire deflection, m.
    pub tire_deflection_rms_m: f64,
    /// Largest absolute dynamic tire deflection, m.
    pub tire_deflection_peak_m: f64,
    /// k_t times the dynamic tire deflection, N.
    pub tire_dynamic_load_rms_n: f64,
    /// Largest absolute tire dynamic load (k_t times the dynamic tire deflection), N.
    pub tire_dynamic_load_peak_n: f64,
    /// Dynamic load coefficient: the standard deviation of the dynamic tire load (about its mean
    /// over the window) over the static tire load.
    pub dynamic_load_coefficient: f64,
    /// ISO 2631-1 Wk-weighted body acceleration figures.
    pub weighted: WeightedVibration,
    /// The static levels the dynamic parts are taken about.
    pub static_levels: StaticLevels,
    /// The sprung displacement's step response, for a step run.
    pub step: Option<StepMetrics>,
    /// For a step run without `step` figures: why. The RMS figures above stand regardless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_unavailable: Option<StepUnavailable>,
}

/// Why a step run has no step-response figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "why")]
pub enum StepUnavailable {
    /// From the step to the window's end there are fewer samples than the final-value tail
    /// (`StepSpec::final_value_s`) plus one.
    TooShort {
        /// Samples the step response needs.
        needed: usize,
        /// Samples it has.
        got: usize,
    },
    /// The sprung displacement's final value equals its initial level.
    DidNotMove,
}

impl std::fmt::Display for StepUnavailable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooShort { needed, got } => write!(
                f,
                "the step response has {got} samples; its final-value tail needs {needed}"
            ),
            Self::DidNotMove => write!(f, "the sprung mass did not move"),
        }
    }
}

/// The sample indices whose times lie in `window`; an error naming `what` if the window is not
/// inside the series or holds no sample.
fn sample_range(
    what: &'static str,
    window: TimeWindow,
    t0_s: f64,
    sample_rate_hz: f64,
    len: usize,
) -> Result<Range<usize>> {
    // Times land on the sample grid only up to round-off: allow a millionth of a sample.
    const SLACK: f64 = 1e-6;
    let series_end_s = t0_s + len as f64 / sample_rate_hz;
    let out_of_range = MetricsError::WindowOutOfRange {
        what,
        start_s: window.start_s,
        end_s: window.end_s,
        series_start_s: t0_s,
        series_end_s,
    };
    let (first, end) = (
        (window.start_s - t0_s) * sample_rate_hz,
        (window.end_s - t0_s) * sample_rate_hz,
    );
    if !(first.is_finite() && end.is_finite())
        || first < -SLACK
        || end > len as f64 + SLACK
        || window.end_s <= window.start_s
    {
        return Err(out_of_range);
    }
    let index = |x: f64| ((x - SLACK).ceil().max(0.0) as usize).min(len);
    let range = index(first)..index(end);
    if range.is_empty() {
        return Err(MetricsError::TooShort {
            what,
            needed: 1,
            got: 0,
        });
    }
    Ok(range)
}

impl RunSeries {
    const REFERENCE: SensorRole = SensorRole::SprungDisplacement;

    /// The series of one sensor.
    pub fn channel(&self, role: SensorRole) -> &[f64] {
        match role {
            SensorRole::SprungDisplacement => &self.sprung_displacement_m,
            SensorRole::BodyAcceleration => &self.body_acceleration_mps2,
            SensorRole::SuspensionDeflection => &self.suspension_deflection_m,
            SensorRole::TireDeflection => &self.tire_deflection_m,
        }
    }

    /// Checks the sample rate, the time base, equal lengths and that every sample is finite.
    pub fn validate(&self) -> Result<()> {
        require_sample_rate(self.sample_rate_hz)?;
        if !self.t0_s.is_finite() {
            return Err(MetricsError::InvalidParameter {
                what: "t0_s",
                value: self.t0_s,
                reason: "must be a finite time",
            });
        }
        let expected = self.sprung_displacement_m.len();
        for role in SensorRole::ALL {
            let (what, samples) = (role.key(), self.channel(role));
            if samples.len() != expected {
                return Err(MetricsError::LengthMismatch {
                    what,
                    len: samples.len(),
                    reference: Self::REFERENCE.key(),
                    expected,
                });
            }
            require_finite(what, samples)?;
        }
        if expected == 0 {
            return Err(MetricsError::Empty { what: "run series" });
        }
        Ok(())
    }

    fn len(&self) -> usize {
        self.sprung_displacement_m.len()
    }
}

/// The metrics of one run. The Wk filter runs over the whole series (so that it has settled by
/// the window's start if the series has a pre-roll) and is evaluated over the window.
pub fn run_metrics(series: &RunSeries, params: &RunParams) -> Result<RunMetrics> {
    series.validate()?;
    require_positive("tire_stiffness_n_per_m", params.tire_stiffness_n_per_m)?;
    require_positive("static_tire_load_n", params.static_tire_load_n)?;
    let fs = series.sample_rate_hz;
    let window = sample_range(
        "excitation window",
        params.window,
        series.t0_s,
        fs,
        series.len(),
    )?;

    let reference = match params.reference {
        StaticReference::PreRoll { duration_s } => {
            if !(duration_s.is_finite() && duration_s > 0.0) {
                return Err(MetricsError::InvalidParameter {
                    what: "pre-roll duration_s",
                    value: duration_s,
                    reason: "must be a positive finite number of seconds",
                });
            }
            let pre_roll = TimeWindow {
                start_s: params.window.start_s - duration_s,
                end_s: params.window.start_s,
            };
            sample_range("pre-roll", pre_roll, series.t0_s, fs, series.len())?
        }
        StaticReference::WindowMean => {
            if params.step.is_some() {
                return Err(MetricsError::Undefined {
                    what: "step response with StaticReference::WindowMean",
                    reason: "the window mean is not the level before the step; use a pre-roll reference",
                });
            }
            window.clone()
        }
    };
    let level = |x: &[f64]| mean(&x[reference.clone()]);
    let static_levels = StaticLevels {
        sprung_displacement_m: level(&series.sprung_displacement_m),
        body_acceleration_mps2: level(&series.body_acceleration_mps2),
        suspension_deflection_m: level(&series.suspension_deflection_m),
        tire_deflection_m: level(&series.tire_deflection_m),
    };
    let dynamic = |x: &[f64], level: f64| -> Vec<f64> {
        x[window.clone()].iter().map(|v| v - level).collect()
    };

    let acceleration = dynamic(
        &series.body_acceleration_mps2,
        static_levels.body_acceleration_mps2,
    );
    let suspension = dynamic(
        &series.suspension_deflection_m,
        static_levels.suspension_deflection_m,
    );
    let tire = dynamic(&series.tire_deflection_m, static_levels.tire_deflection_m);
    let k_t = params.tire_stiffness_n_per_m;
    let tire_load_n: Vec<f64> = tire.iter().map(|x| k_t * x).collect();

    // Nothing after the window enters the figures, so the filter stops at its end.
    let offset_free: Vec<f64> = series.body_acceleration_mps2[..window.end]
        .iter()
        .map(|a| a - static_levels.body_acceleration_mps2)
        .collect();
    let weighted_all = wk_weighted(&offset_free, fs)?;
    let weighted = weighted_vibration(&weighted_all[window.clone()], fs)?;

    let (step, step_unavailable) = match &params.step {
        None => (None, None),
        Some(spec) => {
            let response_window = TimeWindow {
                start_s: spec.start_s,
                end_s: params.window.end_s,
            };
            if !(spec.start_s >= params.window.start_s && spec.start_s < params.window.end_s) {
                return Err(MetricsError::InvalidParameter {
                    what: "step start_s",
                    value: spec.start_s,
                    reason: "must lie inside the excitation window",
                });
            }
            // A response window too short for the final-value tail, or one in which the
            // sprung mass did not move, leaves the step figures out, not the run's RMS figures.
            let response = sample_range(
                "step response (step start to window end)",
                response_window,
                series.t0_s,
                fs,
                series.len(),
            );
            match response.and_then(|response| {
                let delay_s = (series.t0_s + response.start as f64 / fs - spec.start_s).max(0.0);
                step_metrics(
                    &series.sprung_displacement_m[response],
                    fs,
                    delay_s,
                    static_levels.sprung_displacement_m,
                    spec,
                )
            }) {
                Ok(m) => (Some(m), None),
                Err(MetricsError::TooShort { needed, got, .. }) => {
                    (None, Some(StepUnavailable::TooShort { needed, got }))
                }
                Err(MetricsError::Undefined { .. }) => (None, Some(StepUnavailable::DidNotMove)),
                Err(e) => return Err(e),
            }
        }
    };

    Ok(RunMetrics {
        samples: window.len(),
        window: params.window,
        body_acceleration_rms_mps2: rms(&acceleration),
        body_acceleration_peak_mps2: peak_abs(&acceleration),
        suspension_deflection_rms_m: rms(&suspension),
        suspension_deflection_peak_m: peak_abs(&suspension),
        tire_deflection_rms_m: rms(&tire),
        tire_deflection_peak_m: peak_abs(&tire),
        tire_dynamic_load_rms_n: rms(&tire_load_n),
        tire_dynamic_load_peak_n: peak_abs(&tire_load_n),
        dynamic_load_coefficient: std_dev(&tire_load_n) / params.static_tire_load_n,
        weighted,
        static_levels,
        step,
        step_unavailable,
    })
}

/// One scalar figure of a [`RunMetrics`], to summarise over repeats and compare between variants.
/// For every one of them lower is better. Serialized as its [`Metric::name`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Metric {
    /// [`RunMetrics::body_acceleration_rms_mps2`], m/s^2.
    #[serde(rename = "body_acceleration_rms_mps2")]
    BodyAccelerationRms,
    /// [`RunMetrics::body_acceleration_peak_mps2`], m/s^2.
    #[serde(rename = "body_acceleration_peak_mps2")]
    BodyAccelerationPeak,
    /// [`RunMetrics::suspension_deflection_rms_m`], m.
    #[serde(rename = "suspension_deflection_rms_m")]
    SuspensionDeflectionRms,
    /// [`RunMetrics::suspension_deflection_peak_m`], m.
    #[serde(rename = "suspension_deflection_peak_m")]
    SuspensionDeflectionPeak,
    /// [`RunMetrics::tire_deflection_rms_m`], m.
    #[serde(rename = "tire_deflection_rms_m")]
    TireDeflectionRms,
    /// [`RunMetrics::tire_deflection_peak_m`], m.
    #[serde(rename = "tire_deflection_peak_m")]
    TireDeflectionPeak,
    /// [`RunMetrics::tire_dynamic_load_rms_n`], N.
    #[serde(rename = "tire_dynamic_load_rms_n")]
    TireDynamicLoadRms,
    /// [`RunMetrics::tire_dynamic_load_peak_n`], N.
    #[serde(rename = "tire_dynamic_load_peak_n")]
    TireDynamicLoadPeak,
    /// [`RunMetrics::dynamic_load_coefficient`], dimensionless.
    #[serde(rename = "dynamic_load_coefficient")]
    DynamicLoadCoefficient,
    /// ISO 2631-1 Wk-weighted RMS body acceleration, m/s^2.
    #[serde(rename = "wk_weighted_acceleration_rms_mps2")]
    WeightedAccelerationRms,
    /// Crest factor of the Wk-weighted acceleration (peak over RMS), dimensionless.
    #[serde(rename = "wk_crest_factor")]
    CrestFactor,
    /// Vibration dose value of the Wk-weighted acceleration, m/s^1.75.
    #[serde(rename = "wk_vdv_mps1_75")]
    VibrationDoseValue,
    /// Maximum transient vibration value (largest 1 s running RMS) of the Wk-weighted acceleration,
    /// m/s^2.
    #[serde(rename = "wk_mtvv_mps2")]
    MaximumTransientVibrationValue,
    /// Step runs only: largest sprung displacement of the step response, m.
    #[serde(rename = "step_sprung_displacement_peak_m")]
    SprungDisplacementPeak,
    /// Step runs only: overshoot of the sprung displacement over its final value, %.
    #[serde(rename = "step_overshoot_pct")]
    Overshoot,
    /// Step runs only: settling time of the sprung displacement, s.
    #[serde(rename = "step_settling_time_s")]
    SettlingTime,
}

impl Metric {
    /// Every metric, in report order.
    pub const ALL: [Metric; 16] = [
        Metric::BodyAccelerationRms,
        Metric::BodyAccelerationPeak,
        Metric::SuspensionDeflectionRms,
        Metric::SuspensionDeflectionPeak,
        Metric::TireDeflectionRms,
        Metric::TireDeflectionPeak,
        Metric::TireDynamicLoadRms,
        Metric::TireDynamicLoadPeak,
        Metric::DynamicLoadCoefficient,
        Metric::WeightedAccelerationRms,
        Metric::CrestFactor,
        Metric::VibrationDoseValue,
        Metric::MaximumTransientVibrationValue,
        Metric::SprungDisplacementPeak,
        Metric::Overshoot,
        Metric::SettlingTime,
    ];

    /// A column name with its unit, e.g. `body_acceleration_rms_mps2`.
    pub fn name(self) -> &'static str {
        match self {
            Metric::BodyAccelerationRms => "body_acceleration_rms_mps2",
            Metric::BodyAccelerationPeak => "body_acceleration_peak_mps2",
            Metric::SuspensionDeflectionRms => "suspension_deflection_rms_m",
            Metric::SuspensionDeflectionPeak => "suspension_deflection_peak_m",
            Metric::TireDeflectionRms => "tire_deflection_rms_m",
            Metric::TireDeflectionPeak => "tire_deflection_peak_m",
            Metric::TireDynamicLoadRms => "tire_dynamic_load_rms_n",
            Metric::TireDynamicLoadPeak => "tire_dynamic_load_peak_n",
            Metric::DynamicLoadCoefficient => "dynamic_load_coefficient",
            Metric::WeightedAccelerationRms => "wk_weighted_acceleration_rms_mps2",
            Metric::CrestFactor => "wk_crest_factor",
            Metric::VibrationDoseValue => "wk_vdv_mps1_75",
            Metric::MaximumTransientVibrationValue => "wk_mtvv_mps2",
            Metric::SprungDisplacementPeak => "step_sprung_displacement_peak_m",
            Metric::Overshoot => "step_overshoot_pct",
            Metric::SettlingTime => "step_settling_time_s",
        }
    }

    /// The metric's value for a run; `None` where it does not apply (step figures of a road run,
    /// a settling time the run never reached, an MTVV of a window shorter than 1 s, the crest
    /// factor of a motionless run).
    pub fn value(self, run: &RunMetrics) -> Option<f64> {
        let step = run.step.as_ref();
        match self {
            Metric::BodyAccelerationRms => Some(run.body_acceleration_rms_mps2),
            Metric::BodyAccelerationPeak => Some(run.body_acceleration_peak_mps2),
            Metric::SuspensionDeflectionRms => Some(run.suspension_deflection_rms_m),
            Metric::SuspensionDeflectionPeak => Some(run.suspension_deflection_peak_m),
            Metric::TireDeflectionRms => Some(run.tire_deflection_rms_m),
            Metric::TireDeflectionPeak => Some(run.tire_deflection_peak_m),
            Metric::TireDynamicLoadRms => Some(run.tire_dynamic_load_rms_n),
            Metric::TireDynamicLoadPeak => Some(run.tire_dynamic_load_peak_n),
            Metric::DynamicLoadCoefficient => Some(run.dynamic_load_coefficient),
            Metric::WeightedAccelerationRms => Some(run.weighted.rms_mps2),
            Metric::CrestFactor => run.weighted.crest_factor,
            Metric::VibrationDoseValue => Some(run.weighted.vdv_mps1_75),
            Metric::MaximumTransientVibrationValue => run.weighted.mtvv_mps2,
            Metric::SprungDisplacementPeak => step.map(|s| s.peak_m),
            Metric::Overshoot => step.map(|s| s.overshoot_pct),
            Metric::SettlingTime => step.and_then(|s| s.settling_time_s),
        }
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_picks_the_samples_whose_times_lie_in_it() {
        let w = |start_s, end_s| TimeWindow { start_s, end_s };
        // 1 kHz from t0 = 2 s, 10 000 samples: 2 s .. 12 s.
        assert_eq!(
            sample_range("w", w(2.0, 12.0), 2.0, 1000.0, 10_000).unwrap(),
            0..10_000
        );
        assert_eq!(
            sample_range("w", w(3.0, 4.0), 2.0, 1000.0, 10_000).unwrap(),
            1000..2000
        );
        // Between samples: the first sample at or after the start.
        assert_eq!(
            sample_range("w", w(3.0004, 4.0), 2.0, 1000.0, 10_000).unwrap(),
            1001..2000
        );
        assert!(sample_range("w", w(1.0, 4.0), 2.0, 1000.0, 10_000).is_err());
        assert!(sample_range("w", w(3.0, 12.5), 2.0, 1000.0, 10_000).is_err());
        assert!(sample_range("w", w(4.0, 3.0), 2.0, 1000.0, 10_000).is_err());
        assert!(sample_range("w", w(f64::NAN, 3.0), 2.0, 1000.0, 10_000).is_err());
    }

    #[test]
    fn metrics_serialize_as_their_names() {
        for m in Metric::ALL {
            assert_eq!(
                serde_json::to_string(&m).unwrap(),
                format!("\"{}\"", m.name())
            );
        }
    }

    #[test]
    fn metric_names_are_unique() {
        let mut names: Vec<_> = Metric::ALL.iter().map(|m| m.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), Metric::ALL.len());
    }
}
