//! The studies' sweep figures: panels of delays, misses, false alarms and rewards stacked over a
//! shared logarithmic axis of the swept value, and the comparison of noise sweeps of agents
//! trained at different noise levels.

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use super::{DetectionColumns, NoiseRow};
use crate::ExperimentError;
use crate::fsio::write_atomic;
use crate::plot::svg;

/// One panel of a sweep figure: its y axis and its lines (legend words, colour, one value per
/// swept x, `None` where there is none).
#[derive(Default)]
pub(super) struct Panel {
    pub(super) y: String,
    pub(super) lines: Vec<(String, RGBColor, Vec<Option<f64>>)>,
    /// The quantity is a whole number (steps, counts): integer ticks only.
    pub(super) integer: bool,
    /// The quantity is a count at each measured value (missed switches): drawn as points on
    /// stems, not as a line through values that were not measured.
    pub(super) count: bool,
    /// A note on the first line's point at each x (`None`: none), drawn beside a hollow point:
    /// e.g. how few detections a median delay rests on.
    pub(super) marks: Vec<Option<String>>,
}

/// The delay panel of a detection sweep: the measured median delay beside CUSUM's `h / D`.
/// Where switches were missed, the median's point is hollow and says how many detections it
/// rests on.
pub(super) fn delay_panel<'a>(
    measured: Vec<Option<f64>>,
    predicted: Vec<Option<f64>>,
    detection: impl Iterator<Item = &'a DetectionColumns>,
) -> Panel {
    Panel {
        y: "detection delay (action steps)".into(),
        lines: vec![
            ("median delay (measured)".into(), crate::kinds::CD_COLOUR, measured),
            ("CUSUM prediction h / D".into(), RGBColor(120, 120, 120), predicted),
        ],
        marks: detected_marks(detection),
        ..Panel::default()
    }
}

/// "k/n" (k of the n switches detected) wherever a switch was missed and some were detected.
pub(super) fn detected_marks<'a>(detection: impl Iterator<Item = &'a DetectionColumns>) -> Vec<Option<String>> {
    detection
        .map(|d| (d.missed > 0 && d.missed < d.switches).then(|| format!("{}/{}", d.switches - d.missed, d.switches)))
        .collect()
}

/// The two panels every detection sweep draws from the detecting agents' pooled detection
/// figures: switches missed (of all switches) and false alarms per 10⁴ steps (its legend
/// `alarms`).
pub(super) fn miss_and_alarm_panels<'a>(
    detection: impl Iterator<Item = &'a DetectionColumns> + Clone,
    alarms: &str,
) -> [Panel; 2] {
    let blue = crate::kinds::CD_COLOUR;
    let switches = detection.clone().next().map_or(0, |d| d.switches);
    [
        Panel {
            y: format!("missed switches (of {switches})"),
            lines: vec![("switches missed".into(), blue, detection.clone().map(|d| Some(d.missed as f64)).collect())],
            integer: true,
            count: true,
            ..Panel::default()
        },
        Panel {
            y: "false alarms per 10⁴ steps".into(),
            lines: vec![(
                alarms.into(),
                blue,
                detection.map(|d| Some(d.false_alarms_per_1e4).filter(|v| v.is_finite())).collect(),
            )],
            ..Panel::default()
        },
    ]
}

