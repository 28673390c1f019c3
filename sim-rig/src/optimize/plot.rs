//! `front.svg`: the final front of `sim-rig optimize` as its three pairwise projections (body
//! acceleration against suspension deflection, body acceleration against tire deflection,
//! suspension against tire deflection), the feasible points in blue, the original design as a
//! black square and the chosen (rounded) design as a red cross.

use plotters::prelude::*;
use rig_optim::Solution;

/// One axis: the objective's index, its label, and the factor from SI to the plotted unit.
const AXES: [(usize, &str, f64); 3] = [
    (0, "RMS body acceleration, m/s^2", 1.0),
    (1, "RMS suspension deflection, mm", 1e3),
    (2, "RMS tire deflection, mm", 1e3),
];

fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(hi.abs() * 1e-3).max(1e-12);
    (lo - pad)..(hi + pad)
}

/// The SVG text; `original` and `chosen` are objective vectors (SI units).
pub fn front_svg(
    front: &[Solution],
    original: [f64; 3],
    chosen: Option<[f64; 3]>,
) -> Result<String, String> {
    let mut svg = String::new();
    let feasible: Vec<&[f64]> = front
        .iter()
        .filter(|s| s.evaluation.is_feasible())
        .map(|s| s.objectives())
        .collect();
    {
        let root = SVGBackend::with_string(&mut svg, (1320, 440)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let panels = root.split_evenly((1, 3));
        for (panel, (a, b)) in panels.iter().zip([(0, 1), (0, 2), (1, 2)]) {
            let (ia, label_a, fa) = AXES[a];
            let (ib, label_b, fb) = AXES[b];
            let points = || {
                feasible
                    .iter()
                    .map(move |o| (o[ia] * fa, o[ib] * fb))
                    .chain(std::iter::once((original[ia] * fa, original[ib] * fb)))
                    .chain(chosen.map(|c| (c[ia] * fa, c[ib] * fb)))
            };
            let x = range(points().map(|p| p.0));
            let y = range(points().map(|p| p.1));
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x, y)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(label_a)
                .y_desc(label_b)
                .draw()
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(
                    feasible
                        .iter()
                        .map(|o| Circle::new((o[ia] * fa, o[ib] * fb), 3, BLUE.filled())),
                )
                .map_err(|e| e.to_string())?;
            let (ox, oy) = (original[ia] * fa, original[ib] * fb);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((ox, oy)) + Rectangle::new([(-5, -5), (5, 5)], BLACK.filled()),
                ))
                .map_err(|e| e.to_string())?;
            if let Some(c) = chosen {
                chart
                    .draw_series(std::iter::once(Cross::new(
                        (c[ia] * fa, c[ib] * fb),
                        7,
                        RED.stroke_width(3),
                    )))
                    .map_err(|e| e.to_string())?;
            }
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}
