//! The crossing study: the agents through tests made of interface media (each sphere's contact
//! follows its position). Per test and detecting agent: when the first and the last sphere
//! crossed (the crossing's duration), the detector's events from the crossing's start (switches,
//! contexts opened), the delay from the crossing's end to the first switch to the context the
//! agent uses in the medium it entered, and the final displacement of every kind;
//! `crossing.csv` holds every step (displacement, acting context, spheres on the substrate), and
//! the figure draws it.
//!
//! Its schema (what `[study]` reads and the plan it checks into) is `schema.rs` beside this
//! file, compiled into the configuration's layer as [`crate::config::study::crossing`].

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use serde::Deserialize;
use serde_json::{Value, json};

use super::ReadError;
use super::{Findings, RowCells, RowReader, Study, TrainedAgents, columns_in, num, rows_of};
use crate::ExperimentError;
use crate::config::Experiment;
use crate::config::study::crossing::CrossingPlan;
use crate::fsio::write_atomic;
use crate::jobs::{AgentKind, JobResult};
use crate::plot::{bounds, read_csv, svg};

/// One detecting agent through one crossing test.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossingRow {
    /// The test.
    pub test: String,
    /// The detecting kind (`cd`, `adaptive`).
    pub kind: String,
    /// Seed index of the agent.
    pub seed: usize,
    /// `fluid→substrate` or `substrate→fluid`.
    pub direction: String,
    /// First step with a sphere in the other medium.
    pub crossing_start: Option<usize>,
    /// First step with every sphere in it.
    pub crossing_end: Option<usize>,
    /// `crossing_end − crossing_start`.
    pub crossing_steps: Option<i64>,
    /// The detector's events from the crossing's start: `switchK@step`, `newK@step`.
    pub detections_after_start: String,
    /// Contexts opened during the test.
    pub contexts_opened: usize,
    /// Steps from the crossing's end to the switch to the agent's own context of the medium
    /// entered.
    pub switch_to_own_context_after_end: Option<i64>,
    /// This detecting agent's final displacement (the column keeps the paper's agent's name).
    pub final_cd: f64,
    /// Each specialist's mean final displacement in the test (kind name, value).
    pub final_mean: Vec<(String, f64)>,
}

impl CrossingRow {
    /// The row's cells, in column order.
    pub fn cells(&self) -> RowCells {
        let opt = |v: Option<i64>| v.map_or(Value::Null, |v| json!(v));
        let mut row: RowCells = vec![
            ("test".into(), json!(self.test)),
            ("kind".into(), json!(self.kind)),
            ("seed".into(), json!(self.seed)),
            ("direction".into(), json!(self.direction)),
            ("crossing_start".into(), opt(self.crossing_start.map(|s| s as i64))),
            ("crossing_end".into(), opt(self.crossing_end.map(|s| s as i64))),
            ("crossing_steps".into(), opt(self.crossing_steps)),
            ("detections_after_start".into(), json!(self.detections_after_start)),
            ("contexts_opened".into(), json!(self.contexts_opened)),
            ("switch_to_own_context_after_end".into(), opt(self.switch_to_own_context_after_end)),
            ("final_cd".into(), num(self.final_cd)),
        ];
        for (k, v) in &self.final_mean {
            row.push((format!("final_{k}_mean"), num(*v)));
        }
        row
    }

