//! The studies the paper's conclusion asks for, run on the trained agents of a reproduction
//! (`[study]` in the configuration, [`crate::config::StudyConfig`]; `configs/study-*.toml`). Each
//! writes `study.csv` (one row per swept value or per crossing), `study.svg`, a `study` object in
//! `summary.json` and a section of `REPORT.md`. The agents are the run's own (`jobs/`); a study
//! drives them through its tests as the test schedules do — frozen (deterministic, no learning,
//! detector live) unless a test learns (`learn = true`, [`crate::agent::deploy`]).
//!
//! * [`noise`] — a sweep of the media's Brownian `k_BT` through one test ([`NoiseRow`]);
//! * [`similar`] — one switch from a base medium to each of a family of variants
//!   ([`SimilarRow`]);
//! * [`crossing`] — tests through interface media ([`CrossingRow`]);
//! * [`constants`] — the detector's constants swept on the trained agents ([`ConstantRow`]);
//! * [`adaptation`] — a medium never seen in training, frozen and learning ([`AdaptationRow`]);
//! * [`tally`] — the detection columns the sweeps share.
//!
//! Each kind's rows are typed; [`StudyOutcome`] holds them, writes them as CSV, as the `study`
//! object of `summary.json` (`{columns, kind, rows, x}`, one object per row) and as the report's
//! table, reads them back from `summary.json`, and draws the figure.

pub mod adaptation;
pub mod constants;
pub mod crossing;
pub mod noise;
pub mod similar;
pub mod tally;

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use serde_json::{Value, json};

pub use adaptation::AdaptationRow;
pub use constants::ConstantRow;
pub use crossing::CrossingRow;
pub use noise::NoiseRow;
pub use similar::SimilarRow;
pub use tally::{DetectionColumns, Tally};

use crate::ExperimentError;
use crate::agent::Agent;
use crate::config::{Experiment, StudyConfig};
use crate::fsio::write_atomic;
use crate::jobs::{Job, JobResult};
use crate::plot::svg;

/// A row's cells in column order: what the CSV, the JSON object and the report's table show.
pub type Cells = Vec<(String, Value)>;

/// `x` as a JSON number (`null` when not finite).
pub(crate) fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// A JSON number as `f64` (`NaN` for `null`, as [`num`] writes a non-finite value).
pub(crate) fn json_f64(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// A CSV cell: strings bare, `null` empty.
fn cell(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        v => v.to_string(),
    }
}

