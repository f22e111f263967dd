//! Figures and report, drawn from an output folder's CSV and JSON files only (so that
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
//! * `REPORT.md` — the key numbers next to the paper's, and the figures ([`crate::report`]).
//!
//! Text is laid out with an embedded DejaVu Sans (plotters' `ab_glyph`), so no system font is
//! needed.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use serde::Deserialize;

use crate::ExperimentError;
use crate::config::{Experiment, ExperimentConfig};
use crate::fsio::write_atomic;
use crate::outputs::{EpisodeRow, GaitRow, Summary, TraceRow, gait_file};
use crate::records::Timing;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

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

fn read_csv<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>, ExperimentError> {
    let corrupt = |reason: String| ExperimentError::Corrupt { path: path.to_path_buf(), reason };
    let mut rd = csv::Reader::from_path(path).map_err(|e| corrupt(e.to_string()))?;
    rd.deserialize().collect::<Result<Vec<T>, _>>().map_err(|e| corrupt(e.to_string()))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, ExperimentError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| ExperimentError::Io { path: path.to_path_buf(), source })?;
    serde_json::from_str(&text)
        .map_err(|e| ExperimentError::Corrupt { path: path.to_path_buf(), reason: e.to_string() })
}

fn plot_err(path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Corrupt { path: path.to_path_buf(), reason: format!("drawing failed: {e}") }
}

/// Render an SVG into a string with `draw`, then write it atomically.
fn svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<(), String>,
) -> Result<(), ExperimentError> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(path, e))?;
        draw(root.clone()).map_err(|e| plot_err(path, e))?;
        root.present().map_err(|e| plot_err(path, e))?;
    }
    write_atomic(path, buf.as_bytes())
}

/// Per-step `(mean, min, max)` over seeds.
type Band = Vec<(f64, f64, f64)>;