/// A sweep's figure: one panel per quantity stacked over a shared logarithmic x axis, the legend
/// of each panel in its own strip.
///
/// * A swept 0 has no place on a log axis: it is drawn at the tick labelled `0`, one decade below
///   the smallest positive value, joined to the rest by a dashed line — the same rule in every
///   sweep figure.
/// * A point more than ten times the next largest of its panel would flatten the others onto the
///   axis: the axis ends above the others, and the far point is drawn as a triangle on the top
///   edge with its value written beside it.
/// * Lines break where a value is missing; counts are drawn as points on stems
///   ([`Panel::count`]).
pub(super) fn draw_sweep(
    dir: &Path,
    file: &str,
    title: &str,
    note: &str,
    xkey: &str,
    xs: &[f64],
    panels: &[Panel],
) -> Result<(), ExperimentError> {
    use crate::plot::{header, legend_height, legend_strip, tick};
    let path = dir.join(file);
    let ax = LogX::of(xs);
    let x_desc = ax.words(xkey);
    let x_label = |x: &f64| ax.label(*x);
    let width = 960u32;
    let chart_h = 230u32;
    let legends: Vec<_> = panels.iter().map(Panel::legend).collect();
    let heights: Vec<u32> = legends.iter().map(|l| chart_h + legend_height(l, width)).collect();
    svg(&path, (width, 56 + heights.iter().sum::<u32>()), |root| {
        let mut rest = header(&root, title, note)?;
        for ((panel, legend), h) in panels.iter().zip(&legends).zip(&heights) {
            let (area, below) = rest.split_vertically(*h);
            rest = below;
            let (chart_area, legend_area) = area.split_vertically(chart_h);
            let (lo, hi, labels) = panel.y_range();
            let mut chart = ChartBuilder::on(&chart_area)
                .margin(10)
                .margin_right(30)
                .x_label_area_size(42)
                .y_label_area_size(70)
                .build_cartesian_2d((ax.x0..ax.x1).log_scale(), lo..hi)?;
            chart
                .configure_mesh()
                .x_desc(x_desc.as_str())
                .y_desc(panel.y.as_str())
                .x_label_formatter(&x_label)
                .y_labels(labels)
                .y_label_formatter(&|y| if panel.integer && y.fract() != 0.0 { String::new() } else { tick(y) })
                .light_line_style(WHITE)
                .draw()?;
            for line in 0..panel.lines.len() {
                draw_line(&mut chart, panel, line, xs, &ax, (lo, hi))?;
            }
            legend_strip(&legend_area, legend)?;
        }
        Ok(())
    })
}

/// A sweep's logarithmic x axis: where a swept 0 is drawn (one decade below the smallest
/// positive value), and the axis's ends.
struct LogX {
    zero_at: f64,
    has_zero: bool,
    x0: f64,
    x1: f64,
}

impl LogX {
    /// The axis of the swept values `xs`.
    fn of(xs: &[f64]) -> Self {
        let smallest = xs.iter().copied().filter(|x| *x > 0.0).fold(f64::INFINITY, f64::min);
        let smallest = if smallest.is_finite() { smallest } else { 1.0 };
        let zero_at = 10f64.powf(smallest.log10().floor() - 1.0);
        let place = |x: f64| if x > 0.0 { x } else { zero_at };
        let (x0, x1) = (
            xs.iter().map(|&x| place(x)).fold(f64::INFINITY, f64::min) / 2.0,
            xs.iter().map(|&x| place(x)).fold(f64::NEG_INFINITY, f64::max) * 2.0,
        );
        let (x0, x1) = if x0.is_finite() && x1 > x0 { (x0, x1) } else { (0.1, 10.0) };
        LogX { zero_at, has_zero: xs.contains(&0.0), x0, x1 }
    }
    /// Where `x` is drawn.
    fn place(&self, x: f64) -> f64 {
        if x > 0.0 { x } else { self.zero_at }
    }
    /// Whether a point lies in the right fifth of the axis (its note is written to its left).
    fn right_side(&self, x: f64) -> bool {
        (x.ln() - self.x0.ln()) / (self.x1.ln() - self.x0.ln()) > 0.8
    }
    /// A tick's label: `0` at the zero's place.
    fn label(&self, x: f64) -> String {
        if self.has_zero && (x / self.zero_at - 1.0).abs() < 1e-6 { "0".to_string() } else { crate::plot::sci(x) }
    }
    /// The axis's words for the swept `xkey`.
    fn words(&self, xkey: &str) -> String {
        if self.has_zero {
            format!("{xkey} (log scale; {xkey} = 0 at the tick 0, one decade below the smallest value)")
        } else {
            format!("{xkey} (log scale)")
        }
    }
}

impl Panel {
    /// The panel's legend: its lines, and what a hollow mark means where it has marks.
    fn legend(&self) -> Vec<(String, RGBColor, crate::plot::Swatch)> {
        use crate::plot::Swatch;
        let swatch = if self.count { Swatch::Dot } else { Swatch::Line(2) };
        let mut entries: Vec<(String, RGBColor, Swatch)> =
            self.lines.iter().map(|(w, c, _)| (w.clone(), *c, swatch)).collect();
        if let Some((_, c, _)) = self.lines.first().filter(|_| self.marks.iter().any(Option::is_some)) {
            entries.push(("hollow, k/n: the median of the k of n switches detected".into(), *c, Swatch::Dot));
        }
        entries
    }

