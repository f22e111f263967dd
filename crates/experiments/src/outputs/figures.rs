//! The figures of a reproduction, drawn from an output folder's CSV files only (so that
//! `cargo xtask figures` can redraw them without training). Every agent kind has one colour in
//! every figure ([`crate::kinds::colour_of`]); each figure's note says what its lines and bands
//! are and over how many seeds; legends sit in their own strip under the charts.
//!
//! * `fig3a.svg` — training episode reward (stochastic policy) against episode, one panel per
//!   training medium with its own scale: each kind's episodes in that medium, the mean over seeds
//!   of a moving average over `switch_every_episodes / 5` of them, min–max over seeds shaded
//!   (a kind whose seeds split into groups — a failed seed, two modes — seed by seed instead,
//!   thin lines: a mean would draw a state no seed is in);
//! * `fig3b.svg`, `fig3c.svg`, … — arm lengths of the first detecting agent's deterministic gait
//!   in each training medium (the paper: the fluid and friction);
//! * `<test>.svg` (`fig4a`, `fig4b`, `fig5`, …) — above, centroid displacement in the test
//!   schedule, mean over seeds with min–max shaded (or seed by seed, as in Fig 3a), the periods
//!   of every medium but the first
//!   shaded, the first detecting agent's detections marked; below, the paired difference
//!   *detecting − X* for every other kind X, seed by seed, its mean over seeds with the pointwise
//!   95 % Student-t interval shaded.
//!
//! The study's figure is the study's own ([`crate::studies::StudyOutcome::draw`]).

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;

use super::csv::{EpisodeRow, GaitRow, TraceRow, gait_file};
use crate::ExperimentError;
use crate::config::Experiment;
use crate::jobs::AgentKind;
use crate::plot::Axes;
use crate::plot::{
    Banded, Swatch, bounds, header, legend_height, legend_strip, mean_band, moving_average, read_csv, svg, t_band,
};

/// Width of every figure, pixels.
const WIDTH: u32 = 960;

/// `(kind, legend, colour)` of every agent kind of `exp`, in report order.
fn kinds(exp: &Experiment) -> Vec<(String, String, RGBColor)> {
    let media: Vec<&str> = exp.training_media().iter().map(|&m| exp.media()[m].name.as_str()).collect();
    AgentKind::all(exp).iter().map(|k| (k.name(), k.legend(), k.colour(&media))).collect()
}

/// Per kind, per seed index: the values of the rows.
type PerSeed = BTreeMap<String, BTreeMap<usize, Vec<f64>>>;

fn per_seed<R>(rows: &[R], key: impl Fn(&R) -> Option<(&str, usize)>, value: impl Fn(&R) -> f64) -> PerSeed {
    let mut m: PerSeed = BTreeMap::new();
    for r in rows {
        if let Some((k, s)) = key(r) {
            m.entry(k.to_string()).or_default().entry(s).or_default().push(value(r));
        }
    }
    m
}

/// Whether seeds with these final values split into two groups — the largest gap between
/// consecutive sorted values wider than half their range (a failed seed, or two modes) — so that
/// a mean with a min–max band would show a state no seed is in. Such a kind is drawn seed by
/// seed.
///
fn splits(finals: &[f64]) -> bool {
    let mut v: Vec<f64> = finals.iter().copied().filter(|x| x.is_finite()).collect();
    if v.len() < 3 {
        return false;
    }
    v.sort_by(f64::total_cmp);
    let range = v[v.len() - 1] - v[0];
    let gap = v.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    range > 0.0 && gap > 0.5 * range
}

