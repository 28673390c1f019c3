//! Metrics over sample series: pure functions, no I/O. The report and sim-rig's offline simulation
//! use the same functions, so a figure means the same thing wherever it is printed.
//!
//! - [`series`]: RMS, peak, mean, standard deviation of one series (total functions, NaN propagates).
//! - [`run`]: one run's [`RunMetrics`] from its [`RunSeries`] over the excitation window; the
//!   "dynamic" quantities are taken about the static (pre-roll) level, see the module docs.
//! - [`step`]: peak, overshoot and settling time of a step response, defined precisely there.
//! - [`iso2631`]: ISO 2631-1 Wk weighting as digital filters, weighted RMS, crest factor, VDV, MTVV.
//! - [`filter`]: analogue second-order sections to biquads (bilinear transform, pre-warping).
//! - [`stats`], [`student_t`]: mean, sample standard deviation, Student-t confidence interval.
//! - [`repeats`]: per-variant summaries over repeats and the best run.
//! - [`compare`]: improvement rate between two variants, as in the paper's Tables 6 and 7.
//! - [`psd`]: Welch power spectral density.
//! - [`lift_off`](mod@lift_off): when the tire would leave the ground (its dynamic load unloading
//!   more than its static load), for rigd's run monitor and sim-rig's offline runs alike.
//!
//! Errors: every checked entry point returns [`MetricsError`] naming the channel, parameter or run
//! that was wrong (empty or non-finite input, bad window, bad parameter); nothing here panics on
//! bad data.

pub mod compare;
pub mod error;
pub mod filter;
pub mod iso2631;
pub mod lift_off;
pub mod psd;
pub mod repeats;
pub mod run;
pub mod series;
pub mod stats;
pub mod step;
pub mod student_t;

pub use compare::{MetricComparison, compare_variants, improvement_rate_pct};
pub use error::MetricsError;
pub use iso2631::{WeightedVibration, crest_factor, vdv, weighted_vibration, wk_weighted};
pub use lift_off::{LiftOff, TireLoad, lift_off};
pub use psd::{Psd, welch_psd};
pub use repeats::{BestRunCriterion, MetricSummary, VariantSummary, best_run, summarize_variant};
pub use run::{
    Metric, RunMetrics, RunParams, RunSeries, StaticLevels, StaticReference, StepUnavailable,
    TimeWindow, run_metrics,
};
pub use series::{mean, peak_abs, rms, std_dev};
pub use stats::{ConfidenceInterval, RepeatStats, repeat_stats, sample_std_dev};
pub use step::{StepMetrics, StepSpec, step_metrics};
pub use student_t::{t_cdf, t_quantile};
