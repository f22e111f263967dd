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
pub(super) struct Panel {
    pub(super) y: String,
    pub(super) lines: Vec<(String, RGBColor, Vec<Option<f64>>)>,
    /// The quantity is a whole number (steps, counts): integer ticks only.
    pub(super) integer: bool,
}

/// The delay panel of a detection sweep: the measured median delay beside CUSUM's `h / D`.
pub(super) fn delay_panel(measured: Vec<Option<f64>>, predicted: Vec<Option<f64>>) -> Panel {
    Panel {
        y: "detection delay (action steps)".into(),
        lines: vec![
            ("median delay (measured)".into(), crate::plot::CD_COLOUR, measured),
            ("CUSUM prediction h / D".into(), RGBColor(120, 120, 120), predicted),
        ],
        integer: false,
    }
}

/// The two panels every detection sweep draws from the detecting agents' pooled detection
/// figures: switches missed (of all switches) and false alarms per 10⁴ steps (its legend
/// `alarms`).
pub(super) fn miss_and_alarm_panels<'a>(
    detection: impl Iterator<Item = &'a DetectionColumns> + Clone,
    alarms: &str,
) -> [Panel; 2] {
    let blue = crate::plot::CD_COLOUR;
    let switches = detection.clone().next().map_or(0, |d| d.switches);
    [
        Panel {
            y: format!("missed switches (of {switches})"),
            lines: vec![("switches missed".into(), blue, detection.clone().map(|d| Some(d.missed as f64)).collect())],
            integer: true,
        },
        Panel {
            y: "false alarms per 10⁴ steps".into(),
            lines: vec![(
                alarms.into(),
                blue,
                detection.map(|d| Some(d.false_alarms_per_1e4).filter(|v| v.is_finite())).collect(),
            )],
            integer: false,
        },
    ]
}

/// A sweep's figure: one panel per quantity stacked over a shared logarithmic x axis (a swept 0
/// is drawn one decade below the smallest positive value, as the x label says), the legend of
/// each panel in its own strip.
pub(super) fn draw_sweep(
    dir: &Path,
    file: &str,
    title: &str,
    note: &str,
    xkey: &str,
    xs: &[f64],
    panels: &[Panel],
) -> Result<(), ExperimentError> {
    use crate::plot::{Swatch, header, legend_height, legend_strip, sci, tick};
    let path = dir.join(file);
    let smallest = xs.iter().copied().filter(|x| *x > 0.0).fold(f64::INFINITY, f64::min);
    let smallest = if smallest.is_finite() { smallest } else { 1.0 };
    let zero_at = 10f64.powf(smallest.log10().floor() - 1.0);
    let place = |x: f64| if x > 0.0 { x } else { zero_at };
    let (x0, x1) = (
        xs.iter().map(|&x| place(x)).fold(f64::INFINITY, f64::min) / 2.0,
        xs.iter().map(|&x| place(x)).fold(f64::NEG_INFINITY, f64::max) * 2.0,
    );
    let (x0, x1) = if x0.is_finite() && x1 > x0 { (x0, x1) } else { (0.1, 10.0) };
    let x_desc = if xs.contains(&0.0) {
        format!("{xkey} (log scale; {xkey} = 0 drawn at {})", sci(zero_at))
    } else {
        format!("{xkey} (log scale)")
    };
    let width = 960u32;
    let chart_h = 230u32;
    let legends: Vec<Vec<(String, RGBColor, Swatch)>> =
        panels.iter().map(|p| p.lines.iter().map(|(w, c, _)| (w.clone(), *c, Swatch::Line(2))).collect()).collect();
    let heights: Vec<u32> = legends.iter().map(|l| chart_h + legend_height(l, width)).collect();
    svg(&path, (width, 56 + heights.iter().sum::<u32>()), |root| {
        let mut rest = header(&root, title, note)?;
        for ((panel, legend), h) in panels.iter().zip(&legends).zip(&heights) {
            let (area, below) = rest.split_vertically(*h);
            rest = below;
            let (chart_area, legend_area) = area.split_vertically(chart_h);
            let values = || panel.lines.iter().flat_map(|l| l.2.iter().flatten().copied());
            let (lo, hi) = crate::plot::bounds(values());
            // A quantity that is never negative (a delay, a count, a rate) gets no negative axis.
            let lo = if values().all(|v| v >= 0.0) { lo.max(0.0) } else { lo };
            // Whole numbers: the range on whole numbers and at most 8 ticks, all integral.
            let (lo, hi, labels) = if panel.integer {
                let (a, b) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
                let span = (b - a) as usize;
                (a, b, (span / span.div_ceil(8).max(1)) + 1)
            } else {
                (lo, hi, 10)
            };
            let mut chart = ChartBuilder::on(&chart_area)
                .margin(10)
                .margin_right(30)
                .x_label_area_size(42)
                .y_label_area_size(70)
                .build_cartesian_2d((x0..x1).log_scale(), lo..hi)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(x_desc.as_str())
                .y_desc(panel.y.as_str())
                .x_label_formatter(&|x| sci(*x))
                .y_labels(labels)
                .y_label_formatter(&|y| if panel.integer && y.fract() != 0.0 { String::new() } else { tick(y) })
                .light_line_style(WHITE)
                .draw()
                .map_err(|e| e.to_string())?;
            for (_, c, values) in &panel.lines {
                let pts: Vec<(f64, f64)> =
                    values.iter().zip(xs).filter_map(|(v, &x)| Some((place(x), (*v)?))).collect();
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(|e| e.to_string())?;
            }
            legend_strip(&legend_area, legend)?;
        }
        Ok(())
    })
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
        },
        Panel { y: "detecting agent: reward per step (L)".into(), lines: line(&|r| reward(r, "cd")), integer: false },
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