/// A kind's lines: its mean over seeds with the min–max band, or — when its seeds split
/// ([`splits`], judged on each seed's last value) — one thin line per seed.
fn kind_lines(per_seed: &[Vec<f64>], colour: RGBColor) -> (Vec<Banded>, bool) {
    let finals: Vec<f64> = per_seed.iter().filter_map(|s| s.last().copied()).collect();
    if splits(&finals) {
        (per_seed.iter().map(|s| Banded::of_steps(&mean_band(std::slice::from_ref(s)), colour, 1)).collect(), true)
    } else {
        (vec![Banded::of_steps(&mean_band(per_seed), colour, 2)], false)
    }
}

/// The words a note adds for the kinds drawn seed by seed (the legend's colours say which).
fn split_words(split: &[String], what: &str) -> String {
    if split.is_empty() {
        String::new()
    } else {
        format!(" Thin lines: seed by seed, for the {} {what} whose seeds split into groups.", split.len())
    }
}

/// "over 5 seeds" / "one seed".
fn seeds_words(n: usize) -> String {
    if n == 1 { "one seed".into() } else { format!("{n} seeds") }
}

fn draw_fig3a(dir: &Path, window: usize, exp: &Experiment) -> Result<(), ExperimentError> {
    let rows: Vec<EpisodeRow> = read_csv(&dir.join("fig3a.csv"))?;
    let kinds = kinds(exp);
    let media: Vec<&str> = exp.training_media().iter().map(|&m| exp.media()[m].name.as_str()).collect();
    let seeds = rows.iter().map(|r| r.seed).collect::<std::collections::BTreeSet<_>>().len();
    // One panel per training medium: each kind's episodes in it, x = the episode's index.
    let panels: Vec<(&str, Vec<Banded>, f64, Vec<String>)> = media
        .iter()
        .map(|&m| {
            let x = per_seed(&rows, |r| (r.medium == m).then_some((r.kind.as_str(), r.seed)), |r| r.episode as f64);
            let y = per_seed(&rows, |r| (r.medium == m).then_some((r.kind.as_str(), r.seed)), |r| r.reward);
            let mut split = vec![];
            let bands: Vec<Banded> = kinds
                .iter()
                .filter_map(|(k, l, c)| {
                    let (xs, ys) = (x.get(k)?, y.get(k)?);
                    let first_x = xs.values().next()?.clone();
                    let smoothed: Vec<Vec<f64>> = ys.values().map(|v| moving_average(v, window)).collect();
                    let (mut lines, by_seed) = kind_lines(&smoothed, *c);
                    if by_seed {
                        split.push(l.clone());
                    }
                    for b in &mut lines {
                        for p in &mut b.points {
                            p.0 = first_x.get(p.0 as usize).copied().unwrap_or(p.0);
                        }
                    }
                    Some(lines)
                })
                .flatten()
                .collect();
            let n = rows.iter().map(|r| r.episode + 1).max().unwrap_or(1) as f64;
            (m, bands, n, split)
        })
        .collect();
    let legend: Vec<(String, RGBColor, Swatch)> = kinds
        .iter()
        .filter(|(k, _, _)| rows.iter().any(|r| &r.kind == k))
        .map(|(_, l, c)| (l.clone(), *c, Swatch::Line(2)))
        .collect();
    let lh = legend_height(&legend, WIDTH);
    let panel_h = 300;
    let path = dir.join("fig3a.svg");
    let mut split: Vec<String> = vec![];
    for (m, _, _, s) in &panels {
        split.extend(s.iter().map(|k| format!("{k} in {m}")));
    }
    let note = format!(
        "Stochastic policy during training. Lines: mean over {} of a moving mean of {window} episodes in that medium; bands: min–max over seeds.{}",
        seeds_words(seeds),
        split_words(&split, "curves (a kind in a medium)")
    );
    svg(&path, (WIDTH, 56 + panel_h * panels.len() as u32 + lh), |root| {
        let body = header(&root, "Fig 3a: training episode reward, one panel per medium", &note)?;
        let (charts, legend_area) = body.split_vertically(panel_h * panels.len() as u32);
        let areas = charts.split_evenly((panels.len(), 1));
        for ((m, bands, n, _), area) in panels.iter().zip(&areas) {
            let (lo, hi) = bounds(bands.iter().flat_map(|b| b.points.iter().flat_map(|p| [p.2, p.3])));
            let description = exp.medium_index(m).map_or(m.to_string(), |i| exp.media()[i].description.clone());
            let caption = format!("episodes in {description}");
            let axes = Axes::new("training episode", "reward per episode (L)", (42, 70)).captioned(&caption);
            let mut chart = axes.chart(area, 0.0..*n, lo..hi)?;
            crate::plot::draw_banded(&mut chart, bands)?;
        }
        legend_strip(&legend_area, &legend)
    })
}