    /// The y axis's range and its number of labels: a far point above the cap, none below 0 for
    /// a quantity never negative, whole numbers with at most 8 integral ticks.
    fn y_range(&self) -> (f64, f64, usize) {
        let values = || self.lines.iter().flat_map(|l| l.2.iter().flatten().copied());
        let cap = far_cap(values());
        let (lo, hi) = crate::plot::bounds(values().filter(|v| cap.is_none_or(|c| *v <= c)));
        let hi = cap.map_or(hi, |c| c * 1.15);
        // A quantity that is never negative (a delay, a count, a rate) gets no negative axis.
        let lo = if values().all(|v| v >= 0.0) { lo.max(0.0) } else { lo };
        if self.integer {
            let (a, b) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
            let span = (b - a) as usize;
            (a, b, (span / span.div_ceil(8).max(1)) + 1)
        } else {
            (lo, hi, 10)
        }
    }
}

/// Line `line` of `panel` on its chart: points on stems for a count, else runs of consecutive
/// points (the step from x = 0 dashed); a point above the axis as a triangle on its top edge
/// with its value; the first line's marks as hollow points with their words.
fn draw_line<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<LogCoord<f64>, plotters::coord::types::RangedCoordf64>>,
    panel: &Panel,
    line: usize,
    xs: &[f64],
    ax: &LogX,
    (lo, hi): (f64, f64),
) -> Result<(), crate::plot::DrawError> {
    let font: TextStyle = ("sans-serif", 12).into_font().into();
    let (_, c, values) = &panel.lines[line];
    let pts: Vec<Option<(f64, f64, f64)>> =
        values.iter().zip(xs).map(|(v, &x)| v.map(|v| (x, ax.place(x), v))).collect();
    let near = |p: &(f64, f64, f64)| p.2 <= hi;
    if panel.count {
        for &(_, x, v) in pts.iter().flatten().filter(|p| near(p)) {
            chart.draw_series(LineSeries::new([(x, lo.max(0.0)), (x, v)], c.stroke_width(1)))?;
        }
    } else {
        // Runs of consecutive points within the axis; the step from x = 0 dashed.
        for pair in pts.windows(2) {
            let (Some(a), Some(b)) = (pair[0], pair[1]) else { continue };
            if !near(&a) || !near(&b) {
                continue;
            }
            let seg = [(a.1, a.2), (b.1, b.2)];
            if a.0 == 0.0 || b.0 == 0.0 {
                chart.draw_series(DashedLineSeries::new(seg, 5, 4, c.stroke_width(2)))?;
            } else {
                chart.draw_series(LineSeries::new(seg, c.stroke_width(2)))?;
            }
        }
    }
    for (i, p) in pts.iter().enumerate() {
        let Some(p) = *p else { continue };
        let mark = if line == 0 { panel.marks.get(i).cloned().flatten() } else { None };
        if !near(&p) {
            chart.draw_series([TriangleMarker::new((p.1, hi), 6, c.filled())])?;
            chart.draw_series([EmptyElement::at((p.1, hi))
                + Text::new(
                    format!("{} ↑", crate::plot::sci(p.2)),
                    (if ax.right_side(p.1) { -78 } else { 8 }, 4),
                    font.color(c),
                )])?;
        } else if let Some(words) = mark {
            chart.draw_series([Circle::new((p.1, p.2), 4, c.stroke_width(2))])?;
            chart.draw_series([EmptyElement::at((p.1, p.2)) + Text::new(words, (-12, -18), font.color(c))])?;
        } else {
            chart.draw_series([Circle::new((p.1, p.2), 4, c.filled())])?;
        }
    }
    Ok(())
}

/// Where a panel's axis ends when its largest value lies more than ten times above the next
/// largest (`None`: the axis holds every value): that next largest. One far point only — two or
/// more far values are the panel's data (a delay that grows near a boundary), not an outlier.
fn far_cap(values: impl Iterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = values.filter(|v| v.is_finite() && *v > 0.0).collect();
    v.sort_by(|a, b| b.total_cmp(a));
    (v.len() >= 3 && v[0] > 10.0 * v[1]).then(|| v[1])
}

