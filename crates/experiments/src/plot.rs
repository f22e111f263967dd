//! The drawing floor shared by the figures and the studies: SVGs written atomically, bands of a
//! quantity over seeds, moving averages, axis bounds, tick labels, the one palette of agent kinds
//! and media, legends drawn beside the data (never over it), figure headers with their note, and
//! reading the CSV and JSON files the figures are drawn from. Text is laid out with an embedded
//! DejaVu Sans (plotters' `ab_glyph`), so no system font is needed.
//!
//! Units on the axes are the physics' scaled units (docs/physics.md): lengths in `L`, the fully
//! extended arm; time in action steps of `Δt`.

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

/// A figure could not be drawn: plotters' error, in its words (the drawing functions return it,
/// [`svg`] names the file it was drawing).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError(e.to_string())
    }
}

/// A drawing failure as the error of the file being drawn.
pub fn plot_err(path: &Path, e: impl std::fmt::Display) -> ExperimentError {
    ExperimentError::Corrupt { path: path.to_path_buf(), reason: format!("drawing failed: {e}") }
}

/// Render an SVG into a string with `draw`, then write it atomically.
pub fn svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<(), DrawError>,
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

/// The axes of a chart in the figures' style ([`Axes::chart`]).
#[derive(Debug, Clone, Copy)]
pub struct Axes<'s> {
    /// The x axis's words.
    pub x: &'s str,
    /// The y axis's words.
    pub y: &'s str,
    /// Pixels below the chart for the x labels, and left of it for the y labels.
    pub label_areas: (u32, u32),
    /// The words above the chart, if any (16-pixel type).
    pub caption: Option<&'s str>,
}

impl<'s> Axes<'s> {
    /// Axes described by `x` and `y`, their labels' areas `label_areas` pixels, no caption.
    pub fn new(x: &'s str, y: &'s str, label_areas: (u32, u32)) -> Self {
        Axes { x, y, label_areas, caption: None }
    }
    /// The same axes under `caption`.
    pub fn captioned(self, caption: &'s str) -> Self {
        Axes { caption: Some(caption), ..self }
    }
    /// A chart of `x` against `y` on `area` in the figures' style: margins of 10 pixels (30 on
    /// the right, where the last tick label runs over), both axes labelled by [`tick`] and
    /// described by these axes, the light grid lines white (the mesh drawn).
    pub fn chart<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, plotters::coord::Shift>,
        x: std::ops::Range<f64>,
        y: std::ops::Range<f64>,
    ) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, DrawError> {
        let mut builder = ChartBuilder::on(area);
        if let Some(caption) = self.caption {
            builder.caption(caption, ("sans-serif", 16));
        }
        let mut chart = builder
            .margin(10)
            .margin_right(30)
            .x_label_area_size(self.label_areas.0)
            .y_label_area_size(self.label_areas.1)
            .build_cartesian_2d(x, y)?;
        chart
            .configure_mesh()
            .x_desc(self.x)
            .y_desc(self.y)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .light_line_style(WHITE)
            .draw()?;
        Ok(chart)
    }
}

/// A tick label: an integral value without a decimal point (`2000`, not `2000.0`), others with
/// at most four significant digits and no trailing zeros; very small or large magnitudes in
/// scientific notation ([`sci`]); below 10⁻¹⁵ in magnitude a tick is a zero the axis's steps
/// missed by round-off (no quantity of these figures is that small), and reads `0`.
///
/// ```
/// use experiments::plot::tick;
/// assert_eq!(tick(&1.735e-18), "0");
/// assert_eq!(tick(&2000.0), "2000");
/// assert_eq!(tick(&-0.5), "-0.5");
/// assert_eq!(tick(&0.12345), "0.1235");
/// assert_eq!(tick(&2.0e-5), "2·10⁻⁵");
/// assert_eq!(tick(&0.0), "0");
/// ```
pub fn tick(v: &f64) -> String {
    let v = *v;
    if v.abs() < 1e-15 || !v.is_finite() {
        return if v.is_finite() { "0".into() } else { v.to_string() };
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return sci(v);
    }
    if (v - v.round()).abs() <= 1e-9 * a.max(1.0) {
        return format!("{:.0}", v.round());
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" { "0".into() } else { s }
}

/// `v` in scientific notation with a Unicode exponent: `2·10⁻⁵`, `1.5·10³`, `0`.
///
/// ```
/// use experiments::plot::sci;
/// assert_eq!(sci(5e-5), "5·10⁻⁵");
/// assert_eq!(sci(1.25e-4), "1.25·10⁻⁴");
/// assert_eq!(sci(1e-3), "10⁻³");
/// assert_eq!(sci(0.0), "0");
/// ```
pub fn sci(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { v.to_string() };
    }
    let e = v.abs().log10().floor() as i32;
    let mut m = v / 10f64.powi(e);
    // Rounding may carry the mantissa to 10.
    let (mut e, mut text) = (e, format!("{m:.3}"));
    if text.trim_start_matches('-').starts_with("10") {
        e += 1;
        m /= 10.0;
        text = format!("{m:.3}");
    }
    let text = text.trim_end_matches('0').trim_end_matches('.').to_string();
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut exp = String::new();
    if e < 0 {
        exp.push('⁻');
    }
    for d in e.unsigned_abs().to_string().chars() {
        exp.push(SUP[d.to_digit(10).expect("a digit") as usize]);
    }
    match text.as_str() {
        "1" => format!("10{exp}"),
        "-1" => format!("-10{exp}"),
        _ => format!("{text}·10{exp}"),
    }
}