/// Colours of the arm lengths in a gait figure (none is an agent kind's).
const ARM_COLOURS: [RGBColor; 4] =
    [RGBColor(20, 20, 20), RGBColor(230, 120, 160), RGBColor(150, 150, 150), RGBColor(170, 170, 60)];

fn draw_gait(dir: &Path, file: &str, title: &str, dt: f64) -> Result<(), ExperimentError> {
    let rows: Vec<GaitRow> = GaitRow::read(&dir.join(format!("{file}.csv")))?;
    let first_seed = rows.iter().filter(|r| r.kind == crate::kinds::CD_NAME).map(|r| r.seed).min();
    let rows: Vec<&GaitRow> =
        rows.iter().filter(|r| r.kind == crate::kinds::CD_NAME && Some(r.seed) == first_seed).collect();
    let n = rows.iter().map(|r| r.step).max().unwrap_or(1) as f64;
    let (lo, hi) = bounds(rows.iter().flat_map(|r| r.arms.iter().copied()));
    let k = rows.first().map_or(0, |r| r.arms.len());
    let legend: Vec<(String, RGBColor, Swatch)> = (0..k)
        .map(|i| (format!("arm {} length L{}", i + 1, i + 1), ARM_COLOURS[i % ARM_COLOURS.len()], Swatch::Line(2)))
        .collect();
    let lh = legend_height(&legend, WIDTH);
    let path = dir.join(format!("{file}.svg"));
    let note = format!(
        "Deterministic policy of the first detecting agent (seed {}), from the first scoring state; one action step is Δt = {dt}.",
        first_seed.unwrap_or(0)
    );
    svg(&path, (WIDTH, 56 + 340 + lh), |root| {
        let body = header(&root, title, &note)?;
        let (chart_area, legend_area) = body.split_vertically(340);
        let axes = Axes::new("action step", "arm length (L)", (42, 70));
        let mut chart = axes.chart(&chart_area, 0.0..n, lo.min(0.6)..hi.max(1.0))?;
        for pick in 0..k {
            let color = ARM_COLOURS[pick % ARM_COLOURS.len()];
            chart.draw_series(LineSeries::new(
                rows.iter().map(|r| (r.step as f64, r.arms[pick])),
                color.stroke_width(2),
            ))?;
        }
        legend_strip(&legend_area, &legend)
    })
}

/// The detecting agent (the first kind) − each other kind, seed by seed (the seeds both kinds
/// have): the mean and pointwise 95 % t band per step, in the other kind's colour.
fn differences(series: &PerSeed, kinds: &[(String, String, RGBColor)]) -> Vec<Banded> {
    match series.get(crate::kinds::CD_NAME) {
        None => vec![],
        Some(cd) => kinds
            .iter()
            .skip(1)
            .filter_map(|(k, _, c)| {
                let other = series.get(k)?;
                let diffs: Vec<Vec<f64>> = cd
                    .iter()
                    .filter_map(|(s, a)| Some(a.iter().zip(other.get(s)?).map(|(a, b)| a - b).collect()))
                    .collect();
                (!diffs.is_empty()).then(|| Banded::of_steps(&t_band(&diffs), *c, 2))
            })
            .collect(),
    }
}

