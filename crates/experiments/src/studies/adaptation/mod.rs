//! The never-seen-medium study: agents trained in the paper's media deployed, frozen and
//! learning, into a medium none of the cycling agents trained in (a lubricated substrate, the
//! shoreline of an interface), for several times the detector's trust gate.
//!
//! Each case names its tests (the same medium, frozen and learning — [`TestDef::learning`]) and a
//! reference: a specialist trained in the medium the robot ends up in. The reference rate is that
//! specialist's frozen displacement per step in its medium, over the test's length, averaged
//! over its seeds, `R`. Per test and agent, from the job's own trace:
//!
//! * the steps until the first context opened during the test is trusted (its model has
//!   `n > min_samples` samples and `u < σ_max`: the detector can tell it from the others);
//! * the *recovery step*, the first `t ≥ w` with `(x_t − x_{t−w}) / w ≥ f R` (window `w`,
//!   fraction `f`: 500 steps and 90 % in the issue that asked for it), `x_t` the centroid
//!   displacement after `t` steps;
//! * the displacement at the end, the rate over the last window, and the learner updates made
//!   during the test.
//!
//! The report adds the paired differences over seeds ([`crate::stats::Paired`]): each learning
//! test against the same agents frozen, and the detecting agent against each other kind in the
//! same test.
//!
//! Its schema (what `[study]` reads and the plan it checks into) is `schema.rs` beside this
//! file, compiled into the configuration's layer as [`crate::config::study::adaptation`].

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use serde::Deserialize;
use serde_json::{Value, json};

use super::ReadError;
use super::crossing::crossing_end;
use super::{Findings, RowCells, RowReader, Study, TrainedAgents, num, rows_of, texts_in};
use crate::ExperimentError;
use crate::agent::{drive, test_start};
use crate::config::study::adaptation::{AdaptationCasePlan, AdaptationPlan};
use crate::config::{LearnContexts, TestDef};
use crate::fsio::write_atomic;
use crate::jobs::AgentKind;
use crate::plot::Axes;
use crate::plot::{bounds, read_csv, svg};
use crate::stats::Paired;
use crate::world::Schedule;

/// One agent through one test of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationRow {
    /// The test.
    pub test: String,
    /// `frozen`, `all` (every context learns) or `opened` (only the contexts opened in the test).
    pub learning: String,
    /// The agent kind.
    pub kind: String,
    /// Its seed index.
    pub seed: usize,
    /// Contexts the detector opened during the test.
    pub contexts_opened: usize,
    /// Step at which the first context opened during the test was first trusted.
    pub trusted_at: Option<u64>,
    /// First step at which the windowed rate reached the fraction of the reference rate.
    pub recovery_step: Option<u64>,
    /// Displacement at the end of the test.
    pub displacement: f64,
    /// Displacement per step over the last window.
    pub last_window_rate: f64,
    /// Learner updates made during the test.
    pub updates: u64,
    /// The reference rate `R` of the case (NaN, `null` in files: a case without reference).
    pub reference_rate: f64,
    /// Through an interface: the first step with every sphere on the far side (`None`: never,
    /// or no interface crossed).
    pub crossing_end: Option<u64>,
    /// A detecting kind through an interface, in a case with a reference: the first step from
    /// the crossing's end (every sphere across) at which it acts with its own context of the
    /// reference medium (its training majority there).
    pub own_context_at: Option<u64>,
    /// A detecting kind: true switches of the test's schedule, those missed, and detections no
    /// switch claims (false alarms); `None` for the kinds without a detector.
    pub switches: Option<u64>,
    /// See `switches`.
    pub missed: Option<u64>,
    /// See `switches`.
    pub false_alarms: Option<u64>,
}

