//! The studies the paper's conclusion asks for, run on the trained agents of a reproduction
//! (`[study]` in the configuration, checked into a [`StudyPlan`]; `configs/study-*.toml`). Each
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
//! * [`breakeven`] — the break-even map: where detection pays, over schedules
//!   ([`BreakevenRow`]);
//! * [`heldout`] — the pre-registered held-out benchmark: claims tested from random starts on
//!   conditions no rule was developed on ([`HeldoutRow`]);
//! * [`tally`] — the detection columns the sweeps share.
//!
//! **The detecting agents** of every study are the kinds whose [`Role`](crate::kinds::Role) is
//! detecting (`cd`, and `adaptive` where `[detection.adaptive]` is set), never a kind named: the
//! noise, similar-media and constants sweeps tally the detections of all of them together, the
//! crossing study gives each its own rows (`kind`), the adaptation study and the map compare
//! them.
//!
//! **A study is one folder**, `studies/<name>/`:
//!
//! * `schema.rs` — what `[study]` reads (`NoiseConfig`, …), the plan it resolves to
//!   (`NoisePlan`, …) and the check between them. It is compiled into the configuration's layer
//!   ([`crate::config::study`]), so that a checked [`Experiment`] holds the plan
//!   ([`crate::config::StudyPlan`]) and `[study]`'s keys are refused as the text is read;
//! * `mod.rs` — [`Study`] for that plan (what it runs, on [`TrainedAgents`] agents) and
//!   [`Findings`] for what it finds: the typed rows, their cells (the columns of `study.csv`, of
//!   the `study` object of `summary.json` and of the report's table), how they read back (a
//!   missing cell is an error naming it, never a default), the report's words and the figure.
//!
//! One line of the registry (`with_studies!` in `config/study.rs`) adds a study to the schema
//! and to every output ([`StudyOutcome`]).

pub mod adaptation;
pub mod breakeven;
pub mod constants;
pub mod crossing;
pub mod heldout;
pub mod noise;
pub mod similar;
pub mod tally;

mod figures;

use std::fmt::Write as _;
use std::path::Path;

use context_detect::DetectorValidParams;
use serde_json::{Value, json};

pub use adaptation::{AdaptationOutcome, AdaptationRow};
pub use breakeven::BreakevenRow;
pub use constants::ConstantRow;
pub use crossing::CrossingRow;
pub use figures::compare_noise;
pub use heldout::HeldoutRow;
pub use noise::NoiseRow;
pub use similar::{SimilarOutcome, SimilarRow};
pub use tally::{DetectionColumns, Tally};

use crate::ExperimentError;
use crate::agent::Agent;
use crate::config::{Experiment, StudyPlan};
use crate::fsio::write_atomic;
use crate::jobs::{Job, JobResult};

/// A row's cells in column order: what the CSV, the JSON object and the report's table show.
pub type RowCells = Vec<(String, Value)>;

/// `x` as a JSON number (`null` when not finite).
pub(crate) fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// A CSV cell: strings bare, `null` empty; a string holding a comma, a quote or a line break
/// quoted as RFC 4180 says (its quotes doubled).
fn cell(v: &Value) -> String {
    match v {
        Value::String(s) if s.contains([',', '"', '\n', '\r']) => format!("\"{}\"", s.replace('"', "\"\"")),
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        v => v.to_string(),
    }
}

/// The column names of `cells` (those of the first row).
fn columns_of(cells: &[RowCells]) -> Vec<String> {
    cells.first().map(|r| r.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default()
}

/// A `study` object of `summary.json` that does not read back: what is missing or wrong (never
/// a default in its place).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReadError {
    /// A key the study or one of its rows needs is absent.
    #[error("{whose} has no `{key}`")]
    Missing {
        /// `a row` or `the study`.
        whose: &'static str,
        /// The key.
        key: String,
    },
    /// A value of the wrong type.
    #[error("`{key}` is not {expected}: {found}")]
    Wrong {
        /// Its key.
        key: String,
        /// What it should be (`a number`, `a verdict`, …).
        expected: &'static str,
        /// What it is, as JSON.
        found: String,
    },
    /// The study's `kind` is none of the registry's.
    #[error("unknown study kind {0:?}")]
    UnknownKind(String),
}