    /// Read back from a row object of `summary.json`, the kinds named in `columns`.
    pub fn from_row(row: &Value, columns: &[String]) -> Result<Self, ReadError> {
        let r = RowReader(row);
        let step = |k: &str| r.opt_u64(k).map(|v| v.map(|v| v as usize));
        Ok(CrossingRow {
            test: r.text("test")?,
            // Rows written before the column existed are the detecting agent's.
            // A file written before other detecting kinds ran has the detecting agent's rows.
            kind: if row.get("kind").is_some() { r.text("kind")? } else { crate::kinds::CD_NAME.into() },
            seed: r.u64("seed")? as usize,
            direction: r.text("direction")?,
            crossing_start: step("crossing_start")?,
            crossing_end: step("crossing_end")?,
            crossing_steps: r.opt_i64("crossing_steps")?,
            detections_after_start: r.text("detections_after_start")?,
            contexts_opened: r.u64("contexts_opened")? as usize,
            switch_to_own_context_after_end: r.opt_i64("switch_to_own_context_after_end")?,
            final_cd: r.f64("final_cd")?,
            final_mean: columns
                .iter()
                .filter(|c| *c != "final_cd")
                .filter_map(|c| {
                    let k = c.strip_prefix("final_")?.strip_suffix("_mean")?;
                    Some(r.f64(c).map(|v| (k.to_string(), v)))
                })
                .collect::<Result<_, _>>()?,
        })
    }
}

impl Findings for Vec<CrossingRow> {
    fn x(&self) -> &str {
        "test"
    }

    fn cells(&self) -> Vec<RowCells> {
        self.iter().map(CrossingRow::cells).collect()
    }

    fn from_json(study: &Value) -> Result<Self, ReadError> {
        let columns = columns_in(study)?;
        rows_of(study)?.iter().map(|r| CrossingRow::from_row(r, &columns)).collect()
    }

    fn description(&self) -> &'static str {
        "crossing interfaces: each sphere's contact follows its position; per detecting agent, when the first and the last sphere crossed, the detector's events from then on (`switchK@step`, `newK@step`), and the steps from the crossing's end to the switch to the agent's own context of the medium entered"
    }

    fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        draw(dir, self)
    }
}

impl Study for CrossingPlan {
    const KIND: &'static str = "crossing";
    type Outcome = Vec<CrossingRow>;

    /// Writes `crossing.csv` (every step) beside the rows.
    fn run(&self, on: &TrainedAgents<'_>) -> Result<Vec<CrossingRow>, ExperimentError> {
        let tests: Vec<String> = self.tests.iter().map(|t| t.name.clone()).collect();
        write_atomic(&on.dir.join("crossing.csv"), steps_csv(on.results, &tests).as_bytes())?;
        Ok(rows(on.exp, on.results, &tests))
    }
}

/// Every step of the detecting agents (every kind of [`Role::Detecting`](crate::kinds::Role))
/// through the crossing tests: `test,kind,seed,step,displacement,context,on_substrate` (what
/// `study.svg` plots).
pub fn steps_csv(results: &[JobResult], tests: &[String]) -> String {
    let mut out = String::from("test,kind,seed,step,displacement,context,on_substrate\n");
    for test in tests {
        for r in results.iter().filter(|r| r.model.is_none() && r.kind.detects()) {
            let Some((_, tr)) = r.tests.iter().find(|t| &t.0 == test) else { continue };
            let kind = r.kind.name();
            for (k, ((x, c), s)) in tr.displacement.iter().zip(&tr.contexts).zip(&tr.on_substrate).enumerate() {
                let _ = writeln!(out, "{test},{kind},{},{k},{x},{c},{s}", r.seed_index);
            }
        }
    }
    out
}

