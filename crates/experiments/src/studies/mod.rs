//! The studies the paper's conclusion asks for, run on the trained agents of a reproduction
//! (`[study]` in the configuration, [`crate::config::StudyConfig`]; `configs/study-*.toml`). Each
//! writes `study.csv` (one row per swept value or per crossing), `study.svg`, a `study` object in
//! `summary.json` and a section of `REPORT.md`. The agents are the run's own (`jobs/`); a study
//! only drives them, deterministic and without learning, detector live — as the test schedules
//! do.
//!
//! * [`noise`] — a sweep of the media's Brownian `k_BT` through one test ([`NoiseRow`]);
//! * [`similar`] — one switch from a base medium to each of a family of variants
//!   ([`SimilarRow`]);
//! * [`crossing`] — tests through interface media ([`CrossingRow`]);
//! * [`tally`] — the detection columns the sweeps share.
//!
//! Each kind's rows are typed; [`StudyOutcome`] holds them, writes them as CSV, as the `study`
//! object of `summary.json` (`{columns, kind, rows, x}`, one object per row) and as the report's
//! table, reads them back from `summary.json`, and draws the figure.

pub mod crossing;
pub mod noise;
pub mod similar;
pub mod tally;

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;
use serde_json::{Value, json};

pub use crossing::CrossingRow;
pub use noise::NoiseRow;
pub use similar::SimilarRow;
pub use tally::{DetectionColumns, Tally};

use crate::ExperimentError;
use crate::agent::Agent;
use crate::config::{Experiment, StudyConfig};
use crate::fsio::write_atomic;
use crate::jobs::{Job, JobResult};
use crate::plot::{bounds, draw_legend, svg};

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
}