/// A period of a medium: its `[start, end)` steps and its shade (colour and name).
type Period = (usize, usize, Option<(RGBColor, &'static str)>);

/// The periods of every medium but the first in the first seed's rows, as `[start, end)` step
/// ranges with the medium's shade; none for a test in one medium throughout.
fn periods(first: &[&TraceRow], exp: &Experiment) -> Vec<Period> {
    let shade =
        |m: &str| exp.medium_index(m).filter(|&i| i > 0).map(|i| crate::plot::medium_shade(&exp.media()[i].medium));
    let mut periods = vec![];
    let mut start: Option<(usize, &str)> = None;
    for r in first {
        if let Some((s, m)) = start.filter(|(_, m)| *m != r.medium) {
            periods.push((s, r.step, shade(m)));
            start = None;
        }
        if start.is_none() && shade(&r.medium).is_some() {
            start = Some((r.step, r.medium.as_str()));
        }
    }
    if let Some((s, m)) = start {
        periods.push((s, first.len(), shade(m)));
    }
    // A test in one medium throughout has no periods to tell apart: nothing shaded.
    if first.iter().all(|r| first.first().is_some_and(|f| f.medium == r.medium)) {
        periods.clear();
    }
    periods
}

fn draw_trace(dir: &Path, file: &str, title: &str, exp: &Experiment) -> Result<(), ExperimentError> {
    let rows: Vec<TraceRow> = read_csv(&dir.join(format!("{file}.csv")))?;
    let kinds = kinds(exp);
    let series = per_seed(&rows, |r| Some((r.kind.as_str(), r.seed)), |r| r.displacement);
    let first_seed = rows.iter().filter(|r| r.kind == crate::kinds::CD_NAME).map(|r| r.seed).min();
    let first: Vec<&TraceRow> =
        rows.iter().filter(|r| r.kind == crate::kinds::CD_NAME && Some(r.seed) == first_seed).collect();
    let seeds = series.get(crate::kinds::CD_NAME).map_or(0, BTreeMap::len);
    let mut split = vec![];
    let top: Vec<Banded> = kinds
        .iter()
        .filter_map(|(k, l, c)| {
            let s: Vec<Vec<f64>> = series.get(k)?.values().cloned().collect();
            let (lines, by_seed) = kind_lines(&s, *c);
            if by_seed {
                split.push(l.clone());
            }
            Some(lines)
        })
        .flatten()
        .collect();
    let bottom = differences(&series, &kinds);
    let n = top.iter().flat_map(|b| b.points.last().map(|p| p.0 + 1.0)).fold(1.0, f64::max);
    let periods = periods(&first, exp);
    let mut legend: Vec<(String, RGBColor, Swatch)> = kinds
        .iter()
        .filter(|(k, _, _)| series.contains_key(k))
        .map(|(_, l, c)| (l.clone(), *c, Swatch::Line(2)))
        .collect();
    for m in exp.media().iter().skip(1) {
        if !periods.is_empty() && first.iter().any(|r| r.medium == m.name) {
            legend.push((
                format!("period in {}", m.description),
                crate::plot::medium_shade(&m.medium).0,
                Swatch::Shade,
            ));
        }
    }
    legend.push((
        format!("detection (detecting agent, seed {})", first_seed.unwrap_or(0)),
        kinds[0].2,
        Swatch::Triangle,
    ));
    let lh = legend_height(&legend, WIDTH);
    let note = format!(
        "Top: mean over {} with min–max shaded.{} Bottom: detecting − other kind (in the other kind's colour), seed by seed; mean, pointwise 95 % t interval shaded.",
        seeds_words(seeds),
        split_words(&split, "kinds")
    );
    let (top_h, bottom_h) = (400u32, 260u32);
    let path = dir.join(format!("{file}.svg"));
    svg(&path, (WIDTH, 56 + top_h + bottom_h + lh), |root| {
        let body = header(&root, title, &note)?;
        let (charts, legend_area) = body.split_vertically(top_h + bottom_h);
        let (upper, lower) = charts.split_vertically(top_h);
        let (lo, hi) = bounds(top.iter().flat_map(|b| b.points.iter().flat_map(|p| [p.2, p.3])));
        let axes = Axes::new("action step", "centroid displacement (L)", (42, 70));
        let mut chart = axes.chart(&upper, 0.0..n, lo..hi)?;
        chart.draw_series(periods.iter().filter_map(|&(a, b, shade)| {
            shade.map(|(c, _)| Rectangle::new([(a as f64, lo), (b as f64, hi)], c.filled()))
        }))?;
        crate::plot::draw_banded(&mut chart, &top)?;
        let blue = kinds[0].2;
        chart.draw_series(
            first
                .iter()
                .filter(|r| r.event != "none")
                .map(|r| TriangleMarker::new((r.step as f64, r.displacement), 5, blue.filled())),
        )?;
        let (dlo, dhi) = bounds(bottom.iter().flat_map(|b| b.points.iter().flat_map(|p| [p.2, p.3])).chain([0.0]));
        let axes = Axes::new("action step", "detecting − other (L)", (42, 70));
        let mut diff = axes.chart(&lower, 0.0..n, dlo..dhi)?;
        diff.draw_series(periods.iter().filter_map(|&(a, b, shade)| {
            shade.map(|(c, _)| Rectangle::new([(a as f64, dlo), (b as f64, dhi)], c.filled()))
        }))?;
        diff.draw_series(std::iter::once(PathElement::new(vec![(0.0, 0.0), (n, 0.0)], BLACK.stroke_width(1))))?;
        crate::plot::draw_banded(&mut diff, &bottom)?;
        legend_strip(&legend_area, &legend)
    })
}

/// Draw every figure of the experiment's runs in `dir` (Figs 3a, the gaits and the tests).
pub fn draw(dir: &Path, exp: &Experiment) -> Result<(), ExperimentError> {
    draw_fig3a(dir, (exp.switch_every_episodes() as usize / 5).max(1), exp)?;
    for (p, &m) in exp.training_media().iter().enumerate() {
        let file = gait_file(p);
        let def = &exp.media()[m];
        let verb = match def.medium {
            microbot_physics::Medium::Viscous => "swimming ",
            microbot_physics::Medium::Friction { .. } => "crawling ",
            _ => "",
        };
        let title = format!("Fig 3{}: {verb}gait (detecting agent, {})", &file[4..], def.description);
        draw_gait(dir, &file, &title, exp.params().dt())?;
    }
    for t in exp.tests() {
        draw_trace(dir, &t.name, &t.title, exp)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed seed or two modes split the seeds; a spread without a gap does not, nor do two
    /// seeds or equal values.
    #[test]
    fn seeds_split_where_a_gap_is_wider_than_half_the_range() {
        assert!(splits(&[22.05, 22.05, 5.92, 22.12, 22.08]), "the oracle's failed seed");
        assert!(splits(&[-19.6, 3.2, -19.7, 3.1, 3.2]), "two modes");
        assert!(!splits(&[20.1, 20.6, 21.0, 20.3, 20.8]));
        assert!(!splits(&[1.0, 9.0]) && !splits(&[2.0, 2.0, 2.0]));
        let (lines, by_seed) = kind_lines(&[vec![0.0, 1.0], vec![0.0, 1.1], vec![0.0, 9.0]], BLACK);
        assert!(by_seed && lines.len() == 3 && lines.iter().all(|l| l.width == 1));
        let (lines, by_seed) = kind_lines(&[vec![0.0, 1.0], vec![0.0, 2.0], vec![0.0, 3.0], vec![0.0, 4.0]], BLACK);
        assert!(!by_seed && lines.len() == 1 && lines[0].width == 2);
    }
}