/// The crossing study: from the runs' own traces (module documentation).
pub fn rows(exp: &Experiment, results: &[JobResult], tests: &[String]) -> Vec<CrossingRow> {
    let n = exp.spheres() as u8;
    let mut rows = vec![];
    for test in tests {
        let finals = |kind: &AgentKind| -> Vec<f64> {
            results
                .iter()
                .filter(|r| r.model.is_none() && r.kind == *kind)
                .filter_map(|r| r.tests.iter().find(|t| &t.0 == test))
                .map(|(_, tr)| tr.displacement.last().copied().unwrap_or(0.0) as f64)
                .collect()
        };
        for r in results.iter().filter(|r| r.model.is_none() && r.kind.detects()) {
            let Some((_, tr)) = r.tests.iter().find(|t| &t.0 == test) else { continue };
            let sub = &tr.on_substrate;
            let Some(&first) = sub.first() else { continue };
            // The crossing: from the first step with a sphere in the other medium to the first
            // step with every sphere in it.
            let target = crossing_target(first, n);
            let start = sub.iter().position(|&s| s != first);
            let end = crossing_end(sub, n).map(|e| e as usize);
            let events: Vec<String> = tr
                .detection
                .detections
                .iter()
                .filter(|d| start.is_some_and(|s| d.step as usize >= s))
                .map(|d| format!("{}{}@{}", if d.created { "new" } else { "switch" }, d.to, d.step))
                .collect();
            // The context the agent uses in the medium it enters (its training majority there).
            let entered = exp.training_media().iter().copied().find(|&m| {
                let substrate = !matches!(exp.media()[m].medium, microbot_physics::Medium::Viscous);
                substrate == (target == n)
            });
            let want = entered.map(|m| r.training.context_for(m));
            let delay = match (end, want) {
                (Some(e), Some(c)) => tr
                    .detection
                    .detections
                    .iter()
                    .find(|d| d.step as usize >= start.unwrap_or(e) && d.to == c)
                    .map(|d| d.step as i64 - e as i64),
                _ => None,
            };
            let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
            rows.push(CrossingRow {
                test: test.clone(),
                kind: r.kind.name(),
                seed: r.seed_index,
                direction: if target == n { "fluid→substrate" } else { "substrate→fluid" }.into(),
                crossing_start: start,
                crossing_end: end,
                crossing_steps: start.zip(end).map(|(s, e)| e as i64 - s as i64),
                detections_after_start: events.join(" "),
                contexts_opened: tr.detection.detections.iter().filter(|d| d.created).count(),
                switch_to_own_context_after_end: delay,
                final_cd: tr.displacement.last().copied().unwrap_or(0.0) as f64,
                final_mean: AgentKind::all(exp)
                    .into_iter()
                    .filter(|k| *k != AgentKind::ContextDetecting)
                    .map(|k| (k.name(), mean(finals(&k))))
                    .collect(),
            });
        }
    }
    rows
}

/// The side a chain of `spheres` crosses to, by how many of them start on the substrate
/// (`first`): all of them if none does, none otherwise.
fn crossing_target(first: u8, spheres: u8) -> u8 {
    if first == 0 { spheres } else { 0 }
}

/// The first step with every sphere across an interface (`on_substrate[t]` spheres on the
/// substrate after step `t`; a chain that starts with none there crosses onto the substrate,
/// any other into the fluid); `None` if the chain never gets all its spheres across.
///
/// ```
/// use experiments::studies::crossing::crossing_end;
/// assert_eq!(crossing_end(&[0, 0, 1, 2, 3, 3], 3), Some(4));
/// assert_eq!(crossing_end(&[3, 2, 0], 3), Some(2));
/// assert_eq!(crossing_end(&[0, 1, 2, 2], 3), None, "the last sphere never gets out");
/// ```
pub fn crossing_end(on_substrate: &[u8], spheres: u8) -> Option<u64> {
    let target = crossing_target(*on_substrate.first()?, spheres);
    on_substrate.iter().position(|&s| s == target).map(|t| t as u64)
}

/// One line of `crossing.csv`: a detecting agent's step through a test.
#[derive(Deserialize)]
struct Step {
    test: String,
    kind: String,
    seed: usize,
    step: usize,
    displacement: f64,
    context: u16,
    on_substrate: u8,
}

/// The points of a piecewise-constant line as its steps: each change of `y` drawn as a vertical
/// segment at its `x`, the last point kept.
fn staircase(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    let mut path: Vec<(f64, f64)> = vec![];
    for (i, &(x, y)) in points.iter().enumerate() {
        match path.last() {
            Some(&(_, prev)) if prev != y => {
                path.push((x, prev));
                path.push((x, y));
            }
            None => path.push((x, y)),
            _ if i + 1 == points.len() => path.push((x, y)),
            _ => {}
        }
    }
    path
}

