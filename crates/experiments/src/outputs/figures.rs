//! The figures of a reproduction, drawn from an output folder's CSV files only (so that
//! `cargo xtask figures` can redraw them without training).
//!
//! * `fig3a.svg` — training episode reward (stochastic policy) against episode: per kind, the
//!   mean over seeds of a moving average over `switch_every_episodes / 5` episodes, with the
//!   range over seeds shaded;
//! * `fig3b.svg`, `fig3c.svg`, … — arm lengths of the first detecting agent's deterministic gait
//!   in each training medium (the paper: the fluid and friction);
//! * `<test>.svg` (`fig4a`, `fig4b`, `fig5`, …) — centroid displacement in the test schedules,
//!   mean over seeds (range shaded), the periods of every medium but the first shaded (the
//!   paper: friction in grey), the first detecting agent's detections marked;
//!
//! The study's figure is the study's own ([`crate::studies::StudyOutcome::draw`]).

use std::path::Path;

use plotters::prelude::*;

use super::csv::{EpisodeRow, GaitRow, TraceRow, gait_file};
use crate::ExperimentError;
use crate::config::Experiment;
use crate::plot::{Band, bounds, by_kind, draw_bands, draw_legend, mean_band, moving_average, read_csv, svg};

/// Colours of the specialists, in training-medium order (the paper's green fluid and red friction
/// specialists first).
const SPECIALIST_COLOURS: [RGBColor; 6] = [
    RGBColor(40, 150, 60),
    RGBColor(210, 50, 40),
    RGBColor(230, 140, 20),
    RGBColor(130, 60, 170),
    RGBColor(140, 90, 40),
    RGBColor(20, 150, 150),
];

/// Shades of the media in a trace, by medium index (the first medium unshaded; the paper's
/// friction grey).
const MEDIUM_SHADES: [(RGBColor, &str); 5] = [
    (RGBColor(200, 200, 200), "grey"),
    (RGBColor(150, 190, 240), "blue"),
    (RGBColor(240, 200, 140), "orange"),
    (RGBColor(190, 150, 220), "violet"),
    (RGBColor(160, 220, 170), "green"),
];

/// `(kind, legend, colour)` of every agent kind of `exp`.
fn kinds(exp: &Experiment) -> Vec<(String, String, RGBColor)> {
    let mut out = vec![("cd".to_string(), "context detection".to_string(), RGBColor(31, 90, 200))];
    for (p, &m) in exp.training_media().iter().enumerate() {
        let name = &exp.media()[m].name;
        out.push((
            format!("{name}_specialist"),
            format!("{name} only"),
            SPECIALIST_COLOURS[p % SPECIALIST_COLOURS.len()],
        ));
    }
    out
}

