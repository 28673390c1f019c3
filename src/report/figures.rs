//! The plots of an excitation, as [`Figure`]s: every repeat's time histories overlaid (about the
//! static level over the window, the best run drawn bold), each key metric against the run order
//! (with the mean, its 95 % interval and the drift), the PSD of the best runs' body acceleration,
//! the actuator's tracking error of every repeat, and for sweeps and roads the transmissibilities
//! with their resonances and (roads) the input's PSD against its ISO 8608 class. Turns the report's
//! data into plot series in display units; `plots` draws them.

use rig_core::excitation::RoadClass;
use rig_core::excitation::iso8608::gd_m3;
use rig_core::metrics::{Metric, welch_psd};

use super::doc::{Document, Figure};
use super::drift;
use super::folder::file_safe;
use super::model::{Group, Report, UsedRun};
use super::plots::{self, Axes, PlotError, REFERENCE, Series, Stroke};
use super::present::{
    NumberFormat, PAPER_METRICS, Unit, label, label_with_unit, number, p_value, shown, unit,
    with_unit,
};
use super::response::Curve;
use super::significance::trend;

/// Points of the best run's drawn time history (see `plots::min_max_decimate`).
const BEST_RUN_POINTS: usize = 2400;
/// Points of each other repeat's: enough for its envelope, small enough for 40 overlaid runs.
const REPEAT_POINTS: usize = 400;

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

    fn unit(self) -> Unit {
        match self {
            Quantity::BodyAcceleration => Unit::MetrePerSecondSquared,
            Quantity::SuspensionDeflection | Quantity::SprungDisplacement => Unit::Millimetre,
            Quantity::TireLoad => Unit::Kilonewton,
        }
    }

    fn axis(self) -> String {
        let name = match self {
            Quantity::BodyAcceleration => "acceleration",
            Quantity::SuspensionDeflection => "deflection",
            Quantity::TireLoad => "load",
            Quantity::SprungDisplacement => "displacement",
        };
        with_unit(name, self.unit())
    }

    fn file(self) -> &'static str {
        match self {
            Quantity::BodyAcceleration => "body-acceleration",
            Quantity::SuspensionDeflection => "suspension-deflection",
            Quantity::TireLoad => "tire-load",
            Quantity::SprungDisplacement => "sprung-displacement",
        }
    }

    /// The quantity's dynamic part (about its static level) over the window, in SI.
    fn dynamic(self, run: &UsedRun) -> Vec<f64> {
        let s = &run.series;
        let levels = &run.metrics.static_levels;
        let range = run.window_range();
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

fn color_of(report: &Report, variant: &str) -> usize {
    report
        .variants
        .iter()
        .position(|v| v == variant)
        .unwrap_or(0)
}

/// Adds the plots of `excitation` (its `groups`, one per variant) to `doc`, in the order of the
/// module doc.
pub fn plots_for(report: &Report, excitation: &str, groups: &[&Group], doc: &mut Document) {
    let stem = file_safe(excitation);
    time_histories(report, excitation, groups, &stem, doc);
    run_order(report, excitation, groups, &stem, doc);
    transmissibility(report, excitation, groups, &stem, doc);
    road_input(report, excitation, &stem, doc);
    body_psd(report, excitation, groups, &stem, doc);
    tracking(report, excitation, groups, &stem, doc);
}

fn time_histories(
    report: &Report,
    excitation: &str,
    groups: &[&Group],
    stem: &str,
    doc: &mut Document,
) {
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
        let mut series = Vec::new();
        // Every repeat thin first, then the best runs bold over them.
        for best in [false, true] {
            for g in groups {
                for &i in &g.runs {
                    if (i == g.best_run) != best {
                        continue;
                    }
                    let run = &report.runs[i];
                    let dt = 1.0 / run.series.sample_rate_hz;
                    let points: Vec<(f64, f64)> = q
                        .dynamic(run)
                        .into_iter()
                        .enumerate()
                        .map(|(k, v)| (k as f64 * dt, q.unit().from_si(v)))
                        .collect();
                    let color = color_of(report, &g.variant);
                    series.push(if best {
                        Series::line(
                            format!("{}, best run ({})", g.variant, run.id.repeat),
                            color,
                            plots::min_max_decimate(&points, BEST_RUN_POINTS),
                        )
                    } else {
                        Series::line(
                            format!("{}, every repeat", g.variant),
                            color,
                            plots::min_max_decimate(&points, REPEAT_POINTS),
                        )
                        .with_stroke(Stroke::Thin)
                    });
                }
            }
        }
        let axes = Axes {
            title: format!("{excitation}: {}, every repeat", q.title()),
            x_label: "time from the window start (s)".to_string(),
            y_label: q.axis(),
        };
        add(
            doc,
            format!("{stem}-time-{}.svg", q.file()),
            format!(
                "{}, {excitation}: every repeat of each variant overlaid (thin), its best run \
                 bold, about the static level, over the excitation window.",
                q.title()
            ),
            plots::line_chart(&axes, &series),
        );
    }
}

