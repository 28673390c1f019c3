//! A run's series and metrics, from its sensor samples and its recording's metadata: the one path
//! from samples to figures, shared by the run (its preview) and the report.
//!
//! From a recording to the inputs of `rig_core::metrics::run_metrics`: the four sensor channels on
//! one uniform time base ([`RunSeries`]) and the window, static reference, tire stiffness, static
//! load and step time ([`RunParams`]), all taken from the recording itself. The run engine's
//! preview goes through the same functions with the samples it acquired ([`run_metrics_of`]), so
//! the figures it journals and the ones the report recomputes from the file are the same numbers.
//!
//! Samples are placed by their DAQ counter (sample `c` at `t_first + (c - c_first) / f_s`), never by
//! arrival. The pre-roll and the excitation window must be covered by whole, valid samples: a
//! counter gap or an invalid value there makes the run unusable (an error saying where), since
//! filling it in would change the figures. Before the pre-roll the series goes back as far as the
//! samples stay gap-free, so that the Wk filter has settled by the window's start.

use std::borrow::Borrow;

use rig_core::metrics::{
    RunMetrics, RunParams, RunSeries, StaticReference, StepSpec, TimeWindow, run_metrics,
};

use rig_core::config::SensorRole;
use rig_core::sample::SensorSample;

use crate::record::{Recording, RunMetadata};

/// A sample's `t_s` may differ from the counter's time by this much (round-off only).
const TIME_BASE_SLACK_S: f64 = 1e-6;

/// Why a recording's samples cannot be turned into a run series.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExtractError {
    /// A metadata value the series or the window needs is out of range.
    #[error("metadata: {what} is {value}, expected {expected}")]
    BadMetadata {
        /// Which value (`rig sample_rate_hz`, `excitation pre_roll_s`, ...).
        what: &'static str,
        /// The value as recorded.
        value: f64,
        /// What it should be.
        expected: &'static str,
    },
    /// The recording has no `/sensors` message.
    #[error("the recording holds no sensor samples")]
    NoSamples,
    /// A sample's counter is not above the one before it.
    #[error("sensor sample {index}: counter {counter} does not follow counter {previous}")]
    CounterNotIncreasing {
        /// The sample's index on `/sensors`, 0-based.
        index: usize,
        /// Its counter.
        counter: u64,
        /// The counter before it.
        previous: u64,
    },
    /// A sample's `t_s` is not where its counter puts it on the DAQ time base.
    #[error(
        "sensor sample counter {counter}: t_s = {t_s} s, but the counter puts it at {expected_s} s \
         (off the DAQ time base)"
    )]
    OffTimeBase {
        /// The sample's counter.
        counter: u64,
        /// Its `t_s`, s on the run time base.
        t_s: f64,
        /// Where the counter puts it, s on the run time base.
        expected_s: f64,
    },
    /// The samples do not cover the pre-roll and the excitation window.
    #[error(
        "the samples cover {recorded_start_s} s to {recorded_end_s} s, but the pre-roll and \
         excitation window need {needed_start_s} s to {needed_end_s} s"
    )]
    NotCovered {
        /// Start of the pre-roll, s on the run time base.
        needed_start_s: f64,
        /// End of the excitation window, s on the run time base.
        needed_end_s: f64,
        /// First sample's time, s on the run time base.
        recorded_start_s: f64,
        /// Last sample's time, s on the run time base.
        recorded_end_s: f64,
    },
    /// Counter gaps in the pre-roll or the excitation window.
    #[error(
        "{missing} sample(s) missing (counter gaps) in the pre-roll and excitation window, the \
         first at {first_t_s} s"
    )]
    Gap {
        /// Samples missing.
        missing: usize,
        /// Time of the first missing sample, s on the run time base.
        first_t_s: f64,
    },
    /// A channel has invalid or non-finite values in the pre-roll or the excitation window.
    #[error(
        "sensor `{channel}`: {count} invalid or non-finite sample(s) in the pre-roll and \
         excitation window, the first at {first_t_s} s"
    )]
    Invalid {
        /// The channel's key (its quantity's name).
        channel: &'static str,
        /// Invalid samples.
        count: usize,
        /// Time of the first one, s on the run time base.
        first_t_s: f64,
    },
}

/// The metric parameters a recording's metadata states.
pub fn run_params(meta: &RunMetadata) -> Result<RunParams, ExtractError> {
    let ex = &meta.excitation;
    let finite = |what, value: f64, expected| {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(ExtractError::BadMetadata {
                what,
                value,
                expected,
            })
        }
    };
    let start_s = finite("excitation start_s", ex.start_s, "a finite time")?;
    let duration_s = finite("excitation duration_s", ex.duration_s, "a finite duration")?;
    let pre_roll_s = finite("excitation pre_roll_s", ex.pre_roll_s, "a finite duration")?;
    if pre_roll_s < 0.0 {
        return Err(ExtractError::BadMetadata {
            what: "excitation pre_roll_s",
            value: pre_roll_s,
            expected: "0 or more seconds",
        });
    }
    let step = match ex.step_start_s {
        Some(t) => Some(StepSpec::at(finite(
            "excitation step_start_s",
            t,
            "a finite time",
        )?)),
        None => None,
    };
    Ok(RunParams {
        window: TimeWindow {
            start_s,
            end_s: start_s + duration_s,
        },
        reference: if pre_roll_s > 0.0 {
            StaticReference::PreRoll {
                duration_s: pre_roll_s,
            }
        } else {
            StaticReference::WindowMean
        },
        tire_stiffness_n_per_m: meta.rig.tire_stiffness_n_per_m,
        static_tire_load_n: meta.rig.static_tire_load_n,
        step,
    })
}

