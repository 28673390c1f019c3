//! The plots of an excitation, as [`Figure`]s: the best run of each variant overlaid (time
//! histories about the static level over the window), every repeat's RMS values, and the PSD of
//! the best runs' body acceleration. Turns runs into plot series; `plots` draws them.

use std::ops::Range;

use rig_core::metrics::{Metric, welch_psd};

use super::doc::{Document, Figure};
use super::folder::file_safe;
use super::model::{Group, Report, UsedRun};
use super::plots::{self, Axes, PlotError, Series};
use super::present::{label, label_with_unit, number};

/// Points per drawn time history (see `plots::min_max_decimate`).
const PLOT_POINTS: usize = 2400;

/// What a time-history plot shows.
#[derive(Debug, Clone, Copy)]
enum Quantity {
    BodyAcceleration,
    SuspensionDeflection,
    TireLoad,
    SprungDisplacement,
}

impl Quantity {
    fn title(self) -> &'static str {
        match self {
            Quantity::BodyAcceleration => "Body acceleration",
            Quantity::SuspensionDeflection => "Suspension dynamic deflection",
            Quantity::TireLoad => "Tire dynamic load",
            Quantity::SprungDisplacement => "Sprung displacement (step response)",
        }
    }

    fn axis(self) -> &'static str {
        match self {
            Quantity::BodyAcceleration => "acceleration (m/s²)",
            Quantity::SuspensionDeflection => "deflection (m)",
            Quantity::TireLoad => "load (N)",
            Quantity::SprungDisplacement => "displacement (m)",
        }
    }

    fn file(self) -> &'static str {
        match self {
            Quantity::BodyAcceleration => "body-acceleration",
            Quantity::SuspensionDeflection => "suspension-deflection",
            Quantity::TireLoad => "tire-load",
            Quantity::SprungDisplacement => "sprung-displacement",
        }
    }

    /// The quantity's dynamic part (about its static level) over the window.
    fn dynamic(self, run: &UsedRun) -> Vec<f64> {
        let s = &run.series;
        let levels = &run.metrics.static_levels;
        let range = window_range(run);
        let about = |x: &[f64], level: f64, scale: f64| -> Vec<f64> {
            x[range.clone()]
                .iter()
                .map(|v| scale * (v - level))
                .collect()
        };
        match self {
            Quantity::BodyAcceleration => about(
                &s.body_acceleration_mps2,
                levels.body_acceleration_mps2,
                1.0,
            ),
            Quantity::SuspensionDeflection => about(
                &s.suspension_deflection_m,
                levels.suspension_deflection_m,
                1.0,
            ),
            Quantity::TireLoad => about(
                &s.tire_deflection_m,
                levels.tire_deflection_m,
                run.params.tire_stiffness_n_per_m,
            ),
            Quantity::SprungDisplacement => {
                about(&s.sprung_displacement_m, levels.sprung_displacement_m, 1.0)
            }
        }
    }
}

/// The series' indices of the run's excitation window (as `run_metrics` took them).
fn window_range(run: &UsedRun) -> Range<usize> {
    let s = &run.series;
    let start = ((run.params.window.start_s - s.t0_s) * s.sample_rate_hz - 1e-6)
        .ceil()
        .max(0.0) as usize;
    let len = s.body_acceleration_mps2.len();
    start.min(len)..(start + run.metrics.samples).min(len)
}

fn color_of(report: &Report, variant: &str) -> usize {
    report
        .variants
        .iter()
        .position(|v| v == variant)
        .unwrap_or(0)
}