impl AdaptationRow {
    /// The row's cells, in column order.
    pub fn cells(&self) -> RowCells {
        let opt = |v: Option<u64>| v.map_or(Value::Null, |v| json!(v));
        vec![
            ("test".into(), json!(self.test)),
            ("learning".into(), json!(self.learning)),
            ("kind".into(), json!(self.kind)),
            ("seed".into(), json!(self.seed)),
            ("contexts_opened".into(), json!(self.contexts_opened)),
            ("trusted_at".into(), opt(self.trusted_at)),
            ("recovery_step".into(), opt(self.recovery_step)),
            ("displacement".into(), num(self.displacement)),
            ("last_window_rate".into(), num(self.last_window_rate)),
            ("updates".into(), json!(self.updates)),
            ("reference_rate".into(), num(self.reference_rate)),
            ("crossing_end".into(), opt(self.crossing_end)),
            ("own_context_at".into(), opt(self.own_context_at)),
            ("switches".into(), opt(self.switches)),
            ("missed".into(), opt(self.missed)),
            ("false_alarms".into(), opt(self.false_alarms)),
        ]
    }

    /// Read back from a row object of `summary.json`.
    pub fn from_row(row: &Value) -> Result<Self, ReadError> {
        let r = RowReader(row);
        Ok(AdaptationRow {
            test: r.text("test")?,
            learning: r.text("learning")?,
            kind: r.text("kind")?,
            seed: r.u64("seed")? as usize,
            contexts_opened: r.u64("contexts_opened")? as usize,
            trusted_at: r.opt_u64("trusted_at")?,
            recovery_step: r.opt_u64("recovery_step")?,
            displacement: r.f64("displacement")?,
            last_window_rate: r.f64("last_window_rate")?,
            updates: r.u64("updates")?,
            reference_rate: r.f64("reference_rate")?,
            crossing_end: r.opt_u64("crossing_end")?,
            own_context_at: r.opt_u64("own_context_at")?,
            switches: r.opt_u64("switches")?,
            missed: r.opt_u64("missed")?,
            false_alarms: r.opt_u64("false_alarms")?,
        })
    }
}

/// What the never-seen-medium study finds: a row per test and agent, and every agent kind of the
/// run in report order (the figure's legend).
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptationOutcome {
    /// Every agent kind of the run, by name.
    pub kinds: Vec<String>,
    /// One row per test and agent.
    pub rows: Vec<AdaptationRow>,
}

impl Findings for AdaptationOutcome {
    fn x(&self) -> &str {
        "test"
    }

    fn cells(&self) -> Vec<RowCells> {
        self.rows.iter().map(AdaptationRow::cells).collect()
    }

    fn extra_json(&self, study: &mut Value) {
        study["kinds"] = json!(self.kinds);
    }

    fn from_json(study: &Value) -> Result<Self, ReadError> {
        Ok(AdaptationOutcome {
            kinds: texts_in(study, "kinds")?,
            rows: rows_of(study)?.iter().map(AdaptationRow::from_row).collect::<Result<_, _>>()?,
        })
    }

    fn description(&self) -> &'static str {
        "a medium never seen in training: every agent through each case's tests, frozen and learning (`learning`: `all` contexts learn, or only those `opened` in the test); `trusted_at` the step the first context opened in the test was first trusted, `recovery_step` the first step at which the displacement per step over the window reached the fraction of the reference rate (the reference specialist's, frozen, in the medium; `reference_rate`), `updates` the learner updates made during the test; `crossing_end` the first step with every sphere past an interface, `own_context_at` the first step from the crossing's end at which a detecting agent acts with its own context of the reference medium, and `switches`, `missed`, `false_alarms` the detecting agents' detections of the schedule's switches"
    }

    /// The paired differences, then the figure.
    fn report_tail(&self, r: &mut String) {
        report_pairs(&self.rows, r);
        let _ = writeln!(r, "\n![study](study.svg)\n");
    }

    fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        draw(dir, &self.rows, &self.kinds)
    }
}

impl Study for AdaptationPlan {
    const KIND: &'static str = "adaptation";
    type Outcome = AdaptationOutcome;

    /// Writes `adaptation.csv` (every agent's windowed rate) beside the rows.
    fn run(&self, on: &TrainedAgents<'_>) -> Result<AdaptationOutcome, ExperimentError> {
        let (rows, csv) = rows(on, self)?;
        write_atomic(&on.dir.join("adaptation.csv"), csv.as_bytes())?;
        Ok(AdaptationOutcome { kinds: AgentKind::all(on.exp).iter().map(|k| k.name()).collect(), rows })
    }
}