impl ReadError {
    /// `key` holds `found`, which is not `expected`.
    pub(crate) fn wrong(key: &str, expected: &'static str, found: impl std::fmt::Display) -> Self {
        ReadError::Wrong { key: key.into(), expected, found: found.to_string() }
    }
}

/// One row object of a `study` of `summary.json`, read with errors: a cell that is missing or of
/// the wrong type is an error naming its column; `null` is a value (a non-finite number, or
/// none).
#[derive(Clone, Copy)]
pub(crate) struct RowReader<'a>(pub(crate) &'a Value);

impl RowReader<'_> {
    fn get(&self, key: &str) -> Result<&Value, ReadError> {
        self.0.get(key).ok_or_else(|| ReadError::Missing { whose: "a row", key: key.into() })
    }
    /// A number (`null`: NaN, as [`num`] writes a non-finite value).
    pub(crate) fn f64(&self, key: &str) -> Result<f64, ReadError> {
        self.opt_f64(key).map(|v| v.unwrap_or(f64::NAN))
    }
    /// A number or `null`.
    pub(crate) fn opt_f64(&self, key: &str) -> Result<Option<f64>, ReadError> {
        match self.get(key)? {
            Value::Null => Ok(None),
            v => v.as_f64().map(Some).ok_or_else(|| ReadError::wrong(key, "a number", v)),
        }
    }
    /// A whole number ≥ 0.
    pub(crate) fn u64(&self, key: &str) -> Result<u64, ReadError> {
        self.opt_u64(key)?.ok_or_else(|| ReadError::wrong(key, "a whole number ≥ 0", &Value::Null))
    }
    /// A whole number ≥ 0, or `null`.
    pub(crate) fn opt_u64(&self, key: &str) -> Result<Option<u64>, ReadError> {
        match self.get(key)? {
            Value::Null => Ok(None),
            v => v.as_u64().map(Some).ok_or_else(|| ReadError::wrong(key, "a whole number ≥ 0", v)),
        }
    }
    /// A whole number, or `null`.
    pub(crate) fn opt_i64(&self, key: &str) -> Result<Option<i64>, ReadError> {
        match self.get(key)? {
            Value::Null => Ok(None),
            v => v.as_i64().map(Some).ok_or_else(|| ReadError::wrong(key, "a whole number", v)),
        }
    }
    /// A text.
    pub(crate) fn text(&self, key: &str) -> Result<String, ReadError> {
        let v = self.get(key)?;
        v.as_str().map(String::from).ok_or_else(|| ReadError::wrong(key, "a text", v))
    }
}

/// The `rows` of a `study` object.
pub(crate) fn rows_of(study: &Value) -> Result<&[Value], ReadError> {
    study["rows"]
        .as_array()
        .map(Vec::as_slice)
        .ok_or_else(|| ReadError::Missing { whose: "the study", key: "rows".into() })
}

/// The `columns` of a `study` object.
pub(crate) fn columns_in(study: &Value) -> Result<Vec<String>, ReadError> {
    texts_in(study, "columns")
}

/// A text list of a `study` object (`key`).
pub(crate) fn texts_in(study: &Value, key: &str) -> Result<Vec<String>, ReadError> {
    let list = study[key].as_array().ok_or_else(|| ReadError::Missing { whose: "the study", key: key.into() })?;
    list.iter()
        .map(|c| c.as_str().map(String::from).ok_or_else(|| ReadError::wrong(key, "a list of texts", c)))
        .collect()
}