/// Adds the plots of `excitation` (its `groups`, one per variant) to `doc`: the best runs
/// overlaid, every repeat's RMS values, the best runs' body-acceleration PSD.
pub fn plots_for(report: &Report, excitation: &str, groups: &[&Group], doc: &mut Document) {
    let stem = file_safe(excitation);
    let step = groups
        .iter()
        .any(|g| report.runs[g.best_run].metrics.step.is_some());
    let mut quantities = vec![
        Quantity::BodyAcceleration,
        Quantity::SuspensionDeflection,
        Quantity::TireLoad,
    ];
    if step {
        quantities.insert(0, Quantity::SprungDisplacement);
    }
    for q in quantities {
        let series: Vec<Series> = groups
            .iter()
            .map(|g| {
                let run = &report.runs[g.best_run];
                let dt = 1.0 / run.series.sample_rate_hz;
                let points: Vec<(f64, f64)> = q
                    .dynamic(run)
                    .into_iter()
                    .enumerate()
                    .map(|(i, v)| (i as f64 * dt, v))
                    .collect();
                Series {
                    label: format!("{} (run {})", g.variant, run.id.repeat),
                    color: color_of(report, &g.variant),
                    points: plots::min_max_decimate(&points, PLOT_POINTS),
                    mean: None,
                }
            })
            .collect();
        let axes = Axes {
            title: format!("{}: {}, best runs", excitation, q.title()),
            x_label: "time from the window start (s)".to_string(),
            y_label: q.axis().to_string(),
        };
        add(
            doc,
            format!("{stem}-time-{}.svg", q.file()),
            format!(
                "{}, {excitation}: the best run of each variant overlaid, about its static level, \
                 over the excitation window.",
                q.title()
            ),
            plots::line_chart(&axes, &series),
        );
    }

    for metric in [
        Metric::BodyAccelerationRms,
        Metric::SuspensionDeflectionRms,
        Metric::TireDynamicLoadRms,
    ] {
        let series: Vec<Series> = groups
            .iter()
            .map(|g| Series {
                label: g.variant.clone(),
                color: color_of(report, &g.variant),
                points: g
                    .runs
                    .iter()
                    .filter_map(|&i| {
                        let r = &report.runs[i];
                        metric.value(&r.metrics).map(|v| (r.id.repeat as f64, v))
                    })
                    .collect(),
                mean: g.summary.metric(metric).map(|s| s.stats.mean),
            })
            .collect();
        let axes = Axes {
            title: format!("{excitation}: {} per repeat", label(metric)),
            x_label: "repeat".to_string(),
            y_label: label_with_unit(metric),
        };
        add(
            doc,
            format!("{stem}-repeats-{}.svg", metric.name()),
            format!(
                "{}, {excitation}: every repeat of each variant; the lines are the means.",
                label(metric)
            ),
            plots::scatter_chart(&axes, &series),
        );
    }

    let mut psd_series = Vec::new();
    let mut resolution = None;
    for g in groups {
        let run = &report.runs[g.best_run];
        let accel = Quantity::BodyAcceleration.dynamic(run);
        let fs = run.series.sample_rate_hz;
        let Some(segment) = psd_segment(accel.len()) else {
            continue;
        };
        let Ok(psd) = welch_psd(&accel, fs, segment) else {
            continue;
        };
        resolution = Some(psd.resolution_hz);
        let top_hz = (fs / 2.0).min(100.0);
        psd_series.push(Series {
            label: format!("{} (run {})", g.variant, run.id.repeat),
            color: color_of(report, &g.variant),
            points: psd
                .frequencies_hz
                .iter()
                .zip(&psd.density)
                .filter(|&(&f, _)| f > 0.0 && f <= top_hz)
                .map(|(&f, &p)| (f, p))
                .collect(),
            mean: None,
        });
    }
    if let Some(df) = resolution {
        let axes = Axes {
            title: format!("{excitation}: PSD of body acceleration, best runs"),
            x_label: "frequency (Hz)".to_string(),
            y_label: "PSD ((m/s²)²/Hz)".to_string(),
        };
        add(
            doc,
            format!("{stem}-psd-body-acceleration.svg"),
            format!(
                "Power spectral density of the body acceleration, {excitation}, best run of each \
                 variant (Welch, resolution {} Hz).",
                number(df)
            ),
            plots::log_log_chart(&axes, &psd_series),
        );
    }
}

/// Adds the figure or, when it cannot be drawn, a line saying why: a plot never stops the report.
fn add(doc: &mut Document, file: String, caption: String, drawn: Result<String, PlotError>) {
    match drawn {
        Ok(svg) => doc.figure(Figure { file, caption, svg }),
        Err(e) => doc.paragraph(format!("Not drawn: {e}.")),
    }
}

/// Welch segment length for `n` samples: a quarter of them, rounded down to a power of two, at
/// least 64; `None` when there are fewer than 64.
fn psd_segment(n: usize) -> Option<usize> {
    if n < 64 {
        return None;
    }
    let quarter = (n / 4).max(64);
    Some(1 << quarter.ilog2())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psd_segments_are_a_quarter_of_the_window_as_a_power_of_two() {
        assert_eq!(psd_segment(10_000), Some(2048));
        assert_eq!(psd_segment(13_000), Some(2048));
        assert_eq!(psd_segment(100), Some(64));
        assert_eq!(psd_segment(63), None);
    }
}