/// `frozen`, `all` or `opened`.
fn learning_word(t: &TestDef) -> &'static str {
    match t.learning {
        None => "frozen",
        Some(LearnContexts::All) => "all",
        Some(LearnContexts::Opened) => "opened",
    }
}

/// `X_0 = 0, X_{i+1} = x_i`: the displacement after `i` steps.
fn after_steps(displacement: &[f32]) -> Vec<f64> {
    std::iter::once(0.0).chain(displacement.iter().map(|&x| x as f64)).collect()
}

/// The first `t ≥ w` at which `(X_t − X_{t−w}) / w ≥ target` (`None`: never).
///
/// ```
/// // 0.1 per step for 10 steps, then 1 per step: a 4-step window reaches 0.9 at step 14.
/// let x: Vec<f32> = (1..=20).map(|t| if t <= 10 { 0.1 * t as f32 } else { 1.0 + (t - 10) as f32 }).collect();
/// assert_eq!(experiments::studies::adaptation::recovery_step(&x, 4, 0.9), Some(14));
/// assert_eq!(experiments::studies::adaptation::recovery_step(&x, 4, 2.0), None);
/// ```
pub fn recovery_step(displacement: &[f32], window: u64, target: f64) -> Option<u64> {
    let x = after_steps(displacement);
    let w = window as usize;
    (w..x.len()).find(|&t| (x[t] - x[t - w]) / w as f64 >= target).map(|t| t as u64)
}

/// The reference rate of a case: the reference specialists, frozen in the case's medium for
/// `steps` steps from the tests' initial state, mean displacement per step over their seeds.
fn reference_rate(on: &TrainedAgents<'_>, case: &AdaptationCasePlan, steps: u64) -> Result<f64, ExperimentError> {
    let Some((reference, medium)) = &case.reference else { return Ok(f64::NAN) };
    let (exp, medium) = (on.exp, *medium);
    let mut rates = vec![];
    for (_, agent) in on.agents.iter().filter(|(j, _)| j.kind == *reference) {
        let mut x = 0.0;
        drive(agent, Schedule::Fixed { medium }, steps, exp, test_start(exp), |_, d| x = d.displacement)?;
        rates.push(x / steps as f64);
    }
    Ok(rates.iter().sum::<f64>() / rates.len().max(1) as f64)
}

/// The study's rows (module documentation), and `adaptation.csv`'s text: every agent's rate over
/// the window, every `w / 5` steps.
fn rows(on: &TrainedAgents<'_>, plan: &AdaptationPlan) -> Result<(Vec<AdaptationRow>, String), ExperimentError> {
    let (window, fraction) = (plan.window, plan.fraction);
    let spheres = on.exp.spheres() as u8;
    let mut rows = vec![];
    let mut csv = String::from("test,learning,kind,seed,step,rate\n");
    let stride = (window / 5).max(1) as usize;
    for case in &plan.cases {
        let tests = &case.tests;
        let steps = tests.iter().map(|t| t.steps).max().unwrap_or(1);
        let reference = reference_rate(on, case, steps)?;
        let medium = case.reference.as_ref().map(|(_, m)| *m);
        if let Some(m) = medium {
            tracing::info!(medium = on.exp.media()[m].name, reference, "adaptation study: reference rate");
        }
        for t in tests {
            for r in on.results.iter().filter(|r| r.model.is_none()) {
                let Some((_, tr)) = r.tests.iter().find(|x| x.0 == t.name) else { continue };
                let x = after_steps(&tr.displacement);
                let n = x.len() - 1;
                let w = (window as usize).min(n);
                let updates = tr.updates.iter().sum::<u64>();
                let detects = r.kind.detects();
                let own = medium.filter(|_| detects).map(|m| r.training.context_for(m) as u16);
                let delays = tr.detection.delays();
                let count = |v: usize| detects.then_some(v as u64);
                let crossed = crossing_end(&tr.on_substrate, spheres);
                rows.push(AdaptationRow {
                    test: t.name.clone(),
                    learning: learning_word(t).into(),
                    kind: r.kind.name(),
                    seed: r.seed_index,
                    contexts_opened: tr.opened.len(),
                    trusted_at: tr.opened.iter().filter_map(|o| o.trusted_at).min(),
                    // A case without reference has a NaN rate, which no window reaches.
                    recovery_step: recovery_step(&tr.displacement, window, fraction * reference),
                    displacement: x[n],
                    last_window_rate: if w == 0 { 0.0 } else { (x[n] - x[n - w]) / w as f64 },
                    updates,
                    reference_rate: reference,
                    crossing_end: crossed,
                    own_context_at: own.zip(crossed).and_then(|(c, from)| {
                        tr.contexts.iter().skip(from as usize).position(|&k| k == c).map(|t| from + t as u64)
                    }),
                    switches: count(delays.len()),
                    missed: count(delays.iter().filter(|d| d.is_none()).count()),
                    false_alarms: count(tr.detection.false_alarms()),
                });
                for s in (window as usize..=n).step_by(stride) {
                    let rate = (x[s] - x[s - window as usize]) / window as f64;
                    let _ =
                        writeln!(csv, "{},{},{},{},{s},{rate}", t.name, learning_word(t), r.kind.name(), r.seed_index);
                }
            }
        }
    }
    Ok((rows, csv))
}