/// Noise sweeps of agents trained at different `k_BT` side by side (one line per training noise,
/// the same test `k_BT` on the x axis): the detecting agents' missed switches and reward per step
/// in the figure; the CSV adds the contexts opened and the friction specialists' reward per step
/// (athermal dry contact: the same for every training noise). `runs` are `(training k_BT, the
/// run's noise rows)`; writes `noise-trained.svg` and `noise-trained.csv` into `dir`.
pub fn compare_noise(dir: &Path, runs: &[(f64, Vec<NoiseRow>)]) -> Result<(), ExperimentError> {
    let Some((_, first)) = runs.first() else {
        return Err(ExperimentError::NoRunToCompare);
    };
    let xs: Vec<f64> = first.iter().map(|r| r.kt).collect();
    if let Some((kt, _)) = runs.iter().find(|(_, rows)| rows.iter().map(|r| r.kt).collect::<Vec<_>>() != xs) {
        return Err(ExperimentError::NoiseSweepsDiffer { kt: *kt });
    }
    let reward = |r: &NoiseRow, kind: &str| r.reward_per_step.iter().find(|(k, _)| k == kind).map(|(_, v)| *v);
    let mut csv = String::from(
        "train_kt,kt,switches,missed,contexts_opened,reward_per_step_cd,reward_per_step_friction_specialist\n",
    );
    for (train, rows) in runs {
        for r in rows {
            let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
            let _ = writeln!(
                csv,
                "{train},{},{},{},{},{},{}",
                r.kt,
                r.detection.switches,
                r.detection.missed,
                r.detection.contexts_opened,
                cell(reward(r, "cd")),
                cell(reward(r, "friction_specialist"))
            );
        }
    }
    write_atomic(&dir.join("noise-trained.csv"), csv.as_bytes())?;
    crate::plot::register_font();
    // The noise-free agents in the detecting agent's blue, the noisier the training the darker.
    let shade = |i: usize| {
        let t = i as f64 / runs.len().max(2).saturating_sub(1) as f64;
        let (a, b) = ((110.0, 170.0, 240.0), (10.0, 30.0, 90.0));
        RGBColor((a.0 + t * (b.0 - a.0)) as u8, (a.1 + t * (b.1 - a.1)) as u8, (a.2 + t * (b.2 - a.2)) as u8)
    };
    let name = |kt: f64| {
        if kt == 0.0 {
            "trained without noise".to_string()
        } else {
            format!("trained at k_BT = {}", crate::plot::sci(kt))
        }
    };
    let switches = first.first().map_or(0, |r| r.detection.switches);
    let line = |f: &dyn Fn(&NoiseRow) -> Option<f64>| -> Vec<(String, RGBColor, Vec<Option<f64>>)> {
        runs.iter().enumerate().map(|(i, (kt, rows))| (name(*kt), shade(i), rows.iter().map(f).collect())).collect()
    };
    let panels = [
        Panel {
            y: format!("missed switches (of {switches})"),
            lines: line(&|r| Some(r.detection.missed as f64)),
            integer: true,
            count: true,
            ..Panel::default()
        },
        Panel {
            y: "detecting agent: reward per step (L)".into(),
            lines: line(&|r| reward(r, "cd")),
            ..Panel::default()
        },
    ];
    draw_sweep(
        dir,
        "noise-trained.svg",
        "Study — agents trained in noise: detection and locomotion against the test's k_BT",
        "Detecting agents of every seed pooled; reward per step: mean over seeds and test steps. One line per training k_BT.",
        "test k_BT",
        &xs,
        &panels,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One far point (the ε sweep's CUSUM prediction of 2·10⁷ steps) ends the axis at the next
    /// largest value; values within ten times of each other keep the whole range.
    #[test]
    fn a_far_point_caps_the_axis_at_the_next_largest() {
        assert_eq!(far_cap([1.0, 2.0, 3.0, 2e7].into_iter()), Some(3.0));
        assert_eq!(far_cap([1.0, 2.0, 30.0].into_iter()), Some(2.0));
        assert_eq!(far_cap([1.0, 2.0, 3.0, 25.0].into_iter()), None);
        assert_eq!(far_cap([6.0, 6.0, 103.0, 139.5].into_iter()), None, "two far values are data");
        assert_eq!(far_cap([1.0, 2e7].into_iter()), None, "two values: neither is the odd one");
    }

    /// A median delay that rests on some of the switches says how many.
    #[test]
    fn a_median_on_few_detections_is_marked() {
        let d = |missed| DetectionColumns { switches: 50, missed, ..DetectionColumns::default() };
        let cols = [d(0), d(45), d(50)];
        assert_eq!(detected_marks(cols.iter()), [None, Some("5/50".into()), None]);
    }
}