/// The crossing study's figure: per test, the detecting agents' displacement (above) and acting
/// context (below) against the step, the steps with the chain across the interface (some spheres
/// on each side) shaded, from `crossing.csv`.
pub fn draw(dir: &Path, rows: &[CrossingRow]) -> Result<(), ExperimentError> {
    // The figure draws the first detecting kind of the file (the detecting agent `cd` where the
    // configuration has it); the rows hold every detecting kind.
    let mut steps: Vec<Step> = read_csv(&dir.join("crossing.csv"))?;
    let drawn = steps.first().map(|s| s.kind.clone());
    steps.retain(|s| Some(&s.kind) == drawn.as_ref());
    let mut tests: Vec<String> = vec![];
    for r in rows {
        if !tests.contains(&r.test) {
            tests.push(r.test.clone());
        }
    }
    use crate::plot::{Swatch, header, legend_height, legend_strip};
    let full = steps.iter().map(|s| s.on_substrate).max().unwrap_or(0);
    // The detecting agents' seeds in shades of the detecting agent's blue.
    let sand = crate::plot::SUBSTRATE_SHADE.0;
    let seeds: Vec<usize> = {
        let mut v: Vec<usize> = steps.iter().map(|s| s.seed).collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let blues = seed_blues(seeds.len());
    let mut legend: Vec<(String, RGBColor, Swatch)> = seeds
        .iter()
        .enumerate()
        .map(|(i, s)| (format!("detecting agent, seed {s}"), blues[i], Swatch::Line(2)))
        .collect();
    legend.push((
        format!("spheres on both sides of the interface (seed {})", seeds.first().copied().unwrap_or(0)),
        sand,
        Swatch::Shade,
    ));
    let width = 960u32;
    let lh = legend_height(&legend, width);
    let per_test = 420u32;
    let path = dir.join("study.svg");
    let note = "The whole test, every detecting agent: centroid displacement (top) and the context acting (bottom).";
    svg(&path, (width, 56 + per_test * tests.len().max(1) as u32 + lh), |root| {
        let body = header(&root, "Study — crossing interfaces", note)?;
        let (charts, legend_area) = body.split_vertically(per_test * tests.len().max(1) as u32);
        for (area, test) in charts.split_evenly((tests.len().max(1), 1)).into_iter().zip(&tests) {
            let of: Vec<&Step> = steps.iter().filter(|s| &s.test == test).collect();
            draw_test(&area, test, &of, &seeds, &blues, full)?;
        }
        legend_strip(&legend_area, &legend)
    })
}

/// One test's panel of the crossing figure: the displacement of each seed above, its acting
/// context below, the steps of the first seed's chain across the interface shaded in both.
fn draw_test(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    test: &str,
    of: &[&Step],
    seeds: &[usize],
    blues: &[RGBColor],
    full: u8,
) -> Result<(), crate::plot::DrawError> {
    use crate::plot::tick;
    let sand = crate::plot::SUBSTRATE_SHADE.0;
    let xmax = of.iter().map(|s| s.step + 1).max().unwrap_or(1) as f64;
    // A long test's displacement drawn every `stride` steps: at most 5000 points a line
    // (the chart is 900 pixels wide); the context line is drawn as its steps.
    let stride = (xmax as usize).div_ceil(5000).max(1);
    let (top, bottom) = area.split_vertically(260);
    let (lo, hi) = bounds(of.iter().map(|s| s.displacement));
    let mut chart = ChartBuilder::on(&top)
        .caption(format!("test {test}"), ("sans-serif", 16))
        .margin(10)
        .margin_right(30)
        .x_label_area_size(30)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..xmax, lo..hi)?;
    chart
        .configure_mesh()
        .y_desc("centroid displacement (L)")
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE)
        .draw()?;
    let first = seeds.first().copied();
    let both_sides = |s: &&&Step| Some(s.seed) == first && s.on_substrate > 0 && s.on_substrate < full;
    // The steps across the interface as runs of consecutive steps: one rectangle each.
    let mut runs: Vec<(f64, f64)> = vec![];
    for s in of.iter().filter(both_sides) {
        match runs.last_mut() {
            Some(r) if r.1 == s.step as f64 => r.1 += 1.0,
            _ => runs.push((s.step as f64, s.step as f64 + 1.0)),
        }
    }
    chart.draw_series(runs.iter().map(|&(a, b)| Rectangle::new([(a, lo), (b, hi)], sand.filled())))?;
    for (i, &seed) in seeds.iter().enumerate() {
        let c = blues[i];
        chart.draw_series(LineSeries::new(
            of.iter().filter(|s| s.seed == seed && s.step % stride == 0).map(|s| (s.step as f64, s.displacement)),
            c.stroke_width(2),
        ))?;
    }
    let kmax = of.iter().map(|s| s.context).max().unwrap_or(0) as f64;
    let mut ctx = ChartBuilder::on(&bottom)
        .margin(10)
        .margin_right(30)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..xmax, -0.5..kmax + 0.5)?;
    ctx.configure_mesh()
        .x_desc("action step")
        .y_desc("acting context")
        .y_labels(kmax as usize + 1)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE)
        .draw()?;
    ctx.draw_series(runs.iter().map(|&(a, b)| Rectangle::new([(a, -0.5), (b, kmax + 0.5)], sand.filled())))?;
    for (i, &seed) in seeds.iter().enumerate() {
        let c = blues[i];
        let off = 0.08 * i as f64;
        ctx.draw_series(LineSeries::new(
            staircase(of.iter().filter(|s| s.seed == seed).map(|s| (s.step as f64, s.context as f64 + off)).collect()),
            c.stroke_width(2),
        ))?;
    }
    Ok(())
}