/// The paired differences of the report: per test, the same agents learning minus frozen (each
/// kind), and each detecting kind minus each other kind; displacement at the end, by seed.
pub fn report_pairs(rows: &[AdaptationRow], r: &mut String) {
    let finals = |test: &str, kind: &str| -> Vec<f64> {
        let mut v: Vec<(usize, f64)> =
            rows.iter().filter(|x| x.test == test && x.kind == kind).map(|x| (x.seed, x.displacement)).collect();
        v.sort_by_key(|x| x.0);
        v.into_iter().map(|x| x.1).collect()
    };
    let mut tests: Vec<(&str, &str)> = vec![];
    let mut kinds: Vec<&str> = vec![];
    for x in rows {
        if !tests.iter().any(|t| t.0 == x.test) {
            tests.push((&x.test, &x.learning));
        }
        if !kinds.contains(&x.kind.as_str()) {
            kinds.push(&x.kind);
        }
    }
    let cell = |p: &Paired| match p.ci95 {
        Some((lo, hi)) => format!("{:+.3} [{lo:+.3}, {hi:+.3}] {}", p.mean, p.verdict.word()),
        None => format!("{:+.3}", p.mean),
    };
    let per_seed = |p: &Paired| p.differences.iter().map(|d| format!("{d:+.3}")).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        r,
        "\nPaired differences of the final displacement over seeds (mean [95 % Student t interval] verdict; per seed):\n"
    );
    let _ = writeln!(r, "| test | comparison | difference | per seed |\n|---|---|---|---|");
    // Learning against frozen: the frozen test of the same case is the nearest frozen one before.
    for (i, &(test, learning)) in tests.iter().enumerate() {
        let frozen_before = tests[..i].iter().rev().find(|t| t.1 == "frozen").filter(|_| learning != "frozen");
        if let Some(&(frozen, _)) = frozen_before {
            for k in &kinds {
                let p = Paired::of(&finals(test, k), &finals(frozen, k));
                if !p.differences.is_empty() {
                    let _ = writeln!(
                        r,
                        "| {test} | {k}: learning − frozen (`{frozen}`) | {} | {} |",
                        cell(&p),
                        per_seed(&p)
                    );
                }
            }
        }
        for detecting in kinds.iter().filter(|k| AgentKind::from_name(k).is_some_and(|k| k.detects())) {
            // Two detecting kinds once, the later one first (`adaptive − cd`, not `cd − adaptive`).
            let later = |k: &str| {
                AgentKind::from_name(k).is_some_and(|k| k.detects())
                    && kinds.iter().position(|x| *x == k) > kinds.iter().position(|x| x == detecting)
            };
            for k in kinds.iter().filter(|&&k| k != *detecting && !later(k)) {
                let p = Paired::of(&finals(test, detecting), &finals(test, k));
                if !p.differences.is_empty() {
                    let _ = writeln!(r, "| {test} | {detecting} − {k} | {} | {} |", cell(&p), per_seed(&p));
                }
            }
        }
    }
}