/// The column names of `cells` (those of the first row).
fn columns_of(cells: &[Cells]) -> Vec<String> {
    cells.first().map(|r| r.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default()
}

/// What a study found: its typed rows.
#[derive(Debug, Clone, PartialEq)]
pub enum StudyOutcome {
    /// The noise sweep.
    Noise(Vec<NoiseRow>),
    /// The similar-environments sweep, with the name of its swept parameter.
    Similar {
        /// The parameter's name on the axis.
        parameter_name: String,
        /// One row per variant.
        rows: Vec<SimilarRow>,
    },
    /// The crossings.
    Crossing(Vec<CrossingRow>),
    /// The detector's constants.
    Constants(Vec<ConstantRow>),
    /// The never-seen medium, with the kinds in report order (the figure's legend).
    Adaptation {
        /// Every agent kind of the run, by name.
        kinds: Vec<String>,
        /// One row per test and agent.
        rows: Vec<AdaptationRow>,
    },
}

impl StudyOutcome {
    /// `noise`, `similar` or `crossing`.
    pub fn kind(&self) -> &'static str {
        match self {
            StudyOutcome::Noise(_) => "noise",
            StudyOutcome::Similar { .. } => "similar",
            StudyOutcome::Crossing(_) => "crossing",
            StudyOutcome::Adaptation { .. } => "adaptation",
            StudyOutcome::Constants(_) => "constants",
        }
    }

    /// What the rows are indexed by: `kt`, the similar study's parameter name, or `test`.
    pub fn x(&self) -> &str {
        match self {
            StudyOutcome::Noise(_) => "kt",
            StudyOutcome::Similar { parameter_name, .. } => parameter_name,
            StudyOutcome::Crossing(_) | StudyOutcome::Adaptation { .. } => "test",
            StudyOutcome::Constants(_) => "parameter",
        }
    }

    /// Every row's cells.
    pub fn cells(&self) -> Vec<Cells> {
        match self {
            StudyOutcome::Noise(rows) => rows.iter().map(NoiseRow::cells).collect(),
            StudyOutcome::Similar { rows, .. } => rows.iter().map(SimilarRow::cells).collect(),
            StudyOutcome::Crossing(rows) => rows.iter().map(CrossingRow::cells).collect(),
            StudyOutcome::Adaptation { rows, .. } => rows.iter().map(AdaptationRow::cells).collect(),
            StudyOutcome::Constants(rows) => rows.iter().map(ConstantRow::cells).collect(),
        }
    }

    /// The column names (those of the first row).
    pub fn columns(&self) -> Vec<String> {
        columns_of(&self.cells())
    }

    /// `study.csv`: the columns, then one line per row.
    pub fn csv(&self) -> String {
        let cells = self.cells();
        let mut csv = columns_of(&cells).join(",") + "\n";
        for r in cells {
            let cells: Vec<String> = r.iter().map(|(_, v)| cell(v)).collect();
            let _ = writeln!(csv, "{}", cells.join(","));
        }
        csv
    }

    /// The `study` object of `summary.json`.
    pub fn to_json(&self) -> Value {
        let cells = self.cells();
        let columns = columns_of(&cells);
        let rows: Vec<Value> = cells.into_iter().map(|r| Value::Object(r.into_iter().collect())).collect();
        let mut v = json!({ "kind": self.kind(), "x": self.x(), "columns": columns, "rows": rows });
        if let StudyOutcome::Adaptation { kinds, .. } = self {
            v["kinds"] = json!(kinds);
        }
        v
    }

    /// The study of a run folder, read back from its `summary.json` (an error naming the file
    /// if it holds none).
    pub fn from_run_folder(dir: &Path) -> Result<Self, ExperimentError> {
        let path = dir.join("summary.json");
        let text =
            std::fs::read_to_string(&path).map_err(|source| ExperimentError::Io { path: path.clone(), source })?;
        let corrupt = |reason: String| ExperimentError::Corrupt { path: path.clone(), reason };
        let v: Value = serde_json::from_str(&text).map_err(|e| corrupt(e.to_string()))?;
        if v["study"].is_null() {
            return Err(corrupt("the run has no study".into()));
        }
        Self::from_json(&v["study"]).map_err(corrupt)
    }

    /// Read the `study` object of `summary.json` back.
    pub fn from_json(v: &Value) -> Result<Self, String> {
        let columns: Vec<String> = v["columns"]
            .as_array()
            .map(|c| c.iter().filter_map(|v| v.as_str().map(String::from)).collect())
            .unwrap_or_default();
        let rows = v["rows"].as_array().map(Vec::as_slice).unwrap_or_default();
        match v["kind"].as_str() {
            Some("noise") => Ok(StudyOutcome::Noise(rows.iter().map(|r| NoiseRow::from_row(r, &columns)).collect())),
            Some("similar") => Ok(StudyOutcome::Similar {
                parameter_name: v["x"].as_str().unwrap_or_default().to_string(),
                rows: rows.iter().map(SimilarRow::from_row).collect(),
            }),
            Some("crossing") => {
                Ok(StudyOutcome::Crossing(rows.iter().map(|r| CrossingRow::from_row(r, &columns)).collect()))
            }
            Some("constants") => Ok(StudyOutcome::Constants(rows.iter().map(ConstantRow::from_row).collect())),
            Some("adaptation") => Ok(StudyOutcome::Adaptation {
                kinds: v["kinds"]
                    .as_array()
                    .map(|k| k.iter().filter_map(|v| v.as_str().map(String::from)).collect())
                    .unwrap_or_default(),
                rows: rows.iter().map(AdaptationRow::from_row).collect(),
            }),
            other => Err(format!("unknown study kind {other:?}")),
        }
    }

    /// The study's section of `REPORT.md`: its rows as a table.
    pub fn report(&self, r: &mut String) {
        let kind = self.kind();
        let what = match self {
            StudyOutcome::Noise(_) => {
                "Brownian noise: every medium's k_BT swept; the agents trained without noise, driven through one test"
            }
            StudyOutcome::Similar { .. } => {
                "similar environments: one switch from the base medium to each variant, several initial states per detecting agent; `llr_per_step` is the mean per-step log-likelihood ratio the detector accumulated after the switch, `cusum_delay_h_over_llr` the CUSUM prediction h / llr"
            }
            StudyOutcome::Constants(_) => {
                "the detector's constants: each swept on the trained detecting agents (no retraining), the others at the run's values, through one test, frozen; `llr_per_step` the mean per-step log-likelihood ratio between a switch and its detection D, `cusum_delay` CUSUM's h / D, `lorden_alarms_per_1e4` Lorden's bound 10⁴ e^(−h) for exact models"
            }
            StudyOutcome::Adaptation { .. } => {
                "a medium never seen in training: every agent through each case's tests, frozen and learning (`learning`: `all` contexts learn, or only those `opened` in the test); `trusted_at` the step the first context opened in the test was first trusted, `recovery_step` the first step at which the displacement per step over the window reached the fraction of the reference rate (the reference specialist's, frozen, in the medium; `reference_rate`), `updates` the learner updates made during the test"
            }
            StudyOutcome::Crossing(_) => {
                "crossing interfaces: each sphere's contact follows its position; per detecting agent, when the first and the last sphere crossed, the detector's events from then on (`switchK@step`, `newK@step`), and the steps from the crossing's end to the switch to the agent's own context of the medium entered"
            }
        };
        let rows = self.cells();
        let cols = columns_of(&rows);
        let _ = writeln!(r, "\n## Study — {kind}\n\n{what} (data: `study.csv`, figure `study.svg`).\n");
        let _ = writeln!(r, "| {} |\n|{}", cols.join(" | "), "---|".repeat(cols.len()));
        for row in rows {
            let cells: Vec<String> = row
                .iter()
                .map(|(k, v)| match v {
                    // k_BT spans decades: in scientific notation.
                    Value::Number(x)
                        if k == "kt"
                            || k == "lorden_alarms_per_1e4"
                            || (k == "value" && x.as_f64().is_some_and(|v| v != 0.0 && v.abs() < 1e-3)) =>
                    {
                        x.as_f64().map_or(x.to_string(), crate::plot::sci)
                    }
                    Value::Number(x) => x.as_f64().map_or(x.to_string(), |f| {
                        if f == f.trunc() && f.abs() < 1e9 { format!("{f}") } else { format!("{f:.4}") }
                    }),
                    v => cell(v),
                })
                .collect();
            let _ = writeln!(r, "| {} |", cells.join(" | "));
        }
        if let StudyOutcome::Adaptation { rows, .. } = self {
            adaptation::report_pairs(rows, r);
        }
        if let StudyOutcome::Constants(rows) = self {
            for p in constants::CONSTANTS.iter().filter(|p| rows.iter().any(|r| r.parameter == **p)) {
                let _ = writeln!(r, "\n![study: {p}](study-{p}.svg)");
            }
            return;
        }
        let _ = writeln!(r, "\n![study](study.svg)\n");
    }

    /// `study.svg` (the crossing figure also reads `crossing.csv` in `dir`).
    pub fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        let finite = |v: f64| Some(v).filter(|v| v.is_finite());
        let blue = crate::plot::CD_COLOUR;
        let grey = RGBColor(120, 120, 120);
        match self {
            StudyOutcome::Crossing(rows) => crossing::draw(dir, rows),
            StudyOutcome::Adaptation { rows, kinds } => adaptation::draw(dir, rows, kinds),
            StudyOutcome::Constants(rows) => {
                for p in constants::CONSTANTS {
                    let of: Vec<&ConstantRow> = rows.iter().filter(|r| r.parameter == p).collect();
                    if of.is_empty() {
                        continue;
                    }
                    let delay = delay_panel(
                        of.iter().map(|r| r.detection.delay_median).collect(),
                        of.iter().map(|r| r.cusum_delay).collect(),
                    );
                    let [missed, mut alarms] = miss_and_alarm_panels(of.iter().map(|r| &r.detection), "false alarms");
                    if p == "threshold" {
                        alarms.lines.push((
                            "Lorden's bound 10⁴ e^(−h), exact models".into(),
                            grey,
                            of.iter().map(|r| Some(r.lorden_alarms_per_1e4).filter(|v| *v >= 1e-3)).collect(),
                        ));
                    }
                    let llr = Panel {
                        y: "log-likelihood ratio per step D (nats)".into(),
                        lines: vec![(
                            "D after a switch".into(),
                            blue,
                            of.iter().map(|r| finite(r.llr_per_step)).collect(),
                        )],
                        integer: false,
                    };
                    let xs: Vec<f64> = of.iter().map(|r| r.value).collect();
                    let note = "Detection figures of the trained detecting agents (all seeds pooled); the other constants at the run's values.";
                    draw_sweep(
                        dir,
                        &format!("study-{p}.svg"),
                        &format!("Study — the detector's constants: detection against {p}"),
                        note,
                        p,
                        &xs,
                        &[delay, missed, alarms, llr],
                    )?;
                }
                Ok(())
            }
            StudyOutcome::Noise(rows) => {
                let d = |f: fn(&DetectionColumns) -> Option<f64>| rows.iter().map(|r| f(&r.detection)).collect();
                let kinds: Vec<&str> =
                    rows.first().map_or(vec![], |r| r.reward_per_step.iter().map(|(k, _)| k.as_str()).collect());
                let media: Vec<&str> = kinds.iter().filter_map(|k| k.strip_suffix("_specialist")).collect();
                let rewards = kinds
                    .iter()
                    .enumerate()
                    .map(|(i, k)| {
                        let words = crate::jobs::AgentKind::from_name(k).map_or(k.to_string(), |k| k.legend());
                        let values = rows.iter().map(|r| r.reward_per_step.get(i).and_then(|v| finite(v.1))).collect();
                        (words, crate::plot::kind_colour(k, &media), values)
                    })
                    .collect();
                let delay = Panel {
                    y: "detection delay (action steps)".into(),
                    lines: vec![
                        ("median delay".into(), blue, d(|c| c.delay_median)),
                        ("longest delay".into(), grey, d(|c| c.delay_max)),
                    ],
                    integer: true,
                };
                let [missed, alarms] = miss_and_alarm_panels(rows.iter().map(|r| &r.detection), "false alarms");
                let reward = Panel { y: "reward per step (L)".into(), lines: rewards, integer: false };
                let panels = vec![delay, missed, alarms, reward];
                let xs: Vec<f64> = rows.iter().map(|r| r.kt).collect();
                let note = "Detection figures of the detecting agents (all seeds pooled); reward per step: mean over seeds and test steps.";
                draw_sweep(
                    dir,
                    "study.svg",
                    "Study — thermal noise: detection and locomotion against k_BT",
                    note,
                    "k_BT",
                    &xs,
                    &panels,
                )
            }
            StudyOutcome::Similar { rows, parameter_name } => {
                let delay = delay_panel(
                    rows.iter().map(|r| r.detection.delay_median).collect(),
                    rows.iter().map(|r| r.cusum_delay_h_over_llr).collect(),
                );
                let [missed, alarms] =
                    miss_and_alarm_panels(rows.iter().map(|r| &r.detection), "false alarms before the switch");
                let llr = Panel {
                    y: "log-likelihood ratio per step D (nats)".into(),
                    lines: vec![(
                        "D after the switch".into(),
                        blue,
                        rows.iter().map(|r| finite(r.llr_per_step)).collect(),
                    )],
                    integer: false,
                };
                let panels = vec![delay, missed, alarms, llr];
                let xs: Vec<f64> = rows.iter().map(|r| r.parameter).collect();
                let note = "Detection figures of the detecting agents (all seeds and initial states pooled).";
                draw_sweep(
                    dir,
                    "study.svg",
                    "Study — similar environments: detection against the variant's distance",
                    note,
                    parameter_name,
                    &xs,
                    &panels,
                )
            }
        }
    }
}

