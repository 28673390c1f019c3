//! SVG plots with `plotters` (SVG backend only: its text is SVG `<text>`, so no font file or
//! fontconfig is needed): line charts on linear or log-log axes and per-run scatter charts with
//! a mean line and its confidence band. Pure functions from series to SVG text; the caller
//! decides where it goes.
//!
//! The legend is drawn in its own column to the right of the plotting area, never over the data;
//! series that share a label (every repeat of a variant) share one entry. Tick labels of one axis
//! are all fixed or all scientific notation, chosen from the axis' range.
//!
//! Long series are thinned for drawing by [`min_max_decimate`], which keeps each bucket's extremes,
//! so peaks stay visible and the file stays small.

use std::ops::Range;

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;

/// Pixel size of every plot, legend column included.
pub const SIZE: (u32, u32) = (960, 360);

/// Width of the legend column, px.
const LEGEND_WIDTH: u32 = 190;

/// Colours by variant index: the baseline first (blue), then red, green, orange, purple, ...
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Grey, for reference lines (a standard's bounds).
pub const REFERENCE: usize = usize::MAX;

/// The colour of the variant at `index` in report order (the palette repeats after six);
/// [`REFERENCE`] is grey.
pub fn color(index: usize) -> RGBColor {
    if index == REFERENCE {
        return RGBColor(110, 110, 110);
    }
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

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stroke {
    /// A line, 1.5 px.
    Solid,
    /// A thin, translucent line: one of many overlaid repeats.
    Thin,
    /// A dashed line: a reference (a standard's bound).
    Dashed,
    /// One filled circle per point (a scatter).
    Marks,
}

/// One named series of points, drawn in a variant's colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's label; series with the same label and colour share one legend entry.
    pub label: String,
    /// Colour index, see [`color`].
    pub color: usize,
    /// The points, `(x, y)` in the axes' units.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub stroke: Stroke,
    /// For a scatter: the mean, drawn as a horizontal line across the chart.
    pub mean: Option<f64>,
    /// For a scatter: the mean's confidence interval, shaded across the chart.
    pub band: Option<(f64, f64)>,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, color: usize, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            color,
            points,
            stroke: Stroke::Solid,
            mean: None,
            band: None,
        }
    }

    /// The same series drawn with `stroke`.
    pub fn with_stroke(mut self, stroke: Stroke) -> Self {
        self.stroke = stroke;
        self
    }
}

/// Lines (and marks) on linear axes.
pub fn line_chart(axes: &Axes, series: &[Series]) -> Result<String, PlotError> {
    let (x, y) = bounds(series, false).ok_or_else(|| no_data(axes))?;
    draw(axes, x, y, series, false)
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
    draw(axes, x.log_scale(), y.log_scale(), &positive, true)
}

/// Marks (one per point) on linear axes, each set with its mean line and band; the x values are
/// whole numbers (the run order).
pub fn scatter_chart(axes: &Axes, series: &[Series]) -> Result<String, PlotError> {
    let marks: Vec<Series> = series
        .iter()
        .map(|s| s.clone().with_stroke(Stroke::Marks))
        .collect();
    let (x, y) = bounds(&marks, false).ok_or_else(|| no_data(axes))?;
    // Room for the marks at the ends.
    let x = (x.start - 0.5)..(x.end + 0.5);
    draw(axes, x, y, &marks, false)
}

fn no_data(axes: &Axes) -> PlotError {
    PlotError {
        title: axes.title.clone(),
        reason: "no finite points to draw".to_string(),
    }
}

