//! Figures and report, drawn from an output folder's CSV and JSON files only (so that
//! `cargo xtask figures` can redraw them without training).
//!
//! * `fig3a.svg` — training episode reward (stochastic policy) against episode: per kind, the
//!   mean over seeds of a moving average over `switch_every_episodes / 5` episodes, with the
//!   range over seeds shaded;
//! * `fig3b.svg`, `fig3c.svg` — arm lengths of the first detecting agent's deterministic gait in
//!   the fluid and on friction;
//! * `fig4a.svg`, `fig4b.svg`, `fig5.svg` — centroid displacement in the test schedules, mean
//!   over seeds (range shaded), friction periods in grey, the first detecting agent's detections
//!   marked;
//! * `REPORT.md` — the key numbers next to the paper's, and the figures.
//!
//! Text is laid out with an embedded DejaVu Sans (plotters' `ab_glyph`), so no system font is
//! needed.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use serde::Deserialize;

use crate::ExperimentError;
use crate::agent::AgentKind;
use crate::config::ExperimentConfig;
use crate::fsio::write_atomic;
use crate::outputs::{Delays, EpisodeRow, GaitRow, Spread, Summary, TraceRow};
use crate::records::Job;
use crate::records::Timing;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

const KINDS: [(&str, &str, RGBColor); 3] = [
    ("cd", "context detection", RGBColor(31, 90, 200)),
    ("viscous_specialist", "viscous only", RGBColor(40, 150, 60)),
    ("friction_specialist", "friction only", RGBColor(210, 50, 40)),
];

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
) -> Result<(), String> {
    for (i, band) in bands {
        let (_, label, color) = KINDS[*i];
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

fn draw_fig3a(dir: &Path, window: usize) -> Result<(), ExperimentError> {
    let rows: Vec<EpisodeRow> = read_csv(&dir.join("fig3a.csv"))?;
    let series = by_kind(&rows, |r| (r.kind.as_str(), r.seed), |r| r.reward);
    let bands: Vec<(usize, Band)> = KINDS
        .iter()
        .enumerate()
        .filter_map(|(i, (k, _, _))| {
            series.get(*k).map(|s| (i, mean_band(&s.iter().map(|v| moving_average(v, window)).collect::<Vec<_>>())))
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
        draw_bands(&mut chart, &bands, 1)?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}

fn draw_gait(dir: &Path, file: &str, title: &str) -> Result<(), ExperimentError> {
    let rows: Vec<GaitRow> = read_csv(&dir.join(format!("{file}.csv")))?;
    let first_seed = rows.iter().filter(|r| r.kind == "cd").map(|r| r.seed).min();
    let rows: Vec<&GaitRow> = rows.iter().filter(|r| r.kind == "cd" && Some(r.seed) == first_seed).collect();
    let n = rows.iter().map(|r| r.step).max().unwrap_or(1) as f64;
    let (lo, hi) = bounds(rows.iter().flat_map(|r| [r.l1, r.l2]));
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
        for (name, color, pick) in [("L1", RGBColor(31, 90, 200), 0), ("L2", RGBColor(230, 140, 20), 1)] {
            chart
                .draw_series(LineSeries::new(
                    rows.iter().map(|r| (r.step as f64, if pick == 0 { r.l1 } else { r.l2 })),
                    color.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)
    })
}

fn draw_trace(dir: &Path, file: &str, title: &str) -> Result<(), ExperimentError> {
    let rows: Vec<TraceRow> = read_csv(&dir.join(format!("{file}.csv")))?;
    let series = by_kind(&rows, |r| (r.kind.as_str(), r.seed), |r| r.displacement);
    let first_seed = rows.iter().filter(|r| r.kind == "cd").map(|r| r.seed).min();
    let first: Vec<&TraceRow> = rows.iter().filter(|r| r.kind == "cd" && Some(r.seed) == first_seed).collect();
    let bands: Vec<(usize, Band)> =
        KINDS.iter().enumerate().filter_map(|(i, (k, _, _))| series.get(*k).map(|s| (i, mean_band(s)))).collect();
    let n = bands.iter().map(|b| b.1.len()).max().unwrap_or(1) as f64;
    let (lo, hi) = bounds(bands.iter().flat_map(|b| b.1.iter().flat_map(|p| [p.1, p.2])));
    // Friction periods as [start, end) step ranges.
    let mut grey = vec![];
    let mut start = None;
    for r in &first {
        match (r.medium == "friction", start) {
            (true, None) => start = Some(r.step),
            (false, Some(s)) => {
                grey.push((s, r.step));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        grey.push((s, first.len()));
    }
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
            .x_desc("action step (grey: friction)")
            .y_desc("centroid displacement")
            .light_line_style(WHITE)
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(grey.iter().map(|&(a, b)| {
                Rectangle::new([(a as f64, lo), (b as f64, hi)], RGBColor(200, 200, 200).mix(0.5).filled())
            }))
            .map_err(|e| e.to_string())?;
        draw_bands(&mut chart, &bands, 2)?;
        let blue = KINDS[0].2;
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

fn spread(s: &Spread) -> String {
    if s.per_seed.len() > 1 { format!("{:.3} ± {:.3}", s.mean, s.std) } else { format!("{:.3}", s.mean) }
}

fn delays(d: &Delays) -> String {
    match (d.median, d.p95, d.max) {
        (Some(m), Some(p), Some(x)) => {
            format!("median {m}, p95 {p}, max {x} ({} switches, {} missed)", d.all.len() + d.missed, d.missed)
        }
        _ => format!("none detected ({} missed)", d.missed),
    }
}

/// Write `REPORT.md` from the saved summary, configuration and timing.
fn write_report(
    dir: &Path,
    s: &Summary,
    cfg: &ExperimentConfig,
    timing: Option<&Timing>,
) -> Result<(), ExperimentError> {
    let mut r = String::new();
    let _ = writeln!(r, "# Reproduction report — profile `{}`\n", s.label);
    if s.smoke {
        let _ = writeln!(
            r,
            "> **SMOKE RUN — not the paper's scale.** {} seed(s), {} training episodes per agent (the paper: 5 seeds, 2·10⁴ episodes). \
             The numbers below check the pipeline; they are not a reproduction.\n",
            s.seeds, s.episodes
        );
    }
    let _ = writeln!(
        r,
        "Zou et al., *Adaptive micro-locomotion in a dynamically changing environment via context detection*, CNSNS 2023.\n\
         Every number and figure below was produced by the run whose configuration is `config.toml` in this folder \
         ({} seeds per agent kind, {} training episodes of {} steps each, switching medium every {} episodes for the detecting agent). \
         Spreads are sample standard deviations over seeds.\n",
        s.seeds, s.episodes, cfg.training.episode_steps, cfg.training.switch_every_episodes
    );
    if let Some(t) = timing {
        let per_job: f64 = t.jobs.iter().map(|j| j.1).sum::<f64>() / t.jobs.len().max(1) as f64;
        let _ = writeln!(
            r,
            "**Wall time**: {:.1} min for everything on {} worker thread(s) ({} jobs, {:.0} s per job on average{}).\n",
            t.total_seconds / 60.0,
            t.threads,
            t.jobs.len(),
            per_job,
            if t.resumed.is_empty() {
                String::new()
            } else {
                format!("; {} jobs loaded from an earlier run", t.resumed.len())
            }
        );
    }
    let er = |k: &str| s.episode_reward.get(k).map(spread).unwrap_or_else(|| "—".into());
    let _ = writeln!(r, "## Key numbers\n\n| figure | quantity | paper | measured |\n|---|---|---|---|");
    let rows = [
        (
            "3a",
            "episode reward on friction, detecting agent (deterministic, 100 fixed states)",
            "≈ 2",
            er("cd_in_friction"),
        ),
        ("3a", "episode reward in the fluid, detecting agent", "≈ 0.1", er("cd_in_viscous")),
        ("3a", "episode reward, friction specialist on friction", "≈ 2", er("friction_specialist")),
        ("3a", "episode reward, fluid specialist in the fluid", "≈ 0.1", er("viscous_specialist")),
        (
            "3a",
            "episode reward, fluid specialist on friction",
            "< 0 (moves backwards)",
            er("viscous_specialist_in_friction"),
        ),
        (
            "3a",
            "episode reward, friction specialist in the fluid",
            "< 0 (moves backwards)",
            er("friction_specialist_in_viscous"),
        ),
        ("3a", "contexts created by the detecting agent", "2", format!("{:?}", s.contexts_created)),
        (
            "3a",
            "training steps acting with the medium's own context",
            "—",
            format!("{:.2} %", 100.0 * s.context_purity.mean),
        ),
        ("—", "detection delay, trained agents, Figs 4a/4b/5 (steps)", "3–7", delays(&s.detection_delay_steps)),
        (
            "—",
            "false alarms, trained agents",
            "—",
            format!("{} in {} stationary steps", s.false_alarms.count, s.false_alarms.stationary_steps),
        ),
        ("—", "detection delay during training (steps)", "3–7", delays(&s.training_detection_delay_steps)),
        (
            "—",
            "false alarms during training",
            "—",
            format!(
                "{} in {} stationary steps",
                s.training_false_alarms.count, s.training_false_alarms.stationary_steps
            ),
        ),
    ];
    for (f, q, p, m) in rows {
        let _ = writeln!(r, "| {f} | {q} | {p} | {m} |");
    }
    for (name, t, paper_v, paper_f) in [
        ("4a", &s.fig4a, "≈ 6", "≈ 2"),
        ("4b", &s.fig4b, "fluid specialist ends < 0", "> 1, smaller than in 4a"),
        ("5", &s.fig5, "> 1 (detecting agent ahead)", "> 1 (detecting agent ahead)"),
    ] {
        let _ = writeln!(
            r,
            "| {name} | final displacement: detecting / fluid specialist / friction specialist | — | {} / {} / {} |",
            spread(&t.cd),
            spread(&t.viscous_specialist),
            spread(&t.friction_specialist)
        );
        let ratio = |q: f64, specialist: &Spread| {
            if specialist.mean <= 0.0 { format!("{q:.2} (the specialist moves backwards)") } else { format!("{q:.2}") }
        };
        let _ = writeln!(
            r,
            "| {name} | detecting ÷ fluid specialist | {paper_v} | {} |",
            ratio(t.cd_over_viscous, &t.viscous_specialist)
        );
        let _ = writeln!(
            r,
            "| {name} | detecting ÷ friction specialist | {paper_f} | {} |",
            ratio(t.cd_over_friction, &t.friction_specialist)
        );
    }
    let _ = writeln!(
        r,
        "\nTraining rewards of the stochastic policy over the last {} episodes in each medium (the right end of Fig 3a):\n",
        cfg.training.switch_every_episodes
    );
    for (k, v) in &s.final_training_reward {
        let _ = writeln!(r, "- `{k}`: {}", spread(v));
    }
    let _ = writeln!(r, "\n## How the measured values compare\n");
    let check = |ok: bool| if ok { "agrees" } else { "differs" };
    let fr = s.episode_reward.get("cd_in_friction").map_or(f64::NAN, |v| v.mean);
    let vr = s.episode_reward.get("cd_in_viscous").map_or(f64::NAN, |v| v.mean);
    let _ = writeln!(
        r,
        "- Gait quality (Fig 3a): the detecting agent earns {fr:.2} per episode on friction and {vr:.3} in the fluid; the paper reports ≈ 2 and ≈ 0.1 — {} in order of magnitude and in the ≈ 20× ratio between media ({:.0}× here).",
        check((0.5..8.0).contains(&fr) && (0.03..0.3).contains(&vr)),
        fr / vr
    );
    let med = s.detection_delay_steps.median.unwrap_or(f64::NAN);
    let _ = writeln!(
        r,
        "- Detection (paper: 3–7 steps): median {med} steps after a switch — {}.",
        check((3.0..=7.0).contains(&med))
    );
    let _ = writeln!(
        r,
        "- Fig 4a: the detecting agent travels {:.2}× as far as the fluid specialist (paper ≈ 6) and {:.2}× the friction specialist (paper ≈ 2). The ratios depend on how far each specialist moves in the medium it was not trained for, which differs between our agents and the paper's (see the episode rewards of the specialists in the other medium above).",
        s.fig4a.cd_over_viscous, s.fig4a.cd_over_friction
    );
    let _ = writeln!(
        r,
        "- Fig 4b: the fluid specialist ends at {:.2} (paper: below zero) — {}.",
        s.fig4b.viscous_specialist.mean,
        check(s.fig4b.viscous_specialist.mean < 0.0)
    );
    for (name, t) in [("4b", &s.fig4b), ("5", &s.fig5)] {
        let ahead = t.cd.mean > t.viscous_specialist.mean && t.cd.mean > t.friction_specialist.mean;
        let _ = writeln!(
            r,
            "- Fig {name}: the detecting agent ends at {:.2}, the fluid specialist at {:.2}, the friction specialist at {:.2}; \
             the paper has the detecting agent ahead of both — {}.",
            t.cd.mean,
            t.viscous_specialist.mean,
            t.friction_specialist.mean,
            if ahead {
                "agrees".to_string()
            } else {
                let who = if t.friction_specialist.mean >= t.viscous_specialist.mean { "friction" } else { "fluid" };
                format!("differs: the {who} specialist ends ahead")
            }
        );
    }
    write_ablation(&mut r, s, cfg, timing);
    let _ = writeln!(r, "\n## Figures\n");
    for (f, cap) in [
        ("fig3a", "Fig 3a — training curves (moving mean, range over seeds shaded)"),
        ("fig3b", "Fig 3b — swimming gait of the detecting agent in the fluid"),
        ("fig3c", "Fig 3c — crawling gait of the detecting agent on friction"),
        ("fig4a", "Fig 4a — periodic switching (paper: 10 % friction)"),
        ("fig4b", "Fig 4b — periodic switching (paper: 50 % friction)"),
        ("fig5", "Fig 5 — non-periodic switching"),
    ] {
        let _ = writeln!(r, "**{cap}** (data: `{f}.csv`)\n\n![{cap}]({f}.svg)\n");
    }
    let _ = writeln!(
        r,
        "## Movies\n\nThe paper's supplementary movies, remade from the saved detecting agent of the first seed (`cd-s0`) \
         acting deterministically with its detector live (`microbot animate`). Animated SVG: they play in a browser (open the file \
         if the viewer shows a still). Positions come from the physics, interpolated within each step by sub-steps with the \
         step's rates; everything is true to scale (the scale is printed in each picture; Movie 1 is magnified 1.6×). Sphere \
         colour: blue in fluid, brown on the substrate; the red bar is the centroid's path since the start; the strip below \
         plots the centroid's displacement against time.\n"
    );
    for m in &crate::run::MOVIES {
        let _ = writeln!(r, "**{}** (`{}`, {} steps)\n\n![{}]({})\n", m.title, m.file, m.steps, m.title, m.file);
    }
    write_atomic(&dir.join("REPORT.md"), r.as_bytes())
}

/// The partial-model table: the detecting agent with each model (same seeds).
fn write_ablation(r: &mut String, s: &Summary, cfg: &ExperimentConfig, timing: Option<&Timing>) {
    if s.partial_models.is_empty() {
        return;
    }
    let _ = writeln!(
        r,
        "\n## Partial models\n\nThe detecting agent with each partial model of the reward `r ~ (L1, L2, dL1/dt, dL2/dt)`, \
         the same {} seed(s) (`{}` is the configured one; the others are `detection.ablation`). `ensemble` is learned from each \
         context's transitions; `polynomial` is a generic Bayesian linear regression; `kinematic` is a linear regression on \
         features that contain the friction law (median and maximum of the sphere velocities) — given physics, not learned. \
         False alarms are per 10⁴ stationary steps (outside the windows switch → detection). The cost is wall time inside \
         the detector during training, from `timing.json` (it differs between runs; everything else is exact).\n",
        s.seeds,
        cfg.detection.partial_model.label()
    );
    let _ = writeln!(
        r,
        "| model | contexts per seed | training delay median / p95 / max | missed (training) | false alarms / 10⁴ (training) \
         | test delay median / p95 / max | missed (tests) | false alarms / 10⁴ (tests) | reward fluid | reward friction \
         | Fig 4a | Fig 4b | Fig 5 | µs per step | fit s per job | share of job time |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let opt = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v}"));
    let per_1e4 = |f: &crate::outputs::FalseAlarms| 1e4 * f.count as f64 / f.stationary_steps.max(1) as f64;
    for m in &s.partial_models {
        let cost = timing.map(|t| {
            // A detecting job of this model: an ablation job names it, a main job uses the configured one.
            let of_model = |name: &str| {
                Job::from_name(name).is_some_and(|j| {
                    j.kind == AgentKind::ContextDetecting
                        && j.model.unwrap_or(cfg.detection.partial_model).label() == m.model
                })
            };
            let costs: Vec<_> = t.detectors.iter().filter(|(n, _)| of_model(n)).map(|(_, c)| *c).collect();
            let secs: f64 = t.jobs.iter().filter(|(n, _)| of_model(n)).map(|(_, s)| s).sum();
            let obs: u64 = costs.iter().map(|c| c.observations).sum();
            let det: f64 = costs.iter().map(|c| c.seconds).sum();
            let fit: f64 = costs.iter().map(|c| c.fit_seconds).sum();
            let n = costs.len().max(1) as f64;
            (1e6 * (det - fit) / obs.max(1) as f64, fit / n, det / secs.max(1e-9))
        });
        let (us, fit, share) = match cost {
            Some((us, fit, share)) if share.is_finite() && share > 0.0 => {
                (format!("{us:.1}"), format!("{fit:.1}"), format!("{:.1} %", 100.0 * share))
            }
            _ => ("—".into(), "—".into(), "—".into()),
        };
        let d = |x: &crate::outputs::Delays| format!("{} / {} / {}", opt(x.median), opt(x.p95), opt(x.max));
        let fd = |k: &str| m.final_displacement.get(k).map(spread).unwrap_or_else(|| "—".into());
        let _ = writeln!(
            r,
            "| `{}` | {:?} | {} | {} | {:.2} | {} | {} | {:.2} | {} | {} | {} | {} | {} | {us} | {fit} | {share} |",
            m.model,
            m.contexts_created,
            d(&m.training_detection_delay_steps),
            m.training_detection_delay_steps.missed,
            per_1e4(&m.training_false_alarms),
            d(&m.detection_delay_steps),
            m.detection_delay_steps.missed,
            per_1e4(&m.false_alarms),
            spread(&m.episode_reward_viscous),
            spread(&m.episode_reward_friction),
            fd("fig4a"),
            fd("fig4b"),
            fd("fig5"),
        );
    }
    let _ = writeln!(
        r,
        "\n`µs per step`: detector time minus fitting, per observed transition (predictions of every context's model, \
         the statistics, the models' online updates); `fit s per job`: seconds fitting ensembles per detecting job; \
         `share`: detector time over the jobs' wall time."
    );
}

/// Draw every SVG and write `REPORT.md` from the CSV/JSON files in `dir`.
pub fn draw_all(dir: &Path) -> Result<(), ExperimentError> {
    // Registering the same font twice is harmless (the map entry is kept).
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let summary: Summary = read_json(&dir.join("summary.json"))?;
    let cfg = ExperimentConfig::from_run_folder(dir)?;
    let timing: Option<Timing> = read_json(&dir.join("timing.json")).ok();
    draw_fig3a(dir, (cfg.training.switch_every_episodes as usize / 5).max(1))?;
    draw_gait(dir, "fig3b", "Fig 3b: swimming gait (detecting agent, viscous fluid)")?;
    draw_gait(dir, "fig3c", "Fig 3c: crawling gait (detecting agent, dry friction)")?;
    let e = &cfg.evaluation;
    draw_trace(
        dir,
        "fig4a",
        &format!("Fig 4a: periodic switching, {:.0}% friction", 100.0 * e.fig4a.friction_fraction),
    )?;
    draw_trace(
        dir,
        "fig4b",
        &format!("Fig 4b: periodic switching, {:.0}% friction", 100.0 * e.fig4b.friction_fraction),
    )?;
    draw_trace(dir, "fig5", "Fig 5: non-periodic switching")?;
    write_report(dir, &summary, &cfg, timing.as_ref())
}
