//! SVG plots with `plotters` (SVG backend only: its text is SVG `<text>`, so no font file or
//! fontconfig is needed): line charts on linear or log-log axes and per-repeat scatter charts.
//! Pure functions from series to SVG text; the caller decides where it goes.
//!
//! Long series are thinned for drawing by [`min_max_decimate`], which keeps each bucket's extremes,
//! so peaks stay visible and the file stays small.

use std::ops::Range;

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

/// Pixel size of every plot.
pub const SIZE: (u32, u32) = (880, 340);

/// Colours by variant index: the baseline first (blue), then red, green, orange, purple, ...
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// The colour of the variant at `index` in report order (the palette repeats after six).
pub fn color(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// A plot that could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("plot `{title}`: {reason}")]
pub struct PlotError {
    /// The plot's title.
    pub title: String,
    /// Why it could not be drawn (plotters' message).
    pub reason: String,
}

/// Titles of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// The chart's title.
    pub title: String,
    /// The x axis' label, with its unit.
    pub x_label: String,
    /// The y axis' label, with its unit.
    pub y_label: String,
}

/// One named series of points, drawn in a variant's colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's label (a variant, or a variant's best run).
    pub label: String,
    /// Colour index, see [`color`].
    pub color: usize,
    /// The points, `(x, y)` in the axes' units.
    pub points: Vec<(f64, f64)>,
    /// For a scatter: the mean, drawn as a horizontal line across the chart.
    pub mean: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Style {
    Lines,
    Marks,
}

/// Lines on linear axes.
pub fn line_chart(axes: &Axes, series: &[Series]) -> Result<String, PlotError> {
    let (x, y) = bounds(series, false).ok_or_else(|| no_data(axes))?;
    draw(axes, x, y, series, Style::Lines, false)
}

/// Lines on log-log axes; points with a non-positive coordinate are left out.
pub fn log_log_chart(axes: &Axes, series: &[Series]) -> Result<String, PlotError> {
    let positive: Vec<Series> = series
        .iter()
        .map(|s| Series {
            points: s
                .points
                .iter()
                .copied()
                .filter(|&(x, y)| x > 0.0 && y > 0.0)
                .collect(),
            ..s.clone()
        })
        .collect();
    let (x, y) = bounds(&positive, true).ok_or_else(|| no_data(axes))?;
    draw(
        axes,
        x.log_scale(),
        y.log_scale(),
        &positive,
        Style::Lines,
        true,
    )
}

/// Marks (one per point) on linear axes, each set with its mean line.
pub fn scatter_chart(axes: &Axes, series: &[Series]) -> Result<String, PlotError> {
    let (x, y) = bounds(series, false).ok_or_else(|| no_data(axes))?;
    // Room for the marks at the ends.
    let x = (x.start - 0.5)..(x.end + 0.5);
    draw(axes, x, y, series, Style::Marks, false)
}

fn no_data(axes: &Axes) -> PlotError {
    PlotError {
        title: axes.title.clone(),
        reason: "no finite points to draw".to_string(),
    }
}

/// The ranges that hold every finite point (and mean), padded by 5 % (linear) or to whole
/// factors (log).
fn bounds(series: &[Series], log: bool) -> Option<(Range<f64>, Range<f64>)> {
    let points = series.iter().flat_map(|s| {
        s.points
            .iter()
            .copied()
            .chain(s.mean.map(|m| (f64::NAN, m)))
    });
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in points {
        if x.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
        }
        if y.is_finite() {
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return None;
    }
    let pad = |lo: f64, hi: f64| -> Range<f64> {
        if log {
            return (lo / 1.2)..(hi * 1.2);
        }
        let span = hi - lo;
        let margin = if span > 0.0 {
            0.05 * span
        } else {
            0.05 * lo.abs().max(1e-12)
        };
        (lo - margin)..(hi + margin)
    };
    // A log x axis spans the data exactly (the PSD's frequency range); a single x gets room.
    let x = if log && x1 > x0 {
        x0..x1
    } else if x1 > x0 || log {
        pad(x0, x1)
    } else {
        (x0 - 1.0)..(x1 + 1.0)
    };
    Some((x, pad(y0, y1)))
}

