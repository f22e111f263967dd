//! The map read along one axis: each cell's difference against the length of its *minority*
//! segments, `m = 2ℓ·min(p, 1 − p)` — the mean stay in the rarer medium, what a detector has to
//! catch before it pays. Cells of different `(p, ℓ)` with the same `m` fall on one vertical.

use std::path::Path;

use plotters::prelude::*;

use super::{BreakevenRow, verdict_colour};
use crate::ExperimentError;
use crate::jobs::AgentKind;
use crate::plot::svg;

/// The mean length of a cell's minority segments, `2ℓ·min(p, 1 − p)` (steps).
///
/// ```
/// use experiments::studies::breakeven::minority_segment;
/// assert_eq!(minority_segment(0.5, 10), 10.0);
/// approx::assert_relative_eq!(minority_segment(0.1, 1000), 200.0);
/// // The rarer medium's stay: a share and its complement give the same (to rounding).
/// approx::assert_relative_eq!(minority_segment(0.9, 1000), minority_segment(0.1, 1000), max_relative = 1e-12);
/// ```
pub fn minority_segment(share: f64, segment_steps: u64) -> f64 {
    2.0 * segment_steps as f64 * share.min(1.0 - share)
}

/// `study-minority.svg`: one column per other kind, a row for displacement and one for
/// efficiency; each cell a point at its minority segment length (log scale) and mean
/// difference, with its 95 % interval, coloured by its verdict.
pub(super) fn draw(rows: &[BreakevenRow], path: &Path) -> Result<(), ExperimentError> {
    let against = super::kinds_against(rows);
    let m: Vec<f64> = rows.iter().map(|r| minority_segment(r.share, r.segment_steps)).collect();
    let (lo, hi) = m.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let (x0, x1) = ((lo.max(1e-3) / 1.5).log10(), (hi.max(1.0) * 1.5).log10());
    let (w, h) = (60 + 250 * against.len() as u32, 600);
    svg(path, (w, h), |root| {
        let (top, body) = root.split_vertically(60);
        top.draw(&Text::new(
            "The map against the minority segment length 2ℓ·min(p, 1 − p): each cell's mean difference and 95 % interval",
            (20, 14),
            ("sans-serif", 16).into_font(),
        ))?;
        top.draw(&Text::new(
            "blue: the detecting kind ahead · grey: tie · red: behind (the map's verdicts); x on a log scale",
            (20, 38),
            ("sans-serif", 13).into_font().color(&RGBColor(80, 80, 80)),
        ))?;
        let panels = body.split_evenly((2, against.len()));
        for (i, panel) in panels.iter().enumerate() {
            let (measure, k) = (i / against.len(), i % against.len());
            let name = against[k];
            let mine: Vec<(&BreakevenRow, f64)> =
                rows.iter().zip(&m).filter(|(r, _)| r.against == name).map(|(r, &x)| (r, x)).collect();
            let diff = |r: &BreakevenRow| if measure == 0 { r.displacement } else { r.efficiency };
            let ys = mine.iter().flat_map(|(r, _)| {
                let d = diff(r);
                let (a, b) = d.ci95.unwrap_or((d.mean, d.mean));
                [a, b, 0.0]
            });
            let (y0, y1) = crate::plot::bounds(ys);
            let words = AgentKind::from_name(name).map_or(name.to_string(), |k| k.legend());
            let what = if measure == 0 { "displacement" } else { "efficiency" };
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("vs {words}: {what}"), ("sans-serif", 13))
                .margin(6)
                .x_label_area_size(34)
                .y_label_area_size(44)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_labels(5)
                .x_label_formatter(&|x| format!("{:.0}", 10f64.powf(*x)))
                .y_label_formatter(&|y| crate::plot::tick(y))
                .x_desc("minority segment (steps)")
                .draw()?;
            chart.draw_series(std::iter::once(PathElement::new(vec![(x0, 0.0), (x1, 0.0)], BLACK.stroke_width(1))))?;
            for (r, x) in mine {
                let d = diff(r);
                let (c, x) = (verdict_colour(d.verdict), x.log10());
                if let Some((a, b)) = d.ci95 {
                    chart.draw_series(std::iter::once(PathElement::new(vec![(x, a), (x, b)], c.stroke_width(2))))?;
                }
                chart.draw_series(std::iter::once(Circle::new((x, d.mean), 3, c.mix(1.0).filled())))?;
                chart.draw_series(std::iter::once(Circle::new((x, d.mean), 3, BLACK.stroke_width(1))))?;
            }
        }
        Ok(())
    })
}