/// One shade of the detecting agent's blue per seed, from light to dark, each its own: `n` of
/// them, evenly spaced in lightness (the paper's blue in the middle), so that ten seeds are ten
/// colours.
fn seed_blues(n: usize) -> Vec<RGBColor> {
    let (light, dark) = ((150.0, 200.0, 250.0), (10.0, 30.0, 100.0));
    (0..n.max(1))
        .map(|i| {
            let t = if n > 1 { i as f64 / (n - 1) as f64 } else { 0.5 };
            let mix = |a: f64, b: f64| (a + t * (b - a)).round() as u8;
            RGBColor(mix(light.0, dark.0), mix(light.1, dark.1), mix(light.2, dark.2))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ExperimentConfig;
    use crate::jobs::{Trace, TrainingRecord};

    /// Every detecting kind has its rows and its steps, each named by kind: `adaptive` is
    /// counted beside `cd`, a baseline is not.
    #[test]
    fn every_detecting_kind_has_its_rows() {
        let exp = ExperimentConfig::from_toml(include_str!("../../../tests/data/tiny.toml")).unwrap().check().unwrap();
        let trace = Trace {
            media: vec![0; 4],
            displacement: vec![0.0, 0.1, 0.2, 0.3],
            contexts: vec![0; 4],
            on_substrate: vec![0, 1, 3, 3],
            ..Trace::default()
        };
        let job = |kind: AgentKind| JobResult {
            kind,
            seed_index: 0,
            seed: 0,
            training: TrainingRecord::default(),
            scores: vec![],
            gaits: vec![],
            tests: vec![("shore".into(), trace.clone())],
            model: None,
        };
        let results = [job(AgentKind::ContextDetecting), job(AgentKind::Adaptive), job(AgentKind::Single)];
        let tests = ["shore".to_string()];
        let kinds: Vec<String> = rows(&exp, &results, &tests).into_iter().map(|r| r.kind).collect();
        assert_eq!(kinds, ["cd", "adaptive"]);
        let steps = steps_csv(&results, &tests);
        assert_eq!(steps.lines().count(), 1 + 2 * 4);
        assert!(steps.lines().nth(5).unwrap().starts_with("shore,adaptive,0,0,"));
    }
}