fn run_order(report: &Report, excitation: &str, groups: &[&Group], stem: &str, doc: &mut Document) {
    for metric in PAPER_METRICS {
        let mut drifts = Vec::new();
        let series: Vec<Series> = groups
            .iter()
            .map(|g| {
                let points: Vec<(f64, f64)> = g
                    .runs
                    .iter()
                    .filter_map(|&i| {
                        let r = &report.runs[i];
                        metric
                            .value(&r.metrics)
                            .map(|v| (r.id.repeat as f64, shown(metric, v)))
                    })
                    .collect();
                if let Some(t) = trend(&points) {
                    let f = NumberFormat::for_column([t.slope, t.ci95.0, t.ci95.1]);
                    drifts.push(format!(
                        "{}: {} {} per run (95 % interval {} to {}; {})",
                        g.variant,
                        f.format(t.slope),
                        unit(metric).symbol(),
                        f.format(t.ci95.0),
                        f.format(t.ci95.1),
                        p_value(t.p_value)
                    ));
                }
                let stats = g.summary.metric(metric).map(|s| s.stats);
                Series {
                    mean: stats.map(|s| shown(metric, s.mean)),
                    band: stats
                        .and_then(|s| s.ci95)
                        .map(|c| (shown(metric, c.low), shown(metric, c.high))),
                    ..Series::line(g.variant.clone(), color_of(report, &g.variant), points)
                }
            })
            .collect();
        let axes = Axes {
            title: format!("{excitation}: {} against run order", label(metric)),
            x_label: "run order (repeat)".to_string(),
            y_label: label_with_unit(metric),
        };
        let drift = if drifts.is_empty() {
            String::new()
        } else {
            format!(" Drift (least-squares slope): {}.", drifts.join("; "))
        };
        add(
            doc,
            format!("{stem}-repeats-{}.svg", metric.name()),
            format!(
                "{}, {excitation}: every repeat of each variant in run order; the line is the \
                 mean, the shaded band its 95 % confidence interval.{drift}",
                label(metric)
            ),
            plots::scatter_chart(&axes, &series),
        );
        against_oil_temperature(report, excitation, groups, stem, metric, doc);
    }
}

/// `metric` against the oil temperature at each run's start, every repeat of each variant, with
/// each variant's least-squares slope per kelvin: only where the recordings read the oil (at
/// least 3 runs of a variant).
fn against_oil_temperature(
    report: &Report,
    excitation: &str,
    groups: &[&Group],
    stem: &str,
    metric: Metric,
    doc: &mut Document,
) {
    let mut slopes = Vec::new();
    let series: Vec<Series> = groups
        .iter()
        .filter_map(|g| {
            let points: Vec<(f64, f64)> = g
                .runs
                .iter()
                .filter_map(|&i| {
                    let r = &report.runs[i];
                    Some((r.oil_start_c?, shown(metric, metric.value(&r.metrics)?)))
                })
                .collect();
            if points.len() < 3 {
                return None;
            }
            if let Some(t) = drift::against_oil(&report.runs, g, metric) {
                let (slope, low, high) = (
                    shown(metric, t.slope),
                    shown(metric, t.ci95.0),
                    shown(metric, t.ci95.1),
                );
                let f = NumberFormat::for_column([slope, low, high]);
                slopes.push(format!(
                    "{}: {} {} per K (95 % interval {} to {}; {})",
                    g.variant,
                    f.format(slope),
                    unit(metric).symbol(),
                    f.format(low),
                    f.format(high),
                    p_value(t.p_value)
                ));
            }
            Some(Series::line(
                g.variant.clone(),
                color_of(report, &g.variant),
                points,
            ))
        })
        .collect();
    if series.is_empty() {
        return;
    }
    let axes = Axes {
        title: format!(
            "{excitation}: {} against the oil temperature at run start",
            label(metric)
        ),
        x_label: "oil temperature at run start (degC)".to_string(),
        y_label: label_with_unit(metric),
    };
    let slopes = if slopes.is_empty() {
        String::new()
    } else {
        format!(" Least-squares slope: {}.", slopes.join("; "))
    };
    add(
        doc,
        format!("{stem}-oil-{}.svg", metric.name()),
        format!(
            "{}, {excitation}: every repeat of each variant against the strut's oil temperature \
             when the run started (its first valid reading, in the preflight).{slopes}",
            label(metric)
        ),
        plots::scatter_chart(&axes, &series),
    );
}