/// The span `run_metrics` reads: the pre-roll (if any) and the excitation window.
fn needed_span(params: &RunParams) -> TimeWindow {
    let pre_roll_s = match params.reference {
        StaticReference::PreRoll { duration_s } => duration_s,
        StaticReference::WindowMean => 0.0,
    };
    TimeWindow {
        start_s: params.window.start_s - pre_roll_s,
        end_s: params.window.end_s,
    }
}

/// The sensor series of a recording, covering at least `needed_span` of `params`.
pub fn run_series(recording: &Recording, params: &RunParams) -> Result<RunSeries, ExtractError> {
    samples_series(&recording.sensors, &recording.metadata, params)
}

/// The sensor series of `samples` (stamped from a recording, or bare as a run acquires them)
/// taken at the sample rate `meta` states, covering at least `needed_span` of `params`.
pub fn samples_series<S: Borrow<SensorSample>>(
    samples: &[S],
    meta: &RunMetadata,
    params: &RunParams,
) -> Result<RunSeries, ExtractError> {
    let fs = meta.rig.sample_rate_hz;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(ExtractError::BadMetadata {
            what: "rig sample_rate_hz",
            value: fs,
            expected: "a positive sample rate",
        });
    }
    series_from_samples(samples, fs, needed_span(params))
}

/// Why a run has no metrics: its samples or metadata ([`ExtractError`]), or the metrics
/// themselves refused the series.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// The samples or the metadata cannot be made a series.
    #[error("sensor data: {0}")]
    Extract(#[from] ExtractError),
    /// The metrics refused the series (their message).
    #[error("metrics: {0}")]
    Metrics(String),
}

/// A run's parameters, series and metrics from its metadata and sensor samples: what the report
/// computes from a recording and the run engine previews from what it acquired.
pub fn run_metrics_of<S: Borrow<SensorSample>>(
    samples: &[S],
    meta: &RunMetadata,
) -> Result<(RunParams, RunSeries, RunMetrics), MetricsError> {
    let params = run_params(meta)?;
    let series = samples_series(samples, meta, &params)?;
    let metrics =
        run_metrics(&series, &params).map_err(|e| MetricsError::Metrics(e.to_string()))?;
    Ok((params, series, metrics))
}