/// The colour of a medium, by its physics, in every figure and every movie: pale fills no
/// agent's colour resembles, with the word a caption uses — the fluid pale slate, the dry
/// substrate sand, the lubricated substrate (fluid and substrate at once) stone, an interface
/// grey. A sphere in the movies takes the darker tone of its contact's family ([`contact_tone`]).
///
/// ```
/// use experiments::plot::{hex, medium_shade};
/// use microbot_physics::Medium;
/// assert_eq!(medium_shade(&Medium::Viscous).1, "pale slate");
/// assert_eq!(hex(medium_shade(&Medium::Viscous).0), "#e2e8f0");
/// ```
pub fn medium_shade(m: &microbot_physics::Medium) -> (RGBColor, &'static str) {
    use microbot_physics::Medium;
    match m {
        Medium::Viscous => FLUID_SHADE,
        Medium::Viscoelastic { .. } => MUCUS_SHADE,
        Medium::Friction { .. } => SUBSTRATE_SHADE,
        Medium::Mixed { .. } => (RGBColor(214, 214, 200), "stone"),
        Medium::Interface { .. } => (RGBColor(222, 222, 222), "grey"),
    }
}

/// The fluid's colour ([`medium_shade`] of the viscous medium).
pub const FLUID_SHADE: (RGBColor, &str) = (RGBColor(226, 232, 240), "pale slate");
/// A viscoelastic fluid's colour ([`medium_shade`] of a Jeffreys medium).
pub const MUCUS_SHADE: (RGBColor, &str) = (RGBColor(218, 234, 214), "pale sage");
/// The dry substrate's colour ([`medium_shade`] of a friction medium).
pub const SUBSTRATE_SHADE: (RGBColor, &str) = (RGBColor(240, 228, 196), "sand");

/// The darker tone of a sphere's contact in the movies, of the same family as its medium's
/// shade ([`medium_shade`]): slate in the fluid, dark sand on the substrate, stone for both.
pub fn contact_tone(c: microbot_physics::Contact) -> RGBColor {
    use microbot_physics::Contact;
    match c {
        Contact::Fluid => RGBColor(71, 85, 105),
        Contact::Substrate => RGBColor(161, 98, 7),
        Contact::Both => RGBColor(120, 113, 108),
    }
}

/// `#rrggbb` of a colour (what the movies' SVG writes).
pub fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}

/// What a legend entry shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Swatch {
    /// A line of this width.
    Line(u32),
    /// A dashed line.
    Dashed,
    /// A filled triangle marker.
    Triangle,
    /// A filled circle marker.
    Dot,
    /// A shaded box (a medium's period).
    Shade,
}

/// A legend in its own strip beside the charts, entries laid left to right and wrapped: a
/// legend never covers data.
pub fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(String, RGBColor, Swatch)],
) -> Result<(), DrawError> {
    let font: TextStyle = ("sans-serif", 14).into_font().into();
    let (w, _) = area.dim_in_pixel();
    let (mut x, mut y) = (12i32, 10i32);
    for (label, colour, swatch) in entries {
        let (tw, _) = area.estimate_text_size(label, &font)?;
        let width = 30 + tw as i32 + 18;
        if x + width > w as i32 && x > 12 {
            x = 12;
            y += 20;
        }
        let c = *colour;
        let (sx, sy) = (x, y + 7);
        match swatch {
            Swatch::Line(width) => {
                area.draw(&PathElement::new(vec![(sx, sy), (sx + 24, sy)], c.stroke_width(*width + 1)))?;
            }
            Swatch::Dashed => {
                for k in 0..3 {
                    area.draw(&PathElement::new(vec![(sx + 9 * k, sy), (sx + 9 * k + 5, sy)], c.stroke_width(2)))?;
                }
            }
            Swatch::Triangle => area.draw(&TriangleMarker::new((sx + 12, sy), 5, c.filled()))?,
            Swatch::Dot => area.draw(&Circle::new((sx + 12, sy), 4, c.filled()))?,
            Swatch::Shade => {
                area.draw(&Rectangle::new([(sx, sy - 6), (sx + 24, sy + 6)], c.filled()))?;
                area.draw(&Rectangle::new([(sx, sy - 6), (sx + 24, sy + 6)], BLACK.mix(0.3)))?;
            }
        }
        area.draw(&Text::new(label.clone(), (sx + 30, y), font.clone()))?;
        x += width;
    }
    Ok(())
}

