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

mod figures;

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use serde_json::{Value, json};

pub use adaptation::AdaptationRow;
pub use constants::ConstantRow;
pub use crossing::CrossingRow;
pub use figures::compare_noise;
pub use noise::NoiseRow;
pub use similar::SimilarRow;
pub use tally::{DetectionColumns, Tally};

use figures::{Panel, delay_panel, draw_sweep, miss_and_alarm_panels};

use crate::ExperimentError;
use crate::agent::Agent;
use crate::config::{Experiment, StudyConfig};
use crate::fsio::write_atomic;
use crate::jobs::{Job, JobResult};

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
        let params = d.over(exp.detector().params()).check()?;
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