fn draw_fig3a(dir: &Path, window: usize, kinds: &[(String, String, RGBColor)]) -> Result<(), ExperimentError> {
    let rows: Vec<EpisodeRow> = read_csv(&dir.join("fig3a.csv"))?;
    let series = by_kind(&rows, |r| (r.kind.as_str(), r.seed), |r| r.reward);
    let bands: Vec<(usize, Band)> = kinds
        .iter()
        .enumerate()
        .filter_map(|(i, (k, _, _))| {
            series
                .get(k.as_str())
                .map(|s| (i, mean_band(&s.iter().map(|v| moving_average(v, window)).collect::<Vec<_>>())))
        })
        .collect();
    let n = bands.iter().map(|b| b.1.len()).max().unwrap_or(1);
    let (lo, hi) = bounds(bands.iter().flat_map(|b| b.1.iter().flat_map(|p| [p.1, p.2])));
    let path = dir.join("fig3a.svg");
    svg(&path, (900, 520), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption("Fig 3a: training episode reward", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n as f64, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("training episode")
            .y_desc(format!("episode reward (moving mean of {window})"))
            .light_line_style(WHITE)
            .draw()
            .map_err(|e| e.to_string())?;
        draw_bands(&mut chart, &bands, 1, kinds)?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}

/// Colours of the arm lengths in a gait figure.
const ARM_COLOURS: [RGBColor; 4] =
    [RGBColor(31, 90, 200), RGBColor(230, 140, 20), RGBColor(40, 150, 60), RGBColor(130, 60, 170)];

fn draw_gait(dir: &Path, file: &str, title: &str) -> Result<(), ExperimentError> {
    let rows: Vec<GaitRow> = GaitRow::read(&dir.join(format!("{file}.csv")))?;
    let first_seed = rows.iter().filter(|r| r.kind == "cd").map(|r| r.seed).min();
    let rows: Vec<&GaitRow> = rows.iter().filter(|r| r.kind == "cd" && Some(r.seed) == first_seed).collect();
    let n = rows.iter().map(|r| r.step).max().unwrap_or(1) as f64;
    let (lo, hi) = bounds(rows.iter().flat_map(|r| r.arms.iter().copied()));
    let k = rows.first().map_or(0, |r| r.arms.len());
    let path = dir.join(format!("{file}.svg"));
    svg(&path, (900, 400), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n, lo.min(0.6)..hi.max(1.0))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("action step")
            .y_desc("arm length")
            .light_line_style(WHITE)
            .draw()
            .map_err(|e| e.to_string())?;
        for pick in 0..k {
            let (name, color) = (format!("L{}", pick + 1), ARM_COLOURS[pick % ARM_COLOURS.len()]);
            chart
                .draw_series(LineSeries::new(rows.iter().map(|r| (r.step as f64, r.arms[pick])), color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)
    })
}

fn draw_trace(
    dir: &Path,
    file: &str,
    title: &str,
    exp: &Experiment,
    kinds: &[(String, String, RGBColor)],
) -> Result<(), ExperimentError> {
    let rows: Vec<TraceRow> = read_csv(&dir.join(format!("{file}.csv")))?;
    let series = by_kind(&rows, |r| (r.kind.as_str(), r.seed), |r| r.displacement);
    let first_seed = rows.iter().filter(|r| r.kind == "cd").map(|r| r.seed).min();
    let first: Vec<&TraceRow> = rows.iter().filter(|r| r.kind == "cd" && Some(r.seed) == first_seed).collect();
    let bands: Vec<(usize, Band)> = kinds
        .iter()
        .enumerate()
        .filter_map(|(i, (k, _, _))| series.get(k.as_str()).map(|s| (i, mean_band(s))))
        .collect();
    let n = bands.iter().map(|b| b.1.len()).max().unwrap_or(1) as f64;
    let (lo, hi) = bounds(bands.iter().flat_map(|b| b.1.iter().flat_map(|p| [p.1, p.2])));
    // The periods of every medium but the first as [start, end) step ranges, with its shade.
    let shade = |m: &str| exp.medium_index(m).filter(|&i| i > 0).map(|i| MEDIUM_SHADES[(i - 1) % MEDIUM_SHADES.len()]);
    let mut grey = vec![];
    let mut start: Option<(usize, &str)> = None;
    for r in &first {
        if start.is_some_and(|(_, m)| m != r.medium) {
            let (s, m) = start.take().expect("checked");
            grey.push((s, r.step, shade(m)));
        }
        if start.is_none() && shade(&r.medium).is_some() {
            start = Some((r.step, r.medium.as_str()));
        }
    }
    if let Some((s, m)) = start {
        grey.push((s, first.len(), shade(m)));
    }
    let shown: Vec<String> = exp.media()[1..]
        .iter()
        .enumerate()
        .filter(|(_, m)| first.iter().any(|r| r.medium == m.name))
        .map(|(i, m)| format!("{}: {}", MEDIUM_SHADES[i % MEDIUM_SHADES.len()].1, m.name))
        .collect();
    let x_desc =
        if shown.is_empty() { "action step".to_string() } else { format!("action step ({})", shown.join("; ")) };
    let path = dir.join(format!("{file}.svg"));
    svg(&path, (900, 520), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("centroid displacement")
            .light_line_style(WHITE)
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(grey.iter().filter_map(|&(a, b, shade)| {
                shade.map(|(c, _)| Rectangle::new([(a as f64, lo), (b as f64, hi)], c.mix(0.5).filled()))
            }))
            .map_err(|e| e.to_string())?;
        draw_bands(&mut chart, &bands, 2, kinds)?;
        let blue = kinds[0].2;
        chart
            .draw_series(
                first
                    .iter()
                    .filter(|r| r.event != "none")
                    .map(|r| TriangleMarker::new((r.step as f64, r.displacement), 5, blue.filled())),
            )
            .map_err(|e| e.to_string())?
            .label("detection (first detecting agent)")
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 5, blue.filled()));
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}
/// Draw every figure of the experiment's runs in `dir` (Figs 3a, the gaits and the tests).
pub fn draw(dir: &Path, exp: &Experiment) -> Result<(), ExperimentError> {
    let kinds = kinds(exp);
    draw_fig3a(dir, (exp.config().training.switch_every_episodes as usize / 5).max(1), &kinds)?;
    for (p, &m) in exp.training_media().iter().enumerate() {
        let file = gait_file(p);
        let def = &exp.media()[m];
        let verb = match def.medium {
            microbot_physics::Medium::Viscous => "swimming ",
            microbot_physics::Medium::Friction { .. } => "crawling ",
            _ => "",
        };
        let title = format!("Fig 3{}: {verb}gait (detecting agent, {})", &file[4..], def.description);
        draw_gait(dir, &file, &title)?;
    }
    for t in exp.tests() {
        draw_trace(dir, &t.name, &t.title, exp, &kinds)?;
    }
    Ok(())
}