/// The height a [`legend_strip`] of `entries` needs in an area `width` pixels wide.
pub fn legend_height(entries: &[(String, RGBColor, Swatch)], width: u32) -> u32 {
    // DejaVu Sans at 14 px: about 7.5 px per character (an estimate for the layout only).
    let (mut x, mut rows) = (12u32, 1u32);
    for (label, _, _) in entries {
        let w = 30 + (label.chars().count() as f64 * 7.5) as u32 + 18;
        if x + w > width && x > 12 {
            x = 12;
            rows += 1;
        }
        x += w;
    }
    10 + 20 * rows + 4
}

/// A figure's header: the title, and below it in smaller type the note a reader needs (what a
/// band is, over how many seeds). Returns the area under the header.
pub fn header<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    note: &str,
) -> Result<DrawingArea<DB, plotters::coord::Shift>, DrawError> {
    let h = if note.is_empty() { 34 } else { 56 };
    let (top, rest) = root.split_vertically(h);
    top.draw(&Text::new(title.to_string(), (14, 8), ("sans-serif", 20).into_font()))?;
    if !note.is_empty() {
        top.draw(&Text::new(note.to_string(), (14, 34), ("sans-serif", 14).into_font().color(&RGBColor(70, 70, 70))))?;
    }
    Ok(rest)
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
    if hi - lo <= 1e-12 * hi.abs().max(1.0) {
        // A constant: a range around it a reader can read (±1, or ±10 % of a large value).
        let pad = (0.1 * hi.abs()).max(1.0);
        return (lo - pad, hi + pad);
    }
    let pad = (hi - lo) * 0.05;
    (lo - pad, hi + pad)
}

/// Per-step mean and pointwise 95 % Student-t interval of the mean over seeds of
/// `series[seed][step]` (shortest length; [`crate::stats`]): `(mean, lo, hi)`, the interval
/// collapsed onto the mean for one seed.
pub fn t_band(series: &[Vec<f64>]) -> Band {
    let n = series.iter().map(Vec::len).min().unwrap_or(0);
    let k = series.len();
    let t = if k >= 2 { crate::stats::t_975(k - 1) } else { 0.0 };
    (0..n)
        .map(|i| {
            let m = series.iter().map(|s| s[i]).sum::<f64>() / k as f64;
            let var =
                if k >= 2 { series.iter().map(|s| (s[i] - m).powi(2)).sum::<f64>() / (k - 1) as f64 } else { 0.0 };
            let half = t * (var / k as f64).sqrt();
            (m, m - half, m + half)
        })
        .collect()
}

/// A band to draw: points `(x, mean, lo, hi)`, the line's colour, width and dash.
#[derive(Debug, Clone)]
pub struct Banded {
    /// `(x, mean, lo, hi)`, in x order.
    pub points: Vec<(f64, f64, f64, f64)>,
    /// Colour of the line (the band is a light shade of it).
    pub colour: RGBColor,
    /// Line width.
    pub width: u32,
    /// Dashed line (the band still shaded).
    pub dashed: bool,
}

impl Banded {
    /// A band over steps `0, 1, …` (at most about [`MAX_POINTS`] points kept).
    pub fn of_steps(band: &Band, colour: RGBColor, width: u32) -> Self {
        let points = thin(band).into_iter().map(|(x, (m, lo, hi))| (x, m, lo, hi)).collect();
        Banded { points, colour, width, dashed: false }
    }
}

/// Draw each band: the shaded range, then the mean line (dashed lines in short strokes).
pub fn draw_banded<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    bands: &[Banded],
) -> Result<(), DrawError> {
    for b in bands {
        let outline: Vec<(f64, f64)> =
            b.points.iter().map(|p| (p.0, p.3)).chain(b.points.iter().rev().map(|p| (p.0, p.2))).collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, b.colour.mix(0.18).filled())))?;
    }
    for b in bands {
        let line: Vec<(f64, f64)> = b.points.iter().map(|p| (p.0, p.1)).collect();
        if b.dashed {
            let (x0, x1) = (line.first().map_or(0.0, |p| p.0), line.last().map_or(1.0, |p| p.0));
            let dash = ((x1 - x0) / 120.0).max(f64::MIN_POSITIVE);
            let mut pieces: Vec<Vec<(f64, f64)>> = vec![];
            for p in &line {
                if (((p.0 - x0) / dash) as u64).is_multiple_of(2) {
                    match pieces.last_mut() {
                        Some(v) if v.last().is_some_and(|q| p.0 - q.0 <= dash) => v.push(*p),
                        _ => pieces.push(vec![*p]),
                    }
                }
            }
            for piece in pieces.into_iter().filter(|v| v.len() > 1) {
                chart.draw_series(std::iter::once(PathElement::new(piece, b.colour.stroke_width(b.width))))?;
            }
        } else {
            chart.draw_series(LineSeries::new(line, b.colour.stroke_width(b.width)))?;
        }
    }
    Ok(())
}