/// What a study found, as every output shows it.
pub trait Findings {
    /// What the rows are indexed by (`summary.json`'s `x`): `kt`, a parameter's name, `test`.
    fn x(&self) -> &str;
    /// Every row's cells, in column order.
    fn cells(&self) -> Vec<RowCells>;
    /// Keys of the `study` object beyond `kind`, `x`, `columns` and `rows` (default none).
    fn extra_json(&self, _study: &mut Value) {}
    /// Read back from the `study` object of `summary.json` (an error names what is missing).
    fn from_json(study: &Value) -> Result<Self, ReadError>
    where
        Self: Sized;
    /// The words above the report's table.
    fn description(&self) -> &'static str;
    /// What the report shows after the table (default: `study.svg`).
    fn report_tail(&self, r: &mut String) {
        let _ = writeln!(r, "\n![study](study.svg)\n");
    }
    /// Draw the figure(s) into `dir`.
    fn draw(&self, dir: &Path) -> Result<(), ExperimentError>;
}

/// The agents a study runs on: the run's own, loaded from its folder, with their training
/// records.
pub struct TrainedAgents<'a> {
    /// The run's experiment.
    pub exp: &'a Experiment,
    /// Its folder (a study may write a CSV of its own there).
    pub dir: &'a Path,
    /// The main jobs' agents (not the ablations'), by kind then seed, detectors retuned to the
    /// study's [`Study::detector`].
    pub agents: Vec<(Job, Agent)>,
    /// Every job's record.
    pub results: &'a [JobResult],
}

impl TrainedAgents<'_> {
    /// The training record of `job`.
    pub fn record(&self, job: &Job) -> Option<&JobResult> {
        record_of(self.results, job)
    }
}