impl serde::Serialize for StudyOutcome {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_json().serialize(s)
    }
}

impl<'de> serde::Deserialize<'de> for StudyOutcome {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        StudyOutcome::from_json(&Value::deserialize(d)?).map_err(serde::de::Error::custom)
    }
}

/// The main jobs' saved agents, by kind then seed.
fn agents(exp: &Experiment, dir: &Path) -> Result<Vec<(Job, Agent)>, ExperimentError> {
    Job::all(exp)
        .into_iter()
        .filter(|j| j.model.is_none())
        .map(|j| {
            let a = Agent::load(&j, exp, &dir.join("jobs").join(j.name()))?;
            Ok((j, a))
        })
        .collect()
}

/// The training record of `job` among `results`.
fn record_of<'a>(results: &'a [JobResult], job: &Job) -> Option<&'a JobResult> {
    results.iter().find(|r| r.kind == job.kind && r.seed_index == job.seed_index && r.model == job.model)
}

/// Conduct the configured study on the agents saved in `dir`: write `study.csv` (and the crossing
/// study's `crossing.csv`); return the outcome (`None` without a `[study]`).
pub fn conduct(exp: &Experiment, dir: &Path, results: &[JobResult]) -> Result<Option<StudyOutcome>, ExperimentError> {
    let Some(study) = exp.config().study.clone() else { return Ok(None) };
    study.check(exp)?;
    let mut agents = agents(exp, dir)?;
    if let StudyConfig::Noise { detector: Some(d), .. } | StudyConfig::Similar { detector: Some(d), .. } = &study {
        let params = d.over(&exp.config().detection.detector);
        for (_, a) in agents.iter_mut() {
            *a = a.with_detector_params(&params)?;
        }
    }
    let outcome = match &study {
        StudyConfig::Noise { test, kt, .. } => StudyOutcome::Noise(noise::sweep(exp, &agents, results, test, kt)?),
        StudyConfig::Similar { base, variants, parameter, before, after, repeats, parameter_name, .. } => {
            StudyOutcome::Similar {
                parameter_name: parameter_name.clone(),
                rows: similar::sweep(exp, &agents, results, base, variants, parameter, (*before, *after, *repeats))?,
            }
        }
        StudyConfig::Crossing { tests } => {
            write_atomic(&dir.join("crossing.csv"), crossing::steps_csv(results, tests).as_bytes())?;
            StudyOutcome::Crossing(crossing::rows(exp, results, tests))
        }
        StudyConfig::Constants { test, threshold, kappa, variance_epsilon, min_samples, kt } => {
            let sweeps = [
                ("threshold", threshold.as_slice()),
                ("kappa", kappa.as_slice()),
                ("variance_epsilon", variance_epsilon.as_slice()),
                ("min_samples", min_samples.as_slice()),
            ];
            let sweeps: Vec<(&str, &[f64])> = sweeps.into_iter().filter(|s| !s.1.is_empty()).collect();
            let exp = kt.map_or_else(|| exp.clone(), |kt| exp.with_kt(kt));
            StudyOutcome::Constants(constants::sweep(&exp, &agents, results, test, &sweeps)?)
        }
        StudyConfig::Adaptation { cases, window, fraction } => {
            let (rows, csv) = adaptation::rows(exp, &agents, results, cases, (*window, *fraction))?;
            write_atomic(&dir.join("adaptation.csv"), csv.as_bytes())?;
            StudyOutcome::Adaptation {
                kinds: crate::jobs::AgentKind::all(exp).iter().map(|k| k.name()).collect(),
                rows,
            }
        }
    };
    write_atomic(&dir.join("study.csv"), outcome.csv().as_bytes())?;
    Ok(Some(outcome))
}