/// The ranges that hold every finite point (and mean and band), padded by 5 % (linear) or to
/// whole factors (log).
fn bounds(series: &[Series], log: bool) -> Option<(Range<f64>, Range<f64>)> {
    let points = series.iter().flat_map(|s| {
        s.points
            .iter()
            .copied()
            .chain(s.mean.map(|m| (f64::NAN, m)))
            .chain(
                s.band
                    .into_iter()
                    .flat_map(|(a, b)| [(f64::NAN, a), (f64::NAN, b)]),
            )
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
    // A log x axis spans the data exactly (a spectrum's frequency range); a single x gets room.
    let x = if log && x1 > x0 {
        x0..x1
    } else if x1 > x0 || log {
        pad(x0, x1)
    } else {
        (x0 - 1.0)..(x1 + 1.0)
    };
    Some((x, pad(y0, y1)))
}

/// Whether an axis over `range` labels its ticks in scientific notation: when its largest
/// magnitude is 1e5 or more, or (for a log axis) its smallest is below 1e-3, or (linear) its
/// largest is below 1e-3. One choice for every tick of the axis.
fn scientific_axis(range: &Range<f64>, log: bool) -> bool {
    let largest = range.start.abs().max(range.end.abs());
    let smallest = if log {
        range.start.abs().min(range.end.abs())
    } else {
        largest
    };
    largest >= 1e5 || smallest < 1e-3
}

/// A tick label: up to 4 significant digits, no trailing zeros, in the axis' notation. On a
/// linear axis spanning `span`, a tick within round-off of zero (1e-9 of the span) is `0`.
fn tick(v: &f64, linear_span: Option<f64>, scientific: bool) -> String {
    if *v == 0.0 || linear_span.is_some_and(|span| v.abs() < 1e-9 * span) {
        return "0".to_string();
    }
    if scientific {
        let text = format!("{v:.2e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    let decimals = (3 - magnitude).max(0) as usize;
    let text = format!("{v:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

fn draw<X, Y>(axes: &Axes, x: X, y: Y, series: &[Series], log: bool) -> Result<String, PlotError>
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
    let marks = series.iter().any(|s| s.stroke == Stroke::Marks);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(&e))?;
        let (plot_area, legend_area) = root.split_horizontally(SIZE.0 - LEGEND_WIDTH);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(&axes.title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(74)
            .build_cartesian_2d(x, y)
            .map_err(|e| fail(&e))?;
        let (x_range, y_range) = (chart.x_range(), chart.y_range());
        let span = |r: &Range<f64>| (!log).then_some(r.end - r.start);
        let (x_span, y_span) = (span(&x_range), span(&y_range));
        let (x_sci, y_sci) = (
            scientific_axis(&x_range, log),
            scientific_axis(&y_range, log),
        );
        // A scatter's x is the run order: whole numbers only.
        let x_tick = |v: &f64| {
            if marks && v.fract() != 0.0 {
                String::new()
            } else {
                tick(v, x_span, x_sci)
            }
        };
        let y_tick = |v: &f64| tick(v, y_span, y_sci);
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
        // Bands first, so that every mark and line is drawn over them.
        for s in series {
            if let Some((lo, hi)) = s.band.filter(|(a, b)| a.is_finite() && b.is_finite()) {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x_range.start, lo), (x_range.end, hi)],
                        color(s.color).mix(0.15).filled(),
                    )))
                    .map_err(|e| fail(&e))?;
            }
        }
        for s in series {
            let c = color(s.color);
            let finite: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            match s.stroke {
                Stroke::Solid => chart
                    .draw_series(LineSeries::new(finite, c.stroke_width(2)))
                    .map(|_| ()),
                Stroke::Thin => chart
                    .draw_series(LineSeries::new(finite, c.mix(0.45).stroke_width(1)))
                    .map(|_| ()),
                Stroke::Dashed => chart
                    .draw_series(DashedLineSeries::new(finite, 6, 4, c.stroke_width(1)))
                    .map(|_| ()),
                Stroke::Marks => chart
                    .draw_series(finite.into_iter().map(|p| Circle::new(p, 4, c.filled())))
                    .map(|_| ()),
            }
            .map_err(|e| fail(&e))?;
            if let Some(mean) = s.mean.filter(|m| m.is_finite()) {
                chart
                    .draw_series(LineSeries::new(
                        [(x_range.start, mean), (x_range.end, mean)],
                        c.mix(0.8).stroke_width(1),
                    ))
                    .map_err(|e| fail(&e))?;
            }
        }
        draw_legend(&legend_area, series).map_err(|e| fail(&e))?;
        root.present().map_err(|e| fail(&e))?;
    }
    Ok(svg)
}