/// A study: what a checked `[study]` plan runs on the trained agents.
pub trait Study {
    /// `[study]`'s `kind`: the `kind` of `summary.json`'s `study` and of the report's section.
    const KIND: &'static str;
    /// What it finds.
    type Outcome: Findings;
    /// The detector parameters the detecting agents run with during the study (default: as
    /// trained).
    fn detector(&self) -> Option<&DetectorValidParams> {
        None
    }
    /// Run on the agents.
    fn run(&self, on: &TrainedAgents<'_>) -> Result<Self::Outcome, ExperimentError>;
}

/// Makes the outputs of the registry's studies (`with_studies!` in `config/study.rs`, one line
/// per study, `Variant: module::Config => Plan;`): the outcome enum and every dispatch on it.
macro_rules! registry {
    ($($(#[doc = $doc:literal])* $variant:ident: $module:ident::$config:ident => $plan:ident;)*) => {
        /// What a study found: its typed outcome, one variant per study of the registry.
        #[derive(Debug, Clone, PartialEq)]
        pub enum StudyOutcome {
            $($(#[doc = $doc])* $variant(<crate::config::study::$module::$plan as Study>::Outcome),)*
        }

        /// Every study's `kind`, in registry order.
        pub const KINDS: &[&str] = &[$(<crate::config::study::$module::$plan as Study>::KIND),*];

        impl StudyOutcome {
            /// The study's `kind` (`noise`, `similar`, …).
            pub fn kind(&self) -> &'static str {
                match self {
                    $(StudyOutcome::$variant(_) => <crate::config::study::$module::$plan as Study>::KIND,)*
                }
            }

            fn findings(&self) -> &dyn Findings {
                match self {
                    $(StudyOutcome::$variant(o) => o,)*
                }
            }

            /// Read the `study` object of `summary.json` back (an error names what is missing
            /// or wrong).
            pub fn from_json(v: &Value) -> Result<Self, ReadError> {
                let kind = v["kind"].as_str().ok_or_else(|| ReadError::Missing { whose: "the study", key: "kind".into() })?;
                $(if kind == <crate::config::study::$module::$plan as Study>::KIND {
                    return Ok(StudyOutcome::$variant(<<crate::config::study::$module::$plan as Study>::Outcome as Findings>::from_json(v)?));
                })*
                Err(ReadError::UnknownKind(kind.into()))
            }
        }

        fn detector_of(plan: &StudyPlan) -> Option<&DetectorValidParams> {
            match plan {
                $(StudyPlan::$variant(p) => p.detector(),)*
            }
        }

        fn run_plan(plan: &StudyPlan, on: &TrainedAgents<'_>) -> Result<StudyOutcome, ExperimentError> {
            match plan {
                $(StudyPlan::$variant(p) => Ok(StudyOutcome::$variant(p.run(on)?)),)*
            }
        }
    };
}

crate::config::study::with_studies!(registry);

impl StudyOutcome {
    /// What the rows are indexed by: `kt`, the similar study's parameter name, or `test`.
    pub fn x(&self) -> &str {
        self.findings().x()
    }

    /// Every row's cells.
    pub fn cells(&self) -> Vec<RowCells> {
        self.findings().cells()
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
        self.findings().extra_json(&mut v);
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
        Self::from_json(&v["study"]).map_err(|e| corrupt(e.to_string()))
    }

    /// The study's section of `REPORT.md`: its rows as a table.
    pub fn report(&self, r: &mut String) {
        let (kind, what) = (self.kind(), self.findings().description());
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
                    Value::String(s) => s.clone(),
                    v => cell(v),
                })
                .collect();
            let _ = writeln!(r, "| {} |", cells.join(" | "));
        }
        self.findings().report_tail(r);
    }

    /// `study.svg` (the crossing figure also reads `crossing.csv` in `dir`).
    pub fn draw(&self, dir: &Path) -> Result<(), ExperimentError> {
        self.findings().draw(dir)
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

/// Per-medium efficiency `E = mean_m D_m / (n_m ρ_m)` over the two media (or contact classes) met:
/// `displacement[m]` earned in `steps[m]` steps, each against its reference rate `rate[m]`; a
/// medium never met does not count (0 with none met).
///
/// ```
/// # use experiments::studies::per_medium_efficiency;
/// assert_eq!(per_medium_efficiency([1.0, 30.0], [100, 1000], [0.01, 0.03]), 1.0);
/// assert_eq!(per_medium_efficiency([0.0, 15.0], [0, 1000], [0.01, 0.03]), 0.5);
/// ```
pub fn per_medium_efficiency(displacement: [f64; 2], steps: [u64; 2], rate: [f64; 2]) -> f64 {
    let met: Vec<f64> =
        (0..2).filter(|&m| steps[m] > 0).map(|m| displacement[m] / (steps[m] as f64 * rate[m])).collect();
    met.iter().sum::<f64>() / met.len().max(1) as f64
}

/// `ρ_m`: medium `m`'s specialist's deterministic episode reward per step there, mean over its
/// seeds (NaN without a specialist of `m`).
pub(crate) fn specialist_rate(on: &TrainedAgents<'_>, m: crate::world::MediumIx) -> f64 {
    let exp = on.exp;
    let Some(p) = exp.training_media().iter().position(|&t| t == m) else { return f64::NAN };
    let kind = crate::jobs::AgentKind::Specialist(exp.media()[m].name.clone());
    let per_seed: Vec<f64> = on
        .agents
        .iter()
        .filter(|(j, _)| j.kind == kind)
        .filter_map(|(j, _)| {
            let s = on.record(j)?.scores.get(p)?;
            Some(s.iter().map(|&v| v as f64).sum::<f64>() / s.len().max(1) as f64)
        })
        .collect();
    per_seed.iter().sum::<f64>() / per_seed.len() as f64 / exp.episode_steps() as f64
}

/// `one(agent)` for every agent of `on`, on the experiment's threads: each worker takes the next
/// agent not yet taken and drives a copy of it (an agent's models keep scratch space), and each
/// result is put in its agent's place, so the outcome does not depend on the thread count. Progress is logged as `what`.
pub(crate) fn each_agent<T: Send>(
    on: &TrainedAgents<'_>,
    what: &'static str,
    one: impl Fn(&Agent) -> Result<T, ExperimentError> + Sync,
) -> Result<Vec<T>, ExperimentError> {
    let total = on.agents.len();
    let threads = on.exp.threads().clamp(1, total.max(1));
    let started = std::time::Instant::now();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let timed = |agent: &Agent| {
        let out = one(agent);
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        let elapsed = started.elapsed().as_secs_f64();
        let eta_s = elapsed / n as f64 * (total - n) as f64;
        tracing::info!(done = n, of = total, elapsed_s = elapsed.round(), eta_s = eta_s.round(), "{what}");
        out
    };
    let mut results: Vec<Option<Result<T, ExperimentError>>> = (0..total).map(|_| None).collect();
    // Each worker takes the next agent not yet taken, so a slow agent holds up one worker only.
    // (The copies are made here: an agent's scratch space is not shared between threads.)
    let next = std::sync::atomic::AtomicUsize::new(0);
    let copies: Vec<std::sync::Mutex<Option<Agent>>> =
        on.agents.iter().map(|(_, a)| std::sync::Mutex::new(Some(a.clone()))).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                let (timed, next, copies) = (&timed, &next, &copies);
                scope.spawn(move || {
                    let mut mine = vec![];
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= total {
                            return mine;
                        }
                        let agent = copies[i].lock().expect("no panics while locked").take().expect("taken once");
                        mine.push((i, timed(&agent)));
                    }
                })
            })
            .collect();
        for h in handles {
            for (i, r) in h.join().expect("a study worker panicked") {
                results[i] = Some(r);
            }
        }
    });
    results.into_iter().map(|r| r.expect("every agent driven")).collect()
}

