//! The drawing floor shared by the figures and the studies: SVGs written atomically, bands of a
//! quantity over seeds, moving averages, axis bounds, legends, and reading the CSV and JSON files
//! the figures are drawn from. Text is laid out with an embedded DejaVu Sans (plotters'
//! `ab_glyph`), so no system font is needed.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use serde::Deserialize;

use crate::ExperimentError;
use crate::fsio::write_atomic;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Register the embedded font as `sans-serif` (registering it twice is harmless: the map entry is
/// kept).
pub fn register_font() {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
}

/// Every row of the CSV file `path`.
pub fn read_csv<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<Vec<T>, ExperimentError> {
    let corrupt = |reason: String| ExperimentError::Corrupt { path: path.to_path_buf(), reason };
    let mut rd = csv::Reader::from_path(path).map_err(|e| corrupt(e.to_string()))?;
    rd.deserialize().collect::<Result<Vec<T>, _>>().map_err(|e| corrupt(e.to_string()))
}

/// The JSON file `path`.
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, ExperimentError> {
    let text =
        std::fs::read_to_string(path).map_err(|source| ExperimentError::Io { path: path.to_path_buf(), source })?;
    serde_json::from_str(&text)
        .map_err(|e| ExperimentError::Corrupt { path: path.to_path_buf(), reason: e.to_string() })
}

/// A drawing failure as the error of the file being drawn.
pub fn plot_err(path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Corrupt { path: path.to_path_buf(), reason: format!("drawing failed: {e}") }
}

/// Render an SVG into a string with `draw`, then write it atomically.
pub fn svg(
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
pub type Band = Vec<(f64, f64, f64)>;

/// Per-step mean and range over seeds of `series[seed][step]` (shortest length).
pub fn mean_band(series: &[Vec<f64>]) -> Band {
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
pub const MAX_POINTS: usize = 1500;

/// At most about [`MAX_POINTS`] points of a band, with their step.
pub fn thin(band: &Band) -> Vec<(f64, (f64, f64, f64))> {
    let k = band.len().div_ceil(MAX_POINTS).max(1);
    band.iter().enumerate().filter(|(i, _)| i % k == 0 || *i + 1 == band.len()).map(|(i, p)| (i as f64, *p)).collect()
}

/// The trailing moving average of `v` over `w` values (fewer at the start).
pub fn moving_average(v: &[f64], w: usize) -> Vec<f64> {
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

/// The range of the finite `vals`, padded by 5 % (`0..1` when there is none).
pub fn bounds(vals: impl Iterator<Item = f64>) -> (f64, f64) {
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
pub fn by_kind<R>(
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
pub fn draw_bands<DB: DrawingBackend>(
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
pub fn draw_legend<'a, DB: DrawingBackend + 'a>(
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