/// `study.svg`: per test, every kind's displacement rate over the window against the step (mean
/// over seeds), with the reference rate and its recovery fraction, from `adaptation.csv`.
pub fn draw(dir: &Path, rows: &[AdaptationRow], exp_kinds: &[String]) -> Result<(), ExperimentError> {
    #[derive(Deserialize)]
    struct Point {
        test: String,
        learning: String,
        kind: String,
        step: usize,
        rate: f64,
    }
    use crate::kinds::colour_of;
    use crate::plot::{Swatch, header, legend_height, legend_strip};
    let points: Vec<Point> = read_csv(&dir.join("adaptation.csv"))?;
    let mut tests: Vec<(String, String)> = vec![];
    for r in rows {
        if !tests.iter().any(|t| t.0 == r.test) {
            tests.push((r.test.clone(), r.learning.clone()));
        }
    }
    let media: Vec<&str> = exp_kinds.iter().filter_map(|k| k.strip_suffix("_specialist")).collect();
    let grey = RGBColor(90, 90, 90);
    let mut legend: Vec<(String, RGBColor, Swatch)> = exp_kinds
        .iter()
        .map(|k| {
            let words = AgentKind::from_name(k).map_or(k.clone(), |k| k.legend());
            (words, colour_of(k, &media), Swatch::Line(2))
        })
        .collect();
    legend.push(("reference rate R and 0.9 R".into(), grey, Swatch::Line(1)));
    let width = 960u32;
    let lh = legend_height(&legend, width);
    let per_test = 280u32;
    let n = tests.len().max(1) as u32;
    let note = "Displacement per step over the last 500 steps, mean over seeds (REPORT.md lists every seed).";
    svg(&dir.join("study.svg"), (width, 56 + per_test * n + lh), |root| {
        let body = header(&root, "Study — adaptation: every kind's displacement rate, test by test", note)?;
        let (charts, legend_area) = body.split_vertically(per_test * n);
        for (area, (test, learning)) in charts.split_evenly((n as usize, 1)).into_iter().zip(&tests) {
            let of: Vec<&Point> = points.iter().filter(|p| &p.test == test).collect();
            let reference = rows.iter().find(|r| &r.test == test).map_or(0.0, |r| r.reference_rate);
            let xmax = of.iter().map(|p| p.step).max().unwrap_or(1) as f64;
            let (lo, hi) = bounds(of.iter().map(|p| p.rate).chain([reference, 0.0]).filter(|v| v.is_finite()));
            let caption = format!("test {test} ({learning})");
            let axes = Axes::new("action step", "rate (L per step)", (36, 80)).captioned(&caption);
            let mut chart = axes.chart(&area, 0.0..xmax, lo..hi)?;
            for f in [1.0, 0.9].into_iter().filter(|_| reference.is_finite()) {
                chart.draw_series(LineSeries::new(
                    [(0.0, f * reference), (xmax, f * reference)],
                    grey.stroke_width(1),
                ))?;
            }
            for k in exp_kinds {
                let mine: Vec<&&Point> = of.iter().filter(|p| &p.kind == k && p.learning == *learning).collect();
                let mut steps: Vec<usize> = mine.iter().map(|p| p.step).collect();
                steps.sort_unstable();
                steps.dedup();
                let line: Vec<(f64, f64)> = steps
                    .iter()
                    .map(|&s| {
                        let at: Vec<f64> = mine.iter().filter(|p| p.step == s).map(|p| p.rate).collect();
                        (s as f64, at.iter().sum::<f64>() / at.len().max(1) as f64)
                    })
                    .collect();
                chart.draw_series(LineSeries::new(line, colour_of(k, &media).stroke_width(2)))?;
            }
        }
        legend_strip(&legend_area, &legend)
    })
}