fn series_from_samples<S: Borrow<SensorSample>>(
    samples: &[S],
    fs: f64,
    needed: TimeWindow,
) -> Result<RunSeries, ExtractError> {
    let first: &SensorSample = samples.first().ok_or(ExtractError::NoSamples)?.borrow();
    let (c_first, t_first) = (first.counter, first.t_s);
    if !t_first.is_finite() {
        return Err(ExtractError::OffTimeBase {
            counter: c_first,
            t_s: t_first,
            expected_s: f64::NAN,
        });
    }
    let time_of = |offset: u64| t_first + offset as f64 / fs;

    // Dense grid from the first counter to the last; `None` where the counter skipped.
    let last_offset = samples[samples.len() - 1]
        .borrow()
        .counter
        .saturating_sub(c_first);
    let mut grid: Vec<Option<&SensorSample>> = vec![None; last_offset as usize + 1];
    let mut previous = None;
    for (index, sample) in samples.iter().enumerate() {
        let s: &SensorSample = sample.borrow();
        if let Some(prev) = previous
            && s.counter <= prev
        {
            return Err(ExtractError::CounterNotIncreasing {
                index,
                counter: s.counter,
                previous: prev,
            });
        }
        previous = Some(s.counter);
        let offset = s.counter - c_first;
        let expected_s = time_of(offset);
        // Written so that a NaN t_s is off the time base too.
        let on_time_base = (s.t_s - expected_s).abs() <= TIME_BASE_SLACK_S;
        if !on_time_base {
            return Err(ExtractError::OffTimeBase {
                counter: s.counter,
                t_s: s.t_s,
                expected_s,
            });
        }
        grid[offset as usize] = Some(s);
    }

    // Grid indices of the needed span: the first sample at or after each end.
    let index_of = |t_s: f64| ((t_s - t_first) * fs - 1e-6).ceil();
    let (lo, hi) = (index_of(needed.start_s), index_of(needed.end_s));
    let recorded_end_s = time_of(last_offset + 1);
    if !(lo >= 0.0 && hi <= grid.len() as f64 && lo < hi) {
        return Err(ExtractError::NotCovered {
            needed_start_s: needed.start_s,
            needed_end_s: needed.end_s,
            recorded_start_s: t_first,
            recorded_end_s,
        });
    }
    let (lo, hi) = (lo as usize, hi as usize);

    let missing: Vec<usize> = (lo..hi).filter(|&i| grid[i].is_none()).collect();
    if let Some(&first_missing) = missing.first() {
        return Err(ExtractError::Gap {
            missing: missing.len(),
            first_t_s: time_of(first_missing as u64),
        });
    }
    for role in SensorRole::ALL {
        let invalid: Vec<usize> = (lo..hi)
            .filter(|&i| grid[i].and_then(|s| s.value(role)).is_none())
            .collect();
        if let Some(&first_invalid) = invalid.first() {
            return Err(ExtractError::Invalid {
                channel: role.key(),
                count: invalid.len(),
                first_t_s: time_of(first_invalid as u64),
            });
        }
    }

    // Back from the pre-roll while every channel has a valid sample.
    let complete = |i: usize| grid[i].is_some_and(SensorSample::is_whole);
    let mut start = lo;
    while start > 0 && complete(start - 1) {
        start -= 1;
    }

    let column = |role: SensorRole| -> Vec<f64> {
        grid[start..hi]
            .iter()
            .map(|s| s.and_then(|s| s.value(role)).unwrap_or(f64::NAN))
            .collect()
    };
    Ok(RunSeries {
        sample_rate_hz: fs,
        t0_s: time_of(start as u64),
        sprung_displacement_m: column(SensorRole::SprungDisplacement),
        body_acceleration_mps2: column(SensorRole::BodyAcceleration),
        suspension_deflection_m: column(SensorRole::SuspensionDeflection),
        tire_deflection_m: column(SensorRole::TireDeflection),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::Stamped;

    fn sample(counter: u64, value: Option<f64>) -> Stamped<SensorSample> {
        Stamped {
            log_time_ns: counter * 1_000_000,
            msg: SensorSample {
                counter,
                t_s: counter as f64 / 1000.0,
                values: rig_core::sample::PerSensor([value, Some(1.0), Some(2.0), Some(3.0)]),
            },
        }
    }

    fn window(start_s: f64, end_s: f64) -> TimeWindow {
        TimeWindow { start_s, end_s }
    }

    #[test]
    fn the_series_starts_after_the_last_gap_before_the_needed_span() {
        // Counters 0..3000 at 1 kHz, with 100 missing and 200 invalid.
        let samples: Vec<_> = (0..3000u64)
            .filter(|&c| c != 100)
            .map(|c| sample(c, if c == 200 { None } else { Some(c as f64) }))
            .collect();
        let series = series_from_samples(&samples, 1000.0, window(1.0, 2.5)).unwrap();
        assert_eq!(series.t0_s, 0.201);
        assert_eq!(series.sprung_displacement_m.len(), 2500 - 201);
        assert_eq!(series.sprung_displacement_m[0], 201.0);
        assert_eq!(*series.tire_deflection_m.last().unwrap(), 3.0);
    }

    #[test]
    fn gaps_and_invalid_values_inside_the_span_say_how_many_and_where() {
        let samples: Vec<_> = (0..3000u64)
            .filter(|&c| !(1500..1503).contains(&c))
            .map(|c| sample(c, Some(0.0)))
            .collect();
        assert_eq!(
            series_from_samples(&samples, 1000.0, window(1.0, 2.0)),
            Err(ExtractError::Gap {
                missing: 3,
                first_t_s: 1.5
            })
        );
        let samples: Vec<_> = (0..3000u64)
            .map(|c| sample(c, if c >= 1800 { None } else { Some(0.0) }))
            .collect();
        assert_eq!(
            series_from_samples(&samples, 1000.0, window(1.0, 2.0))
                .unwrap_err()
                .to_string(),
            "sensor `sprung_displacement_m`: 200 invalid or non-finite sample(s) in the pre-roll \
             and excitation window, the first at 1.8 s"
        );
    }

    #[test]
    fn a_recording_cut_short_does_not_cover_the_window() {
        let samples: Vec<_> = (0..1500u64).map(|c| sample(c, Some(0.0))).collect();
        assert!(matches!(
            series_from_samples(&samples, 1000.0, window(1.0, 2.0)),
            Err(ExtractError::NotCovered { .. })
        ));
        assert_eq!(
            series_from_samples::<SensorSample>(&[], 1000.0, window(1.0, 2.0)),
            Err(ExtractError::NoSamples)
        );
    }

    #[test]
    fn samples_off_the_counter_time_base_are_refused() {
        let mut samples: Vec<_> = (0..3000u64).map(|c| sample(c, Some(0.0))).collect();
        samples[10].msg.t_s += 0.0005;
        assert!(matches!(
            series_from_samples(&samples, 1000.0, window(1.0, 2.0)),
            Err(ExtractError::OffTimeBase { counter: 10, .. })
        ));
        samples[10].msg.t_s -= 0.0005;
        samples.swap(20, 21);
        assert!(matches!(
            series_from_samples(&samples, 1000.0, window(1.0, 2.0)),
            Err(ExtractError::CounterNotIncreasing { index: 21, .. })
        ));
    }
}