/// Conduct the experiment's study on the agents saved in `dir`: write `study.csv` (and any CSV
/// of the study's own); return the outcome (`None` without a `[study]`).
pub fn conduct(exp: &Experiment, dir: &Path, results: &[JobResult]) -> Result<Option<StudyOutcome>, ExperimentError> {
    let Some(plan) = exp.study() else { return Ok(None) };
    let mut agents = agents(exp, dir)?;
    if let Some(params) = detector_of(plan) {
        for (_, a) in agents.iter_mut() {
            *a = a.with_detector_params(params)?;
        }
    }
    let outcome = run_plan(plan, &TrainedAgents { exp, dir, agents, results })?;
    write_atomic(&dir.join("study.csv"), outcome.csv().as_bytes())?;
    Ok(Some(outcome))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry's kinds are the `kind` names `[study]` is parsed with (serde's snake case of
    /// the variants), one per study.
    #[test]
    fn every_registered_kind_is_the_kind_the_schema_parses() {
        for kind in KINDS {
            let err = crate::ExperimentConfig::from_toml(&format!("[study]\nkind = \"{kind}\"\n")).unwrap_err();
            assert!(err.to_string().contains("missing field"), "{kind}: {err}");
        }
        let err = crate::ExperimentConfig::from_toml("[study]\nkind = \"tea\"\n").unwrap_err();
        assert!(err.to_string().contains("unknown variant `tea`"), "{err}");
    }

    /// A CSV cell with a comma or a quote is quoted (quotes doubled); others are bare.
    #[test]
    fn csv_cells_are_quoted_where_they_must_be() {
        assert_eq!(cell(&json!("H1 a, b")), "\"H1 a, b\"");
        assert_eq!(cell(&json!("say \"x\"")), "\"say \"\"x\"\"\"");
        assert_eq!(
            (cell(&json!("plain")), cell(&Value::Null), cell(&json!(1.5))),
            ("plain".into(), String::new(), "1.5".into())
        );
    }

    /// A row read back names the cell it misses or cannot read, and `null` reads as NaN or none.
    #[test]
    fn rows_read_back_with_errors_not_defaults() {
        let row = json!({ "kt": null, "seed": 3, "name": "x" });
        let r = RowReader(&row);
        assert!(r.f64("kt").unwrap().is_nan());
        assert_eq!(r.opt_u64("seed").unwrap(), Some(3));
        assert!(r.f64("delay").unwrap_err().to_string().contains("`delay`"));
        assert!(r.u64("name").unwrap_err().to_string().contains("`name`"));
        assert!(r.text("seed").unwrap_err().to_string().contains("`seed`"));
        let study = json!({ "kind": "noise", "x": "kt", "columns": ["kt"], "rows": [{}] });
        assert!(StudyOutcome::from_json(&study).unwrap_err().to_string().contains("`kt`"));
        assert!(StudyOutcome::from_json(&json!({ "kind": "tea" })).unwrap_err().to_string().contains("tea"));
    }
}