/// Per-step mean and range over seeds of `series[seed][step]` (shortest length).
fn mean_band(series: &[Vec<f64>]) -> Band {
    let n = series.iter().map(Vec::len).min().unwrap_or(0);
    (0..n)
        .map(|i| {
            let v: Vec<f64> = series.iter().map(|s| s[i]).collect();
            let m = v.iter().sum::<f64>() / v.len() as f64;
            (m, v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        })
        .collect()
}

/// At most about `MAX_POINTS` points of a band (every k-th step; the SVGs stay small).
const MAX_POINTS: usize = 1500;

fn thin(band: &Band) -> Vec<(f64, (f64, f64, f64))> {
    let k = band.len().div_ceil(MAX_POINTS).max(1);
    band.iter().enumerate().filter(|(i, _)| i % k == 0 || *i + 1 == band.len()).map(|(i, p)| (i as f64, *p)).collect()
}

fn moving_average(v: &[f64], w: usize) -> Vec<f64> {
    let w = w.max(1);
    let mut out = Vec::with_capacity(v.len());
    let mut sum = 0.0;
    for i in 0..v.len() {
        sum += v[i];
        if i >= w {
            sum -= v[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

fn bounds(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// Group rows by (kind, seed) into per-seed series.
fn by_kind<R>(
    rows: &[R],
    key: impl Fn(&R) -> (&str, usize),
    value: impl Fn(&R) -> f64,
) -> BTreeMap<String, Vec<Vec<f64>>> {
    let mut m: BTreeMap<String, BTreeMap<usize, Vec<f64>>> = BTreeMap::new();
    for r in rows {
        let (k, s) = key(r);
        m.entry(k.to_string()).or_default().entry(s).or_default().push(value(r));
    }
    m.into_iter().map(|(k, s)| (k, s.into_values().collect())).collect()
}

/// Each kind's mean line (width `width`) over its shaded range, with a legend entry.
fn draw_bands<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    bands: &[(usize, Band)],
    width: u32,
    kinds: &[(String, String, RGBColor)],
) -> Result<(), String> {
    for (i, band) in bands {
        let (label, color) = (kinds[*i].1.clone(), kinds[*i].2);
        let points = thin(band);
        let outline: Vec<(f64, f64)> =
            points.iter().map(|(x, p)| (*x, p.2)).chain(points.iter().rev().map(|(x, p)| (*x, p.1))).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(outline, color.mix(0.2).filled())))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(points.iter().map(|(x, p)| (*x, p.0)), color.stroke_width(width)))
            .map_err(|e| e.to_string())?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    Ok(())
}

/// The legend box of a chart's labelled series.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(|e| e.to_string())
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
/// Draw every SVG and write `REPORT.md` from the CSV/JSON files in `dir`.
pub fn draw_all(dir: &Path) -> Result<(), ExperimentError> {
    // Registering the same font twice is harmless (the map entry is kept).
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let summary: Summary = read_json(&dir.join("summary.json"))?;
    let cfg = ExperimentConfig::from_run_folder(dir)?;
    let exp = cfg.check()?;
    let timing: Option<Timing> = read_json(&dir.join("timing.json")).ok();
    let kinds = kinds(&exp);
    draw_fig3a(dir, (cfg.training.switch_every_episodes as usize / 5).max(1), &kinds)?;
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
        draw_trace(dir, &t.name, &t.title, &exp, &kinds)?;
    }
    if let Some(study) = &summary.study {
        draw_study(dir, study)?;
    }
    crate::report::write_report(dir, &summary, &exp, timing.as_ref())
}

/// `study.svg` from the `study` rows of `summary.json`: for a sweep (noise, similar), the
/// detection delay (and the CUSUM prediction) above, false alarms and rewards below, against the
/// swept value on a log axis (0 drawn one decade below the smallest positive value); for the
/// crossings, one bar per (test, detecting agent) from the first to the last sphere crossing, with
/// the detector's events marked.
fn draw_study(dir: &Path, study: &serde_json::Value) -> Result<(), ExperimentError> {
    let kind = study["kind"].as_str().unwrap_or("");
    let rows: Vec<&serde_json::Value> = study["rows"].as_array().map(|r| r.iter().collect()).unwrap_or_default();
    let f = |r: &serde_json::Value, k: &str| r[k].as_f64();
    let path = dir.join("study.svg");
    if kind == "crossing" {
        return draw_crossing(dir, &rows);
    }
    let xkey = study["x"].as_str().unwrap_or("x").to_string();
    let xcol = if kind == "similar" { "parameter" } else { xkey.as_str() };
    let xs: Vec<f64> = rows.iter().map(|r| f(r, xcol).unwrap_or(0.0)).collect();
    let smallest = xs.iter().copied().filter(|x| *x > 0.0).fold(f64::INFINITY, f64::min);
    let lx = |x: f64| if x > 0.0 { x.log10() } else { smallest.log10() - 1.0 };
    let (x0, x1) = bounds(xs.iter().map(|&x| lx(x)));
    let series = |keys: &[&str]| -> Vec<(String, Vec<(f64, f64)>)> {
        keys.iter()
            .map(|k| (k.to_string(), rows.iter().zip(&xs).filter_map(|(r, &x)| Some((lx(x), f(r, k)?))).collect()))
            .collect()
    };
    let top = if kind == "similar" {
        series(&["delay_median", "cusum_delay_h_over_llr"])
    } else {
        series(&["delay_median", "delay_max"])
    };
    let reward_keys: Vec<String> = study["columns"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|c| c.as_str())
        .filter(|c| c.starts_with("reward_per_step_") || *c == "false_alarms_per_1e4" || *c == "llr_per_step")
        .map(String::from)
        .collect();
    let bottom = series(&reward_keys.iter().map(String::as_str).collect::<Vec<_>>());
    let colours = [RGBColor(31, 90, 200), RGBColor(40, 150, 60), RGBColor(210, 50, 40), RGBColor(230, 140, 20)];
    svg(&path, (900, 760), |root| {
        let (a, b) = root.split_vertically(380);
        for (area, data, ylab) in [(a, &top, "steps"), (b, &bottom, "per step / per 10⁴ steps")] {
            let (lo, hi) = bounds(data.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
            let mut chart = ChartBuilder::on(&area)
                .caption(format!("Study — {kind}"), ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, lo..hi)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(format!("log10 {xkey} (0 drawn one decade below the smallest)"))
                .y_desc(ylab)
                .light_line_style(WHITE)
                .draw()
                .map_err(|e| e.to_string())?;
            for (i, (name, pts)) in data.iter().enumerate() {
                let c = colours[i % colours.len()];
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(|e| e.to_string())?;
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        }
        Ok(())
    })
}

/// The crossing study's figure: per test, the detecting agents' displacement (above) and acting
/// context (below) against the step, the steps with the chain across the interface (some spheres
/// on each side) shaded, from `crossing.csv`.
fn draw_crossing(dir: &Path, rows: &[&serde_json::Value]) -> Result<(), ExperimentError> {
    #[derive(Deserialize)]
    struct Step {
        test: String,
        seed: usize,
        step: usize,
        displacement: f64,
        context: u16,
        on_substrate: u8,
    }
    let steps: Vec<Step> = read_csv(&dir.join("crossing.csv"))?;
    let mut tests: Vec<String> = vec![];
    for r in rows {
        if let Some(t) = r["test"].as_str()
            && !tests.iter().any(|x| x == t)
        {
            tests.push(t.to_string());
        }
    }
    let full = steps.iter().map(|s| s.on_substrate).max().unwrap_or(0);
    let colours = [RGBColor(31, 90, 200), RGBColor(40, 150, 60), RGBColor(210, 50, 40), RGBColor(230, 140, 20)];
    let path = dir.join("study.svg");
    svg(&path, (900, 420 * tests.len().max(1) as u32), |root| {
        for (area, test) in root.split_evenly((tests.len().max(1), 1)).into_iter().zip(&tests) {
            let of: Vec<&Step> = steps.iter().filter(|s| &s.test == test).collect();
            // Show the crossing and what follows: up to 3× the last crossing's end (at least 300 steps).
            let end = rows
                .iter()
                .filter(|r| r["test"].as_str() == Some(test))
                .filter_map(|r| r["crossing_end"].as_f64().or(r["crossing_start"].as_f64()))
                .fold(100.0f64, f64::max);
            let n = of.iter().map(|s| s.step).max().unwrap_or(1) as f64;
            let xmax = (3.0 * end).max(300.0).min(n);
            let seeds: Vec<usize> = {
                let mut v: Vec<usize> = of.iter().map(|s| s.seed).collect();
                v.sort_unstable();
                v.dedup();
                v
            };
            let (top, bottom) = area.split_vertically(260);
            let shown = |s: &&&Step| s.step as f64 <= xmax;
            let (lo, hi) = bounds(of.iter().filter(shown).map(|s| s.displacement));
            let mut chart = ChartBuilder::on(&top)
                .caption(format!("{test}: displacement and acting context of the detecting agents"), ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..xmax, lo..hi)
                .map_err(|e| e.to_string())?;
            chart.configure_mesh().y_desc("displacement").light_line_style(WHITE).draw().map_err(|e| e.to_string())?;
            // Shade, for the first seed, the steps with spheres on both sides.
            let first = seeds.first().copied();
            chart
                .draw_series(
                    of.iter()
                        .filter(|s| Some(s.seed) == first && shown(s) && s.on_substrate > 0 && s.on_substrate < full)
                        .map(|s| {
                            Rectangle::new(
                                [(s.step as f64, lo), (s.step as f64 + 1.0, hi)],
                                RGBColor(240, 200, 140).mix(0.5).filled(),
                            )
                        }),
                )
                .map_err(|e| e.to_string())?;
            for (i, &seed) in seeds.iter().enumerate() {
                let c = colours[i % colours.len()];
                chart
                    .draw_series(LineSeries::new(
                        of.iter().filter(|s| s.seed == seed && shown(s)).map(|s| (s.step as f64, s.displacement)),
                        c.stroke_width(2),
                    ))
                    .map_err(|e| e.to_string())?
                    .label(format!("cd-s{seed}"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
            let kmax = of.iter().map(|s| s.context).max().unwrap_or(0) as f64;
            let mut ctx = ChartBuilder::on(&bottom)
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..xmax, -0.5..kmax + 0.5)
                .map_err(|e| e.to_string())?;
            ctx.configure_mesh()
                .x_desc("action step (shaded: spheres on both sides of the interface, cd of the first seed)")
                .y_desc("context")
                .y_labels(kmax as usize + 1)
                .light_line_style(WHITE)
                .draw()
                .map_err(|e| e.to_string())?;
            ctx.draw_series(
                of.iter()
                    .filter(|s| Some(s.seed) == first && shown(s) && s.on_substrate > 0 && s.on_substrate < full)
                    .map(|s| {
                        Rectangle::new(
                            [(s.step as f64, -0.5), (s.step as f64 + 1.0, kmax + 0.5)],
                            RGBColor(240, 200, 140).mix(0.5).filled(),
                        )
                    }),
            )
            .map_err(|e| e.to_string())?;
            for (i, &seed) in seeds.iter().enumerate() {
                let c = colours[i % colours.len()];
                let off = 0.08 * i as f64;
                ctx.draw_series(LineSeries::new(
                    of.iter().filter(|s| s.seed == seed && shown(s)).map(|s| (s.step as f64, s.context as f64 + off)),
                    c.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?;
            }
        }
        Ok(())
    })
}