/// The transmissibility curves of one output (`pick` chooses body or tire) for every variant.
fn transmissibility(
    report: &Report,
    excitation: &str,
    groups: &[&Group],
    stem: &str,
    doc: &mut Document,
) {
    let responses: Vec<_> = groups
        .iter()
        .filter_map(|g| report.response(excitation, &g.variant))
        .collect();
    let Some(first) = responses.first() else {
        return;
    };
    type Pick = fn(&super::response::Response) -> &Curve;
    type PickRun = fn(&super::response::RunResponse) -> &[f64];
    let outputs: [(&str, &str, &str, Pick, PickRun); 2] = [
        (
            "body",
            "Body over input, |X_s / W|",
            "body displacement (sensor 1)",
            |r| &r.body,
            |r| &r.body,
        ),
        (
            "tire",
            "Tire deflection over input, |(X_u - W) / W|",
            "tire deflection (sensor 4)",
            |r| &r.tire,
            |r| &r.tire,
        ),
    ];
    for (file, title, output, curve, run_curve) in outputs {
        let mut series = Vec::new();
        for r in &responses {
            let color = color_of(report, &r.variant);
            for run in &r.runs {
                series.push(
                    Series::line(
                        format!("{}, every repeat", r.variant),
                        color,
                        r.frequencies_hz
                            .iter()
                            .copied()
                            .zip(run_curve(run).iter().copied())
                            .collect(),
                    )
                    .with_stroke(Stroke::Thin),
                );
            }
        }
        let mut found = Vec::new();
        for r in &responses {
            let color = color_of(report, &r.variant);
            let c = curve(r);
            series.push(Series::line(
                format!("{}, mean ({} runs)", r.variant, r.runs.len()),
                color,
                r.frequencies_hz
                    .iter()
                    .copied()
                    .zip(c.magnitude.iter().copied())
                    .collect(),
            ));
            if !c.resonances.is_empty() {
                series.push(
                    Series::line(
                        format!("{}, resonances", r.variant),
                        color,
                        c.resonances
                            .iter()
                            .map(|m| (m.frequency_hz, m.peak))
                            .collect(),
                    )
                    .with_stroke(Stroke::Marks),
                );
                found.push(format!(
                    "{}: {}",
                    r.variant,
                    c.resonances
                        .iter()
                        .map(|m| {
                            format!(
                                "{} Hz, damping ratio {}",
                                number(m.frequency_hz),
                                number(m.damping_ratio)
                            )
                        })
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
        }
        let axes = Axes {
            title: format!("{excitation}: {title}"),
            x_label: "frequency (Hz)".to_string(),
            y_label: "magnitude (-)".to_string(),
        };
        let resonances = if found.is_empty() {
            " No resonance falls to its half-power level inside the band.".to_string()
        } else {
            format!(" Resonances (half-power): {}.", found.join("; "))
        };
        add(
            doc,
            format!("{stem}-transmissibility-{file}.svg"),
            format!(
                "{title}, {excitation}: H1 of the {output} over the input (sensor 1 minus sensors \
                 3 and 4), Welch-averaged over each run (thin) and over all repeats (bold), from \
                 {} to {} Hz at {} Hz resolution.{resonances}",
                number(first.band_hz.0),
                number(first.band_hz.1),
                number(first.resolution_hz)
            ),
            plots::log_log_chart(&axes, &series),
        );
    }
}

fn road_input(report: &Report, excitation: &str, stem: &str, doc: &mut Document) {
    let inputs: Vec<_> = report
        .road_inputs
        .iter()
        .filter(|r| r.excitation == excitation)
        .collect();
    let Some(first) = inputs.first() else {
        return;
    };
    let mut series: Vec<Series> = inputs
        .iter()
        .map(|r| {
            Series::line(
                format!("{}, best run", r.variant),
                color_of(report, &r.variant),
                r.psd.clone(),
            )
        })
        .collect();
    let (lo, hi) = first.band;
    let grid: Vec<f64> = (0..=60)
        .map(|k| lo * (hi / lo).powf(k as f64 / 60.0))
        .collect();
    let mut caption_class = String::new();
    if let Some(class) = first.claimed {
        let (low, high) = class.bounds_m3();
        for (name, level, stroke) in [
            (format!("class {class} bounds"), low, Stroke::Dashed),
            (format!("class {class} bounds"), high, Stroke::Dashed),
            (
                format!("class {class} mean"),
                class.gd_n0_m3(),
                Stroke::Thin,
            ),
        ] {
            series.push(
                Series::line(
                    name,
                    REFERENCE,
                    grid.iter().map(|&n| (n, gd_m3(level, n))).collect(),
                )
                .with_stroke(stroke),
            );
        }
        caption_class = format!(
            " The grey lines are class {class}'s bounds, Gd(n0) = {} to {} x 1e-6 m³ (dashed), and \
             its mean {} x 1e-6 m³, at n0 = 0.1 cycles/m with ISO 8608's slope -2.",
            number(low * 1e6),
            number(high * 1e6),
            number(class.gd_n0_m3() * 1e6)
        );
    }
    let fitted: Vec<String> = inputs
        .iter()
        .map(|r| {
            let levels: Vec<f64> = r.fits.iter().map(|f| f.1 * 1e6).collect();
            let classes: std::collections::BTreeSet<String> = r
                .fits
                .iter()
                .map(|f| {
                    f.2.map_or("outside A-H".to_string(), |c: RoadClass| c.to_string())
                })
                .collect();
            let (min, max) = levels
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            format!(
                "{}: {} to {} x 1e-6 m³ over its {} repeats, class {}",
                r.variant,
                number(min),
                number(max),
                r.fits.len(),
                classes.into_iter().collect::<Vec<_>>().join(", ")
            )
        })
        .collect();
    let axes = Axes {
        title: format!("{excitation}: road input PSD against ISO 8608"),
        x_label: "spatial frequency n (cycles/m)".to_string(),
        y_label: "Gd(n) (m³)".to_string(),
    };
    add(
        doc,
        format!("{stem}-road-input-psd.svg"),
        format!(
            "Displacement PSD of the input the bench drove (sensor 1 minus sensors 3 and 4) as a \
             road profile at {} m/s, best run of each variant (Welch, segments of half the \
             window).{caption_class} Fitted Gd(n0) (ISO 8608 slope fixed): {}.",
            number(first.speed_mps),
            fitted.join("; ")
        ),
        plots::log_log_chart(&axes, &series),
    );
}

fn body_psd(report: &Report, excitation: &str, groups: &[&Group], stem: &str, doc: &mut Document) {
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
        psd_series.push(Series::line(
            format!("{} (run {})", g.variant, run.id.repeat),
            color_of(report, &g.variant),
            psd.frequencies_hz
                .iter()
                .zip(&psd.density)
                .filter(|&(&f, _)| f > 0.0 && f <= top_hz)
                .map(|(&f, &p)| (f, p))
                .collect(),
        ));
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

fn tracking(report: &Report, excitation: &str, groups: &[&Group], stem: &str, doc: &mut Document) {
    let mut series = Vec::new();
    let mut figures = Vec::new();
    for g in groups {
        let color = color_of(report, &g.variant);
        let mut rms = Vec::new();
        for &i in &g.runs {
            let run = &report.runs[i];
            let Some(t) = &run.tracking else { continue };
            let start = run.params.window.start_s;
            let points: Vec<(f64, f64)> = t
                .t_s
                .iter()
                .zip(&t.error_m)
                .map(|(&ts, &e)| (ts - start, e * 1e3))
                .collect();
            series.push(
                Series::line(
                    format!("{}, every repeat", g.variant),
                    color,
                    plots::min_max_decimate(&points, REPEAT_POINTS),
                )
                .with_stroke(Stroke::Thin),
            );
            rms.push(t.rms_m);
        }
        if !rms.is_empty() {
            let (min, max) = rms
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            figures.push(format!(
                "{}: RMS {} to {} mm over {} runs",
                g.variant,
                number(min * 1e3),
                number(max * 1e3),
                rms.len()
            ));
        }
    }
    if series.is_empty() {
        return;
    }
    let axes = Axes {
        title: format!("{excitation}: actuator tracking error, every repeat"),
        x_label: "time from the window start (s)".to_string(),
        y_label: "setpoint - measured (mm)".to_string(),
    };
    add(
        doc,
        format!("{stem}-tracking-error.svg"),
        format!(
            "The actuator's tracking error, {excitation}: the last position setpoint sent minus \
             the position the servo controller reported, at each status report over the window, \
             every run ({}). Per run in the per-repeat tables.",
            figures.join("; ")
        ),
        plots::line_chart(&axes, &series),
    );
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