/// A sweep's figure: the detection delay (and the CUSUM prediction) above, false alarms and
/// rewards below, against the swept value on a log axis (0 drawn one decade below the smallest
/// positive value); each series `(name, value per row)`, a missing value not drawn.
/// One panel of a sweep figure: its y axis and its lines (legend words, colour, one value per
/// swept x, `None` where there is none).
struct Panel {
    y: String,
    lines: Vec<(String, RGBColor, Vec<Option<f64>>)>,
    /// The quantity is a whole number (steps, counts): integer ticks only.
    integer: bool,
}

/// The delay panel of a detection sweep: the measured median delay beside CUSUM's `h / D`.
fn delay_panel(measured: Vec<Option<f64>>, predicted: Vec<Option<f64>>) -> Panel {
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
fn miss_and_alarm_panels<'a>(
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
fn draw_sweep(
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
        return Err(ExperimentError::Usage("no run to compare".into()));
    };
    let xs: Vec<f64> = first.iter().map(|r| r.kt).collect();
    if let Some((kt, _)) = runs.iter().find(|(_, rows)| rows.iter().map(|r| r.kt).collect::<Vec<_>>() != xs) {
        return Err(ExperimentError::Usage(format!(
            "the run trained at k_BT = {kt} swept other test k_BT values than the first run"
        )));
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