impl StudyOutcome {
    /// `noise`, `similar` or `crossing`.
    pub fn kind(&self) -> &'static str {
        match self {
            StudyOutcome::Noise(_) => "noise",
            StudyOutcome::Similar { .. } => "similar",
            StudyOutcome::Crossing(_) => "crossing",
        }
    }

    /// What the rows are indexed by: `kt`, the similar study's parameter name, or `test`.
    pub fn x(&self) -> &str {
        match self {
            StudyOutcome::Noise(_) => "kt",
            StudyOutcome::Similar { parameter_name, .. } => parameter_name,
            StudyOutcome::Crossing(_) => "test",
        }
    }

    /// Every row's cells.
    pub fn cells(&self) -> Vec<Cells> {
        match self {
            StudyOutcome::Noise(rows) => rows.iter().map(NoiseRow::cells).collect(),
            StudyOutcome::Similar { rows, .. } => rows.iter().map(SimilarRow::cells).collect(),
            StudyOutcome::Crossing(rows) => rows.iter().map(CrossingRow::cells).collect(),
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
        json!({ "kind": self.kind(), "x": self.x(), "columns": columns, "rows": rows })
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
                .map(|(_, v)| match v {
                    Value::Number(x) => x.as_f64().map_or(x.to_string(), |f| {
                        if f == f.trunc() && f.abs() < 1e9 { format!("{f}") } else { format!("{f:.4}") }
                    }),
                    v => cell(v),
                })
                .collect();
            let _ = writeln!(r, "| {} |", cells.join(" | "));
        }
        let _ = writeln!(r, "\n![study](study.svg)\n");
    }

    /// `study.svg` (the crossing figure also reads `crossing.csv` in `dir`).
    pub fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        let finite = |v: f64| Some(v).filter(|v| v.is_finite());
        match self {
            StudyOutcome::Crossing(rows) => crossing::draw(dir, rows),
            StudyOutcome::Noise(rows) => {
                let d = |f: fn(&DetectionColumns) -> Option<f64>| rows.iter().map(|r| f(&r.detection)).collect();
                let mut bottom: Vec<(String, Vec<Option<f64>>)> = vec![(
                    "false_alarms_per_1e4".into(),
                    rows.iter().map(|r| finite(r.detection.false_alarms_per_1e4)).collect(),
                )];
                for (i, (k, _)) in
                    rows.first().map(|r| r.reward_per_step.as_slice()).unwrap_or_default().iter().enumerate()
                {
                    bottom.push((
                        format!("reward_per_step_{k}"),
                        rows.iter().map(|r| r.reward_per_step.get(i).and_then(|v| finite(v.1))).collect(),
                    ));
                }
                let top =
                    vec![("delay_median".into(), d(|c| c.delay_median)), ("delay_max".into(), d(|c| c.delay_max))];
                draw_sweep(dir, self.kind(), self.x(), &rows.iter().map(|r| r.kt).collect::<Vec<_>>(), &top, &bottom)
            }
            StudyOutcome::Similar { rows, .. } => {
                let top = vec![
                    ("delay_median".into(), rows.iter().map(|r| r.detection.delay_median).collect()),
                    ("cusum_delay_h_over_llr".into(), rows.iter().map(|r| r.cusum_delay_h_over_llr).collect()),
                ];
                let bottom = vec![
                    (
                        "false_alarms_per_1e4".into(),
                        rows.iter().map(|r| finite(r.detection.false_alarms_per_1e4)).collect(),
                    ),
                    ("llr_per_step".into(), rows.iter().map(|r| finite(r.llr_per_step)).collect()),
                ];
                let xs: Vec<f64> = rows.iter().map(|r| r.parameter).collect();
                draw_sweep(dir, self.kind(), self.x(), &xs, &top, &bottom)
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
            let a = Agent::load(j.kind.clone(), exp, &dir.join("jobs").join(j.name()))?;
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
    let agents = agents(exp, dir)?;
    let outcome = match &study {
        StudyConfig::Noise { test, kt } => StudyOutcome::Noise(noise::sweep(exp, &agents, results, test, kt)?),
        StudyConfig::Similar { base, variants, parameter, before, after, repeats, parameter_name } => {
            StudyOutcome::Similar {
                parameter_name: parameter_name.clone(),
                rows: similar::sweep(exp, &agents, results, base, variants, parameter, (*before, *after, *repeats))?,
            }
        }
        StudyConfig::Crossing { tests } => {
            write_atomic(&dir.join("crossing.csv"), crossing::steps_csv(results, tests).as_bytes())?;
            StudyOutcome::Crossing(crossing::rows(exp, results, tests))
        }
    };
    write_atomic(&dir.join("study.csv"), outcome.csv().as_bytes())?;
    Ok(Some(outcome))
}

/// A sweep's figure: the detection delay (and the CUSUM prediction) above, false alarms and
/// rewards below, against the swept value on a log axis (0 drawn one decade below the smallest
/// positive value); each series `(name, value per row)`, a missing value not drawn.
fn draw_sweep(
    dir: &Path,
    kind: &str,
    xkey: &str,
    xs: &[f64],
    top: &[(String, Vec<Option<f64>>)],
    bottom: &[(String, Vec<Option<f64>>)],
) -> Result<(), ExperimentError> {
    let path = dir.join("study.svg");
    let smallest = xs.iter().copied().filter(|x| *x > 0.0).fold(f64::INFINITY, f64::min);
    let lx = |x: f64| if x > 0.0 { x.log10() } else { smallest.log10() - 1.0 };
    let (x0, x1) = bounds(xs.iter().map(|&x| lx(x)));
    let series = |data: &[(String, Vec<Option<f64>>)]| -> Vec<(String, Vec<(f64, f64)>)> {
        data.iter()
            .map(|(k, v)| (k.clone(), v.iter().zip(xs).filter_map(|(v, &x)| Some((lx(x), (*v)?))).collect()))
            .collect()
    };
    let (top, bottom) = (series(top), series(bottom));
    let colours = [RGBColor(31, 90, 200), RGBColor(40, 150, 60), RGBColor(210, 50, 40), RGBColor(230, 140, 20)];
    svg(&path, (900, 760), |root| {
        let (a, b) = root.split_vertically(380);
        for (area, data, ylab) in [(a, &top, "steps"), (b, &bottom, "per step / per 10⁴ steps")] {
            let (lo, hi) = bounds(data.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
            let mut chart = ChartBuilder::on(&area)
                .caption(format!("Study — {kind}"), ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x0..x1, lo..hi)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(format!("log10 {xkey} (0 drawn one decade below the smallest)"))
                .y_desc(ylab)
                .light_line_style(WHITE)
                .draw()
                .map_err(|e| e.to_string())?;
            for (i, (name, pts)) in data.iter().enumerate() {
                let c = colours[i % colours.len()];
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled()))).map_err(|e| e.to_string())?;
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        }
        Ok(())
    })
}