/// Tick labels: up to 4 significant digits, no trailing zeros. On a linear axis spanning `span`,
/// a tick within round-off of zero (1e-9 of the span) is `0`.
fn tick(v: &f64, linear_span: Option<f64>) -> String {
    if *v == 0.0 || linear_span.is_some_and(|span| v.abs() < 1e-9 * span) {
        return "0".to_string();
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-3..=5).contains(&magnitude) {
        return format!("{v:.1e}");
    }
    let decimals = (3 - magnitude).max(0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

fn draw<X, Y>(
    axes: &Axes,
    x: X,
    y: Y,
    series: &[Series],
    style: Style,
    log: bool,
) -> Result<String, PlotError>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let fail = |e: &dyn std::fmt::Display| PlotError {
        title: axes.title.clone(),
        reason: e.to_string(),
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&axes.title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(74)
            .build_cartesian_2d(x, y)
            .map_err(|e| fail(&e))?;
        let (x_range, y_range) = (chart.x_range(), chart.y_range());
        let span = |r: &Range<f64>| (!log).then_some(r.end - r.start);
        let (x_span, y_span) = (span(&x_range), span(&y_range));
        // A scatter's x is the repeat: whole numbers only.
        let x_tick = |v: &f64| match style {
            Style::Marks if v.fract() != 0.0 => String::new(),
            _ => tick(v, x_span),
        };
        let y_tick = |v: &f64| tick(v, y_span);
        chart
            .configure_mesh()
            .x_desc(axes.x_label.as_str())
            .y_desc(axes.y_label.as_str())
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(|e| fail(&e))?;
        for s in series {
            let c = color(s.color);
            let finite = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite());
            let legend_color = c;
            match style {
                Style::Lines => chart
                    .draw_series(LineSeries::new(finite, c.stroke_width(1)))
                    .map_err(|e| fail(&e))?,
                Style::Marks => chart
                    .draw_series(finite.map(|p| Circle::new(p, 4, c.filled())))
                    .map_err(|e| fail(&e))?,
            }
            .label(s.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], legend_color.stroke_width(3))
            });
            if let Some(mean) = s.mean.filter(|m| m.is_finite()) {
                chart
                    .draw_series(LineSeries::new(
                        [(x_range.start, mean), (x_range.end, mean)],
                        c.mix(0.6).stroke_width(1),
                    ))
                    .map_err(|e| fail(&e))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 12))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}

/// At most about `max_points` points: the series cut into `max_points / 2` buckets, each kept as
/// its lowest and highest point in time order. Series already short enough are returned as they
/// are.
pub fn min_max_decimate(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    let buckets = (max_points / 2).max(1);
    if points.len() <= max_points {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let chunk = &points[b * points.len() / buckets..(b + 1) * points.len() / buckets];
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (first, second) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[first]);
        if second != first {
            out.push(chunk[second]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> Axes {
        Axes {
            title: "Body acceleration".into(),
            x_label: "t (s)".into(),
            y_label: "a (m/s²)".into(),
        }
    }

    #[test]
    fn a_line_chart_is_svg_with_its_titles_and_legend() {
        let points: Vec<(f64, f64)> = (0..500)
            .map(|i| (i as f64 * 0.01, (i as f64).sin()))
            .collect();
        let svg = line_chart(
            &axes(),
            &[Series {
                label: "original".into(),
                color: 0,
                points,
                mean: None,
            }],
        )
        .unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..60]);
        for text in ["Body acceleration", "t (s)", "a (m/s²)", "original"] {
            assert!(svg.contains(text), "{text} missing");
        }
        assert!(svg.contains("<polyline"));
    }

    #[test]
    fn log_charts_drop_non_positive_points_and_empty_charts_are_errors() {
        let s = Series {
            label: "x".into(),
            color: 1,
            points: vec![(0.0, 1.0), (1.0, 1e-3), (10.0, 1e-5), (20.0, 0.0)],
            mean: None,
        };
        assert!(log_log_chart(&axes(), std::slice::from_ref(&s)).is_ok());
        let empty = Series {
            points: vec![(0.0, 0.0)],
            ..s
        };
        assert_eq!(
            log_log_chart(&axes(), &[empty]).unwrap_err().reason,
            "no finite points to draw"
        );
    }

    #[test]
    fn decimation_keeps_the_extremes_of_each_bucket() {
        let points: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, if i == 4321 { 9.0 } else { (i % 7) as f64 }))
            .collect();
        let thin = min_max_decimate(&points, 1000);
        assert!(thin.len() <= 1000);
        assert!(thin.contains(&(4321.0, 9.0)));
        assert!(thin.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(min_max_decimate(&points[..10], 1000).len(), 10);
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(&0.5, None), "0.5");
        assert_eq!(tick(&0.0125, None), "0.0125");
        assert_eq!(tick(&4200.0, None), "4200");
        assert_eq!(tick(&1e-6, None), "1.0e-6");
        // Round-off next to zero on a linear axis, but not on a log axis.
        assert_eq!(tick(&3.5e-18, Some(0.05)), "0");
        assert_eq!(tick(&1e-15, None), "1.0e-15");
    }
}