/// The legend, in its own column: one entry per distinct (label, colour, stroke), in order.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    series: &[Series],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut entries: Vec<(&str, usize, Stroke, bool)> = Vec::new();
    for s in series {
        let banded = s.band.is_some() || s.mean.is_some();
        if !entries
            .iter()
            .any(|(l, c, k, _)| *l == s.label && *c == s.color && *k == s.stroke)
        {
            entries.push((&s.label, s.color, s.stroke, banded));
        }
    }
    let font = ("sans-serif", 12).into_font();
    let (x0, mut y) = (8, 44);
    for (label, index, stroke, banded) in entries {
        let c = color(index);
        match stroke {
            Stroke::Marks => area.draw(&Circle::new((x0 + 9, y), 4, c.filled()))?,
            Stroke::Dashed => {
                area.draw(&PathElement::new(
                    vec![(x0, y), (x0 + 7, y)],
                    c.stroke_width(1),
                ))?;
                area.draw(&PathElement::new(
                    vec![(x0 + 11, y), (x0 + 18, y)],
                    c.stroke_width(1),
                ))?
            }
            Stroke::Thin => area.draw(&PathElement::new(
                vec![(x0, y), (x0 + 18, y)],
                c.mix(0.45).stroke_width(2),
            ))?,
            Stroke::Solid => area.draw(&PathElement::new(
                vec![(x0, y), (x0 + 18, y)],
                c.stroke_width(2),
            ))?,
        }
        // Keep the text inside the column: long labels are cut with an ellipsis.
        let mut text: String = label.chars().take(26).collect();
        if label.chars().count() > 26 {
            text.push('…');
        }
        area.draw(&Text::new(text, (x0 + 24, y - 7), font.clone()))?;
        y += 18;
        if banded {
            area.draw(&Rectangle::new(
                [(x0, y - 5), (x0 + 18, y + 5)],
                c.mix(0.15).filled(),
            ))?;
            area.draw(&PathElement::new(
                vec![(x0, y), (x0 + 18, y)],
                c.mix(0.8).stroke_width(1),
            ))?;
            area.draw(&Text::new("mean, 95 % CI", (x0 + 24, y - 7), font.clone()))?;
            y += 18;
        }
    }
    Ok(())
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

    /// The x coordinates of the chart's polylines, and of the legend's text.
    fn xs_of(svg: &str, element: &str, attribute: &str) -> Vec<f64> {
        svg.match_indices(&format!("<{element}"))
            .filter_map(|(i, _)| {
                let tail = &svg[i..];
                let start = tail.find(&format!("{attribute}=\""))? + attribute.len() + 2;
                let value: String = tail[start..]
                    .chars()
                    .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == '-')
                    .collect();
                value.parse().ok()
            })
            .collect()
    }

    #[test]
    fn a_line_chart_is_svg_with_its_titles_and_its_legend_beside_the_data() {
        let points: Vec<(f64, f64)> = (0..500)
            .map(|i| (i as f64 * 0.01, (i as f64).sin()))
            .collect();
        let svg = line_chart(
            &axes(),
            &[
                Series::line("original", 0, points.clone()),
                Series::line("original", 0, points.clone()).with_stroke(Stroke::Thin),
                Series::line("optimized", 1, points).with_stroke(Stroke::Thin),
            ],
        )
        .unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..60]);
        for text in [
            "Body acceleration",
            "t (s)",
            "a (m/s²)",
            "original",
            "optimized",
        ] {
            assert!(svg.contains(text), "{text} missing");
        }
        assert!(svg.contains("<polyline"));
        // One legend entry per label and stroke: "optimized" once, "original" twice (solid, thin).
        assert_eq!(svg.matches(">\noptimized\n<").count(), 1);
        assert_eq!(svg.matches(">\noriginal\n<").count(), 2);
        // Each polyline is the data's (all left of the legend column) or a legend sample (all
        // right of it); every legend text is right of it.
        let column = (SIZE.0 - LEGEND_WIDTH) as f64;
        let polylines: Vec<Vec<f64>> = svg
            .match_indices("<polyline")
            .map(|(i, _)| {
                let tail = &svg[i..];
                let start = tail.find("points=\"").unwrap() + 8;
                let end = start + tail[start..].find('"').unwrap();
                tail[start..end]
                    .split_whitespace()
                    .filter_map(|p| p.split(',').next()?.parse::<f64>().ok())
                    .collect()
            })
            .collect();
        let legend_lines = polylines
            .iter()
            .filter(|xs| xs.iter().all(|&x| x >= column))
            .count();
        let data_lines = polylines
            .iter()
            .filter(|xs| xs.iter().all(|&x| x < column))
            .count();
        assert_eq!(
            legend_lines + data_lines,
            polylines.len(),
            "a line crosses into the legend"
        );
        assert_eq!(legend_lines, 3);
        // The three series and the mesh's grid lines.
        assert!(data_lines > 3);
        let legend_texts = xs_of(&svg, "text", "x")
            .into_iter()
            .filter(|&x| x >= column)
            .count();
        assert_eq!(legend_texts, 3, "legend entries");
    }

    #[test]
    fn log_charts_drop_non_positive_points_and_empty_charts_are_errors() {
        let s = Series::line(
            "x",
            1,
            vec![(0.0, 1.0), (1.0, 1e-3), (10.0, 1e-5), (20.0, 0.0)],
        );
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
    fn a_scatter_has_its_band_and_mean() {
        let s = Series {
            mean: Some(1.0),
            band: Some((0.9, 1.1)),
            ..Series::line("a", 0, vec![(1.0, 0.95), (2.0, 1.05), (3.0, 1.0)])
        };
        let svg = scatter_chart(&axes(), &[s]).unwrap();
        assert_eq!(
            svg.matches("<circle").count(),
            3 + 1,
            "three marks and the legend's"
        );
        assert!(svg.contains("mean, 95 % CI"));
        assert!(svg.contains("opacity=\"0.15\""), "the shaded band");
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
    fn ticks_are_short_and_one_notation_per_axis() {
        assert_eq!(tick(&0.5, None, false), "0.5");
        assert_eq!(tick(&0.0125, None, false), "0.0125");
        assert_eq!(tick(&4200.0, None, false), "4200");
        assert_eq!(tick(&1e-6, None, true), "1e-6");
        assert_eq!(tick(&2.5e-5, None, true), "2.5e-5");
        assert_eq!(tick(&0.01, None, true), "1e-2");
        // Round-off next to zero on a linear axis, but not on a log axis.
        assert_eq!(tick(&3.5e-18, Some(0.05), false), "0");
        assert_eq!(tick(&1e-15, None, true), "1e-15");
        // A log axis from 1e-6 to 1e-1: every tick scientific; 0.1 to 10: every tick fixed.
        assert!(scientific_axis(&(1e-6..1e-1), true));
        assert!(!scientific_axis(&(0.1..10.0), true));
        assert!(!scientific_axis(&(-0.05..0.05), false));
        assert!(scientific_axis(&(0.0..2e5), false));
    }
}
